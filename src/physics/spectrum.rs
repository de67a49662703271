//! Spectra on the project's wavelength grid (docs/physics.md §2, eq. (4): 350–800 nm at 1 nm).
//!
//! A [`Spectrum`] holds one value per 1 nm bin centred on the integer wavelengths
//! 350, 351, …, 800 nm. Integrals are sums of bin values times the 1 nm bin width, so a
//! spectrum normalised "to unit area" sums to 1. Continuous evaluation between bin centres
//! (for an excitation line at 488.3 nm, say) interpolates linearly.

use thiserror::Error;

/// Shortest wavelength of the grid, nm.
pub const LAMBDA_MIN_NM: f64 = 350.0;
/// Longest wavelength of the grid, nm.
pub const LAMBDA_MAX_NM: f64 = 800.0;
/// Bin width, nm.
pub const STEP_NM: f64 = 1.0;
/// Number of bins (350..=800 nm).
pub const N_BINS: usize = 451;

/// Wavelength of bin `i`, nm.
#[inline]
pub fn bin_wavelength(i: usize) -> f64 {
    LAMBDA_MIN_NM + i as f64 * STEP_NM
}

/// Errors building a spectrum from user data.
#[derive(Debug, Error, PartialEq)]
pub enum SpectrumError {
    #[error("needs at least two points, got {0}")]
    TooFewPoints(usize),
    #[error("point {index}: wavelength must be finite and strictly increasing, got {value} nm")]
    NotIncreasing { index: usize, value: f64 },
    #[error("point {index}: value must be finite and ≥ 0, got {value}")]
    Negative { index: usize, value: f64 },
    #[error("is zero everywhere on 350–800 nm")]
    AllZero,
    #[error("line {line}: {message}")]
    Csv { line: usize, message: String },
}

/// A sampled spectrum on the 350–800 nm, 1 nm grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    values: Vec<f64>,
}

impl Spectrum {
    /// A spectrum that is `value` everywhere.
    pub fn constant(value: f64) -> Self {
        Self {
            values: vec![value; N_BINS],
        }
    }

    /// A spectrum from its bin values (length [`N_BINS`]).
    pub fn from_bins(values: Vec<f64>) -> Self {
        assert_eq!(values.len(), N_BINS, "spectrum needs {N_BINS} bins");
        Self { values }
    }

    /// A spectrum from a function of wavelength (nm) evaluated at each bin centre.
    pub fn from_fn(f: impl Fn(f64) -> f64) -> Self {
        Self {
            values: (0..N_BINS).map(|i| f(bin_wavelength(i))).collect(),
        }
    }

    /// Linear interpolation of `[wavelength_nm, value]` points, zero outside their range
    /// (linearly interpolated, zero outside: docs/jobspec.md §1, docs/physics.md §2).
    pub fn from_points(points: &[[f64; 2]]) -> Result<Self, SpectrumError> {
        if points.len() < 2 {
            return Err(SpectrumError::TooFewPoints(points.len()));
        }
        for (i, p) in points.iter().enumerate() {
            if !p[0].is_finite() || (i > 0 && p[0] <= points[i - 1][0]) {
                return Err(SpectrumError::NotIncreasing {
                    index: i,
                    value: p[0],
                });
            }
            if !p[1].is_finite() || p[1] < 0.0 {
                return Err(SpectrumError::Negative {
                    index: i,
                    value: p[1],
                });
            }
        }
        Ok(Self::from_fn(|l| interpolate(points, l)))
    }

    /// Parses a two-column CSV (`wavelength_nm,value`; a non-numeric first line is a header;
    /// `#` starts a comment) into points.
    pub fn parse_csv_points(text: &str) -> Result<Vec<[f64; 2]>, SpectrumError> {
        let mut points = Vec::new();
        for (n, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let cols: Vec<&str> = line.split([',', '\t', ';']).map(str::trim).collect();
            // errors say where, never what the line holds (the file may not be the job's)
            if cols.len() < 2 {
                return Err(SpectrumError::Csv {
                    line: n + 1,
                    message: format!(
                        "expected two columns (wavelength_nm,value), found {}",
                        cols.len()
                    ),
                });
            }
            match (cols[0].parse::<f64>(), cols[1].parse::<f64>()) {
                (Ok(l), Ok(v)) => points.push([l, v]),
                _ if points.is_empty() && n == 0 => continue, // header
                (l, _) => {
                    return Err(SpectrumError::Csv {
                        line: n + 1,
                        message: format!(
                            "column {} is not a number",
                            if l.is_err() { 1 } else { 2 }
                        ),
                    })
                }
            }
        }
        Ok(points)
    }

