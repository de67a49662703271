//! Spectral curves of the detection path (docs/physics.md, eq. (27)): the emission filter
//! transmission F(λ) and the camera quantum efficiency Q(λ), both as per-bin factors on the
//! 1 nm wavelength grid, so e_P = Σ_λ Φ_P(λ) F(λ) Q(λ) · 1 nm is exact for binned spectra.

use super::spectrum::{bin_wavelength, Spectrum, SpectrumError, N_BINS, STEP_NM};

/// An emission filter.
#[derive(Clone, Debug, PartialEq)]
pub enum Filter {
    None,
    /// Ideal edges: transmits [centre − width/2, centre + width/2].
    Bandpass {
        centre_nm: f64,
        width_nm: f64,
    },
    Longpass {
        edge_nm: f64,
    },
    Shortpass {
        edge_nm: f64,
    },
    /// Measured or user-given transmission, linearly interpolated, zero outside its points.
    Tabulated(Spectrum),
}

impl Filter {
    /// Transmission averaged over each 1 nm bin (ideal edges cut bins by their overlap).
    pub fn transmission(&self) -> Spectrum {
        let pass = |lo: f64, hi: f64| {
            Spectrum::from_bins(
                (0..N_BINS)
                    .map(|i| {
                        let (a, b) = (
                            bin_wavelength(i) - STEP_NM / 2.0,
                            bin_wavelength(i) + STEP_NM / 2.0,
                        );
                        ((b.min(hi) - a.max(lo)) / STEP_NM).clamp(0.0, 1.0)
                    })
                    .collect(),
            )
        };
        match self {
            Filter::None => Spectrum::constant(1.0),
            Filter::Bandpass {
                centre_nm,
                width_nm,
            } => pass(centre_nm - width_nm / 2.0, centre_nm + width_nm / 2.0),
            Filter::Longpass { edge_nm } => pass(*edge_nm, f64::INFINITY),
            Filter::Shortpass { edge_nm } => pass(f64::NEG_INFINITY, *edge_nm),
            Filter::Tabulated(s) => s.clone(),
        }
    }

    /// A short description for logs and summaries.
    pub fn describe(&self) -> String {
        match self {
            Filter::None => "none".into(),
            Filter::Bandpass {
                centre_nm,
                width_nm,
            } => format!("bandpass {centre_nm}/{width_nm} nm"),
            Filter::Longpass { edge_nm } => format!("longpass {edge_nm} nm"),
            Filter::Shortpass { edge_nm } => format!("shortpass {edge_nm} nm"),
            Filter::Tabulated(_) => "tabulated".into(),
        }
    }
}

/// A tabulated curve in 0..1 from `[nm, value]` points (filters, QE): clamped to 1.
pub fn curve_from_points(points: &[[f64; 2]]) -> Result<Spectrum, SpectrumError> {
    let s = Spectrum::from_points(points)?;
    Ok(Spectrum::from_bins(
        s.values().iter().map(|v| v.min(1.0)).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_bandpass_passes_its_width() {
        let t = Filter::Bandpass {
            centre_nm: 525.0,
            width_nm: 50.0,
        }
        .transmission();
        assert!((t.integral() - 50.0).abs() < 1e-9);
        assert_eq!(t.at(525.0), 1.0);
        assert_eq!(t.at(560.0), 0.0);
        // the edge bins at 500 and 550 nm are half inside
        assert_eq!(t.at(500.0), 0.5);
    }

    #[test]
    fn longpass_and_shortpass_split_the_range() {
        let l = Filter::Longpass { edge_nm: 600.5 }.transmission();
        let s = Filter::Shortpass { edge_nm: 600.5 }.transmission();
        for i in 0..N_BINS {
            assert!((l.bin(i) + s.bin(i) - 1.0).abs() < 1e-12);
        }
        assert_eq!(l.at(601.0), 1.0);
        assert_eq!(l.at(600.0), 0.0);
    }
}
