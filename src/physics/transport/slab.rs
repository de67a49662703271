//! A plane-parallel slab under collimated light at normal incidence (`lsfm slab`): the
//! slab fills 0 ≤ z ≤ b in units of the mean free path 1/μt (b the optical thickness), with
//! albedo a (μs = a, μa = 1 − a in those units), anisotropy g and index n, between a
//! half-space of index n_above (z < 0, where the light comes from) and one of n_below.
//! Each photon is either reflected at the first surface (specular), or enters and is
//! walked (docs/physics.md §14) until it leaves through the top (reflected) or the bottom
//! (transmitted) or is absorbed; the Fresnel reflections at both faces are sampled, with
//! total internal reflection.

use super::fresnel::reflectance;
use super::tally::Fraction;
use super::walk::{walk, Boundary, Crossing, Fate, Medium, Photon};
use crate::rng::SampleStream;
use glam::DVec3;
use serde::Serialize;
use thiserror::Error;

/// The slab's parameters as a user gives them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SlabParams {
    pub albedo: f64,
    pub optical_thickness: f64,
    pub g: f64,
    pub n: f64,
    pub n_above: f64,
    pub n_below: f64,
}

impl SlabParams {
    /// A slab of `albedo`, optical thickness `b`, anisotropy `g` and index `n` with air
    /// (n = 1) above and below.
    pub fn in_air(albedo: f64, b: f64, g: f64, n: f64) -> Self {
        SlabParams {
            albedo,
            optical_thickness: b,
            g,
            n,
            n_above: 1.0,
            n_below: 1.0,
        }
    }
}

/// Which of the [`SlabParams`] is out of range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlabParam {
    Albedo,
    OpticalThickness,
    G,
    N,
    NAbove,
    NBelow,
}

impl std::fmt::Display for SlabParam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SlabParam::Albedo => "albedo",
            SlabParam::OpticalThickness => "optical thickness",
            SlabParam::G => "anisotropy g",
            SlabParam::N => "slab refractive index",
            SlabParam::NAbove => "refractive index above",
            SlabParam::NBelow => "refractive index below",
        })
    }
}

/// A slab parameter outside its range: which, the range, the value given.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{param}: must be {range}, got {value}")]
pub struct SlabError {
    pub param: SlabParam,
    pub range: &'static str,
    pub value: f64,
}

/// A validated slab.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slab {
    params: SlabParams,
    medium: Medium,
    /// Specular reflectance of the first surface at normal incidence.
    r_specular: f64,
}

impl Slab {
    /// Albedo in [0, 1], optical thickness ≥ 0 and finite, g in (−1, 1), the three indices
    /// ≥ 1 and finite.
    pub fn new(params: SlabParams) -> Result<Self, SlabError> {
        let p = params;
        let bad = |param, range, value| {
            Err(SlabError {
                param,
                range,
                value,
            })
        };
        if !(p.albedo >= 0.0 && p.albedo <= 1.0) {
            return bad(SlabParam::Albedo, "within 0–1", p.albedo);
        }
        if !(p.optical_thickness.is_finite() && p.optical_thickness >= 0.0) {
            return bad(
                SlabParam::OpticalThickness,
                "≥ 0 and finite",
                p.optical_thickness,
            );
        }
        if !(p.g > -1.0 && p.g < 1.0) {
            return bad(SlabParam::G, "> −1 and < 1", p.g);
        }
        for (param, v) in [
            (SlabParam::N, p.n),
            (SlabParam::NAbove, p.n_above),
            (SlabParam::NBelow, p.n_below),
        ] {
            if !(v.is_finite() && v >= 1.0) {
                return bad(param, "≥ 1 and finite", v);
            }
        }
        // lengths in mean free paths: μt = 1
        let medium = Medium::new(1.0 - p.albedo, p.albedo, p.g).map_err(|_| SlabError {
            param: SlabParam::Albedo,
            range: "within 0–1",
            value: p.albedo,
        })?;
        Ok(Self {
            params,
            medium,
            r_specular: reflectance(p.n_above, p.n, 1.0),
        })
    }

