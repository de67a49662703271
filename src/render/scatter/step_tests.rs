//! The pass's walk and next-event estimation through index steps inside the block
//! (docs/physics.md §24, eqs. (138)–(143)): estimates against the escapes they predict,
//! a clear slab's transmittance against eq. (139), the budget, and the walk's draws where
//! every index is the same.

use super::tests::{next_event_estimates_match_escapes, op_of_block};
use super::walk::{Fate, LegOptics, MediumOptics, Walker};
use super::{scatter, Control, Excitation, Total};
use crate::physics::boundary::Faces;
use crate::rng::SampleStream;
use glam::DVec3;
use serde_json::json;

/// A 60 µm block of index 1.33 (scattering 0.04 /µm, g 0.8) holding, about the point
/// (4, −3, 2) µm, a dyed 16 µm box of index 1.45 (μ_s 0.1, μ_a 0.01, g 0.3) under a 6 µm
/// slab of index 1.38 (μ_s 0.02, μ_a 0.02, g 0.95) that stops 5 µm short of the sides.
fn stepped_scene() -> crate::scene::Scene {
    crate::scene::from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": [60, 60, 60],
            "medium": { "scattering_per_um": 0.04, "absorption_per_um": 0.002,
                        "anisotropy": 0.8, "refractive_index": 1.33 },
            "objects": [
                { "type": "box", "center_um": [4, -3, 2], "size_um": [16, 16, 16],
                  "dye": "EGFP", "concentration_uM": 50,
                  "medium": { "scattering_per_um": 0.1, "absorption_per_um": 0.01,
                              "anisotropy": 0.3, "refractive_index": 1.45 } },
                { "type": "box", "center_um": [0, 0, 16], "size_um": [50, 50, 6],
                  "dye": "EGFP", "concentration_uM": 0,
                  "medium": { "scattering_per_um": 0.02, "absorption_per_um": 0.02,
                              "anisotropy": 0.95, "refractive_index": 1.38 } }
            ] },
        "sheet": { "profile": "uniform", "thickness_um": 6 },
        "objective": { "na": 0.8, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [200, 200] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": 1000 }
    }))
}

const BOX: MediumOptics = MediumOptics {
    mu_a: 0.01,
    mu_s: 0.1,
    g: 0.3,
};
const SLAB: MediumOptics = MediumOptics {
    mu_a: 0.02,
    mu_s: 0.02,
    g: 0.95,
};

#[test]
fn through_index_steps_next_event_estimates_equal_the_escapes_they_predict() {
    // the point inside the box of 1.45: every direction out crosses its faces and, upward,
    // the slab's, reflected or refracted at each (eq. (138)); estimation draws from the
    // mixture of eq. (141) and traces each direction through the same steps, so what it
    // sends to the sensor equals in expectation what the walked photons bring there, with
    // index-matched faces and with the block's faces refracting into air (eq. (123))
    let scene = stepped_scene();
    let steps = scene.refractive_indices();
    assert_eq!(steps.as_deref(), Some(&[1.33, 1.45, 1.38][..]));
    let media = [BOX, SLAB];
    let op = op_of_block(&media);
    next_event_estimates_match_escapes(&scene, &op, None, &mut |_| {});
    next_event_estimates_match_escapes(&scene, &op, Faces::between(1.33, 1.0), &mut |_| {});
}

#[test]
fn a_clear_slab_of_another_index_transmits_one_minus_r_over_one_plus_r() {
    // light at normal incidence on a clear 10 µm slab of index 1.5 in a clear block of
    // index 1: each face reflects R = (0.5/2.5)² and the incoherent multiple reflections
    // transmit (1 − R)/(1 + R) of it (eq. (139)), the rest leaving back through the entry
    // face; each photon is all transmitted or all reflected, so the binomial standard
    // error bounds the estimate (4 SE)
    let scene = crate::scene::from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": [30, 40, 40],
            "medium": { "refractive_index": 1.0 },
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 40, 40],
                          "dye": "EGFP", "concentration_uM": 0,
                          "medium": { "refractive_index": 1.5 } },
                        { "type": "box", "center_um": [10, 18, 18], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1 }] },
        "sheet": { "profile": "uniform", "thickness_um": 6 },
        "objective": { "na": 0.8, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [20, 20] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    }));
    let g = &scene.grid;
    let steps = scene.refractive_indices();
    let media = [MediumOptics::default()];
    let op = LegOptics {
        mu_a: 0.0,
        mu_s: 0.0,
        g: 0.0,
        sigma_per_um: &[0.0],
        media: &media,
    };
    let mut walker = Walker::new(g, &[]).with_steps(steps.as_deref());
    let n = 100_000;
    let (mut back, mut through) = (Total::default(), Total::default());
    for i in 0..n {
        let mut st = SampleStream::new(3, i);
        let fate = walker.walk(
            &op,
            DVec3::new(g.origin_um[0], 0.3, -0.2),
            DVec3::X,
            1.0,
            &|_| 1.0,
            &mut st,
            &mut Vec::new(),
            &mut Vec::new(),
        );
        let total: f64 = fate.escaped.iter().sum();
        assert_eq!(total, 1.0, "photon {i} kept its weight: {fate:?}");
        back.add(fate.escaped[0]);
        through.add(fate.escaped[1]);
    }
    let r = (0.5f64 / 2.5).powi(2);
    let want = (1.0 - r) / (1.0 + r);
    let t = through.sum / n as f64;
    let se = (want * (1.0 - want) / n as f64).sqrt();
    assert!((t - want).abs() <= 4.0 * se, "T {t} vs {want} (SE {se})");
    assert!(((back.sum + through.sum) / n as f64 - 1.0).abs() < 1e-12);
}

