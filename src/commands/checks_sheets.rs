//! Check C12 of docs/physics.md §12: two-sided and pivoted sheets (§17, §18). Each side
//! of a two-sided sheet is the one-sided render from its face, both at once are their sum,
//! and a pivoted sheet's emission in an absorbing block is the sweep integral of eq. (83)
//! evaluated independently of the renderer's transmittance map. A Bessel sheet (§20)
//! carries the power eq. (96) gives through every plane, its on-axis intensity halves at
//! the propagation length it reports by an independent quadrature of eq. (97), and it
//! delivers a Gaussian sheet's photons to a block that holds both.

use super::checks::{prepare, render, row, CheckResult, Effort};
use crate::physics::bessel_sheet::{BesselPupil, BESSEL_SUPPORT_LOSS};
use crate::physics::sheet::SheetProfile;
use serde_json::{json, Value};

/// The annulus of the Bessel rows: NA 0.30–0.35 in water at 488 nm.
pub const BESSEL_NA: (f64, f64) = (0.35, 0.30);

/// A block of dilute EGFP 40 × 8 × 48 µm under a Bessel sheet focused at its centre, or a
/// 2 µm Gaussian sheet of the same photons: thick enough in z for either's support (also
/// tests/bessel.rs's scene).
pub fn bessel_block(bessel: bool) -> Value {
    let sheet = if bessel {
        json!({ "profile": "bessel", "na_outer": BESSEL_NA.0, "na_inner": BESSEL_NA.1 })
    } else {
        json!({ "profile": "gaussian", "thickness_um": 2.0 })
    };
    json!({
        "version": 1,
        "specimen": {
            "voxel_size_um": 0.5, "size_um": [40, 8, 48],
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [40, 8, 48],
                          "dye": "EGFP", "concentration_uM": 0.01 }]
        },
        "sheet": sheet,
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [4, 4] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    })
}

/// |∫ a(s) √c e^{ikξc} dc / c|² over c = cos θ (eq. (94) at ρ = 0 with sin θ dθ = −dc):
/// Simpson's rule on 4000 panels in c, a different variable and rule from the renderer's
/// Gauss–Legendre in θ.
fn on_axis_in_cos(p: &BesselPupil, xi: f64) -> f64 {
    let (s1, s2) = (p.na_inner / p.n, p.na_outer / p.n);
    let (centre, half) = ((s1 + s2) / 2.0, (s2 - s1) / 2.0);
    let s_lo = (centre - 2.0 * half).max(0.0);
    let s_hi = (centre + 2.0 * half).min(0.999);
    let (c_hi, c_lo) = ((1.0 - s_lo * s_lo).sqrt(), (1.0 - s_hi * s_hi).sqrt());
    let k = p.k();
    let n = 4000;
    let h = (c_hi - c_lo) / n as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for i in 0..=n {
        let c = c_lo + i as f64 * h;
        let s = (1.0 - c * c).max(0.0).sqrt();
        let a = (-((s - centre) / half).powi(2)).exp();
        let m = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        // √cos θ sin θ dθ = √c dc (the sin θ of eq. (94) and dθ's 1/sin θ cancel)
        let f = m * h / 3.0 * a * c.sqrt();
        let (ps, pc) = (k * xi * c).sin_cos();
        re += f * pc;
        im += f * ps;
    }
    re * re + im * im
}

/// An absorbing block 40 × 20 × 4 µm with EGFP beads, lit from `from`.
fn sides_job(from: &str, spp: u32) -> Value {
    json!({
        "version": 1, "seed": 12,
        "specimen": {
            "voxel_size_um": 0.5, "size_um": [40, 20, 4],
            "medium": { "absorption_per_um": 0.05 },
            "objects": [{ "type": "beads", "count": 300, "radius_um": 0.6, "dye": "EGFP",
                          "concentration_uM": 50.0, "region_um": [[-19, -9, -1], [19, 9, 1]] }]
        },
        "sheet": { "thickness_um": 3.0, "from": from },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 5.0, "pixels": [80, 40] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": spp }
    })
}

