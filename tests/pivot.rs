//! Pivot scanning (docs/physics.md §18): an absorber casts a shadow stripe along the sheet's
//! direction of travel, and sweeping the sheet's angle spreads it out; a vanishing sweep
//! is the straight sheet; bad angles are refused at their JSON path.

use crate::common::{exr_channel, minimal_job, render_fresh, set, sole_issue};
use serde_json::{json, Value};

const W: usize = 96;
const H: usize = 64;

/// A uniformly fluorescent block 62 × 42 µm with one dark absorber (a pigment: strong
/// absorption, almost no fluorescence, emitting outside the filter) near the −x face: its
/// shadow crosses the block along +x in the rows it covers.
fn job(pivot: Option<f64>) -> Value {
    let mut j = json!({
        "version": 1,
        "seed": 5,
        "specimen": {
            "voxel_size_um": 0.5, "size_um": [62, 42, 6],
            "objects": [
                { "type": "box", "center_um": [0, 0, 0], "size_um": [62, 42, 6],
                  "dye": "EGFP", "concentration_uM": 5.0 },
                { "type": "sphere", "center_um": [-24, 0, 0], "radius_um": 4.0,
                  "dye": "pigment", "concentration_uM": 8000.0, "label": 7 }
            ]
        },
        "dyes": [{ "name": "pigment", "extinction_coefficient": 200000, "quantum_yield": 0.001,
                   "excitation": [[350, 1.0], [800, 1.0]],
                   "emission": [[690, 0.0], [700, 1.0], [710, 0.0]] }],
        "sheet": { "thickness_um": 3.0 },
        "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [W, H] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12,
                       "filter": { "bandpass_nm": [525, 50] } }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 16 }
    });
    if let Some(p) = pivot {
        set(&mut j, "/sheet/pivot_deg", json!(p));
    }
    j
}

/// Mean of each image row over the columns of the last quarter along x (far behind the
/// absorber).
fn far_rows(img: &[f32]) -> Vec<f64> {
    (0..H)
        .map(|r| (3 * W / 4..W).map(|c| img[r * W + c] as f64).sum::<f64>() / (W / 4) as f64)
        .collect()
}

#[test]
fn a_pivoting_sheet_spreads_the_shadow_an_absorber_casts_behind_it() {
    let (_, d0) = render_fresh(&job(None), "pivot-straight");
    let (summary, d1) = render_fresh(&job(Some(10.0)), "pivot-swept");
    // summary.json says what was swept: K = ⌈2 θ_p L / v⌉ = ⌈2 · 0.1745 · 62 / 0.5⌉ = 44
    assert_eq!(summary["sheet"]["pivot_deg"], json!(10.0));
    assert_eq!(summary["sheet"]["pivot_directions"], json!(44));
    assert_eq!(summary["sheet"]["from"], json!("-x"));
    let (straight, swept) = (
        far_rows(&exr_channel(&d0, 0, "GFP")),
        far_rows(&exr_channel(&d1, 0, "GFP")),
    );
    // rows near the block's sides in y (beyond the swept shadow's reach, 4 + tan 10° · 55
    // µm from the centre), and the centre rows the shadow covers (the sphere's 8 µm ≈ 12
    // rows; the centre 6)
    let lit = |r: &[f64]| (2..8).chain(H - 8..H - 2).map(|i| r[i]).sum::<f64>() / 12.0;
    let dark = |r: &[f64]| (H / 2 - 3..H / 2 + 3).map(|i| r[i]).sum::<f64>() / 6.0;
    let depth = |r: &[f64]| 1.0 - dark(r) / lit(r);
    let (d_straight, d_swept) = (depth(&straight), depth(&swept));
    // straight: τ through the sphere's centre is σ N 2r ≈ 2.9 (ε 2e5, 8 mM): the centre
    // rows keep ≲ 20 %, a depth ≳ 0.6 (16 samples per pixel over 24 × 6 pixels: the
    // noise of these means is below 1 %)
    assert!(d_straight > 0.6, "straight shadow depth {d_straight}");
    // swept ±10°: 30 µm behind the sphere its shadow is spread over ±5 µm more, about
    // twice its width, so it is at most about half as deep
    assert!(d_swept < 0.6 * d_straight, "{d_swept} vs {d_straight}");
    assert!(d_swept > 0.05, "the swept shadow is still there: {d_swept}");
}

#[test]
fn a_vanishing_sweep_is_the_straight_sheet() {
    let (s0, d0) = render_fresh(&job(None), "pivot-none");
    let (s1, d1) = render_fresh(&job(Some(1e-4)), "pivot-tiny");
    let (a, b) = (exr_channel(&d0, 0, "GFP"), exr_channel(&d1, 0, "GFP"));
    // the same keys and fields to within τ's change over ±1e-4° and the f32 rounding of
    // the map's transmittance
    let peak = a.iter().cloned().fold(0.0f32, f32::max) as f64;
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(((*x - *y) as f64).abs() <= 1e-4 * peak, "{i}: {x} {y}");
    }
    let e = |s: &Value| {
        s["sections"][0]["channels"][0]["emitted_photons"]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    assert!(
        (e(&s0) / e(&s1) - 1.0).abs() < 1e-5,
        "{} {}",
        e(&s0),
        e(&s1)
    );
}

#[test]
fn pivot_angles_outside_zero_to_ninety_degrees_are_refused() {
    for bad in [0.0, 90.0, -5.0, 120.0] {
        let mut j = minimal_job();
        set(&mut j, "/sheet/pivot_deg", json!(bad));
        sole_issue(&j, "sheet.pivot_deg", &["(0, 90)", &format!("got {bad}")]);
    }
}
