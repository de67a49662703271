//! A job end to end: JSON text → validated spec → scene → files in a directory. The CLI and
//! the service both go through here, so the same job gives the same bytes through either.

pub mod estimate;

pub use estimate::Estimate;

use crate::files::{BuildError, DataDir};
use crate::output::{JobWriter, OutputError};
use crate::render::{self, Control, RenderError};
use crate::scene::{self, Scene};
use crate::spec::{self, JobSpec, Limits, SpecError, SpecIssue};
use crate::specimen;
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
    /// What the job was estimated to take before its specimen was built.
    pub estimate: Estimate,
}

/// A validated job and its estimate, its files (spectra, curves) read but its specimen not
/// built: what `lsfm check` reports.
#[derive(Clone, Debug)]
pub struct Checked {
    pub spec: JobSpec,
    pub optics: scene::Optics,
    pub estimate: Estimate,
    /// What the survey found worth telling (objects cropped by the block).
    pub warnings: Vec<String>,
}

/// Parses and validates a job document, reads every file it names (the specimen surveyed,
/// not voxelized) and estimates it; refuses it where what it must take exceeds
/// `limits.max_memory_bytes`. What `lsfm check` and a submission to the service run.
pub fn check(text: &str, limits: &Limits, data: &DataDir) -> Result<Checked, JobError> {
    let c = estimated(text, limits, data)?;
    let dye_index = |name: &str| scene::dye_index(&c.optics.dyes, name);
    let report = specimen::survey(&c.spec.specimen, c.spec.seed, &dye_index, data)
        .map_err(BuildError::from)?;
    Ok(Checked {
        warnings: report.warnings,
        ..c
    })
}

/// The spec, its optics and its estimate, refused past the memory limit.
fn estimated(text: &str, limits: &Limits, data: &DataDir) -> Result<Checked, JobError> {
    let spec = spec::load(text, limits)?;
    let optics = scene::optics(&spec, data)?;
    let estimate = Estimate::of(&spec, &optics);
    estimate.check(limits.max_memory_bytes)?;
    Ok(Checked {
        spec,
        optics,
        estimate,
        warnings: Vec::new(),
    })
}

/// Parses, validates and builds a job document; the specimen's grid gets what the limit
/// leaves after the field and the film.
pub fn prepare(text: &str, limits: &Limits, data: &DataDir) -> Result<Prepared, JobError> {
    let c = estimated(text, limits, data)?;
    let budget = c.estimate.grid_budget(limits.max_memory_bytes);
    let scene = scene::assemble(&c.spec, c.optics, data, budget)?;
    Ok(Prepared {
        spec: c.spec,
        scene,
        estimate: c.estimate,
    })
}

/// Renders every section not yet in `out` and writes the job's files there; sections an
/// earlier run finished (with their EXR on disk) are kept when `resume` is set.
/// `on_section` is told of each section written (for progress lines). With bleaching, the
/// scene's concentrations are left as the acquisition left them.
pub fn run_to_dir(
    job: &mut Prepared,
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
    // the writer's error, kept typed (the renderer only stops on a message)
    let mut write_error = None;
    let rendered = render::render_sections(&mut job.scene, &todo, ctl, |r| {
        if let Err(e) = writer.write_section(&r) {
            let message = e.to_string();
            write_error = Some(e);
            return Err(message);
        }
        on_section(&r);
        Ok(())
    });
    if let Some(e) = write_error {
        return Err(e.into());
    }
    // spectra.json and summary.json cover the sections done, also when the run stopped
    let reported = writer.write_reports();
    rendered?;
    reported?;
    writer.finish()?;
    Ok(writer)
}

/// What rendering one section took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionDone {
    /// The render's own seconds (what summary.json reports for the section).
    pub seconds: f64,
    pub samples: u64,
    /// Seconds spent before the render: the folder and writer made, with the job's files
    /// when asked for.
    pub setup_seconds: f64,
    /// Seconds spent writing the section's files after the render.
    pub write_seconds: f64,
}

