//! The pass's walk and next-event estimation through objects' own media (docs/physics.md
//! §23, eqs. (129)–(130)): what estimation sends to the sensor from a point inside a box
//! of another medium equals, in expectation, the escapes it predicts.

use super::tests::{next_event_estimates_match_escapes, op_of_block};
use super::walk::{MediumOptics, Vertex};
use serde_json::json;

#[test]
fn from_inside_a_box_of_another_medium_next_event_estimates_equal_the_escapes_they_predict() {
    // a point in a dyed box of a strongly scattering, weakly forward medium, under a slab
    // of a clear-ish absorbing medium without dye, in a forward-scattering background:
    // free paths, absorption, the turns and the estimates' transmittance all change medium
    // on the way out (medium indices 1 and 2, in object order)
    let box_medium = MediumOptics {
        mu_a: 0.01,
        mu_s: 0.1,
        g: 0.3,
    };
    let slab_medium = MediumOptics {
        mu_a: 0.02,
        mu_s: 0.02,
        g: 0.95,
    };
    let scene = crate::scene::from_test_json(&json!({
        "version": 1,
        "specimen": { "voxel_size_um": 1.0, "size_um": [60, 60, 60],
            "medium": { "scattering_per_um": 0.04, "absorption_per_um": 0.002, "anisotropy": 0.8 },
            "objects": [
                { "type": "box", "center_um": [4, -3, 2], "size_um": [16, 16, 16],
                  "dye": "EGFP", "concentration_uM": 50,
                  "medium": { "scattering_per_um": box_medium.mu_s,
                              "absorption_per_um": box_medium.mu_a, "anisotropy": box_medium.g } },
                { "type": "box", "center_um": [0, 0, 16], "size_um": [60, 60, 6],
                  "dye": "EGFP", "concentration_uM": 0,
                  "medium": { "scattering_per_um": slab_medium.mu_s,
                              "absorption_per_um": slab_medium.mu_a, "anisotropy": slab_medium.g } }
            ] },
        "sheet": { "profile": "uniform", "thickness_um": 6 },
        "objective": { "na": 0.8, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [200, 200] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": 1000 }
    }));
    let g = &scene.grid;
    assert!(g.has_media(), "the boxes' media are in the grid");
    // the box's medium around the point, the slab's above it
    let voxel = |p: [f64; 3]| p.map(|c| (c + 30.0) as usize);
    let [x, y, z] = voxel([4.0, -3.0, 2.0]);
    assert_eq!(g.medium(x, y, z), 1);
    let [x, y, z] = voxel([0.0, 0.0, 16.0]);
    assert_eq!(g.medium(x, y, z), 2);
    let media = [box_medium, slab_medium];
    let op = op_of_block(&media);
    // each turn takes the g of the medium it happens in
    let mut turned_in = [0u64; 3];
    let mut count = |v: &Vertex| {
        let k = [op.g, box_medium.g, slab_medium.g]
            .iter()
            .position(|&gk| gk == v.g)
            .unwrap_or_else(|| panic!("a vertex with g {}", v.g));
        turned_in[k] += 1;
    };
    next_event_estimates_match_escapes(&scene, &op, None, &mut count);
    assert!(
        turned_in.iter().all(|&t| t > 1000),
        "scatterings in the background, the box, the slab: {turned_in:?}"
    );
}
