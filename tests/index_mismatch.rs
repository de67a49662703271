//! The Gibson–Lanni aberration of `objective.design` (docs/physics.md §21) against what it
//! must be: an independent evaluation of the Gibson–Lanni integral (its own optical path
//! difference written from the paper's form, its own quadrature and Bessel functions), the
//! index-matched PSF of §16 in the matched limit, the collection efficiency in every plane
//! and the geometric model's totals for a rendered image, the axial focal shift's
//! small-aperture ratio n_s/n_i, and bad input refused at its JSON path.

use crate::common::{minimal_job, set, sole_issue};
use crate::diffraction::bessel_integral;
use lsfm::commands::{checks, checks_diffraction};
use lsfm::physics::index_mismatch::IndexMismatch;
use lsfm::physics::psf::{PsfModel, PsfTable};
use lsfm::physics::psf_depth::{brightest_focus, marginal_ratio, DepthPsf};
use serde_json::json;
use std::f64::consts::PI;

/// The conditions of one evaluation, in Gibson & Lanni's (1991) notation: design
/// (starred) and experiment, the emitter at depth `d` below the coverslip, the stage at
/// the nominal focus `d_f` (the working distance in use t_i = t_i* − d_f).
struct Conditions {
    na: f64,
    ns: f64,
    ni: f64,
    ni_design: f64,
    ti_design: f64,
    ng: f64,
    tg: f64,
    ng_design: f64,
    tg_design: f64,
}

impl Conditions {
    fn mismatch(&self) -> IndexMismatch {
        IndexMismatch {
            na: self.na,
            n_specimen: self.ns,
            n_immersion: self.ni,
            n_immersion_design: self.ni_design,
            working_distance_um: self.ti_design,
            n_coverslip: self.ng,
            t_coverslip_um: self.tg,
            n_coverslip_design: self.ng_design,
            t_coverslip_design_um: self.tg_design,
        }
    }

    /// The scalar intensity k⁻² h at lateral distance ρ (µm) for vacuum wavelength λ
    /// (µm): ∫₀^α √cos θ J₀(k ρ sin θ) e^{i k₀ OPD(θ)} sin θ dθ squared over 4π, the OPD
    /// n_s d cos θ_s + n_g t_g cos θ_g + n_i t_i cos θ_i − n_g* t_g* cos θ_g* −
    /// n_i* t_i* cos θ_i* with n sin θ_n = n_i sin θ (Simpson's rule on 600 intervals).
    fn intensity(&self, rho: f64, d: f64, d_f: f64, lambda: f64) -> f64 {
        let k0 = 2.0 * PI / lambda;
        let k = k0 * self.ni;
        let ti = self.ti_design - d_f;
        let alpha = (self.na / self.ni).asin();
        let n = 600;
        let h = alpha / n as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for i in 0..=n {
            let t = i as f64 * h;
            let w = h / 3.0
                * if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
            let (s, c) = t.sin_cos();
            let path = |m: f64, len: f64| {
                let sm = self.ni * s / m;
                m * len * (1.0 - sm * sm).sqrt()
            };
            let opd = path(self.ns, d) + path(self.ng, self.tg) + path(self.ni, ti)
                - path(self.ng_design, self.tg_design)
                - path(self.ni_design, self.ti_design);
            let amp = c.sqrt() * s * bessel_integral(0, k * rho * s) * w;
            re += amp * (k0 * opd).cos();
            im += amp * (k0 * opd).sin();
        }
        (re * re + im * im) / (4.0 * PI)
    }
}

/// A water-dipping objective (NA 0.8) looking through a coverslip 2 µm thicker than its
/// design into glycerol (n_s 1.45).
fn dipping_into_glycerol() -> Conditions {
    Conditions {
        na: 0.8,
        ns: 1.45,
        ni: 1.33,
        ni_design: 1.33,
        ti_design: 150.0,
        ng: 1.52,
        tg: 172.0,
        ng_design: 1.52,
        tg_design: 170.0,
    }
}

