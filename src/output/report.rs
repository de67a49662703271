//! spectra.json and summary.json: what each section and channel emitted, detected and cost,
//! and the files that keep a job's finished sections for resuming: one small record per
//! section (`.section-NNNN.json`), written once when the section lands, and the job's
//! description (`.lsfm-report.json`), written once at the start. Nothing written per section
//! grows with the stack; spectra.json and summary.json, which hold every section, are
//! written when a run ends (or assembled from the records on demand, [`JobReport::load`]).

use crate::physics::psf::{effective_fwhm, PsfModel};
use crate::physics::psf_depth::{channel_profile_at_depth, DepthPsf};
use crate::physics::spectrum::{LAMBDA_MIN_NM, STEP_NM};
use crate::render::acquisition::{ActiveFraction, SectionSpectra};
use crate::render::SectionResult;
use crate::scene::Scene;
use crate::spec::JobSpec;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The job's description (the report without its sections), written when the job starts.
pub const REPORT_FILE: &str = ".lsfm-report.json";

/// The single state file of earlier versions (every section, rewritten after each): read
/// when resuming a job it started, then replaced by per-section records.
pub const LEGACY_STATE_FILE: &str = ".lsfm-state.json";

/// Name of the record of finished section k (its totals, timings and spectra).
pub fn section_record_name(k: usize) -> String {
    format!(".section-{k:04}.json")
}

/// The section index a record's file name stands for.
fn record_index(name: &str) -> Option<usize> {
    let digits = name.strip_prefix(".section-")?.strip_suffix(".json")?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Every section record in `dir` (the legacy state file's, then the per-section files',
/// which win), for sections below `total`; unreadable records are left out (the section is
/// rendered again).
pub fn read_records(dir: &Path, total: usize) -> BTreeMap<usize, SectionRecord> {
    let mut out = BTreeMap::new();
    if let Ok(text) = std::fs::read_to_string(dir.join(LEGACY_STATE_FILE)) {
        if let Ok(s) = serde_json::from_str::<BTreeMap<usize, SectionRecord>>(&text) {
            out.extend(s.into_iter().filter(|(k, _)| *k < total));
        }
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(k) = name.to_str().and_then(record_index) else {
            continue;
        };
        if k >= total {
            continue;
        }
        let rec = std::fs::read(entry.path())
            .ok()
            .and_then(|b| serde_json::from_slice::<SectionRecord>(&b).ok());
        if let Some(rec) = rec.filter(|r| r.index == k) {
            out.insert(k, rec);
        }
    }
    out
}

/// The finished sections of the job in `dir`: recorded, and with their EXR on disk when
/// the job writes EXR (the rule resuming applies).
pub fn finished_sections(dir: &Path, total: usize, exr: bool) -> BTreeSet<usize> {
    read_records(dir, total)
        .into_keys()
        .filter(|&k| !exr || dir.join(super::section_exr_name(k)).exists())
        .collect()
}

/// One channel of one finished section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ChannelRecord {
    pub name: String,
    pub emitted_photons: f64,
    pub detected_photoelectrons: f64,
    pub samples: u64,
    /// The image's estimated relative noise (docs/physics.md, eq. (51)).
    #[serde(default)]
    pub estimated_relative_noise: Option<f64>,
    #[serde(default)]
    pub voxels_visited: u64,
    pub seconds: f64,
    pub max_absorbed_per_molecule: f64,
    pub warnings: Vec<String>,
    pub emitted: Vec<f64>,
    pub film_unfiltered: Vec<f64>,
    pub film_filtered: Vec<f64>,
    /// With multiple scattering: the sheet photons' budget and the detected light by
    /// history.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scattering: Option<ScatteringRecord>,
}

/// One channel's multiple scattering in one section (docs/physics.md §19).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ScatteringRecord {
    pub budget: crate::render::scatter::Budget,
    /// Photoelectrons of each history: ballistic, scattered excitation, scattered emission.
    pub detected: [f64; 3],
    /// Where the dyes saturate or bleach: the scattered sheet light's share of their
    /// fluence (docs/physics.md, eq. (137)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scattered_fluence_share: Option<f64>,
}

