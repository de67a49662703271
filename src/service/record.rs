//! The status record of a job, as kept in memory and in `status.json`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::time::{SystemTime, UNIX_EPOCH};

/// Where a job is in its life.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobStatus {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Done,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Done => "done",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|st| st.as_str() == s)
    }

    /// Whether the job will not change any more.
    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobStatus::Done | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// What made a job fail, for a client to decide what to do about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// The store's disk (or quota) was full: free space, then POST /v1/jobs/{id}/retry.
    DiskFull,
    /// Another error of the store's files (permissions, a file where a folder should be).
    Io,
    /// The renderer stopped (a non-finite value, say).
    Render,
    /// The job's input could not be read or built any more (a data file changed).
    Input,
    /// A defect of the server (a panic); the job is not at fault.
    Internal,
}

impl FailureKind {
    pub fn as_str(self) -> &'static str {
        match self {
            FailureKind::DiskFull => "disk_full",
            FailureKind::Io => "io",
            FailureKind::Render => "render",
            FailureKind::Input => "input",
            FailureKind::Internal => "internal",
        }
    }
}

/// Why a job failed. A failed job stays failed (also across restarts) until it is retried
/// explicitly (POST /v1/jobs/{id}/retry).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub kind: FailureKind,
    pub message: String,
}

/// Which files the job writes (from its `outputs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Outputs {
    pub exr: bool,
    pub png: bool,
    pub spectra: bool,
    /// `stack.ome.zarr` (records of earlier versions: none).
    #[serde(default)]
    pub ome_zarr: bool,
}

/// Everything the service knows about a job, persisted as `status.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    pub id: String,
    pub name: String,
    pub status: JobStatus,
    pub created_unix_ms: u64,
    #[serde(default)]
    pub started_unix_ms: Option<u64>,
    #[serde(default)]
    pub finished_unix_ms: Option<u64>,
    /// The failure's message (kept for clients of the first API version).
    #[serde(default)]
    pub error: Option<String>,
    /// What failed and why (failed jobs).
    #[serde(default)]
    pub failure: Option<Failure>,
    pub sections_total: usize,
    /// Samples one section costs (pixels × samples per pixel × channels).
    pub samples_per_section: u64,
    pub outputs: Outputs,
    /// How many times a worker started rendering the job (more than 1 after a restart).
    #[serde(default)]
    pub attempts: u32,
    /// Sections kept from earlier runs when the latest run started (resume after restart).
    #[serde(default)]
    pub resumed_sections: usize,
    /// Finished sections (their files are on disk). Rebuilt from the job's state file on load.
    #[serde(default)]
    pub sections_done: BTreeSet<usize>,
    /// Seconds spent rendering, over all runs.
    #[serde(default)]
    pub render_seconds: f64,
    /// Warnings (objects cropped by the block, …): the check's at submission, the build's
    /// once the job runs.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Submitted to another API node on the shared queue and adopted from there: this node
    /// follows it but never starts it (that node's `--workers` slots do).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub adopted: bool,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0)
}

/// RFC 3339 (UTC, milliseconds) for a Unix time in ms.
pub fn rfc3339(ms: u64) -> String {
    let secs = ms / 1000;
    let days = (secs / 86_400) as i64;
    let sod = secs % 86_400;
    // civil-from-days (proleptic Gregorian), H. Hinnant's algorithm
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:03}Z",
        sod / 3600,
        sod / 60 % 60,
        sod % 60,
        ms % 1000
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc3339_of_known_instants() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00.000Z");
        assert_eq!(rfc3339(951_782_400_123), "2000-02-29T00:00:00.123Z");
        assert_eq!(rfc3339(1_797_292_799_000), "2026-12-14T23:59:59.000Z");
    }

    #[test]
    fn status_names_round_trip() {
        for s in JobStatus::ALL {
            assert_eq!(JobStatus::parse(s.as_str()), Some(s));
        }
        assert_eq!(JobStatus::parse("bogus"), None);
    }
}