    pub fn params(&self) -> &SlabParams {
        &self.params
    }
}

/// The slab's two faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    /// z = 0, the illuminated face.
    Top,
    /// z = b.
    Bottom,
}

/// The faces as a [`Boundary`]: Fresnel reflection (sampled) or escape.
struct Faces<'a>(&'a Slab);

impl Boundary for Faces<'_> {
    type Exit = Face;

    #[inline]
    fn hit_within(&self, p: &Photon, s: f64) -> Option<f64> {
        let b = self.0.params.optical_thickness;
        let (z, dz) = (p.pos.z, p.dir.z);
        let end = z + s * dz;
        if (0.0..=b).contains(&end) {
            return None;
        }
        // the step leaves, so dz ≠ 0
        let t = if dz > 0.0 { (b - z) / dz } else { -z / dz };
        Some(t.max(0.0))
    }

    #[inline]
    fn cross(&self, p: &mut Photon, stream: &mut SampleStream) -> Crossing<Face> {
        let s = &self.0.params;
        let dz = p.dir.z;
        let (face, z, n_out) = if dz > 0.0 {
            (Face::Bottom, s.optical_thickness, s.n_below)
        } else {
            (Face::Top, 0.0, s.n_above)
        };
        p.pos.z = z;
        let r = reflectance(s.n, n_out, dz.abs());
        // draw a number only where the outcome is not certain
        if r >= 1.0 || (r > 0.0 && stream.uniform() < r) {
            p.dir.z = -dz;
            Crossing::Stays
        } else {
            Crossing::Leaves(face)
        }
    }
}

/// Where a photon ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlabOutcome {
    /// Reflected by the first surface without entering.
    Specular,
    /// Entered and left through the top face.
    Reflected,
    /// Left through the bottom face.
    Transmitted,
    /// Absorbed in the slab.
    Absorbed,
}

/// One photon's history: its outcome, whether it scattered, and its path length inside
/// the slab (mean free paths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlabPhoton {
    pub outcome: SlabOutcome,
    pub scattered: bool,
    pub path: f64,
}

/// Traces one photon, every random number from `stream`.
pub fn trace(slab: &Slab, stream: &mut SampleStream) -> SlabPhoton {
    if slab.r_specular > 0.0 && stream.uniform() < slab.r_specular {
        return SlabPhoton {
            outcome: SlabOutcome::Specular,
            scattered: false,
            path: 0.0,
        };
    }
    // refracted at normal incidence: straight on, into +z
    let mut p = Photon::launch(DVec3::ZERO, DVec3::Z);
    let outcome = match walk(&Faces(slab), &slab.medium, &mut p, f64::INFINITY, stream) {
        Fate::Escaped(Face::Top) => SlabOutcome::Reflected,
        Fate::Escaped(Face::Bottom) => SlabOutcome::Transmitted,
        // no time gate: a walk without one is never gated
        Fate::Absorbed | Fate::Gated => SlabOutcome::Absorbed,
    };
    SlabPhoton {
        outcome,
        scattered: p.scatterings > 0,
        path: p.path,
    }
}

/// Counts of outcomes over a run of photons; sums of integers, so their order never
/// changes them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SlabCounts {
    pub photons: u64,
    pub specular: u64,
    /// Left through the top after entering (scattered or not).
    pub reflected: u64,
    pub transmitted: u64,
    /// Transmitted without scattering.
    pub unscattered: u64,
    pub absorbed: u64,
}

impl SlabCounts {
    pub fn record(&mut self, ph: &SlabPhoton) {
        self.photons += 1;
        match ph.outcome {
            SlabOutcome::Specular => self.specular += 1,
            SlabOutcome::Reflected => self.reflected += 1,
            SlabOutcome::Transmitted => {
                self.transmitted += 1;
                self.unscattered += u64::from(!ph.scattered);
            }
            SlabOutcome::Absorbed => self.absorbed += 1,
        }
    }

