//! Index steps inside the block (docs/physics.md §25): an index equal to the background's
//! changes no byte; the sheet keeps T₀ at each x face it crosses; a camera ray through a
//! cover layer of another index reflects, refracts and is totally reflected as the ray
//! optics of a plane slab says; the cases the model does not hold are refused.

use super::ChannelPass;
use crate::physics::transport::fresnel::reflectance;
use crate::render::acquisition::{render_section, Control};
use crate::render::excitation::Excitation;
use crate::render::index_steps::IndexSteps;
use crate::rng::SampleStream;
use crate::scene::{from_test_json, Scene};
use serde_json::{json, Value};

/// A block of background index `n_bg` (μ = 0) and `objects`, under a uniform sheet at
/// z = 0 from `from`, the camera above (+z).
fn block(n_bg: f64, objects: Vec<Value>, from: &str, na: f64, size: [f64; 3]) -> Scene {
    from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": size,
                      "medium": { "refractive_index": n_bg }, "objects": objects },
        "sheet": { "profile": "uniform", "thickness_um": 4.0, "from": from },
        "objective": { "na": na, "immersion_index": 1.33, "magnification": 10, "side": "+z",
                       "pixel_pitch_um": 6.5, "pixels": [16, 16] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 4 }
    }))
}

/// A box without dye of index `n` (and `extra` fields of its medium).
fn clear_box(center: [f64; 3], size: [f64; 3], n: f64, extra: Value) -> Value {
    let mut medium = json!({ "refractive_index": n });
    if let (Some(m), Some(e)) = (medium.as_object_mut(), extra.as_object()) {
        m.extend(e.clone());
    }
    json!({ "type": "box", "center_um": center, "size_um": size, "dye": "EGFP",
            "concentration_uM": 0.0, "medium": medium })
}

/// Paired samples of two passes (the same streams, pixel by pixel over the 16 × 16
/// film): the mean of a and of b − ratio · a, and the standard error of the latter.
fn paired(a: &Scene, b: &Scene, ratio: f64, n: u64) -> (f64, f64, f64) {
    let (ea, eb) = (
        Excitation::compute(a, &a.channels[0], 0.0),
        Excitation::compute(b, &b.channels[0], 0.0),
    );
    let pa = ChannelPass::new(a, &a.channels[0], &ea, a.focal_z(0));
    let pb = ChannelPass::new(b, &b.channels[0], &eb, b.focal_z(0));
    let (mut va, mut vb) = (0u64, 0u64);
    let (mut sum_a, mut sum_d, mut sum_d2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (col, row) = ((i % 16) as u32, ((i / 16) % 16) as u32);
        let x = pa.sample(col, row, &mut SampleStream::new(i, 11), &mut va);
        let y = pb.sample(col, row, &mut SampleStream::new(i, 11), &mut vb);
        let d = y.unfiltered - ratio * x.unfiltered;
        sum_a += x.unfiltered;
        sum_d += d;
        sum_d2 += d * d;
    }
    let nf = n as f64;
    let mean_d = sum_d / nf;
    let se = ((sum_d2 / nf - mean_d * mean_d) / (nf - 1.0)).sqrt();
    (sum_a / nf, mean_d, se)
}

#[test]
fn an_index_equal_to_the_background_changes_no_byte() {
    let dye = json!({ "type": "layer", "z_um": 0.0, "thickness_um": 2.0, "dye": "EGFP",
                      "concentration_uM": 5.0 });
    let size = [40.0, 40.0, 16.0];
    let none = block(1.33, vec![dye.clone()], "-x", 0.5, size);
    let equal = block(
        1.33,
        vec![
            dye.clone(),
            clear_box([0.0, 0.0, 4.0], [40.0, 40.0, 2.0], 1.33, json!({})),
        ],
        "-x",
        0.5,
        size,
    );
    // an absorbing box that states the background's index, and the same box without it
    let absorbing = |n: Option<f64>| {
        let mut b = clear_box([0.0, 0.0, 4.0], [40.0, 40.0, 2.0], 1.33, json!({}));
        b["medium"] = match n {
            Some(n) => json!({ "absorption_per_um": 0.05, "refractive_index": n }),
            None => json!({ "absorption_per_um": 0.05 }),
        };
        block(1.33, vec![dye.clone(), b], "-x", 0.5, size)
    };
    let (stated, unstated) = (absorbing(Some(1.33)), absorbing(None));
    for s in [&none, &equal, &stated, &unstated] {
        assert!(IndexSteps::of(s).is_none());
    }
    let ctl = Control::default();
    let render = |s: &Scene| render_section(s, 0, &ctl).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (render(&none), render(&equal));
    assert!(a.channels[0].expected_e.iter().any(|&e| e > 0.0));
    assert_eq!(a.channels[0].expected_e, b.channels[0].expected_e);
    assert_eq!(a.channels[0].spectra, b.channels[0].spectra);
    let (c, d) = (render(&stated), render(&unstated));
    assert_eq!(c.channels[0].expected_e, d.channels[0].expected_e);
    assert_ne!(a.channels[0].expected_e, c.channels[0].expected_e);
}

