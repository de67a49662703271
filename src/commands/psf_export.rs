//! `lsfm psf JOB --out DIR`: each channel's effective 3-D detection PSF (docs/physics.md
//! §16, eq. (80)) as an OME-TIFF with its physical sizes, for users who deconvolve or
//! compare with measured bead stacks: the job's NA, immersion index, filter, QE, dyes and
//! pixel size; the z step of its stack. Each voxel holds the photoelectrons a pixel records
//! per photon a point emitter at the origin emits, integrated over the pixel. With
//! `objective.design` the PSF is the aberrated one (§21) of an emitter at the block's
//! centre depth, its planes at nominal foci about that depth, as a stage scan records it.

use crate::files::{err, BuildError, DataDir};
use crate::output::ometiff::{self, OmeChannel, OmeMeta};
use crate::output::{write_atomic, OutputError};
use crate::physics::psf::{effective_fwhm, PsfModel, PsfTable, MAX_TABLE_WORK};
use crate::physics::psf_depth::{channel_profile_at_depth, DepthProfile, DepthPsf};
use crate::scene::optics;
use crate::spec::JobSpec;
use serde_json::{json, Value};
use std::path::Path;

/// Width of the wavelength bands the export sums the PSF over, nm.
const BAND_NM: usize = 5;

/// Sub-samples per pixel side for the pixel integral.
const SUB: usize = 3;

/// Largest half-extents of the stack, in pixels and in planes.
const MAX_HALF_PIXELS: usize = 128;
const MAX_HALF_PLANES: usize = 64;

