//! The light sheet (docs/physics.md §5): N_ph photons at λ_ex over the exposure, spread
//! over height H along y, propagating along ±x, thin along z.

use std::sync::Arc;

use super::bessel_sheet::{BesselPupil, BesselSheet};

/// Fraction of a Gaussian sheet's energy outside |z − z_s| > GAUSSIAN_SUPPORT_W · w is
/// erfc(3√2) ≈ 2e-9: the renderer integrates the sheet over ±3 w(x) and neglects the rest.
pub const GAUSSIAN_SUPPORT_W: f64 = 3.0;

/// The profile across the sheet (along z).
#[derive(Clone, Debug, PartialEq)]
pub enum SheetProfile {
    /// Slab of thickness T: E = N_ph / (H T) inside |z − z_s| ≤ T/2: the sheet of Abdellah
    /// et al. 2015 (docs/physics.md, eq. (11)).
    Uniform { thickness_um: f64 },
    /// Gaussian beam: waist w₀ at x = x_f, Rayleigh range x_R = π w₀² n / λ_ex.
    Gaussian {
        w0_um: f64,
        waist_x_um: f64,
        rayleigh_um: f64,
    },
    /// Scanned Bessel–Gauss beam from an annular pupil: the profile tabulated over the
    /// specimen's x-range (docs/physics.md §20).
    Bessel(Arc<BesselSheet>),
}

/// Direction of travel along x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Propagation {
    /// Enters at the −x face and travels along +x.
    PlusX,
    /// Enters at the +x face and travels along −x.
    MinusX,
}

/// Which sides light the specimen and, with two, how their images become one
/// (docs/physics.md §17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sides {
    /// One sheet, travelling along [`SheetGeometry::propagation`].
    One,
    /// Two opposed sheets of the same shape and photons, one entering at each face.
    Both(Fusion),
}

/// How a two-sided sheet's sides make one image (docs/physics.md §17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fusion {
    /// Both lit at once: one exposure, irradiance E₊ + E₋ (eq. (81)).
    Simultaneous,
    /// Two exposures, one per side, added pixel by pixel.
    Sum,
    /// Two exposures averaged pixel by pixel.
    Mean,
    /// Two exposures weighted per pixel by their local contrast at scale σ₁ (eq. (82)).
    Contrast { sigma_px: f64 },
}

impl Sides {
    /// Whether the two sides are two exposures (fused afterwards) rather than one.
    pub fn exposures(&self) -> usize {
        match self {
            Sides::Both(f) if *f != Fusion::Simultaneous => 2,
            _ => 1,
        }
    }

    /// Sheets lit over the section: 2 with both sides, whether at once or one after the other.
    pub fn sheets(&self) -> usize {
        match self {
            Sides::One => 1,
            Sides::Both(_) => 2,
        }
    }
}

/// A light sheet of one excitation line (N_ph is carried by the channel): what the renderer
/// reads, resolved per channel by [`SheetGeometry::for_channel`].
#[derive(Clone, Debug, PartialEq)]
pub struct Sheet {
    pub profile: SheetProfile,
    pub height_um: f64,
    pub center_y_um: f64,
    pub propagation: Propagation,
    /// The half-angle θ_p of the pivot sweep in the xy plane, radians; 0 for a sheet that
    /// does not pivot (docs/physics.md §18).
    pub pivot_rad: f64,
}

/// The profile of a job's sheet before a channel's excitation wavelength is known: the
/// Gaussian's Rayleigh range depends on λ_ex (docs/physics.md, eq. (15)), so each channel
/// resolves its own [`SheetProfile`] ([`SheetShape::at`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SheetShape {
    /// Slab of thickness T (docs/physics.md, eq. (11)).
    Uniform { thickness_um: f64 },
    /// Gaussian beam of waist w₀ at x = x_f (docs/physics.md, eqs. (12)–(14)).
    Gaussian { w0_um: f64, waist_x_um: f64 },
    /// Scanned Bessel–Gauss beam from the annulus na_inner..na_outer, focused at x = x_f
    /// (docs/physics.md §20).
    Bessel {
        na_outer: f64,
        na_inner: f64,
        focus_x_um: f64,
    },
}

/// The sheet a job describes, shared by its channels: [`SheetGeometry::for_channel`] gives
/// each channel its [`Sheet`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SheetGeometry {
    pub shape: SheetShape,
    pub height_um: f64,
    pub center_y_um: f64,
    /// The direction of the one sheet, or of the first of two (the one entering at −x).
    pub propagation: Propagation,
    pub sides: Sides,
    /// The pivot sweep's half-angle, radians (0: none).
    pub pivot_rad: f64,
}

