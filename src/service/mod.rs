//! The network render service (`lsfm serve`): JSON jobs over HTTP, rendered on a bounded
//! pool of workers, with EXR sections, previews, spectra, a streamed tar of the stack and
//! Server-Sent Events back. By default everything is embedded: the job store is a folder on
//! local disk ([`store`]), the queue lives in memory ([`jobs`]) and is rebuilt from disk at
//! start-up. With `--queue postgres://…` a job's sections go on the shared queue instead
//! (`crate::queue`), rendered by `lsfm worker` processes into the same folder ([`remote`]).
//!
//! The renderer knows nothing of this module: a job goes through `job::prepare` and
//! `job::run_to_dir` exactly as with `lsfm render`, so the bytes are the same.
//!
//! Map: [`routes`] (the route table, handlers and the OpenAPI list), [`auth`] (bearer token),
//! [`error`] (`ApiError` → status + JSON), [`jobs`] (table, queue, state changes, events),
//! [`events`] (event payloads), [`sse`] (event streams), [`record`] (status record), [`store`] (durable folders),
//! [`worker`] (render workers), [`stack`] (tar streaming), [`metrics`] (Prometheus text),
//! [`openapi`] (api/openapi.yaml with the job spec's schemas generated: `lsfm openapi`),
//! [`retention`] (deleting finished jobs: on request and by the retention policy),
//! [`zarr_http`] (a job's OME-Zarr as a static store), [`section_pixels`] (one section's
//! plane as raw samples), [`viewer`] (the browser page at `/`, embedded).

pub mod adopt;
pub mod auth;
pub mod connections;
pub mod error;
pub mod events;
pub mod group_commit;
pub mod jobs;
pub mod metrics;
pub mod openapi;
pub mod record;
pub mod remote;
pub mod request_body;
pub mod retention;
pub mod routes;
pub mod section_pixels;
pub mod sse;
pub mod stack_tar;
pub mod store;
pub mod submission_log;
pub mod submit;
pub mod viewer;
pub mod worker;
pub mod zarr_http;

pub use error::{ApiError, ServiceError};

use crate::files::DataDir;
use crate::spec::Limits;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tokio::task::JoinHandle;
use tokio_util::sync::CancellationToken;

/// How the service runs (the `lsfm serve` flags).
#[derive(Clone, Debug)]
pub struct Config {
    pub addr: SocketAddr,
    /// The data directory: job folders under `jobs/`.
    pub data: PathBuf,
    /// Where files named by a job spec (spectra, filter curves as CSV) are looked up;
    /// paths may not leave it. Default: `DATA/files`.
    pub files: Option<PathBuf>,
    /// Jobs rendered at once (each uses all cores). 0 accepts jobs without rendering them
    /// (the benchmark's way to measure submission alone; `lsfm serve` needs at least 1).
    /// With a queue: the jobs submitted to this node that run on the queue at once; the
    /// others wait there (each node bounds its own submissions; jobs adopted from other
    /// nodes take no slot).
    pub workers: usize,
    /// Bearer token every /v1 route requires, when set.
    pub token: Option<String>,
    /// Origins whose browsers may read a job's OME-Zarr store (`*`: any); none by default.
    pub cors_origins: Vec<String>,
    /// Jobs waiting in the queue before submissions get 429.
    pub max_queued: usize,
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Size limits of a job (voxels, samples, pixels).
    pub limits: Limits,
    /// Header-read timeout and the most connections open at once.
    pub connections: connections::ConnectionLimits,
    /// How long a shutdown waits for renders to checkpoint and connections to close.
    pub shutdown_grace: Duration,
    /// Which finished jobs are deleted, and when (default: none).
    pub retention: retention::Retention,
    /// The shared queue's `postgres://` URL: jobs' sections are rendered by `lsfm worker`
    /// processes given this data directory as their store, instead of in this process.
    pub queue: Option<String>,
    /// With a queue: claims a section may have (a worker failing or vanishing each time)
    /// before it fails its job.
    pub max_attempts: u32,
    /// With a queue: where the workers put the results (`--store`: a directory or
    /// `s3://bucket/prefix`). Unset, or this data directory itself: the workers write
    /// into it. Anything else is mirrored into the data directory as sections commit.
    pub store: Option<String>,
    #[doc(hidden)]
    pub test_hooks: TestHooks,
}

/// Fault injection for the service's own tests.
#[doc(hidden)]
#[derive(Clone, Debug, Default)]
pub struct TestHooks {
    /// Panic inside the render of a job with this name.
    pub panic_on_job_named: Option<String>,
}