#[test]
fn through_index_steps_the_sheet_photons_are_all_accounted_for_on_any_threads() {
    // reflections and refractions move weight, never make or lose it: the uniform sheet's
    // photons add up to what entered exactly, the Gaussian's in expectation (eq. (92));
    // and the images and budget do not depend on the threads
    for (profile, exact) in [("uniform", true), ("gaussian", false)] {
        let scene = stepped_block(profile);
        assert!(scene.has_index_steps());
        let exc = Excitation::compute(&scene, &scene.channels[0], 0.0);
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap_or_else(|e| panic!("{e}"))
                .install(|| scatter(&scene, 0, 0, &exc, &Control::default()))
                .unwrap_or_else(|e| panic!("{e}"))
        };
        let (a, b) = (run(1), run(3));
        assert_eq!(a.excitation, b.excitation);
        assert_eq!(a.emission, b.emission);
        assert_eq!(a.budget, b.budget);
        let bud = a.budget;
        let inj = bud.injected.sum;
        let u = bud.unaccounted;
        if exact {
            assert!(u.sum.abs() < 1e-9 * inj, "{profile}: {u:?} of {inj}");
        } else {
            assert!(
                u.sum.abs() <= 4.0 * u.standard_error(bud.photons),
                "{profile}: {u:?} of {inj}"
            );
        }
        assert!(bud.dyes_scattered.sum > 0.0 && bud.escaped[0].sum > 0.0);
        assert!(a.emission.iter().sum::<f64>() > 0.0);
    }
}

/// [`block_with`]'s budget scene (a 30 µm dyed box in a 60 µm scattering block) with the
/// box's voxels in a medium of index 1.45 in the background's 1.33, lit by `profile`.
fn stepped_block(profile: &str) -> crate::scene::Scene {
    crate::scene::from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": [60, 60, 60],
                      "medium": { "scattering_per_um": 0.03, "absorption_per_um": 0.001,
                                  "refractive_index": 1.33 },
                      "objects": [{ "type": "box", "center_um": [5, 0, 0], "size_um": [30, 30, 30],
                                    "dye": "EGFP", "concentration_uM": 50,
                                    "medium": { "refractive_index": 1.45 } }] },
        "sheet": { "profile": profile, "thickness_um": 6 },
        "objective": { "na": 0.8, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [200, 200] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": 20_000 }
    }))
}

#[test]
fn where_every_index_is_the_same_the_walk_draws_as_without_steps() {
    // the step machinery with one index throughout never stops a leg: the walk through
    // objects' media takes the same numbers and gives the same fates, bit for bit, as the
    // walk without it (what a job without index steps runs)
    let scene = stepped_scene();
    let g = &scene.grid;
    let media = [BOX, SLAB];
    let op = op_of_block(&media);
    let phi = [0.6];
    let same = [1.33; 3];
    let mut plain = Walker::new(g, &phi);
    let mut stepped = Walker::new(g, &phi).with_steps(Some(&same));
    for i in 0..2000 {
        let run = |w: &mut Walker| -> (Fate, usize, usize, f64) {
            let mut st = SampleStream::new(17, i);
            let (mut em, mut vx) = (Vec::new(), Vec::new());
            let f = w.walk(
                &op,
                DVec3::new(-30.0, 1.0, 2.0),
                DVec3::X,
                1.0,
                &|_| 1.0,
                &mut st,
                &mut em,
                &mut vx,
            );
            (f, em.len(), vx.len(), st.uniform())
        };
        assert_eq!(run(&mut plain), run(&mut stepped), "photon {i}");
    }
}