/// A block of L × 2Y (x, y) µm, 4 µm thick, of voxels of `VOXEL` µm, a uniform medium
/// absorbing μ_m and a weak uniform dye, under a uniform sheet 2 µm thick that pivots over
/// ±θ_p.
const BLOCK_L: f64 = 40.0;
const BLOCK_Y: f64 = 20.0;
const MU_MEDIUM: f64 = 0.05;
const PIVOT_DEG: f64 = 20.0;
const VOXEL: f64 = 0.25;

fn pivot_job(pivot: bool) -> Value {
    let mut j = json!({
        "version": 1,
        "specimen": {
            "voxel_size_um": VOXEL, "size_um": [BLOCK_L, 2.0 * BLOCK_Y, 4],
            "medium": { "absorption_per_um": MU_MEDIUM },
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [BLOCK_L, 2.0 * BLOCK_Y, 4],
                          "dye": "EGFP", "concentration_uM": 1.0 }]
        },
        "sheet": { "thickness_um": 2.0 },
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [4, 4] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    });
    if pivot {
        j["sheet"]["pivot_deg"] = json!(PIVOT_DEG);
    }
    j
}

/// ∫∫ T(x, y) dx dy over the block, T the sweep mean of exp(−μ s) with s the tilted path
/// from where the ray at angle θ entered the block (the face x = 0, or a side y = ±Y where
/// it reaches it first): eq. (83) by the midpoint rule on a 400 × 400 grid in (x, y) and
/// Simpson's rule on 400 panels in θ, far finer than the renderer's voxels and
/// directions. With `theta_p` = 0, the straight sheet.
fn sweep_integral(mu: f64, theta_p: f64) -> f64 {
    let (nx, ny, nt) = (400usize, 400usize, 400usize);
    let (hx, hy) = (BLOCK_L / nx as f64, 2.0 * BLOCK_Y / ny as f64);
    let mean_at = |x: f64, y: f64| -> f64 {
        if theta_p == 0.0 {
            return (-mu * x).exp();
        }
        let h = 2.0 * theta_p / nt as f64;
        let f = |th: f64| {
            let (s, c) = th.sin_cos();
            // back along −(cos θ, sin θ): the face x = 0 after x / cos θ, a side after
            // (Y ∓ y) / |sin θ|
            let to_face = x / c;
            let to_side = if s > 0.0 {
                (y + BLOCK_Y) / s
            } else if s < 0.0 {
                (BLOCK_Y - y) / -s
            } else {
                f64::INFINITY
            };
            (-mu * to_face.min(to_side)).exp()
        };
        let mut acc = f(-theta_p) + f(theta_p);
        for k in 1..nt {
            acc += f(-theta_p + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        acc * h / 3.0 / (2.0 * theta_p)
    };
    let mut total = 0.0;
    for i in 0..nx {
        let x = (i as f64 + 0.5) * hx;
        for j in 0..ny {
            let y = -BLOCK_Y + (j as f64 + 0.5) * hy;
            total += mean_at(x, y);
        }
    }
    total * hx * hy
}

pub fn check_sheets(e: Effort) -> Vec<CheckResult> {
    let mut rows = Vec::new();
    let spp = if e.seeds >= 16 { 8 } else { 2 };
    let (l, r, b) = (
        render(&prepare(&sides_job("-x", spp)), 0),
        render(&prepare(&sides_job("+x", spp)), 0),
        render(&prepare(&sides_job("both", spp)), 0),
    );
    let (cl, cr, cb) = (&l.channels[0], &r.channels[0], &b.channels[0]);
    // each side's image beside the fused one: the one-sided render's, value for value
    let mut worst: f64 = 0.0;
    for (side, one) in cb.sides.iter().zip([cl, cr]) {
        for (a, o) in side.expected_e.iter().zip(&one.expected_e) {
            worst = worst.max((*a as f64 - *o as f64).abs());
        }
    }
    let peak = cl
        .expected_e
        .iter()
        .chain(&cr.expected_e)
        .fold(0.0f32, |m, v| m.max(*v));
    rows.push(row(
        "12 two-sided: each side = one-sided (max dev./peak)",
        0.0,
        worst / peak.max(f32::MIN_POSITIVE) as f64,
        0.0,
        "same field, same sample keys: identical values".into(),
    ));
    let sum = cl.detected_photoelectrons + cr.detected_photoelectrons;
    rows.push(row(
        "12 two-sided at once: film total = sum of sides",
        sum,
        cb.detected_photoelectrons,
        1e-9,
        "a linear dye: the image is the sum; tolerance: float rounding".into(),
    ));
    // the pivoted sheet's emitted photons against eq. (83) integrated independently: the
    // emission is σ N φ (N_ph / H) ∫∫ T dx dy for a uniform dye under a uniform slab
    // inside the block, so its ratio to the straight sheet's is the integrals' ratio
    let (straight, swept) = (
        render(&prepare(&pivot_job(false)), 0),
        render(&prepare(&pivot_job(true)), 0),
    );
    let p = prepare(&pivot_job(false));
    let mu = MU_MEDIUM + p.scene.dyes[0].sigma(488.0) * crate::physics::units::number_density(1.0);
    let want = sweep_integral(mu, PIVOT_DEG.to_radians()) / sweep_integral(mu, 0.0);
    let got = swept.channels[0].emitted_photons / straight.channels[0].emitted_photons;
    // the renderer keeps each voxel's attenuation inside it along x with μ, where slanted
    // light decays faster (μ/cos θ) and light that came in through a side more slowly
    // (docs/physics.md §18): an error first order in the voxel, measured 1.05e-3 at
    // v = 0.5 µm and 5.3e-4 at this check's 0.25 µm; the midpoint rule over K directions
    // adds ~1e-5
    rows.push(row(
        "12 pivot ±20°: emitted / straight vs eq. (83)",
        want,
        got,
        1e-3,
        format!(
            "uniform block μ {mu:.4} /µm, {BLOCK_L} × {} µm, voxel {VOXEL} µm; the sweep changes the emission by {:+.2} %",
            2.0 * BLOCK_Y,
            (want - 1.0) * 100.0
        ),
    ));
    rows.extend(bessel_rows());
    rows
}

/// The Bessel sheet's rows (docs/physics.md §20).
fn bessel_rows() -> Vec<CheckResult> {
    let mut rows = Vec::new();
    let bp = prepare(&bessel_block(true));
    let Some(SheetProfile::Bessel(t)) = bp.scene.channels.first().map(|c| &c.sheet.profile) else {
        // a failing row, not a silent skip
        rows.push(row(
            "12 Bessel: the job's sheet is tabulated",
            1.0,
            0.0,
            0.0,
            "the scene's sheet is not a Bessel table".into(),
        ));
        return rows;
    };
    rows.push(row(
        "12 Bessel: each plane's power / eq. (96)",
        1.0,
        1.0 + t.power_error,
        2e-3,
        "the table's largest quadrature error over its planes (ρ grid λ/(24 n s₂))".into(),
    ));
    let (p, l) = (t.pupil, t.propagation_fwhm_um);
    let ratio = on_axis_in_cos(&p, l / 2.0) / on_axis_in_cos(&p, 0.0);
    rows.push(row(
        "12 Bessel: on-axis intensity at L/2 / at focus",
        0.5,
        ratio,
        1e-3,
        format!(
            "L = {l:.2} µm from the table; eq. (97) by Simpson in cos θ, independently; \
             NA {}–{}",
            BESSEL_NA.1, BESSEL_NA.0
        ),
    ));
    let (b, g) = (render(&bp, 0), render(&prepare(&bessel_block(false)), 0));
    rows.push(row(
        "12 Bessel: block emission / Gaussian sheet's",
        1.0,
        b.channels[0].emitted_photons / g.channels[0].emitted_photons,
        BESSEL_SUPPORT_LOSS,
        format!(
            "every plane carries N_ph (eq. (96)); the support ±{:.1} µm leaves out at most {:.1e}",
            t.half_support, t.support_loss
        ),
    ));
    rows
}
