//! The random walk of one photon (docs/physics.md §14, eqs. (57), (58), (64)): free paths
//! sampled in optical depth, analog absorption at each collision, Henyey–Greenstein
//! scattering, and a [`Boundary`] that decides what happens where the medium ends.
//!
//! Absorption is analog: at a collision the photon is absorbed with probability
//! μa/μt and scattered otherwise, so every photon ends as exactly one outcome (escaped
//! through some exit, absorbed, or stopped by the time gate) and a fraction is a mean of
//! indicator values, whose variance is p(1 − p) per photon (eq. (61)). (Weighting by the
//! albedo instead, with Russian roulette, lowers that variance where absorption is strong
//! but then splits a photon's energy between outcomes; for the albedos of tissue, near 1,
//! the two differ little.)

use super::phase::scatter_hg;
use crate::rng::SampleStream;
use glam::DVec3;
use thiserror::Error;

/// A homogeneous medium: absorption and scattering coefficients (per unit length, any unit
/// the caller's lengths share) and the Henyey–Greenstein anisotropy g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Medium {
    mu_a: f64,
    mu_s: f64,
    g: f64,
}

/// A medium's coefficient outside its range.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MediumError {
    #[error("the absorption coefficient must be ≥ 0 and finite, got {0}")]
    Absorption(f64),
    #[error("the scattering coefficient must be ≥ 0 and finite, got {0}")]
    Scattering(f64),
    #[error("the medium must absorb or scatter (μa + μs > 0), got μa {0}, μs {1}")]
    Empty(f64, f64),
    #[error("the anisotropy g must be > −1 and < 1, got {0}")]
    Anisotropy(f64),
}

impl Medium {
    /// μa, μs ≥ 0 and finite with μa + μs > 0; g ∈ (−1, 1).
    pub fn new(mu_a: f64, mu_s: f64, g: f64) -> Result<Self, MediumError> {
        if !(mu_a.is_finite() && mu_a >= 0.0) {
            return Err(MediumError::Absorption(mu_a));
        }
        if !(mu_s.is_finite() && mu_s >= 0.0) {
            return Err(MediumError::Scattering(mu_s));
        }
        if mu_a + mu_s <= 0.0 {
            return Err(MediumError::Empty(mu_a, mu_s));
        }
        if !(g > -1.0 && g < 1.0) {
            return Err(MediumError::Anisotropy(g));
        }
        Ok(Self { mu_a, mu_s, g })
    }

    pub fn mu_a(&self) -> f64 {
        self.mu_a
    }
    pub fn mu_s(&self) -> f64 {
        self.mu_s
    }
    pub fn g(&self) -> f64 {
        self.g
    }
    /// μt = μa + μs (> 0).
    pub fn mu_t(&self) -> f64 {
        self.mu_a + self.mu_s
    }
    /// The single-scattering albedo μs/μt.
    pub fn albedo(&self) -> f64 {
        self.mu_s / self.mu_t()
    }
}

/// A photon in flight: where it is, where it goes (a unit vector), how far it has
/// travelled since it was launched and how often it has scattered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    pub pos: DVec3,
    pub dir: DVec3,
    pub path: f64,
    pub scatterings: u32,
}

impl Photon {
    /// A photon at `pos` going along the unit vector `dir`, not yet travelled.
    pub fn launch(pos: DVec3, dir: DVec3) -> Self {
        Self {
            pos,
            dir,
            path: 0.0,
            scatterings: 0,
        }
    }

    #[inline]
    fn advance(&mut self, s: f64) {
        self.pos += self.dir * s;
        self.path += s;
    }
}

/// What the photon does on the boundary it has reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing<E> {
    /// Sent back into the medium (its direction changed by the boundary).
    Stays,
    /// Gone through the exit `E`.
    Leaves(E),
}

/// Where the medium ends, for the walk: whether a straight step leaves the medium and how
/// far the boundary is along it, and what the boundary does with a photon that reaches it.
pub trait Boundary {
    /// The ways out (faces, for example).
    type Exit: Copy;
    /// `None` when the step of length `s` from `p.pos` along `p.dir` ends inside the medium
    /// (the end point, computed as `p.pos + s·p.dir`, is inside); otherwise the distance
    /// along `p.dir` to the boundary, ≥ 0. (Asking about the step, not the distance, lets
    /// a collision inside cost no division.)
    fn hit_within(&self, p: &Photon, s: f64) -> Option<f64>;
    /// The photon has reached the boundary: put it exactly on it and reflect it back in,
    /// or let it leave. Random numbers, if needed, come from `stream`.
    fn cross(&self, p: &mut Photon, stream: &mut SampleStream) -> Crossing<Self::Exit>;
}

/// How a walk ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate<E> {
    /// Left the medium through an exit.
    Escaped(E),
    /// Absorbed at a collision.
    Absorbed,
    /// Still in the medium when its path reached the time gate's length.
    Gated,
}

/// The optical depth to the next collision, −ln(1 − ξ) ≥ 0 from a uniform ξ ∈ [0, 1)
/// (eq. (57)): finite for every ξ the streams give (multiples of 2⁻⁵³, so 1 − ξ is exact
/// and ≥ 2⁻⁵³).
#[inline]
pub fn optical_depth(xi: f64) -> f64 {
    -(1.0 - xi).ln()
}

/// The speed of light in vacuum, mm/ns.
pub const C_MM_PER_NS: f64 = 299.792_458;

