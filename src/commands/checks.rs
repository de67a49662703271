//! The checks C1–C9 of docs/physics.md §12 as code (`lsfm validate`; C10–C16 are in
//! checks_diffraction, checks_transport, checks_sheets, checks_scattering,
//! checks_index_mismatch, checks_boundaries and checks_steps, `run_all` runs them all): each builds its own
//! scene through the job spec (the same path a user's job takes), renders it, and compares
//! with the closed form.
//!
//! Tolerances come from the Monte Carlo error each check measures: the scene is rendered
//! with K independent seeds, the standard error of the mean is s/√K, and a check passes when
//! the deviation from the expectation is within 4 standard errors (and, where the check
//! has one, within its fixed bound too: 1 % for brightness (C1), 2 % for the defocus radius
//! (C3); docs/physics.md, eq. (37)).
//! Deterministic checks (linearity, determinism, quadrature) use fixed bounds stated below.

use crate::files::DataDir;
use crate::job::{self, Prepared};
use crate::output::exr::section_exr_bytes;
use crate::physics::spectrum::{bin_wavelength, N_BINS};
use crate::physics::units;
use crate::render::{render_section, Control, SectionResult};
use crate::spec::Limits;
use serde::Serialize;
use serde_json::{json, Value};

/// One row of the validation table.
#[derive(Clone, Debug, Serialize)]
pub struct CheckResult {
    pub check: String,
    pub expected: f64,
    pub measured: f64,
    pub rel_error: f64,
    pub tolerance: f64,
    pub pass: bool,
    pub note: String,
}

/// All rows.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Report {
    pub checks: Vec<CheckResult>,
}

impl Report {
    pub fn all_pass(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.pass)
    }

    /// The table printed by `lsfm validate`.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{:<46} {:>13} {:>13} {:>10} {:>10}  {}\n",
            "check", "expected", "measured", "rel.error", "tolerance", "pass"
        );
        for c in &self.checks {
            s += &format!(
                "{:<46} {:>13.6e} {:>13.6e} {:>10.2e} {:>10.2e}  {}\n",
                c.check,
                c.expected,
                c.measured,
                c.rel_error,
                c.tolerance,
                if c.pass { "PASS" } else { "FAIL" }
            );
        }
        for c in self.checks.iter().filter(|c| !c.note.is_empty()) {
            s += &format!("  {}: {}\n", c.check, c.note);
        }
        s += &format!(
            "{} of {} checks pass\n",
            self.checks.iter().filter(|c| c.pass).count(),
            self.checks.len()
        );
        s
    }

    pub fn json(&self) -> Value {
        json!({ "all_pass": self.all_pass(), "checks": self.checks })
    }
}

pub(super) fn row(
    check: &str,
    expected: f64,
    measured: f64,
    tolerance: f64,
    note: String,
) -> CheckResult {
    let rel_error = if expected != 0.0 {
        (measured - expected).abs() / expected.abs()
    } else {
        measured.abs()
    };
    CheckResult {
        check: check.into(),
        expected,
        measured,
        rel_error,
        tolerance,
        pass: rel_error <= tolerance,
        note,
    }
}

/// Builds a job from JSON (the user's path: validation, defaults, build).
pub fn prepare(doc: &Value) -> Prepared {
    // The validation scenes are ours: a failure to build one is a defect of this module.
    job::prepare(
        &doc.to_string(),
        &Limits::default(),
        &DataDir {
            root: ".".into(),
            confined: true,
        },
    )
    .unwrap_or_else(|e| panic!("validation scene does not build: {e}"))
}

pub(super) fn render(p: &Prepared, k: usize) -> SectionResult {
    render_section(&p.scene, k, &Control::default())
        .unwrap_or_else(|e| panic!("validation render: {e}"))
}

/// Mean and standard error of the mean.
pub fn mean_sem(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (m, 0.0);
    }
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// A test dye that absorbs only at 470–490 nm and emits only at 500–540 nm: no inner-filter
/// effect, so the brightness equation (docs/physics.md, eq. (38)) holds exactly.
fn flat_dye() -> Value {
    json!({ "name": "flat-test", "extinction_coefficient": 50000, "quantum_yield": 0.5,
            "excitation": [[470, 1.0], [490, 1.0]],
            "emission": [[500, 0.0], [520, 1.0], [540, 0.0]] })
}

/// Sizes of each check: full for `lsfm validate`, smaller for tests and CI.
#[derive(Clone, Copy, Debug)]
pub struct Effort {
    pub seeds: u64,
    pub spp: u32,
}

impl Effort {
    pub fn new(quick: bool) -> Self {
        if quick {
            Effort { seeds: 8, spp: 4 }
        } else {
            Effort { seeds: 16, spp: 16 }
        }
    }
}

/// The brightness cube: side L, concentration c, uniform sheet T ≥ L covering it.
pub fn brightness_job(side: &str, photons: f64, seed: u64, spp: u32) -> Value {
    json!({
        "version": 1, "name": "brightness-cube", "seed": seed,
        "specimen": { "voxel_size_um": 0.5, "size_um": [10, 10, 10],
                      "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 10, 10],
                                    "dye": "flat-test", "concentration_uM": 1000.0 }] },
        "dyes": [flat_dye()],
        "sheet": { "profile": "uniform", "thickness_um": 12.0, "height_um": 12.0 },
        "objective": { "na": 0.8, "immersion_index": 1.33, "magnification": 26, "pixel_pitch_um": 6.5,
                       "pixels": [96, 96], "side": side, "focus_offset_um": 2.0 },
        "channels": [{ "name": "cam", "excitation_nm": 480, "photons": photons, "filter": "none" }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": spp }
    })
}

