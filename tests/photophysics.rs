//! Saturation and photobleaching (docs/physics.md §15) against their closed forms: repeated
//! exposures of one layer, two stacks in opposite order over a thick layer, a layer across
//! powers around saturation; the camera sees the effective density; a resumed job replays
//! the exposures before it; the linear renderer is untouched; bad input is refused with its
//! path.
//!
//! Every scene is a uniform EGFP layer under a slab sheet whose edges fall on voxel faces,
//! optically thin (σ N L ≈ 2 × 10⁻⁶ along the sheet's 16 µm): each voxel of the layer sees
//! the slab's fluence F = N_ph / (H T) to within that, which bounds the tolerances below
//! (with the f32 rounding of the stored concentrations, ≤ 10⁻⁷ per exposure).

use crate::common;

use common::{exr_channel, render_fresh, run_lsfm, scratch, set, sole_issue};
use lsfm::physics::dye::find_builtin;
use lsfm::physics::units::number_density;
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::path::Path;

/// The layer's concentration, µM: optically thin.
const CONC_UM: f64 = 0.01;
/// Relative tolerance of the closed forms: the attenuation neglected (≤ 2 × 10⁻⁶) and the
/// f32 rounding of the concentrations (≤ 10⁻⁶ over the exposures), with margin.
const TOL: f64 = 1e-5;
const EXPOSURE_S: f64 = 0.1;
/// Sheet height and thickness, µm: the block's y extent and four voxel layers.
const H: f64 = 16.0;

/// A 16 × 16 × 8 µm block at 1 µm voxels (faces on integers) holding a layer of EGFP
/// `thickness` µm thick centred on z = 0, under a slab sheet `t_um` thick.
fn layer_job(thickness: f64, t_um: f64, photons: f64, z: &[f64]) -> Value {
    json!({
        "version": 1, "name": "photophysics",
        "specimen": { "voxel_size_um": 1.0, "size_um": [16, H, 8],
            "objects": [{ "type": "layer", "z_um": 0.0, "thickness_um": thickness,
                          "dye": "EGFP", "concentration_uM": CONC_UM }] },
        "sheet": { "thickness_um": t_um },
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": photons }],
        "exposure_s": EXPOSURE_S,
        "stack": { "z_um": z },
        "sampling": { "samples_per_pixel": 4 }
    })
}

fn bleaching(job: &mut Value, yield_: f64) {
    set(
        job,
        "/acquisition",
        json!({ "bleaching": true, "dyes": { "EGFP": { "bleaching_quantum_yield": yield_ } } }),
    );
}

fn emitted(summary: &Value) -> Vec<f64> {
    summary["sections"]
        .as_array()
        .expect("sections")
        .iter()
        .map(|s| {
            s["channels"][0]["emitted_photons"]
                .as_f64()
                .expect("a number")
        })
        .collect()
}

/// EGFP's σ at 488 nm (µm²), φ, and the ground-state fraction at fluence `f`
/// (docs/physics.md, eq. (68), τ_f = 2.6 ns from the table).
fn egfp(f: f64) -> (f64, f64, f64) {
    let d = find_builtin("EGFP").expect("built in");
    let sigma = d.sigma(488.0);
    let s = 1.0 / (1.0 + sigma * f * 2.6e-9 / EXPOSURE_S);
    (sigma, d.phi, s)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a / b - 1.0).abs() < tol
}

#[test]
fn repeated_exposures_of_one_layer_decay_as_the_closed_form() {
    // a 2 µm layer inside a 4 µm slab: every molecule sees F = N_ph / (H T)
    let (photons, yield_) = (1e14, 1e-5);
    let mut j = layer_job(2.0, 4.0, photons, &[0.0, 0.0, 0.0, 0.0, 0.0]);
    bleaching(&mut j, yield_);
    let (summary, _) = render_fresh(&j, "bleach-repeat");
    let f = photons / (H * 4.0);
    let (sigma, phi, s) = egfp(f);
    // eqs. (69)–(71): x = φ_b σ s F per exposure; exposure j emits φ N V (1 − e^{−x}) e^{−jx} / φ_b
    let x = yield_ * sigma * s * f;
    assert!(x > 0.2 && x < 0.5, "a decay the test resolves: x = {x}");
    let n_v = number_density(CONC_UM as f32 as f64) * 16.0 * H * 2.0;
    for (k, e) in emitted(&summary).iter().enumerate() {
        let expect = phi * n_v * (-(-x).exp_m1()) * (-(k as f64) * x).exp() / yield_;
        assert!(close(*e, expect, TOL), "exposure {k}: {e} vs {expect}");
        let a = &summary["sections"][k]["active_fraction"][0];
        assert_eq!(a["dye"], "EGFP");
        let left = (-(k as f64 + 1.0) * x).exp();
        for key in ["plane", "block"] {
            let v = a[key].as_f64().expect("a fraction");
            assert!(close(v, left, TOL), "exposure {k} {key}: {v} vs {left}");
        }
    }
    let pp = &summary["photophysics"];
    assert_eq!(pp["bleaching"], true);
    assert_eq!(pp["saturation"], true);
    assert_eq!(pp["dyes"][0]["bleaching_from"], "job");
    assert_eq!(pp["dyes"][0]["lifetime_ns"], 2.6);
}