#[test]
fn the_sheet_keeps_t0_squared_past_a_slab_of_another_index() {
    // dye over x ∈ [0, 20]; a clear slab x ∈ [−12, −8] of n₂ = 1.45 in water (n₁ = 1.33)
    // spanning the sheet's path: the sheet from −x crosses two x faces before the dye and
    // keeps T₀² of its light there, exactly (eq. (144)); from +x it meets the dye first
    let (n1, n2) = (1.33, 1.45);
    let t0 = 1.0 - ((n1 - n2) / (n1 + n2)) * ((n1 - n2) / (n1 + n2));
    let size = [40.0, 20.0, 12.0];
    let dye = json!({ "type": "box", "center_um": [10, 0, 0], "size_um": [20, 20, 12],
                      "dye": "EGFP", "concentration_uM": 2.0 });
    for (from, expected) in [("-x", t0 * t0), ("+x", 1.0)] {
        let slab = |n| clear_box([-10.0, 0.0, 0.0], [4.0, 20.0, 12.0], n, json!({}));
        let plain = block(n1, vec![dye.clone(), slab(n1)], from, 0.3, size);
        let stepped = block(n1, vec![dye.clone(), slab(n2)], from, 0.3, size);
        assert!(IndexSteps::of(&plain).is_none() && IndexSteps::of(&stepped).is_some());
        let (ea, eb) = (
            Excitation::compute(&plain, &plain.channels[0], 0.0),
            Excitation::compute(&stepped, &stepped.channels[0], 0.0),
        );
        // the photons the dye emits: T₀² of the plain block's, to the cells' f32
        let ratio = eb.emitted_total() / ea.emitted_total();
        assert!(
            (ratio / expected - 1.0).abs() < 1e-6,
            "{from}: {ratio} vs {expected}"
        );
        // the image over the dye (the film spans x ∈ [−5.2, 5.2], the rays from the dye
        // run up, away from the slab): expected · the plain one, within 3 SE of the paired
        // difference (the plain job's ratio tracking past the sheet draws numbers the
        // stepped job's exact walk does not)
        let (mean, diff, se) = paired(&plain, &stepped, expected, 40_000);
        assert!(mean > 0.0);
        eprintln!(
            "sheet from {from}: emitted ratio {ratio:.7} (T₀² {:.7}), image {:.7} ± {:.1e}",
            t0 * t0,
            expected + diff / mean,
            se / mean
        );
        assert!(
            diff.abs() <= 3.0 * se + 1e-9 * mean,
            "{from}: mean {mean:e}, difference {diff:e} ± {se:e}"
        );
        // and it is not the plain image: a missing step would be 1 − T₀² ≈ 0.37 % off
        assert!(
            expected == 1.0 || (1.0 - expected) * mean > 10.0 * se,
            "{mean:e} {se:e}"
        );
    }
}

