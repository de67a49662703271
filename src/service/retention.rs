//! Deleting finished jobs: on request ([`delete_job`], `DELETE /v1/jobs/{id}` of a finished
//! job) and by the retention policy (`lsfm serve --retain-age`, `--retain-size`): finished
//! jobs (done, failed, cancelled) are deleted, oldest finished first, once older than the
//! age limit, and while the store takes more than the size limit. Queued and running jobs
//! are never deleted, also when they alone take more than the limit.
//!
//! On the shared queue (`lsfm serve --queue`) a deletion is the job's everywhere: its rows
//! leave the queue and its objects the store (`--store`) before this node's copy goes, and
//! every other API node holding a copy drops it when told ([`forget`]); a job that runs
//! again on the queue (retried through another node) is not deleted.

use super::error::ServiceError;
use super::record::{JobRecord, JobStatus};
use super::store::Store;
use super::Shared;
use crate::queue::pg::Deletion;
use crate::queue::QueueError;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;
use thiserror::Error;

/// How often the policy is applied besides right after a job ends.
const SWEEP_EVERY: Duration = Duration::from_secs(60);

/// What the store keeps. Both limits off (the default): every job is kept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Retention {
    /// Finished jobs older than this (since they finished) are deleted.
    pub max_age: Option<Duration>,
    /// The oldest finished jobs are deleted while the store takes more bytes than this.
    pub max_bytes: Option<u64>,
}

/// A retention flag's value that is not understood.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum RetentionParseError {
    #[error("{value:?}: expected a number and a unit, s, m, h, d or w (e.g. 7d, 36h)")]
    Age { value: String },
    #[error("{value:?}: must be more than 0")]
    Zero { value: String },
}

/// Splits "12.5G" into (12.5, "G"): a non-negative decimal number and the rest.
fn number_and_unit(text: &str) -> Option<(f64, &str)> {
    let t = text.trim();
    let end = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(end);
    let n: f64 = num.parse().ok()?;
    n.is_finite().then_some((n, unit.trim()))
}

/// Parses an age: `<number><unit>` with unit `s`, `m`, `h`, `d` or `w` (`7d`, `36h`, `1.5w`).
pub fn parse_age(text: &str) -> Result<Duration, RetentionParseError> {
    let bad = || RetentionParseError::Age {
        value: text.to_string(),
    };
    let (n, unit) = number_and_unit(text).ok_or_else(bad)?;
    let secs = match unit {
        "s" => 1.0,
        "m" => 60.0,
        "h" => 3600.0,
        "d" => 86_400.0,
        "w" => 7.0 * 86_400.0,
        _ => return Err(bad()),
    };
    let d = Duration::try_from_secs_f64(n * secs).map_err(|_| bad())?;
    if d.is_zero() {
        return Err(RetentionParseError::Zero {
            value: text.to_string(),
        });
    }
    Ok(d)
}

impl Retention {
    /// Whether the policy can delete anything.
    pub fn is_on(&self) -> bool {
        self.max_age.is_some() || self.max_bytes.is_some()
    }

    /// The jobs to delete now. `finished`: (id, finished at in Unix ms, bytes) of every
    /// finished job, oldest finished first; `total`: the bytes of the whole store, running
    /// and queued jobs included.
    pub fn select(&self, finished: &[(String, u64, u64)], total: u64, now_ms: u64) -> Vec<String> {
        let mut total = total;
        let mut out = Vec::new();
        for (id, at, bytes) in finished {
            let too_old = self
                .max_age
                .is_some_and(|a| now_ms.saturating_sub(*at) > a.as_millis() as u64);
            let too_big = self.max_bytes.is_some_and(|m| total > m);
            if !(too_old || too_big) {
                // the rest finished later and the store is within its size
                break;
            }
            out.push(id.clone());
            total = total.saturating_sub(*bytes);
        }
        out
    }
}

