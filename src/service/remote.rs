//! A job rendered on the shared queue (`lsfm serve --queue`): on the queue, waiting, from
//! its submission (`submit`), so every API node can show, watch and cancel it; when one of
//! this node's `--workers` slots takes it up its sections are put on the queue (the job
//! starts there), `lsfm worker` processes render them into this data directory (their store), and
//! the job is followed here, each committed section recorded and announced as if rendered
//! in this process, until the queue says it is done, failed or cancelled. A cancellation
//! asked of this server is passed to the queue; a shutdown leaves the job running there
//! (the next start follows it again). While the queue's database is away (restarting, a
//! dropped connection) the job is followed again, with a backoff, once it is back.
//!
//! When the workers' store is not this data directory (`--store s3://…`), each committed
//! section's files, and at the end the assembly's, are mirrored from it into the data
//! directory before they are announced, so every endpoint serves them as usual; a mirror
//! that fails (the store away) is tried again at the next look.
//!
//! A job adopted from another node ([`super::adopt`]) is followed the same way, on a task of
//! its own ([`follow_adopted`]) and never started here; and a node's listener
//! ([`watch_queue`]) ends the jobs waiting here that were cancelled through another node and
//! drops the finished ones deleted through another node.

use super::jobs::CancelOutcome;
use super::record::{JobRecord, JobStatus};
use super::store::Store;
use super::worker::{RunError, PROGRESS_EVERY};
use super::Shared;
use crate::queue::pg::{NewJob, Notice, Start, DELETED_CHANNEL, JOBS_CHANNEL, STOP_CHANNEL};
use crate::queue::store::{Mirrored, StoreError};
use crate::queue::{Backoff, JobState, PgQueue, QueueError};
use crate::render::Control;
use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::Duration;
use tracing::Instrument;

/// Starts the job on the queue (where it waits from its submission; see below) and
/// follows it to its end.
pub(super) async fn follow(
    shared: &Arc<Shared>,
    q: &PgQueue,
    rec: &JobRecord,
    ctl: &Control,
) -> Result<(), RunError> {
    let id = rec.id.clone();
    let (storer, job) = (shared.clone(), rec.clone());
    let request = tokio::task::spawn_blocking(move || {
        if let Err(e) = storer.store.save(&job) {
            tracing::warn!(error = %e, "could not persist the running status");
        }
        storer.store.request(&job.id)
    })
    .await
    .map_err(|e| RunError::Remote(format!("internal error: {e}")))??;
    let mut backoff = Backoff::default();
    // the listener first, so no notification between the enqueue and the first look is lost
    let mut wake = loop {
        match q.wakeups(JOBS_CHANNEL).await {
            Ok(w) => break w,
            Err(e) => retry_after(e, &mut backoff, ctl).await?,
        }
    };
    let job = NewJob {
        id: &id,
        name: &rec.name,
        request: &request,
        out_key: &Store::out_key(&id),
        sections: rec.sections_total,
        max_attempts: shared.config.max_attempts,
    };
    // the job is on the queue from its submission, waiting: this node's slot starts it
    // (or puts it there, were it missing: submitted before the queue knew waiting jobs);
    // one that runs or ended already is followed where it is (after a restart); only a
    // retry puts a failed or cancelled one back, and a job adopted from another node is
    // never started here (that node's slots do)
    let start = if shared.take_retried(&id) {
        Some(Start::Retry)
    } else {
        (!rec.adopted).then_some(Start::Fresh)
    };
    if let Some(start) = start {
        // idempotent: a retry after a lost reply changes nothing
        loop {
            match q.enqueue(&job, start).await {
                Ok(Some(_)) => break,
                Ok(None) => return Err(RunError::DeletedOnQueue),
                Err(e) => retry_after(e, &mut backoff, ctl).await?,
            }
        }
    }
    tracing::info!(sections = rec.sections_total, "on the shared queue");
    let mut seen: BTreeSet<usize> = rec.sections_done.clone();
    let mut mirrored = Mirrored::default();
    loop {
        let p = match q.progress(&id).await {
            Ok(p) => {
                backoff.reset();
                p
            }
            Err(e) => {
                if ctl.is_cancelled() && shared.jobs.user_cancelled(&id) {
                    cancel(q, &id).await?;
                }
                retry_after(e, &mut backoff, ctl).await?;
                continue;
            }
        };
        let Some(p) = p else {
            return Err(RunError::DeletedOnQueue);
        };
        let fresh = p.done.iter().any(|s| !seen.contains(&s.index));
        if fresh || p.state == JobState::Done {
            if let Err(e) = mirror(shared, &id, &mut mirrored).await {
                if ctl.is_cancelled() {
                    if shared.jobs.user_cancelled(&id) {
                        cancel(q, &id).await?;
                    }
                    return Err(RunError::cancelled());
                }
                tracing::warn!(error = %e, "could not mirror the job's files from the store: trying again");
                wake.wait(PROGRESS_EVERY).await;
                continue;
            }
        }
        for s in p.done {
            if seen.insert(s.index) {
                shared.metrics.section(s.samples, s.seconds);
                let bytes = shared.store.section_bytes(&id, s.index);
                shared.jobs.section_done(&id, s.index, s.seconds, bytes);
            }
        }
        match p.state {
            JobState::Done => return Ok(()),
            JobState::Failed => {
                return Err(RunError::Remote(p.error.unwrap_or_else(|| {
                    "a worker of the shared queue failed the job".into()
                })))
            }
            // not a shutdown of this node, which leaves the job running there
            JobState::Cancelled => return Err(RunError::CancelledOnQueue),
            // (an adopted job's submitting node has not started it yet)
            JobState::Running | JobState::Waiting => {}
        }
        if ctl.is_cancelled() {
            if shared.jobs.user_cancelled(&id) {
                cancel(q, &id).await?;
            }
            return Err(RunError::cancelled());
        }
        shared.jobs.publish_progress(&id);
        wake.wait(PROGRESS_EVERY).await;
    }
}

