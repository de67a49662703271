//! Check C15 of docs/physics.md §12: refracting faces (§22). A uniform fluorescent layer
//! seen through the face toward the objective, fresnel over index-matched, against eq.
//! (124) computed here by its own quadrature, for a cleared block under a water objective
//! and a water-like block under a denser immersion; and equal indices against the
//! index-matched render, byte for byte.

use super::checks::{mean_sem, prepare, render, row, CheckResult, Effort};
use crate::physics::transport::fresnel::reflectance;
use serde_json::{json, Value};

/// A uniform 4 µm dye layer across a 60 × 60 × 20 µm block of index `n_block` under a
/// uniform 2 µm sheet, in focus through an NA 0.5 objective of immersion `n_out` over a
/// 16 µm field at the centre (every pixel sees the same layer).
pub fn layer(n_block: f64, n_out: f64, boundaries: &str, spp: u32) -> Value {
    json!({
        "version": 1, "name": "c15", "seed": 11,
        "specimen": {
            "voxel_size_um": 0.5, "size_um": [60, 60, 20], "boundaries": boundaries,
            "medium": { "refractive_index": n_block },
            "objects": [{ "type": "layer", "z_um": 0.0, "thickness_um": 4.0, "dye": "EGFP",
                          "concentration_uM": 1.0 }]
        },
        "sheet": { "profile": "uniform", "thickness_um": 2.0 },
        "objective": { "na": 0.5, "immersion_index": n_out, "magnification": 20,
                       "pixel_pitch_um": 6.5, "pixels": [48, 48] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": spp }
    })
}

/// Eq. (124) by Simpson's rule in θ over the cone inside, with the kernel's reflectance.
fn expected(n_block: f64, n_out: f64, na: f64) -> f64 {
    let t0 = 1.0 - reflectance(n_out, n_block, 1.0);
    let th_in = (na / n_block).min(1.0).asin();
    let th_out = (na / n_out).asin();
    let m = 2000;
    let h = th_in / m as f64;
    let f = |th: f64| (1.0 - reflectance(n_block, n_out, th.cos())) * th.sin();
    let mut sum = f(0.0) + f(th_in);
    for i in 1..m {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    t0 * (sum * h / 3.0) / (1.0 - th_out.cos())
}

/// The mean over the pixels of the layer's image (every pixel has the same expectation)
/// and its standard error.
fn mean_image(doc: &Value) -> (f64, f64) {
    let r = render(&prepare(doc), 0);
    let px: Vec<f64> = r.channels[0].expected_e.iter().map(|&v| v as f64).collect();
    mean_sem(&px)
}

pub fn check_boundaries(e: Effort) -> Vec<CheckResult> {
    let spp = e.spp;
    let mut rows = Vec::new();
    for (n_block, n_out, what) in [
        (1.45, 1.33, "cleared block (1.45) under water"),
        (1.33, 1.52, "water-like block under n 1.52"),
    ] {
        let (m, m_se) = mean_image(&layer(n_block, n_out, "index_matched", spp));
        let (f, f_se) = mean_image(&layer(n_block, n_out, "fresnel", spp));
        let ratio = f / m;
        let se = ratio * ((m_se / m).powi(2) + (f_se / f).powi(2)).sqrt();
        let want = expected(n_block, n_out, 0.5);
        rows.push(row(
            &format!("15 layer through the face, fresnel / matched, {what}"),
            want,
            ratio,
            (4.0 * se / want).max(1e-4),
            format!("eq. (124), NA 0.5; tolerance 4 SE of the pixels' mean (± {se:.1e})"),
        ));
    }
    // equal indices: the faces do nothing
    let a = render(&prepare(&layer(1.33, 1.33, "index_matched", 1)), 0);
    let b = render(&prepare(&layer(1.33, 1.33, "fresnel", 1)), 0);
    let differ = a.channels[0]
        .expected_e
        .iter()
        .zip(&b.channels[0].expected_e)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    rows.push(row(
        "15 equal indices: fresnel pixels differing from index-matched",
        0.0,
        differ as f64,
        0.0,
        "n 1.33 in 1.33: every formula of §22 the identity".into(),
    ));
    rows
}
