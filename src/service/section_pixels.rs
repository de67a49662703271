//! `GET /v1/jobs/{id}/sections/{k}/pixels/{layer}`: one finished section's channel (or its
//! label image) as raw little-endian samples, read from the job's `stack.ome.zarr`. A
//! browser has no zstd decoder for the store's chunks (the Compression Streams API knows
//! gzip and deflate only), so the viewer page (`viewer/`) reads its pixels here instead.

use super::error::ApiError;
use super::routes::{find, require_rendered, section_index};
use super::Shared;
use crate::output::omezarr::{read_plane, Plane, PlaneLayer, STACK_ZARR};
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::{IntoResponse, Response};
use std::sync::Arc;

/// Response headers giving the plane's size and sample type.
pub const WIDTH_HEADER: &str = "x-lsfm-width";
pub const HEIGHT_HEADER: &str = "x-lsfm-height";
pub const SAMPLE_TYPE_HEADER: &str = "x-lsfm-sample-type";

/// The `{layer}` of the path: a channel's 0-based index in the job's order, or `label`.
fn parse_layer(s: &str) -> Result<PlaneLayer, ApiError> {
    if s == "label" {
        return Ok(PlaneLayer::Labels);
    }
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
        // an index past any job's channels (too large even for the parse) is a channel
        // that is not there, as any index past the job's own count is
        return s
            .parse()
            .map(PlaneLayer::Channel)
            .map_err(|_| ApiError::NotFound(format!("the job has no channel {s}")));
    }
    s.parse().map(PlaneLayer::Channel).map_err(|_| {
        ApiError::bad_field(
            "layer",
            format!("must be a channel index (0, 1, …) or label, got {s:?}"),
        )
    })
}

/// `GET /v1/jobs/{id}/sections/{k}/pixels/{layer}`.
pub async fn get_pixels(
    State(s): State<Arc<Shared>>,
    Path((id, k, layer)): Path<(String, String, String)>,
) -> Result<Response, ApiError> {
    let (rec, _) = find(&s, &id).await?;
    let k = section_index(&rec, &k)?;
    let layer = parse_layer(&layer)?;
    if !rec.outputs.ome_zarr {
        return Err(ApiError::NotFound(format!(
            "job {id} writes no OME-Zarr (outputs.ome_zarr is false): no pixels to serve"
        )));
    }
    require_rendered(&rec, k)?;
    let dir = s.store.out_dir(&id);
    let read = tokio::task::spawn_blocking(move || read_plane(&dir, k as u64, layer))
        .await
        .map_err(|e| ApiError::Internal(e.to_string()))?
        .map_err(|e| ApiError::Internal(format!("job {id}'s {STACK_ZARR}: {e}")))?;
    let Some((w, h, plane)) = read else {
        return Err(ApiError::NotFound(match layer {
            PlaneLayer::Channel(c) => format!("job {id} has no channel {c}"),
            PlaneLayer::Labels => format!("job {id}'s {STACK_ZARR} has no label image"),
        }));
    };
    let (kind, bytes): (&'static str, Vec<u8>) = match plane {
        Plane::Image(v) => ("float32", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Plane::Labels(v) => ("uint32", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
    };
    let mut headers = HeaderMap::new();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/octet-stream"),
    );
    headers.insert(WIDTH_HEADER, HeaderValue::from(w));
    headers.insert(HEIGHT_HEADER, HeaderValue::from(h));
    headers.insert(SAMPLE_TYPE_HEADER, HeaderValue::from_static(kind));
    Ok((headers, bytes).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_are_channel_indices_or_label() {
        assert_eq!(parse_layer("0").ok(), Some(PlaneLayer::Channel(0)));
        assert_eq!(parse_layer("12").ok(), Some(PlaneLayer::Channel(12)));
        assert_eq!(
            parse_layer("39577469769798877184")
                .err()
                .map(|e| e.status()),
            Some(axum::http::StatusCode::NOT_FOUND)
        );
        assert_eq!(parse_layer("label").ok(), Some(PlaneLayer::Labels));
        for bad in ["", "-1", "GFP", "1.5", "labels"] {
            assert!(parse_layer(bad).is_err(), "{bad}");
        }
    }
}