/// Copies what changed of the job's files in the workers' store into the data directory
/// (nothing to do when they write into it), each section's record after its other files.
async fn mirror(shared: &Shared, id: &str, done: &mut Mirrored) -> Result<(), StoreError> {
    let Some(objects) = &shared.results else {
        return Ok(());
    };
    let n = objects
        .mirror(
            &Store::out_key(id),
            &shared.store.out_dir(id),
            done,
            |name| name.starts_with(".section-"),
        )
        .await?;
    tracing::debug!(files = n, "mirrored from the store");
    Ok(())
}

/// After `e`: waits the backoff's next wait when the database is away and the job is not
/// being stopped, else gives up with the error (or the cancellation).
async fn retry_after(e: QueueError, backoff: &mut Backoff, ctl: &Control) -> Result<(), RunError> {
    if ctl.is_cancelled() {
        return Err(RunError::cancelled());
    }
    if !e.is_transient() {
        return Err(e.into());
    }
    let wait = backoff.next_wait();
    tracing::warn!(error = %e, wait_s = wait.as_secs_f64(), "the shared queue is away: trying again");
    tokio::time::sleep(wait).await;
    Ok(())
}

/// Passes a user's cancellation to the queue, trying again for a while (about half a
/// minute) while its database is away.
async fn cancel(q: &PgQueue, id: &str) -> Result<(), RunError> {
    let mut backoff = Backoff::default();
    let mut tries = 0;
    loop {
        match q.cancel(id).await {
            Ok(()) => return Ok(()),
            Err(e) if e.is_transient() && tries < 10 => {
                tries += 1;
                tokio::time::sleep(backoff.next_wait()).await;
            }
            Err(e) => return Err(e.into()),
        }
    }
}

/// Follows a job adopted from the shared queue (submitted to another API node) on a task
/// of its own, not on one of this node's `--workers` slots: while it waits there for a slot
/// of the node it was submitted to, its record here stays queued (a cancellation here ends
/// it); once it runs or ends it is followed as that node follows it. Ends at a shutdown.
pub(super) async fn follow_adopted(shared: Arc<Shared>, id: String) {
    let span = tracing::info_span!("adopted", job = %id);
    async {
        let Some(q) = &shared.queue else {
            return;
        };
        let mut backoff = Backoff::default();
        let mut wake = None;
        let state = loop {
            match shared.jobs.get(&id) {
                Some((r, _)) if r.status == JobStatus::Queued => {}
                _ => return,
            }
            if wake.is_none() {
                wake = q.wakeups(JOBS_CHANNEL).await.ok();
            }
            let pause = match q.state(&id).await {
                Ok(Some(JobState::Waiting)) => {
                    backoff.reset();
                    PROGRESS_EVERY
                }
                Ok(state) => break state,
                Err(e) if e.is_transient() => {
                    wake = None;
                    backoff.next_wait()
                }
                Err(e) => {
                    tracing::warn!(error = %e, "could not look the job up on the shared queue");
                    backoff.next_wait()
                }
            };
            tokio::select! {
                _ = shared.shutdown.cancelled() => return,
                _ = async {
                    match &mut wake {
                        Some(w) => w.wait(pause).await,
                        None => tokio::time::sleep(pause).await,
                    }
                } => {}
            }
        };
        match state {
            Some(JobState::Cancelled) => cancel_here(&shared, &id).await,
            None => {
                cancel_here(&shared, &id).await;
                super::retention::forget(&shared, &id).await;
            }
            Some(_) => {
                if let Some(claimed) = shared.jobs.start(&id) {
                    super::worker::run_job(&shared, claimed).await;
                }
            }
        }
    }
    .instrument(span)
    .await
}

