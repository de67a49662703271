//! Procedural objects voxelized into the annotated grid: box, sphere, sub-resolution bead
//! field, thin layer. A voxel partly covered gets the concentration times the covered
//! fraction, so the number of molecules (and the emitted energy) is that of the exact shape.
//! A voxel holds one dye: where objects overlap, the later one takes a voxel it covers at
//! least half of (or one that is empty). A voxel holds one medium too (docs/physics.md §23):
//! an object with its own medium gives it to every voxel it covers at least half of, the
//! later object over the earlier; an object without one leaves the medium as it is.

use super::grid::{Grid, Voxel};
use crate::rng::hash_uniforms;

/// What an object writes: dye index, concentration (µM), label and medium index (0 = it
/// carries none).
#[derive(Clone, Copy, Debug)]
pub struct Fill {
    pub dye: u8,
    pub concentration: f64,
    pub label: u32,
    pub medium: u8,
}

/// Sub-samples per axis used to estimate partial coverage of boundary voxels.
const SUPERSAMPLE: usize = 6;

fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Writes `fill` × `coverage` into voxel `i` under the overlap rule (module doc).
pub(crate) fn write(g: &mut Grid, i: [usize; 3], fill: Fill, coverage: f64) {
    if fill.medium != 0 && coverage >= 0.5 {
        g.set_medium(i[0], i[1], i[2], fill.medium);
    }
    if coverage <= 0.0 || fill.concentration <= 0.0 {
        return;
    }
    let old = g.get(i[0], i[1], i[2]);
    if old.dye == 0 || coverage >= 0.5 {
        g.set(
            i[0],
            i[1],
            i[2],
            Voxel {
                dye: fill.dye,
                concentration: (fill.concentration * coverage) as f32,
                label: fill.label,
            },
        );
    }
}

/// Axis-aligned box: coverage is the exact product of the per-axis overlaps.
pub fn fill_box(g: &mut Grid, center: [f64; 3], size: [f64; 3], fill: Fill) {
    let lo = [0, 1, 2].map(|k| center[k] - size[k] / 2.0);
    let hi = [0, 1, 2].map(|k| center[k] + size[k] / 2.0);
    let r = [0, 1, 2].map(|k| g.index_range(k, lo[k], hi[k]));
    let v = g.voxel_um;
    for iz in r[2].0..r[2].1 {
        if g.over_budget() {
            return; // the build reports it (Grid::with_budget)
        }
        for iy in r[1].0..r[1].1 {
            for ix in r[0].0..r[0].1 {
                let i = [ix, iy, iz];
                let cov: f64 = (0..3)
                    .map(|k| {
                        let a = g.origin_um[k] + i[k] as f64 * v;
                        overlap(a, a + v, lo[k], hi[k]) / v
                    })
                    .product();
                write(g, i, fill, cov);
            }
        }
    }
}

/// Sphere: voxels wholly inside or outside are decided by distance; boundary voxels are
/// sub-sampled on a 6³ lattice.
pub fn fill_sphere(g: &mut Grid, center: [f64; 3], radius: f64, fill: Fill) {
    let r = [0, 1, 2].map(|k| g.index_range(k, center[k] - radius, center[k] + radius));
    let v = g.voxel_um;
    let half_diag = v * 3f64.sqrt() / 2.0;
    for iz in r[2].0..r[2].1 {
        if g.over_budget() {
            return; // the build reports it (Grid::with_budget)
        }
        for iy in r[1].0..r[1].1 {
            for ix in r[0].0..r[0].1 {
                let c = g.voxel_center([ix, iy, iz]);
                let d = ((c[0] - center[0]).powi(2)
                    + (c[1] - center[1]).powi(2)
                    + (c[2] - center[2]).powi(2))
                .sqrt();
                let cov = if d + half_diag <= radius {
                    1.0
                } else if d - half_diag >= radius {
                    0.0
                } else {
                    let n = SUPERSAMPLE;
                    let mut inside = 0usize;
                    for a in 0..n {
                        for b in 0..n {
                            for e in 0..n {
                                let p = [a, b, e].map(|s| (s as f64 + 0.5) / n as f64 - 0.5);
                                let q = [
                                    c[0] + p[0] * v - center[0],
                                    c[1] + p[1] * v - center[1],
                                    c[2] + p[2] * v - center[2],
                                ];
                                if q[0] * q[0] + q[1] * q[1] + q[2] * q[2] <= radius * radius {
                                    inside += 1;
                                }
                            }
                        }
                    }
                    inside as f64 / (n * n * n) as f64
                };
                write(g, [ix, iy, iz], fill, cov);
            }
        }
    }
}

