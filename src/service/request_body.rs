//! Request bodies: the JSON media type, and a body read up to a limit (the rest drained,
//! so a client still sending reads the 413 instead of a reset).

use super::error::ApiError;
use axum::body::Body;
use axum::http::{header, HeaderMap};
use futures_util::StreamExt;

/// Refuses a body that is not declared as JSON (`application/json` or `application/*+json`).
pub fn is_json(headers: &HeaderMap) -> Result<(), ApiError> {
    let ct = headers
        .get(header::CONTENT_TYPE)
        .map(|v| String::from_utf8_lossy(v.as_bytes()).into_owned());
    let Some(ct) = ct else {
        return Err(ApiError::UnsupportedMediaType("no Content-Type".into()));
    };
    let essence = ct
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
    {
        Ok(())
    } else {
        Err(ApiError::UnsupportedMediaType(ct))
    }
}

/// Reads the body, refusing it as soon as it passes `limit` bytes.
pub async fn read_limited(
    body: Body,
    headers: &HeaderMap,
    limit: usize,
) -> Result<Vec<u8>, ApiError> {
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    let mut stream = body.into_data_stream();
    if declared.is_some_and(|n| n > limit as u64) {
        drain(&mut stream).await;
        return Err(ApiError::TooLarge { limit });
    }
    let mut buf = Vec::new();
    while let Some(chunk) = stream.next().await {
        let chunk = chunk.map_err(|e| ApiError::BadRequest {
            message: format!("could not read the request body: {e}"),
            issues: Vec::new(),
        })?;
        if buf.len() + chunk.len() > limit {
            drain(&mut stream).await;
            return Err(ApiError::TooLarge { limit });
        }
        buf.extend_from_slice(&chunk);
    }
    Ok(buf)
}

/// Most of a refused body read and thrown away, and for how long at most.
const DRAIN_BYTES: usize = 16 << 20;
const DRAIN_TIME: std::time::Duration = std::time::Duration::from_secs(2);

/// Reads and discards what is left of a refused body, up to [`DRAIN_BYTES`] and
/// [`DRAIN_TIME`]: a client still sending then reads the 413, where closing the socket on
/// unread data would reset the connection under it.
async fn drain(stream: &mut axum::body::BodyDataStream) {
    let read = async {
        let mut n = 0;
        while let Some(Ok(chunk)) = stream.next().await {
            n += chunk.len();
            if n > DRAIN_BYTES {
                break;
            }
        }
    };
    let _ = tokio::time::timeout(DRAIN_TIME, read).await;
}
