//! Errors of the job spec layer: every one names the JSON path of the field at fault.

use serde::Serialize;
use thiserror::Error;

/// One offending field: its JSON path (`channels[0].excitation_nm`) and what is wrong with it,
/// phrased as the expectation and the value given (`must be within 350–800 nm, got 900`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct SpecIssue {
    pub path: String,
    pub message: String,
}

impl std::fmt::Display for SpecIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.path.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.path, self.message)
        }
    }
}

/// Why a job document was refused.
#[derive(Debug, Error)]
pub enum SpecError {
    /// Not JSON, or not the shape of a job spec (unknown field, wrong type, missing field).
    #[error("{}", parse_display(path, message))]
    Parse {
        path: String,
        message: String,
        kind: &'static str,
    },
    /// Well-formed but with values out of range; every offending field is listed.
    #[error("{}", .0.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<SpecIssue>),
}

fn parse_display(path: &str, message: &str) -> String {
    if path.is_empty() {
        message.to_string()
    } else {
        format!("{path}: {message}")
    }
}

impl SpecError {
    /// The offending fields, one per issue.
    pub fn issues(&self) -> Vec<SpecIssue> {
        match self {
            SpecError::Parse { path, message, .. } => vec![SpecIssue {
                path: path.clone(),
                message: message.clone(),
            }],
            SpecError::Invalid(v) => v.clone(),
        }
    }

    /// Whether the document is not even JSON (as opposed to JSON that is not a valid job).
    pub fn is_syntax(&self) -> bool {
        matches!(self, SpecError::Parse { kind: "syntax", .. })
    }
}
