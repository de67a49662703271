//! Solid voxelization of a placed mesh by its generalized winding number.
//!
//! Voxels farther than half a voxel diagonal from the surface are inside or outside by w at
//! their centre; closer ones get coverage ½ − D / v from the signed distance D at their
//! centre (exact for faces aligned with the axes; for any flat face the error is odd in D, so
//! volumes stay unbiased). A mesh is refused when it is too open to have an inside: no voxel
//! inside, or over 2 % of the voxels away from the surface with ¼ < |w| < ¾.

use super::bvh::Bvh;
use super::{MeshError, TriMesh};
use crate::specimen::grid::Grid;
use crate::specimen::neuron::Lattice;
use crate::specimen::shapes::{self, Fill};
use glam::DVec3;

/// One z slice's (voxel, coverage) list, voxels off the surface with an ambiguous winding
/// number, and voxels off the surface inside.
type Slice = (Vec<([usize; 3], f64)>, usize, usize);

/// Solid-voxelizes a placed mesh into `g` (see the module doc); returns the covered volume
/// inside the block, µm³.
pub fn fill(g: &mut Grid, m: &TriMesh, fill: Fill, _salt: u64) -> Result<f64, MeshError> {
    use rayon::prelude::*;
    let bvh = Bvh::new(m);
    let lat = Lattice::of(g);
    let v = lat.voxel;
    let h = v * 3f64.sqrt() / 2.0;
    let (lo, hi) = bvh.bounds();
    let r = [0, 1, 2].map(|k| lat.range(k, lo[k] - h, hi[k] + h));
    // per z slice in parallel: (voxel, coverage), and the counts of off-surface voxels
    // with an ambiguous winding number and inside
    let slices: Vec<Slice> = (r[2].0..r[2].1)
        .into_par_iter()
        .map(|iz| {
            let mut out = Vec::new();
            let (mut ambiguous, mut off_surface_inside) = (0, 0);
            for iy in r[1].0..r[1].1 {
                for ix in r[0].0..r[0].1 {
                    let c = DVec3::new(
                        lat.origin[0] + (ix as f64 + 0.5) * v,
                        lat.origin[1] + (iy as f64 + 0.5) * v,
                        lat.origin[2] + (iz as f64 + 0.5) * v,
                    );
                    let w = bvh.winding(c).abs();
                    let inside = w > 0.5;
                    let d = bvh.distance(c, h);
                    let cov = if d >= h {
                        if (0.25..0.75).contains(&w) {
                            ambiguous += 1;
                        }
                        if inside {
                            off_surface_inside += 1;
                        }
                        if inside {
                            1.0
                        } else {
                            0.0
                        }
                    } else {
                        let sd = if inside { -d } else { d };
                        (0.5 - sd / v).clamp(0.0, 1.0)
                    };
                    if cov > 0.0 {
                        out.push(([ix, iy, iz], cov));
                    }
                }
            }
            (out, ambiguous, off_surface_inside)
        })
        .collect();
    let ambiguous: usize = slices.iter().map(|s| s.1).sum();
    let inside: usize = slices.iter().map(|s| s.2).sum();
    let (boundary_edges, edges) = m.boundary_edges();
    let frac = ambiguous as f64 / (ambiguous + inside).max(1) as f64;
    let covered: usize = slices.iter().map(|s| s.0.len()).sum();
    if boundary_edges > 0 && (frac > 0.02 || covered == 0) {
        return Err(MeshError::NotClosed {
            boundary_edges,
            edges,
            ambiguous_percent: 100.0 * frac,
        });
    }
    let mut covered = 0.0;
    for (list, _, _) in slices {
        for (i, cov) in list {
            shapes::write(g, i, fill, cov);
            covered += cov;
        }
    }
    Ok(covered * v * v * v)
}