/// The path a photon travels in time `t_ns` in a medium of refractive index `n`, mm: a time
/// gate as a path length, c t / n (eq. (64)).
pub fn gate_path_mm(t_ns: f64, n: f64) -> f64 {
    C_MM_PER_NS * t_ns / n
}

/// Walks `p` through the homogeneous medium `m` inside `boundary` until it escapes, is
/// absorbed or has travelled `max_path` (the time gate, eq. (64); +∞ for none), with every
/// random number from `stream`. The optical depth left when the photon reaches the
/// boundary and is sent back in is carried on (eq. (58)); exact here, and what a medium
/// that changes across a boundary needs.
pub fn walk<B: Boundary>(
    boundary: &B,
    m: &Medium,
    p: &mut Photon,
    max_path: f64,
    stream: &mut SampleStream,
) -> Fate<B::Exit> {
    let mu_t = m.mu_t();
    let albedo = m.albedo();
    loop {
        let mut tau = optical_depth(stream.uniform());
        loop {
            let s = tau / mu_t;
            let hit = boundary.hit_within(p, s);
            let step = hit.unwrap_or(s);
            if p.path + step > max_path {
                p.advance(max_path - p.path);
                return Fate::Gated;
            }
            p.advance(step);
            let Some(to_boundary) = hit else {
                break;
            };
            tau = (tau - mu_t * to_boundary).max(0.0);
            if let Crossing::Leaves(e) = boundary.cross(p, stream) {
                return Fate::Escaped(e);
            }
        }
        // a collision: absorbed with probability 1 − albedo (analog), else scattered
        if stream.uniform() >= albedo {
            return Fate::Absorbed;
        }
        p.dir = scatter_hg(p.dir, m.g, stream);
        p.scatterings += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::hash_key;

    /// An infinite medium: the photon never meets a boundary.
    struct Unbounded;
    impl Boundary for Unbounded {
        type Exit = ();
        fn hit_within(&self, _: &Photon, _: f64) -> Option<f64> {
            None
        }
        fn cross(&self, _: &mut Photon, _: &mut SampleStream) -> Crossing<()> {
            Crossing::Leaves(())
        }
    }

    #[test]
    fn free_paths_are_exponential_with_mean_one_over_mu_t() {
        let n = 200_000u64;
        let key = hash_key(&[0x57a1]);
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let t = optical_depth(SampleStream::new(key, i).uniform());
            s += t;
            s2 += t * t;
        }
        let (m, v) = (s / n as f64, s2 / n as f64 - (s / n as f64).powi(2));
        // Exp(1): mean 1, variance 1; SE of the mean 1/√n = 2.2e-3
        assert!((m - 1.0).abs() < 4.0 * (1.0 / n as f64).sqrt(), "{m}");
        assert!((v - 1.0).abs() < 0.03, "{v}");
        assert_eq!(optical_depth(0.0), 0.0);
        assert!(optical_depth(1.0 - f64::EPSILON / 2.0).is_finite());
    }

    #[test]
    fn in_an_unbounded_medium_the_path_to_absorption_has_mean_one_over_mu_a() {
        // analog absorption: the path until absorption is Exp(μa) whatever μs and g are
        let m = Medium::new(0.2, 1.8, 0.8).unwrap();
        let n = 50_000u64;
        let key = hash_key(&[0xab5]);
        let (mut s, mut s2, mut scat) = (0.0, 0.0, 0u64);
        for i in 0..n {
            let mut p = Photon::launch(DVec3::ZERO, DVec3::Z);
            let f = walk(
                &Unbounded,
                &m,
                &mut p,
                f64::INFINITY,
                &mut SampleStream::new(key, i),
            );
            assert_eq!(f, Fate::Absorbed);
            s += p.path;
            s2 += p.path * p.path;
            scat += p.scatterings as u64;
        }
        let nf = n as f64;
        let mean = s / nf;
        let se = ((s2 / nf - mean * mean) / (nf - 1.0)).sqrt();
        assert!((mean - 5.0).abs() < 4.0 * se, "{mean} ± {se}");
        // scatterings before absorption: geometric with mean albedo/(1 − albedo) = 9;
        // its standard deviation √(0.9)/0.1 = 9.5, SE 0.042
        let ms = scat as f64 / nf;
        assert!((ms - 9.0).abs() < 4.0 * 9.5 / nf.sqrt(), "{ms}");
    }

    #[test]
    fn the_time_gate_stops_a_photon_at_its_length() {
        let m = Medium::new(0.0, 1.0, 0.0).unwrap();
        let mut p = Photon::launch(DVec3::ZERO, DVec3::Z);
        let f = walk(&Unbounded, &m, &mut p, 7.5, &mut SampleStream::new(1, 2));
        assert_eq!(f, Fate::Gated);
        assert_eq!(p.path, 7.5);
    }

    #[test]
    fn media_out_of_range_are_refused() {
        assert_eq!(
            Medium::new(-1.0, 1.0, 0.0),
            Err(MediumError::Absorption(-1.0))
        );
        assert!(matches!(
            Medium::new(0.0, f64::NAN, 0.0),
            Err(MediumError::Scattering(_))
        ));
        assert_eq!(
            Medium::new(0.0, 0.0, 0.0),
            Err(MediumError::Empty(0.0, 0.0))
        );
        assert_eq!(
            Medium::new(0.1, 1.0, 1.0),
            Err(MediumError::Anisotropy(1.0))
        );
        assert!(Medium::new(0.1, 1.0, -0.999).is_ok());
    }
}
