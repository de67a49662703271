//! Solid voxelization of a neuron: the union of tapered cylinders (frusta) between each
//! point and its parent, spheres at the points, and the soma.
//!
//! Each voxel gets the fraction of its volume the union covers. The union's signed distance
//! bound min_i d_i (exact outside; inside, no deeper than the true depth) decides voxels
//! wholly in or out from their centre (|d| ≥ half the voxel diagonal); the rest are sampled
//! on a 3³ lattice shifted by a per-voxel hash (a Cranley–Patterson rotation, which makes
//! the estimate unbiased), testing each sample against the primitives near that voxel. The
//! result depends only on the geometry and the voxel keys, never on threads.
//!
//! A segment whose parent is a soma point is a cylinder of the child's radius (the soma's
//! radius belongs to the soma, not to the neurite leaving it), as NEURON and NeuroM read it.

use super::grid::{index_range, Grid, BRICK};
use super::swc::{kind, Morphology, Soma};
use crate::rng::{mix64, to_unit};
use glam::DVec3;

/// Which SWC structure types to include: soma, axon, basal, apical, other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compartments {
    pub soma: bool,
    pub axon: bool,
    pub basal: bool,
    pub apical: bool,
    pub other: bool,
}

impl Compartments {
    pub const ALL: Compartments = Compartments {
        soma: true,
        axon: true,
        basal: true,
        apical: true,
        other: true,
    };

    /// Whether points of SWC type `k` are included.
    pub fn includes(&self, k: u8) -> bool {
        match k {
            kind::SOMA => self.soma,
            kind::AXON => self.axon,
            kind::BASAL => self.basal,
            kind::APICAL => self.apical,
            _ => self.other,
        }
    }
}

/// Where a morphology goes in the specimen: p' = position + R · (scale · (p − anchor)), with
/// the anchor at the soma's centre, so `position` places the soma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub position: [f64; 3],
    /// Rotation matrix, row-major.
    pub rotation: [[f64; 3]; 3],
    pub scale: f64,
}

impl Placement {
    /// No rotation, unit scale.
    pub fn at(position: [f64; 3]) -> Self {
        Self {
            position,
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            scale: 1.0,
        }
    }

    /// Maps a point of the object's own frame, its anchor at `anchor`, into the specimen.
    pub fn apply(&self, p: [f64; 3], anchor: [f64; 3]) -> [f64; 3] {
        let d = self.scale * (DVec3::from(p) - DVec3::from(anchor));
        [0, 1, 2].map(|r| self.position[r] + DVec3::from(self.rotation[r]).dot(d))
    }
}

/// R = Rz(γ) · Ry(β) · Rx(α) for `rotation_deg` = [α, β, γ]: rotate about x first, then y,
/// then z (fixed axes).
pub fn rotation_from_deg(deg: [f64; 3]) -> [[f64; 3]; 3] {
    let [a, b, c] = deg.map(f64::to_radians);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
    let ry = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]];
    let rz = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]];
    matmul(rz, matmul(ry, rx))
}

/// A uniformly distributed rotation from three uniforms (Shoemake's quaternion method).
pub fn random_rotation(u: [f64; 3]) -> [[f64; 3]; 3] {
    use std::f64::consts::TAU;
    let (s1, s2) = ((1.0 - u[0]).sqrt(), u[0].sqrt());
    let (w, x, y, z) = (
        s2 * (TAU * u[2]).cos(),
        s1 * (TAU * u[1]).sin(),
        s1 * (TAU * u[1]).cos(),
        s2 * (TAU * u[2]).sin(),
    );
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn matmul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

/// A solid primitive: a frustum (truncated cone with flat caps) from `p0` (radius `r0`) to
/// `p1` (radius `r1`), or a sphere (`len == 0`: centre `p0`, radius `r0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prim {
    p0: DVec3,
    /// Unit axis (zero for a sphere).
    axis: DVec3,
    len: f64,
    r0: f64,
    r1: f64,
}