/// The Rayleigh range x_R = π w₀² n / λ_ex of a Gaussian beam of waist w₀ in a medium of
/// refractive index n, λ_ex in nm (converted to µm; docs/physics.md, eq. (15)).
pub fn rayleigh_range(w0_um: f64, n: f64, lambda_ex_nm: f64) -> f64 {
    std::f64::consts::PI * w0_um * w0_um * n / (lambda_ex_nm * 1e-3)
}

impl SheetShape {
    /// A Gaussian from its FWHM at the waist: w₀ = FWHM / √(2 ln 2) (docs/physics.md,
    /// eq. (14)).
    pub fn gaussian_from_fwhm(fwhm_um: f64, waist_x_um: f64) -> Self {
        SheetShape::Gaussian {
            w0_um: fwhm_um / (2.0 * std::f64::consts::LN_2).sqrt(),
            waist_x_um,
        }
    }

    /// The profile at excitation wavelength λ_ex in a medium of index n, over the x-range
    /// `xs` of the specimen: the Gaussian's Rayleigh range by [`rayleigh_range`], the Bessel
    /// sheet's table by [`BesselSheet::build`]; the slab's depends on none of them.
    pub fn at(&self, n: f64, lambda_ex_nm: f64, xs: (f64, f64)) -> SheetProfile {
        match *self {
            SheetShape::Uniform { thickness_um } => SheetProfile::Uniform { thickness_um },
            SheetShape::Gaussian { w0_um, waist_x_um } => SheetProfile::Gaussian {
                w0_um,
                waist_x_um,
                rayleigh_um: rayleigh_range(w0_um, n, lambda_ex_nm),
            },
            SheetShape::Bessel {
                na_outer,
                na_inner,
                focus_x_um,
            } => SheetProfile::Bessel(Arc::new(BesselSheet::build(
                BesselPupil {
                    na_outer,
                    na_inner,
                    n,
                    lambda_ex_nm,
                    focus_x_um,
                },
                xs.0,
                xs.1,
            ))),
        }
    }
}

impl SheetGeometry {
    /// The sheet of a channel exciting at λ_ex, in a medium of refractive index n, over
    /// the specimen's x-range `xs`.
    pub fn for_channel(&self, n: f64, lambda_ex_nm: f64, xs: (f64, f64)) -> Sheet {
        Sheet {
            profile: self.shape.at(n, lambda_ex_nm, xs),
            height_um: self.height_um,
            center_y_um: self.center_y_um,
            propagation: self.propagation,
            pivot_rad: self.pivot_rad,
        }
    }
}

impl Sheet {
    /// The same sheet entering from the opposite face (the other side of a two-sided
    /// sheet: the same shape, height and photons; docs/physics.md §17).
    pub fn reversed(&self) -> Sheet {
        Sheet {
            propagation: match self.propagation {
                Propagation::PlusX => Propagation::MinusX,
                Propagation::MinusX => Propagation::PlusX,
            },
            ..self.clone()
        }
    }

    /// Beam radius w(x) = w₀ √(1 + ((x − x_f)/x_R)²) (Gaussian), half the slab (uniform),
    /// or a third of the Bessel sheet's support (which holds all but 10⁻³ of its photons).
    pub fn w(&self, x: f64) -> f64 {
        match &self.profile {
            SheetProfile::Uniform { thickness_um } => thickness_um / 2.0,
            SheetProfile::Bessel(t) => t.half_support / GAUSSIAN_SUPPORT_W,
            SheetProfile::Gaussian {
                w0_um,
                waist_x_um,
                rayleigh_um,
            } => {
                let d = (x - waist_x_um) / rayleigh_um;
                w0_um * (1.0 + d * d).sqrt()
            }
        }
    }

    /// Thickness as reported: T (uniform), the FWHM at the waist (Gaussian), the FWHM of
    /// the main lobe at the focus (Bessel).
    pub fn thickness_fwhm(&self) -> f64 {
        match &self.profile {
            SheetProfile::Uniform { thickness_um } => *thickness_um,
            SheetProfile::Gaussian { w0_um, .. } => w0_um * (2.0 * std::f64::consts::LN_2).sqrt(),
            SheetProfile::Bessel(t) => t.main_lobe_fwhm_um,
        }
    }

    /// The Bessel sheet's table, if the profile is one.
    #[inline]
    pub fn bessel(&self) -> Option<&BesselSheet> {
        match &self.profile {
            SheetProfile::Bessel(t) => Some(t),
            _ => None,
        }
    }

    /// Whether the profile is the Gaussian beam.
    #[inline]
    pub fn is_gaussian(&self) -> bool {
        matches!(self.profile, SheetProfile::Gaussian { .. })
    }

    /// The sheet's height band along y: [y_c − H/2, y_c + H/2] (docs/physics.md, §5).
    #[inline]
    pub fn y_band(&self) -> (f64, f64) {
        (
            self.center_y_um - self.height_um / 2.0,
            self.center_y_um + self.height_um / 2.0,
        )
    }

