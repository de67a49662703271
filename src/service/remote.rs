//! A job rendered on the shared queue (`lsfm serve --queue`): its sections are put on the
//! queue, `lsfm worker` processes render them into this data directory (their store), and
//! the job is followed here, each committed section recorded and announced as if rendered
//! in this process, until the queue says it is done, failed or cancelled. A cancellation
//! asked of this server is passed to the queue; a shutdown leaves the job running there
//! (the next start follows it again).

use super::record::JobRecord;
use super::store::Store;
use super::worker::{RunError, PROGRESS_EVERY};
use super::Shared;
use crate::queue::pg::{NewJob, JOBS_CHANNEL};
use crate::queue::{JobState, PgQueue};
use crate::render::Control;
use std::collections::BTreeSet;
use std::sync::Arc;

/// Puts the job on the queue and follows it to its end.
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
    // the listener first, so no notification between the enqueue and the first look is lost
    let mut wake = q.wakeups(JOBS_CHANNEL).await?;
    q.enqueue(&NewJob {
        id: &id,
        name: &rec.name,
        request: &request,
        out_key: &Store::out_key(&id),
        sections: rec.sections_total,
        max_attempts: shared.config.max_attempts,
    })
    .await?;
    tracing::info!(sections = rec.sections_total, "on the shared queue");
    let mut seen: BTreeSet<usize> = rec.sections_done.clone();
    loop {
        let Some(p) = q.progress(&id).await? else {
            return Err(RunError::Remote(
                "the job is no longer on the shared queue".into(),
            ));
        };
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
            JobState::Cancelled => return Err(RunError::cancelled()),
            JobState::Running => {}
        }
        if ctl.is_cancelled() {
            if shared.jobs.user_cancelled(&id) {
                q.cancel(&id).await?;
            }
            return Err(RunError::cancelled());
        }
        shared.jobs.publish_progress(&id);
        wake.wait(PROGRESS_EVERY).await;
    }
}
