//! `ApiError`: every way a request can fail, mapped to one HTTP status and a JSON body
//! `{ "error": ..., "issues": [{ "path", "message" }] }`.

use crate::spec::SpecIssue;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use thiserror::Error;

/// Why a request was refused or failed.
#[derive(Debug, Error)]
pub enum ApiError {
    #[error("{message}")]
    BadRequest {
        message: String,
        issues: Vec<SpecIssue>,
    },
    #[error("the job spec is not valid")]
    Invalid(Vec<SpecIssue>),
    #[error("the request body is over the limit of {limit} bytes (--max-body-bytes)")]
    TooLarge { limit: usize },
    #[error("the body must be JSON (Content-Type: application/json), got {0}")]
    UnsupportedMediaType(String),
    #[error("{0}")]
    NotFound(String),
    #[error("{0}")]
    Conflict(String),
    #[error("the queue is full ({limit} jobs waiting, --max-queued); retry later")]
    QueueFull { limit: usize, retry_after_s: u64 },
    #[error("missing bearer token (Authorization: Bearer ...)")]
    Unauthorized,
    #[error("wrong bearer token")]
    Forbidden,
    #[error("method not allowed")]
    MethodNotAllowed,
    /// 503 with Retry-After: the server is shutting down, or what the request needs (the
    /// shared queue's database, the store) is away for now; says which.
    #[error("{0}")]
    Unavailable(String),
    #[error("the job store is out of space: {0}")]
    InsufficientStorage(String),
    #[error("internal error: {0}")]
    Internal(String),
}

impl ApiError {
    /// The 503 of a server that is shutting down.
    pub fn shutting_down() -> Self {
        ApiError::Unavailable("the server is shutting down".into())
    }

    /// A 400 that names the offending field (a query or path parameter).
    pub fn bad_field(path: &str, message: impl Into<String>) -> Self {
        let message = message.into();
        ApiError::BadRequest {
            message: format!("{path}: {message}"),
            issues: vec![SpecIssue {
                path: path.into(),
                message,
            }],
        }
    }

    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::BadRequest { .. } => StatusCode::BAD_REQUEST,
            ApiError::Invalid(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::TooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Conflict(_) => StatusCode::CONFLICT,
            ApiError::QueueFull { .. } => StatusCode::TOO_MANY_REQUESTS,
            ApiError::Unauthorized => StatusCode::UNAUTHORIZED,
            ApiError::Forbidden => StatusCode::FORBIDDEN,
            ApiError::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            ApiError::Unavailable(_) => StatusCode::SERVICE_UNAVAILABLE,
            ApiError::InsufficientStorage(_) => StatusCode::INSUFFICIENT_STORAGE,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    fn issues(&self) -> Vec<SpecIssue> {
        match self {
            ApiError::BadRequest { issues, .. } | ApiError::Invalid(issues) => issues.clone(),
            ApiError::TooLarge { limit } => vec![SpecIssue {
                path: String::new(),
                message: format!("body size limit: {limit} bytes"),
            }],
            _ => Vec::new(),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.status();
        if status.is_server_error() {
            tracing::error!(error = %self, "request failed");
        }
        let body = serde_json::json!({ "error": self.to_string(), "issues": self.issues() });
        let mut resp = (status, axum::Json(body)).into_response();
        let headers = resp.headers_mut();
        match &self {
            ApiError::QueueFull { retry_after_s, .. } => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from(*retry_after_s));
            }
            ApiError::Unauthorized => {
                headers.insert(
                    header::WWW_AUTHENTICATE,
                    HeaderValue::from_static("Bearer realm=\"lsfm\""),
                );
            }
            ApiError::Unavailable(_) => {
                headers.insert(header::RETRY_AFTER, HeaderValue::from(5u64));
            }
            _ => {}
        }
        resp
    }
}

/// Failure to start or run the service itself (not a request's fault).
#[derive(Debug, Error)]
pub enum ServiceError {
    #[error("binding {addr}: {source}")]
    Bind {
        addr: std::net::SocketAddr,
        source: std::io::Error,
    },
    #[error("job store {path}: {source}")]
    Store {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("server: {0}")]
    Serve(std::io::Error),
    /// A setting that would make the server unsafe or unusable.
    #[error("{0}")]
    Config(String),
    /// The shared queue (`--queue`) could not be reached or set up.
    #[error("{0}")]
    Queue(#[from] crate::queue::QueueError),
}
