//! The camera models (docs/physics.md §8, eqs. (29), (65)–(67)): expected photoelectrons e
//! become counts in ADU through shot noise, the sensor (one gain, offset and read noise for
//! every pixel; an sCMOS's per-pixel maps; an EMCCD's multiplication register), the full
//! well and the ADC's range. Random numbers come from a hash of (seed, section, channel,
//! pixel): deterministic.

use super::sensor_maps::{MapParams, PixelMaps};
use super::variates::{gamma, normal, poisson, Stream};
use crate::rng::hash_key;
use std::sync::{Arc, OnceLock};

/// The sensor behind the read-out.
#[derive(Clone, Debug, PartialEq)]
pub enum Sensor {
    /// One offset, gain, read noise and dark signal for every pixel (eq. (29)).
    Ccd,
    /// Each pixel its own (eq. (65)), drawn from `params` for a sensor of `pixels` pixels
    /// when first used (once per job, shared by its sections and threads; a check of the
    /// spec alone never draws them).
    Scmos {
        params: MapParams,
        pixels: usize,
        maps: Arc<OnceLock<PixelMaps>>,
    },
    /// An electron-multiplying register of mean gain `em_gain` (eq. (66)), with clock-induced
    /// charge `cic_e` per pixel and frame.
    Emccd { em_gain: f64, cic_e: f64 },
}

/// A camera (docs/physics.md §8: shot, read and dark noise, gain, offset, full well, bit
/// depth, and the sensor).
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseModel {
    pub read_noise_e: f64,
    pub dark_e: f64,
    pub gain_adu_per_e: f64,
    pub offset_adu: f64,
    pub bit_depth: u32,
    pub seed: u64,
    /// Electrons a pixel holds (for an EMCCD: after the register); `None`: no limit.
    pub full_well_e: Option<f64>,
    pub sensor: Sensor,
}

impl Sensor {
    /// An sCMOS sensor of `pixels` pixels whose maps are drawn from `params`.
    pub fn scmos(params: MapParams, pixels: usize) -> Self {
        Self::Scmos {
            params,
            pixels,
            maps: Arc::new(OnceLock::new()),
        }
    }

    /// Bytes the per-pixel maps take (four float32 per pixel, and the measured maps read
    /// from files beside them), 0 without maps.
    pub fn map_bytes(&self) -> u64 {
        match self {
            Self::Scmos { params, pixels, .. } => {
                let g = &params.given;
                let given = [&g.offset_adu, &g.gain_adu_per_e, &g.read_noise_e, &g.dark_e]
                    .iter()
                    .filter_map(|m| m.as_ref())
                    .map(|m| 4 * m.len() as u64)
                    .sum::<u64>();
                16 * *pixels as u64 + given
            }
            _ => 0,
        }
    }

    /// The per-pixel maps of an sCMOS sensor (drawn on the first call).
    pub fn maps(&self) -> Option<&PixelMaps> {
        match self {
            Self::Scmos {
                params,
                pixels,
                maps,
            } => Some(maps.get_or_init(|| PixelMaps::draw(params, *pixels))),
            _ => None,
        }
    }
}

impl NoiseModel {
    /// The highest count the ADC gives.
    pub fn max_adu(&self) -> f64 {
        ((1u64 << self.bit_depth.min(32)) - 1) as f64
    }

    /// Pixel i's (offset, gain, read noise, dark electrons).
    fn pixel(&self, i: usize) -> (f64, f64, f64, f64) {
        match self.sensor.maps() {
            Some(m) => (
                m.offset_adu.get(i).map_or(self.offset_adu, |v| *v as f64),
                m.gain_adu_per_e
                    .get(i)
                    .map_or(self.gain_adu_per_e, |v| *v as f64),
                m.read_noise_e
                    .get(i)
                    .map_or(self.read_noise_e, |v| *v as f64),
                m.dark_e.get(i).map_or(self.dark_e, |v| *v as f64),
            ),
            None => (
                self.offset_adu,
                self.gain_adu_per_e,
                self.read_noise_e,
                self.dark_e,
            ),
        }
    }

    /// The count of pixel i of frame (section, channel) for expected photoelectrons e.
    pub fn count(&self, e: f64, i: usize, section: u64, channel: u64) -> f32 {
        let mut s = Stream::new(hash_key(&[self.seed, 0x0a0153, section, channel, i as u64]));
        let (offset, gain, read, dark) = self.pixel(i);
        let mut electrons = match self.sensor {
            Sensor::Emccd { em_gain, cic_e } => {
                em_register(poisson(e + dark + cic_e, &mut s), em_gain, &mut s)
            }
            _ => poisson(e + dark, &mut s),
        };
        if let Some(fw) = self.full_well_e {
            electrons = electrons.min(fw);
        }
        let electrons = electrons + read * normal(&mut s);
        (gain * electrons + offset)
            .round()
            .clamp(0.0, self.max_adu()) as f32
    }
}

/// The electrons out of a multiplication register of mean gain G for n electrons in
/// (eq. (66)): gamma-distributed with mean nG and variance nG(G − 1), so that Poisson
/// light leaves with excess noise factor F² = 2 − 1/G (√2 at high gain).
fn em_register(n: f64, em_gain: f64, s: &mut Stream) -> f64 {
    if n <= 0.0 || em_gain <= 1.0 {
        return n;
    }
    let scale = em_gain - 1.0;
    scale * gamma(n * em_gain / scale, s)
}

/// Camera counts of a section's channel image.
pub fn apply(model: &NoiseModel, expected_e: &[f32], section: u64, channel: u64) -> Vec<f32> {
    expected_e
        .iter()
        .enumerate()
        .map(|(i, e)| model.count(*e as f64, i, section, channel))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ccd() -> NoiseModel {
        NoiseModel {
            read_noise_e: 0.0,
            dark_e: 0.0,
            gain_adu_per_e: 1.0,
            offset_adu: 100.0,
            bit_depth: 8,
            seed: 1,
            full_well_e: None,
            sensor: Sensor::Ccd,
        }
    }

    #[test]
    fn counts_are_offset_and_clamped_to_bit_depth() {
        let c = apply(&ccd(), &[0.0, 1e6], 0, 0);
        assert_eq!(c, vec![100.0, 255.0]);
    }

    #[test]
    fn a_full_well_clips_before_the_read_out() {
        let m = NoiseModel {
            bit_depth: 16,
            full_well_e: Some(1000.0),
            ..ccd()
        };
        // far past the well: exactly gain · full well + offset (no read noise here)
        assert_eq!(apply(&m, &[1e5, 5e6], 0, 0), vec![1100.0, 1100.0]);
        // an EMCCD's well holds the register's output
        let em = NoiseModel {
            sensor: Sensor::Emccd {
                em_gain: 300.0,
                cic_e: 0.0,
            },
            ..m
        };
        assert_eq!(apply(&em, &[50.0], 0, 0), vec![1100.0]);
    }

    #[test]
    fn an_em_register_of_gain_one_passes_electrons_through() {
        let m = NoiseModel {
            bit_depth: 16,
            sensor: Sensor::Emccd {
                em_gain: 1.0,
                cic_e: 0.0,
            },
            ..ccd()
        };
        let plain = NoiseModel {
            bit_depth: 16,
            ..ccd()
        };
        assert_eq!(
            apply(&m, &[37.0; 64], 2, 0),
            apply(&plain, &[37.0; 64], 2, 0)
        );
    }
}
