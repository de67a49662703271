//! `lsfm worker`: claims tasks from the shared queue until stopped. A section is rendered
//! with `job::render_section_to_dir` (the bytes of `lsfm render`) into a staging folder
//! (in the store when it is a directory, else in the temporary directory), on a blocking
//! thread and a rayon pool of `--threads`, while the lease is renewed; the commit
//! publishes the files (renamed into the directory, or uploaded to the object store). The
//! assembly (`job::finish_dir`) runs inside its commit: in place in a directory store, on
//! a local copy of the job's objects otherwise, uploading what it wrote. SIGTERM or
//! Ctrl-C stops the render and releases the claim, so another worker takes the section at
//! once; a worker killed outright leaves its lease to lapse. A job cancelled or failed
//! elsewhere is heard on the queue's stop channel: its render stops at once and the claim
//! is released uncommitted.

use super::metrics::WorkerMetrics;
use super::pg::{PgQueue, Wakeups, STOP_CHANNEL, WORK_CHANNEL};
use super::publish::publish;
use super::store::{Objects, StoreUrl};
use super::{Backoff, Claim, Commit, QueueError, Renewal, Task};
use crate::files::DataDir;
use crate::job::{self, JobError, Prepared, SectionDone};
use crate::render::Control;
use crate::spec::Limits;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;
use tokio_util::sync::CancellationToken;
use tracing::Instrument;

/// The lease a claim takes by default.
pub const DEFAULT_LEASE: Duration = Duration::from_secs(30);

/// How a worker runs (the `lsfm worker` flags).
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// The queue's `postgres://` URL.
    pub queue: String,
    /// The store shared with the API: job outputs at their `out_key` (in a directory store
    /// also the staging folders, in `staging/`).
    pub store: StoreUrl,
    /// Where the files a job names are read from (default: STORE/files for a directory
    /// store, `files` in the working directory for an object store).
    pub files: Option<PathBuf>,
    /// Render threads (default: every core).
    pub threads: Option<usize>,
    /// How long a claim is held without renewal (renewed every third of it).
    pub lease: Duration,
    /// Where to serve `/healthz` and `/metrics` (port 0: any free one), if anywhere.
    pub metrics_addr: Option<std::net::SocketAddr>,
    /// Exit once nothing could be claimed for this long (a batch allocation ends with
    /// the queue drained). Default: run until stopped.
    pub exit_idle: Option<Duration>,
}

/// Where a worker's results go.
#[derive(Clone, Debug)]
enum Place {
    /// A directory every node mounts: staged inside it, published by rename.
    Dir(PathBuf),
    /// An object store: staged in the temporary directory, published by upload.
    Objects(Objects),
}

impl Place {
    /// Where a task's files are written before they are published: in a directory store,
    /// the worker process's own folder (`worker`), kept from one section to the next (see
    /// [`publish`]) and removed when it stops; for an object store, a folder of the task's
    /// own (`task`) in the temporary directory.
    fn staging(&self, worker: &str, task: &str) -> PathBuf {
        match self {
            Place::Dir(d) => d.join("staging").join(worker),
            Place::Objects(_) => std::env::temp_dir()
                .join("lsfm-staging")
                .join(format!("{task}-{worker}")),
        }
    }
}

/// What a worker's tasks share.
struct Ctx {
    queue: PgQueue,
    id: String,
    /// The name of this process's staging folder: its id and its start (two workers
    /// whose ids agree, one container's pid 1 on a host and another's, stage apart).
    staging_name: String,
    store: Place,
    files: DataDir,
    limits: Limits,
    pool: Arc<rayon::ThreadPool>,
    /// The last job prepared (its scene is reused for the job's next sections).
    prepared: tokio::sync::Mutex<Option<(String, Arc<Prepared>)>>,
    /// The last job whose own files (job.json, the report's description, the OME-Zarr
    /// metadata: the same bytes with every section) this worker published with a section:
    /// its next sections stage their own files alone.
    job_files: std::sync::Mutex<Option<String>>,
    /// The ids of jobs stopped (cancelled, failed) as the stop channel tells them.
    stops: tokio::sync::broadcast::Sender<String>,
    metrics: Arc<WorkerMetrics>,
}