/// The job's tables (nodes in depth and wavenumber, interpolated) against the independent
/// integral, at depths and wavelengths on and between the nodes, in and out of the
/// shifted focus. Linear interpolation between nodes whose aberration phases differ by at
/// most 0.25 rad across the pupil (and between defocus planes by the same) errs by about
/// 0.25²/8 ≈ 0.8 % of the intensity: the tolerance is 1 % of the peak.
#[test]
fn tables_match_an_independent_gibson_lanni_integral() {
    let g = dipping_into_glycerol();
    let m = g.mismatch();
    let lambda = (0.515, 0.525);
    let k = |l: f64| 2.0 * PI * g.ni / l;
    let plan = DepthPsf::plan(
        PsfModel::Scalar,
        m,
        (20.0, 23.0),
        (k(lambda.1), k(lambda.0)),
        50.0,
    );
    println!(
        "nodes {} × {}, {} planes, {} radii, {:.2e} multiply-adds",
        plan.depth.n, plan.k.n, plan.planes, plan.radii, plan.work
    );
    assert!(
        plan.k.n > 1,
        "the coverslip's mismatch needs wavenumber nodes"
    );
    let t = DepthPsf::build(PsfModel::Scalar, m, plan, 0.0, 1.0);
    // the peak of the unaberrated PSF: the design itself, in focus
    let design = Conditions {
        ns: g.ni,
        tg: g.tg_design,
        ..dipping_into_glycerol()
    };
    let peak = design.intensity(0.0, 0.0, 0.0, 0.52);
    let (mut worst, mut apart): (f64, f64) = (0.0, 0.0);
    for &l in &[0.515, 0.5183, 0.52, 0.525] {
        for &d in &[20.0, 21.37, 23.0] {
            // at and around the shifted focus (found by the library; the values compared
            // are the independent integral's)
            let focus = brightest_focus(PsfModel::Scalar, &m, d, k(l));
            for &d_f in &[focus - 0.6, focus, focus + 0.45] {
                for &rho in &[0.0, 0.15, 0.4, 0.9] {
                    let want = g.intensity(rho, d, d_f, l);
                    let unaberrated = design.intensity(rho, d, d_f, l);
                    apart = apart.max((unaberrated - want).abs() / peak);
                    let kk = k(l);
                    let got = t.density(kk * rho, kk * (d - d_f), d, kk);
                    worst = worst.max((got - want).abs() / peak);
                    assert!(
                        (got - want).abs() < 1e-2 * peak,
                        "λ {l} d {d} d_f {d_f} ρ {rho}: {got} vs {want} (peak {peak})"
                    );
                }
            }
        }
    }
    println!("largest difference {worst:.2e} of the matched peak");
    // the test tells the aberration apart: the index-matched PSF at the same points is
    // off by far more than the tolerance (the focus alone moves by 0.3–0.6 µm here)
    println!("largest difference of the index-matched PSF {apart:.2e} of its peak");
    assert!(apart > 5e-2, "{apart}");
}

/// With the experiment equal to the design and the specimen index-matched, every table
/// is §16's table (the same planes and radii, only the quadrature's node count differs):
/// equal to 10⁻⁹ of the peak, for both models, in front of and behind the focus.
#[test]
fn the_matched_limit_is_the_index_matched_psf() {
    for model in [PsfModel::Scalar, PsfModel::Vectorial] {
        let mut g = dipping_into_glycerol();
        g.ns = g.ni;
        g.tg = g.tg_design;
        let m = g.mismatch();
        let sin_alpha = g.na / g.ni;
        let k = 2.0 * PI * g.ni / 0.52;
        let plan = DepthPsf::plan(model, m, (5.0, 15.0), (k, k), 30.0);
        assert_eq!((plan.depth.n, plan.k.n), (1, 1));
        let t = DepthPsf::build(model, m, plan, 0.0, 1.0);
        let matched = PsfTable::build(model, sin_alpha, 30.0);
        let peak = matched.density(0.0, 0.0);
        for &(a, b) in &[
            (0.0, 0.0),
            (1.7, 0.0),
            (3.3, -7.1),
            (3.3, 7.1),
            (12.0, -24.0),
        ] {
            let (x, y) = (t.density(a, b, 9.0, k), matched.density(a, b));
            assert!(
                (x - y).abs() < 1e-9 * peak,
                "{model:?} ({a}, {b}): {x} vs {y}"
            );
        }
    }
}

/// Eq. (76) holds for the aberrated tables too (the aberration is a phase: Parseval's
/// theorem gives each plane the collection efficiency): every plane of every table holds
/// (1 − cos α)/2 up to its truncated tail, below 1 %.
#[test]
fn aberrated_planes_hold_the_collection_efficiency() {
    let g = dipping_into_glycerol();
    let k = 2.0 * PI * g.ni / 0.52;
    for model in [PsfModel::Scalar, PsfModel::Vectorial] {
        let plan = DepthPsf::plan(model, g.mismatch(), (0.0, 20.0), (k, k), 20.0);
        let t = DepthPsf::build(model, g.mismatch(), plan, 0.0, 1.0);
        assert!(t.truncated < 0.01, "{model:?}: truncated {}", t.truncated);
    }
}

