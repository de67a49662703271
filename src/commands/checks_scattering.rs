//! Check C13 of docs/physics.md §12: multiple scattering in the renderer (§19). The
//! renderer's walk on a published slab, the ballistic layer against the Beer–Lambert render,
//! a weakly scattering medium against a clear one, the sheet photons' budget and first legs
//! against the field (Gaussian, and a swept Bessel sheet), and a pencil beam's transverse spread against the exact moment of
//! eq. (93), Fermi–Eyges at short paths.

use super::checks::{prepare, render, row, CheckResult, Effort};
use super::checks_transport::VAN_DE_HULST;
use crate::render::excitation::Excitation;
use crate::render::scatter::spread::{exact_z2, pencil_z2};
use crate::render::scatter::walk::LegOptics;
use crate::render::scatter::{scatter, Budget};
use crate::render::Control;
use glam::DVec3;
use serde_json::{json, Value};

/// The sheet photons' budget of section 0, channel 0 of a check's job.
fn budget(doc: &Value) -> (Budget, f64) {
    let p = prepare(doc);
    let s = &p.scene;
    let exc = Excitation::compute(s, &s.channels[0], s.sections_z[0]);
    let b = scatter(s, 0, 0, &exc, &Control::default())
        .unwrap_or_else(|e| panic!("check C13's pass: {e}"))
        .budget;
    (b, exc.emitted_total() / s.dyes[0].phi)
}

