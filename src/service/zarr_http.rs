//! `GET /v1/jobs/{id}/zarr/{path}`: a job's `stack.ome.zarr` served as a static Zarr store,
//! so zarr-python, napari (napari-ome-zarr), vizarr and Neuroglancer open a job by URL while
//! it renders: a chunk not written yet is 404, which Zarr readers take as the fill value.
//! Byte ranges (`Range: bytes=a-b`, `a-`, `-n`; 206, or 416 outside the object), a strong
//! `ETag` from the file's length and modification time (`If-None-Match`: 304), and CORS
//! headers for the origins `lsfm serve --cors-origin` allows (none by default: no CORS
//! headers at all).

use super::error::ApiError;
use super::Shared;
use crate::output::omezarr::STACK_ZARR;
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use std::sync::Arc;
use std::time::UNIX_EPOCH;

/// Whether `path` is a store key we serve: components of letters, digits, `.`, `_`, `-`,
/// none empty, `.` or `..` (so it cannot leave the store).
fn valid_key(path: &str) -> bool {
    !path.is_empty()
        && path.len() <= 512
        && path.split('/').all(|c| {
            !c.is_empty()
                && c != "."
                && c != ".."
                && c.bytes()
                    .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
        })
}

/// The byte range a `Range` header asks of an object of `len` bytes: `Ok(None)` for the
/// whole object (no header, a unit other than bytes, or several ranges, which we serve
/// whole), `Err(())` where it lies outside the object.
fn byte_range(h: Option<&HeaderValue>, len: u64) -> Result<Option<(u64, u64)>, ()> {
    let Some(spec) = h
        .and_then(|v| v.to_str().ok())
        .and_then(|s| s.trim().strip_prefix("bytes="))
    else {
        return Ok(None);
    };
    if spec.contains(',') {
        return Ok(None);
    }
    let (a, b) = spec.split_once('-').ok_or(())?;
    let (a, b) = (a.trim(), b.trim());
    let (start, end) = if a.is_empty() {
        // the last n bytes
        let n: u64 = b.parse().map_err(|_| ())?;
        if n == 0 {
            return Err(());
        }
        (len.saturating_sub(n), len.saturating_sub(1))
    } else {
        let start: u64 = a.parse().map_err(|_| ())?;
        let end = if b.is_empty() {
            len.saturating_sub(1)
        } else {
            b.parse::<u64>().map_err(|_| ())?.min(len.saturating_sub(1))
        };
        (start, end)
    };
    if len == 0 || start >= len || end < start {
        return Err(());
    }
    Ok(Some((start, end)))
}

/// CORS headers for the request's `Origin`, when the service allows it.
fn cors(s: &Shared, req: &HeaderMap, out: &mut HeaderMap) {
    let Some(origin) = req.get(header::ORIGIN).and_then(|o| o.to_str().ok()) else {
        return;
    };
    let allowed = &s.config.cors_origins;
    let any = allowed.iter().any(|a| a == "*");
    if !any && !allowed.iter().any(|a| a == origin) {
        return;
    }
    if let Ok(v) = HeaderValue::from_str(if any { "*" } else { origin }) {
        out.insert(header::ACCESS_CONTROL_ALLOW_ORIGIN, v);
    }
    out.insert(header::VARY, HeaderValue::from_static("Origin"));
    out.insert(
        header::ACCESS_CONTROL_EXPOSE_HEADERS,
        HeaderValue::from_static("Content-Range, Content-Length, ETag, Accept-Ranges"),
    );
}