    /// The bin values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Value of bin `i`.
    #[inline]
    pub fn bin(&self, i: usize) -> f64 {
        self.values[i]
    }

    /// Value at any wavelength: linear between bin centres, zero outside 350–800 nm.
    pub fn at(&self, lambda_nm: f64) -> f64 {
        let t = (lambda_nm - LAMBDA_MIN_NM) / STEP_NM;
        if !(0.0..=(N_BINS - 1) as f64).contains(&t) {
            return 0.0;
        }
        let i = (t.floor() as usize).min(N_BINS - 2);
        let f = t - i as f64;
        self.values[i] * (1.0 - f) + self.values[i + 1] * f
    }

    /// ∫ s(λ) dλ over the grid (sum of bins × 1 nm).
    pub fn integral(&self) -> f64 {
        self.values.iter().sum::<f64>() * STEP_NM
    }

    /// Largest bin value.
    pub fn max(&self) -> f64 {
        self.values.iter().copied().fold(0.0, f64::max)
    }

    /// Wavelength of the largest bin (the first one on ties), nm.
    pub fn peak_nm(&self) -> f64 {
        let mut best = 0;
        for (i, v) in self.values.iter().enumerate() {
            if *v > self.values[best] {
                best = i;
            }
        }
        bin_wavelength(best)
    }

    /// Scaled to peak 1 (the excitation convention, docs/physics.md, eq. (5)).
    pub fn peak_normalised(&self) -> Result<Self, SpectrumError> {
        let m = self.max();
        if m <= 0.0 {
            return Err(SpectrumError::AllZero);
        }
        Ok(self.scaled(1.0 / m))
    }

    /// Scaled to unit area, per nm (the emission convention, docs/physics.md, eq. (6)).
    pub fn area_normalised(&self) -> Result<Self, SpectrumError> {
        let a = self.integral();
        if a <= 0.0 {
            return Err(SpectrumError::AllZero);
        }
        Ok(self.scaled(1.0 / a))
    }

    /// Every bin multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            values: self.values.iter().map(|v| v * k).collect(),
        }
    }

    /// Bin-wise product.
    pub fn product(&self, other: &Spectrum) -> Self {
        Self {
            values: self
                .values
                .iter()
                .zip(&other.values)
                .map(|(a, b)| a * b)
                .collect(),
        }
    }
}

/// Linear interpolation through sorted points, zero outside [first, last].
fn interpolate(points: &[[f64; 2]], l: f64) -> f64 {
    let (first, last) = (points[0], points[points.len() - 1]);
    if l < first[0] || l > last[0] {
        return 0.0;
    }
    let k = points.partition_point(|p| p[0] <= l);
    if k == 0 {
        return first[1];
    }
    if k >= points.len() {
        return last[1];
    }
    let (a, b) = (points[k - 1], points[k]);
    a[1] + (b[1] - a[1]) * (l - a[0]) / (b[0] - a[0])
}

/// One log-normal band of the dye table (Siano & Metzler 1969; docs/physics.md, eq. (7)):
/// with ν = 1e7/λ, x = 1 + (ν − ν₀)(ρ² − 1)/(ρ H), g = exp(−ln2 (ln x / ln ρ)²) for x > 0,
/// and the Gaussian limit exp(−4 ln2 ((ν − ν₀)/H)²) when |ρ − 1| < 1e-4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogNormalBand {
    pub amplitude: f64,
    pub centre_nm: f64,
    pub fwhm_per_cm: f64,
    pub skew: f64,
}

