//! The photon transfer curve (docs/physics.md §8.2, eq. (67)): flat fields of a camera model
//! at several light levels, each pixel's mean and variance in ADU over frames, and the
//! straight line variance = g · (mean − bias) + c whose slope g is the pixel's gain and
//! whose intercept c is g²(σ_read² + dark) + 1/12 (the last term: rounding to whole ADU).
//! What camera makers measure, used here to check the models against their own inputs.

use super::noise::NoiseModel;

/// A weighted straight-line fit of a pixel's transfer curve, with standard errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferFit {
    pub gain: f64,
    pub gain_se: f64,
    pub intercept: f64,
    pub intercept_se: f64,
}

/// Per pixel, the mean and variance of its counts over `frames` flat frames of `level_e`
/// expected photoelectrons; frame f is section `first + f` of channel 0.
pub fn flat_field(
    model: &NoiseModel,
    pixels: usize,
    level_e: f64,
    frames: u64,
    first: u64,
) -> Vec<(f64, f64)> {
    let (mut sum, mut sum2) = (vec![0.0; pixels], vec![0.0; pixels]);
    for f in 0..frames {
        for i in 0..pixels {
            let c = model.count(level_e, i, first + f, 0) as f64;
            sum[i] += c;
            sum2[i] += c * c;
        }
    }
    let n = frames as f64;
    sum.iter()
        .zip(&sum2)
        .map(|(s, s2)| {
            let m = s / n;
            (m, (s2 - n * m * m) / (n - 1.0))
        })
        .collect()
}

/// Every pixel's transfer curve over `levels_e` (the first must be 0: the bias frames),
/// `frames` frames per level, fitted by weighted least squares with each point's variance
/// from the sampling error of a variance (2v²/(F − 1)) and of the mean above bias.
pub fn fit_pixels(
    model: &NoiseModel,
    pixels: usize,
    levels_e: &[f64],
    frames: u64,
) -> Vec<TransferFit> {
    let stats: Vec<Vec<(f64, f64)>> = levels_e
        .iter()
        .enumerate()
        .map(|(l, &e)| flat_field(model, pixels, e, frames, l as u64 * frames))
        .collect();
    let nf = frames as f64;
    (0..pixels)
        .map(|i| {
            let (m0, v0) = stats[0][i];
            let pts: Vec<(f64, f64, f64, f64)> = stats
                .iter()
                .map(|s| {
                    let (m, v) = s[i];
                    (m - m0, v, (v + v0) / nf, 2.0 * v * v / (nf - 1.0))
                })
                .collect();
            // one pass unweighted for the slope that converts the mean's error, then weighted
            let g0 = line(&pts, |_, _| 1.0).gain;
            line(&pts, |vx, vy| 1.0 / (vy + g0 * g0 * vx))
        })
        .collect()
}

/// Weighted least squares of (x, y) points with weights w(var x, var y).
fn line(pts: &[(f64, f64, f64, f64)], w: impl Fn(f64, f64) -> f64) -> TransferFit {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, vx, vy) in pts {
        let w = w(vx, vy);
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let d = s * sxx - sx * sx;
    TransferFit {
        gain: (s * sxy - sx * sy) / d,
        gain_se: (s / d).sqrt(),
        intercept: (sxx * sy - sx * sxy) / d,
        intercept_se: (sxx / d).sqrt(),
    }
}

