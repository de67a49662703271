//! Index steps inside the block (docs/physics.md §24, §25): where an object's medium has a
//! refractive index other than its neighbour's, light meets a voxel face between the two
//! indices, the face's axis its normal. The sheet crosses the x faces at normal incidence and
//! keeps T₀ of its light at each (eq. (144)); a camera ray traced back from the objective
//! reflects or refracts at each face it meets (eqs. (145)–(147)).

use crate::physics::transport::fresnel::{reflect, reflectance, refract};
use crate::render::walk::Segment;
use crate::scene::Scene;
use crate::specimen::Grid;
use glam::DVec3;

/// The refractive index of each medium index of the grid (0 the background's), for a
/// scene whose objects' media change the index somewhere.
#[derive(Clone, Debug, PartialEq)]
pub struct IndexSteps {
    n: Vec<f64>,
}

/// What a camera ray traced back does at a face between two indices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crossing {
    /// Mirrored, its radiance factor 1 (eq. (146)).
    Reflected(DVec3),
    /// Refracted into the far side, its radiance times (n_near/n_far)² (eq. (147)).
    Refracted(DVec3, f64),
}

impl IndexSteps {
    /// The scene's indices per medium index, where some voxel's medium has an index other
    /// than the background's; `None` otherwise (every path is then the one without steps).
    pub fn of(scene: &Scene) -> Option<Self> {
        scene.refractive_indices().map(|n| Self { n })
    }

    /// The index of medium index `m` (the background's for one out of range).
    #[inline]
    pub fn index(&self, m: u8) -> f64 {
        index_of(&self.n, m)
    }
}

/// The index of medium index `m` in `n` (each medium index's n, the background's first):
/// the background's for one out of range.
#[inline]
pub fn index_of(n: &[f64], m: u8) -> f64 {
    n.get(m as usize).or(n.first()).copied().unwrap_or(1.0)
}

/// The voxel face through which a ray from `o` along `d` enters `seg`'s voxel (the one the
/// segment is named by): of the voxel's near faces, the one reached last (a voxel's entry
/// parameter is the largest of its slabs'). Its axis, and its coordinate along that axis.
pub fn entry_face(g: &Grid, seg: &Segment, o: [f64; 3], d: [f64; 3]) -> (usize, f64) {
    let i = [seg.ix, seg.iy, seg.iz];
    let mut best = (f64::NEG_INFINITY, 2, 0.0);
    for k in 0..3 {
        if d[k] == 0.0 {
            continue;
        }
        let face = g.origin_um[k] + (i[k] + (d[k] < 0.0) as usize) as f64 * g.voxel_um;
        let s = (face - o[k]) / d[k];
        if s > best.0 {
            best = (s, k, face);
        }
    }
    (best.1, best.2)
}

/// The optical depth −ln T₀ that a face between `n1` and `n2` adds to the sheet's
/// attenuation, crossed at normal incidence: T₀ = 1 − ((n₁ − n₂)/(n₁ + n₂))² (eq. (144));
/// 0 between equal indices.
#[inline]
pub fn normal_step_depth(n1: f64, n2: f64) -> f64 {
    if n1 == n2 {
        return 0.0;
    }
    -(1.0 - reflectance(n1, n2, 1.0)).ln()
}

/// A camera ray traced back from the objective along `u` (against the light) that meets a
/// face normal to `axis` from index `n_near` into `n_far`: it reflects with probability R(θ)
/// (cos θ = |u_axis|; 1 beyond the critical angle, where no direction on the far side
/// refracts into u) and refracts otherwise (eq. (145)). `xi` gives the one uniform number
/// the choice takes, called only where 0 < R < 1.
#[inline]
pub fn cross(u: DVec3, axis: usize, n_near: f64, n_far: f64, xi: impl FnOnce() -> f64) -> Crossing {
    let mut normal = DVec3::ZERO;
    // facing back toward the side the traced ray comes from
    normal[axis] = if u[axis] > 0.0 { -1.0 } else { 1.0 };
    let r = reflectance(n_near, n_far, u[axis].abs());
    let reflects = r >= 1.0 || (r > 0.0 && xi() < r);
    match (reflects, refract(u, normal, n_near, n_far)) {
        (false, Some(t)) => {
            let k = n_near / n_far;
            Crossing::Refracted(t, k * k)
        }
        _ => Crossing::Reflected(reflect(u, normal)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_step_keeps_one_minus_the_normal_reflectance() {
        let r0 = ((1.45f64 - 1.33) / (1.45 + 1.33)).powi(2);
        let t = (-normal_step_depth(1.33, 1.45)).exp();
        assert!((t - (1.0 - r0)).abs() < 1e-15, "{t}");
        assert!((r0 - 1.864e-3).abs() < 1e-6, "{r0}");
        assert_eq!(normal_step_depth(1.4, 1.4), 0.0);
        assert_eq!(normal_step_depth(1.33, 1.45), normal_step_depth(1.45, 1.33));
    }

    #[test]
    fn a_traced_ray_refracts_by_snell_and_reflects_totally_beyond_the_critical_angle() {
        // from 1.33 into 1.45 through a z face: sin θ scales by 1.33/1.45, the factor is
        // (1.33/1.45)², and the choice takes the uniform given
        let th = 0.6f64;
        let u = DVec3::new(th.sin(), 0.0, -th.cos());
        match cross(u, 2, 1.33, 1.45, || 0.5) {
            Crossing::Refracted(t, k) => {
                assert!((t.x - th.sin() * 1.33 / 1.45).abs() < 1e-14 && t.z < 0.0);
                assert!((t.length() - 1.0).abs() < 1e-14);
                assert!((k - (1.33f64 / 1.45).powi(2)).abs() < 1e-15);
            }
            c => panic!("{c:?}"),
        }
        // ξ below R reflects: mirrored in z
        assert_eq!(
            cross(u, 2, 1.33, 1.45, || 0.0),
            Crossing::Reflected(DVec3::new(u.x, 0.0, -u.z))
        );
        // from 1.45 into 1.33 beyond asin(1.33/1.45) ≈ 66.5°: reflected, no number drawn
        let th = 1.2f64;
        let u = DVec3::new(th.sin(), 0.0, -th.cos());
        let c = cross(u, 2, 1.45, 1.33, || {
            panic!("no number beyond the critical angle")
        });
        assert_eq!(c, Crossing::Reflected(DVec3::new(u.x, 0.0, -u.z)));
        // through an x face along −x
        match cross(DVec3::new(-1.0, 0.0, 0.0), 0, 1.45, 1.33, || 0.9) {
            Crossing::Refracted(t, _) => assert!((t - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-15),
            c => panic!("{c:?}"),
        }
    }
}