/// The ray optics of a plane cover layer of index n₂ between a uniform fluorescent layer
/// and the objective, in a block of n₁ (eq. (149)): a direction θ in the layer reaches
/// the objective with the fraction (1 − R)/(1 + R) (the two faces' transmissions and
/// every pair of reflections between them; R(θ) the same at both faces), none beyond the
/// critical angle; the image over the plain block's is its mean over the objective's cone
/// of solid angle, sin θ ≤ NA / n_immersion (the estimator draws ω ∝ cos θ and the layer's
/// path is ∝ 1/cos θ).
fn cover_ratio(n1: f64, n2: f64, sin_max: f64) -> f64 {
    let th_max = sin_max.asin();
    let m = 200_000;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..m {
        let th = (i as f64 + 0.5) / m as f64 * th_max;
        let r = reflectance(n1, n2, th.cos());
        num += (1.0 - r) / (1.0 + r) * th.sin();
        den += th.sin();
    }
    num / den
}

#[test]
fn a_cover_layer_of_another_index_passes_the_ray_optics_of_a_plane_slab() {
    // a fluorescent layer z ∈ [−1, 1] lit by the sheet; a clear cover z ∈ [3, 5] of n₂
    // spanning the block; camera above. Glass over water (R up to 2 % in the cone), and
    // a low index over a cleared block, where the cone's outer 20 % of solid angle is
    // totally reflected
    let dye = json!({ "type": "layer", "z_um": 0.0, "thickness_um": 2.0, "dye": "EGFP",
                      "concentration_uM": 1.0 });
    let size = [160.0, 160.0, 16.0];
    for (n1, n2, na) in [(1.33, 1.52, 0.8), (1.45, 1.1, 1.1)] {
        let sin_max = na / 1.33;
        let expected = cover_ratio(n1, n2, sin_max);
        let cover = |n| clear_box([0.0, 0.0, 4.0], [160.0, 160.0, 2.0], n, json!({}));
        let plain = block(n1, vec![dye.clone(), cover(n1)], "-x", na, size);
        let covered = block(n1, vec![dye.clone(), cover(n2)], "-x", na, size);
        assert!(IndexSteps::of(&covered).is_some());
        let (mean, diff, se) = paired(&plain, &covered, expected, 1_000_000);
        assert!(
            diff.abs() <= 3.0 * se,
            "{n1}/{n2}: expected ratio {expected}, measured {} ± {}",
            expected + diff / mean,
            se / mean
        );
        // the check can fail: the ratio is far from 1 in SE
        assert!((1.0 - expected) * mean > 20.0 * se, "{expected} {se:e}");
        eprintln!(
            "cover {n1}/{n2} NA {na}: expected {expected:.5}, measured {:.5} ± {:.5}",
            expected + diff / mean,
            se / mean
        );
    }
}

/// A uniform fluorescent layer inside a region of n₂ that spans the block in x and y, seen
/// from the background's n₁ above through the region's top face (eq. (145) with (121)'s
/// étendue): n₁² cos θ₁ dΩ₁ = n₂² cos θ₂ dΩ₂ turns the factor (n₁/n₂)² over the cone
/// outside into ∫ t dΩ₂ over its preimage, sin θ₂ ≤ (n₁/n₂) sin θ_max (the directions
/// past sin θ₂ = 1 are totally reflected from above), so the image over the plain block's
/// is ∫ t dΩ₂ / Ω₁ (the sheet enters the region through the block's face, which lets it in
/// unrefracted whatever the index there (index-matched faces, §24): no step on its row).
fn region_ratio(n1: f64, n2: f64, sin_max: f64) -> f64 {
    let sin2_max = (n1 / n2 * sin_max).min(1.0);
    let th2_max = sin2_max.asin();
    let m = 200_000;
    let mut num = 0.0;
    for i in 0..m {
        let th = (i as f64 + 0.5) / m as f64 * th2_max;
        num += (1.0 - reflectance(n2, n1, th.cos())) * th.sin() * th2_max / m as f64;
    }
    let omega1 = 1.0 - (1.0 - sin_max * sin_max).sqrt();
    num / omega1
}