/// Passes each job id told on the stop channel to `tx` until `stop` is cancelled; a lost
/// connection is made again with a backoff (a stop told meanwhile is found by the next
/// renewal instead).
async fn forward_stops(
    mut rx: Wakeups,
    tx: tokio::sync::broadcast::Sender<String>,
    stop: CancellationToken,
) {
    let mut backoff = Duration::from_millis(100);
    loop {
        tokio::select! {
            _ = stop.cancelled() => return,
            r = rx.next() => match r {
                Ok(job) => {
                    backoff = Duration::from_millis(100);
                    tracing::debug!(%job, "told the job stopped");
                    // no receiver: nothing of that job is rendering here
                    let _ = tx.send(job);
                }
                Err(e) => {
                    tracing::warn!(error = %e, "lost the stop channel: reconnecting");
                    tokio::select! {
                        _ = stop.cancelled() => return,
                        _ = tokio::time::sleep(backoff) => {}
                    }
                    backoff = (backoff * 2).min(Duration::from_secs(5));
                }
            },
        }
    }
}

/// This worker's name in the queue: host and process.
fn worker_id() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "host".into());
    format!("{host}-{}", std::process::id())
}

/// Runs until `stop` is cancelled: connects (an unreachable database is an error here,
/// not a hang), then claims and runs tasks. Prints `metrics on http://ADDR` (with
/// `metrics_addr`), `lsfm worker <id> ready` once it listens, `committed <job> <task>
/// attempt <n>` for each task it commits and `stopped <job> <task> attempt <n>: <why>` for
/// each it gives back.
pub async fn run(config: WorkerConfig, stop: CancellationToken) -> Result<(), QueueError> {
    // the tasks spawned here (metrics server, stop listener) end with this function,
    // however it returns (stopped, idle, an error)
    let tasks = stop.child_token();
    let _end_tasks = tasks.clone().drop_guard();
    let metrics = Arc::new(WorkerMetrics::default());
    if let Some(addr) = config.metrics_addr {
        let bad = |e: std::io::Error| QueueError::Metrics { addr, source: e };
        let listener = tokio::net::TcpListener::bind(addr).await.map_err(bad)?;
        let bound = listener.local_addr().map_err(bad)?;
        println!("metrics on http://{bound}");
        let (m, token) = (metrics.clone(), tasks.clone());
        tokio::spawn(async move {
            if let Err(e) = super::metrics::serve(listener, m, token).await {
                tracing::error!(error = %e, "the metrics server stopped");
            }
        });
    }
    let queue = PgQueue::connect(&config.queue, config.lease).await?;
    let mut wake = queue.wakeups(WORK_CHANNEL).await?;
    let (stops, _) = tokio::sync::broadcast::channel(64);
    tokio::spawn(forward_stops(
        queue.wakeups(STOP_CHANNEL).await?,
        stops.clone(),
        tasks.clone(),
    ));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads.unwrap_or(0))
        .thread_name(|i| format!("lsfm-worker-{i}"))
        .build()
        .map_err(|e| QueueError::Internal(format!("render pool: {e}")))?;
    let (store, default_files) = match &config.store {
        StoreUrl::Dir(d) => (Place::Dir(d.clone()), d.join("files")),
        url => (Place::Objects(Objects::open(url)?), PathBuf::from("files")),
    };
    let files = config.files.clone().unwrap_or(default_files);
    let ctx = Ctx {
        queue,
        id: worker_id(),
        staging_name: format!(
            "{}-{:x}",
            worker_id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ),
        store,
        files: DataDir::confined(files),
        limits: Limits {
            max_memory_bytes: crate::machine::available_memory().map_or(u64::MAX, |b| b / 2),
            ..Limits::local()
        },
        pool: Arc::new(pool),
        prepared: tokio::sync::Mutex::new(None),
        job_files: std::sync::Mutex::new(None),
        stops,
        metrics,
    };
    // lapsed leases are found by polling; notifications wake an idle worker sooner
    let poll = (config.lease / 2).clamp(Duration::from_millis(100), Duration::from_secs(5));
    println!(
        "lsfm worker {} ready: {} threads, lease {:.1} s, store {}",
        ctx.id,
        ctx.pool.current_num_threads(),
        config.lease.as_secs_f64(),
        config.store
    );
    let mut backoff = Duration::from_millis(200);
    let mut idle_since = std::time::Instant::now();
    let mut last_end = std::time::Instant::now();
    while !stop.is_cancelled() {
        let asked = std::time::Instant::now();
        // subscribed before the claim: a stop of its job told at any moment after the
        // claim (while the job's scene is built, say) is heard; one told before it would
        // have kept the claim from being granted
        let stops = ctx.stops.subscribe();
        let claim = match ctx.queue.claim(&ctx.id).await {
            Ok(c) => {
                backoff = Duration::from_millis(200);
                ctx.metrics.queue_up.store(true, Ordering::Relaxed);
                c
            }
            Err(e) => {
                ctx.metrics
                    .queue_up
                    .store(!e.is_transient(), Ordering::Relaxed);
                tracing::warn!(error = %e, "claiming failed: trying again");
                tokio::select! {
                    _ = stop.cancelled() => break,
                    _ = tokio::time::sleep(backoff) => {}
                }
                backoff = (backoff * 2).min(Duration::from_secs(10));
                continue;
            }
        };
        let Some(claim) = claim else {
            let mut wait = poll;
            if let Some(limit) = config.exit_idle {
                let idle = idle_since.elapsed();
                if idle >= limit {
                    println!("idle for {:.1} s: exiting", idle.as_secs_f64());
                    break;
                }
                wait = wait.min(limit - idle);
            }
            tokio::select! {
                _ = stop.cancelled() => break,
                _ = wake.wait(wait) => {}
            }
            continue;
        };
        let times = TaskTimes {
            job: claim.job_id.clone(),
            task: claim.task.to_string(),
            idle_ms: ms(asked.duration_since(last_end)),
            claim_ms: ms(asked.elapsed()),
            ..TaskTimes::default()
        };
        let span = tracing::info_span!("task", job = %claim.job_id, task = %claim.task, attempt = claim.attempt);
        let times = run_claim(&ctx, claim, &stop, times, stops)
            .instrument(span)
            .await;
        let end = std::time::Instant::now();
        if let Some(mut t) = times {
            t.total_ms = ms(end.duration_since(asked));
            if let Ok(line) = serde_json::to_string(&t) {
                println!("timings {line}");
            }
        }
        idle_since = end;
        last_end = end;
    }
    if let Place::Dir(_) = &ctx.store {
        let _ = std::fs::remove_dir_all(ctx.store.staging(&ctx.staging_name, ""));
    }
    tracing::info!("worker stopped");
    Ok(())
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Where one committed task's time went in this worker, in milliseconds: printed as a
/// `timings {…}` line (JSON) after its commit, for `lsfm bench-cluster`'s breakdown of the
/// queue's overhead per section.
#[derive(Clone, Debug, Default, serde::Serialize)]
struct TaskTimes {
    job: String,
    /// `section K` or `assembly`.
    task: String,
    /// From the end of this worker's last task (or its start) to asking for this one:
    /// claims that found nothing, waits for a wake-up.
    idle_ms: f64,
    /// The claim that granted it (a round trip or two to the database).
    claim_ms: f64,
    /// The job's scene: built for the job's first task here, cached after that.
    prepare_ms: f64,
    /// The staging folder removed and made, the writer opened (with the job's own files
    /// when this worker had not published them yet).
    setup_ms: f64,
    /// The render alone (what summary.json reports).
    render_ms: f64,
    /// The section's files encoded and written (fsynced) into the staging folder.
    write_ms: f64,
    /// The blocking thread's time beyond setup, render and write (the hop to it and
    /// back, the rayon pool).
    work_other_ms: f64,
    /// The commit's files moved or uploaded into the store (the assembly: written).
    publish_ms: f64,
    /// The commit's database time (its statements, with the row held), less `publish_ms`.
    commit_ms: f64,
    /// The staging folder removed after the commit.
    cleanup_ms: f64,
    /// From asking for the claim to the end of the cleanup (`idle_ms` not included).
    total_ms: f64,
}