/// Why a job was not deleted.
#[derive(Debug, Error)]
pub enum DeleteError {
    #[error("no job {0}")]
    NotFound(String),
    #[error("job {id} is {}: only a finished job is deleted", .status.as_str())]
    NotFinished { id: String, status: JobStatus },
    /// Finished here, but it waits or runs again on the shared queue (retried through
    /// another API node).
    #[error("job {id} is {state} on the shared queue (retried through another node): only a finished job is deleted")]
    RunsOnQueue { id: String, state: &'static str },
    /// The shared queue or the results store could not be reached or refused.
    #[error("deleting job {id} from the shared queue: {source}")]
    Queue {
        id: String,
        #[source]
        source: crate::queue::QueueError,
    },
    #[error("{0}")]
    Store(#[from] ServiceError),
    #[error("deleting: {0}")]
    Task(String),
}

/// Deletes a finished job: out of the table (no request finds it any more), off the shared
/// queue with its objects in the store (with `--queue`), then its folder. Should a step
/// fail, the job is put back so it can be tried again.
pub async fn delete_job(shared: &Arc<Shared>, id: &str) -> Result<JobRecord, DeleteError> {
    let rec = match shared.jobs.remove(id) {
        None => return Err(DeleteError::NotFound(id.to_string())),
        Some(Err(status)) => {
            return Err(DeleteError::NotFinished {
                id: id.to_string(),
                status,
            })
        }
        Some(Ok(rec)) => rec,
    };
    if let Err(e) = delete_on_queue(shared, id).await {
        let bytes = shared.store.job_bytes(id);
        shared.jobs.recover(rec, bytes);
        return Err(e);
    }
    delete_here(shared, id, rec).await
}

/// Removes the job's rows from the shared queue and its objects from the store (nothing
/// to do without a queue).
async fn delete_on_queue(shared: &Arc<Shared>, id: &str) -> Result<(), DeleteError> {
    let Some(q) = &shared.queue else {
        return Ok(());
    };
    let objects = shared.results.clone();
    let key = Store::out_key(id);
    let deletion = q
        .delete(id, || async move {
            match objects {
                Some(o) => o.remove_all(&key).await.map(drop).map_err(QueueError::from),
                // the workers' store is this data directory: the folder goes below
                None => Ok(()),
            }
        })
        .await
        .map_err(|source| DeleteError::Queue {
            id: id.to_string(),
            source,
        })?;
    match deletion {
        Deletion::Deleted | Deletion::Absent => Ok(()),
        Deletion::NotFinished(state) => Err(DeleteError::RunsOnQueue {
            id: id.to_string(),
            state: state.name(),
        }),
    }
}

/// This node's copy of a job already out of the table: its folder removed. Should the
/// removal fail, the job is put back so it can be tried again.
async fn delete_here(
    shared: &Arc<Shared>,
    id: &str,
    rec: JobRecord,
) -> Result<JobRecord, DeleteError> {
    let (storer, gone) = (shared.clone(), id.to_string());
    let deleted = tokio::task::spawn_blocking(move || storer.store.delete(&gone))
        .await
        .map_err(|e| DeleteError::Task(e.to_string()))
        .and_then(|r| r.map_err(DeleteError::from));
    if let Err(e) = deleted {
        if shared.store.job_dir(id).join("status.json").exists() {
            let bytes = shared.store.job_bytes(id);
            shared.jobs.recover(rec, bytes);
        }
        return Err(e);
    }
    Ok(rec)
}

/// Drops this node's copy of a finished job deleted through another API node (its rows
/// and objects are gone already): out of the table and off the disk. A job that is not
/// finished here is left to its follower, which finds it gone.
pub async fn forget(shared: &Arc<Shared>, id: &str) {
    let Some(Ok(rec)) = shared.jobs.remove(id) else {
        return;
    };
    match delete_here(shared, id, rec).await {
        Ok(_) => tracing::info!(job = %id, "deleted through another node: dropped here"),
        Err(e) => {
            tracing::warn!(job = %id, error = %e, "could not drop a job deleted through another node")
        }
    }
}

/// Applies the policy now: deletes what [`Retention::select`] picks. Returns how many went.
pub async fn apply(shared: &Arc<Shared>) -> usize {
    let policy = shared.config.retention;
    if !policy.is_on() {
        return 0;
    }
    let finished = shared.jobs.finished_oldest_first();
    let ids = policy.select(
        &finished,
        shared.jobs.store_bytes(),
        super::record::now_ms(),
    );
    let mut deleted = 0;
    for id in ids {
        match delete_job(shared, &id).await {
            Ok(_) => {
                deleted += 1;
                shared
                    .metrics
                    .jobs_deleted_retention
                    .fetch_add(1, Ordering::Relaxed);
                tracing::info!(id = %id, "deleted by the retention policy");
            }
            Err(e) => tracing::warn!(id = %id, error = %e, "retention: could not delete"),
        }
    }
    deleted
}

/// Applies the policy every [`SWEEP_EVERY`] and whenever a job ends, until shutdown.
pub async fn run(shared: Arc<Shared>) {
    if !shared.config.retention.is_on() {
        return;
    }
    loop {
        apply(&shared).await;
        tokio::select! {
            _ = shared.shutdown.cancelled() => return,
            _ = shared.retention_wake.notified() => {}
            _ = tokio::time::sleep(SWEEP_EVERY) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ages_and_sizes_parse_with_their_units() {
        assert_eq!(parse_age("7d"), Ok(Duration::from_secs(7 * 86_400)));
        assert_eq!(parse_age("36h"), Ok(Duration::from_secs(36 * 3600)));
        assert_eq!(parse_age("1.5m"), Ok(Duration::from_secs(90)));
        assert_eq!(parse_age("2w"), Ok(Duration::from_secs(14 * 86_400)));
        assert_eq!(parse_age("30s"), Ok(Duration::from_secs(30)));
        for bad in ["7", "d", "7 days", "-1d", "1e3s", ""] {
            assert!(parse_age(bad).is_err(), "{bad}");
        }
        assert!(matches!(
            parse_age("0d"),
            Err(RetentionParseError::Zero { .. })
        ));
    }

    #[test]
    fn the_oldest_finished_go_first_until_within_age_and_size() {
        let day = 86_400_000;
        let now = 10 * day;
        let jobs: Vec<(String, u64, u64)> = vec![
            ("a".into(), day, 100),
            ("b".into(), 5 * day, 100),
            ("c".into(), 9 * day, 100),
        ];
        let age = Retention {
            max_age: Some(Duration::from_secs(7 * 86_400)),
            max_bytes: None,
        };
        assert_eq!(age.select(&jobs, 300, now), vec!["a"]);
        let size = Retention {
            max_age: None,
            max_bytes: Some(150),
        };
        assert_eq!(size.select(&jobs, 300, now), vec!["a", "b"]);
        // 1 000 bytes of running jobs: every finished one goes, nothing more can
        assert_eq!(size.select(&jobs, 1300, now), vec!["a", "b", "c"]);
        assert!(size.select(&jobs, 150, now).is_empty());
        assert!(Retention::default().select(&jobs, 300, now).is_empty());
    }
}
