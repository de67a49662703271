//! The camera noise model (docs/physics.md §8, eq. (29)): expected photoelectrons e become counts
//! ADU = clamp(round(gain · (Poisson(e + dark) + Normal(0, read))) + offset, 0, 2^bits − 1).
//! Random numbers come from a hash of (seed, section, channel, pixel): deterministic.

use crate::rng::{hash_key, mix64, to_unit};

/// The camera noise model (docs/physics.md, eq. (29): shot, read, dark, gain, offset, bit depth).
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseModel {
    pub read_noise_e: f64,
    pub dark_e: f64,
    pub gain_adu_per_e: f64,
    pub offset_adu: f64,
    pub bit_depth: u32,
    pub seed: u64,
}

/// A small counter-based stream for one pixel.
struct Stream(u64, u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.1 += 1;
        to_unit(mix64(self.0 ^ self.1.wrapping_mul(0x9e37_79b9_7f4a_7c15)))
    }
}

/// Poisson variate: inversion for small means, Hörmann's transformed rejection (PTRS,
/// 1993) above 10.
fn poisson(lam: f64, s: &mut Stream) -> f64 {
    if lam <= 0.0 {
        return 0.0;
    }
    if lam < 10.0 {
        let mut k = 0.0;
        let mut p = (-lam).exp();
        let mut cdf = p;
        let u = s.next();
        while u > cdf && k < 1000.0 {
            k += 1.0;
            p *= lam / k;
            cdf += p;
        }
        return k;
    }
    let slam = lam.sqrt();
    let loglam = lam.ln();
    let b = 0.931 + 2.53 * slam;
    let a = -0.059 + 0.024_83 * b;
    let inv_alpha = 1.1239 + 1.1328 / (b - 3.4);
    let vr = 0.9277 - 3.6224 / (b - 2.0);
    loop {
        let u = s.next() - 0.5;
        let v = s.next();
        let us = 0.5 - u.abs();
        let k = ((2.0 * a / us + b) * u + lam + 0.43).floor();
        if us >= 0.07 && v <= vr {
            return k;
        }
        if k < 0.0 || (us < 0.013 && v > us) {
            continue;
        }
        if v.ln() + inv_alpha.ln() - (a / (us * us) + b).ln()
            <= -lam + k * loglam - libm::lgamma(k + 1.0)
        {
            return k;
        }
    }
}

fn normal(s: &mut Stream) -> f64 {
    let (u1, u2) = (s.next(), s.next());
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Camera counts of a section's channel image.
pub fn apply(model: &NoiseModel, expected_e: &[f32], section: u64, channel: u64) -> Vec<f32> {
    let max = ((1u64 << model.bit_depth) - 1) as f64;
    expected_e
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let mut s = Stream(
                hash_key(&[model.seed, 0x0a0153, section, channel, i as u64]),
                0,
            );
            let electrons =
                poisson(*e as f64 + model.dark_e, &mut s) + model.read_noise_e * normal(&mut s);
            (model.gain_adu_per_e * electrons + model.offset_adu)
                .round()
                .clamp(0.0, max) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poisson_mean_and_variance_match_lambda() {
        for lam in [0.7f64, 4.0, 25.0, 900.0] {
            let mut s = Stream(hash_key(&[lam.to_bits()]), 0);
            let n = 40_000;
            let xs: Vec<f64> = (0..n).map(|_| poisson(lam, &mut s)).collect();
            let m = xs.iter().sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
            // 5 standard errors of the mean (sqrt(λ/n)) and of the variance (≈ λ sqrt(2/n))
            assert!(
                (m - lam).abs() < 5.0 * (lam / n as f64).sqrt(),
                "λ {lam}: mean {m}"
            );
            assert!(
                (var - lam).abs() < 5.0 * lam * (2.0 / n as f64).sqrt() + 0.05,
                "λ {lam}: var {var}"
            );
        }
    }

    #[test]
    fn counts_are_offset_and_clamped_to_bit_depth() {
        let m = NoiseModel {
            read_noise_e: 0.0,
            dark_e: 0.0,
            gain_adu_per_e: 1.0,
            offset_adu: 100.0,
            bit_depth: 8,
            seed: 1,
        };
        let c = apply(&m, &[0.0, 1e6], 0, 0);
        assert_eq!(c, vec![100.0, 255.0]);
    }
}
