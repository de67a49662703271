//! The section queue on PostgreSQL (schema: `migrations/`, run at connect): claims with
//! `FOR UPDATE SKIP LOCKED`, leases on the database's clock (`now()`), commits that hold
//! the task's row while the files are published and are accepted only for the task's
//! latest attempt, a bounded number of attempts, and LISTEN/NOTIFY to wake idle workers
//! ([`WORK_CHANNEL`]), the API nodes following a job ([`JOBS_CHANNEL`]) and the workers
//! rendering a job that was cancelled or failed ([`STOP_CHANNEL`]), and the API nodes
//! holding a copy of a job that was deleted ([`DELETED_CHANNEL`]).
//!
//! A job is on the queue from its submission: `waiting` ([`PgQueue::submit`]) until the
//! API node it was submitted to starts it ([`PgQueue::enqueue`]: `running`, its tasks
//! queued), then `done`, `failed` or `cancelled`. Deleting a finished job
//! ([`PgQueue::delete`]) removes its rows and leaves its id in `lsfm_deleted`.

use super::{Claim, Commit, DoneSection, JobProgress, JobState, QueueError, Renewal, Task};
use crate::job::SectionDone;
use futures_util::future::BoxFuture;
use sqlx::migrate::{Migration, MigrationSource, MigrationType, Migrator};
use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions};
use sqlx::Row;
use std::time::Duration;

/// Told when a task may be claimed (a job queued, a section released or failed back into
/// the queue, a job's sections all done). Expired leases are found by polling.
pub const WORK_CHANNEL: &str = "lsfm_work";
/// Told, with the job's id, when one of its tasks is committed or the job ends.
pub const JOBS_CHANNEL: &str = "lsfm_jobs";
/// Told, with the job's id, when a running job is cancelled or fails: the workers
/// rendering one of its sections stop at once instead of at their next renewal. (A
/// waiting job's cancellation is told here too, for the API node it waits on.)
pub const STOP_CHANNEL: &str = "lsfm_stop";
/// Told, with the job's id, when a finished job is deleted: every API node holding a copy
/// drops it.
pub const DELETED_CHANNEL: &str = "lsfm_deleted";

/// How long a connection to the database may take before start-up gives up.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

/// The schema's migrations, in the binary (the files are in the repository's
/// `migrations/`, applied in order by sqlx, which records them in `_sqlx_migrations`).
#[derive(Debug)]
struct Migrations;

impl MigrationSource<'static> for Migrations {
    fn resolve(self) -> BoxFuture<'static, Result<Vec<Migration>, sqlx::error::BoxDynError>> {
        Box::pin(async {
            Ok(vec![
                Migration::new(
                    1,
                    "section queue".into(),
                    MigrationType::Simple,
                    include_str!("../../migrations/0001_section_queue.sql").into(),
                    false,
                ),
                Migration::new(
                    2,
                    "open tasks".into(),
                    MigrationType::Simple,
                    include_str!("../../migrations/0002_open_tasks.sql").into(),
                    false,
                ),
                Migration::new(
                    3,
                    "waiting and deleted jobs".into(),
                    MigrationType::Simple,
                    include_str!("../../migrations/0003_waiting_and_deleted.sql").into(),
                    false,
                ),
            ])
        })
    }
}

/// The URL parsed into connection options; a parse error is a bad `--queue`.
pub fn connect_options(url: &str) -> Result<PgConnectOptions, QueueError> {
    url.parse::<PgConnectOptions>()
        .map_err(|e| QueueError::Url(format!("{}: {e}", super::redact(url))))
}

/// A job to put on the queue.
#[derive(Clone, Debug)]
pub struct NewJob<'a> {
    pub id: &'a str,
    pub name: &'a str,
    pub request: &'a str,
    pub out_key: &'a str,
    pub sections: usize,
    /// Claims a task may have before it fails the job.
    pub max_attempts: u32,
}

/// A job's row on the queue.
#[derive(Clone, Debug)]
pub struct QueuedJob {
    pub name: String,
    /// The job document as submitted.
    pub request: String,
    pub out_key: String,
    pub sections: usize,
    pub state: JobState,
    pub error: Option<String>,
    pub created_unix_ms: u64,
}

/// A connection pool to the queue's database, and the lease its claims take.
pub struct PgQueue {
    pool: PgPool,
    lease: Duration,
    /// When this handle's claims last looked for tasks whose lease lapsed on their last
    /// attempt ([`PgQueue::fail_exhausted`]).
    swept: std::sync::Mutex<Option<std::time::Instant>>,
}

