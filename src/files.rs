//! The job's data directory: every file a job names (spectra, curves, morphologies, meshes,
//! volumes) is read through a [`DataDir`], and a failure names the JSON path of the field
//! that named it ([`BuildError`]).

use crate::physics::spectrum::Spectrum;
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// A build failure, with the JSON path of the field at fault.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{path}: {message}")]
pub struct BuildError {
    pub path: String,
    pub message: String,
}

pub fn err(path: impl Into<String>, message: impl Into<String>) -> BuildError {
    BuildError {
        path: path.into(),
        message: message.into(),
    }
}

/// Where a job's files live. Paths in a spec are relative to `root`; with `confined`, an
/// absolute path or one that climbs out with `..` is refused (the service's rule).
#[derive(Clone, Debug)]
pub struct DataDir {
    pub root: PathBuf,
    pub confined: bool,
}

impl DataDir {
    /// A data directory that refuses paths outside it.
    pub fn confined(root: impl Into<PathBuf>) -> Self {
        Self {
            root: root.into(),
            confined: true,
        }
    }

    /// Resolves a spec path, naming `json_path` in errors.
    pub fn resolve(&self, json_path: &str, rel: &str) -> Result<PathBuf, BuildError> {
        let p = Path::new(rel);
        if self.confined {
            let bad = p.is_absolute()
                || p.components().any(|c| {
                    matches!(
                        c,
                        Component::ParentDir | Component::RootDir | Component::Prefix(_)
                    )
                });
            if bad {
                return Err(err(
                    json_path,
                    format!("must be a path inside the job's data directory (relative, without ..), got {rel:?}"),
                ));
            }
        }
        Ok(self.root.join(p))
    }

    /// Reads a binary file named by the spec.
    pub fn read_bytes(&self, json_path: &str, rel: &str) -> Result<Vec<u8>, BuildError> {
        let path = self.resolve(json_path, rel)?;
        std::fs::read(&path)
            .map_err(|e| err(json_path, format!("cannot read {}: {e}", path.display())))
    }

    /// Reads a text file named by the spec.
    pub fn read_text(&self, json_path: &str, rel: &str) -> Result<String, BuildError> {
        let path = self.resolve(json_path, rel)?;
        std::fs::read_to_string(&path)
            .map_err(|e| err(json_path, format!("cannot read {}: {e}", path.display())))
    }

    pub fn csv_points(&self, json_path: &str, rel: &str) -> Result<Vec<[f64; 2]>, BuildError> {
        let text = self.read_text(json_path, rel)?;
        Spectrum::parse_csv_points(&text).map_err(|e| err(json_path, format!("{rel}: {e}")))
    }
}
