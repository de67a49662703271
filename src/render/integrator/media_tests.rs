//! Objects' own media (docs/physics.md §23): the sheet's attenuation and the camera rays'
//! transmittance see each voxel's medium, exactly; a medium equal to the background's
//! changes no byte; the images do not depend on the threads; bad media are refused.

use super::ChannelPass;
use crate::physics::sheet::Propagation;
use crate::render::acquisition::{render_section, Control};
use crate::render::excitation::Excitation;
use crate::render::field::Layout;
use crate::rng::SampleStream;
use crate::scene::{from_test_json, Scene};
use serde_json::{json, Value};

/// A fluorescent layer (one voxel, z ∈ [0, 1]) under a block of background μ_a = 0.01 /µm,
/// the camera above (+z); `extra` objects after the layer.
fn layer_scene(extra: Vec<Value>) -> Scene {
    layer_scene_with(extra, 2.0)
}

/// [`layer_scene`] under a uniform sheet `thickness` µm thick.
fn layer_scene_with(extra: Vec<Value>, thickness: f64) -> Scene {
    let mut objects = vec![json!({ "type": "layer", "z_um": 0.5, "thickness_um": 1.0,
                                   "dye": "EGFP", "concentration_uM": 5.0 })];
    objects.extend(extra);
    from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": [40, 40, 20],
                      "medium": { "absorption_per_um": 0.01 }, "objects": objects },
        "sheet": { "profile": "uniform", "thickness_um": thickness },
        "objective": { "na": 0.3, "immersion_index": 1.33, "magnification": 10, "side": "+z",
                       "pixel_pitch_um": 6.5, "pixels": [16, 16] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.5] }, "sampling": { "samples_per_pixel": 4 }
    }))
}

/// A slab of absorbing medium without dye over z ∈ [4, 8], spanning the block in x and y,
/// between the layer and the objective.
fn absorbing_slab(mu_a: f64) -> Value {
    json!({ "type": "box", "center_um": [0, 0, 6], "size_um": [40, 40, 4],
            "dye": "EGFP", "concentration_uM": 0.0,
            "medium": { "absorption_per_um": mu_a } })
}

/// Each sample's value with the box over that without, against exp(−Δμ dz / |ω_z|): the
/// worst relative error over the samples that hit the layer.
fn worst_ratio_error(
    plain: &Scene,
    boxed: &Scene,
    layout: Option<Layout>,
    dmu: f64,
    dz: f64,
) -> f64 {
    let (ch_a, ch_b) = (&plain.channels[0], &boxed.channels[0]);
    let (ea, eb) = (
        Excitation::compute_with(plain, ch_a, 0.5, layout),
        Excitation::compute_with(boxed, ch_b, 0.5, layout),
    );
    // the box holds no dye and lies past the layer: the sheet's emission is the same
    assert_eq!(ea.emitted_total(), eb.emitted_total());
    let pa = ChannelPass::new(plain, ch_a, &ea, plain.focal_z(0));
    let pb = ChannelPass::new(boxed, ch_b, &eb, boxed.focal_z(0));
    let (mut va, mut vb) = (0u64, 0u64);
    let (mut hits, mut worst) = (0, 0.0f64);
    for i in 0..4000u64 {
        let (col, row) = ((i % 16) as u32, ((i / 16) % 16) as u32);
        let (Some(ra), Some(rb)) = (
            pa.draw(col, row, SampleStream::new(i, 7)),
            pb.draw(col, row, SampleStream::new(i, 7)),
        ) else {
            panic!("sample {i} drew no ray")
        };
        assert_eq!((ra.w, ra.b), (rb.w, rb.b));
        let wz = ra.w[2].abs();
        let (a, b) = (pa.evaluate(ra, &mut va), pb.evaluate(rb, &mut vb));
        if a.unfiltered <= 0.0 {
            assert_eq!(b.unfiltered, 0.0);
            continue;
        }
        hits += 1;
        // the ray crosses the box's dz of z at |ω_z|: dz/|ω_z| of Δμ = μ_a − μ_bg more
        let expected = (-dmu * dz / wz).exp();
        worst = worst.max((b.unfiltered / a.unfiltered / expected - 1.0).abs());
    }
    assert!(hits > 1000, "{hits} samples hit the layer");
    worst
}