/// How often a handle's claims look for exhausted tasks: at most once per second (half
/// the lease if shorter), not at every claim, which would cost each claim a second round
/// trip. Such a task is never claimed again; only its job's failure waits this long.
fn sweep_every(lease: Duration) -> Duration {
    (lease / 2).min(Duration::from_secs(1))
}

/// Waits for notifications on one channel.
pub struct Wakeups {
    listener: PgListener,
}

impl Wakeups {
    /// Returns at the next notification, or after `timeout`. A lost connection is
    /// reconnected by the next call; until then this waits the timeout out, so a caller
    /// polls the queue at least once per `timeout`.
    pub async fn wait(&mut self, timeout: Duration) {
        match tokio::time::timeout(timeout, self.listener.recv()).await {
            Ok(Ok(_)) | Err(_) => {}
            Ok(Err(e)) => {
                tracing::warn!(error = %e, "lost the LISTEN connection: polling");
                tokio::time::sleep(timeout).await;
            }
        }
    }

    /// The next notification's payload. An error is a lost connection that could not be
    /// made again (the next call tries again); notifications sent meanwhile are lost.
    pub async fn next(&mut self) -> Result<String, QueueError> {
        Ok(self.listener.recv().await?.payload().to_string())
    }
}

/// Which jobs [`PgQueue::enqueue`] starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// A waiting job (or one not on the queue yet); a running or finished one is left as
    /// it is.
    Fresh,
    /// Also a failed or cancelled one (`POST …/retry`).
    Retry,
}

/// What [`PgQueue::delete`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Deletion {
    /// The job's rows and objects are gone.
    Deleted,
    /// The job waits or runs on the queue (retried through another API node, say).
    NotFinished(JobState),
    /// No such job on the queue.
    Absent,
}

/// Notifications on several channels ([`PgQueue::notices`]).
pub struct Notices {
    listener: PgListener,
}

/// One notification, or word that some may have been missed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Notice {
    /// A notification: its channel and payload.
    Told { channel: String, payload: String },
    /// The connection was lost and is made again by the next call: notifications sent
    /// meanwhile are lost.
    Lost,
}

impl Notices {
    /// The next notification; an error is a connection that could not be made again (the
    /// next call tries again).
    pub async fn next(&mut self) -> Result<Notice, QueueError> {
        Ok(match self.listener.try_recv().await? {
            Some(n) => Notice::Told {
                channel: n.channel().to_string(),
                payload: n.payload().to_string(),
            },
            None => Notice::Lost,
        })
    }
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

impl PgQueue {
    /// Connects (giving up after [`CONNECT_TIMEOUT`]) and brings the schema up to date.
    /// `lease` is how long each claim this handle makes is held without a renewal.
    pub async fn connect(url: &str, lease: Duration) -> Result<Self, QueueError> {
        let options = connect_options(url)?;
        let pool = PgPoolOptions::new()
            .max_connections(8)
            .acquire_timeout(CONNECT_TIMEOUT)
            .connect_with(options)
            .await
            .map_err(QueueError::Connect)?;
        Migrator::new(Migrations).await?.run(&pool).await?;
        Ok(Self {
            pool,
            lease,
            swept: std::sync::Mutex::new(None),
        })
    }

    /// The lease a claim takes.
    pub fn lease(&self) -> Duration {
        self.lease
    }

    /// A listener on `channel` ([`WORK_CHANNEL`] or [`JOBS_CHANNEL`]).
    pub async fn wakeups(&self, channel: &str) -> Result<Wakeups, QueueError> {
        let mut listener = PgListener::connect_with(&self.pool).await?;
        listener.listen(channel).await?;
        Ok(Wakeups { listener })
    }

