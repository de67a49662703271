//! The files a job writes (JOBSPEC.md, "What a job writes"): `job.json`, one
//! `section-NNNN.exr` (and `.png` preview) per section, `spectra.json` and `summary.json`.
//! Every file is written to a temporary name and renamed, so a reader never sees half a file.

pub mod exr;
pub mod png;
pub mod report;

pub use report::{ChannelRecord, JobReport, SectionRecord};

use crate::render::{Scene, SectionResult};
use crate::spec::JobSpec;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Failure writing a job's files.
#[derive(Debug, Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("encoding {what}: {message}")]
    Encode { what: String, message: String },
}

/// File name of section k's EXR.
pub fn section_exr_name(k: usize) -> String {
    format!("section-{k:04}.exr")
}

/// File name of section k's PNG preview.
pub fn section_png_name(k: usize) -> String {
    format!("section-{k:04}.png")
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write;
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(io)
}

/// Writes a job's outputs into a directory as sections arrive.
pub struct JobWriter {
    dir: PathBuf,
    outputs: crate::spec::OutputsSpec,
    pub report: JobReport,
}

impl JobWriter {
    /// Creates the directory and writes `job.json` (the spec with every default filled in).
    pub fn create(dir: &Path, spec: &JobSpec, scene: &Scene) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let json = serde_json::to_vec_pretty(spec).map_err(|e| OutputError::Encode {
            what: "job.json".into(),
            message: e.to_string(),
        })?;
        write_atomic(&dir.join("job.json"), &json)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            outputs: spec.outputs.clone(),
            report: JobReport::new(spec, scene),
        })
    }

    /// Resumes writing into a directory holding an earlier, unfinished run's files: the
    /// sections recorded in its state file whose EXR is still there are kept.
    /// A directory holding a different job's files is refused rather than mixed.
    pub fn resume(dir: &Path, spec: &JobSpec, scene: &Scene) -> Result<Self, OutputError> {
        if let Ok(old) = std::fs::read_to_string(dir.join("job.json")) {
            let same = serde_json::from_str::<JobSpec>(&old).is_ok_and(|o| &o == spec);
            if !same {
                return Err(OutputError::Io {
                    path: dir.join("job.json"),
                    source: std::io::Error::other(
                        "holds a different job: refusing to resume into it",
                    ),
                });
            }
        }
        let mut w = Self::create(dir, spec, scene)?;
        if let Ok(text) = std::fs::read_to_string(dir.join(report::STATE_FILE)) {
            w.report.restore_sections(&text, dir, spec.outputs.exr);
        }
        Ok(w)
    }

    /// The directory written to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes one section's files, then the updated spectra.json and summary.json.
    pub fn write_section(&mut self, r: &SectionResult) -> Result<(), OutputError> {
        let _span = tracing::debug_span!("write_section", k = r.index).entered();
        if self.outputs.exr {
            write_atomic(
                &self.dir.join(section_exr_name(r.index)),
                &exr::section_exr_bytes(r)?,
            )?;
        }
        if self.outputs.png {
            write_atomic(
                &self.dir.join(section_png_name(r.index)),
                &png::section_png_bytes(r)?,
            )?;
        }
        self.report.add_section(r);
        self.write_reports()
    }

    /// Rewrites spectra.json (when asked for) and summary.json from the sections so far.
    pub fn write_reports(&self) -> Result<(), OutputError> {
        let enc = |what: &str, v: &serde_json::Value| {
            serde_json::to_vec_pretty(v).map_err(|e| OutputError::Encode {
                what: what.into(),
                message: e.to_string(),
            })
        };
        write_atomic(
            &self.dir.join(report::STATE_FILE),
            &self.report.state_json(),
        )?;
        if self.outputs.spectra {
            write_atomic(
                &self.dir.join("spectra.json"),
                &enc("spectra.json", &self.report.spectra_json())?,
            )?;
        }
        write_atomic(
            &self.dir.join("summary.json"),
            &enc("summary.json", &self.report.summary_json())?,
        )
    }
}

/// The built-in dyes as JSON (for `lsfm dyes --json` and `GET /v1/dyes`).
pub fn dyes_json() -> serde_json::Value {
    let dyes: Vec<serde_json::Value> = crate::physics::dye::builtin()
        .iter()
        .map(|d| {
            serde_json::json!({
                "name": d.name,
                "aliases": d.aliases,
                "excitation_peak_nm": d.excitation.peak_nm(),
                "emission_peak_nm": d.emission.peak_nm(),
                "extinction_coefficient": d.epsilon,
                "quantum_yield": d.phi,
                "brightness": d.brightness(),
                "source": d.source,
            })
        })
        .collect();
    serde_json::json!({ "dyes": dyes })
}