/// Why a render was told to stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum StopCause {
    Shutdown,
    LeaseLost,
    JobEnded,
}

/// The job's prepared scene: the cached one, or built now (off the runtime).
async fn prepared(ctx: &Ctx, c: &Claim) -> Result<Arc<Prepared>, JobError> {
    let mut slot = ctx.prepared.lock().await;
    if let Some((id, p)) = slot.as_ref() {
        if *id == c.job_id {
            return Ok(p.clone());
        }
    }
    // the last job's scene goes before the next is built: one specimen in memory at a time
    *slot = None;
    let (text, limits, files) = (c.request.clone(), ctx.limits.clone(), ctx.files.clone());
    let p = tokio::task::spawn_blocking(move || job::prepare(&text, &limits, &files))
        .await
        .map_err(|e| {
            JobError::Output(crate::output::OutputError::Encode {
                what: "the job's build".into(),
                message: e.to_string(),
            })
        })??;
    let p = Arc::new(p);
    *slot = Some((c.job_id.clone(), p.clone()));
    Ok(p)
}

/// Runs one claimed task; returns where its time went when it was committed.
async fn run_claim(
    ctx: &Ctx,
    c: Claim,
    stop: &CancellationToken,
    mut times: TaskTimes,
    mut stops: tokio::sync::broadcast::Receiver<String>,
) -> Option<TaskTimes> {
    tracing::info!("claimed");
    let q = &ctx.queue;
    let report = |r: Result<(), QueueError>| {
        ctx.metrics.failed();
        if let Err(e) = r {
            tracing::warn!(error = %e, "could not record the task's outcome");
        }
    };
    // the key is checked for either kind of store: a row cannot point outside it
    let root = match &ctx.store {
        Place::Dir(d) => d.as_path(),
        Place::Objects(_) => Path::new(""),
    };
    let out = match super::out_dir(root, &c.job_id, &c.out_key) {
        Ok(o) => o,
        Err(e) => {
            report(q.fail(&c, &e.to_string(), true).await);
            return None;
        }
    };
    let t = std::time::Instant::now();
    let p = match prepared(ctx, &c).await {
        Ok(p) => p,
        Err(e) => {
            report(q.fail(&c, &e.to_string(), e.is_input_error()).await);
            return None;
        }
    };
    times.prepare_ms = ms(t.elapsed());
    // the job's own files go with this worker's first section of the job (and again
    // should they be missing from a directory store)
    let job_files = match ctx.job_files.lock() {
        Ok(last) => last.as_deref() != Some(c.job_id.as_str()),
        Err(_) => true,
    } || matches!(&ctx.store, Place::Dir(_)) && !out.join("job.json").exists();
    let staging = ctx.store.staging(
        &ctx.staging_name,
        &format!("{}-{}-{}", c.job_id, c.task.idx(), c.attempt),
    );
    let ctl = Control::default();
    let (pool, job, dir, render_ctl, task) = (
        ctx.pool.clone(),
        p.clone(),
        staging.clone(),
        ctl.clone(),
        c.task,
    );
    let t_work = std::time::Instant::now();
    let mut work = tokio::task::spawn_blocking(move || {
        let t = std::time::Instant::now();
        // what a section that was not published left (its folders alone stay)
        if !super::publish::holds_no_files(&dir) {
            let _ = std::fs::remove_dir_all(&dir);
        }
        let removed = t.elapsed().as_secs_f64();
        match task {
            Task::Section(k) => pool
                .install(|| job::render_section_to_dir(&job, k, &dir, &render_ctl, job_files))
                .map(|d| {
                    Some(SectionDone {
                        setup_seconds: d.setup_seconds + removed,
                        ..d
                    })
                }),
            Task::Finish => Ok(None),
        }
    });
    let mut renew = tokio::time::interval(q.lease() / 3);
    renew.tick().await;
    let mut stopped = None;
    let mut told = true;
    // what a renewal found: the render stops when the claim is no longer this worker's
    let on_renewal = |r: Result<Renewal, QueueError>, stopped: &mut Option<StopCause>| match r {
        Ok(Renewal::Held) => {}
        Ok(Renewal::Lost) => {
            tracing::warn!("lease lost to another claim: stopping");
            ctl.cancel.store(true, Ordering::Relaxed);
            *stopped = Some(StopCause::LeaseLost);
        }
        Ok(Renewal::JobStopped) => {
            tracing::info!("the job was stopped: stopping");
            ctl.cancel.store(true, Ordering::Relaxed);
            *stopped = Some(StopCause::JobEnded);
        }
        // the render goes on; the commit decides whether the claim still holds
        Err(e) => tracing::warn!(error = %e, "could not renew the lease"),
    };
    let mut committed = false;
    let result = loop {
        tokio::select! {
            r = &mut work => break r,
            _ = renew.tick(), if stopped.is_none() => on_renewal(q.renew(&c).await, &mut stopped),
            m = stops.recv(), if told && stopped.is_none() => match m {
                // the database says whether it is this claim's job and whether it stopped
                Ok(job) if job == c.job_id => on_renewal(q.renew(&c).await, &mut stopped),
                Ok(_) => {}
                Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {
                    on_renewal(q.renew(&c).await, &mut stopped)
                }
                Err(tokio::sync::broadcast::error::RecvError::Closed) => told = false,
            },
            _ = stop.cancelled(), if stopped.is_none() => {
                tracing::info!("stop requested: stopping the render");
                ctl.cancel.store(true, Ordering::Relaxed);
                stopped = Some(StopCause::Shutdown);
            }
        }
    };
    match result {
        // a section of a job that ended would be refused; one finished as the worker was
        // told to stop is still committed
        Ok(Ok(_)) if stopped == Some(StopCause::JobEnded) => give_back(ctx, &c, stopped).await,
        Ok(Err(JobError::Render(crate::render::RenderError::Cancelled))) if stopped.is_some() => {
            give_back(ctx, &c, stopped).await
        }
        Ok(Ok(done)) => {
            let work_ms = ms(t_work.elapsed());
            if let Some(d) = done {
                times.setup_ms = 1e3 * d.setup_seconds;
                times.render_ms = 1e3 * d.seconds;
                times.write_ms = 1e3 * d.write_seconds;
            }
            times.work_other_ms =
                (work_ms - times.setup_ms - times.render_ms - times.write_ms).max(0.0);
            let accepted = commit(ctx, &c, p, done, staging.clone(), out, &mut times).await;
            if accepted && job_files {
                if let Ok(mut last) = ctx.job_files.lock() {
                    *last = Some(c.job_id.clone());
                }
            }
            committed = accepted;
        }
        Ok(Err(e)) => {
            tracing::warn!(error = %e, "the task failed");
            report(q.fail(&c, &e.to_string(), e.is_input_error()).await);
        }
        Err(e) => {
            tracing::error!(error = %e, "the render panicked");
            report(
                q.fail(
                    &c,
                    &format!("internal error: the render panicked: {e}"),
                    false,
                )
                .await,
            );
        }
    }
    let t = std::time::Instant::now();
    // a directory store's staging folder, its section published, holds empty folders
    // alone: kept for the next section
    if !(committed && matches!(ctx.store, Place::Dir(_))) {
        let _ = tokio::task::spawn_blocking(move || std::fs::remove_dir_all(staging)).await;
    }
    times.cleanup_ms = ms(t.elapsed());
    committed.then_some(times)
}