/// F_det of the brightness check (docs/physics.md, check C1, eq. (38)).
pub fn brightness_expected(p: &Prepared, photons: f64) -> f64 {
    let s = &p.scene;
    let (l, h, t) = (10.0, 12.0, 12.0);
    let d = &s.dyes[0];
    let sigma = d.sigma(480.0);
    let n = units::number_density(1000.0);
    let mu = sigma * n; // the dye is the only absorber
    photons / (h * t)
        * l
        * l
        * (1.0 - (-sigma * n * l).exp())
        * d.phi
        * (sigma * n / mu)
        * s.objective.collection_fraction()
}

/// Check C1: brightness equation for both camera sides, and linearity over 1e12–1e13 photons.
/// The verdict of check C1 on one camera side: the mean of the seeds' totals against F_det,
/// within 4 standard errors of the mean, at most 1 % (docs/physics.md, check C1).
pub fn brightness_row(side: &str, totals: &[f64], expect: f64, spp: u32) -> CheckResult {
    let (m, sem) = mean_sem(totals);
    let tol = (4.0 * sem / expect).clamp(1e-6, 0.01);
    row(
        &format!("1 brightness F_det, camera {side}"),
        expect,
        m,
        tol,
        format!(
            "{} seeds × {spp} spp; MC standard error {:.2e} (relative); tolerance 4 × that, at most 1 %",
            totals.len(),
            sem / expect
        ),
    )
}

pub fn check_brightness(e: Effort) -> Vec<CheckResult> {
    let mut out = Vec::new();
    let photons = 1e12;
    for side in ["+z", "-z"] {
        let totals: Vec<f64> = (0..e.seeds)
            .map(|seed| {
                let p = prepare(&brightness_job(side, photons, seed + 1, e.spp));
                render(&p, 0).channels[0].detected_photoelectrons
            })
            .collect();
        let expect =
            brightness_expected(&prepare(&brightness_job(side, photons, 1, e.spp)), photons);
        out.push(brightness_row(side, &totals, expect, e.spp));
    }
    // linearity: the same seed at 1e12..1e13 photons; detected/incident is constant
    let levels = [1e12, 2e12, 5e12, 1e13];
    let ratios: Vec<f64> = levels
        .iter()
        .map(|n| {
            render(&prepare(&brightness_job("+z", *n, 1, e.spp.min(4))), 0).channels[0]
                .detected_photoelectrons
                / n
        })
        .collect();
    let (rmin, rmax) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), r| (a.min(*r), b.max(*r)));
    // least-squares intercept of detected vs incident, relative to the largest signal
    let (xs, ys): (Vec<f64>, Vec<f64>) =
        levels.iter().zip(&ratios).map(|(n, r)| (*n, n * r)).unzip();
    let (xm, ym) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - xm) * (y - ym))
        .sum::<f64>()
        / xs.iter().map(|x| (x - xm) * (x - xm)).sum::<f64>();
    let intercept = ym - slope * xm;
    out.push(row(
        "1 brightness linear over 1e12–1e13 photons",
        rmin,
        rmax,
        1e-9,
        format!(
            "detected/incident from {rmin:.6e} to {rmax:.6e}; fitted intercept {:.1e} of the 1e13 signal (float rounding only)",
            intercept / ys[3]
        ),
    ));
    out
}

/// Check C2: the unfiltered film spectrum, normalised, is the dye's emission spectrum.
pub fn check_spectrum(e: Effort) -> Vec<CheckResult> {
    let mut out = Vec::new();
    for dye in ["EGFP", "mCherry"] {
        let ex = if dye == "EGFP" { 488 } else { 561 };
        let spectra: Vec<Vec<f64>> = (0..e.seeds)
            .map(|seed| {
                let p = prepare(&json!({
                    "version": 1, "name": "spectrum", "seed": seed + 1,
                    "specimen": { "voxel_size_um": 0.5, "size_um": [20, 20, 20],
                                  "objects": [{ "type": "sphere", "center_um": [0, 0, 0], "radius_um": 6,
                                                "dye": dye, "concentration_uM": 1.0 }] },
                    "sheet": { "profile": "gaussian", "thickness_um": 4.0 },
                    "objective": { "na": 0.5, "magnification": 50, "pixel_pitch_um": 6.5, "pixels": [64, 64] },
                    "channels": [{ "name": "c", "excitation_nm": ex, "photons": 1e12, "filter": "none" }],
                    "stack": { "z_um": [0.0] },
                    "sampling": { "samples_per_pixel": e.spp * 16 }
                }));
                let r = render(&p, 0);
                let f = &r.channels[0].spectra.film_unfiltered;
                let sum: f64 = f.iter().sum();
                f.iter().map(|v| v / sum).collect()
            })
            .collect();
        // the scene's dye is this built-in one
        let em = crate::physics::dye::find_builtin(dye)
            .unwrap_or_else(|| panic!("validation dye {dye} is built in"))
            .emission
            .values()
            .to_vec();
        let peak = em.iter().cloned().fold(0.0, f64::max);
        let mut worst = 0.0f64;
        let mut worst_sem = 0.0f64;
        let mut mean_spec = vec![0.0; N_BINS];
        let mut max_sem = 0.0f64;
        for b in 0..N_BINS {
            let xs: Vec<f64> = spectra.iter().map(|s| s[b]).collect();
            let (m, sem) = mean_sem(&xs);
            mean_spec[b] = m;
            max_sem = max_sem.max(sem);
            if (m - em[b]).abs() / peak > worst {
                worst = (m - em[b]).abs() / peak;
                worst_sem = sem / peak;
            }
        }
        // the peak of the seeds' mean spectrum, with its jackknife standard error (the
        // peaks of the leave-one-seed-out means); tolerance 4 × that, at most 0.5 nm, the
        // "same nm" bound of the spectrum check (docs/physics.md, check C2)
        let (pe, pm) = (peak_nm(&em), peak_nm(&mean_spec));
        let n = spectra.len() as f64;
        let loo: Vec<f64> = spectra
            .iter()
            .map(|s| {
                let m: Vec<f64> = (0..N_BINS)
                    .map(|b| (n * mean_spec[b] - s[b]) / (n - 1.0))
                    .collect();
                peak_nm(&m)
            })
            .collect();
        let loo_mean = loo.iter().sum::<f64>() / n;
        let peak_sem =
            ((n - 1.0) / n * loo.iter().map(|p| (p - loo_mean).powi(2)).sum::<f64>()).sqrt();
        let tol_nm = (4.0 * peak_sem).min(0.5);
        let mut r = row(
            &format!("2 film spectrum peak = emission peak, {dye}"),
            pe,
            pm,
            tol_nm / pe,
            format!(
                "peak located by a parabola through the 17 bins around the smoothed largest; jackknife standard error {peak_sem:.2} nm over {} seeds; tolerance 4 × that, at most 0.5 nm (same nm)",
                e.seeds
            ),
        );
        r.pass = (pe - pm).abs() <= tol_nm;
        out.push(r);
        let tol = 4.0 * max_sem / peak;
        let mut r = row(
            &format!("2 film spectrum = em(λ), {dye} (max dev/peak)"),
            1.0,
            1.0 + worst,
            tol,
            format!(
                "largest deviation {worst:.2e} of the peak (its bin's standard error {worst_sem:.2e}); tolerance 4 × largest per-bin standard error over {} seeds",
                e.seeds
            ),
        );
        r.pass = worst <= tol;
        out.push(r);
    }
    out
}