    /// Puts a submitted job on the queue, `waiting` (no task of it is claimable) until
    /// [`PgQueue::enqueue`] starts it, so that every API node can find it meanwhile.
    /// Idempotent: a job already there is left as it is.
    pub async fn submit(&self, job: &NewJob<'_>) -> Result<(), QueueError> {
        let sections = i32::try_from(job.sections)
            .map_err(|_| QueueError::Internal(format!("{} sections", job.sections)))?;
        sqlx::query(
            "INSERT INTO lsfm_jobs (id, name, request, out_key, sections_total, state)
             VALUES ($1, $2, $3, $4, $5, 'waiting')
             ON CONFLICT (id) DO NOTHING",
        )
        .bind(job.id)
        .bind(job.name)
        .bind(job.request)
        .bind(job.out_key)
        .bind(sections)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    /// Starts a job: its sections on the queue, the job `running`. A job not on the queue
    /// yet is put there; a waiting one starts; a running or finished one keeps its tasks and
    /// its state (an API node that restarted follows it again), except that with
    /// [`Start::Retry`] a failed or cancelled one runs again, its failed tasks queued
    /// afresh. Idempotent. Returns the job's state afterwards (`Cancelled` for a job
    /// cancelled while it waited), or `None` for a deleted job (never put back).
    pub async fn enqueue(
        &self,
        job: &NewJob<'_>,
        start: Start,
    ) -> Result<Option<JobState>, QueueError> {
        let sections = i32::try_from(job.sections)
            .map_err(|_| QueueError::Internal(format!("{} sections", job.sections)))?;
        let attempts = i32::try_from(job.max_attempts.max(1)).unwrap_or(i32::MAX);
        let from: &[&str] = match start {
            Start::Fresh => &["waiting"],
            Start::Retry => &["waiting", "failed", "cancelled"],
        };
        let mut tx = self.pool.begin().await?;
        sqlx::query(
            "INSERT INTO lsfm_jobs (id, name, request, out_key, sections_total, state)
             SELECT $1, $2, $3, $4, $5, 'running'
             WHERE NOT EXISTS (SELECT 1 FROM lsfm_deleted WHERE id = $1)
             ON CONFLICT (id) DO UPDATE SET state = 'running', error = NULL, finished_at = NULL
             WHERE lsfm_jobs.state = ANY($6)",
        )
        .bind(job.id)
        .bind(job.name)
        .bind(job.request)
        .bind(job.out_key)
        .bind(sections)
        .bind(from)
        .execute(&mut *tx)
        .await?;
        let Some(state) = job_state(&mut *tx, job.id, false).await? else {
            tx.rollback().await?;
            return Ok(None);
        };
        if state != JobState::Running {
            tx.rollback().await?;
            return Ok(Some(state));
        }
        sqlx::query(
            "UPDATE lsfm_tasks SET state = 'queued', attempts = 0, error = NULL,
                 lease_until = NULL, worker = NULL, max_attempts = $2
             WHERE job_id = $1 AND state = 'failed'",
        )
        .bind(job.id)
        .bind(attempts)
        .execute(&mut *tx)
        .await?;
        sqlx::query(
            "INSERT INTO lsfm_tasks (job_id, idx, max_attempts)
             SELECT $1, g, $2 FROM generate_series(0, $3 - 1) AS g
             ON CONFLICT DO NOTHING",
        )
        .bind(job.id)
        .bind(attempts)
        .bind(sections)
        .execute(&mut *tx)
        .await?;
        notify(&mut tx, WORK_CHANNEL, "").await?;
        // the other API nodes following it while it waited
        notify(&mut tx, JOBS_CHANNEL, job.id).await?;
        tx.commit().await?;
        Ok(Some(state))
    }

    /// Claims the oldest job's next task, if any: a queued one, or one whose lease has
    /// lapsed (its attempt number goes up by one either way). Tasks whose lease lapsed
    /// for the last allowed time fail their jobs first (looked for at most once per
    /// [`sweep_every`] by each handle: such a task is not claimable in between).
    pub async fn claim(&self, worker: &str) -> Result<Option<Claim>, QueueError> {
        let due = match self.swept.lock() {
            Ok(last) => last.is_none_or(|t| t.elapsed() >= sweep_every(self.lease)),
            Err(_) => true,
        };
        if due {
            self.fail_exhausted().await?;
            if let Ok(mut last) = self.swept.lock() {
                *last = Some(std::time::Instant::now());
            }
        }
        let row = sqlx::query(
            // the running jobs oldest first, and in each its first open task by the
            // lsfm_tasks_open index: a claim reads a few rows, not the queue
            "WITH c AS (
                 SELECT t.job_id, t.idx
                 FROM (SELECT id, created_at FROM lsfm_jobs WHERE state = 'running'
                       ORDER BY created_at, id) j
                 CROSS JOIN LATERAL (
                     SELECT t.job_id, t.idx FROM lsfm_tasks t
                     WHERE t.job_id = j.id AND t.state IN ('queued', 'running')
                       AND t.attempts < t.max_attempts
                       AND (t.state = 'queued' OR t.lease_until < now())
                     ORDER BY t.idx
                     LIMIT 1
                     FOR UPDATE SKIP LOCKED) t
                 ORDER BY j.created_at, j.id
                 LIMIT 1)
             UPDATE lsfm_tasks t
             SET state = 'running', attempts = t.attempts + 1, worker = $2,
                 lease_until = now() + make_interval(secs => $1)
             FROM c, lsfm_jobs j
             WHERE t.job_id = c.job_id AND t.idx = c.idx AND j.id = c.job_id
             RETURNING t.job_id, t.idx, t.attempts, j.name, j.request, j.out_key",
        )
        .bind(secs(self.lease))
        .bind(worker)
        .fetch_optional(&self.pool)
        .await?;
        let Some(r) = row else {
            return Ok(None);
        };
        Ok(Some(Claim {
            job_id: r.try_get("job_id")?,
            job_name: r.try_get("name")?,
            task: Task::from_idx(r.try_get("idx")?),
            attempt: r.try_get("attempts")?,
            request: r.try_get("request")?,
            out_key: r.try_get("out_key")?,
        }))
    }

