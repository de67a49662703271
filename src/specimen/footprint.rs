//! How many of the grid's bricks a specimen can occupy, from its spec alone (no file read, no
//! voxel filled): each object's bounding box in bricks, summed and capped at the block. The
//! memory estimate of a job (docs/jobspec.md, "Memory") rests on it.

use super::grid::{index_range, BRICK};
use crate::spec::{ObjectSpec, SpecimenSpec};

/// Bricks the objects can occupy at most, and whether every object's extent was known from
/// the spec (objects read from files — SWC, tissue, meshes, volumes — count as the whole
/// block until they are read).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub bricks_at_most: u64,
    /// Bricks some one object is sure to occupy: those wholly inside a box, a sphere's
    /// inscribed cube or a layer (the largest such count: objects may overlap).
    pub bricks_at_least: u64,
    pub from_spec_alone: bool,
}

/// The block's corner and far corner, µm.
fn block_of(spec: &SpecimenSpec) -> ([f64; 3], [f64; 3]) {
    let origin = super::block_origin(spec);
    let dims = super::grid_dims(spec.size_um, spec.voxel_size_um);
    let far = [0, 1, 2].map(|k| origin[k] + dims[k] as f64 * spec.voxel_size_um);
    (origin, far)
}

/// Bricks of the box [lo, hi] that lie in the block.
fn bricks_in(spec: &SpecimenSpec, lo: [f64; 3], hi: [f64; 3]) -> u64 {
    let (origin, _) = block_of(spec);
    let dims = super::grid_dims(spec.size_um, spec.voxel_size_um);
    (0..3)
        .map(|k| {
            let (a, b) = index_range(origin[k], spec.voxel_size_um, dims[k], lo[k], hi[k]);
            if b <= a {
                0
            } else {
                (b - 1) / BRICK - a / BRICK + 1
            }
        })
        .map(|n| n as u64)
        .product()
}

/// Bricks lying wholly inside the box [lo, hi] (and inside the block).
fn bricks_within(spec: &SpecimenSpec, lo: [f64; 3], hi: [f64; 3]) -> u64 {
    let (origin, _) = block_of(spec);
    let dims = super::grid_dims(spec.size_um, spec.voxel_size_um);
    let edge = BRICK as f64 * spec.voxel_size_um;
    (0..3)
        .map(|k| {
            // brick b spans [origin + b·edge, origin + (b+1)·edge], clipped to the block
            let n = dims[k].div_ceil(BRICK);
            (0..n)
                .filter(|&b| {
                    let a = origin[k] + b as f64 * edge;
                    let z = (a + edge).min(origin[k] + dims[k] as f64 * spec.voxel_size_um);
                    a >= lo[k] && z <= hi[k]
                })
                .count() as u64
        })
        .product()
}