/// Jobs waiting in the queue, by default, before submissions get 429.
pub const DEFAULT_MAX_QUEUED: usize = 64;
/// Largest request body by default, bytes.
pub const DEFAULT_MAX_BODY_BYTES: usize = 1 << 20;
/// Claims a section may have on the shared queue, by default.
pub const DEFAULT_MAX_ATTEMPTS: u32 = 3;

impl Config {
    /// Refuses settings that would leave the server unsafe: an empty token would compare
    /// equal to an empty bearer header, or be dropped and leave every route open; either
    /// way not what the operator asked for.
    pub fn check(&self) -> Result<(), ServiceError> {
        if self.token.as_deref().is_some_and(|t| t.trim().is_empty()) {
            return Err(ServiceError::Config(
                "the token (--token or LSFM_TOKEN) is empty: give a token, or set neither to serve without authentication".into(),
            ));
        }
        if self.connections.header_timeout.is_zero() {
            return Err(ServiceError::Config(
                "--header-timeout-s must be a number of seconds > 0".into(),
            ));
        }
        if self.connections.max_connections == 0 {
            return Err(ServiceError::Config("--max-connections must be ≥ 1".into()));
        }
        if let Some(url) = &self.queue {
            crate::queue::check_url(url).map_err(|e| ServiceError::Config(e.to_string()))?;
            if self.max_attempts == 0 {
                return Err(ServiceError::Config("--max-attempts must be ≥ 1".into()));
            }
        }
        if let Some(url) = &self.store {
            crate::queue::store::StoreUrl::parse(url)
                .map_err(|e| ServiceError::Config(e.to_string()))?;
            if self.queue.is_none() {
                return Err(ServiceError::Config(
                    "--store: needs --queue (without a queue, jobs render into --data)".into(),
                ));
            }
        }
        Ok(())
    }

    pub fn new(addr: SocketAddr, data: impl Into<PathBuf>) -> Self {
        Self {
            addr,
            data: data.into(),
            files: None,
            workers: 1,
            token: None,
            cors_origins: Vec::new(),
            max_queued: DEFAULT_MAX_QUEUED,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            // half of what the machine has left: builds and the render share it
            limits: Limits {
                max_memory_bytes: crate::machine::available_memory().map_or(u64::MAX, |b| b / 2),
                ..Limits::service()
            },
            connections: connections::ConnectionLimits::default(),
            shutdown_grace: Duration::from_secs(10),
            retention: retention::Retention::default(),
            queue: None,
            max_attempts: DEFAULT_MAX_ATTEMPTS,
            store: None,
            test_hooks: TestHooks::default(),
        }
    }
}

/// What handlers and workers share.
pub struct Shared {
    pub config: Config,
    pub store: store::Store,
    pub jobs: jobs::Jobs,
    pub metrics: metrics::Metrics,
    /// Job spec files resolve here (confined: no absolute paths, no `..`).
    pub files: DataDir,
    /// The render threads (one per core, at a lower CPU priority than the API's threads).
    pub pool: rayon::ThreadPool,
    /// Submissions whose scene is being built at once (one per core): building fills the
    /// specimen grid, so a burst of large jobs must not build them all in parallel. A
    /// permit is held by the build itself, until it ends, whether the client waits or not.
    pub checking: Arc<tokio::sync::Semaphore>,
    pub shutdown: CancellationToken,
    /// Told when a job ends, so the retention policy is applied at once.
    pub retention_wake: tokio::sync::Notify,
    /// The shared queue (`--queue`); without it, jobs render on `pool`.
    pub queue: Option<crate::queue::PgQueue>,
    /// The workers' store when it is not the data directory (`--store`): each committed
    /// section's files are mirrored from it into the data directory before they are
    /// announced.
    pub results: Option<crate::queue::store::Objects>,
    /// One adoption of another node's job at a time ([`adopt`]).
    pub adopting: tokio::sync::Mutex<()>,
    /// Jobs retried here whose next follower must put them back on the shared queue
    /// (a failed or cancelled job there runs again); any other follower follows the job
    /// where it is there.
    retried: std::sync::Mutex<std::collections::HashSet<String>>,
    /// The followers of jobs adopted from the shared queue ([`remote::follow_adopted`]),
    /// awaited at the shutdown as the workers are.
    followers: std::sync::Mutex<Vec<JoinHandle<()>>>,
}

impl Shared {
    /// Marks a job retried: its next follower puts it back on the shared queue.
    pub fn retried_on_queue(&self, id: &str) {
        let mut g = self.retried.lock().unwrap_or_else(|p| p.into_inner());
        g.insert(id.to_string());
    }

    /// Whether the job was retried since its last follower (and forgets it).
    pub fn take_retried(&self, id: &str) -> bool {
        let mut g = self.retried.lock().unwrap_or_else(|p| p.into_inner());
        g.remove(id)
    }