    /// Fails the tasks whose lease lapsed on their last allowed attempt, and their jobs.
    async fn fail_exhausted(&self) -> Result<(), QueueError> {
        let failed = sqlx::query(
            "WITH x AS (
                 SELECT job_id, idx FROM lsfm_tasks
                 WHERE state = 'running' AND lease_until < now() AND attempts >= max_attempts
                 FOR UPDATE SKIP LOCKED),
             f AS (
                 UPDATE lsfm_tasks t SET state = 'failed', lease_until = NULL,
                     error = format('its worker stopped renewing the lease, %s times', t.attempts)
                 FROM x WHERE t.job_id = x.job_id AND t.idx = x.idx
                 RETURNING t.job_id, t.idx, t.error)
             UPDATE lsfm_jobs j SET state = 'failed', finished_at = now(),
                 error = format('%s: %s',
                     CASE WHEN f.idx < 0 THEN 'assembly' ELSE 'section ' || f.idx END, f.error)
             FROM f WHERE j.id = f.job_id AND j.state = 'running'
             RETURNING j.id",
        )
        .fetch_all(&self.pool)
        .await?;
        for r in failed {
            let id: String = r.try_get("id")?;
            tracing::warn!(job = %id, "a task ran out of attempts: the job failed");
            sqlx::query("SELECT pg_notify($1, $3), pg_notify($2, $3)")
                .bind(JOBS_CHANNEL)
                .bind(STOP_CHANNEL)
                .bind(&id)
                .execute(&self.pool)
                .await?;
        }
        Ok(())
    }