/// Half-width, in bins, of the window [`peak_nm`] fits its parabola over.
const PEAK_HALF_WIDTH: usize = 8;

/// Peak wavelength to a fraction of a nm: the vertex of the least-squares parabola through the
/// 2·8 + 1 bins around the largest bin of the 5-bin moving average, refitted once around the
/// bin of that vertex. The window's place does not jump with the noise of a flat top (as
/// mCherry's is); the parabola's bias on a real band is the same for the emission spectrum
/// and the film's, which the check compares with the same function.
fn peak_nm(s: &[f64]) -> f64 {
    let smooth = |b: usize| {
        let (lo, hi) = (b.saturating_sub(2), (b + 2).min(s.len() - 1));
        s[lo..=hi].iter().sum::<f64>() / (hi + 1 - lo) as f64
    };
    let i = (0..s.len()).fold(0, |a, b| if smooth(b) > smooth(a) { b } else { a });
    let t = parabola_vertex(s, i);
    let j = (i as f64 + t).round().clamp(0.0, (s.len() - 1) as f64) as usize;
    bin_wavelength(j) + parabola_vertex(s, j)
}

/// Vertex (bins from `i`, within the window) of the least-squares parabola through the bins
/// within [`PEAK_HALF_WIDTH`] of `i`; 0 where the fit is not concave.
fn parabola_vertex(s: &[f64], i: usize) -> f64 {
    let lo = i.saturating_sub(PEAK_HALF_WIDTH);
    let hi = (i + PEAK_HALF_WIDTH).min(s.len() - 1);
    // fit y = c0 + c1 t + c2 t² with t = bin − i
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (b, y) in s.iter().enumerate().take(hi + 1).skip(lo) {
        let t = b as f64 - i as f64;
        let p = [1.0, t, t * t];
        for (u, pu) in p.iter().enumerate() {
            for (w, pw) in p.iter().enumerate() {
                m[u][w] += pu * pw;
            }
            r[u] += pu * y;
        }
    }
    // Cramer's rule for the 3×3 normal equations
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let solve = |k: usize| {
        let mut a = m;
        for u in 0..3 {
            a[u][k] = r[u];
        }
        det(a) / d
    };
    let (c1, c2) = (solve(1), solve(2));
    let h = PEAK_HALF_WIDTH as f64;
    if c2 < 0.0 {
        (-c1 / (2.0 * c2)).clamp(-h, h)
    } else {
        0.0
    }
}