/// van de Hulst's slab (albedo 0.9, optical thickness 2, g 0.75) as a block 10 µm thick
/// along the sheet and 80 times as wide, index-matched.
fn slab_job(photons: u64) -> Value {
    let mu_t = 0.2;
    json!({
        "version": 1,
        "specimen": { "voxel_size_um": 2.0, "size_um": [10, 800, 800],
            "medium": { "refractive_index": 1.0, "scattering_per_um": 0.9 * mu_t,
                        "absorption_per_um": 0.1 * mu_t, "anisotropy": 0.75 },
            "objects": [{ "type": "box", "center_um": [0, 390, 390], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }] },
        "sheet": { "profile": "uniform", "thickness_um": 2.0, "height_um": 2.0 },
        "objective": { "na": 0.5, "immersion_index": 1.0, "magnification": 10,
                       "pixel_pitch_um": 10.0, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e10 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": photons }
    })
}

/// EGFP beads and a sphere in a 40 µm block under a Gaussian sheet, in `medium`.
fn beads_job(medium: Value, photons: u64) -> Value {
    json!({
        "version": 1, "seed": 13,
        "specimen": { "voxel_size_um": 0.5, "size_um": [40, 40, 30], "medium": medium,
            "objects": [
                { "type": "beads", "count": 150, "radius_um": 0.1, "dye": "EGFP",
                  "concentration_uM": 100.0, "seed": 3 },
                { "type": "sphere", "center_um": [6, -4, 0], "radius_um": 5, "dye": "EGFP",
                  "concentration_uM": 5.0 }] },
        "sheet": { "profile": "gaussian", "thickness_um": 3.0 },
        "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [64, 64] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 2, "scattering_photons": photons }
    })
}

pub fn check_scattering(e: Effort) -> Vec<CheckResult> {
    let photons = if e.seeds >= 16 { 1_000_000 } else { 100_000 };
    let mut rows = Vec::new();
    let (b, _) = budget(&slab_job(photons));
    let n = b.photons;
    let inj = b.injected.sum;
    for (name, t, want) in [
        (
            "13 renderer's walk: slab R, a 0.9 b 2 g 0.75 (van de Hulst)",
            &b.escaped[0],
            VAN_DE_HULST.0,
        ),
        (
            "13 renderer's walk: slab T, a 0.9 b 2 g 0.75 (van de Hulst)",
            &b.escaped[1],
            VAN_DE_HULST.1,
        ),
    ] {
        rows.push(row(
            name,
            want,
            t.sum / inj,
            (4.0 * t.standard_error(n) / inj + 1e-5) / want,
            format!(
                "{n} sheet photons into a 10 × 800 × 800 µm block; tolerance 4 standard errors"
            ),
        ));
    }
    // the camera pass is the Beer–Lambert render: same field, same samples
    let medium = json!({ "scattering_per_um": 0.02, "anisotropy": 0.9 });
    let with = render(&prepare(&beads_job(medium.clone(), 20_000)), 0);
    let mut off = medium.clone();
    off["multiple_scattering"] = json!(false);
    let without = render(&prepare(&beads_job(off, 20_000)), 0);
    let ballistic = with.channels[0]
        .history
        .as_ref()
        .map(|h| h.ballistic.clone())
        .unwrap_or_default();
    let worst = ballistic
        .iter()
        .zip(&without.channels[0].expected_e)
        .map(|(a, b)| (a - b).abs() as f64)
        .fold(
            if ballistic.is_empty() {
                f64::INFINITY
            } else {
                0.0
            },
            f64::max,
        );
    rows.push(row(
        "13 ballistic layer = Beer–Lambert render (max dev.)",
        0.0,
        worst,
        0.0,
        "the camera pass is the same code with the same sample keys: identical values".into(),
    ));
    // μ_s → 0: the scattered light vanishes as μ_s L (6e-5 here)
    let weak = render(
        &prepare(&beads_job(json!({ "scattering_per_um": 1e-6 }), 20_000)),
        0,
    );
    let clear = render(&prepare(&beads_job(json!({}), 20_000)), 0);
    rows.push(row(
        "13 μs = 1e-6/µm: film total / clear medium's",
        clear.channels[0].detected_photoelectrons,
        weak.channels[0].detected_photoelectrons,
        1e-3,
        "scattered light and extinction both of order μs L = 4e-5".into(),
    ));
    // the sheet's budget in a scattering, absorbing block, under the Gaussian sheet and
    // under a Bessel sheet swept ±10° (its launch from the table's envelope along the
    // sweep's directions, eqs. (105)–(106))
    let medium =
        json!({ "scattering_per_um": 0.03, "absorption_per_um": 0.002, "anisotropy": 0.9 });
    let mut swept = beads_job(medium.clone(), photons);
    swept["sheet"] =
        json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3, "pivot_deg": 10.0 });
    for (job, sheet, tag) in [
        (beads_job(medium, photons), "Gaussian sheet", ""),
        (swept, "Bessel sheet swept ±10°", ", swept Bessel"),
    ] {
        let (b, field_absorbed) = budget(&job);
        let n = b.photons;
        let inj = b.injected.sum;
        rows.push(row(
            &format!("13 sheet budget{tag}: (injected − absorbed − escaped) / injected"),
            0.0,
            b.unaccounted.sum / inj,
            4.0 * b.unaccounted.standard_error(n) / inj,
            format!("{n} photons, {sheet} (zero in expectation, eq. (91)); tolerance 4 SE"),
        ));
        rows.push(row(
            &format!("13 sheet photons' first legs{tag}: dye absorption vs the field's"),
            field_absorbed,
            b.dyes_ballistic.sum,
            4.0 * b.dyes_ballistic.standard_error(n) / field_absorbed,
            format!(
                "{sheet}: eq. (18) computed exactly against the unscattered legs' estimate; tolerance 4 SE"
            ),
        ));
    }
    // a pencil beam's spread: the walk against the exact moment (93)
    let (mu_s, g) = (0.1, 0.9);
    let p = prepare(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 5.0, "size_um": [1000, 1000, 1000],
            "medium": { "scattering_per_um": mu_s, "anisotropy": g },
            "objects": [{ "type": "box", "center_um": [490, 490, 490], "size_um": [5, 5, 5],
                          "dye": "EGFP", "concentration_uM": 1.0 }] },
        "sheet": { "thickness_um": 2.0 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e10 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    }));
    let op = LegOptics {
        mu_a: 0.0,
        mu_s,
        g,
        sigma_per_um: &[0.0],
        media: &[],
    };
    let lengths = [10.0, 50.0, 200.0];
    let pencil = photons / 5;
    let z2 = pencil_z2(&p.scene.grid, &op, DVec3::ZERO, &lengths, pencil, 13);
    for (s, t) in lengths.iter().zip(&z2) {
        let want = exact_z2(mu_s, g, *s);
        let fermi_eyges = mu_s * (1.0 - g * g) * s.powi(3) / 9.0;
        rows.push(row(
            &format!("13 pencil beam ⟨z²⟩ at s = {s} µm (μs 0.1, g 0.9) vs eq. (93)"),
            want,
            t.sum / pencil as f64,
            4.0 * t.standard_error(pencil) / pencil as f64 / want,
            format!(
                "{pencil} photons; Fermi–Eyges μs(1−g²)s³/9 = {fermi_eyges:.4} µm² (μs(1−g)s = {:.1}); tolerance 4 SE",
                mu_s * (1.0 - g) * s
            ),
        ));
    }
    rows
}
