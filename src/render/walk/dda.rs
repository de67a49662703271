//! The 3-D DDA (Amanatides & Woo 1987) over a grid's voxels, and [`VoxelWalk`], the walk
//! over the grid that the integrator takes past the sheet (docs/physics.md §10, step 4).

use super::lesser;
use crate::specimen::grid::BRICK;
use crate::specimen::Grid;

/// One step of a [`VoxelWalk`]: a voxel (or a run of empty bricks, with tag 0, named by
/// the voxel where it starts) and the ray parameters where the ray enters and leaves it.
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    pub ix: usize,
    pub iy: usize,
    pub iz: usize,
    pub s_enter: f64,
    pub s_leave: f64,
    /// Dye << 24 | label of the voxel; 0 for empty space.
    pub tag: u32,
    /// Concentration, µM.
    pub concentration: f32,
    /// The voxel's slot in the grid's brick pool; `usize::MAX` for empty space.
    pub slot: usize,
}

/// The state of a 3-D DDA (Amanatides & Woo) along o + s d over a grid's voxels: the
/// current voxel, the parameters of the next face on each axis, and where the walk is.
/// Plain data, so a walk kept in a local variable lives in registers.
#[derive(Clone, Copy, Debug)]
pub(super) struct Dda {
    origin: [f64; 3],
    v: f64,
    inv_v: f64,
    dims: [i64; 3],
    o: [f64; 3],
    d: [f64; 3],
    inv: [f64; 3],
    pub(super) i: [i64; 3],
    pub(super) t_max: [f64; 3],
    pub(super) t_delta: [f64; 3],
    pub(super) step: [i64; 3],
    /// In-brick index of the first voxel of a brick entered along each axis (0 or 7).
    edge: [i64; 3],
    /// Where the current voxel is entered, and the end of the walk.
    pub(super) s: f64,
    s1: f64,
}

impl Dda {
    /// A walk from s0 to s1 (`inv` = 1/d, infinite where d is 0), in the voxel holding a
    /// point just past s0.
    #[inline(always)]
    pub(super) fn new(g: &Grid, o: [f64; 3], d: [f64; 3], inv: [f64; 3], s0: f64, s1: f64) -> Self {
        let v = g.voxel_um;
        let dims = g.dims.map(|n| n as i64);
        let mut w = Self {
            origin: g.origin_um,
            v,
            inv_v: 1.0 / v,
            dims,
            o,
            d,
            inv,
            i: [0; 3],
            t_max: [f64::INFINITY; 3],
            t_delta: [f64::INFINITY; 3],
            step: [0; 3],
            edge: [0; 3],
            s: s0,
            s1,
        };
        let sm = s0 + (s1 - s0) * 1e-9;
        // the signs of d decide the steps, without branches (they are random per ray)
        for k in 0..3 {
            let t = (o[k] + sm * d[k] - w.origin[k]) * w.inv_v;
            // truncation equals floor for t ≥ 0; anything below is clamped to voxel 0 anyway
            w.i[k] = (t as i64).clamp(0, dims[k] - 1);
            let (up, down) = (d[k] > 0.0, d[k] < 0.0);
            w.step[k] = up as i64 - down as i64;
            w.t_delta[k] = (v * inv[k]).abs();
            w.edge[k] = if down { BRICK as i64 - 1 } else { 0 };
        }
        w.next_faces();
        w
    }

    /// Whether there is anything to walk.
    #[inline(always)]
    pub(super) fn nonempty(&self) -> bool {
        self.s1 > self.s
    }

    #[inline(always)]
    pub(super) fn voxel(&self) -> (usize, usize, usize) {
        (self.i[0] as usize, self.i[1] as usize, self.i[2] as usize)
    }

    /// t_max of every axis from the current voxel.
    #[inline(always)]
    fn next_faces(&mut self) {
        // no branches on the steps' signs (random per ray); an axis the ray does not move
        // along keeps t_max infinite
        #[allow(clippy::needless_range_loop)] // five arrays indexed by axis
        for k in 0..3 {
            let face = (self.i[k] + (self.step[k] > 0) as i64) as f64;
            let t = (self.origin[k] + face * self.v - self.o[k]) * self.inv[k];
            self.t_max[k] = if self.step[k] != 0 { t } else { f64::INFINITY };
        }
    }

    /// Leaves the current voxel: returns where the ray leaves it (capped at s1), whether
    /// the walk goes on, and whether the next voxel is in another brick.
    #[inline(always)]
    pub(super) fn advance(&mut self) -> (f64, bool, bool) {
        let t = &self.t_max;
        let axis = if t[0] < t[1] {
            if t[0] < t[2] {
                0
            } else {
                2
            }
        } else if t[1] < t[2] {
            1
        } else {
            2
        };
        let s_next = self.t_max[axis];
        if s_next >= self.s1 {
            self.s = self.s1;
            return (self.s1, false, false);
        }
        let i = self.i[axis] + self.step[axis];
        self.i[axis] = i;
        self.t_max[axis] += self.t_delta[axis];
        self.s = s_next;
        let inside = (i as u64) < self.dims[axis] as u64;
        (s_next, inside, i & (BRICK as i64 - 1) == self.edge[axis])
    }

