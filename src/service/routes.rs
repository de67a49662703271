//! The HTTP API. [`ROUTES`] is the one list of routes: the router is built from it and a test
//! checks it against api/openapi.yaml, so the two cannot drift apart.

use super::error::ApiError;
use super::events::section_url;
use super::jobs::CancelOutcome;
use super::record::{now_ms, rfc3339, JobRecord, JobStatus};
use super::retention::{self, DeleteError};
use super::store::valid_id;
use super::{auth, sse, stack_tar, submit, ServiceError, Shared};
use crate::output::{is_disk_full, section_exr_name, section_png_name, JobReport};
use axum::extract::rejection::QueryRejection;
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::sse::Sse;
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post, MethodRouter};
use axum::{Json, Router};
use futures_util::Stream;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::broadcast;

type AppState = Arc<Shared>;

/// Every route: (method, path in OpenAPI/axum syntax).
pub const ROUTES: &[(&str, &str)] = &[
    ("POST", "/v1/jobs"),
    ("GET", "/v1/jobs"),
    ("GET", "/v1/jobs/{id}"),
    ("DELETE", "/v1/jobs/{id}"),
    ("POST", "/v1/jobs/{id}/retry"),
    ("GET", "/v1/jobs/{id}/sections/{k}"),
    ("GET", "/v1/jobs/{id}/sections/{k}/pixels/{layer}"),
    ("GET", "/v1/jobs/{id}/spectra"),
    ("GET", "/v1/jobs/{id}/stack"),
    ("GET", "/v1/jobs/{id}/events"),
    ("GET", "/v1/jobs/{id}/zarr/{path}"),
    ("GET", "/v1/dyes"),
    ("GET", "/healthz"),
    ("GET", "/metrics"),
    ("GET", "/"),
    ("GET", "/viewer/{asset}"),
];

/// The handler of a route of [`ROUTES`] (None for a route that has none: a test forbids it).
pub fn handler(method: &str, path: &str) -> Option<MethodRouter<AppState>> {
    Some(match (method, path) {
        ("POST", "/v1/jobs") => post(submit::submit),
        ("GET", "/v1/jobs") => get(list_jobs),
        ("GET", "/v1/jobs/{id}") => get(get_job),
        ("DELETE", "/v1/jobs/{id}") => delete(cancel_or_delete_job),
        ("POST", "/v1/jobs/{id}/retry") => post(retry_job),
        ("GET", "/v1/jobs/{id}/sections/{k}") => get(get_section),
        ("GET", "/v1/jobs/{id}/sections/{k}/pixels/{layer}") => {
            get(super::section_pixels::get_pixels)
        }
        ("GET", "/v1/jobs/{id}/spectra") => get(get_spectra),
        ("GET", "/v1/jobs/{id}/stack") => get(get_stack),
        ("GET", "/v1/jobs/{id}/events") => get(get_events),
        ("GET", "/v1/jobs/{id}/zarr/{path}") => get(super::zarr_http::get_zarr),
        ("GET", "/v1/dyes") => get(get_dyes),
        ("GET", "/healthz") => get(healthz),
        ("GET", "/metrics") => get(metrics),
        ("GET", "/") => get(super::viewer::index),
        ("GET", "/viewer/{asset}") => get(super::viewer::asset),
        _ => return None,
    })
}

/// The application: /v1 behind the token check; /healthz, /metrics and the viewer page
/// (`/`, `/viewer/…`: no data of its own) open.
pub fn router(shared: AppState) -> Router {
    let mut v1: Router<AppState> = Router::new();
    let mut open: Router<AppState> = Router::new();
    for &(method, path) in ROUTES {
        let Some(h) = handler(method, path) else {
            tracing::error!(method, path, "route without a handler");
            continue;
        };
        // OpenAPI's {path} is the rest of the URL: axum's wildcard
        let path = &path.replace("{path}", "{*path}");
        if path.starts_with("/v1/") {
            v1 = v1.route(path, h);
        } else {
            open = open.route(path, h);
        }
    }
    let v1 = v1.route_layer(axum::middleware::from_fn_with_state(
        shared.clone(),
        auth::require_token,
    ));
    open.merge(v1)
        .fallback(|| async { ApiError::NotFound("no such route".into()) })
        .method_not_allowed_fallback(|| async { ApiError::MethodNotAllowed })
        .layer(tower_http::trace::TraceLayer::new_for_http())
        .with_state(shared)
}

fn not_found(id: &str) -> ApiError {
    ApiError::NotFound(format!("no job {id}"))
}

/// Looks a job up by the id in the path (ids that are not ids are simply not found); with
/// a shared queue, a job another API node submitted is adopted first.
pub(super) async fn find(s: &Arc<Shared>, id: &str) -> Result<(JobRecord, f64), ApiError> {
    if !valid_id(id) {
        return Err(not_found(id));
    }
    super::adopt::adopt(s, id).await?;
    s.jobs.get(id).ok_or_else(|| not_found(id))
}