#[test]
fn two_stacks_in_opposite_order_differ_as_the_dose_map_says() {
    // a layer filling the block's 8 µm; 3 µm slabs centred on voxel centres z = −1.5 … 1.5
    // each cover three voxel layers: section k's sheet covers the layers centred on
    // z_k − 1, z_k, z_k + 1
    let (photons, yield_) = (2e14, 1e-5);
    let z = [-1.5, -0.5, 0.5, 1.5];
    let f = photons / (H * 3.0);
    let (sigma, phi, s) = egfp(f);
    let x = yield_ * sigma * s * f;
    let per_layer =
        phi * number_density(CONC_UM as f32 as f64) * 16.0 * H * (-(-x).exp_m1()) / yield_;
    let covers = |k: usize, layer: f64| (layer - z[k]).abs() < 1.01;
    let mut finals = Vec::new();
    for (name, order) in [
        ("ascending", vec![0, 1, 2, 3]),
        ("descending", vec![3, 2, 1, 0]),
    ] {
        let mut j = layer_job(8.0, 3.0, photons, &z);
        bleaching(&mut j, yield_);
        set(&mut j, "/stack/order", json!(name));
        let (summary, _) = render_fresh(&j, &format!("bleach-{name}"));
        assert_eq!(summary["photophysics"]["order"], json!(order));
        let got = emitted(&summary);
        for (pos, &k) in order.iter().enumerate() {
            // each layer the sheet covers, dosed by the exposures before this one that
            // covered it (the dose map), emits per_layer · e^{−x m}
            let expect: f64 = [-1.0, 0.0, 1.0]
                .iter()
                .map(|dz| {
                    let layer = z[k] + dz;
                    let m = order[..pos].iter().filter(|&&q| covers(q, layer)).count();
                    per_layer * (-(m as f64) * x).exp()
                })
                .sum();
            assert!(
                close(got[k], expect, TOL),
                "{name}: section {k}: {} vs {expect}",
                got[k]
            );
        }
        // summary.json lists sections by index; the last acquired holds the final state
        let last = *order.last().unwrap_or(&0);
        finals.push(summary["sections"][last]["active_fraction"][0]["block"].as_f64());
        if name == "ascending" {
            // the first section acquired saw no earlier dose, the last the most
            assert!(got[0] > got[3], "{got:?}");
        } else {
            assert!(got[3] > got[0], "{got:?}");
        }
    }
    // first-order bleaching of an optically thin layer commutes: the same dye is left
    let (a, b) = (finals[0].expect("a"), finals[1].expect("b"));
    assert!(close(a, b, TOL), "{a} vs {b}");
}

#[test]
fn the_emission_saturates_as_the_closed_form_from_a_thousandth_to_ten_times_saturation() {
    let (sigma, phi, _) = egfp(0.0);
    // the fluence at which half the molecules are excited: F_sat = t / (σ τ_f)
    let f_sat = EXPOSURE_S / (sigma * 2.6e-9);
    let n_v = number_density(CONC_UM as f32 as f64) * 16.0 * H * 2.0;
    for ratio in [1e-3, 1e-2, 0.1, 1.0, 10.0] {
        let f = ratio * f_sat;
        let j = layer_job(2.0, 4.0, f * H * 4.0, &[0.0]);
        let (summary, _) = render_fresh(&j, &format!("saturation-{ratio}"));
        let e = emitted(&summary)[0];
        let expect = phi * n_v * sigma * f / (1.0 + f / f_sat);
        assert!(close(e, expect, TOL), "F = {ratio} F_sat: {e} vs {expect}");
        // against the linear response, the saturation factor 1 / (1 + F / F_sat)
        let linear = phi * n_v * sigma * f;
        assert!(close(e / linear, 1.0 / (1.0 + ratio), TOL), "{ratio}");
    }
}