/// The axial focal shift (eq. (105)): an emitter at depth d is brightest on axis with the
/// nominal focus at d_f = d n_i / n_s for a small aperture (NA 0.2: the paraxial and
/// marginal ratios differ by 2 × 10⁻³, and the search resolves 1/40 of the depth of
/// field, 0.4 µm in 100 µm, 4 × 10⁻³ of the ratio's shift); at NA 0.8 the ratio lies
/// between the paraxial n_s/n_i and the marginal ray's tan θ_i / tan θ_s.
#[test]
fn the_focal_shift_has_its_small_aperture_ratio() {
    let mut g = dipping_into_glycerol();
    g.tg = g.tg_design;
    let k = 2.0 * PI * g.ni / 0.52;
    let paraxial = g.ns / g.ni;
    g.na = 0.2;
    let m = g.mismatch();
    let ratio = 100.0 / brightest_focus(PsfModel::Scalar, &m, 100.0, k);
    let marginal = marginal_ratio(&m);
    println!("NA 0.2: {ratio} (paraxial {paraxial}, marginal {marginal})");
    assert!((ratio - paraxial).abs() < 0.004, "{ratio} vs {paraxial}");
    g.na = 0.8;
    let m = g.mismatch();
    let ratio = 50.0 / brightest_focus(PsfModel::Vectorial, &m, 50.0, k);
    let marginal = marginal_ratio(&m);
    println!("NA 0.8: {ratio} (paraxial {paraxial}, marginal {marginal})");
    assert!(
        ratio > paraxial - 0.004 && ratio < marginal + 0.004,
        "{ratio} outside {paraxial}–{marginal}"
    );
}

/// A rendered cube under an aberrating design (glycerol below a water-dipping objective,
/// a coverslip 2 µm too thick) keeps the geometric model's film total: the aberration
/// moves light, it neither makes nor loses any. 12 seeds per model, 4.5 standard errors
/// of the difference (11 degrees of freedom: a false alarm has p ≈ 10⁻³).
#[test]
fn aberrated_totals_equal_the_geometric_totals() {
    let totals = |psf: &str| -> Vec<f64> {
        (0..12)
            .map(|seed| {
                let mut j = checks_diffraction::cube_job(psf, seed, 16);
                set(
                    &mut j,
                    "/specimen/medium",
                    json!({ "refractive_index": 1.45 }),
                );
                if psf != "geometric" {
                    set(
                        &mut j,
                        "/objective/design",
                        json!({ "coverslip": { "index": 1.52, "thickness_um": 170 } }),
                    );
                    set(
                        &mut j,
                        "/objective/coverslip",
                        json!({ "index": 1.52, "thickness_um": 172 }),
                    );
                }
                let p = checks::prepare(&j);
                assert_eq!(p.scene.psf_depth.is_some(), psf != "geometric");
                let r =
                    lsfm::render::render_section(&p.scene, 0, &lsfm::render::Control::default())
                        .unwrap();
                r.channels[0].detected_photoelectrons
            })
            .collect()
    };
    let (g, g_se) = checks::mean_sem(&totals("geometric"));
    let (d, d_se) = checks::mean_sem(&totals("scalar"));
    let se = (g_se * g_se + d_se * d_se).sqrt();
    println!("aberrated {d} ± {d_se} vs geometric {g} ± {g_se}");
    assert!((d - g).abs() < 4.5 * se, "{d} ± {d_se} vs {g} ± {g_se}");
}

/// Bad input: a design without a diffraction PSF, a coverslip without its thickness or
/// without a design, and an aperture the specimen cannot carry, each refused at its path
/// with the allowed range and the value.
#[test]
fn bad_design_input_is_refused_naming_the_path() {
    let mut j = minimal_job();
    set(&mut j, "/objective/design", json!({}));
    sole_issue(
        &j,
        "objective.design",
        &["scalar", "vectorial", "geometric"],
    );

    let mut j = minimal_job();
    set(&mut j, "/objective/psf", json!("scalar"));
    set(
        &mut j,
        "/objective/design",
        json!({ "coverslip": { "index": 1.52 } }),
    );
    sole_issue(
        &j,
        "objective.design.coverslip.thickness_um",
        &["required", "(0, 1e4]", "none"],
    );

    let mut j = minimal_job();
    set(
        &mut j,
        "/objective/coverslip",
        json!({ "index": 1.52, "thickness_um": 170 }),
    );
    sole_issue(&j, "objective.coverslip", &["objective.design"]);

    let mut j = minimal_job();
    set(&mut j, "/objective/psf", json!("vectorial"));
    set(&mut j, "/objective/immersion_index", json!(1.52));
    set(&mut j, "/objective/na", json!(1.4));
    set(&mut j, "/objective/design", json!({}));
    sole_issue(
        &j,
        "objective.na",
        &["< specimen.medium.refractive_index (1.33)", "got 1.4"],
    );
}

