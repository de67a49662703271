//! The random variates of the camera models (docs/physics.md §8): Poisson, normal and gamma,
//! drawn from a counter-based stream per pixel so that counts are reproducible.

use crate::rng::{mix64, to_unit};

/// A small counter-based stream of uniform numbers: the n-th is a hash of (key, n).
pub struct Stream(u64, u64);

impl Stream {
    pub fn new(key: u64) -> Self {
        Self(key, 0)
    }

    /// The next uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.1 += 1;
        to_unit(mix64(self.0 ^ self.1.wrapping_mul(0x9e37_79b9_7f4a_7c15)))
    }
}

/// Poisson variate of mean `lam`: inversion for small means, Hörmann's transformed
/// rejection (PTRS, 1993) above 10.
pub fn poisson(lam: f64, s: &mut Stream) -> f64 {
    if lam <= 0.0 {
        return 0.0;
    }
    if lam < 10.0 {
        let mut k = 0.0;
        let mut p = (-lam).exp();
        let mut cdf = p;
        let u = s.uniform();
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
        let u = s.uniform() - 0.5;
        let v = s.uniform();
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

/// Standard normal variate (Box–Muller).
pub fn normal(s: &mut Stream) -> f64 {
    let (u1, u2) = (s.uniform(), s.uniform());
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Gamma variate of shape `shape` ≥ 1 and scale 1 (Marsaglia and Tsang, 2000: a cubed
/// normal, accepted by a squeeze and a logarithmic test).
pub fn gamma(shape: f64, s: &mut Stream) -> f64 {
    let d = shape - 1.0 / 3.0;
    let c = 1.0 / (9.0 * d).sqrt();
    loop {
        let x = normal(s);
        let v = 1.0 + c * x;
        if v <= 0.0 {
            continue;
        }
        let v = v * v * v;
        let u = s.uniform();
        let x2 = x * x;
        if u < 1.0 - 0.0331 * x2 * x2 || u.ln() < 0.5 * x2 + d * (1.0 - v + v.ln()) {
            return d * v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::hash_key;

    fn moments(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let m = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
        (m, var)
    }

    #[test]
    fn poisson_mean_and_variance_match_lambda() {
        for lam in [0.7f64, 4.0, 25.0, 900.0] {
            let mut s = Stream::new(hash_key(&[lam.to_bits()]));
            let n = 40_000;
            let xs: Vec<f64> = (0..n).map(|_| poisson(lam, &mut s)).collect();
            let (m, var) = moments(&xs);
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
    fn gamma_mean_and_variance_match_its_shape() {
        // Gamma(a, 1): mean a, variance a; the variance's standard error is
        // sqrt((μ4 − σ⁴)/n) with μ4 = 3a² + 6a: 5 of them
        for a in [1.0f64, 2.0, 7.0, 150.0, 1e5] {
            let mut s = Stream::new(hash_key(&[a.to_bits(), 7]));
            let n = 40_000;
            let xs: Vec<f64> = (0..n).map(|_| gamma(a, &mut s)).collect();
            let (m, var) = moments(&xs);
            let nf = n as f64;
            assert!((m - a).abs() < 5.0 * (a / nf).sqrt(), "a {a}: mean {m}");
            let se_var = ((3.0 * a * a + 6.0 * a - a * a) / nf).sqrt();
            assert!((var - a).abs() < 5.0 * se_var, "a {a}: var {var}");
        }
    }
}
