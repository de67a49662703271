//! `POST /v1/jobs`: a job document checked (parsed, validated, every file it names read and
//! its memory estimated; the specimen's grid is built when the job renders) off the async
//! runtime, one check per core at most, then stored durably before the 202.

use super::error::ApiError;
use super::record::{now_ms, JobRecord, JobStatus};
use super::request_body::{is_json, read_limited};
use super::Shared;
use crate::job::{self, JobError};
use axum::body::Body;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::json;
use std::collections::BTreeSet;
use std::sync::Arc;

/// `POST /v1/jobs`.
pub async fn submit(
    State(s): State<Arc<Shared>>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    is_json(&headers)?;
    let bytes = read_limited(body, &headers, s.config.max_body_bytes).await?;
    let text = String::from_utf8(bytes).map_err(|e| ApiError::BadRequest {
        message: format!("the body is not UTF-8 text: {e}"),
        issues: Vec::new(),
    })?;
    let retry = retry_after_s(&s);
    s.jobs
        .check_room(retry)
        .inspect_err(|e| count_refusal(&s, e))?;
    // parse, validate, read the job's files and estimate it off the runtime
    let permit = s
        .checking
        .clone()
        .acquire_owned()
        .await
        .map_err(|_| ApiError::shutting_down())?;
    // the permit moves into the check: it is held until the check ends, also when the
    // client disconnects and this handler is dropped; the same blocking call then stores
    // the job (one hand-off to a blocking thread per submission, not two)
    let worker = s.clone();
    let stored = tokio::task::spawn_blocking(move || {
        let running = worker.metrics.build_started();
        let checked = job::check(&text, &worker.config.limits, &worker.files);
        drop(running);
        drop(permit);
        store_checked(&worker, checked, text, retry)
    })
    .await
    .map_err(|e| ApiError::Internal(format!("checking the job: {e}")))?;
    let rec = stored?;
    let id = rec.id.clone();
    tracing::info!(id = %id, name = %rec.name, sections = rec.sections_total, "job queued");
    s.metrics
        .jobs_submitted
        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let url = format!("/v1/jobs/{id}");
    let mut resp = (
        StatusCode::ACCEPTED,
        Json(json!({
            "id": id,
            "status": "queued",
            "status_url": url,
            "events_url": format!("{url}/events"),
        })),
    )
        .into_response();
    if let Ok(v) = HeaderValue::from_str(&url) {
        resp.headers_mut().insert(header::LOCATION, v);
    }
    Ok(resp)
}

/// The first record of a checked job (its id still to be given).
pub(super) fn record_of(prepared: &job::Checked, created: u64) -> JobRecord {
    let o = &prepared.spec.outputs;
    let sections = prepared.spec.stack.positions().len();
    JobRecord {
        id: String::new(),
        name: prepared.spec.name.clone(),
        status: JobStatus::Queued,
        created_unix_ms: created,
        started_unix_ms: None,
        finished_unix_ms: None,
        error: None,
        failure: None,
        sections_total: sections,
        samples_per_section: prepared.estimate.samples / sections.max(1) as u64,
        outputs: super::record::Outputs {
            exr: o.exr,
            png: o.png,
            spectra: o.spectra,
            ome_zarr: o.ome_zarr,
        },
        attempts: 0,
        resumed_sections: 0,
        sections_done: BTreeSet::new(),
        render_seconds: 0.0,
        warnings: prepared.warnings.clone(),
        adopted: false,
    }
}

/// After the check (blocking): a queue slot, the record, and the job stored durably before
/// it is queued.
fn store_checked(
    s: &Arc<Shared>,
    checked: Result<job::Checked, JobError>,
    text: String,
    retry: u64,
) -> Result<JobRecord, ApiError> {
    let prepared = match checked {
        Ok(p) => p,
        Err(e) => {
            s.metrics
                .jobs_rejected_invalid
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            return Err(match &e {
                JobError::Spec(se) if se.is_syntax() => ApiError::BadRequest {
                    message: format!("the body is not valid JSON: {e}"),
                    issues: e.issues(),
                },
                _ if e.is_input_error() => ApiError::Invalid(e.issues()),
                _ => ApiError::Internal(e.to_string()),
            });
        }
    };
    let reservation = s.jobs.reserve(retry).inspect_err(|e| count_refusal(s, e))?;
    let created = now_ms();
    let mut rec = record_of(&prepared, created);
    drop(prepared);
    let stored = s.store.allocate(created).and_then(|id| {
        rec.id = id;
        s.store.create(&rec, &text).inspect_err(|_| {
            // never acknowledged: nothing of it may stay behind
            s.store.discard(&rec.id);
        })
    });
    let bytes = stored.map_err(|e| match &e {
        super::ServiceError::Store { source, .. } if crate::output::is_disk_full(source) => {
            ApiError::InsufficientStorage(e.to_string())
        }
        _ => ApiError::Internal(e.to_string()),
    })?;
    if let Some(q) = &s.queue {
        put_on_queue(s, q, &rec, &text)?;
    }
    reservation.commit(rec.clone(), bytes);
    Ok(rec)
}

/// On a queue node: the stored job on the shared queue, waiting for one of this node's
/// `--workers` slots, so that every API node can show, watch and cancel it from now on
/// (blocking: on the check's thread, before the 202). When the queue's database cannot be
/// reached, the job is deleted again and the submission refused with 503.
fn put_on_queue(
    s: &Shared,
    q: &crate::queue::PgQueue,
    rec: &JobRecord,
    text: &str,
) -> Result<(), ApiError> {
    let out_key = super::store::Store::out_key(&rec.id);
    let job = crate::queue::pg::NewJob {
        id: &rec.id,
        name: &rec.name,
        request: text,
        out_key: &out_key,
        sections: rec.sections_total,
        max_attempts: s.config.max_attempts,
    };
    let Err(e) = tokio::runtime::Handle::current().block_on(q.submit(&job)) else {
        return Ok(());
    };
    tracing::warn!(error = %e, "could not put the job on the shared queue: refused");
    if let Err(d) = s.store.delete(&rec.id) {
        tracing::error!(id = %rec.id, error = %d, "could not remove the refused job's folder");
    }
    Err(ApiError::Unavailable(format!(
        "the shared queue is away ({e}): the job was not accepted; try again"
    )))
}

pub fn count_refusal(s: &Shared, e: &ApiError) {
    if matches!(e, ApiError::QueueFull { .. }) {
        s.metrics
            .jobs_rejected_queue_full
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Retry-After for a full queue: about the time a few sections take, 1–60 s.
pub fn retry_after_s(s: &Shared) -> u64 {
    let per_section = s.metrics.mean_section_seconds().unwrap_or(1.0);
    (per_section * 4.0).ceil().clamp(1.0, 60.0) as u64
}