#[test]
fn an_absorbing_box_dims_each_camera_ray_by_its_own_exp_minus_mu_a_l() {
    // past the sheet's support (z 4–8 µm), walked exactly
    let plain = layer_scene(vec![]);
    let boxed = layer_scene(vec![absorbing_slab(0.06)]);
    assert!(!plain.grid.has_media() && boxed.grid.has_media());
    let worst = worst_ratio_error(&plain, &boxed, None, 0.06 - 0.01, 4.0);
    // exact: both walks sum the same pieces, the box's adds one exponent
    assert!(worst < 1e-12, "worst relative error {worst:e}");
}

#[test]
fn an_absorbing_box_inside_the_sheet_dims_each_ray_exactly_in_both_layouts() {
    // z 1–2 µm, inside a 6 µm sheet's support: the walk through the field's cells sees it
    let slab = json!({ "type": "box", "center_um": [0, 0, 1.5], "size_um": [40, 40, 1],
                       "dye": "EGFP", "concentration_uM": 0.0,
                       "medium": { "absorption_per_um": 0.31 } });
    let plain = layer_scene_with(vec![], 6.0);
    let boxed = layer_scene_with(vec![slab], 6.0);
    for layout in [Layout::Slab, Layout::Bricks] {
        let worst = worst_ratio_error(&plain, &boxed, Some(layout), 0.31 - 0.01, 1.0);
        // the walk's series exponentials (within 2 × 10⁻¹³ each, integrator.rs `thin`)
        assert!(worst < 1e-10, "{layout:?}: worst relative error {worst:e}");
    }
}

#[test]
fn the_sheet_behind_an_absorbing_box_is_attenuated_exactly() {
    // dye everywhere; the box x ∈ [−3, 3] adds 0.1 /µm over its 6 µm without changing the dye
    let scene = |with_box: bool| {
        let mut objects = vec![json!({ "type": "box", "center_um": [0, 0, 0],
            "size_um": [40, 16, 8], "dye": "EGFP", "concentration_uM": 1.0 })];
        if with_box {
            objects.push(
                json!({ "type": "box", "center_um": [0, 0, 0], "size_um": [6, 16, 8],
                "dye": "EGFP", "concentration_uM": 0.0,
                "medium": { "absorption_per_um": 0.11 } }),
            );
        }
        from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [40, 16, 8],
                          "medium": { "absorption_per_um": 0.01 }, "objects": objects },
            "sheet": { "profile": "gaussian", "thickness_um": 3.0, "from": "-x" },
            "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5,
                           "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        }))
    };
    let (a, b) = (scene(false), scene(true));
    let (ea, eb) = (
        Excitation::compute(&a, &a.channels[0], 0.0),
        Excitation::compute(&b, &b.channels[0], 0.0),
    );
    assert_eq!(eb.sheet.propagation, Propagation::PlusX);
    let g = &b.grid;
    let (mut behind, mut before, mut inside) = (0, 0, 0);
    for iz in eb.iz.0..eb.iz.1 {
        for iy in eb.iy.0..eb.iy.1 {
            for ix in 0..g.dims[0] {
                let (Some(ca), Some(cb)) = (ea.field.cell(ix, iy, iz), eb.field.cell(ix, iy, iz))
                else {
                    continue;
                };
                let x0 = g.origin_um[0] + ix as f64 * g.voxel_um;
                let ratio = cb.att as f64 / ca.att as f64;
                if x0 >= 3.0 {
                    // past the box: exp(−Δμ · 6 µm), to the cells' f32
                    assert!(
                        (ratio / (-0.1f64 * 6.0).exp() - 1.0).abs() < 1e-5,
                        "{ix}: {ratio}"
                    );
                    behind += 1;
                } else if x0 < -3.0 {
                    assert_eq!(cb.att, ca.att, "{ix}");
                    assert_eq!(cb.dye, 1);
                    before += 1;
                } else {
                    // inside: the voxel's own μ is the box's, its cell names dye and medium
                    let d = cb.mu_ex as f64 - ca.mu_ex as f64;
                    assert!((d - 0.1).abs() < 1e-6, "{ix}: Δμ {d}");
                    assert_eq!(cb.dye, 2 + 1, "{ix}: medium 1 × (1 dye + 1) + dye 1");
                    let entered = (-(x0 + 3.0) * 0.1f64).exp();
                    assert!((ratio / entered - 1.0).abs() < 1e-5, "{ix}: {ratio}");
                    inside += 1;
                }
            }
        }
    }
    assert!(behind > 100 && before > 100 && inside > 50);
    assert!(eb.emitted_total() < ea.emitted_total());
}

