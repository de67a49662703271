//! `lsfm bench-cluster`: the shared queue's benchmarks (issue 14), printed as JSON.
//!
//! - Throughput: one job of N trivial sections (a request no worker renders) claimed and
//!   committed, with a no-op publish, by C concurrent claimers on connections of their own
//!   until drained: sections per second, claim and commit latency; every section must be
//!   read back from the queue as committed exactly once, by its first attempt.
//! - Scaling: the same stack of a real job rendered by 1, then 2 (`--workers`) `lsfm worker
//!   --threads 1` subprocesses against the queue and a temporary store: wall seconds from
//!   the enqueue to the job's end, the speed-up, the sum of the sections' render seconds the
//!   queue recorded and the queue's overhead per section = (workers × wall − Σ render) /
//!   sections; the runs' outputs must be identical.
//!
//! Against `--queue` it uses that database (one with no other running jobs and no workers
//! of its own: a claim takes the oldest job's task first); with `--pg-bin` it starts a
//! throwaway cluster ([`super::pg_cluster`]) and removes it at the end.

use super::pg_cluster::{ClusterError, PgCluster};
use crate::job::SectionDone;
use crate::queue::pg::{NewJob, Start, JOBS_CHANNEL};
use crate::queue::{Commit, JobState, PgQueue, QueueError, Task};
use serde_json::{json, Value};
use sqlx::Connection;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use thiserror::Error;
use tracing::Instrument;

/// The issue's targets, reported beside the figures.
const TARGET_SECTIONS_PER_SECOND: f64 = 1000.0;
const TARGET_CLAIM_P99_MS: f64 = 20.0;
const TARGET_SPEEDUP: f64 = 1.8;
const TARGET_OVERHEAD_MS_PER_SECTION: f64 = 5.0;

/// Most claimers (each holds a connection; the throwaway cluster allows 100).
pub const MAX_CLAIMERS: usize = 64;
/// Most trivial sections in the throughput job.
pub const MAX_SECTIONS: usize = 1_000_000;
/// Most workers in one scaling run.
pub const MAX_WORKERS: usize = 16;

/// The lease of the benchmark's own claims (they never need renewing).
const LEASE: Duration = Duration::from_secs(30);
/// How long one part may take before the benchmark gives up.
const PART_LIMIT: Duration = Duration::from_secs(1800);
/// How long a worker subprocess may take to say it is ready.
const READY_LIMIT: Duration = Duration::from_secs(60);

/// What `lsfm bench-cluster` measures (its flags).
#[derive(Clone, Debug)]
pub struct Options {
    /// The queue's `postgres://` URL; `None` with `pg_bin`.
    pub queue: Option<String>,
    /// PostgreSQL's server binaries, for a throwaway cluster instead of `queue`.
    pub pg_bin: Option<PathBuf>,
    pub sections: usize,
    pub claimers: usize,
    /// A job file for the scaling part; `None`: the embedded scene.
    pub stack: Option<PathBuf>,
    /// Sections of the embedded scene's stack.
    pub stack_sections: usize,
    /// The number of workers of each scaling run, in order.
    pub workers: Vec<usize>,
}