/// A job as the API shows it.
fn view(rec: &JobRecord, percent: f64) -> Value {
    let base = format!("/v1/jobs/{}", rec.id);
    let secs = |a: Option<u64>, b: Option<u64>| match (a, b) {
        (Some(a), Some(b)) => Some(b.saturating_sub(a) as f64 / 1000.0),
        _ => None,
    };
    let mut links = json!({
        "self": base,
        "events": format!("{base}/events"),
        "stack": format!("{base}/stack"),
        "sections": rec.sections_done.iter().map(|&k| section_url(&rec.id, k)).collect::<Vec<_>>(),
    });
    if rec.outputs.spectra {
        links["spectra"] = json!(format!("{base}/spectra"));
    }
    if matches!(rec.status, JobStatus::Failed | JobStatus::Cancelled) {
        links["retry"] = json!(format!("{base}/retry"));
    }
    let now = (!rec.status.is_terminal()).then(now_ms);
    json!({
        "id": rec.id,
        "name": rec.name,
        "status": rec.status,
        "created_at": rfc3339(rec.created_unix_ms),
        "started_at": rec.started_unix_ms.map(rfc3339),
        "finished_at": rec.finished_unix_ms.map(rfc3339),
        "error": rec.error,
        "failure": rec.failure,
        "warnings": rec.warnings,
        "attempts": rec.attempts,
        "progress": {
            "sections_done": rec.sections_done.len(),
            "sections_total": rec.sections_total,
            "resumed_sections": rec.resumed_sections,
            "percent": percent,
        },
        "timings": {
            "queued_seconds": secs(Some(rec.created_unix_ms), rec.started_unix_ms.or(now)),
            "elapsed_seconds": secs(rec.started_unix_ms, rec.finished_unix_ms.or(now)),
            "render_seconds": rec.render_seconds,
        },
        "outputs": rec.outputs,
        "links": links,
    })
}