/// Check C14's rows pass (`lsfm validate` runs them).
#[test]
fn psf_command_exports_the_aberrated_psf_at_the_blocks_centre_depth() {
    // a water-dipping NA 0.8 objective into a cleared block (n 1.45), 40 µm deep: the
    // export is the PSF of an emitter at its centre depth, d = 20 µm, planes 0.25 µm apart
    // at nominal foci about d; its brightest plane lies where psf.json's brightest focus
    // says (eqs. (99), (102)), and no plane holds more than the collection efficiency
    let mut j = minimal_job();
    set(&mut j, "/specimen/size_um", json!([8, 6, 40]));
    set(
        &mut j,
        "/specimen/medium",
        json!({ "refractive_index": 1.45 }),
    );
    set(
        &mut j,
        "/objective",
        json!({ "na": 0.8, "immersion_index": 1.33, "magnification": 40,
                "pixel_pitch_um": 6.0, "pixels": [16, 16], "psf": "scalar", "design": {} }),
    );
    set(
        &mut j,
        "/stack",
        json!({ "start_um": 0.0, "step_um": 0.25, "count": 3 }),
    );
    let dir = crate::common::scratch("psf-export-design");
    std::fs::write(dir.join("job.json"), j.to_string()).unwrap();
    let o = crate::common::run_lsfm(&["psf", "job.json", "--out", "psf"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("psf/psf.json")).unwrap()).unwrap();
    let d = s["depth_um"].as_f64().unwrap();
    assert_eq!(d, 20.0);
    let c = &s["channels"][0];
    let focus = c["focus_depth_um"].as_f64().unwrap();
    let ratio = c["focal_shift_ratio"].as_f64().unwrap();
    assert!(
        ratio > 1.45 / 1.33 - 0.004 && ratio < 1.2,
        "d/d_f {ratio} against the paraxial {}",
        1.45 / 1.33
    );
    let t = crate::specimen_ometiff::read(&dir.join("psf/psf.ome.tif"));
    let n = t.dims.0 as usize;
    let planes: Vec<Vec<f32>> = t
        .planes
        .iter()
        .map(|p| match p {
            tiff::decoder::DecodingResult::F32(v) => v.clone(),
            _ => panic!("float planes"),
        })
        .collect();
    let centre = |p: &Vec<f32>| p[(n / 2) * n + n / 2];
    let brightest = (0..planes.len())
        .max_by(|&a, &b| centre(&planes[a]).total_cmp(&centre(&planes[b])))
        .unwrap();
    let half = planes.len() / 2;
    // plane j's nominal focus lies (j − half) · 0.25 µm above the emitter (toward +z, the
    // objective): its nominal focal depth is d − that
    let z_best = (brightest as f64 - half as f64) * 0.25;
    assert!(
        (d - z_best - focus).abs() <= 0.25,
        "brightest plane at nominal depth {} against psf.json's {focus}",
        d - z_best
    );
    let eta = (1.0 - (1.0 - (0.8f64 / 1.33).powi(2)).sqrt()) / 2.0;
    for (i, p) in planes.iter().enumerate() {
        let sum: f64 = p.iter().map(|&v| v as f64).sum();
        assert!(sum <= eta * 1.001, "plane {i}: {sum} of η = {eta}");
    }
    let best: f64 = planes[brightest].iter().map(|&v| v as f64).sum();
    // the brightest plane keeps all but the tables' rim (psf.json's truncated fraction,
    // below 1 %) and what falls past the window's edge
    let rim = s["truncated_fraction"].as_f64().unwrap();
    assert!(
        rim < 0.01 && best >= eta * (1.0 - rim - 0.01),
        "brightest plane {best} of η = {eta}"
    );
}

#[test]
fn check_c14_passes() {
    let rows = lsfm::commands::checks_index_mismatch::check_index_mismatch(
        lsfm::commands::checks::Effort::new(true),
    );
    assert_eq!(rows.len(), 4);
    for r in rows {
        println!(
            "{}: {} vs {} (tol {})",
            r.check, r.measured, r.expected, r.tolerance
        );
        assert!(r.pass, "{r:?}");
    }
}