    /// Crosses the current (absent) brick and every absent brick after it, each in one
    /// step through the face its exit axis reaches first, until the walk enters a brick
    /// that `present` (given the brick's first voxel) says is there, leaves the grid, or
    /// reaches s1. Returns where it stopped (capped at s1), whether the walk goes on, and
    /// the bricks crossed. Works at brick resolution inside the run (only the stepped
    /// axis's exit moves) and sets the voxel indices once, on entering a present brick.
    #[inline]
    pub(super) fn skip_absent(&mut self, present: impl Fn([usize; 3]) -> bool) -> (f64, bool, u64) {
        let (origin, v, dims) = (self.origin, self.v, self.dims);
        let b = BRICK as i64;
        // each axis's brick (by its first voxel; i ≥ 0 inside the grid), the voxel beyond
        // its exit face, and where the ray reaches that face (never, on an axis the ray
        // does not move along); no branches on the ray's signs, which are random per ray
        let mut first = self.i.map(|i| i & !(b - 1));
        let exit_of = |k: usize, first: i64, step: i64| {
            let up = step > 0;
            let exit = if up {
                (first + b).min(dims[k])
            } else {
                first - 1
            };
            let face = (exit + !up as i64) as f64;
            let t = (origin[k] + face * v - self.o[k]) * self.inv[k];
            (exit, if step != 0 { t } else { f64::INFINITY })
        };
        let mut exit = [0i64; 3];
        let mut t = [f64::INFINITY; 3];
        for k in 0..3 {
            (exit[k], t[k]) = exit_of(k, first[k], self.step[k]);
        }
        let mut crossed = 0;
        loop {
            crossed += 1;
            // the first axis of the nearest exit (on a brick edge, the lower axis goes first)
            let axis = if t[0] <= t[1] && t[0] <= t[2] {
                0
            } else if t[1] <= t[2] {
                1
            } else {
                2
            };
            let s_next = lesser(t[axis], self.s1);
            self.s = s_next;
            let e = exit[axis];
            if s_next >= self.s1 || e < 0 || e >= dims[axis] {
                return (s_next, false, crossed);
            }
            first[axis] = e & !(b - 1);
            if present(first.map(|f| f as usize)) {
                for k in 0..3 {
                    self.i[k] = if k == axis {
                        e
                    } else {
                        let p = (self.o[k] + s_next * self.d[k] - origin[k]) * self.inv_v;
                        (p.max(0.0) as i64).clamp(first[k], (first[k] + b - 1).min(dims[k] - 1))
                    };
                }
                self.next_faces();
                return (s_next, true, crossed);
            }
            (exit[axis], t[axis]) = exit_of(axis, first[axis], self.step[axis]);
        }
    }
}

/// The voxels of a grid crossed by o + s d for s in [s0, s1], in order (a 3-D DDA). A run
/// of absent (empty) bricks is crossed in one step with tag 0, so the walk's cost follows
/// the occupied bricks, not the block's size.
pub struct VoxelWalk<'g> {
    g: &'g Grid,
    dda: Dda,
    brick: Option<usize>,
    refresh: bool,
    done: bool,
}

impl<'g> VoxelWalk<'g> {
    /// A walk from s0 to s1; `inv` is 1/d component-wise (infinite where d is 0).
    #[inline(always)]
    pub fn new(g: &'g Grid, o: [f64; 3], d: [f64; 3], inv: [f64; 3], s0: f64, s1: f64) -> Self {
        let dda = Dda::new(g, o, d, inv, s0, s1);
        Self {
            g,
            dda,
            brick: None,
            refresh: true,
            done: !dda.nonempty(),
        }
    }
}

