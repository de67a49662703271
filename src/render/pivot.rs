//! The transmittance of a pivoted sheet (docs/physics.md §18, eqs. (83)–(84)): the sheet's
//! direction swept uniformly over ±θ_p in the xy plane during the exposure, so each voxel
//! sees the mean over the sweep of exp(−τ_θ), τ_θ the optical depth along the tilted path
//! from where the light enters the block.
//!
//! For each of K directions, parallel rays one voxel apart (at the entry face) cross the
//! block; each ray's optical depth is summed exactly through the voxels it crosses (their
//! μ piecewise constant), and a voxel's entry face takes the depth of the two rays beside
//! its centre, linearly interpolated. No error accumulates along x: each ray is exact, the
//! interpolation between neighbours one voxel apart is the only smoothing.

use crate::physics::sheet::Propagation;
use rayon::prelude::*;

/// At most this many directions per sweep (the quadrature of eq. (84)).
pub const MAX_DIRECTIONS: usize = 96;

/// The sweep-averaged transmittance at the entry face of each voxel of a slab: voxel rows
/// `iy`, layers `iz`, all `nx` voxels along x.
#[derive(Clone, Debug)]
pub struct PivotMap {
    nx: usize,
    iy: (usize, usize),
    iz: (usize, usize),
    att: Vec<f32>,
    /// The directions K the sweep was averaged over.
    pub directions: usize,
}

/// The directions θ_k = −θ_p + (k + ½) 2θ_p / K of the midpoint rule over the sweep
/// (eq. (84)), K such that at the block's far face neighbouring directions stand at most
/// a voxel apart (K ≥ 2 θ_p L / v), within 2..=[`MAX_DIRECTIONS`].
pub fn directions(pivot_rad: f64, length_um: f64, voxel_um: f64) -> Vec<f64> {
    let want = (2.0 * pivot_rad * length_um / voxel_um).ceil();
    let k = if want.is_finite() {
        (want as usize).clamp(2, MAX_DIRECTIONS)
    } else {
        MAX_DIRECTIONS
    };
    let step = 2.0 * pivot_rad / k as f64;
    (0..k)
        .map(|i| -pivot_rad + (i as f64 + 0.5) * step)
        .collect()
}

impl PivotMap {
    /// Builds the map over layers `iz` and rows `iy` of a grid of `dims` voxels of `v` µm,
    /// the sheet travelling along `propagation` and swept over ±`pivot_rad`; `voxel(ix, iy,
    /// iz)` is a voxel's μ_ext(λ_ex) in µm⁻¹ and whether its transmittance is wanted (a dye
    /// voxel's; the others read 0). Outside the block in y the immersion medium does not
    /// attenuate.
    pub fn build(
        dims: [usize; 3],
        v: f64,
        iy: (usize, usize),
        iz: (usize, usize),
        propagation: Propagation,
        pivot_rad: f64,
        voxel: impl Fn(usize, usize, usize) -> (f64, bool) + Sync,
    ) -> Self {
        let [nx, ny, _] = dims;
        let thetas = directions(pivot_rad, nx as f64 * v, v);
        let rows = iy.1.saturating_sub(iy.0);
        let plane = nx * rows;
        let mut att = vec![0.0f32; plane * iz.1.saturating_sub(iz.0)];
        if plane > 0 {
            att.par_chunks_mut(plane).enumerate().for_each(|(k, out)| {
                let jz = iz.0 + k;
                // this layer's μ in propagation order: slab i is voxel column x_of(i)
                let x_of = |i: usize| match propagation {
                    Propagation::PlusX => i,
                    Propagation::MinusX => nx - 1 - i,
                };
                let mut mu_plane = vec![0.0f64; nx * ny];
                let mut need = vec![false; plane];
                for i in 0..nx {
                    for jy in 0..ny {
                        let (m, dye) = voxel(x_of(i), jy, jz);
                        mu_plane[i * ny + jy] = m;
                        if (iy.0..iy.1).contains(&jy) {
                            need[i * rows + jy - iy.0] = dye;
                        }
                    }
                }
                let mut sum = vec![0.0f64; plane];
                for &theta in &thetas {
                    layer(&mu_plane, &need, nx, ny, v, iy, theta, &mut sum);
                }
                let w = 1.0 / thetas.len() as f64;
                for i in 0..nx {
                    for r in 0..rows {
                        out[x_of(i) * rows + r] = (sum[i * rows + r] * w) as f32;
                    }
                }
            });
        }
        Self {
            nx,
            iy,
            iz,
            att,
            directions: thetas.len(),
        }
    }

    /// The sweep-averaged transmittance at the entry face of voxel (ix, iy, iz), if the
    /// map holds it.
    pub fn att(&self, ix: usize, iy: usize, iz: usize) -> Option<f64> {
        if ix >= self.nx || !(self.iy.0..self.iy.1).contains(&iy) {
            return None;
        }
        if !(self.iz.0..self.iz.1).contains(&iz) {
            return None;
        }
        let rows = self.iy.1 - self.iy.0;
        let k = ((iz - self.iz.0) * self.nx + ix) * rows + (iy - self.iy.0);
        self.att.get(k).map(|&a| a as f64)
    }