impl LogNormalBand {
    /// Band value at wavelength `lambda_nm`.
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        let nu = 1e7 / lambda_nm;
        let nu0 = 1e7 / self.centre_nm;
        let (h, rho) = (self.fwhm_per_cm, self.skew);
        let ln2 = std::f64::consts::LN_2;
        if (rho - 1.0).abs() < 1e-4 {
            let d = (nu - nu0) / h;
            return self.amplitude * (-4.0 * ln2 * d * d).exp();
        }
        let x = 1.0 + (nu - nu0) * (rho * rho - 1.0) / (rho * h);
        if x <= 0.0 {
            return 0.0;
        }
        let r = x.ln() / rho.ln();
        self.amplitude * (-ln2 * r * r).exp()
    }

    /// Parses `amplitude,centre_nm,fwhm_per_cm,skew`.
    pub fn parse(text: &str) -> Option<Self> {
        let v: Vec<f64> = text
            .split(',')
            .map(|s| s.trim().parse().ok())
            .collect::<Option<_>>()?;
        if v.len() != 4 {
            return None;
        }
        Some(Self {
            amplitude: v[0],
            centre_nm: v[1],
            fwhm_per_cm: v[2],
            skew: v[3],
        })
    }
}

/// Sum of log-normal bands on the grid.
pub fn from_bands(bands: &[LogNormalBand]) -> Spectrum {
    Spectrum::from_fn(|l| bands.iter().map(|b| b.eval(l)).sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_interpolate_linearly_and_are_zero_outside() {
        let s = Spectrum::from_points(&[[500.0, 0.0], [520.0, 1.0], [540.0, 0.0]]).unwrap();
        assert_eq!(s.at(510.0), 0.5);
        assert_eq!(s.at(520.0), 1.0);
        assert_eq!(s.at(499.0), 0.0);
        assert_eq!(s.at(541.0), 0.0);
        // a triangle of base 40 and height 1 has area 20
        assert!((s.integral() - 20.0).abs() < 1e-12);
        assert!((s.area_normalised().unwrap().integral() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_points_are_rejected_with_their_index() {
        assert_eq!(
            Spectrum::from_points(&[[500.0, 1.0]]),
            Err(SpectrumError::TooFewPoints(1))
        );
        assert_eq!(
            Spectrum::from_points(&[[500.0, 1.0], [500.0, 1.0]]),
            Err(SpectrumError::NotIncreasing {
                index: 1,
                value: 500.0
            })
        );
        assert_eq!(
            Spectrum::from_points(&[[500.0, 1.0], [510.0, -1.0]]),
            Err(SpectrumError::Negative {
                index: 1,
                value: -1.0
            })
        );
        let zero = Spectrum::from_points(&[[100.0, 1.0], [200.0, 1.0]]).unwrap();
        assert_eq!(zero.area_normalised(), Err(SpectrumError::AllZero));
    }

    #[test]
    fn csv_with_header_and_comments_parses() {
        let p = Spectrum::parse_csv_points("wavelength_nm,value\n# c\n500, 0.5\n510\t1\n").unwrap();
        assert_eq!(p, vec![[500.0, 0.5], [510.0, 1.0]]);
        let e = Spectrum::parse_csv_points("500,1\nx,y\n").unwrap_err();
        assert!(matches!(e, SpectrumError::Csv { line: 2, .. }));
    }

    #[test]
    fn gaussian_limit_band_has_its_fwhm_in_wavenumbers() {
        let b = LogNormalBand {
            amplitude: 1.0,
            centre_nm: 500.0,
            fwhm_per_cm: 1000.0,
            skew: 1.0,
        };
        assert!((b.eval(500.0) - 1.0).abs() < 1e-12);
        // half maximum at ν₀ ± H/2
        let l = 1e7 / (1e7 / 500.0 + 500.0);
        assert!((b.eval(l) - 0.5).abs() < 1e-9);
    }

    #[test]
    fn skewed_band_peaks_at_its_centre_and_halves_at_fwhm() {
        let b = LogNormalBand {
            amplitude: 2.0,
            centre_nm: 510.0,
            fwhm_per_cm: 900.0,
            skew: 1.3,
        };
        assert!((b.eval(510.0) - 2.0).abs() < 1e-12);
        assert!(b.eval(505.0) < 2.0 && b.eval(515.0) < 2.0);
    }
}
