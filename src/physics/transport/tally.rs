//! Photon counts as fractions with their standard errors (docs/physics.md §14, eq. (61)).

use serde::Serialize;

/// A fraction of the photons launched and its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fraction {
    pub value: f64,
    pub standard_error: f64,
}

impl Fraction {
    /// `count` of `photons` (≥ 2): p̂ = k/N with the standard error of a mean of N
    /// indicator values, √(p̂ (1 − p̂) / (N − 1)) (eq. (61): the sample variance of the
    /// indicators is N p̂ (1 − p̂)/(N − 1)). A fraction of 0 or 1 has a standard error of 0.
    pub fn of_count(count: u64, photons: u64) -> Self {
        let n = photons as f64;
        let p = count as f64 / n;
        let se = if photons > 1 {
            (p * (1.0 - p) / (n - 1.0)).max(0.0).sqrt()
        } else {
            f64::NAN
        };
        Self {
            value: p,
            standard_error: se,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_error_is_that_of_the_indicators_sample_mean() {
        // 3 of 10: indicators 1,1,1,0,…; sample variance Σ(x − 0.3)²/9 = 2.1/9
        let f = Fraction::of_count(3, 10);
        assert!((f.value - 0.3).abs() < 1e-15);
        assert!((f.standard_error - (2.1f64 / 9.0 / 10.0).sqrt()).abs() < 1e-15);
        assert_eq!(Fraction::of_count(0, 10).standard_error, 0.0);
        assert_eq!(Fraction::of_count(10, 10).standard_error, 0.0);
    }
}