#[test]
fn a_medium_equal_to_the_background_changes_no_byte() {
    let plain = layer_scene(vec![]);
    let same = layer_scene(vec![absorbing_slab(0.01)]);
    assert!(!same.grid.has_media());
    let ctl = Control::default();
    let (a, b) = (
        render_section(&plain, 0, &ctl).unwrap(),
        render_section(&same, 0, &ctl).unwrap(),
    );
    assert!(a.channels[0].expected_e.iter().any(|&e| e > 0.0));
    assert_eq!(a.channels[0].expected_e, b.channels[0].expected_e);
    assert_eq!(a.channels[0].spectra, b.channels[0].spectra);
}

#[test]
fn images_with_object_media_do_not_depend_on_the_threads() {
    let scene = layer_scene(vec![
        absorbing_slab(0.06),
        json!({ "type": "sphere", "center_um": [2, -1, 0.5], "radius_um": 3,
                "dye": "EGFP", "concentration_uM": 20.0,
                "medium": { "absorption_per_um": 0.2 } }),
    ]);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render_section(&scene, 0, &Control::default()).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert!(a.channels[0].expected_e.iter().any(|&e| e > 0.0));
    assert_eq!(a.channels[0].expected_e, b.channels[0].expected_e);
}

#[test]
fn bad_object_media_are_refused_with_their_path_range_and_value() {
    let refused = |object: Value, medium: Value| -> String {
        let doc = json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [20, 20, 20], "medium": medium,
                          "objects": [object] },
            "sheet": { "thickness_um": 2.0 },
            "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5,
                           "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        });
        crate::scene::refusal_of_test_json(&doc)
    };
    let sphere = |medium: Value| {
        json!({ "type": "sphere", "center_um": [0, 0, 0], "radius_um": 3, "dye": "EGFP",
                "concentration_uM": 1.0, "medium": medium })
    };
    let clear = json!({ "multiple_scattering": false });
    let e = refused(sphere(json!({ "refractive_index": 0.9 })), clear.clone());
    assert!(
        e.contains("specimen.objects[0].medium.refractive_index")
            && e.contains("1–3")
            && e.contains("0.9"),
        "{e}"
    );
    let e = refused(sphere(json!({ "absorption_per_um": -0.5 })), clear.clone());
    assert!(
        e.contains("specimen.objects[0].medium.absorption_per_um") && e.contains("-0.5"),
        "{e}"
    );
    let e = refused(sphere(json!({ "anisotropy": 1.5 })), clear.clone());
    assert!(
        e.contains("specimen.objects[0].medium.anisotropy")
            && e.contains("(−1, 1)")
            && e.contains("1.5"),
        "{e}"
    );
    let beads = json!({ "type": "beads", "count": 3, "radius_um": 0.1, "dye": "EGFP",
                        "concentration_uM": 1.0, "medium": { "absorption_per_um": 0.1 } });
    let e = refused(beads, clear);
    assert!(
        e.contains("specimen.objects[0].medium") && e.contains("bead"),
        "{e}"
    );
    // the scattering pass walks the objects' media too: eq. (92)'s estimate takes the
    // largest μ_s and the smallest g over all the media, 200 (1 + 200 · 1) = 4.02 × 10⁴
    // over 20 µm, at the object's path (its g 0.9 alone would give 4.2 × 10³, accepted)
    let e = refused(
        sphere(json!({ "scattering_per_um": 10.0, "anisotropy": 0.0 })),
        json!({ "scattering_per_um": 0.01 }),
    );
    assert!(
        e.contains("specimen.objects[0].medium.scattering_per_um")
            && e.contains("intractable")
            && e.contains("4.020e4"),
        "{e}"
    );
}
