//! What a job tells its watchers: `progress`, `section`, `done`, `failed`, `cancelled`.
//! Sent on a per-job broadcast channel; `GET /v1/jobs/{id}/events` relays them as
//! Server-Sent Events after a snapshot of what already happened.

use super::record::{JobRecord, JobStatus};
use serde_json::{json, Value};

/// One event of a job, with its JSON payload.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub kind: EventKind,
    pub data: Value,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    Progress,
    Section,
    Done,
    Failed,
    Cancelled,
}

impl EventKind {
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Progress => "progress",
            EventKind::Section => "section",
            EventKind::Done => "done",
            EventKind::Failed => "failed",
            EventKind::Cancelled => "cancelled",
        }
    }

    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            EventKind::Done | EventKind::Failed | EventKind::Cancelled
        )
    }
}

/// URL of section k of a job.
pub fn section_url(id: &str, k: usize) -> String {
    format!("/v1/jobs/{id}/sections/{k}")
}

impl Event {
    pub fn progress(rec: &JobRecord, percent: f64) -> Self {
        Self {
            kind: EventKind::Progress,
            data: json!({
                "id": rec.id,
                "status": rec.status,
                "sections_done": rec.sections_done.len(),
                "sections_total": rec.sections_total,
                "percent": percent,
            }),
        }
    }

    pub fn section(rec: &JobRecord, k: usize) -> Self {
        let mut data = json!({
            "id": rec.id,
            "index": k,
            "url": section_url(&rec.id, k),
            "sections_done": rec.sections_done.len(),
            "sections_total": rec.sections_total,
        });
        if rec.outputs.png {
            data["png_url"] = json!(format!("{}?format=png", section_url(&rec.id, k)));
        }
        Self {
            kind: EventKind::Section,
            data,
        }
    }

    /// The terminal event of a finished job (None while it is queued or running).
    pub fn terminal(rec: &JobRecord) -> Option<Self> {
        let kind = match rec.status {
            JobStatus::Done => EventKind::Done,
            JobStatus::Failed => EventKind::Failed,
            JobStatus::Cancelled => EventKind::Cancelled,
            JobStatus::Queued | JobStatus::Running => return None,
        };
        let data = json!({
            "id": rec.id,
            "status": rec.status,
            "sections_done": rec.sections_done.len(),
            "sections_total": rec.sections_total,
            "error": rec.error,
            "url": format!("/v1/jobs/{}", rec.id),
        });
        Some(Self { kind, data })
    }
}