impl Iterator for VoxelWalk<'_> {
    type Item = Segment;

    #[inline(always)]
    fn next(&mut self) -> Option<Segment> {
        while !self.done {
            let (ix, iy, iz) = self.dda.voxel();
            if self.refresh {
                self.brick = self.g.brick_base(ix, iy, iz);
                self.refresh = false;
            }
            let s_enter = self.dda.s;
            // the piece's end, and its voxel's (tag, concentration, pool slot)
            let (s_next, (tag, concentration, slot)) = match self.brick {
                None => {
                    let g = self.g;
                    let (s_next, more, _) = self
                        .dda
                        .skip_absent(|[x, y, z]| g.brick_base(x, y, z).is_some());
                    self.done = !more;
                    self.refresh = true;
                    (s_next, (0, 0.0, usize::MAX))
                }
                Some(base) => {
                    let (s_next, more, new_brick) = self.dda.advance();
                    self.done = !more;
                    self.refresh = new_brick;
                    let slot = base + Grid::offset_in_brick(ix, iy, iz);
                    let (tag, c) = self.g.raw_at(slot);
                    (s_next, (tag, c, slot))
                }
            };
            if s_next > s_enter {
                return Some(Segment {
                    ix,
                    iy,
                    iz,
                    s_enter,
                    s_leave: s_next,
                    tag,
                    concentration,
                    slot,
                });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::specimen::Voxel;

    fn ray() -> ([f64; 3], [f64; 3]) {
        let n = (0.3f64 * 0.3 + 0.2 * 0.2 + 1.0).sqrt();
        ([0.3, 7.2, 0.1], [0.3 / n, -0.2 / n, 1.0 / n])
    }

    fn segments(g: &Grid, s1: f64) -> Vec<(usize, usize, usize, f64, f64, u32)> {
        let (o, d) = ray();
        VoxelWalk::new(g, o, d, d.map(|c| 1.0 / c), 0.0, s1)
            .map(|q| (q.ix, q.iy, q.iz, q.s_enter, q.s_leave, q.tag))
            .collect()
    }

    #[test]
    fn walk_covers_the_range_in_order_with_exact_lengths() {
        let mut g = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    g.set(
                        x,
                        y,
                        z,
                        Voxel {
                            dye: 1,
                            concentration: 1.0,
                            label: 1,
                        },
                    );
                }
            }
        }
        let (o, d) = ray();
        let segs = segments(&g, 10.0);
        let total: f64 = segs.iter().map(|s| s.4 - s.3).sum();
        assert!((total - 10.0).abs() < 1e-12);
        for w in segs.windows(2) {
            assert!((w[0].4 - w[1].3).abs() < 1e-12);
        }
        // every segment's midpoint lies in its voxel
        for (x, y, z, a, b, _) in segs {
            let m = (a + b) / 2.0;
            let p = [o[0] + m * d[0], o[1] + m * d[1], o[2] + m * d[2]];
            assert_eq!([x, y, z], p.map(|c| (c / 0.5).floor() as usize));
        }
    }

    #[test]
    fn walk_tiles_random_rays_with_voxels_that_hold_their_pieces() {
        // rays in every direction class, including axis-parallel ones and ones through
        // voxel edges, over a dense grid: the pieces are contiguous, sum to the range, and
        // each piece's midpoint lies in the voxel the walk names
        let mut g = Grid::new([24, 24, 24], 0.5, [-6.0, -6.0, -6.0]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    let v = Voxel {
                        dye: 1,
                        concentration: 1.0,
                        label: 1,
                    };
                    g.set(x, y, z, v);
                }
            }
        }
        for k in 0..500u64 {
            let u = crate::rng::hash_uniforms::<6>(&[k]);
            let mut d = [u[0] - 0.5, u[1] - 0.5, u[2] - 0.5];
            match k % 5 {
                0 => d[0] = 0.0,
                1 => (d[0], d[1]) = (0.0, 0.0),
                2 => d[1] = d[0], // through edges when o is on a voxel corner
                _ => {}
            }
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|c| c / n);
            let mut o = [u[3] * 4.0 - 2.0, u[4] * 4.0 - 2.0, u[5] * 4.0 - 2.0];
            if k % 5 == 2 {
                o = o.map(|c| (c * 2.0).round() / 2.0);
            }
            let (s0, s1) = (-3.0, 3.0);
            let segs: Vec<Segment> = VoxelWalk::new(&g, o, d, d.map(|c| 1.0 / c), s0, s1).collect();
            assert!((segs[0].s_enter - s0).abs() < 1e-12, "ray {k}");
            assert!((segs[segs.len() - 1].s_leave - s1).abs() < 1e-12, "ray {k}");
            for w in segs.windows(2) {
                assert!((w[0].s_leave - w[1].s_enter).abs() < 1e-12, "ray {k}");
            }
            for q in &segs {
                assert!(q.s_leave > q.s_enter, "ray {k}");
                let m = (q.s_enter + q.s_leave) / 2.0;
                let p = [o[0] + m * d[0], o[1] + m * d[1], o[2] + m * d[2]];
                let v = p.map(|c| ((c + 6.0) / 0.5).floor() as usize);
                // a piece shorter than rounding may sit on a face: accept either side
                let near =
                    |a: usize, b: usize| a.abs_diff(b) <= usize::from(q.s_leave - q.s_enter < 1e-9);
                assert!(
                    near(v[0], q.ix) && near(v[1], q.iy) && near(v[2], q.iz),
                    "ray {k}: {:?} vs {:?}",
                    v,
                    (q.ix, q.iy, q.iz)
                );
            }
        }
    }

    #[test]
    fn walk_over_random_absent_bricks_sees_the_voxels_of_the_dense_walk() {
        // half the bricks absent at random: every ray, in every direction class, meets the
        // same occupied voxels over the same pieces as over the grid with every brick
        // present, and covers the range with contiguous pieces
        let (mut sparse, mut dense) = (
            Grid::new([40, 40, 40], 0.5, [-10.0; 3]),
            Grid::new([40, 40, 40], 0.5, [-10.0; 3]),
        );
        for z in 0..40 {
            for y in 0..40 {
                for x in 0..40 {
                    let brick = crate::rng::hash_uniforms::<1>(&[
                        (x / 8) as u64,
                        (y / 8) as u64,
                        (z / 8) as u64,
                    ])[0];
                    let v = Voxel {
                        dye: 1,
                        concentration: 1.0,
                        label: 1,
                    };
                    if brick < 0.5 {
                        sparse.set(x, y, z, v);
                        dense.set(x, y, z, v);
                    } else {
                        dense.set(
                            x,
                            y,
                            z,
                            Voxel {
                                label: 1,
                                ..Voxel::default()
                            },
                        );
                    }
                }
            }
        }
        for k in 0..400u64 {
            let u = crate::rng::hash_uniforms::<6>(&[k, 1]);
            let mut d = [u[0] - 0.5, u[1] - 0.5, u[2] - 0.5];
            match k % 4 {
                0 => d[0] = 0.0,
                1 => (d[0], d[1]) = (0.0, 0.0),
                _ => {}
            }
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|c| c / n);
            let o = [u[3] * 8.0 - 4.0, u[4] * 8.0 - 4.0, u[5] * 8.0 - 4.0];
            let walk = |g: &Grid| -> Vec<Segment> {
                VoxelWalk::new(g, o, d, d.map(|c| 1.0 / c), -9.0, 9.0).collect()
            };
            let (a, b) = (walk(&sparse), walk(&dense));
            // the same voxels, over the same pieces up to rounding (re-entering the grid
            // after a run of absent bricks computes the next faces afresh, where the dense
            // walk adds up its steps)
            let dyed = |s: &[Segment]| -> Vec<Segment> {
                s.iter().filter(|q| q.tag >> 24 == 1).copied().collect()
            };
            let (da, db) = (dyed(&a), dyed(&b));
            assert_eq!(da.len(), db.len(), "ray {k}");
            for (p, q) in da.iter().zip(&db) {
                assert_eq!((p.ix, p.iy, p.iz), (q.ix, q.iy, q.iz), "ray {k}");
                assert!((p.s_enter - q.s_enter).abs() < 1e-12, "ray {k}");
                assert!((p.s_leave - q.s_leave).abs() < 1e-12, "ray {k}");
            }
            assert!((a[0].s_enter + 9.0).abs() < 1e-12, "ray {k}");
            for w in a.windows(2) {
                assert!((w[0].s_leave - w[1].s_enter).abs() < 1e-12, "ray {k}");
            }
        }
    }

    #[test]
    fn walk_crosses_empty_bricks_in_one_step_and_sees_the_same_voxels() {
        // one occupied brick on the ray's path; the rest of the block is empty
        let mut sparse = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        let mut dense = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    let inside = x < 8 && (8..16).contains(&y) && (8..16).contains(&z);
                    let v = Voxel {
                        dye: if inside { 1 } else { 0 },
                        concentration: 1.0,
                        label: 1,
                    };
                    dense.set(
                        x,
                        y,
                        z,
                        if inside {
                            v
                        } else {
                            Voxel {
                                label: 1,
                                ..Voxel::default()
                            }
                        },
                    );
                    if inside {
                        sparse.set(x, y, z, v);
                    }
                }
            }
        }
        let a = segments(&sparse, 10.0);
        let b = segments(&dense, 10.0);
        assert!(a.len() < b.len(), "{} vs {}", a.len(), b.len());
        let occupied = |s: &[(usize, usize, usize, f64, f64, u32)]| -> Vec<(usize, usize, usize)> {
            s.iter()
                .filter(|x| x.5 >> 24 == 1)
                .map(|x| (x.0, x.1, x.2))
                .collect()
        };
        assert!(!occupied(&a).is_empty());
        assert_eq!(occupied(&a), occupied(&b));
        let len =
            |s: &[(usize, usize, usize, f64, f64, u32)]| s.iter().map(|x| x.4 - x.3).sum::<f64>();
        assert!((len(&a) - len(&b)).abs() < 1e-12);
        for w in a.windows(2) {
            assert!((w[0].4 - w[1].3).abs() < 1e-12);
        }
    }
}