impl ScatteringRecord {
    /// summary.json's `scattering` block of a section's channel (docs/formats.md §5).
    fn json(&self) -> Value {
        let b = &self.budget;
        let n = b.photons;
        let t = |t: &crate::render::scatter::Total| json!({ "photons": t.sum, "standard_error": t.standard_error(n) });
        let faces: serde_json::Map<String, Value> = crate::render::scatter::walk::FACES
            .iter()
            .zip(&b.escaped)
            .map(|(f, e)| (f.to_string(), t(e)))
            .collect();
        let mut out = json!({
            "sheet_photons_traced": n,
            "detected_photoelectrons": {
                "ballistic": self.detected[0],
                "scattered_excitation": self.detected[1],
                "scattered_emission": self.detected[2],
            },
            "sheet_photons": {
                "injected": t(&b.injected),
                "absorbed_by_dyes_unscattered": t(&b.dyes_ballistic),
                "absorbed_by_dyes_scattered": t(&b.dyes_scattered),
                "absorbed_by_medium": t(&b.medium),
                "escaped": faces,
                "unaccounted": t(&b.unaccounted),
            },
        });
        if let Some(share) = self.scattered_fluence_share {
            out["scattered_fluence_share"] = json!(share);
        }
        out
    }
}

/// One finished section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SectionRecord {
    pub index: usize,
    pub z_um: f64,
    pub focal_z_um: f64,
    pub seconds: f64,
    pub channels: Vec<ChannelRecord>,
    /// With bleaching: each dye's active fraction after the section's exposures.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub active: Vec<ActiveFraction>,
}

/// One dye's photophysics as the job used it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct DyePhotophysicsInfo {
    name: String,
    lifetime_ns: Option<f64>,
    lifetime_from: String,
    bleaching_quantum_yield: Option<f64>,
    bleaching_from: String,
}

/// What the exposures did to the dyes: whether saturation and bleaching were modelled,
/// the acquisition order, each dye's constants.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
struct PhotophysicsInfo {
    saturation: bool,
    bleaching: bool,
    order: Vec<usize>,
    dyes: Vec<DyePhotophysicsInfo>,
}

