//! Several API nodes on one shared queue (each its own `--data`, the same `--queue` and
//! `--store`): a request for a job this node does not know looks the job up on the queue
//! and, when it is there, adopts it: a local record (from the job document on the queue,
//! checked as a submission is) and, until it ends, a follower of its own (not one of this
//! node's `--workers` slots: [`super::remote::follow_adopted`]), which shows it queued
//! while it waits for a slot of the node it was submitted to, then, like the submitting
//! node's, mirrors the committed sections from the store and announces them, so GET,
//! files, events and cancel work on either node from the job's submission on. A job that
//! already ended is adopted with its end (a done job's files mirrored first).
//!
//! A node lists (`GET /v1/jobs`) the jobs it holds: those submitted to it and those it
//! adopted, not every job on the queue.

use super::error::ApiError;
use super::record::{now_ms, Failure, FailureKind, JobStatus};
use super::store::{valid_id, Store};
use super::Shared;
use crate::job;
use crate::queue::store::Mirrored;
use crate::queue::JobState;
use std::sync::Arc;
use tracing::Instrument;

/// Adopts job `id` from the shared queue when this node does not hold it; does nothing
/// without a queue, for a job it holds, or one the queue does not know (the caller's
/// lookup then answers 404).
pub(super) async fn adopt(s: &Arc<Shared>, id: &str) -> Result<(), ApiError> {
    if s.queue.is_none() || !valid_id(id) || s.jobs.get(id).is_some() {
        return Ok(());
    }
    adopt_from_queue(s, id)
        .instrument(tracing::info_span!("adopt", job = %id))
        .await
}

async fn adopt_from_queue(s: &Arc<Shared>, id: &str) -> Result<(), ApiError> {
    let Some(q) = &s.queue else {
        return Ok(());
    };
    // one adoption at a time: two requests for one new job make one record
    let _one = s.adopting.lock().await;
    if s.jobs.get(id).is_some() {
        return Ok(());
    }
    let unavailable = |e: crate::queue::QueueError| {
        tracing::warn!(error = %e, "could not look a job up on the shared queue");
        ApiError::Unavailable(format!(
            "job {id} is not on this node and the shared queue is away ({e}); try again"
        ))
    };
    let Some(queued) = q.job(id).await.map_err(unavailable)? else {
        return Ok(());
    };
    if queued.out_key != Store::out_key(id) {
        // another layout: not a job of an API node like this one
        tracing::warn!(job = %id, out_key = %queued.out_key, "a job on the queue with a foreign output key: not adopted");
        return Ok(());
    }
    let (text, limits, files) = (
        queued.request.clone(),
        s.config.limits.clone(),
        s.files.clone(),
    );
    let checked = tokio::task::spawn_blocking(move || job::check(&text, &limits, &files))
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(|e| {
            // the submitting node took it: this node's files or limits differ from that one's
            ApiError::Unavailable(format!(
                "job {id} is on the shared queue, but this node cannot take it up (its \
                 --files or limits differ from the node it was submitted to): {e}; ask that node"
            ))
        })?;
    let mut rec = super::submit::record_of(&checked, queued.created_unix_ms);
    rec.id = id.to_string();
    rec.adopted = true;
    drop(checked);
    match queued.state {
        // queued here until it runs there (remote::follow_adopted)
        JobState::Waiting | JobState::Running => {}
        ended => {
            let progress = q.progress(id).await.map_err(unavailable)?;
            rec.sections_done = progress
                .map(|p| p.done.iter().map(|d| d.index).collect())
                .unwrap_or_default();
            rec.finished_unix_ms = Some(now_ms());
            rec.status = match ended {
                JobState::Done => JobStatus::Done,
                JobState::Cancelled => JobStatus::Cancelled,
                _ => JobStatus::Failed,
            };
            if rec.status == JobStatus::Failed {
                let message = queued
                    .error
                    .clone()
                    .unwrap_or_else(|| "a worker of the shared queue failed the job".into());
                rec.error = Some(message.clone());
                rec.failure = Some(Failure {
                    kind: FailureKind::Render,
                    message,
                });
            }
        }
    }
    let (storer, first, request) = (s.clone(), rec.clone(), queued.request.clone());
    let bytes = tokio::task::spawn_blocking(move || storer.store.adopt(&first, &request))
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(|e| ApiError::Internal(e.to_string()))?;
    if rec.status == JobStatus::Done {
        if let Some(objects) = &s.results {
            let mut m = Mirrored::default();
            objects
                .mirror(&Store::out_key(id), &s.store.out_dir(id), &mut m, |n| {
                    n.starts_with(".section-")
                })
                .await
                .map_err(|e| {
                    tracing::warn!(error = %e, "could not mirror the job's files");
                    ApiError::Unavailable(format!(
                        "job {id}'s files could not be copied from the store ({e}); try again"
                    ))
                })?;
        }
    }
    tracing::info!(
        status = rec.status.as_str(),
        "adopted a job of the shared queue"
    );
    let bytes = bytes + s.store.job_bytes(id).saturating_sub(bytes);
    if rec.status.is_terminal() {
        s.jobs.recover(rec, bytes);
    } else {
        // followed on a task of its own, never started here (see remote::follow_adopted)
        s.jobs.hold(rec, bytes);
        s.follow_adopted(id);
    }
    Ok(())
}
