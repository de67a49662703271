//! The block's faces against the immersion medium around it (docs/physics.md §22): the
//! sheet's transmission into the block at normal incidence, eq. (120); light leaving through
//! a face, refracted by Snell's law and transmitted 1 − R (eqs. (59)–(60)), or reflected back
//! in; and a camera ray traced back from the immersion into the block, with the radiance
//! factor t (n_out/n_block)² of eq. (121).

use crate::physics::transport::fresnel::{reflectance, refract};
use glam::DVec3;

/// The refractive indices inside and outside the block, where they differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Faces {
    pub n_block: f64,
    pub n_outside: f64,
}

/// The unit normal of face `face` (−x, +x, −y, +y, −z, +z), pointing out of the block.
#[inline]
pub fn outward_normal(face: usize) -> DVec3 {
    let mut n = DVec3::ZERO;
    n[face / 2] = if face % 2 == 1 { 1.0 } else { -1.0 };
    n
}

/// Where the line o + s d leaves the box [lo, hi] going along d, whether o is inside it
/// or not: the least over the axes of the parameter at which the line crosses the bound
/// it runs toward, and that face (−x, +x, −y, +y, −z, +z); (∞, 0) for d = 0. Meaningful
/// where the line meets the box.
#[inline]
pub fn leaving_face(o: [f64; 3], d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for k in 0..3 {
        let (s, face) = if d[k] > 0.0 {
            ((hi[k] - o[k]) / d[k], 2 * k + 1)
        } else if d[k] < 0.0 {
            ((lo[k] - o[k]) / d[k], 2 * k)
        } else {
            continue;
        };
        if s < best.0 {
            best = (s, face);
        }
    }
    best
}

impl Faces {
    /// The faces between `n_block` and `n_outside`; `None` where the indices are equal,
    /// since the faces then do nothing (every formula below is the identity).
    pub fn between(n_block: f64, n_outside: f64) -> Option<Self> {
        (n_block != n_outside).then_some(Self { n_block, n_outside })
    }

    /// The fraction of the sheet that enters the block through its entry face at normal
    /// incidence, 1 − ((n_out − n_block)/(n_out + n_block))² (eq. (120)).
    pub fn entry_transmission(&self) -> f64 {
        1.0 - reflectance(self.n_outside, self.n_block, 1.0)
    }

    /// The reflectance, from inside, of light meeting face `face` along `d`.
    #[inline]
    pub fn reflectance_inside(&self, d: DVec3, face: usize) -> f64 {
        reflectance(self.n_block, self.n_outside, d[face / 2].abs())
    }

    /// Light leaving the block through `face` along `d`: its direction outside and the
    /// fraction transmitted (1 − R); `None` beyond the critical angle.
    #[inline]
    pub fn leave(&self, d: DVec3, face: usize) -> Option<(DVec3, f64)> {
        let n = outward_normal(face);
        // refract takes the normal facing back toward the side the light comes from
        let out = refract(d, -n, self.n_block, self.n_outside)?;
        Some((out, 1.0 - self.reflectance_inside(d, face)))
    }

    /// A camera ray that reaches the objective along `w_out` after leaving through
    /// `face`: the direction it had inside the block and the factor its radiance takes
    /// across the face, t (n_out/n_block)² (eq. (121)); `None` where no direction inside
    /// refracts into `w_out` (n_block < n_out beyond the critical angle).
    #[inline]
    pub fn camera_ray_inside(&self, w_out: DVec3, face: usize) -> Option<(DVec3, f64)> {
        let n = outward_normal(face);
        // traced back: from the immersion into the block along −w_out
        let back = refract(-w_out, n, self.n_outside, self.n_block)?;
        let inside = -back;
        let t = 1.0 - self.reflectance_inside(inside, face);
        let r = self.n_outside / self.n_block;
        Some((inside, t * r * r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_camera_ray_traced_back_leaves_along_itself() {
        // the direction inside that camera_ray_inside gives refracts out into the camera's
        // direction again, with the same transmission, for rays through the top and a side
        for (nb, no) in [(1.45, 1.33), (1.33, 1.45), (1.38, 1.0)] {
            let f = Faces::between(nb, no).unwrap_or_else(|| panic!("differ"));
            for face in [5, 1] {
                for th in [0.0f64, 0.2, 0.45] {
                    let w = match face {
                        5 => DVec3::new(th.sin(), 0.0, th.cos()),
                        _ => DVec3::new(th.cos(), 0.0, th.sin()),
                    };
                    let Some((inside, gain)) = f.camera_ray_inside(w, face) else {
                        assert!(nb < no, "{nb} {no} {face} {th}");
                        continue;
                    };
                    let (out, t) = f.leave(inside, face).unwrap_or_else(|| panic!("leaves"));
                    assert!((out - w).length() < 1e-12, "{out} vs {w}");
                    let r = no / nb;
                    assert!((gain - t * r * r).abs() < 1e-12);
                    assert!(t > 0.9 && t <= 1.0, "{t}");
                }
            }
        }
    }

    #[test]
    fn the_solid_angle_inside_maps_onto_the_one_outside() {
        // n² cos θ dΩ is the same on both sides of the face (the étendue): integrating
        // (n_out/n_block)² over the camera's cone outside, weighted by cos θ_out / cos θ_in,
        // gives the solid angle of its preimage inside, 2π(1 − cos θ_in,max)
        let (nb, no) = (1.45, 1.33);
        let f = Faces::between(nb, no).unwrap_or_else(|| panic!("differ"));
        let sin_out_max = 0.5 / no;
        let m = 20_000;
        let th_max = sin_out_max.asin();
        let mut sum = 0.0;
        for i in 0..m {
            let th = (i as f64 + 0.5) / m as f64 * th_max;
            let w = DVec3::new(th.sin(), 0.0, th.cos());
            let (inside, _) = f
                .camera_ray_inside(w, 5)
                .unwrap_or_else(|| panic!("enters"));
            let r = no / nb;
            sum += r * r * th.cos() / inside.z * 2.0 * std::f64::consts::PI * th.sin() * th_max
                / m as f64;
        }
        let cos_in_max = (1.0 - (0.5 / nb) * (0.5 / nb)).sqrt();
        let exact = 2.0 * std::f64::consts::PI * (1.0 - cos_in_max);
        assert!((sum - exact).abs() < 1e-6 * exact, "{sum} vs {exact}");
    }

    #[test]
    fn equal_indices_make_no_faces_and_the_entry_loses_the_normal_reflectance() {
        assert!(Faces::between(1.33, 1.33).is_none());
        let f = Faces::between(1.45, 1.33).unwrap_or_else(|| panic!("differ"));
        let r = ((1.45f64 - 1.33) / (1.45 + 1.33)).powi(2);
        assert!((f.entry_transmission() - (1.0 - r)).abs() < 1e-15);
        assert_eq!(
            leaving_face([0.0; 3], [0.0, 0.0, 1.0], [-1.0; 3], [1.0; 3]),
            (1.0, 5)
        );
        // from outside, beyond the far face: negative, and still the face it runs toward
        let (s, face) = leaving_face([0.0, 0.0, 3.0], [0.0, 0.0, 1.0], [-1.0; 3], [1.0; 3]);
        assert_eq!((s, face), (-2.0, 5));
    }
}