/// The detection PSF the job rendered with (docs/physics.md §16): its model and, for the
/// diffraction models, the largest tail fraction its table folds back and each channel's
/// effective lateral and axial FWHM (eq. (80)).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
struct PsfInfo {
    model: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    truncated_fraction: Option<f64>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    channels: Vec<PsfChannelInfo>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct PsfChannelInfo {
    name: String,
    lateral_fwhm_um: f64,
    axial_fwhm_um: f64,
    /// With `objective.design` (docs/physics.md §21): the widths are those of an emitter
    /// at `depth_um` below the coverslip (the block's centre) at the detected spectrum's
    /// mean wavelength, in the nominal focal plane where it is brightest (`focus_depth_um`;
    /// `focal_shift_ratio` = depth / focus depth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    depth: Option<PsfDepthInfo>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
struct PsfDepthInfo {
    depth_um: f64,
    wavelength_nm: f64,
    focus_depth_um: f64,
    focal_shift_ratio: f64,
}

impl PsfInfo {
    fn of(scene: &Scene) -> Self {
        if let Some(t) = &scene.psf_depth {
            return Self::at_depth(scene, t);
        }
        let Some(table) = &scene.psf else {
            return PsfInfo {
                model: PsfModel::Geometric.name().into(),
                ..Default::default()
            };
        };
        let o = &scene.objective;
        let channels = scene
            .channels
            .iter()
            .map(|c| {
                let weights = c.detected_spectrum(&scene.dyes, &scene.qe);
                let (lateral, axial) =
                    effective_fwhm(table.model, table.sin_alpha, o.immersion_index, &weights);
                PsfChannelInfo {
                    name: c.name.clone(),
                    lateral_fwhm_um: lateral,
                    axial_fwhm_um: axial,
                    depth: None,
                }
            })
            .collect();
        PsfInfo {
            model: table.model.name().into(),
            truncated_fraction: Some(table.truncated),
            channels,
        }
    }
}

impl PsfInfo {
    /// The aberrated PSF's figures (docs/physics.md §21): per channel, an emitter at the
    /// block's centre depth seen at the detected spectrum's mean wavelength.
    fn at_depth(scene: &Scene, t: &DepthPsf) -> Self {
        let g = &scene.grid;
        let depth = t.depth_of(0.5 * (g.origin_um[2] + g.max_um()[2]));
        let channels = scene
            .channels
            .iter()
            .map(|c| {
                let w = c.detected_spectrum(&scene.dyes, &scene.qe);
                let n = scene.objective.immersion_index;
                let at = channel_profile_at_depth(t.model, &t.mismatch, n, &w, depth);
                PsfChannelInfo {
                    name: c.name.clone(),
                    lateral_fwhm_um: at.map_or(0.0, |(_, p)| p.lateral_fwhm_um),
                    axial_fwhm_um: at.map_or(0.0, |(_, p)| p.axial_fwhm_um),
                    depth: at.map(|(lambda, p)| PsfDepthInfo {
                        depth_um: depth,
                        wavelength_nm: lambda,
                        focus_depth_um: p.focus_depth_um,
                        focal_shift_ratio: p.focal_shift_ratio,
                    }),
                }
            })
            .collect();
        PsfInfo {
            model: t.model.name().into(),
            truncated_fraction: Some(t.truncated),
            channels,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct ChannelInfo {
    name: String,
    excitation_nm: f64,
    photons: f64,
    filter: String,
}

/// The running record of a job's sections.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct JobReport {
    name: String,
    seed: u64,
    sections_total: usize,
    sections_z: Vec<f64>,
    pixel_size_um: f64,
    pixel_00_center_um: [f64; 2],
    pixels: [u32; 2],
    samples_per_pixel: u32,
    #[serde(default)]
    sampler: crate::spec::SamplerSpec,
    #[serde(default)]
    target_relative_noise: Option<f64>,
    voxel_size_um: f64,
    grid_dims: [usize; 3],
    grid_origin_um: [f64; 3],
    grid_bricks_present: usize,
    grid_memory_bytes: usize,
    theta_max_deg: f64,
    collection_fraction: f64,
    sheet_thickness_um: f64,
    /// summary.json's `sheet` block beyond the thickness: the sides, fusion and pivot
    /// (absent from the records of earlier versions: then the thickness alone).
    #[serde(default)]
    sheet_extra: Value,
    channels: Vec<ChannelInfo>,
    dyes: Vec<String>,
    /// The build's warnings (Scene::warnings).
    #[serde(default)]
    warnings: Vec<String>,
    #[serde(default)]
    photophysics: PhotophysicsInfo,
    #[serde(default)]
    psf: PsfInfo,
    /// Kept in their own files (see [`section_record_name`]), not in [`REPORT_FILE`].
    #[serde(skip)]
    pub sections: BTreeMap<usize, SectionRecord>,
}

fn spectrum(values: &[f64]) -> Value {
    json!({ "start_nm": LAMBDA_MIN_NM, "step_nm": STEP_NM, "values": values })
}

impl JobReport {
    pub fn new(spec: &JobSpec, scene: &Scene) -> Self {
        let o = &scene.objective;
        Self {
            name: spec.name.clone(),
            seed: spec.seed,
            sections_total: scene.sections_z.len(),
            sections_z: scene.sections_z.clone(),
            pixel_size_um: o.pixel_um(),
            pixel_00_center_um: o.pixel_center(0, 0),
            pixels: [o.width, o.height],
            samples_per_pixel: scene.samples_per_pixel,
            sampler: scene.sampler,
            target_relative_noise: scene.target_relative_noise,
            voxel_size_um: scene.grid.voxel_um,
            grid_dims: scene.grid.dims,
            grid_origin_um: scene.grid.origin_um,
            grid_bricks_present: scene.grid.bricks_present(),
            grid_memory_bytes: scene.grid.memory_bytes(),
            theta_max_deg: o.theta_max().to_degrees(),
            collection_fraction: o.collection_fraction(),
            sheet_thickness_um: scene.sheet_thickness_fwhm(),
            sheet_extra: sheet_extra(spec, scene),
            channels: scene
                .channels
                .iter()
                .map(|c| ChannelInfo {
                    name: c.name.clone(),
                    excitation_nm: c.lambda_ex_nm,
                    photons: c.photons,
                    filter: c.filter.describe(),
                })
                .collect(),
            dyes: scene.dyes.iter().map(|d| d.name.clone()).collect(),
            warnings: scene.warnings.clone(),
            photophysics: PhotophysicsInfo {
                saturation: scene.saturation,
                bleaching: scene.bleaching,
                order: scene.order.clone(),
                dyes: scene
                    .dyes
                    .iter()
                    .map(|d| DyePhotophysicsInfo {
                        name: d.name.clone(),
                        lifetime_ns: d.lifetime_ns,
                        lifetime_from: d.lifetime_from.clone(),
                        bleaching_quantum_yield: d.bleaching_yield,
                        bleaching_from: d.bleaching_from.clone(),
                    })
                    .collect(),
            },
            psf: PsfInfo::of(scene),
            sections: BTreeMap::new(),
        }
    }

    /// Records a finished section.
    pub fn add_section(&mut self, r: &SectionResult) {
        let rec = SectionRecord {
            index: r.index,
            z_um: r.z_um,
            focal_z_um: r.focal_z_um,
            seconds: r.seconds,
            channels: r
                .channels
                .iter()
                .map(|c| ChannelRecord {
                    name: c.name.clone(),
                    emitted_photons: c.emitted_photons,
                    detected_photoelectrons: c.detected_photoelectrons,
                    samples: c.samples,
                    estimated_relative_noise: c.estimated_relative_noise,
                    voxels_visited: c.voxels_visited,
                    seconds: c.seconds,
                    max_absorbed_per_molecule: c.max_absorbed_per_molecule,
                    warnings: c.warnings.clone(),
                    emitted: c.spectra.emitted.clone(),
                    film_unfiltered: c.spectra.film_unfiltered.clone(),
                    film_filtered: c.spectra.film_filtered.clone(),
                    scattering: c.history.as_ref().map(|h| {
                        let sum = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
                        ScatteringRecord {
                            budget: h.budget,
                            detected: [
                                sum(&h.ballistic),
                                sum(&h.scattered_excitation),
                                sum(&h.scattered_emission),
                            ],
                            scattered_fluence_share: h.scattered_fluence_share,
                        }
                    }),
                })
                .collect(),
            active: r.active.clone(),
        };
        self.sections.insert(r.index, rec);
    }

    /// [`REPORT_FILE`]'s contents: the job's description, no sections.
    pub fn description_json(&self) -> Vec<u8> {
        serde_json::to_vec(self).unwrap_or_default()
    }

    /// Section k's record file (see [`section_record_name`]), if the section is finished.
    pub fn section_record_json(&self, k: usize) -> Option<Vec<u8>> {
        self.sections
            .get(&k)
            .and_then(|r| serde_json::to_vec(r).ok())
    }

    /// Restores the finished sections recorded in `dir`, keeping only those whose EXR (when
    /// the job writes EXR) is still on disk.
    pub fn restore_sections(&mut self, dir: &Path, exr: bool) {
        for (k, rec) in read_records(dir, self.sections_total) {
            if !exr || dir.join(super::section_exr_name(k)).exists() {
                self.sections.insert(k, rec);
            }
        }
    }

    /// The report of the job in `dir` as its files now stand: the description and the
    /// finished sections (for spectra of a job still running). None before the job started.
    pub fn load(dir: &Path, exr: bool) -> Option<Self> {
        let bytes = std::fs::read(dir.join(REPORT_FILE)).ok()?;
        let mut report: Self = serde_json::from_slice(&bytes).ok()?;
        report.restore_sections(dir, exr);
        Some(report)
    }

    /// Indices of the sections not yet finished.
    pub fn missing_sections(&self) -> Vec<usize> {
        (0..self.sections_total)
            .filter(|k| !self.sections.contains_key(k))
            .collect()
    }

    /// spectra.json (docs/formats.md §5): per channel, totals and spectra for every section
    /// done and summed over them.
    pub fn spectra_json(&self) -> Value {
        let channels: Vec<Value> = self
            .channels
            .iter()
            .enumerate()
            .map(|(c, info)| {
                let mut sum = SectionSpectra::zero();
                let (mut emitted, mut detected) = (0.0, 0.0);
                let sections: Vec<Value> = self
                    .sections
                    .values()
                    .filter_map(|s| s.channels.get(c).map(|ch| (s, ch)))
                    .map(|(s, ch)| {
                        let sp = SectionSpectra {
                            emitted: ch.emitted.clone(),
                            film_unfiltered: ch.film_unfiltered.clone(),
                            film_filtered: ch.film_filtered.clone(),
                        };
                        sum.add(&sp);
                        emitted += ch.emitted_photons;
                        detected += ch.detected_photoelectrons;
                        json!({
                            "index": s.index,
                            "z_um": s.z_um,
                            "emitted_photons": ch.emitted_photons,
                            "detected_photoelectrons": ch.detected_photoelectrons,
                            "spectra": {
                                "emitted": spectrum(&ch.emitted),
                                "film_unfiltered": spectrum(&ch.film_unfiltered),
                                "film_filtered": spectrum(&ch.film_filtered),
                            }
                        })
                    })
                    .collect();
                json!({
                    "name": info.name,
                    "excitation_nm": info.excitation_nm,
                    "filter": info.filter,
                    "emitted_photons": emitted,
                    "detected_photoelectrons": detected,
                    "spectra": {
                        "emitted": spectrum(&sum.emitted),
                        "film_unfiltered": spectrum(&sum.film_unfiltered),
                        "film_filtered": spectrum(&sum.film_filtered),
                    },
                    "sections": sections,
                })
            })
            .collect();
        json!({
            "units": "photons per nm over the exposure (emitted: into 4π, from the model; film: estimated)",
            "sections_done": self.sections.len(),
            "sections_total": self.sections_total,
            "channels": channels,
        })
    }

    /// summary.json: geometry, and per section and channel totals, samples and timings.
    pub fn summary_json(&self) -> Value {
        let sections: Vec<Value> = self
            .sections
            .values()
            .map(|s| {
                let mut section = json!({
                    "index": s.index,
                    "file": super::section_exr_name(s.index),
                    "z_um": s.z_um,
                    "focal_z_um": s.focal_z_um,
                    "seconds": s.seconds,
                    "channels": s.channels.iter().map(|c| { let mut ch = json!({
                        "name": c.name,
                        "emitted_photons": c.emitted_photons,
                        "detected_photoelectrons": c.detected_photoelectrons,
                        "samples": c.samples,
                        "samples_per_pixel_mean": c.samples as f64 / (self.pixels[0] as f64 * self.pixels[1] as f64),
                        "estimated_relative_noise": c.estimated_relative_noise,
                        "seconds": c.seconds,
                        "samples_per_second": if c.seconds > 0.0 { c.samples as f64 / c.seconds } else { 0.0 },
                        "voxels_visited_per_sample": if c.samples > 0 { c.voxels_visited as f64 / c.samples as f64 } else { 0.0 },
                        "max_absorbed_per_molecule": c.max_absorbed_per_molecule,
                        "warnings": c.warnings,
                    });
                    if let Some(sc) = &c.scattering {
                        ch["scattering"] = sc.json();
                    }
                    ch
                    }).collect::<Vec<_>>(),
                });
                if !s.active.is_empty() {
                    section["active_fraction"] = json!(s.active);
                }
                section
            })
            .collect();
        let seconds: f64 = self
            .sections
            .values()
            .map(|s| s.seconds)
            .fold(0.0, |a, b| a + b);
        let samples: u64 = self
            .sections
            .values()
            .flat_map(|s| s.channels.iter().map(|c| c.samples))
            .sum();
        let mut sheet = json!({ "thickness_um": self.sheet_thickness_um });
        if let (Some(m), Some(extra)) = (sheet.as_object_mut(), self.sheet_extra.as_object()) {
            m.extend(extra.clone());
        }
        json!({
            "name": self.name,
            "seed": self.seed,
            "lsfm_version": env!("CARGO_PKG_VERSION"),
            "renderer_build": crate::render::film::tile_build(),
            "image": {
                "width": self.pixels[0],
                "height": self.pixels[1],
                "pixel_size_um": self.pixel_size_um,
                "pixel_00_center_um": self.pixel_00_center_um,
                "columns": "+x",
                "rows": "-y",
                "value": "expected photoelectrons per pixel",
            },
            "objective": { "theta_max_deg": self.theta_max_deg, "collection_fraction": self.collection_fraction },
            "sheet": sheet,
            "specimen": {
                "voxel_size_um": self.voxel_size_um,
                "dims": self.grid_dims,
                "origin_um": self.grid_origin_um,
                "bricks_present": self.grid_bricks_present,
                "memory_bytes": self.grid_memory_bytes,
                "dyes": self.dyes,
            },
            "channels": self.channels.iter().map(|c| json!({
                "name": c.name, "excitation_nm": c.excitation_nm, "photons": c.photons, "filter": c.filter,
            })).collect::<Vec<_>>(),
            "samples_per_pixel": self.samples_per_pixel,
            "sampler": self.sampler,
            "target_relative_noise": self.target_relative_noise,
            "sections_total": self.sections_total,
            "sections_done": self.sections.len(),
            "sections_z_um": self.sections_z,
            "sections": sections,
            "warnings": self.warnings,
            "photophysics": self.photophysics,
            "psf": self.psf,
            "totals": { "seconds": seconds, "samples": samples,
                        "samples_per_second": if seconds > 0.0 { samples as f64 / seconds } else { 0.0 } },
        })
    }
}

/// The sheet's sides, fusion and pivot for summary.json (docs/formats.md), as the filled
/// spec says them: `from` always; `fusion` (and `fusion_sigma_px`) with two sides;
/// `pivot_deg` and the directions K of eq. (84) with a pivot.
fn sheet_extra(spec: &JobSpec, scene: &Scene) -> Value {
    let sh = &spec.sheet;
    let mut v = json!({ "from": sh.from });
    if let Some(f) = sh.fusion {
        v["fusion"] = json!(f);
    }
    if let Some(s) = sh.fusion_sigma_px {
        v["fusion_sigma_px"] = json!(s);
    }
    if let Some(p) = sh.pivot_deg {
        let g = &scene.grid;
        let k = crate::render::pivot::directions(
            scene.sheet.pivot_rad,
            g.dims[0] as f64 * g.voxel_um,
            g.voxel_um,
        )
        .len();
        v["pivot_deg"] = json!(p);
        v["pivot_directions"] = json!(k);
    }
    // a Bessel sheet's table, per channel (its shape depends on λ_ex; docs/physics.md §20)
    let bessel: Vec<Value> = scene
        .channels
        .iter()
        .filter_map(|c| {
            c.sheet.bessel().map(|t| {
                json!({
                    "channel": c.name,
                    "na_outer": t.pupil.na_outer,
                    "na_inner": t.pupil.na_inner,
                    "main_lobe_fwhm_um": t.main_lobe_fwhm_um,
                    "propagation_fwhm_um": t.propagation_fwhm_um,
                    "half_support_um": t.half_support,
                    "support_loss": t.support_loss,
                    "power_error": t.power_error,
                })
            })
        })
        .collect();
    if !bessel.is_empty() {
        v["profile"] = json!("bessel");
        v["bessel"] = json!(bessel);
    }
    v
}
