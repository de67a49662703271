//! `lsfm worker --metrics-addr HOST:PORT`: the worker's own `GET /healthz` (200 while its
//! last talk with the queue's database succeeded, 503 while it is away) and `GET /metrics`
//! (Prometheus text, version 0.0.4: tasks committed, failed, given back and refused, and
//! a histogram of seconds per committed section).

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::fmt::Write;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use tokio_util::sync::CancellationToken;

/// Upper bounds of the seconds-per-section histogram's buckets (then +Inf).
pub const SECTION_BUCKETS_S: [f64; 10] = [0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0];

/// What a worker counts.
#[derive(Debug)]
pub struct WorkerMetrics {
    /// Sections whose commit was accepted.
    pub sections_done: AtomicU64,
    /// Assemblies whose commit was accepted.
    pub assemblies_done: AtomicU64,
    /// Tasks that failed here (recorded as failed or queued again).
    pub tasks_failed: AtomicU64,
    /// Tasks given back uncommitted (a shutdown, a job cancelled or failed elsewhere).
    pub tasks_released: AtomicU64,
    /// Commits refused (the lease was taken over, or the job ended).
    pub commits_refused: AtomicU64,
    /// Whether the last claim reached the database.
    pub queue_up: AtomicBool,
    seconds: Mutex<Histogram>,
}

#[derive(Debug, Default)]
struct Histogram {
    /// Count in each bucket of [`SECTION_BUCKETS_S`] (not cumulative), then above the last.
    counts: [u64; SECTION_BUCKETS_S.len() + 1],
    sum: f64,
}

impl Default for WorkerMetrics {
    fn default() -> Self {
        Self {
            sections_done: AtomicU64::new(0),
            assemblies_done: AtomicU64::new(0),
            tasks_failed: AtomicU64::new(0),
            tasks_released: AtomicU64::new(0),
            commits_refused: AtomicU64::new(0),
            queue_up: AtomicBool::new(true),
            seconds: Mutex::new(Histogram::default()),
        }
    }
}

fn count(a: &AtomicU64) {
    a.fetch_add(1, Ordering::Relaxed);
}

impl WorkerMetrics {
    /// A committed section that took `seconds` to render.
    pub fn section_done(&self, seconds: f64) {
        count(&self.sections_done);
        let bucket = SECTION_BUCKETS_S
            .iter()
            .position(|b| seconds <= *b)
            .unwrap_or(SECTION_BUCKETS_S.len());
        let mut h = self.seconds.lock().unwrap_or_else(|p| p.into_inner());
        h.counts[bucket] += 1;
        h.sum += seconds.max(0.0);
    }

    pub fn assembly_done(&self) {
        count(&self.assemblies_done);
    }

    pub fn failed(&self) {
        count(&self.tasks_failed);
    }

    pub fn released(&self) {
        count(&self.tasks_released);
    }

    pub fn refused(&self) {
        count(&self.commits_refused);
    }

    /// The exposition text.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        let mut counter = |name: &str, help: &str, v: u64| {
            let _ = writeln!(s, "# HELP {name} {help}");
            let _ = writeln!(s, "# TYPE {name} counter");
            let _ = writeln!(s, "{name} {v}");
        };
        counter(
            "lsfm_worker_sections_done_total",
            "Sections this worker rendered and committed.",
            load(&self.sections_done),
        );
        counter(
            "lsfm_worker_assemblies_done_total",
            "Job assemblies this worker committed.",
            load(&self.assemblies_done),
        );
        counter(
            "lsfm_worker_tasks_failed_total",
            "Tasks that failed on this worker.",
            load(&self.tasks_failed),
        );
        counter(
            "lsfm_worker_tasks_released_total",
            "Tasks given back uncommitted (shutdown, job cancelled or failed).",
            load(&self.tasks_released),
        );
        counter(
            "lsfm_worker_commits_refused_total",
            "Commits refused: the lease was taken over or the job ended.",
            load(&self.commits_refused),
        );
        let _ = writeln!(
            s,
            "# HELP lsfm_worker_queue_up Whether the last claim reached the queue's database."
        );
        let _ = writeln!(s, "# TYPE lsfm_worker_queue_up gauge");
        let up = u8::from(self.queue_up.load(Ordering::Relaxed));
        let _ = writeln!(s, "lsfm_worker_queue_up {up}");
        let h = self.seconds.lock().unwrap_or_else(|p| p.into_inner());
        let name = "lsfm_worker_section_seconds";
        let _ = writeln!(s, "# HELP {name} Render seconds of each committed section.");
        let _ = writeln!(s, "# TYPE {name} histogram");
        let mut cumulative = 0;
        for (b, n) in SECTION_BUCKETS_S.iter().zip(h.counts) {
            cumulative += n;
            let _ = writeln!(s, "{name}_bucket{{le=\"{b}\"}} {cumulative}");
        }
        cumulative += h.counts[SECTION_BUCKETS_S.len()];
        let _ = writeln!(s, "{name}_bucket{{le=\"+Inf\"}} {cumulative}");
        let _ = writeln!(s, "{name}_sum {}", h.sum);
        let _ = writeln!(s, "{name}_count {cumulative}");
        s
    }
}

/// Serves `/healthz` and `/metrics` on `listener` until `stop` is cancelled.
pub async fn serve(
    listener: tokio::net::TcpListener,
    metrics: Arc<WorkerMetrics>,
    stop: CancellationToken,
) -> std::io::Result<()> {
    let app = Router::new()
        .route("/healthz", get(healthz))
        .route("/metrics", get(exposition))
        .with_state(metrics);
    axum::serve(listener, app)
        .with_graceful_shutdown(async move { stop.cancelled().await })
        .await
}

async fn healthz(State(m): State<Arc<WorkerMetrics>>) -> Response {
    if m.queue_up.load(Ordering::Relaxed) {
        (StatusCode::OK, "ok\n").into_response()
    } else {
        (
            StatusCode::SERVICE_UNAVAILABLE,
            "the queue's database is unreachable\n",
        )
            .into_response()
    }
}

async fn exposition(State(m): State<Arc<WorkerMetrics>>) -> Response {
    (
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        m.render(),
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_histogram_is_cumulative_with_sum_and_count() {
        let m = WorkerMetrics::default();
        m.section_done(0.5);
        m.section_done(0.5);
        m.section_done(400.0);
        m.released();
        let t = m.render();
        assert!(t.contains("lsfm_worker_sections_done_total 3\n"), "{t}");
        assert!(t.contains("lsfm_worker_tasks_released_total 1\n"), "{t}");
        assert!(
            t.contains("lsfm_worker_section_seconds_bucket{le=\"0.25\"} 0\n"),
            "{t}"
        );
        assert!(
            t.contains("lsfm_worker_section_seconds_bucket{le=\"0.5\"} 2\n"),
            "{t}"
        );
        assert!(
            t.contains("lsfm_worker_section_seconds_bucket{le=\"300\"} 2\n"),
            "{t}"
        );
        assert!(
            t.contains("lsfm_worker_section_seconds_bucket{le=\"+Inf\"} 3\n"),
            "{t}"
        );
        assert!(t.contains("lsfm_worker_section_seconds_count 3\n"), "{t}");
        assert!(t.contains("lsfm_worker_section_seconds_sum 401\n"), "{t}");
    }
}