/// Check C3: a sub-resolution bead at Δz from the focal plane images as a disc of radius
/// R = Δz tan θ_max. Its second moment: for the radiometric model the irradiance across the
/// disc falls as cos³θ, so ⟨r²⟩ = R² · cos θ_max / (1 + cos θ_max) — the uniform disc's
/// R²/2 in the small-angle limit (ARCHITECTURE.md says why). R is recovered from ⟨r²⟩ after
/// removing the pixel (a²/6) and voxel (v²/6 lateral, v²/12 in depth) spreads.
pub fn check_defocus(e: Effort) -> Vec<CheckResult> {
    let dz = 10.0;
    let v = 0.25;
    let job = |seed: u64| {
        prepare(&json!({
            "version": 1, "name": "defocus", "seed": seed,
            "specimen": { "voxel_size_um": v, "size_um": [4, 4, 4], "origin_um": [-2, -2, -2],
                          "objects": [{ "type": "beads", "count": 1, "radius_um": 0.05, "dye": "flat-test",
                                        "concentration_uM": 100.0, "positions_um": [[0.125, 0.125, 0.125]] }] },
            "dyes": [flat_dye()],
            "sheet": { "profile": "uniform", "thickness_um": 8.0 },
            "objective": { "na": 0.8, "magnification": 26, "pixel_pitch_um": 6.5, "pixels": [64, 64],
                           "focus_offset_um": dz, "center_um": [0.125, 0.125] },
            "channels": [{ "name": "c", "excitation_nm": 480, "photons": 1e12 }],
            "stack": { "z_um": [0.125] },
            "sampling": { "samples_per_pixel": e.spp * 16 }
        }))
    };
    let radii: Vec<(f64, f64, f64)> = (0..e.seeds)
        .map(|seed| {
            let p = job(seed + 1);
            let r = render(&p, 0);
            let o = &p.scene.objective;
            let img = &r.channels[0].expected_e;
            let (mut s, mut s2, mut outside) = (0.0, 0.0, 0.0);
            let rr = dz * o.theta_max().tan();
            for row_i in 0..o.height {
                for col in 0..o.width {
                    let [x, y] = o.pixel_center(col, row_i);
                    let val = img[(row_i * o.width + col) as usize] as f64;
                    let r2 = (x - 0.125).powi(2) + (y - 0.125).powi(2);
                    s += val;
                    s2 += val * r2;
                    if r2.sqrt() > rr + o.pixel_um() {
                        outside += val;
                    }
                }
            }
            let c = o.theta_max().cos();
            let a = o.pixel_um();
            let k = (1.0 - c) / c; // ⟨r²⟩ = ⟨Δz²⟩ (1 − c)/c
            let m2 = s2 / s - a * a / 6.0 - v * v / 6.0 - k * v * v / 12.0;
            let r_est = (m2 / k).sqrt() * o.theta_max().tan();
            (r_est, outside / s, m2 / (rr * rr))
        })
        .collect();
    let p = job(1);
    let o = &p.scene.objective;
    let expect_r = dz * o.theta_max().tan();
    let c = o.theta_max().cos();
    let (m, sem) = mean_sem(&radii.iter().map(|r| r.0).collect::<Vec<_>>());
    let (frac_out, _) = mean_sem(&radii.iter().map(|r| r.1).collect::<Vec<_>>());
    let (ratio, ratio_sem) = mean_sem(&radii.iter().map(|r| r.2).collect::<Vec<_>>());
    let mut r1 = row(
        "3 defocus disc radius Δz·tan θmax",
        expect_r,
        m,
        0.02,
        format!(
            "Δz {dz} µm, NA 0.8/1.33; MC standard error {:.1e}; light beyond R + 1 px: {frac_out:.1e}",
            sem / expect_r
        ),
    );
    r1.pass = r1.rel_error <= 0.02;
    let ratio_expect = c / (1.0 + c);
    let tol = (4.0 * ratio_sem / ratio_expect).max(1e-3);
    let r2 = row(
        "3 defocus ⟨r²⟩/R² = cosθ/(1+cosθ)",
        ratio_expect,
        ratio,
        tol,
        format!(
            "uniform-disc limit 1/2 differs by {:.1} %",
            (0.5 / ratio_expect - 1.0) * 100.0
        ),
    );
    vec![r1, r2]
}

/// The layer-scan job of check C4.
fn layer_job(profile: &str, thickness: f64, zs: &[f64], seed: u64, spp: u32) -> Value {
    json!({
        "version": 1, "name": "sheet-scan", "seed": seed,
        "specimen": { "voxel_size_um": 0.25, "size_um": [30, 30, 24],
                      "objects": [{ "type": "layer", "z_um": 0.125, "thickness_um": 0.25, "dye": "flat-test",
                                    "concentration_uM": 10.0 }] },
        "dyes": [flat_dye()],
        "sheet": { "profile": profile, "thickness_um": thickness },
        "objective": { "na": 0.5, "magnification": 32.5, "pixel_pitch_um": 6.5, "pixels": [50, 50] },
        "channels": [{ "name": "c", "excitation_nm": 480, "photons": 1e12 }],
        "stack": { "z_um": zs },
        "sampling": { "samples_per_pixel": spp }
    })
}

/// FWHM of a sampled profile by linear interpolation at half maximum.
fn fwhm(z: &[f64], y: &[f64]) -> f64 {
    let m = y.iter().cloned().fold(0.0, f64::max);
    let h = m / 2.0;
    let i0 = y.iter().position(|v| *v >= h).unwrap_or(0);
    let i1 = y.len() - 1 - y.iter().rev().position(|v| *v >= h).unwrap_or(0);
    let left = if i0 > 0 {
        z[i0 - 1] + (h - y[i0 - 1]) / (y[i0] - y[i0 - 1]) * (z[i0] - z[i0 - 1])
    } else {
        z[0]
    };
    let right = if i1 + 1 < y.len() {
        z[i1] + (y[i1] - h) / (y[i1] - y[i1 + 1]) * (z[i1 + 1] - z[i1])
    } else {
        z[i1]
    };
    right - left
}