/// The bricks a specimen's objects can occupy (see [`Footprint`]).
pub fn footprint(spec: &SpecimenSpec) -> Footprint {
    let dims = super::grid_dims(spec.size_um, spec.voxel_size_um);
    let total: u64 = dims.iter().map(|&d| d.div_ceil(BRICK) as u64).product();
    let (lo_b, hi_b) = block_of(spec);
    let around = |c: [f64; 3], r: [f64; 3]| {
        bricks_in(
            spec,
            [0, 1, 2].map(|k| c[k] - r[k]),
            [0, 1, 2].map(|k| c[k] + r[k]),
        )
    };
    let region = |r: &Option<[[f64; 3]; 2]>, pad: f64| match r {
        Some([a, b]) => bricks_in(spec, a.map(|v| v - pad), b.map(|v| v + pad)),
        None => total,
    };
    let mut sum = 0u64;
    let mut known = true;
    let mut least = 0u64;
    for o in &spec.objects {
        let sure = match o {
            ObjectSpec::Box {
                center_um, size_um, ..
            } => bricks_within(
                spec,
                [0, 1, 2].map(|k| center_um[k] - size_um[k] / 2.0),
                [0, 1, 2].map(|k| center_um[k] + size_um[k] / 2.0),
            ),
            ObjectSpec::Sphere {
                center_um,
                radius_um,
                ..
            } => {
                let h = radius_um / 3f64.sqrt();
                bricks_within(spec, center_um.map(|c| c - h), center_um.map(|c| c + h))
            }
            ObjectSpec::Layer {
                z_um, thickness_um, ..
            } => bricks_within(
                spec,
                [lo_b[0], lo_b[1], z_um - thickness_um / 2.0],
                [hi_b[0], hi_b[1], z_um + thickness_um / 2.0],
            ),
            _ => 0,
        };
        // an object without dye or concentration fills nothing
        let (_, concentration, _) = o.fluor();
        if concentration > 0.0 {
            least = least.max(sure);
        }
        let n = match o {
            ObjectSpec::Box {
                center_um, size_um, ..
            } => around(*center_um, size_um.map(|s| s / 2.0)),
            ObjectSpec::Sphere {
                center_um,
                radius_um,
                ..
            } => around(*center_um, [*radius_um; 3]),
            ObjectSpec::Layer {
                z_um, thickness_um, ..
            } => bricks_in(
                spec,
                [lo_b[0], lo_b[1], z_um - thickness_um / 2.0],
                [hi_b[0], hi_b[1], z_um + thickness_um / 2.0],
            ),
            ObjectSpec::Beads {
                count,
                radius_um,
                region_um,
                positions_um,
                ..
            } => match positions_um {
                Some(ps) => ps.iter().map(|p| around(*p, [*radius_um; 3])).sum(),
                None => {
                    // a bead touches at most this many bricks along each axis
                    let per_axis =
                        (2.0 * radius_um / (BRICK as f64 * spec.voxel_size_um)).ceil() as u64 + 1;
                    (*count as u64 * per_axis.pow(3)).min(region(region_um, *radius_um))
                }
            },
            ObjectSpec::ProceduralNeurons {
                region_um,
                arbor_radius_um,
                axon_length_um,
                soma_radius_um,
                ..
            } => region(
                region_um,
                arbor_radius_um.max(*axon_length_um).max(*soma_radius_um),
            ),
            ObjectSpec::Swc { .. }
            | ObjectSpec::Tissue { .. }
            | ObjectSpec::Mesh { .. }
            | ObjectSpec::Volume { .. } => {
                known = false;
                total
            }
        };
        sum = sum.saturating_add(n);
    }
    Footprint {
        bricks_at_most: sum.min(total),
        bricks_at_least: least.min(total),
        from_spec_alone: known,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(objects: serde_json::Value) -> SpecimenSpec {
        let doc = serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [64, 64, 64], "objects": objects },
            "sheet": { "profile": "uniform", "thickness_um": 3 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        });
        crate::spec::load(&doc.to_string(), &crate::spec::Limits::default())
            .unwrap_or_else(|e| panic!("{e}"))
            .specimen
    }

    #[test]
    fn a_box_occupies_the_bricks_its_corners_span_and_no_more() {
        // 64³ block at 1 µm from −32: bricks of 8 µm; a 10 µm box at the centre spans
        // [−5, 5] → voxels 27..37 → bricks 3..4 on each axis: 2³
        let s = spec(serde_json::json!([{ "type": "box", "center_um": [0, 0, 0],
            "size_um": [10, 10, 10], "dye": "EGFP", "concentration_uM": 1 }]));
        assert_eq!(
            footprint(&s),
            Footprint {
                bricks_at_most: 8,
                bricks_at_least: 0,
                from_spec_alone: true
            }
        );
        // the footprint bounds what the build allocates
        let g = crate::specimen::build_specimen(
            &s,
            1,
            &|_| Some(1),
            &crate::files::DataDir::confined("."),
        )
        .map(|(g, _)| g)
        .unwrap_or_else(|e| panic!("{e:?}"));
        assert!(g.bricks_present() as u64 <= 8, "{}", g.bricks_present());
        // a 20 µm box from −10 holds the bricks from −8 to 8: 2³ for sure, 4³ at most
        let s = spec(serde_json::json!([{ "type": "box", "center_um": [0, 0, 0],
            "size_um": [20, 20, 20], "dye": "EGFP", "concentration_uM": 1 }]));
        let f = footprint(&s);
        assert_eq!((f.bricks_at_least, f.bricks_at_most), (8, 64));
    }

    #[test]
    fn objects_from_files_count_as_the_whole_block_and_the_sum_is_capped_by_it() {
        let s = spec(serde_json::json!([
            { "type": "mesh", "file": "m.obj", "dye": "EGFP", "concentration_uM": 1 },
            { "type": "layer", "z_um": 0, "thickness_um": 4, "dye": "EGFP", "concentration_uM": 1 }
        ]));
        assert_eq!(
            footprint(&s),
            Footprint {
                bricks_at_most: 512,
                // the layer's 4 µm lie inside one brick row of 8 µm: none wholly inside
                bricks_at_least: 0,
                from_spec_alone: false
            }
        );
    }
}
