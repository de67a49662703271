//! `lsfm slab`: total reflectance, total transmittance and absorbed fraction of a
//! plane-parallel slab under collimated normal incidence, each with its standard error,
//! from the photon-transport kernel (`physics::transport`, docs/physics.md §14). Photon i
//! draws its random numbers from the stream keyed by (seed, i), and the photons are tallied
//! in fixed chunks ([`photon_chunks`](super::photon_chunks)), so the result is the same for
//! any number of threads.

use super::photon_chunks;
use crate::physics::transport::slab::{
    trace, Slab, SlabCounts, SlabFractions, SlabParam, SlabParams,
};
use crate::rng::{hash_key, SampleStream};
use serde_json::{json, Value};
use thiserror::Error;

/// Most photons a run may ask for (about a CPU-day of the thinnest slabs).
pub const MAX_PHOTONS: u64 = 10_000_000_000;

/// Most collisions a run may be expected to take, summed over its photons (an hour or so
/// on a few cores); past it the run is refused with the estimate.
pub const MAX_COLLISIONS: f64 = 2e11;

/// The domain of the slab's random streams (the bench's differs).
const STREAM_DOMAIN: u64 = 0x736c_6162; // "slab"

/// A flag of `lsfm slab` out of range: the message names the flag, the range and the value.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SlabRunError {
    #[error("{flag}: must be {range}, got {value}")]
    OutOfRange {
        flag: &'static str,
        range: &'static str,
        value: f64,
    },
    #[error(
        "--photons: must be within 2–{MAX_PHOTONS} (a standard error needs two photons), got {0}"
    )]
    Photons(u64),
    #[error(
        "--photons: {photons} photons would take about {collisions:.1e} collisions \
         (about {per_photon:.3e} per photon, estimated from the albedo, thickness and indices), \
         more than the limit of {MAX_COLLISIONS:.0e}: use fewer photons"
    )]
    TooMuchWork {
        photons: u64,
        collisions: f64,
        per_photon: f64,
    },
}

/// The flag that sets a slab parameter.
pub fn flag_of(p: SlabParam) -> &'static str {
    match p {
        SlabParam::Albedo => "--albedo",
        SlabParam::OpticalThickness => "--optical-thickness",
        SlabParam::G => "--g",
        SlabParam::N => "--n",
        SlabParam::NAbove => "--n-above",
        SlabParam::NBelow => "--n-below",
    }
}

/// An estimate of the collisions per photon, for refusing runs that would not finish: a
/// photon collides at most 1/(1 − a) times on average (the number of collisions until an
/// analog absorption is geometric), and about μs times its mean path, which for a slab of
/// optical thickness b is of order 2b (the mean path of light entering a non-absorbing
/// slab, whatever its scattering), lengthened by internal reflection by about n² (the
/// indices' ratio to the outside); 4 b n² leaves a margin.
pub fn collisions_per_photon(p: &SlabParams) -> f64 {
    let ratio = p.n / p.n_above.min(p.n_below);
    let by_path = 1.0 + 4.0 * p.albedo * p.optical_thickness * ratio.max(1.0).powi(2);
    if p.albedo < 1.0 {
        by_path.min(1.0 / (1.0 - p.albedo))
    } else {
        by_path
    }
}

/// A checked slab run.
pub fn check(params: SlabParams, photons: u64) -> Result<Slab, SlabRunError> {
    let slab = Slab::new(params).map_err(|e| SlabRunError::OutOfRange {
        flag: flag_of(e.param),
        range: e.range,
        value: e.value,
    })?;
    if !(2..=MAX_PHOTONS).contains(&photons) {
        return Err(SlabRunError::Photons(photons));
    }
    let per_photon = collisions_per_photon(&params);
    let collisions = per_photon * photons as f64;
    if collisions > MAX_COLLISIONS {
        return Err(SlabRunError::TooMuchWork {
            photons,
            collisions,
            per_photon,
        });
    }
    Ok(slab)
}

/// Traces `photons` photons through `slab` on the current rayon pool.
pub fn simulate(slab: &Slab, photons: u64, seed: u64) -> SlabCounts {
    let key = hash_key(&[seed, STREAM_DOMAIN]);
    photon_chunks::run(photons, |i, c: &mut SlabCounts| {
        c.record(&trace(slab, &mut SampleStream::new(key, i)));
    })
}

/// A finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct SlabReport {
    pub params: SlabParams,
    pub seed: u64,
    pub counts: SlabCounts,
    pub fractions: SlabFractions,
}