    /// Extends the claim's lease by one lease from now (the database's now).
    pub async fn renew(&self, c: &Claim) -> Result<Renewal, QueueError> {
        let row = sqlx::query(
            "UPDATE lsfm_tasks t SET lease_until = now() + make_interval(secs => $4)
             FROM lsfm_jobs j
             WHERE t.job_id = $1 AND t.idx = $2 AND t.attempts = $3 AND t.state = 'running'
               AND j.id = t.job_id
             RETURNING j.state",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(c.attempt)
        .bind(secs(self.lease))
        .fetch_optional(&self.pool)
        .await?;
        let Some(r) = row else {
            return Ok(Renewal::Lost);
        };
        let state: String = r.try_get("state")?;
        Ok(match JobState::parse(&state)? {
            JobState::Running => Renewal::Held,
            _ => Renewal::JobStopped,
        })
    }

    /// Commits the claim's task if its attempt is still the latest and the job runs:
    /// holding the task's row (no other claim can take it meanwhile), runs `publish` (on a
    /// blocking thread: it moves the task's files into place), then marks the task done;
    /// the last section queues the job's assembly, the assembly ends the job. A refused
    /// commit runs nothing; a failed `publish` leaves the task as it was.
    pub async fn commit<F>(
        &self,
        c: &Claim,
        done: Option<SectionDone>,
        publish: F,
    ) -> Result<Commit, QueueError>
    where
        F: FnOnce() -> Result<(), QueueError> + Send + 'static,
    {
        let mut tx = self.pool.begin().await?;
        // the commit does not wait for its WAL flush, so commits of one job (which all
        // update its row) are not one flush apart: about 1.3× the sections per second of
        // `lsfm bench-cluster`. Only a crash of the database server (a restart flushes)
        // can lose the last fraction of a second of commits; such a task comes back as
        // claimed, its lease lapses, and another worker renders it again into the same
        // bytes and commits it once. Enqueue and cancel, which callers acknowledge, wait.
        // (Set for this transaction alone, with the row's lock: one round trip.)
        let held = sqlx::query(
            "SELECT t.max_attempts, set_config('synchronous_commit', 'off', true)
             FROM lsfm_tasks t JOIN lsfm_jobs j ON j.id = t.job_id
             WHERE t.job_id = $1 AND t.idx = $2 AND t.attempts = $3 AND t.state = 'running'
               AND j.state = 'running'
             FOR UPDATE OF t",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(c.attempt)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(held) = held else {
            tx.rollback().await?;
            return Ok(Commit::Refused);
        };
        let max_attempts: i32 = held.try_get("max_attempts")?;
        tokio::task::spawn_blocking(publish)
            .await
            .map_err(|e| QueueError::Internal(format!("publishing: {e}")))??;
        // one statement: the task done; its job one section further (the last section
        // queues the assembly and wakes the workers) or, for the assembly, done; the API
        // nodes told. Notifications go out at the commit.
        sqlx::query(
            "WITH t AS (
                 UPDATE lsfm_tasks SET state = 'done', lease_until = NULL, error = NULL,
                     seconds = $3, samples = $4
                 WHERE job_id = $1 AND idx = $2),
             j AS (
                 UPDATE lsfm_jobs SET
                     sections_done = sections_done + CASE WHEN $2 >= 0 THEN 1 ELSE 0 END,
                     state = CASE WHEN $2 < 0 AND state = 'running' THEN 'done' ELSE state END,
                     finished_at = CASE WHEN $2 < 0 THEN now() ELSE finished_at END
                 WHERE id = $1
                 RETURNING $2 >= 0 AND sections_done >= sections_total AS last),
             a AS (
                 INSERT INTO lsfm_tasks (job_id, idx, max_attempts)
                 SELECT $1, -1, $5 FROM j WHERE j.last
                 ON CONFLICT DO NOTHING),
             told AS MATERIALIZED (
                 SELECT pg_notify($6, $1) FROM j
                 UNION ALL
                 SELECT pg_notify($7, '') FROM j WHERE j.last)
             SELECT count(*) AS told FROM told",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(done.map(|d| d.seconds))
        .bind(done.map(|d| i64::try_from(d.samples).unwrap_or(i64::MAX)))
        .bind(max_attempts)
        .bind(JOBS_CHANNEL)
        .bind(WORK_CHANNEL)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Commit::Accepted)
    }