#[test]
fn a_layer_inside_a_region_of_another_index_is_seen_through_its_face_by_the_etendue() {
    let dye = json!({ "type": "layer", "z_um": 0.0, "thickness_um": 2.0, "dye": "EGFP",
                      "concentration_uM": 1.0 });
    let size = [160.0, 160.0, 16.0];
    // a cleared region (1.45) in water, and a low index (1.1) in a cleared block, where
    // the cone's outer directions find no direction inside that refracts into them
    for (n1, n2, na) in [(1.33, 1.45, 0.8), (1.45, 1.1, 1.1)] {
        let sin_max = na / 1.33;
        let expected = region_ratio(n1, n2, sin_max);
        // down to the block's bottom face, so that no face below the layer reflects back
        let region = |n| clear_box([0.0, 0.0, -3.0], [160.0, 160.0, 10.0], n, json!({}));
        let plain = block(n1, vec![region(n1), dye.clone()], "-x", na, size);
        let inside = block(n1, vec![region(n2), dye.clone()], "-x", na, size);
        assert!(IndexSteps::of(&inside).is_some());
        let (mean, diff, se) = paired(&plain, &inside, expected, 1_000_000);
        eprintln!(
            "region {n2} in {n1}, NA {na}: expected {expected:.5}, measured {:.5} ± {:.5}",
            expected + diff / mean,
            se / mean
        );
        assert!(
            diff.abs() <= 3.0 * se,
            "{n1}/{n2}: expected ratio {expected}, measured {} ± {}",
            expected + diff / mean,
            se / mean
        );
        // without the factor (n₁/n₂)² the ratio would be off by (n₂/n₁)²: many SE
        let off = (n2 / n1) * (n2 / n1) - 1.0;
        assert!(off.abs() * expected * mean > 20.0 * se, "{se:e}");
    }
}

#[test]
fn index_steps_with_a_psf_a_pivot_or_a_bessel_sheet_are_refused_at_their_path() {
    let refused = |sheet: Value, objective_psf: Option<&str>| -> String {
        let mut doc = json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [20, 20, 20],
                          "objects": [{ "type": "sphere", "center_um": [0, 0, 0],
                                        "radius_um": 3, "dye": "EGFP", "concentration_uM": 1.0,
                                        "medium": { "refractive_index": 1.45 } }] },
            "sheet": sheet,
            "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5,
                           "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        });
        if let Some(psf) = objective_psf {
            doc["objective"]["psf"] = json!(psf);
        }
        crate::scene::refusal_of_test_json(&doc)
    };
    let path = "specimen.objects[0].medium.refractive_index";
    let cases = [
        (
            json!({ "thickness_um": 2.0 }),
            Some("scalar"),
            "diffraction PSF",
        ),
        (
            json!({ "thickness_um": 2.0, "pivot_deg": 5.0 }),
            None,
            "pivoted sheet",
        ),
        (
            json!({ "profile": "bessel", "na_outer": 0.3, "na_inner": 0.25 }),
            None,
            "Bessel sheet",
        ),
    ];
    for (sheet, psf, reason) in cases {
        let e = refused(sheet, psf);
        assert!(
            e.contains(path) && e.contains("1.45") && e.contains("1.33") && e.contains(reason),
            "{e}"
        );
    }
}

#[test]
fn images_with_index_steps_do_not_depend_on_the_threads() {
    // a cover, a region and a sphere of other indices: every face kind, reflections drawn
    let dye = json!({ "type": "layer", "z_um": 0.0, "thickness_um": 2.0, "dye": "EGFP",
                      "concentration_uM": 5.0 });
    let scene = block(
        1.33,
        vec![
            clear_box([0.0, 0.0, 4.0], [40.0, 40.0, 2.0], 1.52, json!({})),
            clear_box([-6.0, 0.0, 0.0], [4.0, 40.0, 16.0], 1.45, json!({})),
            dye,
            json!({ "type": "sphere", "center_um": [3, 2, 0], "radius_um": 3, "dye": "EGFP",
                    "concentration_uM": 20.0, "medium": { "refractive_index": 1.4 } }),
        ],
        "-x",
        0.8,
        [40.0, 40.0, 16.0],
    );
    assert!(IndexSteps::of(&scene).is_some());
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap_or_else(|e| panic!("{e}"))
            .install(|| render_section(&scene, 0, &Control::default()))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = (run(1), run(3));
    assert!(a.channels[0].expected_e.iter().any(|&e| e > 0.0));
    assert_eq!(a.channels[0].expected_e, b.channels[0].expected_e);
    assert_eq!(a.channels[0].spectra, b.channels[0].spectra);
}
