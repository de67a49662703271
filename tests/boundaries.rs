//! Refracting faces (docs/physics.md §22, `specimen.boundaries: "fresnel"`): equal indices
//! render the index-matched bytes; a uniform fluorescent layer seen through the face toward
//! the objective gives the share of eq. (124), computed here with its own Fresnel formula
//! and quadrature; the sheet's budget loses the entry face's reflectance; a diffraction PSF
//! is refused. (The walk's reflections against the adding-doubling slab table are in
//! tests/scattering.rs.)
//!
//! Tolerances: a ratio of two Monte Carlo means within 4 of its standard errors, estimated
//! from the pixels' own spread (the layer is uniform, so every interior pixel has the same
//! expectation).

use crate::common::{minimal_job, render_fresh, set, sole_issue};
use serde_json::{json, Value};

/// The layer scene of check C15 (src/commands/checks_boundaries.rs), 16 samples per pixel.
fn layer(n_block: f64, n_out: f64, boundaries: &str) -> Value {
    lsfm::commands::checks_boundaries::layer(n_block, n_out, boundaries, 16)
}

/// The pixels' mean and its standard error.
fn mean_se(v: &[f32]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Unpolarised Fresnel transmittance from index n1 into n2 at incidence θ (written here
/// from the s and p amplitude coefficients, apart from the renderer's code).
fn transmittance(n1: f64, n2: f64, theta: f64) -> f64 {
    let s = n1 / n2 * theta.sin();
    if s >= 1.0 {
        return 0.0;
    }
    let (ci, ct) = (theta.cos(), (1.0 - s * s).sqrt());
    let rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct);
    let rp = (n2 * ci - n1 * ct) / (n2 * ci + n1 * ct);
    1.0 - 0.5 * (rs * rs + rp * rp)
}

/// Eq. (124): what the camera collects from an emitter in the block through refracting
/// faces, over what index-matched faces let it collect: the entry face's 1 − R₀ on the
/// sheet, times ∫ t(θ) dΩ over the cone inside (sin θ ≤ NA/n_block) over the cone the
/// index-matched camera takes inside, 2π(1 − cos θ_out) (Simpson in θ).
fn expected_ratio(n_block: f64, n_out: f64, na: f64) -> f64 {
    let r0 = ((n_block - n_out) / (n_block + n_out)).powi(2);
    let th_in = (na / n_block).min(1.0).asin();
    let th_out = (na / n_out).asin();
    let m = 2000;
    let h = th_in / m as f64;
    let f = |th: f64| transmittance(n_block, n_out, th) * th.sin();
    let mut sum = f(0.0) + f(th_in);
    for i in 1..m {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let inside = 2.0 * std::f64::consts::PI * sum * h / 3.0;
    (1.0 - r0) * inside / (2.0 * std::f64::consts::PI * (1.0 - th_out.cos()))
}

#[test]
fn equal_indices_render_the_index_matched_bytes() {
    // with the immersion's index equal to the block's the faces do nothing: the same
    // section bytes, scattering pass included
    let mut job = layer(1.33, 1.33, "index_matched");
    set(
        &mut job,
        "/specimen/medium",
        json!({ "refractive_index": 1.33, "scattering_per_um": 0.01, "anisotropy": 0.9 }),
    );
    set(&mut job, "/sampling/scattering_photons", json!(5000));
    set(&mut job, "/sampling/samples_per_pixel", json!(2));
    let (_, matched) = render_fresh(&job, "boundaries-equal-matched");
    set(&mut job, "/specimen/boundaries", json!("fresnel"));
    let (_, fresnel) = render_fresh(&job, "boundaries-equal-fresnel");
    let bytes = |d: &std::path::Path| std::fs::read(d.join("section-0000.exr")).unwrap();
    assert_eq!(bytes(&matched), bytes(&fresnel));
}

#[test]
fn a_layer_seen_through_the_face_gives_the_etendues_share() {
    // a cleared block (1.45) under a water-dipping objective, and a water-like block under
    // an oil-like immersion (1.52): the ratio of the fresnel render to the index-matched
    // one is eq. (124), 0.83 and 1.30 here, far outside the tolerance of 1 either way
    for (n_block, n_out) in [(1.45, 1.33), (1.33, 1.52)] {
        let tag = format!("{n_block}-{n_out}");
        let (_, dm) = render_fresh(
            &layer(n_block, n_out, "index_matched"),
            &format!("boundaries-layer-m-{tag}"),
        );
        let (_, df) = render_fresh(
            &layer(n_block, n_out, "fresnel"),
            &format!("boundaries-layer-f-{tag}"),
        );
        let (m, m_se) = mean_se(&crate::common::exr_channel(&dm, 0, "GFP"));
        let (f, f_se) = mean_se(&crate::common::exr_channel(&df, 0, "GFP"));
        let ratio = f / m;
        let se = ratio * ((m_se / m).powi(2) + (f_se / f).powi(2)).sqrt();
        let expected = expected_ratio(n_block, n_out, 0.5);
        assert!(
            se < 0.005 * expected,
            "{tag}: too noisy to test: ratio {ratio} ± {se}"
        );
        assert!((expected - 1.0).abs() > 0.1, "{tag}: {expected}");
        assert!(
            (ratio - expected).abs() <= 4.0 * se,
            "{tag}: fresnel / matched {ratio} ± {se} against eq. (124) {expected}"
        );
    }
}

#[test]
fn the_sheet_loses_the_entry_faces_reflectance() {
    // the uniform sheet's photons are deterministic in weight: the injected light through
    // refracting faces is the index-matched one times 1 − R₀ (eq. (120)), to rounding, and
    // each budget balances
    let mut job = layer(1.45, 1.33, "index_matched");
    set(
        &mut job,
        "/specimen/medium",
        json!({ "refractive_index": 1.45, "scattering_per_um": 0.02, "anisotropy": 0.9 }),
    );
    set(&mut job, "/sampling/scattering_photons", json!(5000));
    set(&mut job, "/sampling/samples_per_pixel", json!(1));
    let injected = |s: &Value| {
        let b = &s["sections"][0]["channels"][0]["scattering"]["sheet_photons"];
        let part = |k: &str| b[k]["photons"].as_f64().unwrap_or(f64::NAN);
        let escaped: f64 = b["escaped"]
            .as_object()
            .map(|m| {
                m.values()
                    .map(|v| v["photons"].as_f64().unwrap_or(0.0))
                    .sum()
            })
            .unwrap_or(f64::NAN);
        let inj = part("injected");
        let rest = part("absorbed_by_dyes_unscattered")
            + part("absorbed_by_dyes_scattered")
            + part("absorbed_by_medium")
            + escaped;
        assert!((inj - rest).abs() <= 1e-9 * inj, "{inj} vs {rest}: {b}");
        inj
    };
    let (sm, _) = render_fresh(&job, "boundaries-budget-matched");
    set(&mut job, "/specimen/boundaries", json!("fresnel"));
    let (sf, _) = render_fresh(&job, "boundaries-budget-fresnel");
    let r0 = ((1.45f64 - 1.33) / (1.45 + 1.33)).powi(2);
    let (im, inf) = (injected(&sm), injected(&sf));
    assert!(
        (inf / im - (1.0 - r0)).abs() < 1e-12,
        "{inf} / {im} against 1 − R₀ = {}",
        1.0 - r0
    );
}

#[test]
fn refracting_faces_with_a_diffraction_psf_or_a_pivot_are_refused() {
    let mut job = minimal_job();
    set(&mut job, "/specimen/boundaries", json!("fresnel"));
    set(&mut job, "/objective/psf", json!("scalar"));
    let psf = sole_issue(
        &job,
        "specimen.boundaries",
        &[
            "\"fresnel\"",
            "objective.psf",
            "\"scalar\"",
            "objective.design",
        ],
    );
    let mut pivot = minimal_job();
    set(&mut pivot, "/specimen/boundaries", json!("fresnel"));
    set(&mut pivot, "/sheet/pivot_deg", json!(5.0));
    let pivot = sole_issue(&pivot, "sheet.pivot_deg", &["\"fresnel\"", "5°", "grazing"]);
    // each message one line of prose: no run of blanks from a broken string continuation
    for i in [&psf, &pivot] {
        assert!(!i.message.contains("  "), "{:?}", i.message);
    }
    let mut bad = minimal_job();
    set(&mut bad, "/specimen/boundaries", json!("mirror"));
    assert!(!crate::common::issues(&bad).is_empty());
}

#[test]
fn with_refracting_faces_an_object_of_another_index_may_not_reach_a_face() {
    // the faces refract between the background's index and the immersion's
    // (docs/physics.md §24): a box of n 1.45 in a block of 1.33 under air is refused where
    // its voxels reach the +x face, at its medium's index, and accepted inside the block
    let job = |center_x: f64| {
        let mut j = minimal_job();
        set(
            &mut j,
            "/specimen",
            json!({ "voxel_size_um": 1.0, "size_um": [20, 20, 20], "boundaries": "fresnel",
                    "medium": { "refractive_index": 1.33 },
                    "objects": [{ "type": "box", "center_um": [center_x, 0, 0],
                                  "size_um": [6, 6, 6], "dye": "EGFP", "concentration_uM": 1.0,
                                  "medium": { "refractive_index": 1.45 } }] }),
        );
        set(&mut j, "/objective/immersion_index", json!(1.0));
        j
    };
    let prepare = |j: &Value| {
        lsfm::job::prepare(
            &j.to_string(),
            &lsfm::spec::Limits::default(),
            &lsfm::files::DataDir::confined("."),
        )
    };
    let err = match prepare(&job(8.0)) {
        Ok(_) => panic!("a box of another index at the +x face was accepted"),
        Err(e) => e.to_string(),
    };
    for f in [
        "specimen.objects[0].medium.refractive_index",
        "\"fresnel\"",
        "(1.33)",
        "got 1.45",
    ] {
        assert!(err.contains(f), "{err:?} does not say {f:?}");
    }
    assert!(!err.contains("  "), "{err:?}");
    let inside = prepare(&job(0.0)).unwrap_or_else(|e| panic!("{e}"));
    assert!(inside.scene.has_index_steps() && inside.scene.faces.is_some());
}