    /// Whether the claim's own attempt committed the task: after a commit whose reply was
    /// lost with the connection, a retry is refused although the first try went through.
    pub async fn committed(&self, c: &Claim) -> Result<bool, QueueError> {
        let row = sqlx::query(
            "SELECT 1 FROM lsfm_tasks
             WHERE job_id = $1 AND idx = $2 AND attempts = $3 AND state = 'done'",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(c.attempt)
        .fetch_optional(&self.pool)
        .await?;
        Ok(row.is_some())
    }

    /// Gives the claim's task back without counting the attempt (a worker told to stop):
    /// another worker may claim it at once.
    pub async fn release(&self, c: &Claim) -> Result<bool, QueueError> {
        let mut tx = self.pool.begin().await?;
        let r = sqlx::query(
            "UPDATE lsfm_tasks SET state = 'queued', attempts = attempts - 1,
                 lease_until = NULL, worker = NULL
             WHERE job_id = $1 AND idx = $2 AND attempts = $3 AND state = 'running'",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(c.attempt)
        .execute(&mut *tx)
        .await?;
        let released = r.rows_affected() == 1;
        if released {
            notify(&mut tx, WORK_CHANNEL, "").await?;
        }
        tx.commit().await?;
        Ok(released)
    }

    /// Records that the claim's task failed: back in the queue while it has attempts left
    /// and the error is not the job's own (`permanent`: a bad job fails at once), else the
    /// task and its job fail with `message`.
    pub async fn fail(&self, c: &Claim, message: &str, permanent: bool) -> Result<(), QueueError> {
        let mut tx = self.pool.begin().await?;
        let row = sqlx::query(
            "UPDATE lsfm_tasks SET lease_until = NULL, worker = NULL, error = $4,
                 state = CASE WHEN $5 OR attempts >= max_attempts THEN 'failed' ELSE 'queued' END
             WHERE job_id = $1 AND idx = $2 AND attempts = $3 AND state = 'running'
             RETURNING state",
        )
        .bind(&c.job_id)
        .bind(c.task.idx())
        .bind(c.attempt)
        .bind(message)
        .bind(permanent)
        .fetch_optional(&mut *tx)
        .await?;
        let state: Option<String> = row.map(|r| r.try_get("state")).transpose()?;
        match state.as_deref() {
            Some("failed") => {
                sqlx::query(
                    "UPDATE lsfm_jobs SET state = 'failed', finished_at = now(), error = $2
                     WHERE id = $1 AND state = 'running'",
                )
                .bind(&c.job_id)
                .bind(format!("{}: {message}", c.task))
                .execute(&mut *tx)
                .await?;
                notify(&mut tx, JOBS_CHANNEL, &c.job_id).await?;
                notify(&mut tx, STOP_CHANNEL, &c.job_id).await?;
            }
            Some(_) => notify(&mut tx, WORK_CHANNEL, "").await?,
            None => {}
        }
        tx.commit().await?;
        Ok(())
    }

    /// Stops a waiting or running job: it does not start, and no task of it is claimed or
    /// committed from here on; the workers rendering one are told on [`STOP_CHANNEL`] (or
    /// see it at their next renewal, should the notification be lost), and so is the API
    /// node a waiting job waits on.
    pub async fn cancel(&self, job: &str) -> Result<(), QueueError> {
        let mut tx = self.pool.begin().await?;
        sqlx::query(
            "UPDATE lsfm_jobs SET state = 'cancelled', finished_at = now()
             WHERE id = $1 AND state IN ('waiting', 'running')",
        )
        .bind(job)
        .execute(&mut *tx)
        .await?;
        notify(&mut tx, JOBS_CHANNEL, job).await?;
        notify(&mut tx, STOP_CHANNEL, job).await?;
        tx.commit().await?;
        Ok(())
    }

    /// A job as it was put on the queue (for an API node that did not submit it); `None`
    /// for a job not on the queue.
    pub async fn job(&self, id: &str) -> Result<Option<QueuedJob>, QueueError> {
        let Some(r) = sqlx::query(
            "SELECT name, request, out_key, sections_total, state, error,
                 (extract(epoch FROM created_at) * 1000)::float8 AS created_ms
             FROM lsfm_jobs WHERE id = $1",
        )
        .bind(id)
        .fetch_optional(&self.pool)
        .await?
        else {
            return Ok(None);
        };
        let sections: i32 = r.try_get("sections_total")?;
        let state: String = r.try_get("state")?;
        Ok(Some(QueuedJob {
            name: r.try_get("name")?,
            request: r.try_get("request")?,
            out_key: r.try_get("out_key")?,
            sections: usize::try_from(sections).unwrap_or(0),
            state: JobState::parse(&state)?,
            error: r.try_get("error")?,
            created_unix_ms: r.try_get::<f64, _>("created_ms")?.max(0.0) as u64,
        }))
    }

    /// The job's state; `None` for a job not on the queue.
    pub async fn state(&self, id: &str) -> Result<Option<JobState>, QueueError> {
        job_state(&self.pool, id, false).await
    }

    /// The job's state and committed sections; `None` for a job not on the queue.
    pub async fn progress(&self, job: &str) -> Result<Option<JobProgress>, QueueError> {
        let Some(j) = sqlx::query("SELECT state, error FROM lsfm_jobs WHERE id = $1")
            .bind(job)
            .fetch_optional(&self.pool)
            .await?
        else {
            return Ok(None);
        };
        let rows = sqlx::query(
            "SELECT idx, attempts, seconds, samples FROM lsfm_tasks
             WHERE job_id = $1 AND idx >= 0 AND state = 'done' ORDER BY idx",
        )
        .bind(job)
        .fetch_all(&self.pool)
        .await?;
        let mut done = Vec::with_capacity(rows.len());
        for r in rows {
            let idx: i32 = r.try_get("idx")?;
            done.push(DoneSection {
                index: usize::try_from(idx).unwrap_or(0),
                seconds: r.try_get::<Option<f64>, _>("seconds")?.unwrap_or(0.0),
                samples: r
                    .try_get::<Option<i64>, _>("samples")?
                    .and_then(|s| u64::try_from(s).ok())
                    .unwrap_or(0),
                attempt: r.try_get("attempts")?,
            });
        }
        let state: String = j.try_get("state")?;
        Ok(Some(JobProgress {
            state: JobState::parse(&state)?,
            error: j.try_get("error")?,
            done,
        }))
    }
    /// Deletes a finished job from the queue: holding its rows (its tasks first, as a
    /// commit takes them, so no commit is publishing meanwhile; a finished job takes no
    /// more), runs `remove` (the job's objects in the store), then removes the rows and
    /// records the id in `lsfm_deleted`, telling [`DELETED_CHANNEL`]. A `remove` that
    /// fails leaves the job as it was. A job not on the queue is `Absent` (`remove` is run
    /// all the same, for whatever it left in the store).
    pub async fn delete<F, Fut>(&self, id: &str, remove: F) -> Result<Deletion, QueueError>
    where
        F: FnOnce() -> Fut,
        Fut: std::future::Future<Output = Result<(), QueueError>>,
    {
        let mut tx = self.pool.begin().await?;
        sqlx::query("SELECT 1 FROM lsfm_tasks WHERE job_id = $1 FOR UPDATE")
            .bind(id)
            .fetch_all(&mut *tx)
            .await?;
        let state = job_state(&mut *tx, id, true).await?;
        if let Some(s @ (JobState::Waiting | JobState::Running)) = state {
            tx.rollback().await?;
            return Ok(Deletion::NotFinished(s));
        }
        remove().await?;
        if state.is_none() {
            tx.rollback().await?;
            return Ok(Deletion::Absent);
        }
        sqlx::query("DELETE FROM lsfm_jobs WHERE id = $1")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        sqlx::query("INSERT INTO lsfm_deleted (id) VALUES ($1) ON CONFLICT DO NOTHING")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        notify(&mut tx, DELETED_CHANNEL, id).await?;
        tx.commit().await?;
        Ok(Deletion::Deleted)
    }

    /// The states of those of `ids` on the queue, and the ids among them that were deleted
    /// (for an API node catching up on notifications it may have missed).
    pub async fn states(
        &self,
        ids: &[String],
    ) -> Result<Vec<(String, Option<JobState>)>, QueueError> {
        let rows = sqlx::query(
            "SELECT j.id, j.state FROM lsfm_jobs j WHERE j.id = ANY($1)
             UNION ALL
             SELECT d.id, NULL FROM lsfm_deleted d WHERE d.id = ANY($1)",
        )
        .bind(ids)
        .fetch_all(&self.pool)
        .await?;
        let mut out = Vec::with_capacity(rows.len());
        for r in rows {
            let state: Option<String> = r.try_get("state")?;
            let state = state.as_deref().map(JobState::parse).transpose()?;
            out.push((r.try_get("id")?, state));
        }
        Ok(out)
    }

    /// A listener on several channels that says when its connection was lost.
    pub async fn notices(&self, channels: &[&str]) -> Result<Notices, QueueError> {
        let mut listener = PgListener::connect_with(&self.pool).await?;
        listener.listen_all(channels.iter().copied()).await?;
        Ok(Notices { listener })
    }
}

/// A job's state on the queue, read through `ex`; `None` for a job not there. With `lock`
/// its row is held for the rest of the transaction.
async fn job_state<'e, E: sqlx::PgExecutor<'e>>(
    ex: E,
    id: &str,
    lock: bool,
) -> Result<Option<JobState>, QueueError> {
    let sql = if lock {
        "SELECT state FROM lsfm_jobs WHERE id = $1 FOR UPDATE"
    } else {
        "SELECT state FROM lsfm_jobs WHERE id = $1"
    };
    let state: Option<String> = sqlx::query_scalar(sql).bind(id).fetch_optional(ex).await?;
    state.as_deref().map(JobState::parse).transpose()
}

async fn notify(
    tx: &mut sqlx::Transaction<'_, sqlx::Postgres>,
    channel: &str,
    payload: &str,
) -> Result<(), QueueError> {
    sqlx::query("SELECT pg_notify($1, $2)")
        .bind(channel)
        .bind(payload)
        .execute(&mut **tx)
        .await?;
    Ok(())
}
