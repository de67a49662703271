//! What a render holds at its peak besides the specimen's grid, bounded before anything is
//! built: the sheet's field of one channel and section (the largest over the stack) and the
//! film of one section (the tiles' sums, every channel's images, the label image and the
//! writers' buffers). The job's memory estimate adds the grid (docs/jobspec.md, "Memory").

use super::field::SheetCell;
use super::film::TILE;
use super::pivot::PivotMap;
use crate::physics::spectrum::N_BINS;
use crate::scene::Channel;
use crate::specimen::grid::{index_range, BRICK};

/// The block a scene's grid will span: its voxel counts, voxel edge and corner.
#[derive(Clone, Copy, Debug)]
pub struct Block {
    pub dims: [usize; 3],
    pub voxel_um: f64,
    pub origin_um: [f64; 3],
}

impl Block {
    fn range(&self, k: usize, p0: f64, p1: f64) -> (usize, usize) {
        index_range(self.origin_um[k], self.voxel_um, self.dims[k], p0, p1)
    }

    fn max_um(&self, k: usize) -> f64 {
        self.origin_um[k] + self.dims[k] as f64 * self.voxel_um
    }
}

/// Most bytes the sheet's field of one channel and section takes over the stack: the slab
/// layout's padded cells over the sheet's support and height (the brick layout is taken only
/// where it is smaller: see `Excitation::compute`), plus the brick table of that slab.
pub fn field_bytes_max(block: &Block, channels: &[Channel], sections_z: &[f64]) -> u64 {
    let mut most = 0u64;
    for ch in channels {
        let sheet = &ch.sheet;
        let half = sheet.max_half_support(block.origin_um[0], block.max_um(0));
        let band = sheet.y_band();
        let iy = block.range(1, band.0, band.1);
        for &z in sections_z {
            let iz = block.range(2, z - half, z + half);
            if iz.0 >= iz.1 || iy.0 >= iy.1 {
                continue;
            }
            let cells =
                (block.dims[0] + 2) as u64 * (iy.1 - iy.0 + 2) as u64 * (iz.1 - iz.0 + 2) as u64;
            let table = [block.dims[0], iy.1 - iy.0, iz.1 - iz.0]
                .iter()
                .map(|&n| n.div_ceil(BRICK) as u64 + 1)
                .product::<u64>()
                * 4;
            let field = cells * std::mem::size_of::<SheetCell>() as u64 + table;
            // a pivoted sheet: its transmittance map over the slab, a layer's μ and sums
            // while it is built, and where a dye saturates the straight sheet's field that
            // settled the μ (docs/physics.md §18)
            let pivot = if sheet.pivot_rad > 0.0 {
                PivotMap::bytes_for(block.dims[0], iy.1 - iy.0, iz.1 - iz.0)
                    + 16 * (block.dims[0] * block.dims[1]) as u64
                    + field
            } else {
                0
            };
            most = most.max(field + pivot);
        }
    }
    most
}

/// Bytes one section's film takes at its peak with `channels` channels of `width`×`height`:
/// per pixel, the tile sums of the channel being rendered (an f64 and its share of the
/// tile's two spectra), every channel's expected image and camera counts (f32 each), the
/// label image (u32), and as much again per channel for the writers' encoded copies. With
/// two sheets, each side's pass keeps its means and errors (f64 each) until the channel's
/// image is made, and each channel keeps a side image (f32) per sheet and its copy.
pub fn film_bytes(width: u32, height: u32, channels: usize, sheets: usize) -> u64 {
    let px = width as u64 * height as u64;
    let tile_px = (TILE * TILE) as u64;
    let spectra_per_px = ((2 * N_BINS * 8) as u64).div_ceil(tile_px);
    let per_channel = 4 + 4 + 8;
    let sides = if sheets > 1 {
        sheets as u64 * (8 + 8) + channels as u64 * sheets as u64 * 8
    } else {
        0
    };
    px * (8 + spectra_per_px + channels as u64 * per_channel + 4 + sides)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::excitation::Excitation;
    use serde_json::json;

    #[test]
    fn the_field_bound_holds_the_field_each_section_builds() {
        for (thickness, from) in [(2.0, "-x"), (6.0, "+x")] {
            let doc = json!({
                "version": 1, "seed": 3,
                "specimen": { "voxel_size_um": 0.5, "size_um": [40, 30, 20],
                    "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [40, 30, 20],
                        "dye": "EGFP", "concentration_uM": 1 }] },
                "sheet": { "profile": "gaussian", "thickness_um": thickness, "from": from },
                "objective": { "na": 0.3, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [16, 16] },
                "channels": [{ "name": "g", "excitation_nm": 488, "photons": 1e12 }],
                "stack": { "z_um": [-9.5, -3.0, 0.0, 7.25, 9.9] },
                "sampling": { "samples_per_pixel": 1 }
            });
            let scene = crate::scene::from_test_json(&doc);
            let g = &scene.grid;
            let block = Block {
                dims: g.dims,
                voxel_um: g.voxel_um,
                origin_um: g.origin_um,
            };
            let bound = field_bytes_max(&block, &scene.channels, &scene.sections_z);
            let mut largest = 0;
            for &z in &scene.sections_z {
                let exc = Excitation::compute(&scene, &scene.channels[0], z);
                largest = largest.max(exc.field.memory_bytes() as u64);
            }
            assert!(largest > 0 && largest <= bound, "{largest} > {bound}");
            // a bound, not a guess: within a factor of two of the largest field
            assert!(bound < 2 * largest + 4096, "{bound} vs {largest}");
        }
    }
}
