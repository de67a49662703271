//! Sections on a shared queue, rendered by many workers: a job's sections (and, once they
//! are all done, its assembly) as rows of a PostgreSQL queue ([`pg`]), claimed by `lsfm
//! worker` processes ([`worker`]) that render each with `job::render_section_to_dir` (the
//! bytes of `lsfm render`) and publish its files into the store shared with the API: a
//! directory by rename ([`publish`]) or an S3-compatible object store ([`store`]). The embedded service (`lsfm serve` without `--queue`) does not use it.
//!
//! A claim is a lease timed on the database's clock, renewed while the section renders;
//! a lease that lapses lets another worker claim the section again, with the attempt
//! number one higher. A commit is accepted only while the claim's attempt is still the
//! latest, and it publishes the files while it holds the row, so a worker whose lease was
//! taken over can neither commit nor overwrite.

pub mod metrics;
pub mod pg;
pub mod publish;
pub mod store;
pub mod worker;

pub use pg::PgQueue;

use crate::job::JobError;
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// Why the queue could not do what was asked.
#[derive(Debug, Error)]
pub enum QueueError {
    /// The `--queue` URL is not one this build can use (a bad CLI argument: exit 2).
    #[error("--queue: {0}")]
    Url(String),
    #[error("cannot reach the queue's database: {0}")]
    Connect(#[source] sqlx::Error),
    #[error("migrating the queue's schema: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("the queue's database: {0}")]
    Db(#[from] sqlx::Error),
    #[error("publishing a task's files: {0}")]
    Publish(#[source] JobError),
    /// The results store (`--store`) refused or failed.
    #[error("{0}")]
    Store(#[from] store::StoreError),
    /// A job's row names a place outside the store.
    #[error("job {job}: its output key {key:?} is not a relative path inside the store")]
    OutKey { job: String, key: String },
    /// `--metrics-addr` could not be listened on.
    #[error("--metrics-addr {addr}: {source}")]
    Metrics {
        addr: std::net::SocketAddr,
        #[source]
        source: std::io::Error,
    },
    #[error("internal error: {0}")]
    Internal(String),
}

impl QueueError {
    /// Whether the database was unreachable or went away (restarting, a dropped
    /// connection): worth trying again once it is back, unlike an error of the query.
    pub fn is_transient(&self) -> bool {
        match self {
            QueueError::Connect(_) => true,
            QueueError::Db(e) => match e {
                sqlx::Error::Io(_)
                | sqlx::Error::PoolTimedOut
                | sqlx::Error::WorkerCrashed
                | sqlx::Error::Protocol(_) => true,
                // class 08: connection exception; 57P: operator intervention (shutdown,
                // restart, the server not yet accepting connections)
                sqlx::Error::Database(d) => d
                    .code()
                    .is_some_and(|c| c.starts_with("08") || c.starts_with("57P")),
                _ => false,
            },
            _ => false,
        }
    }
}

/// Waits that double from 100 ms up to 5 s, for trying again while the database is away.
#[derive(Clone, Debug)]
pub struct Backoff {
    next: std::time::Duration,
}

impl Default for Backoff {
    fn default() -> Self {
        Self { next: Self::FIRST }
    }
}

impl Backoff {
    const FIRST: std::time::Duration = std::time::Duration::from_millis(100);
    const MOST: std::time::Duration = std::time::Duration::from_secs(5);

    /// The wait before the next try (each one twice the last, at most 5 s).
    pub fn next_wait(&mut self) -> std::time::Duration {
        let d = self.next;
        self.next = (self.next * 2).min(Self::MOST);
        d
    }

    /// After a success: the next wait is the first again.
    pub fn reset(&mut self) {
        self.next = Self::FIRST;
    }
}

/// What a queued task asks for: one section, or the job's assembly once every section is
/// done (spectra.json, summary.json, the stacks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    Section(usize),
    Finish,
}

impl Task {
    /// The task's `idx` in the database: the section's index, −1 for the assembly.
    pub fn idx(self) -> i32 {
        match self {
            Task::Section(k) => i32::try_from(k).unwrap_or(i32::MAX),
            Task::Finish => -1,
        }
    }

    fn from_idx(idx: i32) -> Self {
        usize::try_from(idx).map_or(Task::Finish, Task::Section)
    }
}

impl std::fmt::Display for Task {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Task::Section(k) => write!(f, "section {k}"),
            Task::Finish => f.write_str("assembly"),
        }
    }
}

/// A task a worker holds: the lease is its while `attempt` is the task's latest.
#[derive(Clone, Debug)]
pub struct Claim {
    pub job_id: String,
    pub job_name: String,
    pub task: Task,
    /// 1 for the first claim, one more for each claim after a lease lapsed or a failure.
    pub attempt: i32,
    /// The job document as submitted.
    pub request: String,
    /// Where the job's files go, relative to the store.
    pub out_key: String,
}

/// A job's state on the queue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobState {
    /// Submitted, waiting for a `--workers` slot of the API node it was submitted to: no
    /// task of it is queued yet.
    Waiting,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobState {
    /// The state's name on the queue (what [`JobState::parse`] reads).
    pub fn name(self) -> &'static str {
        match self {
            JobState::Waiting => "waiting",
            JobState::Running => "running",
            JobState::Done => "done",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    fn parse(s: &str) -> Result<Self, QueueError> {
        [
            JobState::Waiting,
            JobState::Running,
            JobState::Done,
            JobState::Failed,
            JobState::Cancelled,
        ]
        .into_iter()
        .find(|state| state.name() == s)
        .ok_or_else(|| QueueError::Internal(format!("unknown job state {s:?}")))
    }
}

/// A section some worker committed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoneSection {
    pub index: usize,
    pub seconds: f64,
    pub samples: u64,
    /// The attempt whose commit was accepted.
    pub attempt: i32,
}

/// Where a job stands on the queue.
#[derive(Clone, Debug)]
pub struct JobProgress {
    pub state: JobState,
    /// Why it failed.
    pub error: Option<String>,
    /// Its committed sections, by index.
    pub done: Vec<DoneSection>,
}

/// What renewing a lease found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Renewal {
    /// Still ours, for one more lease.
    Held,
    /// Another claim took the task over (our lease had lapsed), or it is no longer running.
    Lost,
    /// The job was cancelled or failed: stop rendering it.
    JobStopped,
}

