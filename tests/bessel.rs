//! The scanned Bessel–Gauss sheet (docs/physics.md §20): its table against a brute-force
//! evaluation of eqs. (94)–(97) written here, separately from src/physics/bessel_sheet.rs;
//! a render's emission against the table, photons conserved against the Gaussian sheet,
//! and bad annuli refused at their JSON path.

use crate::common::{minimal_job, render_fresh, set, sole_issue};
use lsfm::commands::{checks, checks_diffraction, checks_sheets};
use lsfm::physics::bessel_sheet::{BesselPupil, BesselSheet, BESSEL_SUPPORT_LOSS};
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::f64::consts::PI;

const N: f64 = 1.33;
const LAMBDA_NM: f64 = 488.0;

fn pupil() -> BesselPupil {
    BesselPupil {
        na_outer: 0.35,
        na_inner: 0.30,
        n: N,
        lambda_ex_nm: LAMBDA_NM,
        focus_x_um: 0.0,
    }
}

/// The test's own pupil: the ring of eq. (94a) in θ, and Simpson's rule over it.
struct Brute {
    k: f64,
    t: Vec<f64>,
    w: Vec<f64>,
}

impl Brute {
    fn new(intervals: usize) -> Self {
        let (s1, s2) = (0.30 / N, 0.35 / N);
        let (c, h) = ((s1 + s2) / 2.0, (s2 - s1) / 2.0);
        let (a, b) = ((c - 2.0 * h).asin(), (c + 2.0 * h).asin());
        let d = (b - a) / intervals as f64;
        let t: Vec<f64> = (0..=intervals).map(|i| a + i as f64 * d).collect();
        let w = (0..=intervals)
            .map(|i| {
                let m = if i == 0 || i == intervals {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let s = t[i].sin();
                let amp = (-((s - c) / h).powi(2)).exp();
                m * d / 3.0 * amp
            })
            .collect();
        Brute {
            k: 2.0 * PI * N / (LAMBDA_NM * 1e-3),
            t,
            w,
        }
    }

    /// |U(ρ, ξ)|² by eq. (94).
    fn intensity(&self, rho: f64, xi: f64) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for (&t, &w) in self.t.iter().zip(&self.w) {
            let (s, c) = t.sin_cos();
            let a = w * c.sqrt() * s * libm::j0(self.k * rho * s);
            let (ps, pc) = (self.k * xi * c).sin_cos();
            re += a * pc;
            im += a * ps;
        }
        re * re + im * im
    }

    /// q(ξ, ζ) by eq. (95): the trapezoid rule along y, |y| ≤ 40 µm, step 0.04 µm.
    fn sheet(&self, xi: f64, zeta: f64) -> f64 {
        let dy = 0.04;
        let n = (40.0 / dy) as usize;
        let mut sum = 0.5 * self.intensity(zeta.abs(), xi);
        for i in 1..=n {
            let y = i as f64 * dy;
            sum += self.intensity((y * y + zeta * zeta).sqrt(), xi);
        }
        2.0 * sum * dy
    }

    /// Eq. (96): (2π/k²) ∫ a² sin θ dθ.
    fn power(&self) -> f64 {
        let (s1, s2) = (0.30 / N, 0.35 / N);
        let (c, h) = ((s1 + s2) / 2.0, (s2 - s1) / 2.0);
        let sum: f64 = self
            .t
            .iter()
            .zip(&self.w)
            .map(|(&t, &w)| {
                // w holds one factor a already
                let a = (-((t.sin() - c) / h).powi(2)).exp();
                w * a * t.sin()
            })
            .sum();
        2.0 * PI * sum / (self.k * self.k)
    }
}

