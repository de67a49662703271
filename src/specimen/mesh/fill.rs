//! Solid voxelization of a placed mesh: the covered fraction of each voxel from lines along
//! z (docs/physics.md §4.1).
//!
//! Each voxel column (ix, iy) over the mesh's footprint is sampled by K² vertical lines at
//! the points of a K × K "N-rooks" pattern (every line in its own 1/K² strip along x and
//! along y), shifted as a whole by a uniform random offset per column (Cranley–Patterson),
//! so that each line is uniformly distributed over the column: the coverage estimate is
//! unbiased. K is 4, and 16 in the columns the mesh's outline seen along z passes over,
//! where the inside length jumps across the column ([`outline_columns`]). Along a line the inside is found exactly: the line's crossings with the
//! triangles (watertight, [`Bvh::crossings_z`]) are sorted, and the winding number, 0 below
//! the mesh, changes by −s at each crossing of sign s; the line is inside where it is
//! nonzero (either orientation; a region enclosed twice, as by duplicated faces, is inside
//! once). Each inside interval adds its exact overlap with each voxel of the column, so a
//! voxel's coverage is (1/K²) Σ_lines (inside length in the voxel) / v.
//!
//! On a mesh with boundary edges (holes, fins), and on any line whose winding number does
//! not return to 0 above the mesh, the intervals between crossings are classified by the
//! generalized winding number at their midpoints instead (inside where |w| > ½), which
//! degrades gracefully near small holes. A mesh with boundary edges is refused when it is too open to
//! have an inside: none of it covered, or ambiguous intervals (¼ < |w| < ¾) over 2 % of the
//! length inside and ambiguous.

use super::bvh::Bvh;
use super::{MeshError, TriMesh};
use crate::rng::hash_uniforms;
use crate::specimen::grid::Grid;
use crate::specimen::neuron::Lattice;
use crate::specimen::shapes::{self, Fill};
use glam::DVec3;

/// Lines per axis in a voxel column: K² = 16 lines per column, or KO² = 256 in a column
/// the mesh's outline seen along z passes over (see [`outline_columns`]).
const K: usize = 4;
const KO: usize = 16;

/// The columns of the footprint [r0) × [r1) (x fastest) that the mesh's outline seen along
/// z passes over: those a fold edge (its two faces facing opposite ways along z), a boundary
/// or non-manifold edge, or an edge-on face touches. Elsewhere every line across a column
/// meets the same sheets of surface, each a graph z = h(x, y) over the whole column, so the
/// inside length varies smoothly and 16 lines estimate it well; where the outline passes,
/// lines fall on both sides of it and 256 are used. The marking depends on the mesh alone,
/// not on the random lines, so the estimate stays unbiased (docs/physics.md §4.1).
fn outline_columns(
    m: &TriMesh,
    lat: &Lattice,
    r0: (usize, usize),
    r1: (usize, usize),
) -> Vec<bool> {
    use std::collections::HashMap;
    let (nx, ny) = (r0.1 - r0.0, r1.1 - r1.0);
    let mut marked = vec![false; nx * ny];
    let v = lat.voxel;
    let p = |k: u32| m.verts[k as usize];
    // the sign of each face seen from +z (0: edge-on)
    let facing = |t: &[u32; 3]| {
        let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
        let d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if d > 0.0 {
            1i8
        } else if d < 0.0 {
            -1
        } else {
            0
        }
    };
    let mut edges: HashMap<(u32, u32), (u32, i8, bool)> = HashMap::new();
    for t in &m.tris {
        let f = facing(t);
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = edges.entry((a.min(b), a.max(b))).or_insert((0, f, false));
            e.0 += 1;
            if e.1 != f || f == 0 {
                e.2 = true;
            }
        }
    }
    let mut mark = |x: f64, y: f64| {
        let cx = ((x - lat.origin[0]) / v).floor();
        let cy = ((y - lat.origin[1]) / v).floor();
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (ix, iy) = (cx as i64 + dx - r0.0 as i64, cy as i64 + dy - r1.0 as i64);
                if (0..nx as i64).contains(&ix) && (0..ny as i64).contains(&iy) {
                    marked[iy as usize * nx + ix as usize] = true;
                }
            }
        }
    };
    for (&(a, b), &(count, _, folds)) in &edges {
        if !(folds || count != 2) {
            continue;
        }
        // points v/2 apart along the edge; each marks its column and the 8 around it, so
        // every column the edge touches is marked
        let (pa, pb) = (p(a), p(b));
        let len = ((pb[0] - pa[0]).powi(2) + (pb[1] - pa[1]).powi(2)).sqrt();
        let steps = (2.0 * len / v).ceil().clamp(1.0, 1e7) as usize;
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            mark(pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]));
        }
    }
    marked
}

/// One row's (voxel, coverage) list, the length (µm) of the intervals classified by the
/// generalized winding number that were ambiguous, and the inside length of all lines.
type Row = (Vec<([usize; 3], f64)>, f64, f64);

/// What classifying a line's intervals needs of the mesh: its hierarchy, its z range, and
/// whether it is closed (no boundary edges).
struct Lines<'a> {
    bvh: &'a Bvh<'a>,
    lohi: (f64, f64),
    closed: bool,
}