    pub fn add(&mut self, o: &Self) {
        self.photons += o.photons;
        self.specular += o.specular;
        self.reflected += o.reflected;
        self.transmitted += o.transmitted;
        self.unscattered += o.unscattered;
        self.absorbed += o.absorbed;
    }

    /// The fractions with their standard errors (eq. (61)).
    pub fn fractions(&self) -> SlabFractions {
        let f = |k| Fraction::of_count(k, self.photons);
        SlabFractions {
            reflectance: f(self.specular + self.reflected),
            transmittance: f(self.transmitted),
            absorbed: f(self.absorbed),
            specular_reflectance: f(self.specular),
            unscattered_transmittance: f(self.unscattered),
        }
    }
}

/// Total reflectance (specular included), total transmittance (unscattered included), the
/// absorbed fraction, and the specular and unscattered parts, each with its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SlabFractions {
    pub reflectance: Fraction,
    pub transmittance: Fraction,
    pub absorbed: Fraction,
    pub specular_reflectance: Fraction,
    pub unscattered_transmittance: Fraction,
}

/// The closed forms for the light that never scatters (eq. (62)): the specular
/// reflectance R₁ and the unscattered transmittance
/// (1 − R₁)(1 − R₂) e^{−b} / (1 − R₁′ R₂ e^{−2b}), with R₁′ the top face's reflectance
/// from inside and R₂ the bottom's, all at normal incidence.
pub fn unscattered_closed_form(p: &SlabParams) -> (f64, f64) {
    let r1 = reflectance(p.n_above, p.n, 1.0);
    let r1_in = reflectance(p.n, p.n_above, 1.0);
    let r2 = reflectance(p.n, p.n_below, 1.0);
    let e = (-p.optical_thickness).exp();
    (r1, (1.0 - r1) * (1.0 - r2) * e / (1.0 - r1_in * r2 * e * e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::hash_key;

    fn params(albedo: f64, b: f64, g: f64, n: f64) -> SlabParams {
        SlabParams::in_air(albedo, b, g, n)
    }

    fn run(p: SlabParams, photons: u64, seed: u64) -> SlabCounts {
        let slab = Slab::new(p).unwrap();
        let key = hash_key(&[seed]);
        let mut c = SlabCounts::default();
        for i in 0..photons {
            c.record(&trace(&slab, &mut SampleStream::new(key, i)));
        }
        c
    }

    /// |measured − expected| within 4 standard errors of the measured fraction.
    fn within(f: Fraction, expected: f64, what: &str) {
        let tol = 4.0 * f.standard_error.max(1e-12);
        assert!(
            (f.value - expected).abs() <= tol,
            "{what}: {} ± {} vs {expected}",
            f.value,
            f.standard_error
        );
    }

    #[test]
    fn a_non_scattering_slab_matches_the_closed_forms() {
        // albedo 0: nothing scatters, so R and T are the closed forms of eq. (62)
        for (b, n) in [(0.0, 1.5), (0.7, 1.0), (0.7, 1.4), (2.0, 1.33)] {
            let p = params(0.0, b, 0.5, n);
            let f = run(p, 100_000, 3).fractions();
            let (r1, t) = unscattered_closed_form(&p);
            let (r1_in, r2) = (reflectance(n, 1.0, 1.0), reflectance(n, 1.0, 1.0));
            let e = (-b).exp();
            // light that enters and comes back up unscattered: reflected at the bottom,
            // then out through the top after any number of round trips
            let r_back = (1.0 - r1) * r2 * (1.0 - r1_in) * e * e / (1.0 - r1_in * r2 * e * e);
            within(f.reflectance, r1 + r_back, &format!("R b {b} n {n}"));
            within(f.transmittance, t, &format!("T b {b} n {n}"));
            within(f.specular_reflectance, r1, "specular");
            assert_eq!(f.unscattered_transmittance, f.transmittance);
        }
    }

    #[test]
    fn a_scattering_slab_transmits_the_unscattered_closed_form_unscattered() {
        let p = SlabParams {
            n_above: 1.2,
            n_below: 1.5,
            ..params(0.9, 1.0, 0.8, 1.37)
        };
        let f = run(p, 100_000, 4).fractions();
        let (r1, t) = unscattered_closed_form(&p);
        within(f.specular_reflectance, r1, "specular");
        within(f.unscattered_transmittance, t, "unscattered T");
    }

    #[test]
    fn every_photon_has_one_outcome_and_absorption_matches_the_path_length() {
        // Each photon is counted once: R + T + A = 1 exactly in counts. Independently, with
        // analog absorption the absorptions along a path are the first event of a Poisson
        // process of rate μa, so E[1{absorbed}] = μa E[L] (eq. (63)): the per-photon
        // difference μa L − 1{absorbed} has mean 0, checked against its own SE.
        let p = SlabParams {
            n_below: 1.33,
            ..params(0.9, 3.0, 0.7, 1.4)
        };
        let slab = Slab::new(p).unwrap();
        let key = hash_key(&[11]);
        let n = 100_000u64;
        let mut c = SlabCounts::default();
        let (mut s, mut s2) = (0.0, 0.0);
        for i in 0..n {
            let ph = trace(&slab, &mut SampleStream::new(key, i));
            c.record(&ph);
            let v = (1.0 - p.albedo) * ph.path
                - f64::from(u8::from(ph.outcome == SlabOutcome::Absorbed));
            s += v;
            s2 += v * v;
        }
        assert_eq!(c.photons, n);
        assert_eq!(c.specular + c.reflected + c.transmitted + c.absorbed, n);
        let nf = n as f64;
        let mean = s / nf;
        let se = ((s2 / nf - mean * mean) / (nf - 1.0)).sqrt();
        assert!(se > 0.0);
        assert!(mean.abs() < 4.0 * se, "μa⟨L⟩ − A = {mean} ± {se}");
        assert!(c.absorbed > 10_000, "{c:?}");
    }

    #[test]
    fn out_of_range_parameters_name_themselves() {
        let ok = params(0.5, 1.0, 0.0, 1.0);
        for (p, which) in [
            (SlabParams { albedo: 1.01, ..ok }, SlabParam::Albedo),
            (
                SlabParams {
                    albedo: f64::NAN,
                    ..ok
                },
                SlabParam::Albedo,
            ),
            (
                SlabParams {
                    optical_thickness: -0.1,
                    ..ok
                },
                SlabParam::OpticalThickness,
            ),
            (
                SlabParams {
                    optical_thickness: f64::INFINITY,
                    ..ok
                },
                SlabParam::OpticalThickness,
            ),
            (SlabParams { g: 1.0, ..ok }, SlabParam::G),
            (SlabParams { g: -1.0, ..ok }, SlabParam::G),
            (SlabParams { n: 0.99, ..ok }, SlabParam::N),
            (SlabParams { n_above: 0.5, ..ok }, SlabParam::NAbove),
            (
                SlabParams {
                    n_below: f64::INFINITY,
                    ..ok
                },
                SlabParam::NBelow,
            ),
        ] {
            assert_eq!(Slab::new(p).map(|_| ()).map_err(|e| e.param), Err(which));
        }
        let e = Slab::new(SlabParams { albedo: 1.5, ..ok }).unwrap_err();
        assert_eq!(e.to_string(), "albedo: must be within 0–1, got 1.5");
        assert!(Slab::new(SlabParams { albedo: 1.0, ..ok }).is_ok());
        assert!(Slab::new(SlabParams {
            optical_thickness: 0.0,
            ..ok
        })
        .is_ok());
    }
}