    /// The uniform slab's unattenuated irradiance E₀ = N_ph / (H T), photons/µm²
    /// (docs/physics.md, eqs. (10), (11)); `None` for the Gaussian, whose E₀ varies across
    /// the sheet.
    #[inline]
    pub fn uniform_irradiance(&self, photons: f64) -> Option<f64> {
        match self.profile {
            SheetProfile::Uniform { thickness_um } => {
                Some(photons / (self.height_um * thickness_um))
            }
            SheetProfile::Gaussian { .. } | SheetProfile::Bessel(_) => None,
        }
    }

    /// The integral I = ∫₀ˡ E₀(s_a + u) e^{slope·u} du of the Gaussian sheet of N_ph =
    /// `photons` at z_s along a ray piece of length l that starts at height `z_a` with
    /// direction cosine `w_z`, w taken at the piece's midpoint `x_mid`: with ζ₀ =
    /// √2 (z_a − z_s)/w, b = √2 ω_z / w and γ = slope / (2b) the exponent −(ζ₀ + b u)² +
    /// slope·u is quadratic in u, so I is a difference of erfs (docs/physics.md, eq. (34);
    /// w changes by (Δx/x_R)² across a voxel, §11).
    #[allow(clippy::too_many_arguments)] // the piece's scalars, kept in registers
    #[inline]
    pub fn gaussian_piece(
        &self,
        photons: f64,
        z_s: f64,
        x_mid: f64,
        z_a: f64,
        w_z: f64,
        l: f64,
        slope: f64,
    ) -> f64 {
        let w = self.w(x_mid);
        let pre = photons * (2.0 / std::f64::consts::PI).sqrt() / (self.height_um * w);
        let zeta0 = std::f64::consts::SQRT_2 * (z_a - z_s) / w;
        let beta = std::f64::consts::SQRT_2 * w_z / w;
        let c = slope / (2.0 * beta);
        let diff = erf_diff(zeta0 - c, zeta0 + beta * l - c);
        pre * (c * c - 2.0 * c * zeta0).exp() * std::f64::consts::PI.sqrt() / 2.0 * diff / beta
    }

    /// ∫₀ˡ E₀(s_a + u) e^{slope·u} du for the Bessel sheet of N_ph = `photons` at z_s along
    /// a ray piece as in [`Sheet::gaussian_piece`], the profile taken at the piece's
    /// midpoint `x_mid`: exact in the profile, the attenuation taken at the piece's
    /// centroid under it, e^{slope ū} (docs/physics.md, eq. (98); relative error at most
    /// (slope·l)²/8).
    #[allow(clippy::too_many_arguments)] // the piece's scalars, kept in registers
    #[inline]
    pub fn bessel_piece(
        t: &BesselSheet,
        height_um: f64,
        photons: f64,
        z_s: f64,
        x_mid: f64,
        z_a: f64,
        w_z: f64,
        l: f64,
        slope: f64,
    ) -> f64 {
        let (za, zb) = (z_a - z_s, z_a - z_s + w_z * l);
        let (lo, hi) = if za <= zb { (za, zb) } else { (zb, za) };
        let (m0, m1) = t.integral_and_moment(x_mid, lo, hi);
        if m0 <= 0.0 {
            return 0.0;
        }
        // ∫ p dζ / |ω_z| over the piece, its centroid ū = (ζ̄ − ζ_a)/ω_z along it
        let u_bar = ((m1 / m0 - za) / w_z).clamp(0.0, l);
        photons / height_um * m0 / w_z.abs() * (slope * u_bar).exp()
    }

    /// Half-extent in z around z_s where the renderer integrates the sheet at position x.
    pub fn half_support(&self, x: f64) -> f64 {
        match &self.profile {
            SheetProfile::Uniform { thickness_um } => thickness_um / 2.0,
            SheetProfile::Gaussian { .. } => GAUSSIAN_SUPPORT_W * self.w(x),
            SheetProfile::Bessel(t) => t.half_support,
        }
    }

    /// Largest half-support over the x-range between x0 and x1: w(x) grows with the
    /// distance from the waist, so it is the half-support at the end farther from it.
    #[inline]
    pub fn max_half_support(&self, x0: f64, x1: f64) -> f64 {
        let far = match self.profile {
            SheetProfile::Gaussian { waist_x_um, .. }
                if (x0 - waist_x_um).abs() > (x1 - waist_x_um).abs() =>
            {
                x0
            }
            _ => x1,
        };
        self.half_support(far)
    }

    /// Whether y lies in the sheet's height.
    #[inline]
    pub fn covers_y(&self, y: f64) -> bool {
        (y - self.center_y_um).abs() <= self.height_um / 2.0
    }

