//! An sCMOS camera's fixed pattern (docs/physics.md §8.1, eq. (65)): every pixel has its
//! own offset, gain, read noise and dark signal, drawn once per camera from the camera's
//! seed (never the job's: one camera keeps its pattern across jobs).

use super::variates::{normal, Stream};
use crate::rng::hash_key;
use std::sync::Arc;

/// What the maps are drawn from: the camera's means and spreads.
#[derive(Clone, Debug, PartialEq)]
pub struct MapParams {
    pub seed: u64,
    pub offset_adu: f64,
    pub offset_spread_adu: f64,
    pub gain_adu_per_e: f64,
    /// Relative standard deviation of the gain.
    pub gain_spread: f64,
    pub read_noise_e: f64,
    pub read_noise_spread_e: f64,
    /// Dark electrons per exposure of an ordinary pixel, and the extra of a hot one.
    pub dark_e: f64,
    pub hot_pixel_fraction: f64,
    pub hot_dark_e: f64,
    /// Measured maps that replace the drawn ones, each of the sensor's size.
    pub given: GivenMaps,
}

/// A measured camera's maps, where given (dark: electrons per exposure).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GivenMaps {
    pub offset_adu: Option<Arc<Vec<f32>>>,
    pub gain_adu_per_e: Option<Arc<Vec<f32>>>,
    pub read_noise_e: Option<Arc<Vec<f32>>>,
    pub dark_e: Option<Arc<Vec<f32>>>,
}

/// The per-pixel maps, row-major over the sensor: what the counts use, and what the job
/// writes beside them.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelMaps {
    pub offset_adu: Vec<f32>,
    pub gain_adu_per_e: Vec<f32>,
    pub read_noise_e: Vec<f32>,
    pub dark_e: Vec<f32>,
}

/// A log-normal variate of mean `mean` and standard deviation `sd` (eq. (65)): positive,
/// with the long upper tail of measured sCMOS read-noise and gain maps.
fn log_normal(mean: f64, sd: f64, s: &mut Stream) -> f64 {
    if mean <= 0.0 {
        return 0.0;
    }
    let sigma2 = (1.0 + (sd / mean).powi(2)).ln();
    (mean.ln() - 0.5 * sigma2 + sigma2.sqrt() * normal(s)).exp()
}

impl PixelMaps {
    /// The maps of a sensor of `pixels` pixels: pixel i's values are a function of the
    /// camera's seed and i only.
    pub fn draw(p: &MapParams, pixels: usize) -> Self {
        let mut m = Self {
            offset_adu: Vec::with_capacity(pixels),
            gain_adu_per_e: Vec::with_capacity(pixels),
            read_noise_e: Vec::with_capacity(pixels),
            dark_e: Vec::with_capacity(pixels),
        };
        for i in 0..pixels {
            let mut s = Stream::new(hash_key(&[p.seed, 0x5c305, i as u64]));
            let offset = (p.offset_adu + p.offset_spread_adu * normal(&mut s)).max(0.0);
            let gain = log_normal(p.gain_adu_per_e, p.gain_spread * p.gain_adu_per_e, &mut s);
            let read = log_normal(p.read_noise_e, p.read_noise_spread_e, &mut s);
            let hot = s.uniform() < p.hot_pixel_fraction;
            m.offset_adu.push(offset as f32);
            m.gain_adu_per_e.push(gain as f32);
            m.read_noise_e.push(read as f32);
            m.dark_e
                .push((p.dark_e + if hot { p.hot_dark_e } else { 0.0 }) as f32);
        }
        let g = &p.given;
        for (given, map) in [
            (&g.offset_adu, &mut m.offset_adu),
            (&g.gain_adu_per_e, &mut m.gain_adu_per_e),
            (&g.read_noise_e, &mut m.read_noise_e),
            (&g.dark_e, &mut m.dark_e),
        ] {
            if let Some(v) = given.as_ref().filter(|v| v.len() == pixels) {
                map.copy_from_slice(v);
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> MapParams {
        MapParams {
            seed: 3,
            offset_adu: 100.0,
            offset_spread_adu: 2.0,
            gain_adu_per_e: 0.5,
            gain_spread: 0.02,
            read_noise_e: 1.6,
            read_noise_spread_e: 0.6,
            dark_e: 0.1,
            hot_pixel_fraction: 0.01,
            hot_dark_e: 40.0,
            given: GivenMaps::default(),
        }
    }

    fn mean_sd(x: &[f32]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().map(|v| *v as f64).sum::<f64>() / n;
        let v = x.iter().map(|v| (*v as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, v.sqrt())
    }

    #[test]
    fn maps_have_the_cameras_means_and_spreads() {
        let n = 100_000;
        let m = PixelMaps::draw(&params(), n);
        // means within 5 standard errors (sd/√n), spreads within 5 % (their relative
        // standard error is about √(κ/n) ≤ 1 % for these tails)
        for (x, mean, sd) in [
            (&m.offset_adu, 100.0, 2.0),
            (&m.gain_adu_per_e, 0.5, 0.01),
            (&m.read_noise_e, 1.6, 0.6),
        ] {
            let (mu, s) = mean_sd(x);
            assert!(
                (mu - mean).abs() < 5.0 * sd / (n as f64).sqrt(),
                "{mu} vs {mean}"
            );
            assert!((s / sd - 1.0).abs() < 0.05, "{s} vs {sd}");
        }
        assert!(m.read_noise_e.iter().all(|r| *r > 0.0));
        // hot pixels: a binomial count of 1 % of n, within 5 standard deviations
        let hot = m.dark_e.iter().filter(|d| **d > 1.0).count() as f64;
        assert!(
            (hot - 1000.0).abs() < 5.0 * (1000.0f64 * 0.99).sqrt(),
            "{hot}"
        );
    }

    #[test]
    fn a_camera_keeps_its_pattern_and_another_has_its_own() {
        let a = PixelMaps::draw(&params(), 500);
        // the first 500 pixels of a bigger sensor of the same camera are the same
        let b = PixelMaps::draw(&params(), 1000);
        assert_eq!(a.offset_adu[..], b.offset_adu[..500]);
        let other = PixelMaps::draw(
            &MapParams {
                seed: 4,
                ..params()
            },
            500,
        );
        assert_ne!(a.offset_adu, other.offset_adu);
    }
}