/// Check C4: a thin layer scanned through z reproduces the sheet profile E(z): the detected
/// signal per section follows ∫_layer E dz (computed here by direct quadrature of the
/// profile, docs/physics.md, eqs. (11), (12) and (41), independent of the renderer's erf),
/// and a thicker sheet gives a wider profile.
pub fn check_sheet_profile(e: Effort) -> Vec<CheckResult> {
    let zs: Vec<f64> = (0..33).map(|i| -8.0 + 0.5 * i as f64 + 0.125).collect();
    let mut out = Vec::new();
    let mut widths = Vec::new();
    for (profile, t) in [("gaussian", 3.0), ("gaussian", 6.0), ("uniform", 4.0)] {
        let p = prepare(&layer_job(profile, t, &zs, 1, e.spp));
        let r: Vec<f64> = (0..zs.len())
            .map(|k| render(&p, k).channels[0].detected_photoelectrons)
            .collect();
        // expected shape at the field's centre x = 0: ∫ over the layer [0, 0.25] of the profile
        let w0 = t / (2.0 * std::f64::consts::LN_2).sqrt();
        let expect: Vec<f64> = zs
            .iter()
            .map(|z_s| {
                let n = 200;
                (0..n)
                    .map(|i| {
                        let z = 0.25 * (i as f64 + 0.5) / n as f64;
                        if profile == "gaussian" {
                            (-2.0 * (z - z_s).powi(2) / (w0 * w0)).exp() / w0
                        } else if (z - z_s).abs() <= t / 2.0 {
                            1.0 / t
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>()
                    / n as f64
            })
            .collect();
        let (mr, me) = (
            r.iter().cloned().fold(0.0, f64::max),
            expect.iter().cloned().fold(0.0, f64::max),
        );
        let worst = r
            .iter()
            .zip(&expect)
            .map(|(a, b)| (a / mr - b / me).abs())
            .fold(0.0, f64::max);
        let (fw_m, fw_e) = (fwhm(&zs, &r), fwhm(&zs, &expect));
        widths.push(fw_m);
        // the camera sees a 10 µm field where the Gaussian's w(x) varies by < 0.5 %; the
        // profile agrees to within that plus MC noise (< 0.3 % here): tolerance 2 %.
        let mut rr = row(
            &format!("4 layer scan FWHM, {profile} {t} µm"),
            fw_e,
            fw_m,
            0.02,
            format!("largest deviation of the normalised profile {worst:.2e}"),
        );
        rr.pass = rr.rel_error <= 0.02 && worst <= 0.02;
        out.push(rr);
    }
    let mut r = row(
        "4 thicker sheet blurs more (FWHM 6 µm / 3 µm)",
        2.0,
        widths[1] / widths[0],
        0.05,
        String::new(),
    );
    r.pass = widths[1] > widths[0] && r.rel_error <= 0.05;
    out.push(r);
    out
}

/// Check C5: the photons the renderer's model says a section emits equal ∫ E σ N φ dV by
/// brute-force quadrature (8³ points per voxel, τ by a fine running sum along x), and the
/// unfiltered film total equals emitted × (1 − cos θ_max)/2 when the field holds the whole
/// specimen and nothing absorbs the emission.
pub fn check_energy(e: Effort) -> Vec<CheckResult> {
    let doc = json!({
        "version": 1, "name": "energy", "seed": 1,
        "specimen": { "voxel_size_um": 0.5, "size_um": [12, 12, 12],
                      "medium": { "absorption_per_um": 0.02 },
                      "objects": [{ "type": "sphere", "center_um": [0.3, -0.2, 0.1], "radius_um": 4.2,
                                    "dye": "flat-test", "concentration_uM": 2000.0 }] },
        "dyes": [flat_dye()],
        "sheet": { "profile": "gaussian", "thickness_um": 3.0, "waist_x_um": -2.0 },
        "objective": { "na": 0.8, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [96, 96] },
        "channels": [{ "name": "c", "excitation_nm": 480, "photons": 1e12 }],
        "stack": { "z_um": [0.7] },
        "sampling": { "samples_per_pixel": e.spp }
    });
    let p = prepare(&doc);
    let s = &p.scene;
    let ch = &s.channels[0];
    let exc = crate::render::excitation::Excitation::compute(s, ch, 0.7);
    // brute force: midpoint rule on an 8× finer lattice
    let g = &s.grid;
    let sub = 8usize;
    let h = g.voxel_um / sub as f64;
    let sheet = &ch.sheet;
    let sigma = s.dyes[0].sigma(480.0);
    let phi = s.dyes[0].phi;
    let mu_m = s.medium.mu_ext_at(480.0);
    let mut total = 0.0;
    for iz in 0..g.dims[2] * sub {
        let z = g.origin_um[2] + (iz as f64 + 0.5) * h;
        for iy in 0..g.dims[1] * sub {
            let y = g.origin_um[1] + (iy as f64 + 0.5) * h;
            let mut tau = 0.0;
            for ix in 0..g.dims[0] * sub {
                let x = g.origin_um[0] + (ix as f64 + 0.5) * h;
                let vox = g.get(ix / sub, iy / sub, iz / sub);
                let n = units::number_density(vox.concentration as f64);
                let mu = if vox.dye > 0 { sigma * n } else { 0.0 } + mu_m;
                // τ at the midpoint: half of this cell's depth
                let e_p = ch.photons
                    * sheet.irradiance_per_photon(x, y, z, 0.7)
                    * (-(tau + mu * h / 2.0)).exp();
                if vox.dye > 0 {
                    total += e_p * sigma * n * phi * h * h * h;
                }
                tau += mu * h;
            }
        }
    }
    let model = exc.emitted_total();
    let mut out = vec![row(
        "5 emitted photons = ∫ E σN φ dV (quadrature)",
        total,
        model,
        2e-3,
        "midpoint rule on 1/8-voxel cells: its error (Gaussian curvature over 62 nm) is < 1e-3"
            .into(),
    )];
    // the film check needs the emission unabsorbed: a medium absorbing only at λ_ex
    let unabsorbed =
        json!({ "absorption_per_um": [[350, 0.02], [495, 0.02], [496, 0.0], [800, 0.0]] });
    let mut d0 = doc.clone();
    d0["specimen"]["medium"] = unabsorbed.clone();
    out.push(film_total_row(
        "5 film total = emitted × (1−cosθ)/2",
        "medium absorbing only at λ_ex",
        &d0,
        e,
    ));
    // the same over a block 6.6 Rayleigh ranges wide (x_R = 9 µm), where the support
    // ±3 w(x) that a ray walks near the waist is 3.5 times narrower than at the block's ends
    let mut wide = d0;
    wide["specimen"]["size_um"] = json!([60, 12, 12]);
    wide["specimen"]["objects"] = json!([{ "type": "box", "center_um": [0, 0, 0], "size_um": [56, 8, 8],
                                           "dye": "flat-test", "concentration_uM": 2000.0 }]);
    wide["sheet"] = json!({ "profile": "gaussian", "thickness_um": 1.2, "waist_x_um": 0.0 });
    wide["objective"] =
        json!({ "na": 0.8, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [128, 32] });
    out.push(film_total_row(
        "5 film total, Gaussian over 6.6 x_R",
        "per-ray support ±3 w(x): waist 1.2 µm FWHM, 60 µm block",
        &wide,
        e,
    ));
    out
}

/// The unfiltered film total of `doc`'s first section over `e.seeds` seeds against the
/// photons it emits times the collection fraction (1 − cos θ_max)/2: `doc` must absorb none
/// of the emission.
fn film_total_row(name: &str, what: &str, doc: &Value, e: Effort) -> CheckResult {
    let films: Vec<f64> = (0..e.seeds)
        .map(|seed| {
            let mut d = doc.clone();
            d["seed"] = json!(seed + 1);
            r_film(&prepare(&d))
        })
        .collect();
    let (m, sem) = mean_sem(&films);
    let p = prepare(doc);
    let z_s = p.scene.sections_z[0];
    let exc = crate::render::excitation::Excitation::compute(&p.scene, &p.scene.channels[0], z_s);
    let expect = exc.emitted_total() * p.scene.objective.collection_fraction();
    row(
        name,
        expect,
        m,
        (4.0 * sem / expect).max(1e-4),
        format!(
            "{what}; {} seeds; MC standard error {:.1e}",
            e.seeds,
            sem / expect
        ),
    )
}

fn r_film(p: &Prepared) -> f64 {
    render(p, 0).channels[0]
        .spectra
        .film_unfiltered
        .iter()
        .sum()
}

/// Check C6: the RMS pixel error against a high-sample reference falls as 1/√spp: the fitted
/// log-log slope is −0.5 within 0.05 (the slope's own scatter over 4096 pixels is ~0.01).
pub fn check_convergence(e: Effort) -> Vec<CheckResult> {
    let job = |spp: u32, seed: u64| {
        prepare(&json!({
            "version": 1, "name": "convergence", "seed": seed,
            "specimen": { "voxel_size_um": 0.5, "size_um": [20, 20, 20],
                          "objects": [{ "type": "sphere", "center_um": [0, 0, 0], "radius_um": 5,
                                        "dye": "EGFP", "concentration_uM": 1.0 },
                                      { "type": "beads", "count": 60, "radius_um": 0.1, "dye": "EGFP",
                                        "concentration_uM": 200.0, "seed": 5 }] },
            "sheet": { "profile": "gaussian", "thickness_um": 3.0 },
            "objective": { "na": 0.5, "magnification": 26, "pixel_pitch_um": 6.5, "pixels": [64, 64] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12, "filter": { "bandpass_nm": [525, 50] } }],
            "stack": { "z_um": [0.0] },
            // the 1/√N law is the independent sampler's; sobol converges faster
            // (docs/physics.md §10.1, `lsfm bench --noise`)
            "sampling": { "samples_per_pixel": spp, "sampler": "independent" }
        }))
    };
    let reference = render(&job(e.spp * 64, 999), 0).channels[0]
        .expected_e
        .clone();
    let ref_var_per_spp = {
        // the reference's own variance, removed from each error estimate: from two
        // independent renders at the reference count
        let other = render(&job(e.spp * 64, 998), 0).channels[0]
            .expected_e
            .clone();
        reference
            .iter()
            .zip(&other)
            .map(|(a, b)| ((a - b) as f64).powi(2))
            .sum::<f64>()
            / 2.0
    };
    let norm: f64 = reference.iter().map(|a| (*a as f64).powi(2)).sum();
    let counts = [2u32, 8, 32];
    let errs: Vec<f64> = counts
        .iter()
        .map(|&spp| {
            let img = render(&job(spp, 7), 0).channels[0].expected_e.clone();
            let se: f64 = img
                .iter()
                .zip(&reference)
                .map(|(a, b)| ((a - b) as f64).powi(2))
                .sum();
            ((se - ref_var_per_spp).max(0.0) / norm).sqrt()
        })
        .collect();
    let lx: Vec<f64> = counts.iter().map(|c| (*c as f64).ln()).collect();
    let ly: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let (xm, ym) = (lx.iter().sum::<f64>() / 3.0, ly.iter().sum::<f64>() / 3.0);
    let slope = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (x - xm) * (y - ym))
        .sum::<f64>()
        / lx.iter().map(|x| (x - xm) * (x - xm)).sum::<f64>();
    let mut r = row(
        "6 convergence: log-log slope of RMS error",
        -0.5,
        slope,
        0.1,
        format!(
            "relative RMS error at 2, 8, 32 spp: {:.3e}, {:.3e}, {:.3e}",
            errs[0], errs[1], errs[2]
        ),
    );
    r.pass = (slope + 0.5).abs() <= 0.05;
    r.tolerance = 0.1; // 0.05 absolute on the slope = 0.1 relative to 0.5
    vec![r]
}

/// Check C7: the same job and seed give the same EXR bytes with 1 and 2 threads.
pub fn check_determinism(e: Effort) -> Vec<CheckResult> {
    let p = prepare(&json!({
        "version": 1, "name": "determinism", "seed": 42,
        "specimen": { "voxel_size_um": 0.5, "size_um": [20, 20, 20],
                      "objects": [{ "type": "beads", "count": 100, "radius_um": 0.1, "dye": "EGFP", "concentration_uM": 100.0 },
                                  { "type": "sphere", "center_um": [3, 2, 0], "radius_um": 3, "dye": "mCherry", "concentration_uM": 2.0 }] },
        "sheet": { "profile": "gaussian", "thickness_um": 3.0 },
        "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [40, 40] },
        "channels": [{ "name": "g", "excitation_nm": 488, "photons": 1e12, "filter": { "bandpass_nm": [525, 50] } },
                     { "name": "r", "excitation_nm": 561, "photons": 1e12, "filter": { "longpass_nm": 590 } }],
        "camera": { "noise": {} },
        "stack": { "z_um": [0.0, 1.0] },
        "sampling": { "samples_per_pixel": e.spp }
    }));
    let bytes = |threads: usize| -> Vec<Vec<u8>> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        pool.install(|| {
            (0..2)
                .map(|k| section_exr_bytes(&render(&p, k)).unwrap_or_default())
                .collect()
        })
    };
    let (a, b) = (bytes(1), bytes(2));
    let same = a == b && !a[0].is_empty();
    let mut r = row(
        "7 determinism: EXR bytes, 1 vs 2 threads",
        1.0,
        if same { 1.0 } else { 0.0 },
        0.0,
        String::new(),
    );
    r.pass = same;
    vec![r]
}

