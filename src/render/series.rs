//! The series of eˣ and φ₁(x) = (eˣ − 1)/x near 0 that the field's build and the walks
//! through the sheet take instead of libm where a voxel is optically thin (docs/physics.md,
//! eq. (33); ARCHITECTURE.md, "how the walk stays cheap").

/// φ₁(x) = (eˣ − 1)/x, exact to double precision (series near 0).
#[inline]
pub fn phi1(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0)))
    } else {
        x.exp_m1() / x
    }
}

/// eˣ, with the series near 0 (no libm call for optically thin voxels).
#[inline]
pub fn exp_small(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0)))
    } else {
        x.exp()
    }
}

/// Below this |x|, [`exp_small`] and [`phi1`] use their series, whose first omitted term
/// (x⁴/24, x⁴/120) is under 5 × 10⁻¹⁸: exact in double precision.
pub const SERIES_MAX: f64 = 1e-4;

/// eˣ to second order, for the walks whose every exponent is below [`SERIES_MAX`]: the
/// relative error, under x³/6 < 1.7 × 10⁻¹³, is far below the f32 precision (6 × 10⁻⁸) at
/// which the attenuation and the image are stored.
#[inline(always)]
pub fn exp_thin(x: f64) -> f64 {
    1.0 + x * (1.0 + x * 0.5)
}

/// φ₁(x) to second order, for |x| < [`SERIES_MAX`] (relative error under x³/24).
#[inline(always)]
pub fn phi1_thin(x: f64) -> f64 {
    1.0 + x * (0.5 + x * (1.0 / 6.0))
}