/// The excess noise factor F of an EMCCD (eq. (66)) measured from `frames` flat frames of
/// `level_e` on `pixels` pixels: F² = (var − g²σ_read² − 1/12) / (g² G² λ), λ the electrons
/// into the register (light, dark and clock-induced charge), var the counts' variance in
/// ADU²; with its standard error from the counts' fourth moment. `None` for another sensor.
pub fn excess_noise(
    model: &NoiseModel,
    pixels: usize,
    level_e: f64,
    frames: u64,
) -> Option<(f64, f64)> {
    let super::noise::Sensor::Emccd { em_gain, cic_e } = model.sensor else {
        return None;
    };
    let mut counts = Vec::with_capacity(pixels * frames as usize);
    for f in 0..frames {
        for i in 0..pixels {
            counts.push(model.count(level_e, i, f, 0) as f64);
        }
    }
    let n = counts.len() as f64;
    let mean = counts.iter().sum::<f64>() / n;
    let (m2, m4) = counts.iter().fold((0.0, 0.0), |(a, b), c| {
        let d = (c - mean) * (c - mean);
        (a + d, b + d * d)
    });
    let (var, m4) = (m2 / (n - 1.0), m4 / n);
    let se_var = ((m4 - var * var) / n).sqrt();
    let g = model.gain_adu_per_e;
    let lam = level_e + model.dark_e + cic_e;
    let scale = g * g * em_gain * em_gain * lam;
    let f2 = (var - (g * model.read_noise_e).powi(2) - 1.0 / 12.0) / scale;
    let f = f2.max(0.0).sqrt();
    Some((f, se_var / scale / (2.0 * f.max(1e-12))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::noise::Sensor;
    use crate::physics::sensor_maps::MapParams;

    fn camera(sensor: Sensor) -> NoiseModel {
        NoiseModel {
            read_noise_e: 1.6,
            dark_e: 0.0,
            gain_adu_per_e: 0.5,
            offset_adu: 100.0,
            bit_depth: 16,
            seed: 9,
            full_well_e: None,
            sensor,
        }
    }

    /// Each sCMOS pixel's transfer curve gives back its own gain and read noise (the maps
    /// drawn with spreads far above the fit's errors, so a model that ignored them fails):
    /// per pixel within 5 standard errors, and z² averaging 1 within 5 of its standard
    /// errors √(2/n).
    #[test]
    fn the_photon_transfer_curve_of_each_scmos_pixel_gives_its_maps() {
        let pixels = 64;
        let params = MapParams {
            seed: 5,
            offset_adu: 100.0,
            offset_spread_adu: 3.0,
            gain_adu_per_e: 0.5,
            gain_spread: 0.2,
            read_noise_e: 3.0,
            read_noise_spread_e: 1.5,
            dark_e: 0.0,
            hot_pixel_fraction: 0.0,
            hot_dark_e: 0.0,
            given: Default::default(),
        };
        let m = camera(Sensor::scmos(params, pixels));
        let fits = fit_pixels(&m, pixels, &[0.0, 50.0, 200.0, 800.0, 3200.0], 400);
        let maps = m.sensor.maps().expect("scmos maps");
        let (mut zg2, mut zc2) = (0.0, 0.0);
        for (i, f) in fits.iter().enumerate() {
            let g = maps.gain_adu_per_e[i] as f64;
            let r = maps.read_noise_e[i] as f64;
            let c = g * g * r * r + 1.0 / 12.0;
            let (zg, zc) = ((f.gain - g) / f.gain_se, (f.intercept - c) / f.intercept_se);
            assert!(
                zg.abs() < 5.0,
                "pixel {i}: gain {} ± {} vs {g}",
                f.gain,
                f.gain_se
            );
            assert!(
                zc.abs() < 5.0,
                "pixel {i}: intercept {} ± {} vs {c}",
                f.intercept,
                f.intercept_se
            );
            zg2 += zg * zg;
            zc2 += zc * zc;
        }
        let n = pixels as f64;
        let tol = 5.0 * (2.0 / n).sqrt();
        assert!((zg2 / n - 1.0).abs() < tol, "gain z² {}", zg2 / n);
        assert!((zc2 / n - 1.0).abs() < tol, "intercept z² {}", zc2 / n);
        // the gains really differ from pixel to pixel by more than the fits' errors
        let spread = maps
            .gain_adu_per_e
            .iter()
            .map(|g| (*g as f64 - 0.5).abs())
            .sum::<f64>()
            / n;
        let se = fits.iter().map(|f| f.gain_se).sum::<f64>() / n;
        assert!(spread > 3.0 * se, "{spread} vs {se}");
    }

    #[test]
    fn a_ccd_pixel_has_the_cameras_gain_and_read_noise() {
        let m = camera(Sensor::Ccd);
        let fits = fit_pixels(&m, 16, &[0.0, 100.0, 400.0, 1600.0], 400);
        let c = 0.25 * 1.6 * 1.6 + 1.0 / 12.0;
        for f in fits {
            assert!(((f.gain - 0.5) / f.gain_se).abs() < 5.0, "{f:?}");
            assert!(((f.intercept - c) / f.intercept_se).abs() < 5.0, "{f:?}");
        }
    }

    /// An EMCCD's excess noise factor is √(2 − 1/G): √2 within its error at high gain,
    /// and 1 for a register that does not multiply.
    #[test]
    fn an_emccd_has_excess_noise_root_two_at_high_gain() {
        // (register gain, ADU per e⁻, read noise e⁻, e⁻ in, expected F): at G = 1000 an
        // EMCCD's usual 40 e⁻ read noise is 0.8 ADU beside 126 ADU of amplified shot noise;
        // without multiplication a quiet read-out and a bright flat keep F measurable
        let cases = [
            (1000.0, 0.02, 40.0, 20.0, (2.0f64 - 1e-3).sqrt()),
            (1.0, 1.0, 1.0, 400.0, 1.0),
        ];
        for (gain, adu, read, level, expected) in cases {
            let m = NoiseModel {
                gain_adu_per_e: adu,
                read_noise_e: read,
                offset_adu: 500.0,
                sensor: Sensor::Emccd {
                    em_gain: gain,
                    cic_e: 0.01,
                },
                ..camera(Sensor::Ccd)
            };
            let (f, se) = excess_noise(&m, 100, level, 400).expect("an EMCCD");
            assert!(
                (f - expected).abs() < 5.0 * se,
                "G {gain}: F {f} ± {se} vs {expected}"
            );
            assert!(se < 0.01, "G {gain}: {se}");
        }
        assert!((2.0f64 - 1e-3).sqrt() - 2f64.sqrt() < 1e-3);
    }
}
