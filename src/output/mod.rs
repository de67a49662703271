//! The files a job writes (docs/jobspec.md §17, docs/formats.md): `job.json`, one
//! `section-NNNN.exr` (and `.png` preview) per section, `spectra.json` and `summary.json`.
//! Every file is written to a temporary name and renamed, so a reader never sees half a file.

pub mod dye_table;
pub mod exr;
pub mod ometiff;
pub mod omezarr;
pub mod png;
pub mod report;

pub use report::{ChannelRecord, JobReport, SectionRecord};

use crate::physics::filter::Filter;
use crate::render::SectionResult;
use crate::scene::Scene;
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

/// The suffix of every temporary file [`write_atomic`] writes (`<name>.<ext>.tmp`).
pub const TEMP_SUFFIX: &str = ".tmp";

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename). A write that fails
/// (a full disk, say) removes its temporary file, so a failure leaves neither half a file
/// nor the space it took.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write;
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let tmp = path.with_extension(format!(
        "{}{TEMP_SUFFIX}",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    let renamed = written.and_then(|()| std::fs::rename(&tmp, path));
    if renamed.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    renamed.map_err(io)
}

impl OutputError {
    /// Whether the failure is the disk (or the user's quota) being full.
    pub fn is_disk_full(&self) -> bool {
        matches!(self, OutputError::Io { source, .. } if is_disk_full(source))
    }
}

/// Whether an I/O error says there is no space left (ENOSPC, EDQUOT).
pub fn is_disk_full(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded
    ) || matches!(e.raw_os_error(), Some(libc::ENOSPC) | Some(libc::EDQUOT))
}

/// Writes a job's outputs into a directory as sections arrive.
pub struct JobWriter {
    dir: PathBuf,
    outputs: crate::spec::OutputsSpec,
    pub report: JobReport,
    /// What stack.ome.tif will say about itself.
    stack_meta: ometiff::OmeMeta,
    /// stack.ome.zarr, open for the sections as they finish.
    zarr: Option<omezarr::ZarrStack>,
}

/// Name of the file that keeps section k's channel planes (f32, little-endian, channel after
/// channel) until the whole stack is written as one OME-TIFF; it survives an interruption,
/// so a resumed job still gets its stack.
pub fn stack_spill_name(k: usize) -> String {
    format!(".stack-{k:04}.f32")
}

/// What stack.ome.tif says about itself, all of it from the scene: the z step is the
/// sections' spacing (a single section: the sheet's thickness), channels carry their
/// excitation and, behind a band-pass filter, its centre as the emission wavelength.
fn stack_meta(scene: &Scene) -> ometiff::OmeMeta {
    let z = &scene.sections_z;
    let step = if z.len() > 1 {
        ((z[z.len() - 1] - z[0]) / (z.len() - 1) as f64).abs()
    } else {
        scene.sheet_thickness_fwhm()
    };
    let a = scene.objective.pixel_um();
    ometiff::OmeMeta {
        name: scene.name.clone(),
        size: [
            scene.objective.width,
            scene.objective.height,
            z.len() as u32,
        ],
        channels: scene
            .channels
            .iter()
            .map(|c| ometiff::OmeChannel {
                name: c.name.clone(),
                emission_nm: match c.filter {
                    Filter::Bandpass { centre_nm, .. } => Some(centre_nm),
                    _ => None,
                },
                excitation_nm: Some(c.lambda_ex_nm),
            })
            .collect(),
        physical_um: [a, a, if step > 0.0 { step } else { 1.0 }],
    }
}

impl JobWriter {
    /// Creates the directory and writes `job.json` (the spec with every default filled in).
    pub fn create(dir: &Path, spec: &JobSpec, scene: &Scene) -> Result<Self, OutputError> {
        Self::open(dir, spec, scene, true)
    }