/// Why the benchmark could not run or its verification failed.
#[derive(Debug, Error)]
pub enum BenchClusterError {
    /// A flag out of range (exit 2).
    #[error("{0}")]
    Flag(String),
    /// The `--stack` job is not valid (exit 2): every issue with its JSON path.
    #[error("--stack {path} is not a valid job:\n{issues}")]
    Stack { path: String, issues: String },
    #[error(transparent)]
    Cluster(#[from] ClusterError),
    #[error(transparent)]
    Queue(#[from] QueueError),
    #[error("{what}: {source}")]
    Io {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// A worker subprocess failed to start, or exited before its job was done.
    #[error("worker: {0}")]
    Worker(String),
    /// What was read back contradicts what the benchmark did (exit 1).
    #[error("verification failed: {0}")]
    Verify(String),
}

impl BenchClusterError {
    /// The process's exit status: 2 for a bad flag or job, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            BenchClusterError::Flag(_)
            | BenchClusterError::Stack { .. }
            | BenchClusterError::Cluster(ClusterError::NoBinaries { .. })
            | BenchClusterError::Queue(QueueError::Url(_)) => 2,
            _ => 1,
        }
    }
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> BenchClusterError {
    let what = what.into();
    move |source| BenchClusterError::Io { what, source }
}

/// Parses `--workers 1,2`: a comma-separated list of counts within 1–[`MAX_WORKERS`].
pub fn parse_workers(s: &str) -> Result<Vec<usize>, String> {
    let bad = || {
        format!("must be a comma-separated list of worker counts within 1–{MAX_WORKERS}, got {s:?}")
    };
    let v: Vec<usize> = s
        .split(',')
        .map(|p| p.trim().parse::<usize>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if v.is_empty() || v.iter().any(|&n| n == 0 || n > MAX_WORKERS) {
        return Err(bad());
    }
    Ok(v)
}

impl Options {
    /// Checks the flags' ranges.
    pub fn check(&self) -> Result<(), BenchClusterError> {
        let flag = |m: String| Err(BenchClusterError::Flag(m));
        if !(1..=MAX_SECTIONS).contains(&self.sections) {
            return flag(format!(
                "--sections: must be within 1–{MAX_SECTIONS}, got {}",
                self.sections
            ));
        }
        if !(1..=MAX_CLAIMERS).contains(&self.claimers) {
            return flag(format!(
                "--claimers: must be within 1–{MAX_CLAIMERS}, got {}",
                self.claimers
            ));
        }
        let max_stack = crate::spec::Limits::local().max_sections as usize;
        if !(1..=max_stack).contains(&self.stack_sections) {
            return flag(format!(
                "--stack-sections: must be within 1–{max_stack}, got {}",
                self.stack_sections
            ));
        }
        if self.workers.is_empty() || self.workers.iter().any(|&n| n == 0 || n > MAX_WORKERS) {
            return flag(format!(
                "--workers: each must be within 1–{MAX_WORKERS}, got {:?}",
                self.workers
            ));
        }
        match (&self.queue, &self.pg_bin) {
            (Some(q), None) => crate::queue::check_url(q)?,
            (None, Some(_)) => {}
            _ => return flag("give one of --queue URL or --pg-bin DIR".into()),
        }
        Ok(())
    }
}

/// The embedded scene of the scaling part: beads and a sphere in a small block, one
/// channel, 64 × 64 pixels: a section renders in a few tenths of a second on one thread
/// (what matters is the ratio of the runs, not the section).
fn embedded_stack(sections: usize) -> String {
    json!({
        "version": 1, "name": "bench-cluster", "seed": 14,
        "specimen": { "voxel_size_um": 0.5, "size_um": [60, 60, 30],
            "objects": [
                { "type": "beads", "count": 200, "radius_um": 0.2, "dye": "EGFP", "concentration_uM": 100.0, "seed": 3 },
                { "type": "sphere", "center_um": [8, -5, 0], "radius_um": 6, "dye": "EGFP", "concentration_uM": 2.0 }
            ] },
        "sheet": { "profile": "gaussian", "thickness_um": 4.0 },
        "objective": { "na": 0.5, "immersion_index": 1.33, "magnification": 20,
                       "pixel_pitch_um": 6.5, "pixels": [64, 64] },
        "channels": [ { "name": "GFP", "excitation_nm": 488, "power_w": 0.01,
                        "filter": { "bandpass_nm": [525, 50] } } ],
        "exposure_s": 0.01,
        "stack": { "start_um": -10.0, "step_um": 20.0 / sections as f64, "count": sections },
        "sampling": { "samples_per_pixel": 64 }
    })
    .to_string()
}

/// The nearest-rank percentile of sorted values.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn latency_json(mut ms: Vec<f64>) -> Value {
    ms.sort_by(f64::total_cmp);
    json!({
        "count": ms.len(),
        "p50_ms": percentile(&ms, 50.0),
        "p99_ms": percentile(&ms, 99.0),
        "max_ms": ms.last(),
    })
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// A name unique to this run, for the benchmark's job ids and out keys.
fn run_tag() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("bench-cluster-{}-{nanos:x}", std::process::id())
}

/// What one claimer did.
#[derive(Default)]
struct ClaimerLog {
    claim_ms: Vec<f64>,
    commit_ms: Vec<f64>,
    /// Claims that found nothing (every remaining task held by another claimer).
    empty_claims: usize,
    /// The sections whose commits were accepted.
    committed: Vec<usize>,
    finished: bool,
    refused: usize,
}

/// Claims and commits the job's tasks until all `sections` and the assembly are
/// committed (`done` counts them over every claimer) or another claimer failed (`stop`).
async fn claimer(
    q: PgQueue,
    name: String,
    job: String,
    sections: usize,
    done: Arc<AtomicUsize>,
    stop: Arc<AtomicBool>,
) -> Result<ClaimerLog, BenchClusterError> {
    let r = claim_until_drained(&q, &name, &job, sections, &done, &stop).await;
    if r.is_err() {
        stop.store(true, Ordering::Release);
    }
    r
}

async fn claim_until_drained(
    q: &PgQueue,
    name: &str,
    job: &str,
    sections: usize,
    done: &AtomicUsize,
    stop: &AtomicBool,
) -> Result<ClaimerLog, BenchClusterError> {
    let mut log = ClaimerLog::default();
    let t0 = Instant::now();
    while done.load(Ordering::Acquire) <= sections {
        if stop.load(Ordering::Acquire) {
            // another claimer's error is the cause, reported by it
            break;
        }
        if t0.elapsed() > PART_LIMIT {
            return Err(BenchClusterError::Verify(format!(
                "the queue was not drained in {} s",
                PART_LIMIT.as_secs()
            )));
        }
        let t = Instant::now();
        let claim = q.claim(name).await?;
        let claim_ms = ms_since(t);
        let Some(c) = claim else {
            log.empty_claims += 1;
            tokio::time::sleep(Duration::from_millis(1)).await;
            continue;
        };
        if c.job_id != job {
            // another job's task: give it back untouched and stop
            q.release(&c).await?;
            return Err(BenchClusterError::Flag(format!(
                "--queue: the queue holds another running job ({}): benchmark on a database of its own",
                c.job_id
            )));
        }
        log.claim_ms.push(claim_ms);
        let section = match c.task {
            Task::Section(k) => Some((k, SectionDone::default())),
            Task::Finish => None,
        };
        let t = Instant::now();
        let r = q.commit(&c, section.map(|(_, d)| d), || Ok(())).await?;
        log.commit_ms.push(ms_since(t));
        match r {
            Commit::Accepted => {
                match section {
                    Some((k, _)) => log.committed.push(k),
                    None => log.finished = true,
                }
                done.fetch_add(1, Ordering::AcqRel);
            }
            Commit::Refused => log.refused += 1,
        }
    }
    Ok(log)
}

/// The throughput part.
async fn throughput(url: &str, o: &Options, tag: &str) -> Result<Value, BenchClusterError> {
    let admin = PgQueue::connect(url, LEASE).await?;
    let id = format!("{tag}-throughput");
    let request = json!({ "bench": "claim + commit only: never rendered" }).to_string();
    // every claimer on a connection of its own, made before the clock starts
    let mut queues = Vec::with_capacity(o.claimers);
    for _ in 0..o.claimers {
        queues.push(PgQueue::connect(url, LEASE).await?);
    }
    let t = Instant::now();
    admin
        .enqueue(
            &NewJob {
                id: &id,
                name: "bench-cluster-throughput",
                request: &request,
                out_key: &format!("{tag}/throughput"),
                sections: o.sections,
                max_attempts: 1,
            },
            Start::Fresh,
        )
        .await?;
    let enqueue_s = t.elapsed().as_secs_f64();
    let done = Arc::new(AtomicUsize::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let t0 = Instant::now();
    let tasks: Vec<_> = queues
        .into_iter()
        .enumerate()
        .map(|(i, q)| {
            tokio::spawn(claimer(
                q,
                format!("{tag}-claimer-{i}"),
                id.clone(),
                o.sections,
                done.clone(),
                stop.clone(),
            ))
        })
        .collect();
    let mut logs = Vec::with_capacity(tasks.len());
    let mut failed = None;
    for t in tasks {
        match t.await {
            Ok(Ok(log)) => logs.push(log),
            Ok(Err(e)) => failed = failed.or(Some(e)),
            Err(e) => {
                failed = failed.or(Some(BenchClusterError::Verify(format!(
                    "a claimer panicked: {e}"
                ))))
            }
        }
    }
    if let Some(e) = failed {
        // nothing of it is left running on the queue
        let _ = admin.cancel(&id).await;
        return Err(e);
    }
    let wall = t0.elapsed().as_secs_f64();

    // every section committed exactly once: by the claimers' own account and the queue's
    let mut mine: Vec<usize> = logs
        .iter()
        .flat_map(|l| l.committed.iter().copied())
        .collect();
    mine.sort_unstable();
    let refused: usize = logs.iter().map(|l| l.refused).sum();
    let finished = logs.iter().filter(|l| l.finished).count();
    let expected: Vec<usize> = (0..o.sections).collect();
    if mine != expected || refused != 0 || finished != 1 {
        return Err(BenchClusterError::Verify(format!(
            "the claimers committed {} sections ({} distinct) of {}, {refused} commits were refused, the assembly {finished} times",
            mine.len(),
            {
                let mut d = mine.clone();
                d.dedup();
                d.len()
            },
            o.sections
        )));
    }
    let progress = admin
        .progress(&id)
        .await?
        .ok_or_else(|| BenchClusterError::Verify(format!("job {id} is not on the queue")))?;
    let read_back: Vec<usize> = progress.done.iter().map(|d| d.index).collect();
    let first_attempts = progress.done.iter().all(|d| d.attempt == 1);
    if progress.state != JobState::Done || read_back != expected || !first_attempts {
        return Err(BenchClusterError::Verify(format!(
            "the queue reads back job {id} as {:?} with {} sections done{}",
            progress.state,
            read_back.len(),
            if first_attempts {
                ""
            } else {
                ", some by a second attempt"
            }
        )));
    }

    let claim = latency_json(logs.iter().flat_map(|l| l.claim_ms.clone()).collect());
    let commit = latency_json(logs.iter().flat_map(|l| l.commit_ms.clone()).collect());
    let rate = o.sections as f64 / wall;
    let meets = rate >= TARGET_SECTIONS_PER_SECOND
        && claim["p99_ms"]
            .as_f64()
            .is_some_and(|p| p < TARGET_CLAIM_P99_MS);
    Ok(json!({
        "job": id,
        "sections": o.sections,
        "claimers": o.claimers,
        "enqueue_seconds": enqueue_s,
        "wall_seconds": wall,
        "sections_per_second": rate,
        "claim_latency": claim,
        "commit_latency": commit,
        "empty_claims": logs.iter().map(|l| l.empty_claims).sum::<usize>(),
        "verified": {
            "sections_committed": read_back.len(),
            "each_exactly_once": true,
            "all_first_attempt": true,
            "job_state": "done",
        },
        "target_sections_per_second": TARGET_SECTIONS_PER_SECOND,
        "target_claim_p99_ms": TARGET_CLAIM_P99_MS,
        "meets_targets": meets,
    }))
}

/// `lsfm worker` subprocesses, stopped (SIGTERM, then SIGKILL after 10 s) when dropped;
/// their stdout lines are collected, their stderr (logs) goes to a file each.
struct Workers {
    children: Vec<WorkerProc>,
}

/// One worker subprocess: its stdout lines so far and its log file.
struct WorkerProc {
    child: Child,
    lines: Arc<Mutex<Vec<String>>>,
    log: PathBuf,
    /// The thread reading its stdout (done once the worker exits).
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Workers {
    fn spawn(
        n: usize,
        url: &str,
        store: &Path,
        files: &Path,
        logs: &Path,
    ) -> Result<Self, BenchClusterError> {
        let exe = std::env::current_exe().map_err(io("finding lsfm's own executable"))?;
        let mut w = Workers {
            children: Vec::with_capacity(n),
        };
        for i in 0..n {
            let log = logs.join(format!("worker-{n}-{i}.log"));
            let stderr =
                std::fs::File::create(&log).map_err(io(format!("creating {}", log.display())))?;
            let mut child = Command::new(&exe)
                .arg("worker")
                .arg("--queue")
                .arg(url)
                .arg("--store")
                .arg(store)
                .arg("--files")
                .arg(files)
                .args(["--threads", "1"])
                .stdin(Stdio::null())
                .stdout(Stdio::piped())
                .stderr(stderr)
                .spawn()
                .map_err(io(format!("starting {} worker", exe.display())))?;
            let lines = Arc::new(Mutex::new(Vec::new()));
            let mut reader = None;
            if let Some(out) = child.stdout.take() {
                let sink = lines.clone();
                reader = Some(std::thread::spawn(move || {
                    use std::io::BufRead;
                    for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                        if let Ok(mut s) = sink.lock() {
                            s.push(line);
                        }
                    }
                }));
            }
            w.children.push(WorkerProc {
                child,
                lines,
                log,
                reader,
            });
        }
        Ok(w)
    }

    /// An error if a worker has exited.
    fn alive(&mut self) -> Result<(), BenchClusterError> {
        for WorkerProc {
            child, lines, log, ..
        } in &mut self.children
        {
            if let Ok(Some(st)) = child.try_wait() {
                let said = lines.lock().map(|l| l.join("\n")).unwrap_or_default();
                let logged = std::fs::read_to_string(&*log).unwrap_or_default();
                let tail: Vec<&str> = logged.lines().rev().take(20).collect();
                let tail: Vec<&str> = tail.into_iter().rev().collect();
                return Err(BenchClusterError::Worker(format!(
                    "a worker exited ({st}): {said}\n{}",
                    tail.join("\n")
                )));
            }
        }
        Ok(())
    }

    /// Waits until every worker printed its `ready` line.
    async fn ready(&mut self) -> Result<(), BenchClusterError> {
        let t0 = Instant::now();
        loop {
            self.alive()?;
            let ready = self.children.iter().all(|w| {
                w.lines.lock().is_ok_and(|l| {
                    l.iter()
                        .any(|s| s.starts_with("lsfm worker ") && s.contains(" ready"))
                })
            });
            if ready {
                return Ok(());
            }
            if t0.elapsed() > READY_LIMIT {
                return Err(BenchClusterError::Worker(format!(
                    "not ready within {} s",
                    READY_LIMIT.as_secs()
                )));
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
}

impl Workers {
    /// Stops the workers and returns the lines each printed.
    fn stop(mut self) -> Vec<Vec<String>> {
        self.terminate();
        let mut all = Vec::new();
        for w in &mut self.children {
            if let Some(r) = w.reader.take() {
                let _ = r.join();
            }
            all.push(w.lines.lock().map(|l| l.clone()).unwrap_or_default());
        }
        all
    }

    /// SIGTERM, then SIGKILL after 10 s; each reaped.
    fn terminate(&mut self) {
        for w in &mut self.children {
            if let Ok(pid) = i32::try_from(w.child.id()) {
                // SAFETY: kill(2) on our own child's pid (not yet reaped: still ours)
                unsafe {
                    libc::kill(pid, libc::SIGTERM);
                }
            }
        }
        let t0 = Instant::now();
        for w in &mut self.children {
            while matches!(w.child.try_wait(), Ok(None)) && t0.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(10));
            }
            let _ = w.child.kill();
            let _ = w.child.wait();
        }
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        self.terminate();
    }
}

/// The phases of a worker's `timings` lines (src/queue/worker.rs, `TaskTimes`), in the
/// order a task goes through them.
const PHASES: [&str; 10] = [
    "idle",
    "claim",
    "prepare",
    "setup",
    "render",
    "write",
    "work_other",
    "publish",
    "commit",
    "cleanup",
];

/// Where the workers' time went in job `id`, from their `timings` lines: each phase's
/// milliseconds per section over the sections, the assembly's phases, and what the
/// workers spent outside any task they committed (`unaccounted`: from the enqueue to
/// their first claim, the tail with one worker left, the wait for the job's end to be
/// seen), all of it adding up to `workers × wall` per section. `lines`: each worker's.
fn breakdown(lines: &[Vec<String>], id: &str, workers: usize, wall: f64, sections: usize) -> Value {
    let mut sums = BTreeMap::<&str, f64>::new();
    let mut assembly = serde_json::Map::new();
    let (mut totals, mut tasks) = (0.0, 0);
    for worker in lines {
        let timed = worker.iter().filter_map(|l| {
            l.strip_prefix("timings ")
                .and_then(|j| serde_json::from_str::<Value>(j).ok())
                .filter(|v| v["job"].as_str() == Some(id))
        });
        for (i, mut v) in timed.enumerate() {
            // a worker's first wait began before the job was put on the queue
            if i == 0 {
                v["idle_ms"] = json!(0.0);
            }
            tasks += 1;
            let idle = v["idle_ms"].as_f64().unwrap_or(0.0);
            totals += v["total_ms"].as_f64().unwrap_or(0.0) + idle;
            let section = v["task"].as_str().is_some_and(|t| t.starts_with("section"));
            for p in PHASES {
                let ms = v[format!("{p}_ms")].as_f64().unwrap_or(0.0);
                if section {
                    *sums.entry(p).or_default() += ms;
                } else {
                    assembly.insert(format!("{p}_ms"), json!(ms));
                }
            }
        }
    }
    let n = sections as f64;
    let mut per_section: serde_json::Map<String, Value> = sums
        .into_iter()
        .map(|(p, ms)| (format!("{p}_ms"), json!(ms / n)))
        .collect();
    let assembly_ms: f64 = assembly.values().filter_map(Value::as_f64).sum();
    per_section.insert("assembly_ms".into(), json!(assembly_ms / n));
    per_section.insert(
        "unaccounted_ms".into(),
        json!((workers as f64 * wall * 1e3 - totals) / n),
    );
    json!({
        "tasks_timed": tasks,
        "ms_per_section": per_section,
        "assembly_ms": assembly,
    })
}

/// Every file under `dir`, by its path relative to `dir`.
fn files_under(dir: &Path) -> Result<BTreeMap<String, Vec<u8>>, BenchClusterError> {
    fn walk(
        root: &Path,
        dir: &Path,
        out: &mut BTreeMap<String, Vec<u8>>,
    ) -> Result<(), BenchClusterError> {
        for e in std::fs::read_dir(dir).map_err(io(format!("reading {}", dir.display())))? {
            let p = e.map_err(io(format!("reading {}", dir.display())))?.path();
            if p.is_dir() {
                walk(root, &p, out)?;
            } else {
                let rel = p
                    .strip_prefix(root)
                    .unwrap_or(&p)
                    .to_string_lossy()
                    .into_owned();
                let bytes = std::fs::read(&p).map_err(io(format!("reading {}", p.display())))?;
                out.insert(rel, bytes);
            }
        }
        Ok(())
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out)?;
    Ok(out)
}

/// A JSON document without its timings (the only values that differ between two runs).
fn untimed(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| k != "seconds" && k != "samples_per_second")
                .map(|(k, v)| (k, untimed(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(untimed).collect()),
        other => other,
    }
}

/// Compares two runs' outputs: every file byte for byte, but summary.json and the section
/// records, which must be equal but for their timings. Returns how many files were
/// compared.
fn same_outputs(a: &Path, b: &Path) -> Result<usize, BenchClusterError> {
    let (fa, fb) = (files_under(a)?, files_under(b)?);
    if !fa.keys().eq(fb.keys()) {
        return Err(BenchClusterError::Verify(format!(
            "the runs wrote different files: {:?} and {:?}",
            fa.keys().collect::<Vec<_>>(),
            fb.keys().collect::<Vec<_>>()
        )));
    }
    for (name, bytes) in &fa {
        let other = &fb[name];
        let timed = name == "summary.json"
            || name
                .rsplit('/')
                .next()
                .is_some_and(|f| f.starts_with(".section-"));
        let same = if timed {
            let parse = |b: &[u8]| serde_json::from_slice::<Value>(b).ok().map(untimed);
            parse(bytes).is_some() && parse(bytes) == parse(other)
        } else {
            bytes == other
        };
        if !same {
            return Err(BenchClusterError::Verify(format!(
                "{name} differs between {} and {}",
                a.display(),
                b.display()
            )));
        }
    }
    if !fa.keys().any(|k| k.ends_with(".exr")) {
        return Err(BenchClusterError::Verify(format!(
            "no section was written under {}",
            a.display()
        )));
    }
    Ok(fa.len())
}

/// Wall seconds of `lsfm render JOB --out DIR --threads 1` (this binary), the baseline
/// the workers' runs are compared with: the same preparation, encoding and assembly, no
/// queue.
async fn render_seconds(job: &Path, out: &Path) -> Result<f64, BenchClusterError> {
    let exe = std::env::current_exe().map_err(io("finding lsfm's own executable"))?;
    let mut c = Command::new(exe);
    c.arg("render")
        .arg(job)
        .arg("--out")
        .arg(out)
        .args(["--threads", "1"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let t0 = Instant::now();
    let o = tokio::task::spawn_blocking(move || c.output())
        .await
        .map_err(|e| BenchClusterError::Worker(format!("lsfm render: {e}")))?
        .map_err(io("running lsfm render"))?;
    let wall = t0.elapsed().as_secs_f64();
    if !o.status.success() {
        return Err(BenchClusterError::Worker(format!(
            "lsfm render {} failed ({}): {}",
            job.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr)
        )));
    }
    Ok(wall)
}

/// The stack job of the scaling part and where its workers read the files it names.
struct Stack {
    request: String,
    sections: usize,
    files: PathBuf,
    store: PathBuf,
    /// Where the workers' logs go.
    logs: PathBuf,
}

/// One scaling run: `workers` workers render the stack as job `id`; returns its figures.
async fn scaling_run(
    url: &str,
    admin: &PgQueue,
    stack: &Stack,
    workers: usize,
    id: &str,
    out_key: &str,
) -> Result<Value, BenchClusterError> {
    let (request, sections) = (stack.request.as_str(), stack.sections);
    let mut procs = Workers::spawn(workers, url, &stack.store, &stack.files, &stack.logs)?;
    procs.ready().await?;
    let mut events = admin.wakeups(JOBS_CHANNEL).await?;
    let t0 = Instant::now();
    admin
        .enqueue(
            &NewJob {
                id,
                name: "bench-cluster-stack",
                request,
                out_key,
                sections,
                max_attempts: 3,
            },
            Start::Fresh,
        )
        .await?;
    let progress = loop {
        events.wait(Duration::from_millis(250)).await;
        let p = admin
            .progress(id)
            .await?
            .ok_or_else(|| BenchClusterError::Verify(format!("job {id} is not on the queue")))?;
        match p.state {
            JobState::Done => break p,
            JobState::Running => {}
            s => {
                return Err(BenchClusterError::Worker(format!(
                    "job {id} ended {s:?}: {}",
                    p.error.unwrap_or_default()
                )))
            }
        }
        procs.alive()?;
        if t0.elapsed() > PART_LIMIT {
            return Err(BenchClusterError::Worker(format!(
                "job {id} not done in {} s",
                PART_LIMIT.as_secs()
            )));
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    let lines = procs.stop();
    if progress.done.len() != sections {
        return Err(BenchClusterError::Verify(format!(
            "job {id} is done with {} of {sections} sections",
            progress.done.len()
        )));
    }
    let render: f64 = progress.done.iter().map(|d| d.seconds).sum();
    let n = sections as f64;
    Ok(json!({
        "job": id,
        "workers": workers,
        "threads_per_worker": 1,
        "sections": sections,
        "wall_seconds": wall,
        "render_seconds": render,
        "render_seconds_per_section": render / n,
        "overhead_ms_per_section": 1e3 * (workers as f64 * wall - render) / n,
        "retried_sections": progress.done.iter().filter(|d| d.attempt > 1).count(),
        "breakdown": breakdown(&lines, id, workers, wall, sections),
    }))
}

/// The scaling part.
async fn scaling(
    url: &str,
    o: &Options,
    tag: &str,
    root: &Path,
) -> Result<Value, BenchClusterError> {
    let (request, files, scene, job_file) = match &o.stack {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).map_err(io(format!("--stack {}", p.display())))?;
            // files the job names resolve against its directory, as with `lsfm render`
            let dir = p
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
            let dir = std::fs::canonicalize(&dir).map_err(io(format!("{}", dir.display())))?;
            (text, dir, p.display().to_string(), p.clone())
        }
        None => {
            let text = embedded_stack(o.stack_sections);
            let path = root.join("stack.json");
            std::fs::write(&path, &text).map_err(io(format!("writing {}", path.display())))?;
            (
                text,
                root.join("files"),
                "embedded (64 × 64 px, 64 samples per pixel, one channel)".to_string(),
                path,
            )
        }
    };
    let spec = crate::spec::load(&request, &crate::spec::Limits::local()).map_err(|e| {
        BenchClusterError::Stack {
            path: scene.clone(),
            issues: e
                .issues()
                .iter()
                .map(|i| format!("  {i}"))
                .collect::<Vec<_>>()
                .join("\n"),
        }
    })?;
    std::fs::create_dir_all(&files).map_err(io(format!("creating {}", files.display())))?;
    let store = root.join("store");
    std::fs::create_dir_all(&store).map_err(io(format!("creating {}", store.display())))?;
    let stack = Stack {
        sections: spec.stack.positions().len(),
        request,
        files,
        store,
        logs: root.to_path_buf(),
    };
    eprintln!(
        "bench-cluster: the {}-section stack with lsfm render --threads 1…",
        stack.sections
    );
    let baseline_dir = root.join("render");
    let baseline = render_seconds(&job_file, &baseline_dir).await?;
    eprintln!("bench-cluster:   {baseline:.2} s wall");
    let admin = PgQueue::connect(url, LEASE).await?;
    let mut runs = Vec::with_capacity(o.workers.len());
    let mut outs = Vec::with_capacity(o.workers.len());
    for (i, &w) in o.workers.iter().enumerate() {
        let id = format!("{tag}-stack-{i}-w{w}");
        let out_key = format!("{tag}-stack-{i}-w{w}");
        eprintln!(
            "bench-cluster: the {}-section stack with {w} worker(s)…",
            stack.sections
        );
        let run = scaling_run(url, &admin, &stack, w, &id, &out_key)
            .instrument(tracing::info_span!("scaling", job = %id, workers = w))
            .await;
        let run = match run {
            Ok(r) => r,
            Err(e) => {
                // a job that is done stays done; a running one is stopped
                let _ = admin.cancel(&id).await;
                return Err(e);
            }
        };
        eprintln!(
            "bench-cluster:   {:.2} s wall, {:.2} s rendering",
            run["wall_seconds"].as_f64().unwrap_or(f64::NAN),
            run["render_seconds"].as_f64().unwrap_or(f64::NAN)
        );
        runs.push(run);
        outs.push(stack.store.join(&out_key));
    }
    let mut compared = 0;
    for run in &outs {
        compared = same_outputs(&baseline_dir, run)?;
    }
    let n = stack.sections as f64;
    for r in &mut runs {
        let w = r["workers"].as_f64().unwrap_or(f64::NAN);
        let wall = r["wall_seconds"].as_f64().unwrap_or(f64::NAN);
        r["overhead_vs_render_ms_per_section"] = json!(1e3 * (w * wall - baseline) / n);
    }
    let wall = |r: &Value| r["wall_seconds"].as_f64().unwrap_or(f64::NAN);
    let first = runs.first().map_or(f64::NAN, wall);
    for r in &mut runs {
        r["speedup"] = json!(first / wall(r));
    }
    let speedup = runs.last().map_or(f64::NAN, |r| first / wall(r));
    let most = |key: &str| {
        runs.iter()
            .filter_map(|r| r[key].as_f64())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let overhead = most("overhead_ms_per_section");
    let over_render = most("overhead_vs_render_ms_per_section");
    Ok(json!({
        "scene": scene,
        "runs": runs,
        "speedup": speedup,
        "speedup_of": format!(
            "{} against {} workers",
            o.workers.last().copied().unwrap_or(0),
            o.workers.first().copied().unwrap_or(0)
        ),
        "identical_outputs": true,
        "files_compared": compared,
        "render_baseline": { "command": "lsfm render --threads 1", "wall_seconds": baseline },
        "max_overhead_ms_per_section": overhead,
        "max_overhead_vs_render_ms_per_section": over_render,
        "target_speedup": TARGET_SPEEDUP,
        "target_overhead_ms_per_section": TARGET_OVERHEAD_MS_PER_SECTION,
        "meets_targets": speedup >= TARGET_SPEEDUP && over_render < TARGET_OVERHEAD_MS_PER_SECTION,
    }))
}

/// The database's version and durability settings (they bound a commit's latency).
async fn server_settings(url: &str) -> Result<Value, BenchClusterError> {
    let options = crate::queue::pg::connect_options(url)?;
    let mut c = sqlx::PgConnection::connect_with(&options)
        .await
        .map_err(QueueError::Connect)?;
    let mut out = serde_json::Map::new();
    for name in ["server_version", "fsync", "synchronous_commit"] {
        let v: String = sqlx::query_scalar(&format!("SHOW {name}"))
            .fetch_one(&mut c)
            .await
            .map_err(QueueError::Db)?;
        out.insert(name.into(), json!(v));
    }
    let _ = c.close().await;
    Ok(Value::Object(out))
}

/// Runs both parts against the queue (or a throwaway cluster) and returns the report.
pub fn run(o: &Options) -> Result<Value, BenchClusterError> {
    o.check()?;
    let cluster = match &o.pg_bin {
        Some(bin) => {
            eprintln!("bench-cluster: starting a throwaway PostgreSQL cluster…");
            Some(PgCluster::start(bin)?)
        }
        None => None,
    };
    let (url, database) = match (&cluster, &o.queue) {
        (Some(c), _) => (c.url.clone(), "throwaway cluster (--pg-bin)".to_string()),
        (None, Some(q)) => (q.clone(), crate::queue::redact(q)),
        (None, None) => return Err(BenchClusterError::Flag("give --queue or --pg-bin".into())),
    };
    let tag = run_tag();
    let root = std::env::temp_dir().join(&tag);
    std::fs::create_dir_all(&root).map_err(io(format!("creating {}", root.display())))?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(io("starting the runtime"))?;
    let result = rt.block_on(async {
        let settings = server_settings(&url).await?;
        eprintln!(
            "bench-cluster: throughput, {} sections by {} claimers…",
            o.sections, o.claimers
        );
        let thr = throughput(&url, o, &tag)
            .instrument(tracing::info_span!(
                "throughput",
                sections = o.sections,
                claimers = o.claimers
            ))
            .await?;
        let scl = scaling(&url, o, &tag, &root).await?;
        let mut machine = super::bench::machine();
        machine["cores"] = json!(std::thread::available_parallelism().map_or(0, |n| n.get()));
        machine["profile"] = json!(if cfg!(debug_assertions) {
            "dev (opt-level 2, deps 3)"
        } else {
            "release"
        });
        Ok::<_, BenchClusterError>(json!({
            "machine": machine,
            "database": { "url": database, "settings": settings },
            "throughput": thr,
            "scaling": scl,
        }))
    });
    let _ = std::fs::remove_dir_all(&root);
    drop(cluster);
    result
}

/// The report for a reader.
pub fn text(v: &Value) -> String {
    let f = |p: &Value| p.as_f64().unwrap_or(f64::NAN);
    let t = &v["throughput"];
    let s = &v["scaling"];
    let mut out = format!(
        "lsfm bench-cluster on {} ({}; {} build), PostgreSQL {} (fsync {}, synchronous_commit {})\n",
        v["machine"]["description"].as_str().unwrap_or(""),
        v["machine"]["cpu_model"].as_str().unwrap_or(""),
        v["machine"]["profile"].as_str().unwrap_or(""),
        v["database"]["settings"]["server_version"].as_str().unwrap_or("?"),
        v["database"]["settings"]["fsync"].as_str().unwrap_or("?"),
        v["database"]["settings"]["synchronous_commit"].as_str().unwrap_or("?"),
    );
    out += &format!(
        "throughput: {} trivial sections by {} claimers in {:.2} s: {:.0} sections/s (target ≥ {:.0})\n  \
         claim p50 {:.2} ms, p99 {:.2} ms (target < {:.0}), max {:.2} ms; commit p50 {:.2} ms, p99 {:.2} ms\n  \
         every section committed exactly once (read back from the queue)\n",
        t["sections"],
        t["claimers"],
        f(&t["wall_seconds"]),
        f(&t["sections_per_second"]),
        f(&t["target_sections_per_second"]),
        f(&t["claim_latency"]["p50_ms"]),
        f(&t["claim_latency"]["p99_ms"]),
        f(&t["target_claim_p99_ms"]),
        f(&t["claim_latency"]["max_ms"]),
        f(&t["commit_latency"]["p50_ms"]),
        f(&t["commit_latency"]["p99_ms"]),
    );
    out += &format!(
        "scaling: {}; lsfm render --threads 1: {:.2} s\n",
        s["scene"].as_str().unwrap_or(""),
        f(&s["render_baseline"]["wall_seconds"])
    );
    for r in s["runs"].as_array().into_iter().flatten() {
        out += &format!(
            "  {} worker(s) × 1 thread: {} sections in {:.2} s wall, Σ render {:.2} s ({:.3} s/section), overhead {:.1} ms/section ({:.1} over lsfm render), speed-up {:.2}×\n",
            r["workers"],
            r["sections"],
            f(&r["wall_seconds"]),
            f(&r["render_seconds"]),
            f(&r["render_seconds_per_section"]),
            f(&r["overhead_ms_per_section"]),
            f(&r["overhead_vs_render_ms_per_section"]),
            f(&r["speedup"]),
        );
    }
    for r in s["runs"].as_array().into_iter().flatten() {
        let b = &r["breakdown"]["ms_per_section"];
        let parts: Vec<String> = PHASES
            .iter()
            .filter(|&&p| p != "render")
            .map(|p| format!("{p}_ms"))
            .chain(["assembly_ms".to_string(), "unaccounted_ms".to_string()])
            .map(|k| format!("{} {:.2}", k.trim_end_matches("_ms"), f(&b[&k])))
            .collect();
        out += &format!(
            "  {} worker(s), ms per section beside the render: {}\n",
            r["workers"],
            parts.join(", ")
        );
    }
    out += &format!(
        "  speed-up {:.2}× (target ≥ {:.1}), overhead at most {:.1} ms/section, {:.1} over lsfm render (target < {:.0}); outputs identical to lsfm render's ({} files)\n",
        f(&s["speedup"]),
        f(&s["target_speedup"]),
        f(&s["max_overhead_ms_per_section"]),
        f(&s["max_overhead_vs_render_ms_per_section"]),
        f(&s["target_overhead_ms_per_section"]),
        s["files_compared"],
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workers_are_a_list_of_counts_in_range() {
        assert_eq!(parse_workers("1,2"), Ok(vec![1, 2]));
        assert_eq!(parse_workers(" 4 "), Ok(vec![4]));
        for bad in ["", "0", "1,,2", "a", "1,17", "-1"] {
            let e = parse_workers(bad).err().unwrap_or_default();
            assert!(e.contains("1–16") && e.contains(bad), "{bad:?}: {e}");
        }
    }

    fn options() -> Options {
        Options {
            queue: Some("postgres://u@127.0.0.1/db".into()),
            pg_bin: None,
            sections: 10,
            claimers: 2,
            stack: None,
            stack_sections: 4,
            workers: vec![1, 2],
        }
    }

    #[test]
    fn a_flag_out_of_range_names_the_flag_range_and_value() {
        assert!(options().check().is_ok());
        type Edit = fn(&mut Options);
        let cases: [(Edit, &str); 5] = [
            (
                |o| o.sections = 0,
                "--sections: must be within 1–1000000, got 0",
            ),
            (
                |o| o.claimers = 65,
                "--claimers: must be within 1–64, got 65",
            ),
            (
                |o| o.stack_sections = 0,
                "--stack-sections: must be within 1–",
            ),
            (|o| o.queue = Some("mysql://x/y".into()), "--queue"),
            (
                |o| o.queue = None,
                "give one of --queue URL or --pg-bin DIR",
            ),
        ];
        for (edit, want) in cases {
            let mut o = options();
            edit(&mut o);
            let e = o.check().err();
            assert!(e.as_ref().is_some_and(|e| e.exit_code() == 2), "{want}");
            let m = e.map(|e| e.to_string()).unwrap_or_default();
            assert!(m.contains(want), "{m:?} lacks {want:?}");
        }
    }

    #[test]
    fn the_embedded_stack_is_a_valid_job_of_the_sections_asked_for() {
        for n in [1, 4, 40] {
            let spec = crate::spec::load(&embedded_stack(n), &crate::spec::Limits::local());
            assert_eq!(spec.map(|s| s.stack.positions().len()).ok(), Some(n));
        }
    }

    #[test]
    fn outputs_differ_only_in_their_timings() {
        let root = std::env::temp_dir().join(format!("lsfm-bc-unit-{}", std::process::id()));
        let (a, b) = (root.join("a"), root.join("b"));
        for (d, secs) in [(&a, 1.0), (&b, 2.0)] {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(d.join("section-0000.exr"), b"pixels").unwrap();
            let summary = json!({ "sections": [{ "index": 0, "seconds": secs }] });
            std::fs::write(d.join("summary.json"), summary.to_string()).unwrap();
        }
        assert_eq!(same_outputs(&a, &b).ok(), Some(2));
        std::fs::write(b.join("section-0000.exr"), b"pixelz").unwrap();
        assert!(matches!(
            same_outputs(&a, &b),
            Err(BenchClusterError::Verify(m)) if m.contains("section-0000.exr")
        ));
        let _ = std::fs::remove_dir_all(&root);
    }
}