/// The camera of a job with the given `camera` block, on a sensor of `side`² pixels.
fn camera_of(camera: Value, side: u32) -> crate::physics::noise::NoiseModel {
    let p = prepare(&json!({
        "version": 1, "name": "camera", "seed": 8,
        "specimen": { "voxel_size_um": 1.0, "size_um": [10, 10, 10],
                      "objects": [{ "type": "sphere", "center_um": [0, 0, 0], "radius_um": 3,
                                    "dye": "EGFP", "concentration_uM": 1.0 }] },
        "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [side, side] },
        "sheet": { "profile": "uniform", "thickness_um": 4.0 },
        "channels": [{ "name": "g", "excitation_nm": 488, "photons": 1e9 }],
        "camera": camera,
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    }));
    p.scene
        .noise
        .clone()
        .unwrap_or_else(|| panic!("the camera check's job has no camera model"))
}

/// Check C8: the camera models against their own inputs (docs/physics.md §8.3): each
/// sCMOS pixel's photon transfer curve gives back its map's gain and read noise (z² of
/// the fits averaging 1 within 5 of its standard errors √(2/n)), an EMCCD's excess noise
/// factor is √(2 − 1/G) within 4 standard errors, and counts clip at the full well and at
/// the ADC's range exactly.
pub fn check_camera(e: Effort) -> Vec<CheckResult> {
    use crate::physics::photon_transfer::{excess_noise, fit_pixels};
    let side = if e.spp <= 4 { 8 } else { 16 };
    let frames = if e.spp <= 4 { 200 } else { 400 };
    let scmos = camera_of(
        json!({ "model": "scmos", "noise": { "gain_adu_per_e": 0.5, "read_noise_e": 3.0,
                "maps": { "gain_spread": 0.2, "read_noise_spread_e": 1.5, "offset_spread_adu": 3.0 } } }),
        side,
    );
    let n = (side * side) as usize;
    let fits = fit_pixels(&scmos, n, &[0.0, 50.0, 200.0, 800.0, 3200.0], frames);
    let (mut zg2, mut zc2) = (0.0, 0.0);
    if let Some(maps) = scmos.sensor.maps() {
        for (i, f) in fits.iter().enumerate() {
            let (g, r) = (maps.gain_adu_per_e[i] as f64, maps.read_noise_e[i] as f64);
            let c = g * g * r * r + 1.0 / 12.0;
            zg2 += ((f.gain - g) / f.gain_se).powi(2);
            zc2 += ((f.intercept - c) / f.intercept_se).powi(2);
        }
    }
    let tol = 5.0 * (2.0 / n as f64).sqrt();
    let note = format!("{n} pixels, {frames} frames at 5 levels");
    let mut rows = vec![
        row(
            "8 camera: sCMOS PTC gain z², pixel mean",
            1.0,
            zg2 / n as f64,
            tol,
            note.clone(),
        ),
        row(
            "8 camera: sCMOS PTC intercept z², pixel mean",
            1.0,
            zc2 / n as f64,
            tol,
            note,
        ),
    ];
    let em_gain: f64 = 1000.0;
    let emccd = camera_of(
        json!({ "model": "emccd", "noise": { "gain_adu_per_e": 0.02, "read_noise_e": 40.0,
                "offset_adu": 500, "em_gain": em_gain } }),
        side,
    );
    let expected = (2.0 - 1.0 / em_gain).sqrt();
    let (f, se) = excess_noise(&emccd, n, 20.0, frames).unwrap_or((f64::NAN, f64::NAN));
    rows.push(row(
        "8 camera: EMCCD excess noise factor",
        expected,
        f,
        4.0 * se / expected,
        format!(
            "G {em_gain}, 20 e⁻ per pixel, {} pixel frames",
            n as u64 * frames
        ),
    ));
    // a well of 1500 e⁻ read at 2 ADU/e⁻ on 16 bits saturates at 3100 ADU; at 4 ADU/e⁻ on
    // 12 bits the ADC's 4095 comes first
    let clip = |gain: f64, bits: u32| {
        camera_of(
            json!({ "model": "ccd", "noise": { "gain_adu_per_e": gain, "read_noise_e": 0.0,
                    "offset_adu": 100, "bit_depth": bits, "full_well_e": 1500 } }),
            side,
        )
        .count(1e6, 0, 0, 0)
    };
    let (well, adc) = (clip(2.0, 16), clip(4.0, 12));
    let mut r = row(
        "8 camera: full well and ADC clip, exact",
        2.0,
        (well == 3100.0) as u8 as f64 + (adc == 4095.0) as u8 as f64,
        0.0,
        format!("{well} ADU past a 1500 e⁻ well (expected 3100), {adc} at 12 bits (4095)"),
    );
    r.pass = well == 3100.0 && adc == 4095.0;
    rows.push(r);
    rows
}