/// After a render stopped by this worker or by its job's end: the claim given back, the
/// attempt not counted (a retry of the job claims it afresh); a lost lease is another's.
/// Prints `stopped <job> <task> attempt <n>: <why>`.
async fn give_back(ctx: &Ctx, c: &Claim, stopped: Option<StopCause>) {
    ctx.metrics.released();
    if stopped != Some(StopCause::LeaseLost) {
        match ctx.queue.release(c).await {
            Ok(true) => tracing::info!("released the claim"),
            Ok(false) => {}
            Err(e) => tracing::warn!(error = %e, "could not release: its lease will lapse"),
        }
    }
    let why = match stopped {
        Some(StopCause::JobEnded) => "the job ended",
        Some(StopCause::LeaseLost) => "the lease was lost",
        _ => "the worker is stopping",
    };
    println!(
        "stopped {} {} attempt {}: {why}",
        c.job_id, c.task, c.attempt
    );
}

/// Publishes a task's files while its commit holds the task (on a blocking thread of the
/// runtime): a section's files from `staging` into the job's folder, or the job assembled
/// (in place in a directory store; in `staging`, a local copy of the job's objects, for an
/// object store, uploading what the assembly wrote). `retry`: a try before this one lost
/// the database.
fn publish_task(
    store: &Place,
    c: &Claim,
    p: &Prepared,
    staging: &Path,
    out: &Path,
    retry: bool,
) -> Result<(), QueueError> {
    let rt = tokio::runtime::Handle::current();
    match (store, c.task) {
        // a try before this one moved every file before it lost the database: the files
        // are in place
        (Place::Dir(_), Task::Section(_)) if retry && super::publish::holds_no_files(staging) => {
            Ok(())
        }
        (Place::Dir(_), Task::Section(k)) => {
            publish(staging, out, k).map_err(|e| QueueError::Publish(JobError::Output(e)))
        }
        (Place::Dir(_), Task::Finish) => job::finish_dir(p, out).map_err(QueueError::Publish),
        // uploads overwrite whole objects: a retry uploads the same files again
        (Place::Objects(o), Task::Section(k)) => {
            let record = crate::output::report::section_record_name(k);
            Ok(rt.block_on(o.publish(staging, &c.out_key, &record))?)
        }
        (Place::Objects(o), Task::Finish) => {
            let fresh = |e| {
                QueueError::Store(super::store::StoreError::Io {
                    path: staging.to_path_buf(),
                    source: e,
                })
            };
            let _ = std::fs::remove_dir_all(staging);
            std::fs::create_dir_all(staging).map_err(fresh)?;
            let before = rt.block_on(o.fetch_all(&c.out_key, staging))?;
            job::finish_dir(p, staging).map_err(QueueError::Publish)?;
            Ok(rt.block_on(o.sync_from(staging, &c.out_key, &before))?)
        }
    }
}

