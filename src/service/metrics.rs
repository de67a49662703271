//! Counters for `GET /metrics`, in the Prometheus text format (version 0.0.4).

use super::jobs::Jobs;
use super::record::JobStatus;
use std::fmt::Write;
use std::sync::atomic::{AtomicU64, Ordering};

/// Monotonic counters; gauges are read from the job table when scraped.
#[derive(Debug, Default)]
pub struct Metrics {
    pub jobs_submitted: AtomicU64,
    pub jobs_rejected_queue_full: AtomicU64,
    pub jobs_rejected_invalid: AtomicU64,
    pub sections_rendered: AtomicU64,
    pub samples_rendered: AtomicU64,
    /// Render time of finished sections, in microseconds.
    pub render_micros: AtomicU64,
    pub job_panics: AtomicU64,
    /// Submissions whose scene is being built now, and the most there have been at once.
    pub builds_running: AtomicU64,
    pub builds_running_max: AtomicU64,
    /// Finished jobs deleted on request (DELETE) and by the retention policy.
    pub jobs_deleted_request: AtomicU64,
    pub jobs_deleted_retention: AtomicU64,
}

/// Counts a submission's build as running while it lives.
pub struct BuildRunning<'a>(&'a Metrics);

impl Drop for BuildRunning<'_> {
    fn drop(&mut self) {
        self.0.builds_running.fetch_sub(1, Ordering::AcqRel);
    }
}

impl Metrics {
    /// Counts one rendered section.
    pub fn section(&self, samples: u64, seconds: f64) {
        self.sections_rendered.fetch_add(1, Ordering::Relaxed);
        self.samples_rendered.fetch_add(samples, Ordering::Relaxed);
        self.render_micros
            .fetch_add((seconds * 1e6) as u64, Ordering::Relaxed);
    }

    /// Marks a build as running until the guard is dropped.
    pub fn build_started(&self) -> BuildRunning<'_> {
        let now = self.builds_running.fetch_add(1, Ordering::AcqRel) + 1;
        self.builds_running_max.fetch_max(now, Ordering::AcqRel);
        BuildRunning(self)
    }

    /// Mean seconds per section so far (None before the first).
    pub fn mean_section_seconds(&self) -> Option<f64> {
        let n = self.sections_rendered.load(Ordering::Relaxed);
        (n > 0).then(|| self.render_micros.load(Ordering::Relaxed) as f64 * 1e-6 / n as f64)
    }

    /// The exposition text.
    pub fn render(&self, jobs: &Jobs) -> String {
        let mut s = String::new();
        let mut metric = |name: &str, kind: &str, help: &str, lines: &[(String, String)]| {
            let _ = writeln!(s, "# HELP {name} {help}");
            let _ = writeln!(s, "# TYPE {name} {kind}");
            for (labels, v) in lines {
                let _ = writeln!(s, "{name}{labels} {v}");
            }
        };
        let one = |v: String| vec![(String::new(), v)];
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed).to_string();
        metric(
            "lsfm_queue_depth",
            "gauge",
            "Jobs waiting for a worker.",
            &one(jobs.queue_depth().to_string()),
        );
        let counts = jobs.counts();
        let by_status: Vec<(String, String)> = JobStatus::ALL
            .iter()
            .zip(counts)
            .map(|(st, n)| (format!("{{status=\"{}\"}}", st.as_str()), n.to_string()))
            .collect();
        metric("lsfm_jobs", "gauge", "Jobs by status.", &by_status);
        metric(
            "lsfm_store_bytes",
            "gauge",
            "Bytes the job store's folders take on disk (every job, any status).",
            &one(jobs.store_bytes().to_string()),
        );
        metric(
            "lsfm_jobs_deleted_total",
            "counter",
            "Finished jobs deleted.",
            &[
                (
                    "{reason=\"request\"}".into(),
                    load(&self.jobs_deleted_request),
                ),
                (
                    "{reason=\"retention\"}".into(),
                    load(&self.jobs_deleted_retention),
                ),
            ],
        );
        metric(
            "lsfm_builds_running",
            "gauge",
            "Submissions whose scene is being built (at most one per core).",
            &one(load(&self.builds_running)),
        );
        metric(
            "lsfm_builds_running_max",
            "gauge",
            "The most submissions built at once since the server started.",
            &one(load(&self.builds_running_max)),
        );
        metric(
            "lsfm_jobs_submitted_total",
            "counter",
            "Jobs accepted (202).",
            &one(load(&self.jobs_submitted)),
        );
        metric(
            "lsfm_jobs_rejected_total",
            "counter",
            "Submissions refused.",
            &[
                (
                    "{reason=\"queue_full\"}".into(),
                    load(&self.jobs_rejected_queue_full),
                ),
                (
                    "{reason=\"invalid\"}".into(),
                    load(&self.jobs_rejected_invalid),
                ),
            ],
        );
        metric(
            "lsfm_sections_rendered_total",
            "counter",
            "Sections rendered by this process.",
            &one(load(&self.sections_rendered)),
        );
        metric(
            "lsfm_samples_rendered_total",
            "counter",
            "Monte Carlo samples of the sections rendered by this process.",
            &one(load(&self.samples_rendered)),
        );
        let secs = self.render_micros.load(Ordering::Relaxed) as f64 * 1e-6;
        metric(
            "lsfm_render_seconds_total",
            "counter",
            "Seconds spent rendering sections.",
            &one(format!("{secs}")),
        );
        let sps = if secs > 0.0 {
            self.samples_rendered.load(Ordering::Relaxed) as f64 / secs
        } else {
            0.0
        };
        metric(
            "lsfm_samples_per_second",
            "gauge",
            "Samples rendered per second of render time (mean over this process).",
            &one(format!("{sps}")),
        );
        metric(
            "lsfm_job_panics_total",
            "counter",
            "Renders that panicked (the job failed, the server kept running).",
            &one(load(&self.job_panics)),
        );
        s
    }
}