    /// Unattenuated irradiance per photon of the sheet, µm⁻² (multiply by N_ph): uniform
    /// 1/(H T) inside the slab; Gaussian (1/H) √(2/π)/w(x) · exp(−2 (z − z_s)²/w(x)²)
    /// (docs/physics.md, eqs. (10)–(12)). Zero outside the height.
    pub fn irradiance_per_photon(&self, x: f64, y: f64, z: f64, z_s: f64) -> f64 {
        if !self.covers_y(y) {
            return 0.0;
        }
        match &self.profile {
            SheetProfile::Bessel(t) => t.density(x, z - z_s) / self.height_um,
            SheetProfile::Uniform { thickness_um } => {
                if (z - z_s).abs() <= thickness_um / 2.0 {
                    1.0 / (self.height_um * thickness_um)
                } else {
                    0.0
                }
            }
            SheetProfile::Gaussian { .. } => {
                let w = self.w(x);
                let d = (z - z_s) / w;
                (2.0 / std::f64::consts::PI).sqrt() / (self.height_um * w) * (-2.0 * d * d).exp()
            }
        }
    }

    /// ∫ of the per-photon irradiance over z in [z0, z1] at position x, µm⁻¹ (per unit height
    /// already divided by H): the exact integral of the profile (erf for the Gaussian).
    pub fn z_integral_per_photon(&self, x: f64, z0: f64, z1: f64, z_s: f64) -> f64 {
        match &self.profile {
            SheetProfile::Bessel(t) => t.integral(x, z0 - z_s, z1 - z_s) / self.height_um,
            SheetProfile::Uniform { thickness_um } => {
                let lo = z0.max(z_s - thickness_um / 2.0);
                let hi = z1.min(z_s + thickness_um / 2.0);
                (hi - lo).max(0.0) / (self.height_um * thickness_um)
            }
            SheetProfile::Gaussian { .. } => {
                let w = self.w(x);
                let s = std::f64::consts::SQRT_2 / w;
                0.5 * erf_diff((z0 - z_s) * s, (z1 - z_s) * s) / self.height_um
            }
        }
    }
}

/// erf(b) − erf(a) without cancellation in the tails.
pub fn erf_diff(a: f64, b: f64) -> f64 {
    if a > 0.0 && b > 0.0 {
        libm::erfc(a) - libm::erfc(b)
    } else if a < 0.0 && b < 0.0 {
        libm::erfc(-b) - libm::erfc(-a)
    } else {
        libm::erf(b) - libm::erf(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian() -> Sheet {
        Sheet {
            profile: SheetShape::gaussian_from_fwhm(5.0, 0.0).at(1.33, 488.0, (-50.0, 50.0)),
            height_um: 100.0,
            center_y_um: 0.0,
            propagation: Propagation::PlusX,
            pivot_rad: 0.0,
        }
    }

    #[test]
    fn gaussian_profile_carries_one_photon_per_unit_height() {
        let s = gaussian();
        // ∫∫ E dy dz = 1 per photon: numerically over z, times H.
        let n = 20000;
        let (lo, hi) = (-30.0, 30.0);
        let dz = (hi - lo) / n as f64;
        let sum: f64 = (0..n)
            .map(|i| s.irradiance_per_photon(40.0, 0.0, lo + (i as f64 + 0.5) * dz, 0.0) * dz)
            .sum();
        assert!((sum * s.height_um - 1.0).abs() < 1e-9, "{sum}");
        assert!((s.z_integral_per_photon(40.0, lo, hi, 0.0) * s.height_um - 1.0).abs() < 1e-12);
    }

    #[test]
    fn gaussian_fwhm_is_reported_and_beam_widens_by_sqrt2_at_rayleigh_range() {
        let s = gaussian();
        assert!((s.thickness_fwhm() - 5.0).abs() < 1e-12);
        if let SheetProfile::Gaussian {
            w0_um, rayleigh_um, ..
        } = s.profile
        {
            assert!((s.w(rayleigh_um) / w0_um - 2f64.sqrt()).abs() < 1e-12);
            // x_R = π w0² n / λ
            assert!(
                (rayleigh_um - std::f64::consts::PI * w0_um * w0_um * 1.33 / 0.488).abs() < 1e-9
            );
        }
    }

    #[test]
    fn uniform_slab_integral_is_overlap_over_h_t() {
        let s = Sheet {
            profile: SheetProfile::Uniform { thickness_um: 4.0 },
            ..gaussian()
        };
        assert_eq!(s.irradiance_per_photon(0.0, 0.0, 1.9, 0.0), 1.0 / 400.0);
        assert_eq!(s.irradiance_per_photon(0.0, 0.0, 2.1, 0.0), 0.0);
        assert!((s.z_integral_per_photon(0.0, 1.0, 5.0, 0.0) - 1.0 / 400.0).abs() < 1e-15);
    }
}