    /// Follows a job adopted from the shared queue (held, not queued here) on a task of
    /// its own.
    fn follow_adopted(self: &Arc<Self>, id: &str) {
        let task = tokio::spawn(remote::follow_adopted(self.clone(), id.to_string()));
        let mut g = self.followers.lock().unwrap_or_else(|p| p.into_inner());
        g.retain(|t| !t.is_finished());
        g.push(task);
    }
}

/// A running service.
pub struct Server {
    addr: SocketAddr,
    shared: Arc<Shared>,
    http: JoinHandle<Result<(), ServiceError>>,
    workers: Vec<JoinHandle<()>>,
}

impl Server {
    /// The address it listens on (the real port when started on port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// A token that, when cancelled, starts the shutdown (see [`Server::shutdown`]).
    pub fn shutdown_token(&self) -> CancellationToken {
        self.shared.shutdown.clone()
    }

    /// Waits until the shutdown token is cancelled, then shuts down.
    pub async fn wait(self) -> Result<(), ServiceError> {
        self.shared.shutdown.cancelled().await;
        self.shutdown().await
    }

    /// Graceful shutdown: stop accepting, stop the renders and checkpoint their jobs as
    /// queued (finished sections are on disk; they resume on the next start), close the
    /// event streams, wait for the workers.
    pub async fn shutdown(self) -> Result<(), ServiceError> {
        let grace = self.shared.config.shutdown_grace;
        self.shared.shutdown.cancel();
        self.shared.jobs.close();
        self.shared.jobs.stop_all_running();
        let followers = std::mem::take(
            &mut *self
                .shared
                .followers
                .lock()
                .unwrap_or_else(|p| p.into_inner()),
        );
        for w in self.workers.into_iter().chain(followers) {
            if tokio::time::timeout(grace, w).await.is_err() {
                tracing::warn!("a render did not stop within the grace period");
            }
        }
        let served = match tokio::time::timeout(grace, self.http).await {
            Ok(Ok(r)) => r,
            Ok(Err(e)) => Err(ServiceError::Serve(std::io::Error::other(e))),
            Err(_) => {
                tracing::warn!("connections still open after the grace period");
                Ok(())
            }
        };
        self.shared.store.release_lock();
        served
    }
}

/// Opens the store, re-queues unfinished jobs, binds and starts serving.
pub async fn start(config: Config) -> Result<Server, ServiceError> {
    config.check()?;
    let store = store::Store::open(&config.data)?;
    let swept = store.sweep()?;
    if swept != store::SweepReport::default() {
        tracing::info!(
            temp_files = swept.temp_files,
            incomplete_folders = swept.incomplete_folders,
            deleted_folders = swept.deleted_folders,
            "removed what interrupted writes left in the store"
        );
    }
    let files_root = config
        .files
        .clone()
        .unwrap_or_else(|| config.data.join("files"));
    std::fs::create_dir_all(&files_root).map_err(|source| ServiceError::Store {
        path: files_root.clone(),
        source,
    })?;
    let jobs = jobs::Jobs::new(config.max_queued);
    let recovered = store.load_all()?;
    let unfinished = recovered.iter().filter(|r| !r.status.is_terminal()).count();
    // on the shared queue, an unfinished job adopted from another node is followed on a
    // task of its own, never started here (remote::follow_adopted)
    let mut adopted = Vec::new();
    for rec in recovered {
        let bytes = store.job_bytes(&rec.id);
        if config.queue.is_some() && rec.adopted && !rec.status.is_terminal() {
            adopted.push(rec.id.clone());
            jobs.hold(rec, bytes);
        } else {
            jobs.recover(rec, bytes);
        }
    }
    if unfinished > 0 {
        tracing::info!(unfinished, "re-queued unfinished jobs found on disk");
    }
    let queue = match &config.queue {
        Some(url) => {
            Some(crate::queue::PgQueue::connect(url, crate::queue::worker::DEFAULT_LEASE).await?)
        }
        None => None,
    };
    let results = match &config.store {
        Some(url) => results_store(url, &config.data)?,
        None => None,
    };
    let listener = tokio::net::TcpListener::bind(config.addr)
        .await
        .map_err(|source| ServiceError::Bind {
            addr: config.addr,
            source,
        })?;
    let addr = listener.local_addr().map_err(ServiceError::Serve)?;
    let workers_n = config.workers;
    let pool = render_pool().map_err(|e| ServiceError::Serve(std::io::Error::other(e)))?;
    let shared = Arc::new(Shared {
        config,
        store,
        jobs,
        metrics: metrics::Metrics::default(),
        files: DataDir::confined(files_root),
        pool,
        checking: Arc::new(tokio::sync::Semaphore::new(
            std::thread::available_parallelism().map_or(2, |n| n.get()),
        )),
        shutdown: CancellationToken::new(),
        retention_wake: tokio::sync::Notify::new(),
        queue,
        results,
        adopting: tokio::sync::Mutex::new(()),
        retried: Default::default(),
        followers: Default::default(),
    });
    let workers = (0..workers_n)
        .map(|_| tokio::spawn(worker::run(shared.clone())))
        .collect();
    for id in &adopted {
        shared.follow_adopted(id);
    }
    if shared.queue.is_some() {
        tokio::spawn(remote::watch_queue(shared.clone()));
    }
    tokio::spawn(retention::run(shared.clone()));
    let app = routes::router(shared.clone());
    let token = shared.shutdown.clone();
    let limits = shared.config.connections;
    let http = tokio::spawn(async move {
        connections::serve(listener, app, limits, token)
            .await
            .map_err(ServiceError::Serve)
    });
    tracing::info!(%addr, workers = workers_n, queue = shared.queue.is_some(), "lsfm serve listening");
    Ok(Server {
        addr,
        shared,
        http,
        workers,
    })
}