/// The expected photoelectrons of section k's channel (the EXR channel named `GFP`).
fn image(dir: &Path, k: usize) -> Vec<f32> {
    exr_channel(dir, k, "GFP")
}

#[test]
fn the_camera_sees_the_effective_density_of_the_exposure() {
    // exposure k of a bleaching stack against a linear render of the same section (same
    // seed, same section index: the same random numbers) of the layer at the concentration
    // the closed form gives it during that exposure, c e^{−kx} s ψ(x) (eq. (72))
    let (photons, yield_) = (1e14, 1e-5);
    let z = [0.0, 0.0, 0.0];
    let mut j = layer_job(2.0, 4.0, photons, &z);
    bleaching(&mut j, yield_);
    let (_, dir) = render_fresh(&j, "bleach-camera");
    let f = photons / (H * 4.0);
    let (sigma, _, s) = egfp(f);
    let x = yield_ * sigma * s * f;
    for k in 0..z.len() {
        let c = CONC_UM * (-(k as f64) * x).exp() * s * (-(-x).exp_m1()) / x;
        let mut lin = layer_job(2.0, 4.0, photons, &z);
        set(&mut lin, "/specimen/objects/0/concentration_uM", json!(c));
        set(&mut lin, "/acquisition", json!({ "saturation": false }));
        let (_, ldir) = render_fresh(&lin, &format!("bleach-camera-linear-{k}"));
        let (a, b) = (image(&dir, k), image(&ldir, k));
        let peak = b.iter().copied().fold(0.0f32, f32::max) as f64;
        assert!(peak > 0.0);
        for (i, (p, q)) in a.iter().zip(&b).enumerate() {
            assert!(
                ((p - q) as f64).abs() <= TOL * peak,
                "exposure {k}, pixel {i}: {p} vs {q}"
            );
        }
    }
}

#[test]
fn a_resumed_bleaching_job_replays_the_exposures_before_and_writes_the_same_bytes() {
    let mut j = layer_job(8.0, 3.0, 2e14, &[-1.5, -0.5, 0.5, 1.5]);
    bleaching(&mut j, 1e-5);
    resumed_as_rendered_at_once(&j, "bleach-resume");
}