/// `GET /v1/jobs/{id}/zarr/{path}`.
pub async fn get_zarr(
    State(s): State<Arc<Shared>>,
    Path((id, key)): Path<(String, String)>,
    req: HeaderMap,
) -> Result<Response, ApiError> {
    let (rec, _) = super::routes::find(&s, &id).await?;
    if !rec.outputs.ome_zarr {
        return Err(ApiError::NotFound(format!(
            "job {id} writes no OME-Zarr (outputs.ome_zarr is false)"
        )));
    }
    let missing = || ApiError::NotFound(format!("no {key} in job {id}'s {STACK_ZARR}"));
    if !valid_key(&key) {
        return Err(missing());
    }
    let path = s.store.out_dir(&id).join(STACK_ZARR).join(&key);
    let meta = match tokio::fs::metadata(&path).await {
        Ok(m) if m.is_file() => m,
        _ => return Err(missing()),
    };
    let len = meta.len();
    let mtime = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    let etag = format!("\"{len:x}-{mtime:x}\"");
    let mut headers = HeaderMap::new();
    cors(&s, &req, &mut headers);
    if let Ok(v) = HeaderValue::from_str(&etag) {
        headers.insert(header::ETAG, v);
    }
    headers.insert(header::ACCEPT_RANGES, HeaderValue::from_static("bytes"));
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static(if key.ends_with("zarr.json") {
            "application/json"
        } else {
            "application/octet-stream"
        }),
    );
    let matches = req
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == etag || t.trim() == "*"));
    if matches {
        return Ok((StatusCode::NOT_MODIFIED, headers).into_response());
    }
    let range = match byte_range(req.get(header::RANGE), len) {
        Ok(r) => r,
        Err(()) => {
            if let Ok(v) = HeaderValue::from_str(&format!("bytes */{len}")) {
                headers.insert(header::CONTENT_RANGE, v);
            }
            return Ok((StatusCode::RANGE_NOT_SATISFIABLE, headers).into_response());
        }
    };
    let bytes = tokio::fs::read(&path)
        .await
        .map_err(|e| ApiError::Internal(format!("{key} of job {id}: {e}")))?;
    Ok(match range {
        // the file may have been rewritten since its metadata was read: clamp to it
        Some((a, b)) if (a as usize) < bytes.len() => {
            let b = (b as usize).min(bytes.len() - 1);
            if let Ok(v) = HeaderValue::from_str(&format!("bytes {a}-{b}/{}", bytes.len())) {
                headers.insert(header::CONTENT_RANGE, v);
            }
            (
                StatusCode::PARTIAL_CONTENT,
                headers,
                bytes[a as usize..=b].to_vec(),
            )
                .into_response()
        }
        _ => (StatusCode::OK, headers, bytes).into_response(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn store_keys_cannot_leave_the_store() {
        for ok in ["zarr.json", "0/c/1/0/0/0", "labels/label/zarr.json"] {
            assert!(valid_key(ok), "{ok}");
        }
        for bad in [
            "",
            "../job.json",
            "0/../../x",
            "/etc/passwd",
            "a//b",
            "a/./b",
            "a b",
            "%2e%2e",
        ] {
            assert!(!valid_key(bad), "{bad}");
        }
    }

    #[test]
    fn byte_ranges_follow_rfc_9110() {
        let h = |s: &str| HeaderValue::from_str(s).unwrap();
        assert_eq!(byte_range(None, 10), Ok(None));
        assert_eq!(byte_range(Some(&h("bytes=2-5")), 10), Ok(Some((2, 5))));
        assert_eq!(byte_range(Some(&h("bytes=2-")), 10), Ok(Some((2, 9))));
        assert_eq!(byte_range(Some(&h("bytes=-3")), 10), Ok(Some((7, 9))));
        assert_eq!(byte_range(Some(&h("bytes=5-100")), 10), Ok(Some((5, 9))));
        assert_eq!(byte_range(Some(&h("bytes=10-")), 10), Err(()));
        assert_eq!(byte_range(Some(&h("bytes=5-2")), 10), Err(()));
        assert_eq!(byte_range(Some(&h("bytes=x-2")), 10), Err(()));
        assert_eq!(byte_range(Some(&h("bytes=0-1,4-5")), 10), Ok(None));
        assert_eq!(byte_range(Some(&h("items=0-1")), 10), Ok(None));
    }
}
