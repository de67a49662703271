//! Two-sided illumination (docs/physics.md §17): each side alone is the one-sided job
//! from its face, both at once are their sum, the fusions of two exposures weigh them as
//! eq. (82) says, and bad input is refused at its JSON path.

use crate::common::{exr_channel, minimal_job, render_fresh, set, sole_issue};
use serde_json::{json, Value};

/// Beads through an absorbing block 40 µm long: each side's image is brighter near the face
/// its sheet enters, so the two sides differ.
fn job(from: &str) -> Value {
    json!({
        "version": 1,
        "seed": 11,
        "specimen": {
            "voxel_size_um": 0.5, "size_um": [40, 20, 6],
            "medium": { "absorption_per_um": 0.05 },
            "objects": [{ "type": "beads", "count": 400, "radius_um": 0.6, "dye": "EGFP",
                          "concentration_uM": 50.0, "region_um": [[-20, -10, -2], [20, 10, 2]] }]
        },
        "sheet": { "thickness_um": 3.0, "from": from },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 5.0, "pixels": [80, 40] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 4 }
    })
}

fn channel(summary: &Value, key: &str) -> f64 {
    summary["sections"][0]["channels"][0][key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key}"))
}

#[test]
fn each_side_alone_is_the_one_sided_render_and_both_at_once_are_their_sum() {
    let (sl, dl) = render_fresh(&job("-x"), "sides-left");
    let (sr, dr) = render_fresh(&job("+x"), "sides-right");
    let (sb, db) = render_fresh(&job("both"), "sides-both");
    let (left, right) = (exr_channel(&dl, 0, "GFP"), exr_channel(&dr, 0, "GFP"));
    // the same field and the same sample keys: the same bytes
    assert_eq!(exr_channel(&db, 0, "GFP.from_minus_x"), left);
    assert_eq!(exr_channel(&db, 0, "GFP.from_plus_x"), right);
    // the sides differ: each is brighter on the half its sheet enters
    let half = |img: &[f32], first: bool| -> f64 {
        img.iter()
            .enumerate()
            .filter(|(i, _)| (i % 80 < 40) == first)
            .map(|(_, &v)| v as f64)
            .sum()
    };
    assert!(half(&left, true) > 1.5 * half(&left, false));
    assert!(half(&right, false) > 1.5 * half(&right, true));
    // at once: the sum, pixel by pixel, to the f32 rounding of the sum
    let both = exr_channel(&db, 0, "GFP");
    for i in 0..both.len() {
        let s = left[i] as f64 + right[i] as f64;
        assert!(
            (both[i] as f64 - s).abs() <= 1e-6 * s.max(1e-30),
            "{i}: {} {s}",
            both[i]
        );
    }
    for key in ["emitted_photons", "detected_photoelectrons", "samples"] {
        let (b, s) = (channel(&sb, key), channel(&sl, key) + channel(&sr, key));
        assert!((b / s - 1.0).abs() < 1e-9, "{key}: {b} {s}");
    }
}

#[test]
fn two_exposures_summed_equal_both_at_once_and_their_mean_is_half() {
    let mut j = job("both");
    let (_, d_once) = render_fresh(&j, "sides-once");
    set(&mut j, "/sheet/fusion", json!("sum"));
    let (_, d_sum) = render_fresh(&j, "sides-sum");
    set(&mut j, "/sheet/fusion", json!("mean"));
    let (_, d_mean) = render_fresh(&j, "sides-mean");
    let (once, sum, mean) = (
        exr_channel(&d_once, 0, "GFP"),
        exr_channel(&d_sum, 0, "GFP"),
        exr_channel(&d_mean, 0, "GFP"),
    );
    // nothing saturates (no exposure time given): the emission is linear in E₊ + E₋, so
    // the two exposures summed are both at once, to the f32 rounding of the sum
    for (i, (o, s)) in once.iter().zip(&sum).enumerate() {
        assert!(
            (*o as f64 - *s as f64).abs() <= 1e-6 * (*s as f64).max(1e-30),
            "{i}: {o} {s}"
        );
    }
    for (m, s) in mean.iter().zip(&sum) {
        assert!((2.0 * *m as f64 - *s as f64).abs() <= 1e-6 * *s as f64);
    }
}

#[test]
fn contrast_fusion_takes_each_half_from_the_side_that_lights_it() {
    let mut j = job("both");
    set(&mut j, "/sheet/fusion", json!("contrast"));
    let (summary, d) = render_fresh(&j, "sides-contrast");
    assert_eq!(summary["sheet"]["from"], json!("both"));
    assert_eq!(summary["sheet"]["fusion"], json!("contrast"));
    assert_eq!(summary["sheet"]["fusion_sigma_px"], json!(2.0));
    let fused = exr_channel(&d, 0, "GFP");
    let (l, r) = (
        exr_channel(&d, 0, "GFP.from_minus_x"),
        exr_channel(&d, 0, "GFP.from_plus_x"),
    );
    // over the outer quarters, the fused image is nearer the side entering there
    let dist = |a: &[f32], cols: std::ops::Range<usize>| -> f64 {
        fused
            .iter()
            .zip(a)
            .enumerate()
            .filter(|(i, _)| cols.contains(&(i % 80)))
            .map(|(_, (f, x))| (*f as f64 - *x as f64).powi(2))
            .sum()
    };
    assert!(dist(&l, 0..20) < 0.2 * dist(&r, 0..20));
    assert!(dist(&r, 60..80) < 0.2 * dist(&l, 60..80));
    // a weighted mean: never outside the two sides
    for i in 0..fused.len() {
        let (lo, hi) = (l[i].min(r[i]), l[i].max(r[i]));
        assert!(fused[i] >= lo * (1.0 - 1e-6) && fused[i] <= hi * (1.0 + 1e-6));
    }
}

#[test]
fn fusion_options_are_refused_where_they_do_not_apply() {
    let mut j = minimal_job();
    set(&mut j, "/sheet/fusion", json!("sum"));
    sole_issue(&j, "sheet.fusion", &["applies only to", "both"]);
    let mut j = minimal_job();
    set(&mut j, "/sheet/from", json!("both"));
    set(&mut j, "/sheet/fusion", json!("contrast"));
    set(&mut j, "/sheet/fusion_sigma_px", json!(100.0));
    sole_issue(&j, "sheet.fusion_sigma_px", &["0.5–64", "100"]);
    set(&mut j, "/sheet/fusion", json!("mean"));
    set(&mut j, "/sheet/fusion_sigma_px", json!(3.0));
    sole_issue(
        &j,
        "sheet.fusion_sigma_px",
        &["applies only to", "contrast"],
    );
    let mut j = minimal_job();
    set(&mut j, "/channels/0/name", json!("GFP.from_plus_x"));
    sole_issue(&j, "channels[0].name", &["reserved"]);
}
