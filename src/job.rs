//! A job end to end: JSON text → validated spec → scene → files in a directory. The CLI and
//! the service both go through here, so the same job gives the same bytes through either.

use crate::files::{BuildError, DataDir};
use crate::output::{JobWriter, OutputError};
use crate::render::{self, Control, RenderError};
use crate::scene::{self, Scene};
use crate::spec::{self, JobSpec, Limits, SpecError, SpecIssue};
use std::path::Path;
use thiserror::Error;

/// Why a job could not be run.
#[derive(Debug, Error)]
pub enum JobError {
    #[error("{0}")]
    Spec(#[from] SpecError),
    #[error("{0}")]
    Build(#[from] BuildError),
    #[error("{0}")]
    Render(#[from] RenderError),
    #[error("{0}")]
    Output(#[from] OutputError),
}

impl JobError {
    /// The offending fields of a bad job (empty for failures that are not the input's fault).
    pub fn issues(&self) -> Vec<SpecIssue> {
        match self {
            JobError::Spec(e) => e.issues(),
            JobError::Build(b) => b
                .all()
                .into_iter()
                .map(|(path, message)| SpecIssue { path, message })
                .collect(),
            _ => Vec::new(),
        }
    }

    /// Whether the job's input is at fault (as opposed to the machine or a cancellation).
    pub fn is_input_error(&self) -> bool {
        matches!(self, JobError::Spec(_) | JobError::Build(_))
    }
}

/// A job ready to render.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The spec with every default filled in (what job.json holds).
    pub spec: JobSpec,
    pub scene: Scene,
}

/// Parses, validates and builds a job document.
pub fn prepare(text: &str, limits: &Limits, data: &DataDir) -> Result<Prepared, JobError> {
    let spec = spec::load(text, limits)?;
    let scene = scene::build(&spec, data)?;
    Ok(Prepared { spec, scene })
}

/// Renders every section not yet in `out` and writes the job's files there; sections an
/// earlier run finished (with their EXR on disk) are kept when `resume` is set.
/// `on_section` is told of each section written (for progress lines).
pub fn run_to_dir(
    job: &Prepared,
    out: &Path,
    ctl: &Control,
    resume: bool,
    mut on_section: impl FnMut(&render::SectionResult),
) -> Result<JobWriter, JobError> {
    let mut writer = if resume {
        JobWriter::resume(out, &job.spec, &job.scene)?
    } else {
        JobWriter::create(out, &job.spec, &job.scene)?
    };
    let todo = writer.report.missing_sections();
    render::render_sections(&job.scene, &todo, ctl, |r| {
        writer.write_section(&r).map_err(|e| e.to_string())?;
        on_section(&r);
        Ok(())
    })?;
    writer.write_reports()?;
    writer.finish()?;
    Ok(writer)
}