/// Distance from (px, py) to the segment (ax, ay)–(bx, by) in the plane.
#[inline]
fn seg_dist_2d(px: f64, py: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let (dx, dy) = (bx - ax, by - ay);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((px - ax) * dx + (py - ay) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (px - ax - t * dx, py - ay - t * dy);
    (ex * ex + ey * ey).sqrt()
}

impl Prim {
    pub fn sphere(c: [f64; 3], r: f64) -> Self {
        Self {
            p0: DVec3::from(c),
            axis: DVec3::ZERO,
            len: 0.0,
            r0: r,
            r1: r,
        }
    }

    /// A frustum; degenerates to a sphere of the larger radius when the ends coincide.
    pub fn frustum(p0: [f64; 3], r0: f64, p1: [f64; 3], r1: f64) -> Self {
        let d = DVec3::from(p1) - DVec3::from(p0);
        let len = d.length();
        if len <= 1e-12 {
            return Self::sphere(p0, r0.max(r1));
        }
        Self {
            p0: DVec3::from(p0),
            // d / len, not d.normalize(): that multiplies by 1 / len, which rounds differently
            axis: d / len,
            len,
            r0,
            r1,
        }
    }

    /// Exact volume: 4/3 π r³, or π h (r0² + r0 r1 + r1²) / 3.
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        if self.len == 0.0 {
            4.0 / 3.0 * PI * self.r0.powi(3)
        } else {
            PI * self.len * (self.r0 * self.r0 + self.r0 * self.r1 + self.r1 * self.r1) / 3.0
        }
    }

    /// Axis-aligned bounds (conservative for the frustum: the end discs' boxes).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let p1 = self.p0 + self.axis * self.len;
        (
            [0, 1, 2].map(|k| (self.p0[k] - self.r0).min(p1[k] - self.r1)),
            [0, 1, 2].map(|k| (self.p0[k] + self.r0).max(p1[k] + self.r1)),
        )
    }

    /// A lower bound of the signed distance, exact inside: the frustum is the intersection
    /// of the slab 0 ≤ a ≤ L and the infinite cone whose half-section is the line through
    /// (0, r0) and (L, r1); the larger of the signed distances to those (the cone's is
    /// (ρ − r(a)) cos α, tan α = (r1 − r0) / L) never exceeds the true distance and equals it
    /// inside. One square root instead of the exact distance's four: the voxelizer only asks
    /// whether a voxel lies wholly in or out.
    #[inline]
    pub fn distance_bound(&self, q: DVec3) -> f64 {
        if self.len == 0.0 {
            return (q - self.p0).length() - self.r0;
        }
        let (a, rho2) = self.local(q);
        let slope = (self.r1 - self.r0) / self.len;
        let side = (rho2.sqrt() - (self.r0 + slope * a)) / (1.0 + slope * slope).sqrt();
        side.max(-a).max(a - self.len)
    }

    /// Axial coordinate and squared radial distance of q.
    #[inline]
    fn local(&self, q: DVec3) -> (f64, f64) {
        let w = q - self.p0;
        let a = w.dot(self.axis);
        (a, (w.length_squared() - a * a).max(0.0))
    }

    /// Whether q lies inside.
    #[inline]
    pub fn contains(&self, q: DVec3) -> bool {
        if self.len == 0.0 {
            return (q - self.p0).length_squared() <= self.r0 * self.r0;
        }
        let (a, rho2) = self.local(q);
        if a < 0.0 || a > self.len {
            return false;
        }
        let r = self.r0 + (self.r1 - self.r0) * a / self.len;
        rho2 <= r * r
    }

    /// Signed Euclidean distance to the surface (negative inside). The frustum is a solid of
    /// revolution, so the distance is that of (axial, radial) to its half-section, the
    /// trapezoid (0,0)–(0,r0)–(L,r1)–(L,0), whose boundary away from the axis is the two
    /// caps and the slanted side.
    #[inline]
    pub fn signed_distance(&self, q: DVec3) -> f64 {
        if self.len == 0.0 {
            return (q - self.p0).length() - self.r0;
        }
        let (a, rho2) = self.local(q);
        let rho = rho2.sqrt();
        let l = self.len;
        let d = seg_dist_2d(a, rho, 0.0, 0.0, 0.0, self.r0)
            .min(seg_dist_2d(a, rho, 0.0, self.r0, l, self.r1))
            .min(seg_dist_2d(a, rho, l, 0.0, l, self.r1));
        let inside = (0.0..=l).contains(&a) && rho <= self.r0 + (self.r1 - self.r0) * a / l;
        if inside {
            -d
        } else {
            d
        }
    }
}

/// The primitives of a placed morphology (see the module doc for the rules).
pub fn primitives(m: &Morphology, place: &Placement, comps: Compartments) -> Vec<Prim> {
    let anchor = m.anchor();
    let s = place.scale;
    let pts = &m.points;
    let mut out = Vec::with_capacity(pts.len() * 2 + 1);
    if comps.soma {
        match &m.soma {
            Soma::Sphere { center, radius } => {
                out.push(Prim::sphere(place.apply(*center, anchor), radius * s))
            }
            Soma::Cylinders(chain) => {
                for &k in chain {
                    let p = pts[k];
                    out.push(Prim::sphere(place.apply(p.pos, anchor), p.radius * s));
                    if let Some(q) = p.parent.map(|i| pts[i]).filter(|q| q.kind == kind::SOMA) {
                        out.push(Prim::frustum(
                            place.apply(q.pos, anchor),
                            q.radius * s,
                            place.apply(p.pos, anchor),
                            p.radius * s,
                        ));
                    }
                }
            }
            Soma::None => {}
        }
    }
    for p in pts.iter().filter(|p| p.kind != kind::SOMA) {
        if !comps.includes(p.kind) {
            continue;
        }
        let pos = place.apply(p.pos, anchor);
        out.push(Prim::sphere(pos, p.radius * s));
        if let Some(q) = p.parent.map(|i| pts[i]) {
            let r_parent = if q.kind == kind::SOMA {
                p.radius
            } else {
                q.radius
            };
            out.push(Prim::frustum(
                place.apply(q.pos, anchor),
                r_parent * s,
                pos,
                p.radius * s,
            ));
        }
    }
    out
}