/// Checks the flags and runs.
pub fn run(params: SlabParams, photons: u64, seed: u64) -> Result<SlabReport, SlabRunError> {
    let slab = check(params, photons)?;
    let counts = simulate(&slab, photons, seed);
    Ok(SlabReport {
        params,
        seed,
        counts,
        fractions: counts.fractions(),
    })
}

impl SlabReport {
    /// Machine-readable: the parameters, photons and seed, and each fraction with its
    /// standard error. Nothing in it depends on the machine or the threads.
    pub fn json(&self) -> Value {
        let f = &self.fractions;
        json!({
            "slab": self.params,
            "photons": self.counts.photons,
            "seed": self.seed,
            "reflectance": f.reflectance,
            "transmittance": f.transmittance,
            "absorbed": f.absorbed,
            "specular_reflectance": f.specular_reflectance,
            "unscattered_transmittance": f.unscattered_transmittance,
        })
    }

    pub fn text(&self) -> String {
        let (p, f) = (&self.params, &self.fractions);
        let v = |x: crate::physics::transport::tally::Fraction| {
            format!("{:.5} ± {:.5}", x.value, x.standard_error)
        };
        format!(
            "slab: albedo {}, optical thickness {}, g {}, n {} (above {}, below {}); {} photons, seed {}\n\
             total reflectance    {}  (specular {})\n\
             total transmittance  {}  (unscattered {})\n\
             absorbed             {}\n",
            p.albedo,
            p.optical_thickness,
            p.g,
            p.n,
            p.n_above,
            p.n_below,
            self.counts.photons,
            self.seed,
            v(f.reflectance),
            v(f.specular_reflectance),
            v(f.transmittance),
            v(f.unscattered_transmittance),
            v(f.absorbed),
        )
    }
}

/// A photon count as people write it: `1000000`, `1e6`, `2.5e7` (a whole number).
pub fn parse_count(s: &str) -> Result<u64, String> {
    let t = s.trim();
    if let Ok(n) = t.parse::<u64>() {
        return Ok(n);
    }
    match t.parse::<f64>() {
        Ok(x) if x >= 0.0 && x.fract() == 0.0 && x <= u64::MAX as f64 / 2.0 => Ok(x as u64),
        _ => Err(format!(
            "must be a whole number of photons, such as 1000000 or 1e6, got {t:?}"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> SlabParams {
        SlabParams {
            albedo: 0.9,
            optical_thickness: 2.0,
            g: 0.75,
            n: 1.0,
            n_above: 1.0,
            n_below: 1.0,
        }
    }

    #[test]
    fn errors_name_the_flag_the_range_and_the_value() {
        let e = check(SlabParams { g: 1.2, ..ok() }, 10).unwrap_err();
        assert_eq!(e.to_string(), "--g: must be > −1 and < 1, got 1.2");
        let e = check(
            SlabParams {
                n_below: 0.5,
                ..ok()
            },
            10,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "--n-below: must be ≥ 1 and finite, got 0.5");
        let e = check(ok(), 0).unwrap_err();
        assert!(
            e.to_string().starts_with("--photons: must be within 2–"),
            "{e}"
        );
        assert!(e.to_string().ends_with("got 0"), "{e}");
        assert!(check(ok(), MAX_PHOTONS + 1).is_err());
        // a conservative slab 10⁹ mean free paths thick: refused with the estimate
        let thick = SlabParams {
            albedo: 1.0,
            optical_thickness: 1e9,
            ..ok()
        };
        let e = check(thick, 1000).unwrap_err();
        assert!(matches!(e, SlabRunError::TooMuchWork { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("--photons: 1000 photons would take about 4.0e12"),
            "{e}"
        );
        // the same slab absorbing a little costs at most 1/(1 − a) collisions a photon
        assert!(check(
            SlabParams {
                albedo: 0.99,
                ..thick
            },
            1_000_000
        )
        .is_ok());
    }

    #[test]
    fn counts_parse_in_plain_and_scientific_notation() {
        assert_eq!(parse_count("1000000"), Ok(1_000_000));
        assert_eq!(parse_count("1e7"), Ok(10_000_000));
        assert_eq!(parse_count("2.5e3"), Ok(2500));
        assert!(parse_count("1.5").is_err());
        assert!(parse_count("-3").is_err());
        assert!(parse_count("many").is_err());
    }
}
