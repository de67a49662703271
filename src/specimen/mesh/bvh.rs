//! A bounding volume hierarchy over a mesh's triangles, for the generalized winding number
//! and the distance to the surface.
//!
//! w(q) = Σ Ω_t(q) / 4π over the triangles t (Jacobson et al. 2013), Ω_t the signed solid
//! angle of t seen from q (van Oosterom & Strackee 1983). A cluster far from q (distance
//! over twice its radius) contributes its dipole term N·(p − q) / (4π |p − q|³), N the
//! cluster's summed area vector (Barill et al. 2018).
//!
//! The vector algebra is glam's `DVec3`, whose `dot`, `cross`, `length` and component-wise
//! operators compute the same expressions, in the same order, as the formulas written out.

use super::TriMesh;
use glam::DVec3;

/// Signed solid angle of triangle (a, b, c) seen from q (van Oosterom & Strackee 1983):
/// tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (b·c)|a| + (c·a)|b|), corners relative to q.
fn solid_angle(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - q, b - q, c - q);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * num.atan2(den)
}

/// Squared distance from p to triangle (a, b, c) (closest point by Voronoi regions,
/// Ericson, Real-Time Collision Detection §5.1.5).
fn dist2_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    let closest = |x: DVec3| (p - x).length_squared();
    if d1 <= 0.0 && d2 <= 0.0 {
        return closest(a);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return closest(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return closest(a + v * ab);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return closest(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return closest(a + w * ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return closest(b + w * (c - b));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    closest(a + ab * v + ac * w)
}

/// Where the vertical line through (0, 0) crosses triangle (a, b, c), its corners relative
/// to the line (only x and y are used for the test): Some((z, s)), s = +1 where the triangle
/// is counter-clockwise seen from +z (its normal points up), −1 where clockwise; None where
/// the line misses it or it is edge-on. Watertight (Woop, Benthin & Wald 2013): the edge
/// functions e = A × B are computed from the corners relative to the line, so a neighbour
/// sharing an edge computes exactly −e; a line through an edge or a vertex is given to
/// exactly one of the triangles around it by the top-left rule on the edge's direction (of
/// two triangles folded over the edge, seen from +z, both or neither: their crossings
/// cancel), so no crossing is counted twice or lost (docs/physics.md §4.1).
fn cross_z(a: DVec3, b: DVec3, c: DVec3) -> Option<(f64, i32)> {
    let e = |p: DVec3, q: DVec3| p.x * q.y - p.y * q.x;
    let (eab, ebc, eca) = (e(a, b), e(b, c), e(c, a));
    let det = eab + ebc + eca;
    if det == 0.0 {
        return None;
    }
    let s = if det > 0.0 { 1.0 } else { -1.0 };
    // the edge p → q, in the triangle's counter-clockwise order, owns the line through it
    // when it points up (+y), or along −x when level
    let owns = |ee: f64, p: DVec3, q: DVec3| {
        let v = s * ee;
        if v != 0.0 {
            return v > 0.0;
        }
        let (dx, dy) = (s * (q.x - p.x), s * (q.y - p.y));
        dy > 0.0 || (dy == 0.0 && dx < 0.0)
    };
    if !(owns(eab, a, b) && owns(ebc, b, c) && owns(eca, c, a)) {
        return None;
    }
    // barycentric weights: c's is eab / det, a's ebc / det, b's eca / det
    let z = (ebc * a.z + eca * b.z + eab * c.z) / det;
    Some((z, s as i32))
}

struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Area-weighted centroid and the radius of a ball about it holding the cluster.
    centre: DVec3,
    radius: f64,
    /// Σ ½ (b − a) × (c − a).
    area: DVec3,
    /// Leaf: triangles [first, first + count) of the ordered list; inner: children.
    first: u32,
    count: u32,
    left: u32,
    right: u32,
}

/// A bounding volume hierarchy over a mesh's triangles.
pub struct Bvh<'a> {
    mesh: &'a TriMesh,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

const LEAF: usize = 8;
const FAR: f64 = 2.0;

impl<'a> Bvh<'a> {
    pub fn new(mesh: &'a TriMesh) -> Self {
        let mut b = Bvh {
            mesh,
            order: (0..mesh.tris.len() as u32).collect(),
            nodes: Vec::new(),
        };
        let n = b.order.len();
        b.build(0, n);
        b
    }

    /// The box holding the whole mesh: (lo, hi).
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (self.nodes[0].lo, self.nodes[0].hi)
    }

    fn tri(&self, t: u32) -> [DVec3; 3] {
        let i = self.mesh.tris[t as usize];
        i.map(|k| DVec3::from_array(self.mesh.verts[k as usize]))
    }

    fn build(&mut self, first: usize, end: usize) -> u32 {
        // f64::min and max per axis, not DVec3's (which take the other operand when one is
        // NaN), so the box stays what it was
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        let mut area = DVec3::ZERO;
        let mut wsum = 0.0;
        let mut centre = DVec3::ZERO;
        for &t in &self.order[first..end] {
            let [a, b, c] = self.tri(t);
            for p in [a, b, c] {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let n = (b - a).cross(c - a) / 2.0;
            let w = n.length().max(1e-300);
            area += n;
            centre += w * (a + b + c) / 3.0;
            wsum += w;
        }
        centre /= wsum;
        let radius = self.order[first..end]
            .iter()
            .flat_map(|&t| self.tri(t))
            .map(|p| (p - centre).length())
            .fold(0.0, f64::max);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            lo,
            hi,
            centre,
            radius,
            area,
            first: first as u32,
            count: (end - first) as u32,
            left: 0,
            right: 0,
        });
        if end - first > LEAF {
            let axis = (0..3)
                .max_by(|&x, &y| (hi[x] - lo[x]).total_cmp(&(hi[y] - lo[y])))
                .unwrap_or(0);
            let mesh = self.mesh;
            let key = |t: u32| {
                let i = mesh.tris[t as usize];
                i.iter().map(|&k| mesh.verts[k as usize][axis]).sum::<f64>()
            };
            let mid = (first + end) / 2;
            self.order[first..end]
                .select_nth_unstable_by(mid - first, |&x, &y| key(x).total_cmp(&key(y)));
            let l = self.build(first, mid);
            let r = self.build(mid, end);
            let node = &mut self.nodes[id as usize];
            node.left = l;
            node.right = r;
            node.count = 0;
        }
        id
    }

    /// The generalized winding number at q.
    pub fn winding(&self, q: DVec3) -> f64 {
        let mut stack = vec![0u32];
        let mut omega = 0.0;
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            let d = n.centre - q;
            let r = d.length();
            if r > FAR * n.radius && r > 0.0 {
                omega += n.area.dot(d) / (r * r * r);
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let [a, b, c] = self.tri(t);
                    omega += solid_angle(q, a, b, c);
                }
            } else {
                stack.push(n.left);
                stack.push(n.right);
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }

    /// Every crossing of the vertical line through (x, y) with the surface, as (z, s), s the
    /// crossing's sign (see [`cross_z`]), in no particular order; `stack` is scratch space.
    pub fn crossings_z(&self, x: f64, y: f64, stack: &mut Vec<u32>, out: &mut Vec<(f64, i32)>) {
        out.clear();
        stack.clear();
        stack.push(0);
        let o = DVec3::new(x, y, 0.0);
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if x < n.lo.x || x > n.hi.x || y < n.lo.y || y > n.hi.y {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let [a, b, c] = self.tri(t);
                    if let Some(hit) = cross_z(a - o, b - o, c - o) {
                        out.push(hit);
                    }
                }
            } else {
                stack.push(n.left);
                stack.push(n.right);
            }
        }
    }

    /// Distance from q to the surface when below `cutoff`, else `cutoff`.
    pub fn distance(&self, q: DVec3, cutoff: f64) -> f64 {
        let mut best2 = cutoff * cutoff;
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            let box2: f64 = (0..3)
                .map(|k| {
                    let e = (n.lo[k] - q[k]).max(q[k] - n.hi[k]).max(0.0);
                    e * e
                })
                .sum();
            if box2 >= best2 {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let [a, b, c] = self.tri(t);
                    best2 = best2.min(dist2_triangle(q, a, b, c));
                }
            } else {
                stack.push(n.left);
                stack.push(n.right);
            }
        }
        best2.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{obj::parse_obj, tests::CUBE_OBJ};
    use super::*;

    #[test]
    fn winding_number_is_one_inside_a_closed_cube_and_zero_outside() {
        let m = parse_obj(CUBE_OBJ).unwrap();
        assert_eq!(m.tris.len(), 12);
        assert_eq!(m.boundary_edges().0, 0);
        let b = Bvh::new(&m);
        let centre = DVec3::splat(0.5);
        assert!((b.winding(centre).abs() - 1.0).abs() < 1e-9);
        assert!(b.winding(DVec3::new(2.0, 0.5, 0.5)).abs() < 1e-9);
        assert!((b.distance(centre, 10.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_line_through_edges_and_vertices_crosses_a_closed_cube_exactly_twice() {
        let m = parse_obj(CUBE_OBJ).unwrap();
        let b = Bvh::new(&m);
        let (mut stack, mut hits) = (Vec::new(), Vec::new());
        // the face diagonals (shared edges of the triangulation), a face edge, a corner,
        // and an ordinary point: each line in the cube's footprint crosses once down, once up
        for (x, y) in [
            (0.5, 0.5),
            (0.25, 0.25),
            (0.75, 0.75),
            (0.3, 0.6),
            (1.0, 0.5),
            (1.0, 1.0),
            (0.0, 0.0),
        ] {
            b.crossings_z(x, y, &mut stack, &mut hits);
            hits.sort_by(|p, q| p.0.total_cmp(&q.0));
            let total: i32 = hits.iter().map(|h| h.1).sum();
            assert_eq!(total, 0, "({x}, {y}): {hits:?}");
            assert!(hits.len() == 2 || hits.is_empty(), "({x}, {y}): {hits:?}");
        }
        b.crossings_z(0.5, 0.5, &mut stack, &mut hits);
        hits.sort_by(|p, q| p.0.total_cmp(&q.0));
        assert_eq!(hits, vec![(0.0, -1), (1.0, 1)]);
    }
}