    /// A writer of one section's own files into `dir` (made if need be) and nothing that
    /// describes the job: no `job.json`, report description, camera maps or OME-Zarr
    /// metadata, only the chunks (what [`create`](Self::create) writes once per job, the
    /// same bytes each time: a worker of the shared queue stages them with the first
    /// section of a job it renders, and sections alone after that).
    pub fn for_section(dir: &Path, spec: &JobSpec, scene: &Scene) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let meta = stack_meta(scene);
        let zarr = if spec.outputs.ome_zarr {
            Some(omezarr::ZarrStack::chunks_only(dir, &meta)?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            outputs: spec.outputs.clone(),
            report: JobReport::new(spec, scene),
            stack_meta: meta,
            zarr,
        })
    }

    /// [`create`](Self::create), starting stack.ome.zarr afresh (`fresh`) or keeping the
    /// chunks an earlier run of the job wrote.
    fn open(dir: &Path, spec: &JobSpec, scene: &Scene, fresh: bool) -> Result<Self, OutputError> {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let json = serde_json::to_vec_pretty(spec).map_err(|e| OutputError::Encode {
            what: "job.json".into(),
            message: e.to_string(),
        })?;
        write_atomic(&dir.join("job.json"), &json)?;
        let report = JobReport::new(spec, scene);
        write_atomic(&dir.join(report::REPORT_FILE), &report.description_json())?;
        // an sCMOS camera's fixed pattern, the maps its counts use
        if let Some(maps) = scene.noise.as_ref().and_then(|n| n.sensor.maps()) {
            let o = &scene.objective;
            let bytes = exr::camera_maps_exr_bytes((o.width, o.height), maps)?;
            write_atomic(&dir.join(exr::CAMERA_MAPS), &bytes)?;
        }
        let meta = stack_meta(scene);
        let zarr = if spec.outputs.ome_zarr {
            let mut labels = std::collections::BTreeSet::new();
            scene.grid.for_each_occupied(|_, _, _, tag, _| {
                labels.insert(tag & 0x00ff_ffff);
            });
            labels.remove(&0);
            let labels: Vec<u32> = labels.into_iter().collect();
            Some(omezarr::ZarrStack::open(dir, &meta, &labels, fresh)?)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            outputs: spec.outputs.clone(),
            report,
            stack_meta: meta,
            zarr,
        })
    }

    /// Resumes writing into a directory holding an earlier, unfinished run's files: the
    /// sections recorded in its state file whose EXR is still there are kept.
    /// A directory holding a different job's files is refused rather than mixed.
    pub fn resume(dir: &Path, spec: &JobSpec, scene: &Scene) -> Result<Self, OutputError> {
        if let Ok(old) = std::fs::read_to_string(dir.join("job.json")) {
            // an older version may have filled fewer defaults: compare both filled
            let same = serde_json::from_str::<JobSpec>(&old).is_ok_and(|mut o| {
                o.fill_defaults();
                &o == spec
            });
            if !same {
                return Err(OutputError::Io {
                    path: dir.join("job.json"),
                    source: std::io::Error::other(
                        "holds a different job: refusing to resume into it",
                    ),
                });
            }
        }
        let mut w = Self::open(dir, spec, scene, false)?;
        w.report.restore_sections(dir, spec.outputs.exr);
        w.migrate_legacy_state()?;
        Ok(w)
    }

    /// A directory an earlier version wrote keeps every section in one state file: give
    /// each restored section its own record, then drop that file.
    fn migrate_legacy_state(&self) -> Result<(), OutputError> {
        let legacy = self.dir.join(report::LEGACY_STATE_FILE);
        if !legacy.exists() {
            return Ok(());
        }
        for &k in self.report.sections.keys() {
            let path = self.dir.join(report::section_record_name(k));
            if !path.exists() {
                if let Some(bytes) = self.report.section_record_json(k) {
                    write_atomic(&path, &bytes)?;
                }
            }
        }
        std::fs::remove_file(&legacy).map_err(|source| OutputError::Io {
            path: legacy,
            source,
        })
    }

    /// The directory written to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes one section's files and, last, its record (the section counts as finished
    /// once that is on disk). What is written depends on this section alone, so a section
    /// costs the same at the end of a long stack as at its start; spectra.json and
    /// summary.json, which cover every section, are written when the last one lands (and
    /// by [`write_reports`](Self::write_reports) when a run ends).
    pub fn write_section(&mut self, r: &SectionResult) -> Result<(), OutputError> {
        self.write_section_files(r)?;
        if self.report.missing_sections().is_empty() {
            self.write_reports()?;
            self.finish()?;
        }
        Ok(())
    }

    /// Writes one section's own files and, last, its record, and nothing that covers the
    /// whole job (what a worker of the shared queue writes for the one section it renders;
    /// the job's reports and stack are written once, from every section's files).
    pub fn write_section_files(&mut self, r: &SectionResult) -> Result<(), OutputError> {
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
        if self.outputs.ome_tiff {
            let mut bytes =
                Vec::with_capacity(r.channels.len() * r.width as usize * r.height as usize * 4);
            for c in &r.channels {
                for v in &c.expected_e {
                    bytes.extend_from_slice(&v.to_le_bytes());
                }
            }
            write_atomic(&self.dir.join(stack_spill_name(r.index)), &bytes)?;
        }
        if let Some(z) = &self.zarr {
            let planes: Vec<&[f32]> = r.channels.iter().map(|c| c.expected_e.as_slice()).collect();
            z.write_section(r.index, &planes, &r.label)?;
        }
        self.report.add_section(r);
        if let Some(bytes) = self.report.section_record_json(r.index) {
            write_atomic(&self.dir.join(report::section_record_name(r.index)), &bytes)?;
        }
        Ok(())
    }

    /// Writes what needs the whole job: `stack.ome.tif` (channels × z, float32 expected
    /// photoelectrons) once every section is done, then removes the per-section planes.
    /// Called by [`write_section`](Self::write_section) when the last section arrives, and
    /// safe to call again (it does nothing when the stack is written or incomplete).
    pub fn finish(&mut self) -> Result<(), OutputError> {
        if !self.outputs.ome_tiff || !self.report.missing_sections().is_empty() {
            return Ok(());
        }
        let [w, h, n] = self.stack_meta.size;
        let plane_len = w as usize * h as usize;
        let n_ch = self.stack_meta.channels.len();
        let spills: Vec<PathBuf> = (0..n as usize)
            .map(|k| self.dir.join(stack_spill_name(k)))
            .collect();
        if spills.iter().any(|p| !p.exists()) {
            // sections from a run before this writer existed: no planes kept, no stack
            return Ok(());
        }
        let mut cache: Option<(usize, Vec<u8>)> = None;
        let mut failure = None;
        ometiff::write_stack(&self.dir.join(ometiff::STACK), &self.stack_meta, |c, z| {
            if cache.as_ref().is_none_or(|(k, _)| *k != z) {
                match std::fs::read(&spills[z]) {
                    Ok(b) if b.len() == n_ch * plane_len * 4 => cache = Some((z, b)),
                    Ok(b) => {
                        failure = Some(format!(
                            "{}: {} bytes, expected {}",
                            spills[z].display(),
                            b.len(),
                            n_ch * plane_len * 4
                        ));
                        cache = None;
                    }
                    Err(e) => {
                        failure = Some(format!("{}: {e}", spills[z].display()));
                        cache = None;
                    }
                }
            }
            match &cache {
                Some((_, b)) => b[c * plane_len * 4..(c + 1) * plane_len * 4]
                    .chunks_exact(4)
                    .map(|x| f32::from_le_bytes([x[0], x[1], x[2], x[3]]))
                    .collect(),
                None => vec![0.0; plane_len],
            }
        })?;
        if let Some(message) = failure {
            let _ = std::fs::remove_file(self.dir.join(ometiff::STACK));
            return Err(OutputError::Encode {
                what: ometiff::STACK.into(),
                message,
            });
        }
        for p in spills {
            let _ = std::fs::remove_file(p);
        }
        Ok(())
    }

    /// Writes spectra.json (when asked for) and summary.json from the sections so far: once
    /// per run, at its end (its cost grows with the stack, so never per section).
    pub fn write_reports(&self) -> Result<(), OutputError> {
        let enc = |what: &str, v: &serde_json::Value| {
            serde_json::to_vec_pretty(v).map_err(|e| OutputError::Encode {
                what: what.into(),
                message: e.to_string(),
            })
        };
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