/// Check C9's scene: the flat test dye (lifetime 4 ns given in the job) in a 2 µm layer
/// filling a 20 × 20 µm block's x and y, inside a 4 µm slab sheet whose edges fall on voxel
/// faces; 0.01 µM keeps it optically thin (σ N L ≈ 2 × 10⁻⁶), so every molecule sees the
/// slab's fluence F = N_ph / (H T) to within that.
fn photophysics_job(photons: f64, sections: usize, bleaching_yield: Option<f64>) -> Value {
    let mut dye = json!({ "lifetime_ns": C9_LIFETIME_NS });
    if let Some(y) = bleaching_yield {
        dye["bleaching_quantum_yield"] = json!(y);
    }
    json!({
        "version": 1, "name": "photophysics-layer",
        "specimen": { "voxel_size_um": 1.0, "size_um": [20, 20, 8],
                      "objects": [{ "type": "layer", "z_um": 0.0, "thickness_um": 2.0,
                                    "dye": "flat-test", "concentration_uM": 0.01 }] },
        "dyes": [flat_dye()],
        "sheet": { "thickness_um": 4.0 },
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 480, "photons": photons }],
        "exposure_s": C9_EXPOSURE_S,
        "acquisition": { "bleaching": bleaching_yield.is_some(), "dyes": { "flat-test": dye } },
        "stack": { "z_um": vec![0.0; sections] },
        "sampling": { "samples_per_pixel": 1 }
    })
}