    /// Bytes the map takes.
    pub fn memory_bytes(&self) -> usize {
        self.att.len() * 4
    }

    /// Bytes a map over `nx` × `rows` × `layers` voxels takes.
    pub fn bytes_for(nx: usize, rows: usize, layers: usize) -> u64 {
        (nx * rows * layers) as u64 * 4
    }
}

/// Adds exp(−τ_θ) at the entry face of every voxel of one layer that `need`s it to `sum`
/// (both indexed slab i in propagation order, then row), for one direction θ: rays one
/// voxel apart at the entry face, each crossing slab i from y = u₀ + ℓ + i t to
/// u₀ + ℓ + (i + 1) t (in voxels, t = tan θ) over a path v / cos θ, its optical depth the
/// sum over the rows it crosses of μ times its share of the path in each (eq. (83)).
/// Rays one voxel apart share their position within a row at every face, so each slab is
/// one pattern for all of them.
#[allow(clippy::too_many_arguments)]
fn layer(
    mu: &[f64],
    need: &[bool],
    nx: usize,
    ny: usize,
    v: f64,
    iy: (usize, usize),
    theta: f64,
    sum: &mut [f64],
) {
    let (t, path) = (theta.tan(), v / theta.cos());
    let rows = iy.1 - iy.0;
    // rays through the row centres at the entry face (so that θ → 0 is the straight
    // sheet's exact τ), enough of them that u₀ + ℓ + i t brackets every row centre at
    // every face i ∈ [0, nx]: the first below ½ and the last above ny − ½ however they
    // drift
    let drift = nx as f64 * t;
    let u0 = -drift.max(0.0).ceil() - 0.5;
    let lines = ny + drift.abs().ceil() as usize + 3;
    let mut tau = vec![0.0f64; lines];
    for i in 0..nx {
        let base = u0 + i as f64 * t;
        // row iy.0 + r's centre lies between rays l₀ + r and l₀ + r + 1, at the same
        // fraction f for every row
        let rel = iy.0 as f64 + 0.5 - base;
        let l0 = rel.floor().clamp(0.0, (lines - rows - 1) as f64);
        let f = (rel - l0).clamp(0.0, 1.0);
        let l0 = l0 as usize;
        let (out, want) = (
            &mut sum[i * rows..(i + 1) * rows],
            &need[i * rows..(i + 1) * rows],
        );
        for r in 0..rows {
            if want[r] {
                let depth = tau[l0 + r] * (1.0 - f) + tau[l0 + r + 1] * f;
                out[r] += f64::from((-(depth as f32)).exp());
            }
        }
        advance(&mu[i * ny..(i + 1) * ny], base, t, path, &mut tau);
    }
}

/// Adds to each ray's depth `tau[ℓ]` its crossing of one slab, from y = `base` + ℓ to
/// `base` + ℓ + `t` (in voxels) over `path` µm: μ of each row of `col` times the share of
/// the path inside it (rows outside [0, ny) are the immersion medium, μ = 0).
fn advance(col: &[f64], base: f64, t: f64, path: f64, tau: &mut [f64]) {
    let ny = col.len() as isize;
    let mu = |j: isize| {
        if (0..ny).contains(&j) {
            col[j as usize]
        } else {
            0.0
        }
    };
    if t.abs() >= 1.0 {
        for (l, d) in tau.iter_mut().enumerate() {
            let ua = base + l as f64;
            *d += crossing(col, ua, ua + t, path);
        }
        return;
    }
    // every ray enters the slab in row j₀ + ℓ at fraction fa and leaves at fa + t: within
    // the row, or into the next row up or down by the same share for all of them
    let j0 = base.floor();
    let fa = base - j0;
    let fb = fa + t;
    let j0 = j0 as isize;
    if fb > 1.0 {
        let (w0, w1) = ((1.0 - fa) / t * path, (fb - 1.0) / t * path);
        for (l, d) in tau.iter_mut().enumerate() {
            let j = j0 + l as isize;
            *d += mu(j) * w0 + mu(j + 1) * w1;
        }
    } else if fb < 0.0 {
        let (w0, w1) = (fa / -t * path, -fb / -t * path);
        for (l, d) in tau.iter_mut().enumerate() {
            let j = j0 + l as isize;
            *d += mu(j) * w0 + mu(j - 1) * w1;
        }
    } else {
        for (l, d) in tau.iter_mut().enumerate() {
            *d += mu(j0 + l as isize) * path;
        }
    }
}

