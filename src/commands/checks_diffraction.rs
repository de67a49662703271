//! Check C10 of docs/physics.md §12: the diffraction PSF (§16). The tables against the
//! closed forms they must reduce to (Airy in focus, sinc² on axis, the collection
//! efficiency per plane), the vectorial table against its direct quadrature at NA 1.1 in
//! water, and a rendered total against the geometric model's over seeds.

use super::checks::{mean_sem, prepare, render, row, CheckResult, Effort};
use crate::physics::psf::{density_direct, effective_fwhm, PsfModel, PsfTable};
use serde_json::{json, Value};

/// Airy's first zero, v = 3.8317.
const AIRY_ZERO: f64 = 3.831_705_970_207_512;

/// The points (v = a sin α, b) where the vectorial table is compared with quadrature: the
/// core, the first ring, defocused planes (tests/diffraction.rs uses them too).
pub const VECTORIAL_POINTS: [(f64, f64); 7] = [
    (0.0, 0.0),
    (1.0, 0.0),
    (2.5, 0.0),
    (4.0, 0.0),
    (0.0, 3.0),
    (2.0, 6.0),
    (7.0, 10.0),
];

/// The scene of the rendered row: a 2 µm cube of EGFP under a 32 µm film (0.5 µm
/// pixels), which holds all the table spreads (20 λ/NA past the geometric disc).
pub fn cube_job(psf: &str, seed: u64, spp: u32) -> Value {
    json!({
        "version": 1, "name": format!("c10-{psf}"), "seed": seed,
        "specimen": { "voxel_size_um": 0.25, "size_um": [8, 8, 2],
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }] },
        "sheet": { "thickness_um": 2.0 },
        "objective": { "na": 0.8, "magnification": 20, "pixel_pitch_um": 10.0,
                       "pixels": [64, 64], "psf": psf },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e10 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": spp },
        "outputs": { "png": false }
    })
}

pub fn check_diffraction(e: Effort) -> Vec<CheckResult> {
    let mut rows = Vec::new();
    // in focus, paraxial (NA/n = 0.1): FWHM in λ/NA and the energy inside the first zero
    let s = 0.1;
    let (fwhm, _) = effective_fwhm(PsfModel::Scalar, s, 1.0, &[(500.0, 1.0)]);
    rows.push(row(
        "10 scalar in-focus FWHM, NA/n 0.1 (λ/NA)",
        0.5145,
        fwhm / (0.5 / s),
        0.01,
        "Airy [2J1(v)/v]^2: 0.5145 λ/NA".into(),
    ));
    let ee = PsfTable::build(PsfModel::Scalar, s, 1.0).encircled_energy(AIRY_ZERO / s, 0.0);
    rows.push(row(
        "10 energy inside the first zero (scalar, NA/n 0.1)",
        0.838,
        ee,
        0.005 / 0.838,
        "Airy: 1 - J0(3.832)^2 - J1(3.832)^2 = 0.838".into(),
    ));
    // on axis, paraxial: [sin(u/4)/(u/4)]^2, u = b sin^2 α
    let peak = density_direct(PsfModel::Scalar, s, 0.0, 0.0);
    let worst = (1..40)
        .map(|i| {
            let u = i as f64 * 0.5;
            let want = ((u / 4.0).sin() / (u / 4.0)).powi(2);
            (density_direct(PsfModel::Scalar, s, 0.0, u / (s * s)) / peak - want).abs()
        })
        .fold(0.0, f64::max);
    rows.push(row(
        "10 on-axis sinc^2 (max deviation / peak)",
        0.0,
        worst,
        5e-3,
        "u = 2π NA² Δz/(nλ) from 0 to 19.5".into(),
    ));
    // vectorial, NA 1.1 in water: the table against the direct quadrature
    let s = 1.1 / 1.33;
    let t = PsfTable::build(PsfModel::Vectorial, s, 12.0);
    let peak = density_direct(PsfModel::Vectorial, s, 0.0, 0.0);
    let worst = VECTORIAL_POINTS
        .iter()
        .map(|&(v, b)| {
            (t.density(v / s, b) - density_direct(PsfModel::Vectorial, s, v / s, b)).abs() / peak
        })
        .fold(0.0, f64::max);
    rows.push(row(
        "10 vectorial table vs quadrature, NA 1.1 water",
        0.0,
        worst,
        3e-3,
        "max deviation / peak over 7 points (v, b); tests/diffraction.rs checks an independent evaluation".into(),
    ));
    rows.push(row(
        "10 plane energy / collection efficiency",
        1.0,
        1.0 - t.truncated,
        0.01,
        "the smallest over the table's planes; the tail past the last radius is folded back".into(),
    ));
    // rendered: the film total of the vectorial model against the geometric one
    let seeds = e.seeds.max(16);
    let spp = 4 * e.spp;
    let totals = |psf: &str| -> Vec<f64> {
        (0..seeds)
            .map(|seed| {
                let p = prepare(&cube_job(psf, seed, spp));
                render(&p, 0).channels[0].detected_photoelectrons
            })
            .collect()
    };
    let (g, g_se) = mean_sem(&totals("geometric"));
    let (v, v_se) = mean_sem(&totals("vectorial"));
    let se = (g_se * g_se + v_se * v_se).sqrt();
    rows.push(row(
        "10 film total, vectorial / geometric",
        g,
        v,
        4.5 * se / g,
        format!("{seeds} seeds each at {spp} samples per pixel; tolerance 4.5 standard errors of the difference"),
    ));
    rows
}