/// Renders section `k` alone into `dir`, a fresh directory of its own: with `job_files`,
/// `job.json` and the files that describe the job (the same bytes [`run_to_dir`] writes,
/// for every section), and section `k`'s own files with its record last; nothing that
/// covers the whole job. What one worker of the shared queue renders; [`finish_dir`]
/// assembles the sections' files once all are in one directory (and writes the job's
/// files again). The scene is shared, not copied, unless the dyes bleach: then the
/// sections acquired before `k` are exposed first on a copy, so the bytes are those of `k`
/// in a whole run.
pub fn render_section_to_dir(
    job: &Prepared,
    k: usize,
    dir: &Path,
    ctl: &Control,
    job_files: bool,
) -> Result<SectionDone, JobError> {
    let t0 = std::time::Instant::now();
    let mut writer = if job_files {
        JobWriter::create(dir, &job.spec, &job.scene)?
    } else {
        JobWriter::for_section(dir, &job.spec, &job.scene)?
    };
    let setup_seconds = t0.elapsed().as_secs_f64();
    let r = render::render_one(&job.scene, k, ctl)?;
    let t1 = std::time::Instant::now();
    writer.write_section_files(&r)?;
    Ok(SectionDone {
        seconds: r.seconds,
        samples: r.channels.iter().map(|c| c.samples).sum(),
        setup_seconds,
        write_seconds: t1.elapsed().as_secs_f64(),
    })
}

/// Writes what covers the whole job (spectra.json, summary.json, stack.ome.tif, the
/// OME-Zarr metadata) into `dir`, which holds every section's files (each written by
/// [`render_section_to_dir`], or by an interrupted [`run_to_dir`]): the same bytes as a
/// run of the whole job, but for the timings. Refused while a section is missing.
pub fn finish_dir(job: &Prepared, dir: &Path) -> Result<(), JobError> {
    let mut writer = JobWriter::resume(dir, &job.spec, &job.scene)?;
    if let Some(&k) = writer.report.missing_sections().first() {
        return Err(JobError::Output(OutputError::Io {
            path: dir.join(crate::output::section_exr_name(k)),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "a section is missing: the job cannot be assembled yet",
            ),
        }));
    }
    writer.write_reports()?;
    writer.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A job whose specimen is a closed cube mesh filling a 32 µm block at 0.25 µm voxels
    /// (128³ voxels: 16 MiB of bricks), read from `dir`.
    fn cube_job(dir: &Path) -> String {
        let h = 16.0;
        let mut obj = String::new();
        for i in 0..8 {
            let c = [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| if b == 1 { h } else { -h });
            obj.push_str(&format!("v {} {} {}\n", c[0], c[1], c[2]));
        }
        for f in [
            [1, 3, 4, 2],
            [5, 6, 8, 7],
            [1, 2, 6, 5],
            [3, 7, 8, 4],
            [1, 5, 7, 3],
            [2, 4, 8, 6],
        ] {
            obj.push_str(&format!(
                "f {} {} {}\nf {} {} {}\n",
                f[0], f[1], f[2], f[0], f[2], f[3]
            ));
        }
        std::fs::write(dir.join("cube.obj"), obj).unwrap_or_else(|e| panic!("{e}"));
        serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.25, "size_um": [32, 32, 32],
                "objects": [{ "type": "mesh", "file": "cube.obj", "dye": "EGFP",
                    "concentration_uM": 1 }] },
            "sheet": { "profile": "gaussian", "thickness_um": 2 },
            "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [16, 16] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        })
        .to_string()
    }

    #[test]
    fn check_reads_the_files_but_fills_no_voxel_and_the_build_is_held_to_the_limit() {
        let dir = std::env::temp_dir().join(format!("lsfm-job-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        let text = cube_job(&dir);
        let data = DataDir::confined(&dir);
        let c = check(&text, &Limits::local(), &data).unwrap_or_else(|e| panic!("{e}"));
        assert!(!c.estimate.grid_from_spec_alone);
        // room for the field, the film and 4 of the cube's 16 MiB: the check passes (it
        // parses the mesh but builds no grid)
        let limits = Limits {
            max_memory_bytes: c.estimate.fixed_bytes() + (4 << 20),
            ..Limits::local()
        };
        assert!(check(&text, &limits, &data).is_ok());
        // the build needs the cube's bricks, more than the limit leaves: an error at the
        // object, not an abort
        let e = prepare(&text, &limits, &data).err().map(|e| e.issues());
        let paths: Vec<String> = e.unwrap_or_default().into_iter().map(|i| i.path).collect();
        assert_eq!(paths, ["specimen.objects[0]"]);
        // a bad mesh is found by the check alone
        std::fs::write(dir.join("cube.obj"), "v 0 0 0\nf 1 2 3\n")
            .unwrap_or_else(|e| panic!("{e}"));
        let e = check(&text, &limits, &data).err().map(|e| e.issues());
        let paths: Vec<String> = e.unwrap_or_default().into_iter().map(|i| i.path).collect();
        assert_eq!(paths, ["specimen.objects[0].file"]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