const C9_LIFETIME_NS: f64 = 4.0;
const C9_EXPOSURE_S: f64 = 0.05;

/// Check C9 (docs/physics.md §15): a layer's emission against the closed forms of
/// saturation (68) across powers and of repeated bleaching exposures (69)–(71).
pub fn check_photophysics(_: Effort) -> Vec<CheckResult> {
    // the attenuation neglected (≤ 2 × 10⁻⁶) and the f32 concentrations (≤ 10⁻⁶), with margin
    const TOL: f64 = 1e-5;
    let (area, n_v) = (
        20.0 * 4.0,
        crate::physics::units::number_density(0.01f32 as f64) * 20.0 * 20.0 * 2.0,
    );
    let p = prepare(&photophysics_job(1.0, 1, None));
    let dye = &p.scene.dyes[0];
    let (sigma, phi) = (dye.sigma(480.0), dye.phi);
    let f_sat = C9_EXPOSURE_S / (sigma * C9_LIFETIME_NS * 1e-9);
    let mut rows = Vec::new();
    for ratio in [1e-3, 1.0, 10.0] {
        let f = ratio * f_sat;
        let p = prepare(&photophysics_job(f * area, 1, None));
        let measured = render(&p, 0).channels[0].emitted_photons;
        rows.push(row(
            &format!("9 saturation: emitted at F = {ratio} F_sat"),
            phi * n_v * sigma * f / (1.0 + ratio),
            measured,
            TOL,
            String::new(),
        ));
    }
    // four exposures at one z bleaching e^{−x} each, x = φ_b σ s F = 0.3
    let ratio = 0.5;
    let f = ratio * f_sat;
    let s = 1.0 / (1.0 + ratio);
    let yield_ = 0.3 / (sigma * s * f);
    let mut p = prepare(&photophysics_job(f * area, 4, Some(yield_)));
    let mut last = None;
    let done =
        crate::render::render_sections(&mut p.scene, &[0, 1, 2, 3], &Control::default(), |r| {
            last = Some(r);
            Ok(())
        });
    let (emitted, active) = match (done, last) {
        (Ok(()), Some(r)) => (
            r.channels[0].emitted_photons,
            r.active.first().and_then(|a| a.plane).unwrap_or(f64::NAN),
        ),
        _ => (f64::NAN, f64::NAN),
    };
    let x = yield_ * sigma * s * f;
    rows.push(row(
        "9 bleaching: emitted in exposure 4 of 4 at one z",
        phi * n_v * (-(-x).exp_m1()) * (-3.0 * x).exp() / yield_,
        emitted,
        TOL,
        format!("x = φ_b σ s F = {x:.3} per exposure, at F = {ratio} F_sat"),
    ));
    rows.push(row(
        "9 bleaching: active fraction after 4 exposures",
        (-4.0 * x).exp(),
        active,
        TOL,
        String::new(),
    ));
    rows
}

/// Runs every check.
pub fn run_all(quick: bool) -> Report {
    let e = Effort::new(quick);
    let mut checks = Vec::new();
    type Check = fn(Effort) -> Vec<CheckResult>;
    let all: [(&str, Check); 16] = [
        ("brightness", check_brightness),
        ("spectrum", check_spectrum),
        ("defocus", check_defocus),
        ("sheet profile", check_sheet_profile),
        ("energy", check_energy),
        ("convergence", check_convergence),
        ("determinism", check_determinism),
        ("camera", check_camera),
        ("photophysics", check_photophysics),
        ("diffraction", super::checks_diffraction::check_diffraction),
        ("transport", super::checks_transport::check_transport),
        ("sheets", super::checks_sheets::check_sheets),
        ("scattering", super::checks_scattering::check_scattering),
        (
            "index mismatch",
            super::checks_index_mismatch::check_index_mismatch,
        ),
        ("boundaries", super::checks_boundaries::check_boundaries),
        ("index steps", super::checks_steps::check_steps),
    ];
    for (name, f) in all {
        let _s = tracing::info_span!("check", name).entered();
        checks.extend(f(e));
    }
    Report { checks }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_finder_locates_an_off_grid_band_and_ignores_a_noisy_flat_top() {
        let band = |centre: f64, width: f64| -> Vec<f64> {
            (0..N_BINS)
                .map(|b| (-0.5 * ((bin_wavelength(b) - centre) / width).powi(2)).exp())
                .collect()
        };
        // a symmetric band between bins: the parabola's vertex is the band's centre
        let s = band(600.3, 15.0);
        assert!((peak_nm(&s) - 600.3).abs() < 0.02, "{}", peak_nm(&s));
        // a broad band with ±0.5 % ripple on its top (argmax several bins off the centre):
        // the window stays on the band, and the ripple moves the vertex by a fraction of a nm
        let mut s = band(610.0, 30.0);
        for (b, v) in s.iter_mut().enumerate() {
            *v *= 1.0 + 0.005 * ((b * 7919 % 13) as f64 / 6.0 - 1.0);
        }
        assert!((peak_nm(&s) - 610.0).abs() < 0.5, "{}", peak_nm(&s));
    }
}
