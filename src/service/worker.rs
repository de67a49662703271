//! Render workers: each takes the next queued job, renders it on a blocking thread (never on
//! the async runtime) with `job::run_to_dir` — the same code path as `lsfm render` — and
//! records the outcome. A panic fails that job only; a shutdown checkpoints it as queued.

use super::error::ServiceError;
use super::jobs::Claimed;
use super::record::{now_ms, Failure, FailureKind, JobRecord, JobStatus};
use super::Shared;
use crate::job::{self, JobError};
use crate::output::{is_disk_full, OutputError};
use crate::queue::QueueError;
use crate::render::{Control, RenderError};
use std::panic::AssertUnwindSafe;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;
use thiserror::Error;
use tracing::Instrument;

/// How often a running job announces its progress.
pub(super) const PROGRESS_EVERY: Duration = Duration::from_millis(250);

#[derive(Debug, Error)]
pub(super) enum RunError {
    #[error("{0}")]
    Store(#[from] ServiceError),
    #[error("{0}")]
    Job(#[from] JobError),
    /// The shared queue could not be reached or answered an error.
    #[error("{0}")]
    Queue(#[from] QueueError),
    /// A worker of the shared queue failed the job: its message.
    #[error("{0}")]
    Remote(String),
    /// The job was cancelled on the shared queue (through this node or another).
    #[error("the job was cancelled on the shared queue")]
    CancelledOnQueue,
    /// The job was deleted through another API node: it is dropped here too.
    #[error("the job was deleted from the shared queue")]
    DeletedOnQueue,
}

impl RunError {
    /// A render stopped before it ended (a cancellation or a shutdown).
    pub(super) fn cancelled() -> Self {
        RunError::Job(JobError::Render(RenderError::Cancelled))
    }

    fn is_cancelled(&self) -> bool {
        matches!(
            self,
            RunError::Job(JobError::Render(RenderError::Cancelled))
        )
    }

    /// What failed, for the job's record.
    fn failure(&self) -> Failure {
        let kind = match self {
            RunError::Store(ServiceError::Store { source, .. }) if is_disk_full(source) => {
                FailureKind::DiskFull
            }
            RunError::Job(JobError::Output(e)) if e.is_disk_full() => FailureKind::DiskFull,
            RunError::Store(_) | RunError::Job(JobError::Output(OutputError::Io { .. })) => {
                FailureKind::Io
            }
            RunError::Job(e) if e.is_input_error() => FailureKind::Input,
            RunError::Job(JobError::Output(_)) | RunError::Queue(_) => FailureKind::Internal,
            RunError::Job(_)
            | RunError::Remote(_)
            | RunError::CancelledOnQueue
            | RunError::DeletedOnQueue => FailureKind::Render,
        };
        Failure {
            kind,
            message: self.to_string(),
        }
    }
}

/// How often a terminal status that could not be written is tried again.
const PERSIST_RETRY: Duration = Duration::from_secs(2);

/// One worker: renders queued jobs one after another until the queue is closed.
pub async fn run(shared: Arc<Shared>) {
    while let Some(claimed) = shared.jobs.next().await {
        let span = tracing::info_span!("job", id = %claimed.record.id, name = %claimed.record.name);
        run_job(&shared, claimed).instrument(span).await;
    }
}

pub(super) async fn run_job(shared: &Arc<Shared>, claimed: Claimed) {
    let Claimed { record, control } = claimed;
    let id = record.id.clone();
    tracing::info!(
        attempt = record.attempts,
        resumed_sections = record.resumed_sections,
        sections = record.sections_total,
        "rendering"
    );
    let result = match &shared.queue {
        None => render_here(shared, &record, &control).await,
        // no render in this process: nothing to panic or to join
        Some(q) => Ok(Ok(super::remote::follow(shared, q, &record, &control).await)),
    };
    let deleted = matches!(result, Ok(Ok(Err(RunError::DeletedOnQueue))));
    let (status, failure) = match result {
        Ok(Ok(Ok(()))) => (JobStatus::Done, None),
        // a deleted job ends cancelled for its watchers, then goes
        Ok(Ok(Err(RunError::CancelledOnQueue | RunError::DeletedOnQueue))) => {
            (JobStatus::Cancelled, None)
        }
        Ok(Ok(Err(e))) if e.is_cancelled() => {
            if shared.jobs.user_cancelled(&id) {
                (JobStatus::Cancelled, None)
            } else {
                (JobStatus::Queued, None)
            }
        }
        Ok(Ok(Err(e))) => (JobStatus::Failed, Some(e.failure())),
        Ok(Err(panic)) => {
            shared.metrics.job_panics.fetch_add(1, Ordering::Relaxed);
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            (
                JobStatus::Failed,
                Some(Failure {
                    kind: FailureKind::Internal,
                    message: format!("internal error: the render panicked: {msg}"),
                }),
            )
        }
        Err(e) => (
            JobStatus::Failed,
            Some(Failure {
                kind: FailureKind::Internal,
                message: format!("internal error: render task: {e}"),
            }),
        ),
    };
    match &failure {
        Some(f) => {
            tracing::warn!(status = status.as_str(), kind = f.kind.as_str(), error = %f.message, "job ended")
        }
        None => tracing::info!(status = status.as_str(), "job ended"),
    }
    // durable first, announced second
    let Some((mut rec, _)) = shared.jobs.get(&id) else {
        return;
    };
    rec.status = status;
    rec.error = failure.as_ref().map(|f| f.message.clone());
    rec.failure = failure;
    rec.finished_unix_ms = status.is_terminal().then(now_ms);
    persist_outcome(shared, &rec).await;
    shared.jobs.finish(rec);
    if deleted {
        super::retention::forget(shared, &id).await;
        return;
    }
    let (measurer, measured) = (shared.clone(), id.clone());
    if let Ok(bytes) =
        tokio::task::spawn_blocking(move || measurer.store.job_bytes(&measured)).await
    {
        shared.jobs.set_bytes(&id, bytes);
    }
    // a finished job may be one too many for the retention policy
    shared.retention_wake.notify_one();
}

/// Renders the job on this process's pool, off the runtime, announcing its progress.
async fn render_here(
    shared: &Arc<Shared>,
    record: &JobRecord,
    control: &Control,
) -> Result<std::thread::Result<Result<(), RunError>>, tokio::task::JoinError> {
    // the blocking render's own handles on the shared state, the job and its control
    let (renderer, job, job_control) = (shared.clone(), record.clone(), control.clone());
    let span = tracing::Span::current();
    let mut handle = tokio::task::spawn_blocking(move || {
        let _e = span.enter();
        if let Err(e) = renderer.store.save(&job) {
            tracing::warn!(error = %e, "could not persist the running status");
        }
        std::panic::catch_unwind(AssertUnwindSafe(|| {
            renderer
                .pool
                .install(|| render(&renderer, &job, &job_control))
        }))
    });
    let mut tick = tokio::time::interval(PROGRESS_EVERY);
    loop {
        tokio::select! {
            r = &mut handle => break r,
            _ = tick.tick() => shared.jobs.publish_progress(&record.id),
        }
    }
}

/// Writes a run's outcome to status.json. The job's temporary files go first (a write that
/// failed on a full disk may have left one; its space is what the record needs). Should
/// that write fail too, it is tried again until it succeeds or the server stops, so a
/// failure once reported stays the job's state on disk rather than reverting to "running"
/// (hence re-queued) at the next start.
async fn persist_outcome(shared: &Arc<Shared>, rec: &JobRecord) {
    let save = |rec: JobRecord| {
        let storer = shared.clone();
        async move {
            tokio::task::spawn_blocking(move || {
                storer.store.remove_temp_files(&rec.id);
                storer.store.save(&rec)
            })
            .await
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())
        }
    };
    let Err(e) = save(rec.clone()).await else {
        return;
    };
    tracing::error!(error = %e, "could not persist the job's status: trying again");
    let (shared, rec) = (shared.clone(), rec.clone());
    tokio::spawn(async move {
        loop {
            tokio::select! {
                _ = shared.shutdown.cancelled() => return,
                _ = tokio::time::sleep(PERSIST_RETRY) => {}
            }
            // a retry or a deletion since then has its own record
            match shared.jobs.get(&rec.id) {
                Some((now, _)) if now.status == rec.status => {}
                _ => return,
            }
            let storer = shared.clone();
            let r = rec.clone();
            let saved = tokio::task::spawn_blocking(move || storer.store.save(&r)).await;
            if matches!(saved, Ok(Ok(()))) {
                tracing::info!(id = %rec.id, "job status persisted");
                return;
            }
        }
    });
}

/// Renders the job's missing sections into its folder (blocking).
fn render(s: &Shared, rec: &JobRecord, ctl: &Control) -> Result<(), RunError> {
    let text = s.store.request(&rec.id)?;
    let mut prepared = job::prepare(&text, &s.config.limits, &s.files)?;
    // the build knows what the check could not (neurons cropped by the block)
    s.jobs
        .set_warnings(&rec.id, prepared.scene.warnings.clone());
    if let Some(hook) = &s.config.test_hooks.panic_on_job_named {
        if &prepared.spec.name == hook {
            panic!("test hook: a panic in job {hook}");
        }
    }
    let out = s.store.out_dir(&rec.id);
    job::run_to_dir(&mut prepared, &out, ctl, true, |r| {
        let samples: u64 = r.channels.iter().map(|c| c.samples).sum();
        s.metrics.section(samples, r.seconds);
        let bytes = s.store.section_bytes(&rec.id, r.index);
        s.jobs.section_done(&rec.id, r.index, r.seconds, bytes);
    })?;
    Ok(())
}
