//! A job rendered on the shared queue (`lsfm serve --queue`): its sections are put on the
//! queue, `lsfm worker` processes render them into this data directory (their store), and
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

use super::record::JobRecord;
use super::store::Store;
use super::worker::{RunError, PROGRESS_EVERY};
use super::Shared;
use crate::queue::pg::{NewJob, JOBS_CHANNEL};
use crate::queue::store::{Mirrored, StoreError};
use crate::queue::{Backoff, JobState, PgQueue, QueueError};
use crate::render::Control;
use std::collections::BTreeSet;
use std::sync::Arc;

/// Puts the job on the queue (unless it is there already: see below) and follows it to
/// its end.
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
    // a job already on the queue (submitted through another node and adopted here, or
    // followed again after a restart) is followed where it is; only a retry puts a failed
    // or cancelled one back
    let put = shared.take_retried(&id)
        || loop {
            match q.progress(&id).await {
                Ok(p) => break p.is_none(),
                Err(e) => retry_after(e, &mut backoff, ctl).await?,
            }
        };
    // idempotent: a retry after a lost reply changes nothing
    if put {
        while let Err(e) = q.enqueue(&job).await {
            retry_after(e, &mut backoff, ctl).await?;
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
            return Err(RunError::Remote(
                "the job is no longer on the shared queue".into(),
            ));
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
            JobState::Running => {}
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