#[test]
fn the_table_matches_a_brute_force_evaluation_of_the_pupil_integrals() {
    let p = pupil();
    let t = BesselSheet::build(p, -40.0, 40.0);
    let b = Brute::new(1200);
    // eq. (96): the same power by two quadratures; every plane of the table carries it
    // within its quadrature error
    let power = b.power();
    assert!(
        (p.plane_power() / power - 1.0).abs() < 1e-6,
        "{} {power}",
        p.plane_power()
    );
    assert!(t.power_error < 2e-3, "power error {}", t.power_error);
    assert!(
        t.support_loss <= BESSEL_SUPPORT_LOSS + 1e-12,
        "{}",
        t.support_loss
    );
    // the on-axis intensity, eq. (94) at ρ = 0
    let peak = b.intensity(0.0, 0.0);
    for xi in [0.0, 5.0, 17.0, 30.0, 60.0] {
        let (ours, theirs) = (p.on_axis(xi), b.intensity(0.0, xi));
        assert!(
            (ours - theirs).abs() < 1e-5 * peak,
            "ξ {xi}: {ours} {theirs}"
        );
    }
    // the propagation length, eq. (97): the test's own bisection on the on-axis intensity
    let (mut lo, mut hi) = (0.0, 200.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if b.intensity(0.0, mid) > 0.5 * peak {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let length = 2.0 * lo;
    assert!(
        (t.propagation_fwhm_um / length - 1.0).abs() < 2e-3,
        "{} {length}",
        t.propagation_fwhm_um
    );
    // the profile p = q / P at the focus and on two planes off it, within 1 % of the peak
    let top = b.sheet(0.0, 0.0) / power;
    for xi in [0.0, 15.0, 35.0] {
        for zeta in [0.0, 0.3, 0.8, 2.0, 5.0] {
            let (ours, theirs) = (t.density(xi, zeta), b.sheet(xi, zeta) / power);
            assert!(
                (ours - theirs).abs() < 1e-2 * top,
                "ξ {xi} ζ {zeta}: table {ours}, brute force {theirs}"
            );
        }
    }
    // the main lobe's FWHM at the focus, bisected on the brute-force profile
    let q0 = b.sheet(0.0, 0.0);
    let (mut lo, mut hi) = (0.0, 2.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if b.sheet(0.0, mid) > 0.5 * q0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!(
        (t.main_lobe_fwhm_um / (2.0 * lo) - 1.0).abs() < 1e-2,
        "{} {}",
        t.main_lobe_fwhm_um,
        2.0 * lo
    );
}

/// The block of check C12's Bessel rows: dilute EGFP 40 × 8 × 48 µm under the Bessel
/// sheet of [`pupil`] or a 2 µm Gaussian sheet of the same photons.
fn block(profile: &str) -> Value {
    let mut j = checks_sheets::bessel_block(profile == "bessel");
    set(&mut j, "/objective/pixels", json!([40, 8]));
    j
}

fn emitted(summary: &Value, k: usize) -> f64 {
    summary["sections"][k]["channels"][0]["emitted_photons"]
        .as_f64()
        .expect("emitted_photons")
}

#[test]
fn a_bessel_sheet_delivers_the_photons_a_gaussian_sheet_does() {
    let (sb, _) = render_fresh(&block("bessel"), "bessel-block");
    let (sg, _) = render_fresh(&block("gaussian"), "bessel-block-gaussian");
    // every plane carries N_ph (eq. (96)); the Bessel support leaves out at most 10⁻³, and
    // the block's dye absorbs 10⁻⁶ of the light over its length
    let (b, g) = (emitted(&sb, 0), emitted(&sg, 0));
    assert!(
        b / g < 1.0 + 2e-6 && b / g > 1.0 - BESSEL_SUPPORT_LOSS - 2e-6,
        "{b} {g}"
    );
    let sheet = &sb["sheet"];
    assert_eq!(sheet["profile"], "bessel");
    let fwhm = sheet["bessel"][0]["main_lobe_fwhm_um"]
        .as_f64()
        .expect("fwhm");
    assert!(fwhm > 0.3 && fwhm < 1.5, "{fwhm}");
    assert!(
        sheet["bessel"][0]["propagation_fwhm_um"]
            .as_f64()
            .expect("L")
            > 20.0
    );
}

#[test]
fn a_thin_film_scanned_through_the_sheet_traces_its_profile() {
    // a film one voxel (0.25 µm) thick at z = 0, the sections stepped through the sheet
    let zs: Vec<f64> = (0..9).map(|i| -4.0 + i as f64).collect();
    let mut j = block("bessel");
    set(&mut j, "/specimen/voxel_size_um", json!(0.25));
    set(&mut j, "/specimen/size_um", json!([40, 4, 24]));
    set(
        &mut j,
        "/specimen/objects",
        json!([{ "type": "box", "center_um": [0, 0, 0.125], "size_um": [40, 4, 0.25],
                 "dye": "EGFP", "concentration_uM": 0.01 }]),
    );
    set(&mut j, "/stack/z_um", json!(zs));
    set(&mut j, "/objective/pixels", json!([40, 4]));
    let (s, _) = render_fresh(&j, "bessel-film");
    // the table the render built: the same pupil, medium and x-range
    let t = BesselSheet::build(pupil(), -20.25, 20.25);
    // per section, Σ over the film's voxel columns of ∫ p over the film's z (eq. (18),
    // the profile at each voxel's centre x), against the rendered emission
    let expected = |z_s: f64| -> f64 {
        (0..160)
            .map(|i| {
                let x = -20.0 + (i as f64 + 0.5) * 0.25;
                t.integral(x, 0.0 - z_s, 0.25 - z_s)
            })
            .sum()
    };
    let (e0, r0) = (expected(0.0), emitted(&s, 4));
    for (k, &z) in zs.iter().enumerate() {
        let ratio = emitted(&s, k) / r0;
        let want = expected(z) / e0;
        assert!(
            (ratio - want).abs() < 1e-6,
            "z_s {z}: rendered {ratio}, table {want}"
        );
    }
    // the side lobes: the film 2 µm off the plane still emits, unlike under a Gaussian
    // sheet of the main lobe's width
    assert!(emitted(&s, 2) / r0 > 0.01, "{}", emitted(&s, 2) / r0);
}

/// Under a Bessel sheet the diffraction estimator draws each emitter's depth half from the
/// table's profile at the pixel's x (inverting F) and half uniformly over its support
/// (docs/physics.md §20): the film total of the scalar model equals the geometric model's
/// within 4.5 standard errors from 16 seeds each (15 degrees of freedom: a false alarm has
/// p ≈ 4 × 10⁻⁴), as under the Gaussian sheet (tests/diffraction.rs).
#[test]
fn diffraction_under_a_bessel_sheet_keeps_the_geometric_totals() {
    let totals = |psf: &str| -> Vec<f64> {
        (0..16)
            .map(|seed| {
                let mut j = checks_diffraction::cube_job(psf, seed, 64);
                set(
                    &mut j,
                    "/sheet",
                    json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.30 }),
                );
                let p = checks::prepare(&j);
                let r =
                    lsfm::render::render_section(&p.scene, 0, &lsfm::render::Control::default())
                        .expect("renders");
                r.channels[0].detected_photoelectrons
            })
            .collect()
    };
    let (g, g_se) = checks::mean_sem(&totals("geometric"));
    let (d, d_se) = checks::mean_sem(&totals("scalar"));
    let se = (g_se * g_se + d_se * d_se).sqrt();
    println!("scalar: {d} ± {d_se} vs geometric {g} ± {g_se}");
    assert!((d - g).abs() < 4.5 * se, "{d} ± {d_se} vs {g} ± {g_se}");
    // the comparison has power: the standard error is small against the total
    assert!(se < 0.01 * g, "{se} {g}");
}

#[test]
fn bad_annuli_are_refused_at_their_path() {
    let mut j = minimal_job();
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 0.3, "na_inner": 0.3 }),
    );
    sole_issue(&j, "sheet.na_inner", &["[0, 0.3)", "0.3"]);
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 1.4, "na_inner": 0.3 }),
    );
    sole_issue(&j, "sheet.na_outer", &["(0, 1.33)", "1.4"]);
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 0.4 }),
    );
    sole_issue(&j, "sheet.na_inner", &["required"]);
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 0.4, "na_inner": 0.3, "thickness_um": 2 }),
    );
    sole_issue(&j, "sheet.thickness_um", &["bessel"]);
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "gaussian", "thickness_um": 2, "na_outer": 0.4 }),
    );
    sole_issue(&j, "sheet.na_outer", &["bessel"]);
    set(&mut j, "/sheet", json!({ "profile": "gaussian" }));
    sole_issue(&j, "sheet.thickness_um", &["required"]);
    // a scattering medium traces the Bessel sheet's photons (docs/physics.md, eq. (105))
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 0.4, "na_inner": 0.3 }),
    );
    set(
        &mut j,
        "/specimen/medium",
        json!({ "scattering_per_um": 0.01 }),
    );
    assert!(lsfm::spec::load(&j.to_string(), &Limits::default()).is_ok());
}