/// What a commit found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Commit {
    /// The task is done; its files were published.
    Accepted,
    /// The claim's attempt is no longer the task's latest (or the job stopped): nothing was
    /// published.
    Refused,
}

/// Checks a `--queue` URL: `postgres://` or `postgresql://` and parseable. Anything else is
/// a bad argument.
pub fn check_url(url: &str) -> Result<(), QueueError> {
    let scheme = url.split_once("://").map(|(s, _)| s);
    if !matches!(scheme, Some("postgres" | "postgresql")) {
        return Err(QueueError::Url(format!(
            "expected a postgres://… URL, got {:?}",
            redact(url)
        )));
    }
    pg::connect_options(url).map(|_| ())
}

/// The URL without its password, for messages and logs.
pub fn redact(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else {
        return url.to_string();
    };
    let (auth, host) = match rest.rsplit_once('@') {
        Some((a, h)) => (Some(a), h),
        None => (None, rest),
    };
    match auth.map(|a| a.split_once(':').map_or(a, |(user, _)| user)) {
        Some(user) => format!("{scheme}://{user}:***@{host}"),
        None => format!("{scheme}://{host}"),
    }
}

/// The job's output directory in the store: `store/out_key`, where `out_key` must be a
/// relative path of plain names (a row cannot point a worker outside the store).
pub fn out_dir(store: &Path, job: &str, out_key: &str) -> Result<PathBuf, QueueError> {
    let key = Path::new(out_key);
    let plain = !out_key.is_empty() && key.components().all(|c| matches!(c, Component::Normal(_)));
    if !plain {
        return Err(QueueError::OutKey {
            job: job.to_string(),
            key: out_key.to_string(),
        });
    }
    Ok(store.join(key))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_queue_url_must_be_postgres() {
        assert!(check_url("postgres://u@127.0.0.1:5432/db").is_ok());
        assert!(check_url("postgresql://127.0.0.1/db").is_ok());
        for bad in ["mysql://x/y", "127.0.0.1:5432", "", "s3://bucket"] {
            assert!(
                matches!(check_url(bad), Err(QueueError::Url(_))),
                "{bad:?} accepted"
            );
        }
    }

    #[test]
    fn messages_never_show_the_password() {
        assert_eq!(
            redact("postgres://lsfm:secret@db:5432/q"),
            "postgres://lsfm:***@db:5432/q"
        );
        assert_eq!(redact("postgres://db/q"), "postgres://db/q");
        let e = check_url("mysql://lsfm:secret@db/q")
            .err()
            .map(|e| e.to_string());
        assert!(e.is_some_and(|m| !m.contains("secret")));
    }

    #[test]
    fn an_output_key_stays_inside_the_store() {
        let s = Path::new("/store");
        assert_eq!(
            out_dir(s, "j", "jobs/abc/out").ok(),
            Some(PathBuf::from("/store/jobs/abc/out"))
        );
        for bad in ["", "/etc", "../x", "jobs/../../x", "./jobs"] {
            assert!(out_dir(s, "j", bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn the_backoff_doubles_up_to_five_seconds_and_resets() {
        let mut b = Backoff::default();
        let waits: Vec<u64> = (0..8).map(|_| b.next_wait().as_millis() as u64).collect();
        assert_eq!(waits, [100, 200, 400, 800, 1600, 3200, 5000, 5000]);
        b.reset();
        assert_eq!(b.next_wait().as_millis(), 100);
    }

    #[test]
    fn only_a_lost_database_is_worth_trying_again() {
        assert!(QueueError::Db(sqlx::Error::PoolTimedOut).is_transient());
        let io = std::io::Error::new(std::io::ErrorKind::ConnectionRefused, "refused");
        assert!(QueueError::Connect(sqlx::Error::Io(io)).is_transient());
        assert!(!QueueError::Db(sqlx::Error::RowNotFound).is_transient());
        assert!(!QueueError::Internal("x".into()).is_transient());
        assert!(!QueueError::Url("x".into()).is_transient());
    }

    #[test]
    fn the_assembly_is_task_minus_one() {
        assert_eq!(Task::Finish.idx(), -1);
        assert_eq!(Task::from_idx(-1), Task::Finish);
        assert_eq!(Task::from_idx(7), Task::Section(7));
        assert_eq!(Task::Section(7).idx(), 7);
    }
}
