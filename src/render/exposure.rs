//! The exposures of one channel in one section (docs/physics.md §17): the sheets that light
//! it, one after the other or at once, and their excitation fields. Two sides lit at once
//! are two fields whose voxels saturate and bleach under both sides' fluence (eq. (81)).

use super::excitation::Excitation;
use crate::physics::photophysics::VoxelExposure;
use crate::physics::sheet::{Fusion, Sheet, Sides};
use crate::scene::{Channel, Scene};
use std::collections::{HashMap, HashSet};

/// What one exposure of a channel lights.
#[derive(Clone, Debug, PartialEq)]
pub enum Exposure {
    /// One sheet.
    One(Sheet),
    /// The channel's sheet and its reverse at once.
    Both,
}

/// The exposures channel `ch` takes in each section, in acquisition order: one sheet; both
/// sides at once; or, fused afterwards, the side entering at −x and then the one at +x.
pub fn exposures(scene: &Scene, ch: &Channel) -> Vec<Exposure> {
    match scene.sheet.sides {
        Sides::One => vec![Exposure::One(ch.sheet.clone())],
        Sides::Both(Fusion::Simultaneous) => vec![Exposure::Both],
        Sides::Both(_) => vec![
            Exposure::One(ch.sheet.clone()),
            Exposure::One(ch.sheet.reversed()),
        ],
    }
}

/// The excitation fields of exposure `e` of channel `ch` at z_s, and (with bleaching) the
/// survival it leaves in each voxel it reached.
///
/// Both sides at once with linear dyes are two independent fields: the emission is linear
/// in E₊ + E₋. Where a dye saturates or bleaches, each voxel's response depends on the sum,
/// so the fields are settled against each other: the −x side alone, the +x side beside it,
/// the −x side again beside that (eq. (81)); the survival is the last field's, whose
/// voxels saw both sides.
///
/// With `scattered`, the multiple-scattering pass's fluence per dye voxel (all the
/// exposure's sides together), every voxel's saturation and bleaching see it beside the
/// sheet's (eq. (136)), and the dye voxels it reached outside the sheet's field bleach
/// under it alone.
pub fn fields(
    scene: &Scene,
    ch: &Channel,
    e: Exposure,
    z_s: f64,
    scattered: Option<&HashMap<usize, f64>>,
) -> (Vec<Excitation>, Vec<(usize, f64)>) {
    let (excs, mut survival) = fields_of(scene, ch, e, z_s, scattered);
    if let (Some(m), true) = (scattered, scene.bleaching) {
        let seen: HashSet<usize> = survival.iter().map(|&(slot, _)| slot).collect();
        let mut only: Vec<(usize, f64)> = Vec::new();
        for (&slot, &f_s) in m {
            if seen.contains(&slot) {
                continue;
            }
            let dye = (scene.grid.raw_at(slot).0 >> 24) as usize;
            if dye == 0 {
                continue;
            }
            let photo = scene.photophysics(ch, dye - 1);
            if photo.bleaching_yield > 0.0 {
                let sigma = scene.dyes[dye - 1].sigma(ch.lambda_ex_nm);
                only.push((slot, VoxelExposure::at(sigma, f_s, &photo).survival));
            }
        }
        only.sort_by_key(|&(slot, _)| slot);
        survival.append(&mut only);
    }
    (excs, survival)
}

/// [`fields`] over the sheet's voxels.
fn fields_of(
    scene: &Scene,
    ch: &Channel,
    e: Exposure,
    z_s: f64,
    scattered: Option<&HashMap<usize, f64>>,
) -> (Vec<Excitation>, Vec<(usize, f64)>) {
    let side = |sheet: Sheet, other: Option<&Excitation>| {
        Excitation::compute_side(scene, ch, sheet, z_s, other, scattered, None)
    };
    match e {
        Exposure::One(sheet) => {
            let mut f = side(sheet, None);
            let survival = std::mem::take(&mut f.survival);
            (vec![f], survival)
        }
        Exposure::Both => {
            let (a, b) = (ch.sheet.clone(), ch.sheet.reversed());
            let linear = is_linear(scene, ch);
            let (mut fa, mut fb) = if linear {
                (side(a, None), side(b, None))
            } else {
                let fb = side(b, Some(&side(a.clone(), None)));
                (side(a, Some(&fb)), fb)
            };
            let survival = std::mem::take(&mut fa.survival);
            fb.survival.clear();
            (vec![fa, fb], survival)
        }
    }
}

/// The sheets exposure `e` of channel `ch` lights, in the order [`fields`] returns their
/// fields.
pub fn sheets(ch: &Channel, e: &Exposure) -> Vec<Sheet> {
    match e {
        Exposure::One(sheet) => vec![sheet.clone()],
        Exposure::Both => vec![ch.sheet.clone(), ch.sheet.reversed()],
    }
}

/// Whether every dye's emission under `ch` is linear in the fluence (no saturation, no
/// bleaching).
pub fn is_linear(scene: &Scene, ch: &Channel) -> bool {
    (0..scene.dyes.len()).all(|d| scene.photophysics(ch, d).is_linear())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cube(from: &str, photons: f64, exposure_s: f64) -> Scene {
        crate::scene::from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [20, 20, 20],
                          "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 10, 10],
                                        "dye": "EGFP", "concentration_uM": 5000 }] },
            "sheet": { "thickness_um": 4, "from": from },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": photons }],
            "exposure_s": exposure_s,
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        }))
    }

    #[test]
    fn both_sides_at_once_emit_what_the_two_sides_emit_alone_while_nothing_saturates() {
        // 1e12 photons over 100 s: about 1e-8 excitations per molecule per lifetime, so the
        // saturation of eq. (68) changes the totals by ~1e-8, below the tolerance
        let (both, left, right) = (
            cube("both", 1e12, 100.0),
            cube("-x", 1e12, 100.0),
            cube("+x", 1e12, 100.0),
        );
        let total = |s: &Scene| -> f64 {
            let ch = &s.channels[0];
            exposures(s, ch)
                .into_iter()
                .flat_map(|e| fields(s, ch, e, 0.0, None).0)
                .map(|f| f.emitted_total())
                .sum()
        };
        let (b, l, r) = (total(&both), total(&left), total(&right));
        assert!((b / (l + r) - 1.0).abs() < 1e-6, "{b} {l} {r}");
    }

    #[test]
    fn saturation_under_both_sides_at_once_is_stronger_than_under_either() {
        // 1e15 photons in 1 ns: far past saturation, where each voxel's emission depends
        // on the fluence of both sides together
        let (both, left, right) = (
            cube("both", 1e15, 1e-9),
            cube("-x", 1e15, 1e-9),
            cube("+x", 1e15, 1e-9),
        );
        let one = |s: &Scene| -> f64 {
            let ch = &s.channels[0];
            fields(s, ch, exposures(s, ch)[0].clone(), 0.0, None)
                .0
                .iter()
                .map(|f| f.emitted_total())
                .sum()
        };
        let (b, l, r) = (one(&both), one(&left), one(&right));
        assert!(b < 0.95 * (l + r), "{b} {l} {r}");
        assert!(b > l.max(r), "{b} {l} {r}");
    }
}