/// The optical depth of a ray crossing one slab from y = `ua` to `ub` (in voxels) over a
/// path `path` µm, however many rows it crosses (for |tan θ| ≥ 1).
fn crossing(col: &[f64], ua: f64, ub: f64, path: f64) -> f64 {
    let ny = col.len() as f64;
    let (lo, hi) = if ua <= ub { (ua, ub) } else { (ub, ua) };
    let mu_at = |j: f64| -> f64 {
        if j < 0.0 || j >= ny {
            0.0
        } else {
            col[j as usize]
        }
    };
    let (jl, jh) = (lo.floor(), hi.floor());
    if jl == jh || hi - lo <= 0.0 {
        return mu_at(jl) * path;
    }
    let span = hi - lo;
    let mut depth = mu_at(jl) * (jl + 1.0 - lo) / span;
    let mut j = jl + 1.0;
    while j < jh {
        depth += mu_at(j) / span;
        j += 1.0;
    }
    depth += mu_at(jh) * (hi - jh) / span;
    depth * path
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sweep mean of exp(−μ x / cos θ) over ±θ_p, by Simpson's rule on 2000 panels
    /// (error far below 1e-9 for these smooth integrands).
    fn sweep_mean(mu: f64, x: f64, tp: f64) -> f64 {
        let n = 2000;
        let h = 2.0 * tp / n as f64;
        let f = |th: f64| (-mu * x / th.cos()).exp();
        let mut s = f(-tp) + f(tp);
        for k in 1..n {
            s += f(-tp + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0 / (2.0 * tp)
    }

    #[test]
    fn in_a_uniform_medium_each_voxel_sees_the_sweep_mean_of_its_slanted_depth() {
        // 80 × 120 voxels of 0.5 µm, μ = 0.05 /µm, swept ±10°: away from the block's sides
        // in y every ray to a voxel stays inside, so τ_θ = μ x / cos θ exactly and the map
        // is the midpoint rule (K = 28 directions) of the sweep mean: its error is
        // (2θ_p)² / (24 K²) · max|f''| ≲ 1e-5 of the mean here
        let (nx, ny, v, mu) = (80, 120, 0.5, 0.05);
        let tp = 10f64.to_radians();
        for prop in [Propagation::PlusX, Propagation::MinusX] {
            let m = PivotMap::build([nx, ny, 1], v, (0, ny), (0, 1), prop, tp, |_, _, _| {
                (mu, true)
            });
            assert_eq!(m.directions, 28);
            for i in [0, 10, 40, 79] {
                let ix = match prop {
                    Propagation::PlusX => i,
                    Propagation::MinusX => nx - 1 - i,
                };
                let x = i as f64 * v;
                let want = sweep_mean(mu, x, tp);
                let got = m.att(ix, 60, 0).unwrap_or(f64::NAN);
                assert!(
                    (got / want - 1.0).abs() < 2e-5,
                    "{prop:?} i {i}: {got} {want}"
                );
            }
        }
    }

    #[test]
    fn near_a_side_the_slanted_light_enters_through_it_and_is_attenuated_less() {
        // in the last row, half the sweep's rays come in through the side face y = ny
        // (the immersion medium there does not attenuate)
        let (nx, ny, v, mu) = (80, 60, 0.5, 0.1);
        let tp = 20f64.to_radians();
        let m = PivotMap::build(
            [nx, ny, 1],
            v,
            (0, ny),
            (0, 1),
            Propagation::PlusX,
            tp,
            |_, _, _| (mu, true),
        );
        let (mid, side) = (m.att(60, 30, 0), m.att(60, ny - 1, 0));
        assert!(side > mid, "{side:?} {mid:?}");
    }

    #[test]
    fn an_absorber_casts_a_shadow_spread_over_the_sweep() {
        // one opaque-ish column of rows 28..32 at x slab 10: without a sweep (θ_p → 0) the
        // rows behind it are dark and the others lit; swept ±20°, far behind it the shadow
        // is spread over ±tan 20° · distance, shallower and wider
        let (nx, ny, v) = (100, 60, 0.5);
        let mu = |ix: usize, iy: usize, _: usize| {
            let m = if ix == 10 && (28..32).contains(&iy) {
                4.0
            } else {
                0.0
            };
            (m, true)
        };
        let narrow = PivotMap::build(
            [nx, ny, 1],
            v,
            (0, ny),
            (0, 1),
            Propagation::PlusX,
            1e-6,
            mu,
        );
        let wide = PivotMap::build(
            [nx, ny, 1],
            v,
            (0, ny),
            (0, 1),
            Propagation::PlusX,
            0.35,
            mu,
        );
        let a = |m: &PivotMap, iy| m.att(90, iy, 0).unwrap_or(f64::NAN);
        // τ through the column = 4 × 0.5 = 2: e^{−2} behind it
        assert!(
            (a(&narrow, 30) - (-2.0f64).exp()).abs() < 1e-6,
            "{}",
            a(&narrow, 30)
        );
        assert!((a(&narrow, 20) - 1.0).abs() < 1e-12);
        assert!(a(&wide, 30) > 0.8, "{}", a(&wide, 30));
        assert!(a(&wide, 20) < 1.0 - 1e-3, "{}", a(&wide, 20));
        // the light removed across a row is moved, and grows only as the slanted rays
        // cross more of the column: a path 1/cos θ longer through it and a band
        // 4 + |tan θ| rows wide, at most 1/cos 0.35 · (4 + tan 0.35)/4 = 1.16 times
        let lost = |m: &PivotMap| (0..ny).map(|iy| 1.0 - a(m, iy)).sum::<f64>();
        let ratio = lost(&wide) / lost(&narrow);
        assert!((1.0..1.16).contains(&ratio), "{ratio}");
    }
}