/// Ends a job queued here that was cancelled on the shared queue (through another node):
/// cancelled here too, persisted, then announced.
async fn cancel_here(shared: &Arc<Shared>, id: &str) {
    let Some(CancelOutcome::WasQueued(rec)) = (match shared.jobs.get(id) {
        Some((r, _)) if r.status == JobStatus::Queued => shared.jobs.cancel(id),
        _ => None,
    }) else {
        return;
    };
    let storer = shared.clone();
    let saved = tokio::task::spawn_blocking(move || storer.store.save(&rec)).await;
    if !matches!(saved, Ok(Ok(()))) {
        tracing::warn!(job = %id, "could not persist the cancellation");
    }
    shared.jobs.announce_terminal(id);
    tracing::info!(job = %id, "cancelled on the shared queue while it waited");
}

/// How long the node's listener waits before listening again after losing the database.
const LISTEN_AGAIN: Duration = Duration::from_millis(500);

/// What a queue node hears of jobs it holds but does not follow: a job waiting here (for a
/// slot) that was cancelled through another node ([`STOP_CHANNEL`]) ends here too, and a
/// finished job deleted through another node ([`DELETED_CHANNEL`]) is dropped here. After
/// every (re)connection of its listener it catches up on what it may have missed. Runs
/// until the shutdown.
pub(super) async fn watch_queue(shared: Arc<Shared>) {
    let Some(q) = &shared.queue else {
        return;
    };
    loop {
        match q.notices(&[STOP_CHANNEL, DELETED_CHANNEL]).await {
            Ok(mut notices) => {
                catch_up(&shared, q).await;
                loop {
                    let n = tokio::select! {
                        _ = shared.shutdown.cancelled() => return,
                        n = notices.next() => n,
                    };
                    match n {
                        Ok(Notice::Told { channel, payload }) => {
                            let deleted = channel == DELETED_CHANNEL;
                            heard(&shared, q, &payload, deleted).await;
                        }
                        // listen again, then catch up
                        Ok(Notice::Lost) | Err(_) => break,
                    }
                }
            }
            Err(e) => tracing::debug!(error = %e, "cannot listen on the shared queue yet"),
        }
        tokio::select! {
            _ = shared.shutdown.cancelled() => return,
            _ = tokio::time::sleep(LISTEN_AGAIN) => {}
        }
    }
}

/// A job's cancellation (`deleted`: false) or deletion heard of on the queue.
async fn heard(shared: &Arc<Shared>, q: &PgQueue, id: &str, deleted: bool) {
    let Some((rec, _)) = shared.jobs.get(id) else {
        return;
    };
    if rec.status == JobStatus::Queued {
        let cancelled = deleted || matches!(q.state(id).await, Ok(Some(JobState::Cancelled)));
        if !cancelled {
            return;
        }
        cancel_here(shared, id).await;
    }
    if deleted {
        super::retention::forget(shared, id).await;
    }
}

/// Applies what the queue says of the jobs held here that no follower watches (queued
/// here, or finished): cancelled ones end, deleted ones go.
async fn catch_up(shared: &Arc<Shared>, q: &PgQueue) {
    let ids: Vec<String> = shared
        .jobs
        .list(None)
        .into_iter()
        .filter(|(r, _)| r.status != JobStatus::Running)
        .map(|(r, _)| r.id)
        .collect();
    if ids.is_empty() {
        return;
    }
    let states = match q.states(&ids).await {
        Ok(s) => s,
        Err(e) => {
            tracing::debug!(error = %e, "could not catch up on the shared queue");
            return;
        }
    };
    for (id, state) in states {
        match state {
            Some(JobState::Cancelled) => heard(shared, q, &id, false).await,
            None => heard(shared, q, &id, true).await,
            Some(_) => {}
        }
    }
}