/// The inside intervals of the line through (x, y): from its crossings `hits` on a closed
/// mesh when they close, else by the generalized winding number at the midpoints of the
/// intervals between them. Adds the ambiguous length of classified intervals and the inside
/// length to `stats`.
fn inside_intervals(
    m: &Lines,
    (x, y): (f64, f64),
    hits: &mut [(f64, i32)],
    stats: &mut (f64, f64),
    out: &mut Vec<(f64, f64)>,
) {
    let (bvh, lohi, closed) = (m.bvh, m.lohi, m.closed);
    out.clear();
    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
    let closes = hits.iter().map(|h| h.1).sum::<i32>() == 0;
    if closed && closes {
        let mut w = 0;
        let mut start = 0.0;
        for &(z, s) in hits.iter() {
            let was = w;
            w -= s;
            if was == 0 && w != 0 {
                start = z;
            } else if was != 0 && w == 0 && z > start {
                out.push((start, z));
                stats.1 += z - start;
            }
        }
        return;
    }
    // the breakpoints: the mesh's z range and every crossing
    let mut at = Vec::with_capacity(hits.len() + 2);
    at.push(lohi.0);
    at.extend(hits.iter().map(|h| h.0));
    at.push(lohi.1);
    for p in at.windows(2) {
        let (a, b) = (p[0], p[1]);
        if b <= a {
            continue;
        }
        let w = bvh.winding(DVec3::new(x, y, 0.5 * (a + b))).abs();
        if (0.25..0.75).contains(&w) {
            stats.0 += b - a;
        }
        if w > 0.5 {
            stats.1 += b - a;
            match out.last_mut() {
                Some(last) if last.1 == a => last.1 = b,
                _ => out.push((a, b)),
            }
        }
    }
}

/// Solid-voxelizes a placed mesh into `g` (see the module doc); returns the covered volume
/// inside the block, µm³. `salt` seeds the lines' offsets.
pub fn fill(g: &mut Grid, m: &TriMesh, fill: Fill, salt: u64) -> Result<f64, MeshError> {
    use rayon::prelude::*;
    let bvh = Bvh::new(m);
    let lat = Lattice::of(g);
    let v = lat.voxel;
    let (lo, hi) = bvh.bounds();
    let r = [0, 1, 2].map(|k| lat.range(k, lo[k], hi[k]));
    let (z0, nz) = (lat.origin[2], r[2].1.saturating_sub(r[2].0));
    let outline = outline_columns(m, &lat, r[0], r[1]);
    let (boundary_edges, edges) = m.boundary_edges();
    let lines = Lines {
        bvh: &bvh,
        lohi: (lo.z, hi.z),
        closed: boundary_edges == 0,
    };
    let nx = r[0].1.saturating_sub(r[0].0);
    let rows: Vec<Row> = (r[1].0..r[1].1)
        .into_par_iter()
        .map(|iy| {
            let mut list = Vec::new();
            let mut stats = (0.0, 0.0);
            let (mut stack, mut hits, mut spans) = (Vec::new(), Vec::new(), Vec::new());
            let mut column = vec![0.0f64; nz];
            for ix in r[0].0..r[0].1 {
                column.iter_mut().for_each(|c| *c = 0.0);
                let shift = hash_uniforms::<2>(&[salt, 0x3e54, ix as u64, iy as u64]);
                let k = if outline[(iy - r[1].0) * nx + ix - r[0].0] {
                    KO
                } else {
                    K
                };
                let weight = 1.0 / (k * k) as f64;
                for i in 0..k {
                    for j in 0..k {
                        // N-rooks: line (i, j) in x strip i·k + j and y strip j·k + i
                        let fx = ((i * k + j) as f64 + 0.5) / (k * k) as f64 + shift[0];
                        let fy = ((j * k + i) as f64 + 0.5) / (k * k) as f64 + shift[1];
                        let x = lat.origin[0] + (ix as f64 + fx.fract()) * v;
                        let y = lat.origin[1] + (iy as f64 + fy.fract()) * v;
                        bvh.crossings_z(x, y, &mut stack, &mut hits);
                        if hits.is_empty() {
                            continue;
                        }
                        inside_intervals(&lines, (x, y), &mut hits, &mut stats, &mut spans);
                        for &(a, b) in &spans {
                            // the voxels of the column that [a, b] overlaps
                            let ka = (((a - z0) / v).floor() as i64).max(r[2].0 as i64);
                            let kb = (((b - z0) / v).ceil() as i64).min(r[2].1 as i64);
                            for kz in ka..kb {
                                let (vz0, vz1) = (z0 + kz as f64 * v, z0 + (kz + 1) as f64 * v);
                                let len = b.min(vz1) - a.max(vz0);
                                if len > 0.0 {
                                    column[kz as usize - r[2].0] += weight * len / v;
                                }
                            }
                        }
                    }
                }
                for (k, &c) in column.iter().enumerate() {
                    if c > 0.0 {
                        list.push(([ix, iy, r[2].0 + k], c.min(1.0)));
                    }
                }
            }
            (list, stats.0, stats.1)
        })
        .collect();
    let ambiguous: f64 = rows.iter().map(|s| s.1).sum();
    let classified_inside: f64 = rows.iter().map(|s| s.2).sum();
    let frac = ambiguous / (ambiguous + classified_inside).max(f64::MIN_POSITIVE);
    let covered: usize = rows.iter().map(|s| s.0.len()).sum();
    let sampled = r.iter().all(|(a, b)| a < b);
    if boundary_edges > 0 && (frac > 0.02 || (covered == 0 && sampled)) {
        return Err(MeshError::NotClosed {
            boundary_edges,
            edges,
            ambiguous_percent: 100.0 * frac,
        });
    }
    let mut total = 0.0;
    for (list, _, _) in rows {
        for (i, cov) in list {
            shapes::write(g, i, fill, cov);
            total += cov;
        }
    }
    Ok(total * v * v * v)
}
