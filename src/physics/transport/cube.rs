//! A homogeneous box whose faces are index-matched to the outside: a photon that reaches a
//! face leaves and is gone (the geometry of MCX's `cube60` benchmark, `lsfm
//! bench-transport`).

use super::walk::{Boundary, Crossing, Photon};
use crate::rng::SampleStream;
use glam::DVec3;

/// The axis-aligned box [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchedBox {
    pub lo: DVec3,
    pub hi: DVec3,
}

impl MatchedBox {
    /// Distance along `p.dir` from `p.pos` (inside) to the nearest face ahead.
    pub fn distance(&self, p: &Photon) -> f64 {
        let mut t = f64::INFINITY;
        for k in 0..3 {
            let d = p.dir[k];
            let tk = if d > 0.0 {
                (self.hi[k] - p.pos[k]) / d
            } else if d < 0.0 {
                (self.lo[k] - p.pos[k]) / d
            } else {
                f64::INFINITY
            };
            t = t.min(tk);
        }
        t.max(0.0)
    }
}

impl Boundary for MatchedBox {
    type Exit = ();

    #[inline]
    fn hit_within(&self, p: &Photon, s: f64) -> Option<f64> {
        let end = p.pos + p.dir * s;
        if end.cmpge(self.lo).all() && end.cmple(self.hi).all() {
            return None;
        }
        Some(self.distance(p))
    }

    #[inline]
    fn cross(&self, _: &mut Photon, _: &mut SampleStream) -> Crossing<()> {
        Crossing::Leaves(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::transport::walk::{walk, Fate, Medium};

    #[test]
    fn an_absorbing_box_transmits_the_beer_lambert_fraction() {
        // no scattering: the pencil beam crosses 3 units of a μa = 0.5 box, so it leaves
        // with probability e^{−1.5}; binomial SE √(p(1 − p)/n)
        let b = MatchedBox {
            lo: DVec3::new(-1.0, -1.0, 0.0),
            hi: DVec3::new(1.0, 1.0, 3.0),
        };
        let m = Medium::new(0.5, 0.0, 0.0).unwrap();
        let n = 100_000u64;
        let mut escaped = 0u64;
        for i in 0..n {
            let mut p = Photon::launch(DVec3::ZERO, DVec3::Z);
            let f = walk(&b, &m, &mut p, f64::INFINITY, &mut SampleStream::new(7, i));
            if f == Fate::Escaped(()) {
                assert!((p.pos.z - 3.0).abs() < 1e-12 && (p.path - 3.0).abs() < 1e-12);
                escaped += 1;
            }
        }
        let e = (-1.5f64).exp();
        let got = escaped as f64 / n as f64;
        assert!(
            (got - e).abs() < 4.0 * (e * (1.0 - e) / n as f64).sqrt(),
            "{got} vs {e}"
        );
    }

    #[test]
    fn distance_is_to_the_nearest_face_ahead() {
        let b = MatchedBox {
            lo: DVec3::ZERO,
            hi: DVec3::splat(10.0),
        };
        let p = Photon::launch(DVec3::new(2.0, 5.0, 9.0), DVec3::new(-0.6, 0.0, 0.8));
        // x face at 2/0.6 = 3.33, z face at 1/0.8 = 1.25
        assert!((b.distance(&p) - 1.25).abs() < 1e-15);
        let p = Photon::launch(DVec3::new(2.0, 5.0, 5.0), DVec3::new(0.0, -1.0, 0.0));
        assert_eq!(b.distance(&p), 5.0);
    }
}