/// Commits a rendered task ([`publish_task`]) while the commit holds the task; whether
/// the commit was accepted. Its times go into `times` (`publish_ms`, `commit_ms`).
async fn commit(
    ctx: &Ctx,
    c: &Claim,
    p: Arc<Prepared>,
    done: Option<SectionDone>,
    staging: PathBuf,
    out: PathBuf,
    times: &mut TaskTimes,
) -> bool {
    let t_commit = std::time::Instant::now();
    // nanoseconds the publish took, over every try
    let published = Arc::new(std::sync::atomic::AtomicU64::new(0));
    // a commit that lost the database is tried again (it is attempt-checked: a claim that
    // lapsed meanwhile is refused) for as long as the lease would have held it
    let (t0, mut backoff, mut again) = (std::time::Instant::now(), Backoff::default(), false);
    let outcome = loop {
        let (staging, out, p) = (staging.clone(), out.clone(), p.clone());
        let (store, claim, retry, took) = (ctx.store.clone(), c.clone(), again, published.clone());
        let publish = move || {
            let t = std::time::Instant::now();
            let r = publish_task(&store, &claim, &p, &staging, &out, retry);
            let nanos = u64::try_from(t.elapsed().as_nanos()).unwrap_or(u64::MAX);
            took.fetch_add(nanos, Ordering::Relaxed);
            r
        };
        match ctx.queue.commit(c, done, publish).await {
            // refused on a retry: the try before may have committed, its reply lost
            Ok(Commit::Refused) if again => match ctx.queue.committed(c).await {
                Ok(true) => break Ok(Commit::Accepted),
                Ok(false) => break Ok(Commit::Refused),
                Err(e) if e.is_transient() && t0.elapsed() < ctx.queue.lease() => {
                    tokio::time::sleep(backoff.next_wait()).await;
                }
                Err(e) => break Err(e),
            },
            Err(e) if e.is_transient() && t0.elapsed() < ctx.queue.lease() => {
                let wait = backoff.next_wait();
                tracing::warn!(error = %e, wait_s = wait.as_secs_f64(), "the commit lost the database: trying again");
                tokio::time::sleep(wait).await;
                again = true;
            }
            r => break r,
        }
    };
    times.publish_ms = published.load(Ordering::Relaxed) as f64 / 1e6;
    times.commit_ms = (ms(t_commit.elapsed()) - times.publish_ms).max(0.0);
    match outcome {
        Ok(Commit::Accepted) => {
            match done {
                Some(d) => ctx.metrics.section_done(d.seconds),
                None => ctx.metrics.assembly_done(),
            }
            tracing::info!(seconds = done.map(|d| d.seconds), "committed");
            println!("committed {} {} attempt {}", c.job_id, c.task, c.attempt);
            true
        }
        Ok(Commit::Refused) => {
            ctx.metrics.refused();
            tracing::warn!("commit refused: the claim is no longer the task's latest");
            false
        }
        Err(e) => {
            ctx.metrics.failed();
            tracing::warn!(error = %e, "the commit failed");
            let permanent = matches!(&e, QueueError::Publish(j) if j.is_input_error());
            if let Err(e) = ctx.queue.fail(c, &e.to_string(), permanent).await {
                tracing::warn!(error = %e, "could not record the failure");
            }
            false
        }
    }
}

/// `lsfm worker`: runs until SIGTERM or Ctrl-C.
pub fn run_blocking(config: WorkerConfig) -> Result<(), QueueError> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| QueueError::Internal(format!("runtime: {e}")))?;
    rt.block_on(async move {
        let stop = CancellationToken::new();
        let token = stop.clone();
        tokio::spawn(async move {
            wait_for_signal().await;
            tracing::info!("stop requested");
            token.cancel();
        });
        run(config, stop).await
    })
}

async fn wait_for_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        if let Ok(mut term) = signal(SignalKind::terminate()) {
            tokio::select! {
                _ = term.recv() => {}
                _ = tokio::signal::ctrl_c() => {}
            }
            return;
        }
    }
    let _ = tokio::signal::ctrl_c().await;
}