/// The store to mirror results from: none when `url` is the data directory itself (the
/// workers write into it).
fn results_store(
    url: &str,
    data: &std::path::Path,
) -> Result<Option<crate::queue::store::Objects>, ServiceError> {
    use crate::queue::store::{Objects, StoreUrl};
    let url = StoreUrl::parse(url).map_err(|e| ServiceError::Config(e.to_string()))?;
    if let Some(dir) = url.dir() {
        let same = match (dir.canonicalize(), data.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same {
            return Ok(None);
        }
    }
    Objects::open(&url)
        .map(Some)
        .map_err(|e| ServiceError::Config(e.to_string()))
}

/// Nice value of the render threads where the idle scheduling class is refused: a render
/// takes every idle cycle, but the threads that answer requests get the CPU first.
pub const RENDER_NICE: i32 = 10;

/// One render thread per core, each in Linux's idle scheduling class (`SCHED_IDLE`: it runs
/// on cycles no other thread wants, and a thread that wakes to answer a request preempts it
/// at once, so submissions stay fast while a stack renders on every core), or lowered to
/// [`RENDER_NICE`] where that is refused.
fn render_pool() -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("lsfm-render-{i}"))
        .start_handler(|_| lower_priority())
        .build()
}

#[cfg(target_os = "linux")]
fn lower_priority() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: sched_setscheduler reads `param`, which outlives the call; on Linux, pid 0
    // names the calling thread alone.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) } == 0 {
        return;
    }
    // SAFETY: setpriority only reads its integer arguments; on Linux, PRIO_PROCESS with
    // who = 0 sets the nice value of the calling thread alone.
    let r = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, RENDER_NICE) };
    if r != 0 {
        tracing::debug!("could not lower the render thread's priority");
    }
}

#[cfg(not(target_os = "linux"))]
fn lower_priority() {}

/// `lsfm serve`: runs until SIGTERM or Ctrl-C, then shuts down gracefully.
pub fn serve_blocking(config: Config) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    rt.block_on(async move {
        let server = start(config).await?;
        // the first line on stdout says where to connect (tests and scripts read it)
        println!("lsfm serve listening on http://{}", server.addr());
        let token = server.shutdown_token();
        tokio::spawn(async move {
            wait_for_signal().await;
            tracing::info!("shutdown requested: checkpointing running jobs");
            token.cancel();
        });
        server.wait().await?;
        tracing::info!("stopped");
        Ok(())
    })
}

async fn wait_for_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = term.recv() => {}
                    _ = tokio::signal::ctrl_c() => {}
                }
            }
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// `lsfm health`: GET /healthz on `addr` with a plain blocking socket (for container
/// health checks in an image without curl). True when the answer is 200.
pub fn probe_health(addr: &str, timeout: Duration) -> bool {
    use std::io::{Read, Write};
    use std::net::ToSocketAddrs;
    let Some(sa) = addr.to_socket_addrs().ok().and_then(|mut a| a.next()) else {
        return false;
    };
    let Ok(mut s) = std::net::TcpStream::connect_timeout(&sa, timeout) else {
        return false;
    };
    let _ = s.set_read_timeout(Some(timeout));
    let _ = s.set_write_timeout(Some(timeout));
    let req = format!("GET /healthz HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    if s.write_all(req.as_bytes()).is_err() {
        return false;
    }
    let mut head = [0u8; 12];
    s.read_exact(&mut head).is_ok() && head.starts_with(b"HTTP/1.1 200")
}