/// Renders `j` (four sections, acquired in the order 2, 0, 3, 1) at once, and again with
/// the last two sections acquired lost and resumed: the EXR bytes must agree.
fn resumed_as_rendered_at_once(j: &Value, name: &str) {
    let mut j = j.clone();
    set(&mut j, "/stack/order", json!([2, 0, 3, 1]));
    let (_, full) = render_fresh(&j, &format!("{name}-full"));
    let dir = scratch(name);
    std::fs::write(dir.join("job.json"), j.to_string()).expect("write");
    let job_path = dir.join("job.json");
    let out = dir.join("out");
    let args = |resume: bool| {
        let mut a = vec![
            "render".to_string(),
            job_path.display().to_string(),
            "--out".into(),
            out.display().to_string(),
        ];
        if resume {
            a.push("--resume".into());
        }
        a
    };
    let run = |resume: bool| {
        let a = args(resume);
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run_lsfm(&refs, &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(false);
    // the last two sections acquired (3, 1) are lost; the resumed run must replay 2 and 0
    for k in [3, 1] {
        std::fs::remove_file(out.join(format!("section-{k:04}.exr"))).expect("exr");
        std::fs::remove_file(out.join(format!(".section-{k:04}.json"))).expect("record");
    }
    run(true);
    for k in 0..4 {
        let name = format!("section-{k:04}.exr");
        let (a, b) = (
            std::fs::read(full.join(&name)),
            std::fs::read(out.join(&name)),
        );
        assert_eq!(
            a.expect("full"),
            b.expect("resumed"),
            "{name} differs after the resume"
        );
    }
}

#[test]
fn with_bleaching_and_saturation_off_an_exposure_changes_nothing() {
    // the exposure only gives saturation its time scale: without it, or with saturation
    // off, the same bytes
    let j = layer_job(2.0, 4.0, 1e14, &[0.0, 0.5]);
    let mut off = j.clone();
    set(
        &mut off,
        "/acquisition",
        json!({ "bleaching": false, "saturation": false }),
    );
    let mut none = j.clone();
    common::remove(&mut none, "/exposure_s");
    let (_, a) = render_fresh(&off, "linear-off");
    let (_, b) = render_fresh(&none, "linear-none");
    for k in 0..2 {
        let name = format!("section-{k:04}.exr");
        assert_eq!(
            std::fs::read(a.join(&name)).ok(),
            std::fs::read(b.join(&name)).ok(),
            "{name}"
        );
    }
    // and saturation on changes them (it is modelled)
    let (_, c) = render_fresh(&j, "linear-saturating");
    assert_ne!(
        std::fs::read(a.join("section-0000.exr")).ok(),
        std::fs::read(c.join("section-0000.exr")).ok()
    );
}

#[test]
fn bad_photophysics_is_refused_with_its_path() {
    let base = layer_job(2.0, 4.0, 1e12, &[0.0, 0.5, 1.0]);
    let mut j = base.clone();
    set(&mut j, "/acquisition", json!({ "bleaching": true }));
    sole_issue(
        &j,
        "acquisition.dyes.EGFP.bleaching_quantum_yield",
        &["bleaching", "EGFP", "0–1"],
    );
    let mut j = base.clone();
    bleaching(&mut j, 1.5);
    sole_issue(
        &j,
        "acquisition.dyes.EGFP.bleaching_quantum_yield",
        &["0–1", "1.5"],
    );
    let mut j = base.clone();
    set(
        &mut j,
        "/acquisition",
        json!({ "dyes": { "EGFP": { "lifetime_ns": -2 } } }),
    );
    sole_issue(&j, "acquisition.dyes.EGFP.lifetime_ns", &["> 0", "-2"]);
    let mut j = base.clone();
    set(
        &mut j,
        "/acquisition",
        json!({ "dyes": { "EGFP": { "lifetime_ns": 5e3 } } }),
    );
    sole_issue(&j, "acquisition.dyes.EGFP.lifetime_ns", &["1e3", "5e3"]);
    let mut j = base.clone();
    set(
        &mut j,
        "/acquisition",
        json!({ "dyes": { "NoSuchDye": { "lifetime_ns": 2 } } }),
    );
    sole_issue(&j, "acquisition.dyes.NoSuchDye", &["no such dye"]);
    for (order, path, frag) in [
        (json!([0, 1]), "stack.order", "3 section indices"),
        (json!([0, 1, 3]), "stack.order[2]", "0–2"),
        (json!([0, 1, 1]), "stack.order[2]", "twice"),
    ] {
        let mut j = base.clone();
        set(&mut j, "/stack/order", order);
        sole_issue(&j, path, &[frag]);
    }
    // a name that is neither form is a type error at its path, through the CLI: exit 2
    let mut j = base.clone();
    set(&mut j, "/stack/order", json!("sideways"));
    let dir = scratch("order-cli");
    std::fs::write(dir.join("job.json"), j.to_string()).expect("write");
    let o = run_lsfm(&["check", "job.json"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    common::assert_no_panic(&err);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("stack.order"), "{err}");
    // an alias names the built-in dye
    let mut j = base;
    set(
        &mut j,
        "/acquisition",
        json!({ "bleaching": true, "dyes": { "GFP": { "bleaching_quantum_yield": 1e-6 } } }),
    );
    assert!(lsfm::spec::load(&j.to_string(), &Limits::default()).is_ok());
}

/// A uniform EGFP layer 8 µm thick across a 40 × 16 × 16 µm block of a scattering medium
/// (μ_s = 0.05 µm⁻¹, no absorption, g = 0.9: optical depth 2 along the sheet) under a
/// 2 µm slab sheet from −x, bleaching (saturation off), exposed at z = 0 `n` times.
fn scattering_layer_job(n: usize) -> Value {
    json!({
        "version": 1, "name": "scattered-bleaching", "seed": 11,
        "specimen": { "voxel_size_um": 1.0, "size_um": [40, H, 16],
            "medium": { "scattering_per_um": 0.05, "anisotropy": 0.9 },
            "objects": [{ "type": "layer", "z_um": 0.0, "thickness_um": 8.0,
                          "dye": "EGFP", "concentration_uM": CONC_UM }] },
        "sheet": { "thickness_um": 2.0, "from": "-x" },
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "exposure_s": EXPOSURE_S,
        "acquisition": { "bleaching": true, "saturation": false,
                         "dyes": { "EGFP": { "bleaching_quantum_yield": 2e-6 } } },
        "stack": { "z_um": vec![0.0; n] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": 20000 }
    })
}

#[test]
fn scattered_sheet_light_bleaches_the_layer_beside_the_ballistic_sheet() {
    // eq. (70) with saturation off: a voxel keeps e^{−φ_b σ n F} of its dye over the
    // exposures, F its total fluence, the ballistic sheet's F̄ and the scattered F_s
    // (eq. (136)). Over the layer, 1 − A = mean(φ_b σ F) to within max(φ_b σ F)/2 of
    // itself (the exponential's second order; here ≤ 0.3 %). Σ F̄ V is exact for the
    // slab over a clear layer: N_ph (1 − e^{−μL})/μ per exposure (the dye's own
    // attenuation, σ N L ≈ 5 × 10⁻⁶, neglected). Σ F_s V is the budget's absorption by
    // the dyes after a scattering over μ_d = σ N (each leg's absorbed weight is μ_d
    // times its expected track, docs/physics.md eq. (135)), with the budget's standard
    // error, and N the layer's mean active density before the exposure.
    let n = 4;
    let (summary, _) = render_fresh(&scattering_layer_job(n), "bleach-scattered");
    let (phi_b, mu, length): (f64, f64, f64) = (2e-6, 0.05, 40.0);
    let volume = 40.0 * H * 8.0;
    let sigma = find_builtin("EGFP").expect("built in").sigma(488.0);
    let ballistic = 1e12 * (-(-mu * length).exp_m1()) / mu;
    let (mut scattered, mut var) = (0.0, 0.0);
    let mut active_before = 1.0;
    for k in 0..n {
        let sec = &summary["sections"][k];
        let sc = &sec["channels"][0]["scattering"];
        let t = &sc["sheet_photons"]["absorbed_by_dyes_scattered"];
        let mu_d = sigma * number_density(CONC_UM as f32 as f64) * active_before;
        let (s, se) = (
            t["photons"].as_f64().expect("a number") / mu_d,
            t["standard_error"].as_f64().expect("a number") / mu_d,
        );
        scattered += s;
        var += se * se;
        // the summary's share of the scattered fluence is the tally's, the same sum: exact
        // in the first exposure (to the neglected 5 × 10⁻⁶), later to within what the
        // voxels' bleaching so far differs from the mean (≤ 1.3 × 10⁻³ per exposure: the
        // largest φ_b σ F, in the sheet), since μ_d is the mean's
        let share = sc["scattered_fluence_share"].as_f64().expect("a share");
        let want = s / (s + ballistic);
        let tol_share = 1e-5 + 2e-3 * k as f64;
        assert!(close(share, want, tol_share), "{k}: {share} vs {want}");
        active_before = sec["active_fraction"][0]["block"]
            .as_f64()
            .expect("a fraction");
    }
    let lost = 1.0 - active_before;
    let expect = phi_b * sigma * (n as f64 * ballistic + scattered) / volume;
    let ballistic_only = phi_b * sigma * n as f64 * ballistic / volume;
    let se = phi_b * sigma * var.sqrt() / volume;
    let tol = 4.0 * se + 3e-3 * expect;
    assert!(
        (lost - expect).abs() < tol,
        "lost {lost:e}, expected {expect:e} ± {tol:e}"
    );
    // the scattered light is a large part of the dose: far outside the tolerance
    assert!(
        lost - ballistic_only > 10.0 * tol,
        "lost {lost:e}, ballistic alone {ballistic_only:e}, tolerance {tol:e}"
    );
}

#[test]
fn a_resumed_job_replays_the_scattered_light_of_the_exposures_before() {
    // the replayed exposures run the scattering pass's tally, with the render's random
    // numbers: without it the sections after the resume would see too much dye
    resumed_as_rendered_at_once(&scattering_layer_job(4), "bleach-scattered-resume");
}

#[test]
fn scattered_bleaching_does_not_depend_on_the_threads() {
    let job = scattering_layer_job(2);
    let render = |threads: usize, name: &str| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        let (_, dir) = pool.install(|| render_fresh(&job, name));
        std::fs::read(dir.join("section-0001.exr")).expect("the second section")
    };
    assert!(render(1, "bleach-scattered-1") == render(3, "bleach-scattered-3"));
}