#[derive(Debug, thiserror::Error)]
pub enum PsfExportError {
    #[error(transparent)]
    Build(#[from] BuildError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Largest plane spacing `--z-step-um` takes, µm.
const MAX_Z_STEP_UM: f64 = 100.0;

/// `--z-step-um`: a finite spacing above 0 and at most [`MAX_Z_STEP_UM`].
pub fn parse_z_step(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of µm"))?;
    if v.is_finite() && v > 0.0 && v <= MAX_Z_STEP_UM {
        Ok(v)
    } else {
        Err(format!("{v} µm is outside (0, {MAX_Z_STEP_UM}] µm"))
    }
}

/// Writes `psf.ome.tif` (channels × z × y × x, float32) and `psf.json` into `out`, its
/// planes `z_step_um` apart (default: the job's stack step); returns the JSON.
pub fn export(
    spec: &JobSpec,
    data: &DataDir,
    out: &Path,
    z_step_um: Option<f64>,
) -> Result<Value, PsfExportError> {
    let o = optics(spec, data)?;
    if o.psf == PsfModel::Geometric {
        return Err(err(
            "objective.psf",
            "is \"geometric\": set \"scalar\" or \"vectorial\" to export a diffraction PSF",
        )
        .into());
    }
    let n = o.objective.immersion_index;
    let sin_alpha = o.objective.sin2_theta_max().sqrt();
    let tan_alpha = sin_alpha / (1.0 - sin_alpha * sin_alpha).sqrt();
    let a = o.objective.pixel_um();
    let spectra: Vec<Vec<(f64, f64)>> = o
        .channels
        .iter()
        .map(|c| c.detected_spectrum(&o.dyes, &o.qe))
        .collect();
    // with a design: the emitter at the block's centre depth (as summary.json), each
    // channel's profile there at its detected spectrum's mean wavelength
    let depth = o.psf_depth.as_ref().map(|_| 0.5 * spec.specimen.size_um[2]);
    let profiles: Vec<Option<DepthProfile>> = spectra
        .iter()
        .map(|s| {
            let (setup, d) = (o.psf_depth.as_ref()?, depth?);
            channel_profile_at_depth(o.psf, &setup.mismatch, n, s, d).map(|(_, p)| p)
        })
        .collect();
    let fwhm: Vec<(f64, f64)> = spectra
        .iter()
        .zip(&profiles)
        .map(|(s, p)| match p {
            Some(p) => (p.lateral_fwhm_um, p.axial_fwhm_um),
            None => effective_fwhm(o.psf, sin_alpha, n, s),
        })
        .collect();
    // the brightest plane lies this far from the nominal focus at the emitter's depth
    let shift = profiles
        .iter()
        .flatten()
        .map(|p| (depth.unwrap_or(0.0) - p.focus_depth_um).abs())
        .fold(0.0, f64::max);
    let lateral = fwhm.iter().map(|f| f.0).fold(0.0, f64::max);
    let axial = fwhm.iter().map(|f| f.1).fold(0.0, f64::max);
    // the step asked for, else the job's stack step where it has one, else an eighth of
    // the axial FWHM
    let z = spec.stack.positions();
    let dz = match (z_step_um, z.as_slice()) {
        (Some(dz), _) => dz,
        (None, [z0, z1, ..]) if (z1 - z0).abs() > 0.0 => (z1 - z0).abs(),
        _ => axial / 8.0,
    };
    let half_planes = (((2.0 * axial + shift) / dz).ceil() as usize).clamp(1, MAX_HALF_PLANES);
    let reach_z = half_planes as f64 * dz;
    let half_px =
        (((3.0 * lateral + reach_z * tan_alpha) / a).ceil() as usize).clamp(4, MAX_HALF_PIXELS);
    let lambda_min = spectra
        .iter()
        .flat_map(|s| s.iter().filter(|p| p.1 > 0.0).map(|p| p.0))
        .fold(f64::INFINITY, f64::min);
    if !lambda_min.is_finite() {
        return Err(err("channels", "no channel detects any of the job's emission").into());
    }
    let lambda_max = spectra
        .iter()
        .flat_map(|s| s.iter().filter(|p| p.1 > 0.0).map(|p| p.0))
        .fold(0.0, f64::max);
    let k_of = |lambda: f64| 2.0 * std::f64::consts::PI * n / (lambda * 1e-3);
    let k_max = k_of(lambda_min);
    let b_max = k_max * (reach_z + dz);
    let too_much = |path: &str, what: &str, work: f64| -> PsfExportError {
        err(
            path,
            format!(
                "the PSF stack (±{reach_z:.1} µm) needs {what} of {work:.1e} multiply-adds, at most {MAX_TABLE_WORK:.0e}"
            ),
        )
        .into()
    };
    let tables = match (&o.psf_depth, depth) {
        (Some(setup), Some(d)) => {
            let plan = DepthPsf::plan(
                o.psf,
                setup.mismatch,
                (d, d),
                (k_of(lambda_max), k_max),
                b_max,
            );
            if plan.work > MAX_TABLE_WORK {
                return Err(too_much("objective.design", "aberrated tables", plan.work));
            }
            let t = DepthPsf::build(o.psf, setup.mismatch, plan, setup.surface_z, setup.toward);
            Tables::Depth(t, d, setup.toward)
        }
        _ => {
            let plan = PsfTable::plan(o.psf, sin_alpha, b_max);
            if plan.work > MAX_TABLE_WORK {
                return Err(too_much("objective.psf", "a table", plan.work));
            }
            Tables::Matched(PsfTable::build(o.psf, sin_alpha, b_max))
        }
    };
    let side = 2 * half_px + 1;
    let planes = 2 * half_planes + 1;
    // per channel and plane: the radial profile summed over the bands, then the pixels
    let stack: Vec<Vec<Vec<f32>>> = spectra
        .iter()
        .map(|s| channel_stack(&tables, n, s, a, dz, half_px, half_planes))
        .collect();
    std::fs::create_dir_all(out).map_err(|source| OutputError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let meta = OmeMeta {
        name: format!("{} PSF", spec.name),
        size: [side as u32, side as u32, planes as u32],
        channels: o
            .channels
            .iter()
            .map(|c| OmeChannel {
                name: c.name.clone(),
                emission_nm: None,
                excitation_nm: Some(c.lambda_ex_nm),
            })
            .collect(),
        physical_um: [a, a, dz],
    };
    ometiff::write_f32(&out.join("psf.ome.tif"), &meta, |c, z| stack[c][z].clone())?;
    let summary = json!({
        "name": spec.name,
        "model": o.psf.name(),
        "na": o.objective.na,
        "immersion_index": n,
        "pixel_size_um": a,
        "z_step_um": dz,
        "size": [side, side, planes],
        "value": "photoelectrons per pixel per photon emitted by a point at the centre voxel",
        "truncated_fraction": tables.truncated(),
        "depth_um": depth,
        "channels": o.channels.iter().enumerate().map(|(i, c)| json!({
            "name": c.name,
            "lateral_fwhm_um": fwhm[i].0,
            "axial_fwhm_um": fwhm[i].1,
            "sum_in_focus": stack[i][half_planes].iter().map(|&v| v as f64).sum::<f64>(),
            "focus_depth_um": profiles[i].map(|p| p.focus_depth_um),
            "focal_shift_ratio": profiles[i].map(|p| p.focal_shift_ratio),
        })).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&summary).unwrap_or_default();
    write_atomic(&out.join("psf.json"), text.as_bytes())?;
    Ok(summary)
}

/// The tables an export reads: the index-matched one, or the aberrated ones with the
/// emitter's depth and the z-sign toward the objective.
enum Tables {
    Matched(PsfTable),
    Depth(DepthPsf, f64, f64),
}

impl Tables {
    /// H(a, b) at the plane whose nominal focus lies `z` µm from the emitter along +z,
    /// wavenumber `k`: b = k|z| index-matched (§16); with a design b = k (d − d_f), signed,
    /// d_f = d − toward · z the plane's nominal focal depth (eqs. (99), (102)).
    fn density(&self, a: f64, z: f64, k: f64) -> f64 {
        match self {
            Tables::Matched(t) => t.density(a, k * z.abs()),
            Tables::Depth(t, d, toward) => t.density(a, k * toward * z, *d, k),
        }
    }

    fn truncated(&self) -> f64 {
        match self {
            Tables::Matched(t) => t.truncated,
            Tables::Depth(t, ..) => t.truncated,
        }
    }
}

/// One channel's planes: per plane the PSF summed over wavelength bands of [`BAND_NM`]
/// (each at its weighted mean wavelength) as a radial profile, integrated over each pixel
/// by SUB × SUB points.
#[allow(clippy::too_many_arguments)]
fn channel_stack(
    tables: &Tables,
    n: f64,
    spectrum: &[(f64, f64)],
    a: f64,
    dz: f64,
    half_px: usize,
    half_planes: usize,
) -> Vec<Vec<f32>> {
    use rayon::prelude::*;
    let bands: Vec<(f64, f64)> = spectrum
        .chunks(BAND_NM)
        .filter_map(|c| {
            let w: f64 = c.iter().map(|p| p.1).sum();
            (w > 0.0).then(|| (c.iter().map(|p| p.0 * p.1).sum::<f64>() / w, w))
        })
        .collect();
    let side = 2 * half_px + 1;
    let r_max = (half_px as f64 + 1.0) * a * std::f64::consts::SQRT_2;
    let dr = a / 16.0;
    let radii = (r_max / dr).ceil() as usize + 2;
    (0..2 * half_planes + 1)
        .into_par_iter()
        .map(|p| {
            let z = (p as f64 - half_planes as f64) * dz;
            let profile: Vec<f64> = (0..radii)
                .map(|i| {
                    let rho = i as f64 * dr;
                    bands
                        .iter()
                        .map(|&(lambda, w)| {
                            let k = 2.0 * std::f64::consts::PI * n / (lambda * 1e-3);
                            w * k * k * tables.density(k * rho, z, k)
                        })
                        .sum()
                })
                .collect();
            let at = |rho: f64| {
                let t = rho / dr;
                let i = t as usize;
                if i + 1 >= radii {
                    return 0.0;
                }
                let f = t - i as f64;
                profile[i] * (1.0 - f) + profile[i + 1] * f
            };
            let mut plane = vec![0f32; side * side];
            let cell = a * a / (SUB * SUB) as f64;
            for row in 0..side {
                // rows run along −y (docs/physics.md, eq. (22))
                let y0 = (half_px as f64 - row as f64 - 0.5) * a;
                for col in 0..side {
                    let x0 = (col as f64 - half_px as f64 - 0.5) * a;
                    let mut v = 0.0;
                    for i in 0..SUB {
                        for j in 0..SUB {
                            let x = x0 + (i as f64 + 0.5) * a / SUB as f64;
                            let y = y0 + (j as f64 + 0.5) * a / SUB as f64;
                            v += at((x * x + y * y).sqrt());
                        }
                    }
                    plane[row * side + col] = (v * cell) as f32;
                }
            }
            plane
        })
        .collect()
}