/// The box holding every primitive (empty, lo > hi, when there are none).
pub fn prims_bounds(prims: &[Prim]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in prims {
        let (a, b) = p.bounds();
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    (lo, hi)
}

/// The sum of the volumes of the frusta between points and parents, plus the soma, computed
/// from the file alone (the overlaps at the joints are counted twice; the spheres at the
/// points are not counted). Same inclusion rules as [`primitives`].
pub fn frusta_volume(m: &Morphology, scale: f64, comps: Compartments) -> f64 {
    primitives(
        m,
        &Placement {
            scale,
            ..Placement::at([0.0; 3])
        },
        comps,
    )
    .iter()
    // spheres at the points are not frusta; the soma's sphere is added below
    .filter(|p| p.len > 0.0)
    .map(Prim::volume)
    .sum::<f64>()
        + if comps.soma {
            match &m.soma {
                Soma::Sphere { radius, .. } => Prim::sphere([0.0; 3], radius * scale).volume(),
                _ => 0.0,
            }
        } else {
            0.0
        }
}

/// Samples per axis in a boundary voxel.
pub const SUPERSAMPLE: usize = 3;

/// The lattice of a grid (dimensions, voxel edge, origin), without its storage.
#[derive(Clone, Copy, Debug)]
pub struct Lattice {
    pub dims: [usize; 3],
    pub voxel: f64,
    pub origin: [f64; 3],
}

impl Lattice {
    pub fn of(g: &Grid) -> Self {
        Self {
            dims: g.dims,
            voxel: g.voxel_um,
            origin: g.origin_um,
        }
    }

    /// Voxel key (linear index, x fastest).
    #[inline]
    pub fn key(&self, i: [usize; 3]) -> u64 {
        ((i[2] as u64 * self.dims[1] as u64) + i[1] as u64) * self.dims[0] as u64 + i[0] as u64
    }

    #[inline]
    pub fn unkey(&self, k: u64) -> [usize; 3] {
        let dx = self.dims[0] as u64;
        let dy = self.dims[1] as u64;
        [
            (k % dx) as usize,
            ((k / dx) % dy) as usize,
            (k / (dx * dy)) as usize,
        ]
    }

    /// Voxel index range [lo, hi) whose voxels intersect [p0, p1] along axis k.
    pub(crate) fn range(&self, k: usize, p0: f64, p1: f64) -> (usize, usize) {
        index_range(self.origin[k], self.voxel, self.dims[k], p0, p1)
    }
}

/// Covered fraction of every voxel the union of `prims` touches, as (voxel key, coverage)
/// in brick order. `salt` decorrelates the sample lattices of different objects.
pub fn rasterize(lat: &Lattice, prims: &[Prim], salt: u64) -> Vec<(u64, f32)> {
    let v = lat.voxel;
    let h = v * 3f64.sqrt() / 2.0;
    let bd = lat.dims.map(|d| d.div_ceil(BRICK));
    let mut ranges: Vec<[(usize, usize); 3]> = Vec::with_capacity(prims.len());
    let mut pairs: Vec<(u64, u32)> = Vec::new();
    for (pi, p) in prims.iter().enumerate() {
        let (lo, hi) = p.bounds();
        let r = [0, 1, 2].map(|k| lat.range(k, lo[k] - h, hi[k] + h));
        ranges.push(r);
        if r.iter().any(|(a, b)| a >= b) {
            continue;
        }
        for bz in r[2].0 / BRICK..=(r[2].1 - 1) / BRICK {
            for by in r[1].0 / BRICK..=(r[1].1 - 1) / BRICK {
                for bx in r[0].0 / BRICK..=(r[0].1 - 1) / BRICK {
                    let key = ((bz * bd[1] + by) * bd[0] + bx) as u64;
                    pairs.push((key, pi as u32));
                }
            }
        }
    }
    pairs.sort_unstable();
    let n = SUPERSAMPLE;
    let inv_n = 1.0 / n as f64;
    let mut out = Vec::new();
    let mut near: Vec<u32> = Vec::new();
    let mut start = 0;
    while start < pairs.len() {
        let key = pairs[start].0;
        let mut end = start;
        while end < pairs.len() && pairs[end].0 == key {
            end += 1;
        }
        let group: Vec<u32> = pairs[start..end].iter().map(|x| x.1).collect();
        start = end;
        let b = key as usize;
        let (bx, by, bz) = (b % bd[0], (b / bd[0]) % bd[1], b / (bd[0] * bd[1]));
        let bb = [bx, by, bz];
        // the union of the group's voxel ranges, clipped to this brick
        let mut lo = [usize::MAX; 3];
        let mut hi = [0usize; 3];
        for &pi in &group {
            let r = ranges[pi as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(r[k].0.max(bb[k] * BRICK));
                hi[k] = hi[k].max(r[k].1.min((bb[k] + 1) * BRICK));
            }
        }
        for iz in lo[2]..hi[2] {
            for iy in lo[1]..hi[1] {
                for ix in lo[0]..hi[0] {
                    let c = DVec3::new(
                        lat.origin[0] + (ix as f64 + 0.5) * v,
                        lat.origin[1] + (iy as f64 + 0.5) * v,
                        lat.origin[2] + (iz as f64 + 0.5) * v,
                    );
                    near.clear();
                    let mut full = false;
                    for &pi in &group {
                        let r = ranges[pi as usize];
                        if ix < r[0].0
                            || ix >= r[0].1
                            || iy < r[1].0
                            || iy >= r[1].1
                            || iz < r[2].0
                            || iz >= r[2].1
                        {
                            continue;
                        }
                        let d = prims[pi as usize].distance_bound(c);
                        if d <= -h {
                            full = true;
                            break;
                        }
                        if d < h {
                            near.push(pi);
                        }
                    }
                    let vk = lat.key([ix, iy, iz]);
                    if full {
                        out.push((vk, 1.0));
                        continue;
                    }
                    if near.is_empty() {
                        continue;
                    }
                    let hsh = mix64(vk ^ salt.wrapping_mul(0x9e37_79b9_7f4a_7c15));
                    let jit = [
                        to_unit(hsh),
                        to_unit(mix64(hsh ^ 1)),
                        to_unit(mix64(hsh ^ 2)),
                    ];
                    let corner = c - v / 2.0;
                    let mut inside = 0u32;
                    for a in 0..n {
                        let x = corner.x + (a as f64 + jit[0]) * inv_n * v;
                        for bq in 0..n {
                            let y = corner.y + (bq as f64 + jit[1]) * inv_n * v;
                            for e in 0..n {
                                let z = corner.z + (e as f64 + jit[2]) * inv_n * v;
                                let q = DVec3::new(x, y, z);
                                if near.iter().any(|&pi| prims[pi as usize].contains(q)) {
                                    inside += 1;
                                }
                            }
                        }
                    }
                    if inside > 0 {
                        out.push((vk, inside as f32 / (n * n * n) as f32));
                    }
                }
            }
        }
    }
    out
}

/// Sum of coverage × voxel volume, µm³.
pub fn raster_volume(lat: &Lattice, r: &[(u64, f32)]) -> f64 {
    r.iter().map(|x| x.1 as f64).sum::<f64>() * lat.voxel.powi(3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frustum_distance_matches_contains_and_known_points() {
        let f = Prim::frustum([0.0; 3], 2.0, [10.0, 0.0, 0.0], 1.0);
        assert!((f.signed_distance(DVec3::new(5.0, 0.0, 0.0)) + 1.5).abs() < 0.1);
        assert!((f.signed_distance(DVec3::new(-3.0, 0.0, 0.0)) - 3.0).abs() < 1e-12);
        assert!((f.signed_distance(DVec3::new(12.0, 0.0, 0.0)) - 2.0).abs() < 1e-12);
        for k in 0..1000 {
            let u = crate::rng::hash_uniforms::<3>(&[k]);
            let q = DVec3::new(u[0] * 14.0 - 2.0, u[1] * 6.0 - 3.0, u[2] * 6.0 - 3.0);
            assert_eq!(f.contains(q), f.signed_distance(q) <= 0.0, "{q:?}");
            let (b, d) = (f.distance_bound(q), f.signed_distance(q));
            assert!(b <= d + 1e-9, "bound {b} above the distance {d} at {q:?}");
            if d < 0.0 {
                assert!(
                    (b - d).abs() < 1e-9,
                    "inside the bound is exact: {b} vs {d}"
                );
            }
        }
    }

    #[test]
    fn random_rotation_is_orthonormal() {
        let r = random_rotation([0.3, 0.7, 0.1]);
        let rt = matmul(r, [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[j][i])));
        for (i, row) in rt.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let e = rotation_from_deg([0.0, 0.0, 90.0]);
        assert!((e[1][0] - 1.0).abs() < 1e-12);
    }
}