/// `GET /v1/jobs?status=&limit=`.
async fn list_jobs(
    State(s): State<AppState>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> Result<Json<Value>, ApiError> {
    let Query(q) = q.map_err(|e| ApiError::bad_field("query", e.body_text()))?;
    let mut status = None;
    let mut limit = usize::MAX;
    for (k, v) in &q {
        match k.as_str() {
            "status" => {
                status = Some(JobStatus::parse(v).ok_or_else(|| {
                    ApiError::bad_field(
                        "status",
                        format!(
                            "must be one of queued, running, done, failed, cancelled, got {v:?}"
                        ),
                    )
                })?)
            }
            "limit" => {
                // 1 to 2⁶⁴ − 1, as api/openapi.yaml says, on any platform
                let n = v.parse().ok().filter(|&n: &u64| n > 0).ok_or_else(|| {
                    ApiError::bad_field(
                        "limit",
                        format!("must be an integer within 1–{}, got {v:?}", u64::MAX),
                    )
                })?;
                limit = usize::try_from(n).unwrap_or(usize::MAX)
            }
            other => {
                return Err(ApiError::bad_field(
                    other,
                    "unknown query parameter (expected status, limit)",
                ))
            }
        }
    }
    let jobs: Vec<Value> = s
        .jobs
        .list(status)
        .iter()
        .take(limit)
        .map(|(r, p)| view(r, *p))
        .collect();
    Ok(Json(json!({ "jobs": jobs })))
}

/// `GET /v1/jobs/{id}`.
async fn get_job(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    let (rec, p) = find(&s, &id).await?;
    Ok(Json(view(&rec, p)))
}

/// How long a cancel request waits for the render to stop before answering.
const CANCEL_WAIT: Duration = Duration::from_secs(5);

/// `DELETE /v1/jobs/{id}`: cancels an unfinished job (answering once the render has
/// stopped); deletes a finished one (done, failed or cancelled) with its files.
async fn cancel_or_delete_job(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    find(&s, &id).await?;
    match s.jobs.cancel(&id).ok_or_else(|| not_found(&id))? {
        CancelOutcome::WasQueued(rec) => {
            if let Some(q) = &s.queue {
                // an adopted job waiting for this node's follower runs on the queue already
                q.cancel(&id).await.map_err(|e| {
                    tracing::warn!(error = %e, "could not cancel on the shared queue");
                    ApiError::Unavailable(format!(
                        "the shared queue is away ({e}): the job is not cancelled yet; try again"
                    ))
                })?;
            }
            let (storer, cancelled) = (s.clone(), rec.clone());
            tokio::task::spawn_blocking(move || storer.store.save(&cancelled))
                .await
                .map_err(|e| ApiError::Internal(e.to_string()))?
                .map_err(|e| ApiError::Internal(e.to_string()))?;
            s.jobs.announce_terminal(&id);
            tracing::info!(id = %id, "queued job cancelled");
        }
        CancelOutcome::Stopping(mut rx) => {
            let wait = async {
                loop {
                    match rx.recv().await {
                        Ok(ev) if ev.kind.is_terminal() => break,
                        Ok(_) | Err(broadcast::error::RecvError::Lagged(_)) => {
                            if s.jobs.get(&id).is_some_and(|(r, _)| r.status.is_terminal()) {
                                break;
                            }
                        }
                        Err(broadcast::error::RecvError::Closed) => break,
                    }
                }
            };
            if tokio::time::timeout(CANCEL_WAIT, wait).await.is_err() {
                tracing::warn!(id = %id, "render still stopping after {CANCEL_WAIT:?}");
            }
        }
        CancelOutcome::AlreadyCancelled(_) | CancelOutcome::Finished(_) => {
            return delete_finished(&s, &id).await
        }
    }
    let (rec, p) = find(&s, &id).await?;
    Ok(Json(view(&rec, p)))
}

/// Deletes a finished job and its folder.
async fn delete_finished(s: &AppState, id: &str) -> Result<Json<Value>, ApiError> {
    let rec = retention::delete_job(s, id).await.map_err(|e| match e {
        DeleteError::NotFound(_) => not_found(id),
        // it was retried meanwhile (here, or on the shared queue through another node): it
        // runs again
        DeleteError::NotFinished { .. } | DeleteError::RunsOnQueue { .. } => {
            ApiError::Conflict(e.to_string())
        }
        // nothing was deleted
        DeleteError::Queue { .. } => {
            tracing::warn!(error = %e, "could not delete on the shared queue");
            ApiError::Unavailable(format!("{e}; nothing was deleted, try again"))
        }
        _ => ApiError::Internal(e.to_string()),
    })?;
    s.metrics
        .jobs_deleted_request
        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    tracing::info!(id = %id, "finished job deleted");
    Ok(Json(
        json!({ "id": rec.id, "status": rec.status, "deleted": true }),
    ))
}

/// `POST /v1/jobs/{id}/retry`: a failed or cancelled job back in the queue; it resumes,
/// keeping its finished sections. A failed job stays failed until this is asked.
async fn retry_job(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<(StatusCode, Json<Value>), ApiError> {
    find(&s, &id).await?;
    let rec = match s.jobs.retry_record(&id).ok_or_else(|| not_found(&id))? {
        Ok(rec) => rec,
        Err(st) => {
            return Err(ApiError::Conflict(format!(
                "job {id} is {}: only a failed or cancelled job is retried",
                st.as_str()
            )))
        }
    };
    // durable first: a retried job is queued also after a restart
    let (storer, queued) = (s.clone(), rec.clone());
    tokio::task::spawn_blocking(move || storer.store.save(&queued))
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(|e| match &e {
            ServiceError::Store { source, .. } if is_disk_full(source) => {
                ApiError::InsufficientStorage(e.to_string())
            }
            _ => ApiError::Internal(e.to_string()),
        })?;
    if s.queue.is_some() {
        // its follower puts it back on the shared queue (see remote::follow)
        s.retried_on_queue(&id);
    }
    if !s.jobs.requeue(rec) {
        return Err(ApiError::Conflict(format!(
            "job {id} changed meanwhile: it is no longer failed or cancelled"
        )));
    }
    tracing::info!(id = %id, "job retried");
    let (rec, p) = find(&s, &id).await?;
    Ok((StatusCode::ACCEPTED, Json(view(&rec, p))))
}

/// The section index `k` of a path: 404 unless it is one of the job's sections.
pub(super) fn section_index(rec: &JobRecord, k: &str) -> Result<usize, ApiError> {
    let n = rec.sections_total;
    k.parse().ok().filter(|&k| k < n).ok_or_else(|| {
        ApiError::NotFound(format!(
            "no section {k}: job {} has sections 0–{}",
            rec.id,
            n.saturating_sub(1)
        ))
    })
}

/// Section `k` is finished: else 409 while the job may still render it, 404 once it won't.
pub(super) fn require_rendered(rec: &JobRecord, k: usize) -> Result<(), ApiError> {
    if rec.sections_done.contains(&k) {
        return Ok(());
    }
    let (id, status) = (&rec.id, rec.status.as_str());
    Err(if rec.status.is_terminal() {
        ApiError::NotFound(format!(
            "section {k} was not rendered: job {id} is {status}"
        ))
    } else {
        ApiError::Conflict(format!(
            "section {k} is not rendered yet (job {id} is {status})"
        ))
    })
}

/// `GET /v1/jobs/{id}/sections/{k}?format=exr|png`.
async fn get_section(
    State(s): State<AppState>,
    Path((id, k)): Path<(String, String)>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> Result<Response, ApiError> {
    let (rec, _) = find(&s, &id).await?;
    let Query(q) = q.map_err(|e| ApiError::bad_field("query", e.body_text()))?;
    if let Some(other) = q.keys().find(|k| k.as_str() != "format") {
        return Err(ApiError::bad_field(
            other,
            "unknown query parameter (expected format)",
        ));
    }
    let png = match q.get("format").map(String::as_str) {
        None | Some("exr") => false,
        Some("png") => true,
        Some(f) => {
            return Err(ApiError::bad_field(
                "format",
                format!("must be exr or png, got {f:?}"),
            ))
        }
    };
    let k = section_index(&rec, &k)?;
    if png && !rec.outputs.png {
        return Err(ApiError::NotFound(format!(
            "job {id} writes no PNG previews (outputs.png is false)"
        )));
    }
    if !png && !rec.outputs.exr {
        return Err(ApiError::NotFound(format!(
            "job {id} writes no EXR (outputs.exr is false)"
        )));
    }
    require_rendered(&rec, k)?;
    let (file, ctype) = if png {
        (section_png_name(k), "image/png")
    } else {
        (section_exr_name(k), "image/x-exr")
    };
    let bytes = tokio::fs::read(s.store.out_dir(&id).join(&file))
        .await
        .map_err(|e| ApiError::Internal(format!("{file} of job {id}: {e}")))?;
    Ok((
        [
            (header::CONTENT_TYPE, ctype.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("inline; filename=\"{file}\""),
            ),
        ],
        bytes,
    )
        .into_response())
}

/// `GET /v1/jobs/{id}/spectra`: spectra.json, for the sections done so far.
async fn get_spectra(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let (rec, _) = find(&s, &id).await?;
    if !rec.outputs.spectra {
        return Err(ApiError::NotFound(format!(
            "job {id} writes no spectra (outputs.spectra is false)"
        )));
    }
    let out = s.store.out_dir(&id);
    let exr = rec.outputs.exr;
    let written = if rec.status.is_terminal() && !rec.sections_done.is_empty() {
        // written when the run ended
        tokio::fs::read(out.join("spectra.json")).await.ok()
    } else {
        None
    };
    let bytes = match written {
        Some(b) => Some(b),
        None if rec.sections_done.is_empty() => None,
        // still rendering (or a run that could not write it): assembled from the section
        // records, since spectra.json is written when a run ends, never per section
        None => tokio::task::spawn_blocking(move || {
            JobReport::load(&out, exr)
                .and_then(|r| serde_json::to_vec_pretty(&r.spectra_json()).ok())
        })
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?,
    };
    match bytes {
        Some(bytes) => Ok(([(header::CONTENT_TYPE, "application/json")], bytes).into_response()),
        None if rec.status.is_terminal() => Err(ApiError::NotFound(format!(
            "job {id} is {} with no section rendered: no spectra",
            rec.status.as_str()
        ))),
        None => Err(ApiError::Conflict(format!(
            "no section of job {id} is rendered yet (it is {})",
            rec.status.as_str()
        ))),
    }
}

/// `GET /v1/jobs/{id}/stack`: a tar stream of the job's files, section by section.
async fn get_stack(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let (rec, _) = find(&s, &id).await?;
    let body = stack_tar::body(s.clone(), rec.id.clone());
    Ok((
        [
            (header::CONTENT_TYPE, "application/x-tar".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{id}.tar\""),
            ),
        ],
        body,
    )
        .into_response())
}

/// `GET /v1/jobs/{id}/events`: Server-Sent Events, starting with a snapshot.
async fn get_events(
    State(s): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<axum::response::sse::Event, Infallible>>>, ApiError> {
    if !valid_id(&id) {
        return Err(not_found(&id));
    }
    find(&s, &id).await?;
    let (rec, p, rx) = s.jobs.subscribe(&id).ok_or_else(|| not_found(&id))?;
    Ok(sse::stream(s.clone(), &rec, p, rx))
}
async fn get_dyes() -> Json<Value> {
    Json(crate::output::dye_table::json())
}

async fn healthz(State(s): State<AppState>) -> Response {
    if s.shutdown.is_cancelled() {
        return (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(json!({ "status": "shutting down" })),
        )
            .into_response();
    }
    Json(json!({ "status": "ok", "version": env!("CARGO_PKG_VERSION") })).into_response()
}

async fn metrics(State(s): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            "text/plain; version=0.0.4; charset=utf-8",
        )],
        s.metrics.render(&s.jobs),
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_route_has_a_handler() {
        for &(m, p) in ROUTES {
            assert!(handler(m, p).is_some(), "{m} {p} has no handler");
        }
    }
}