/// A layer normal to z spanning the block: exact overlap along z.
pub fn fill_layer(g: &mut Grid, z: f64, thickness: f64, fill: Fill) {
    let (z0, z1) = (z - thickness / 2.0, z + thickness / 2.0);
    let (lo, hi) = g.index_range(2, z0, z1);
    let v = g.voxel_um;
    for iz in lo..hi {
        if g.over_budget() {
            return; // the build reports it (Grid::with_budget)
        }
        let a = g.origin_um[2] + iz as f64 * v;
        let cov = overlap(a, a + v, z0, z1) / v;
        for iy in 0..g.dims[1] {
            for ix in 0..g.dims[0] {
                write(g, [ix, iy, iz], fill, cov);
            }
        }
    }
}

/// Bead positions: given, or uniform in `region` (default the block) from the seed.
pub fn bead_positions(
    g: &Grid,
    count: u32,
    seed: u64,
    region: Option<[[f64; 3]; 2]>,
) -> Vec<[f64; 3]> {
    let [lo, hi] = region.unwrap_or([g.origin_um, g.max_um()]);
    (0..count as u64)
        .map(|i| {
            let u = hash_uniforms::<3>(&[0xbead, seed, i]);
            [0, 1, 2].map(|k| lo[k] + u[k] * (hi[k] - lo[k]))
        })
        .collect()
}

/// Beads of radius r: smaller than half a voxel, each deposits its molecules
/// (c · 4/3 π r³) into the voxel holding its centre, adding to a bead of the same dye
/// already there; larger beads are voxelized as spheres.
pub fn fill_beads(g: &mut Grid, positions: &[[f64; 3]], radius: f64, fill: Fill) {
    let v = g.voxel_um;
    if radius >= v / 2.0 {
        for p in positions {
            fill_sphere(g, *p, radius, fill);
        }
        return;
    }
    let fraction = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) / (v * v * v);
    for p in positions {
        let Some(i) = g.voxel_of(*p) else { continue };
        let old = g.get(i[0], i[1], i[2]);
        let add = fill.concentration * fraction;
        if old.dye == 0 {
            g.set(
                i[0],
                i[1],
                i[2],
                Voxel {
                    dye: fill.dye,
                    concentration: add as f32,
                    label: fill.label,
                },
            );
        } else if old.dye == fill.dye {
            g.set(
                i[0],
                i[1],
                i[2],
                Voxel {
                    concentration: old.concentration + add as f32,
                    ..old
                },
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total(g: &Grid) -> f64 {
        let mut s = 0.0;
        g.for_each_occupied(|_, _, _, _, c| s += c as f64);
        s * g.voxel_um.powi(3)
    }

    const F: Fill = Fill {
        dye: 1,
        concentration: 2.0,
        label: 7,
        medium: 0,
    };

    #[test]
    fn box_off_grid_keeps_its_exact_volume() {
        let mut g = Grid::new([40, 40, 40], 0.5, [-10.0; 3]);
        fill_box(&mut g, [0.1, -0.3, 0.17], [3.3, 2.1, 4.05], F);
        let expect = 3.3 * 2.1 * 4.05 * 2.0;
        assert!((total(&g) / expect - 1.0).abs() < 1e-5, "{}", total(&g));
        assert_eq!(g.get(20, 20, 20).label, 7);
    }

    #[test]
    fn sphere_volume_within_half_a_percent() {
        let mut g = Grid::new([40, 40, 40], 0.5, [-10.0; 3]);
        fill_sphere(&mut g, [0.13, 0.0, -0.2], 4.0, F);
        let expect = 4.0 / 3.0 * std::f64::consts::PI * 64.0 * 2.0;
        assert!(
            (total(&g) / expect - 1.0).abs() < 5e-3,
            "{}",
            total(&g) / expect
        );
    }

    #[test]
    fn beads_conserve_molecules() {
        let mut g = Grid::new([20, 20, 20], 0.5, [-5.0; 3]);
        let pos = bead_positions(&g, 100, 3, None);
        fill_beads(&mut g, &pos, 0.1, F);
        let expect = 100.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-3 * 2.0;
        assert!((total(&g) / expect - 1.0).abs() < 1e-5);
    }

    #[test]
    fn layer_has_exact_thickness() {
        let mut g = Grid::new([4, 4, 20], 0.5, [-1.0, -1.0, -5.0]);
        fill_layer(&mut g, 0.1, 0.3, F);
        assert!((total(&g) / (2.0 * 2.0 * 0.3 * 2.0) - 1.0).abs() < 1e-6);
    }
}
