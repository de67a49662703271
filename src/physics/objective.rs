//! The detection objective (docs/physics.md §7): a telecentric (orthographic) thin lens
//! with finite aperture, focused on z_f, with cone half-angle θ_max = asin(NA / n) and
//! object-space pixel a = pitch / M.

/// Which side of the specimen the objective looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    PlusZ,
    MinusZ,
}

impl Side {
    /// +1 for +z, −1 for −z: the z-sign of rays travelling toward the objective.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Side::PlusZ => 1.0,
            Side::MinusZ => -1.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Objective {
    pub na: f64,
    pub immersion_index: f64,
    pub magnification: f64,
    pub pixel_pitch_um: f64,
    /// Sensor width (columns) and height (rows), pixels.
    pub width: u32,
    pub height: u32,
    pub side: Side,
    pub focus_offset_um: f64,
    /// Optical axis (x, y): the image centre.
    pub center_um: [f64; 2],
}

impl Objective {
    /// θ_max = asin(NA / n).
    pub fn theta_max(&self) -> f64 {
        (self.na / self.immersion_index).asin()
    }

    /// sin² θ_max.
    pub fn sin2_theta_max(&self) -> f64 {
        let s = self.na / self.immersion_index;
        s * s
    }

    /// Fraction of isotropic emission collected: (1 − cos θ_max)/2 (docs/physics.md, eq. (28)).
    pub fn collection_fraction(&self) -> f64 {
        (1.0 - self.theta_max().cos()) / 2.0
    }

    /// Object-space pixel size a = p / M, µm.
    pub fn pixel_um(&self) -> f64 {
        self.pixel_pitch_um / self.magnification
    }

    /// Specimen (x, y) of the corner of pixel (0, 0) with the largest y and smallest x.
    /// Columns run along +x, rows along −y (docs/physics.md, eq. (22)), centred on the optical
    /// axis.
    pub fn corner_um(&self) -> [f64; 2] {
        let a = self.pixel_um();
        [
            self.center_um[0] - a * self.width as f64 / 2.0,
            self.center_um[1] + a * self.height as f64 / 2.0,
        ]
    }

    /// The pixel grid on the focal plane, precomputed for [`FilmGeometry::point`].
    #[inline]
    pub fn film(&self) -> FilmGeometry {
        FilmGeometry {
            corner: self.corner_um(),
            pixel_um: self.pixel_um(),
        }
    }

    /// Specimen (x, y) of the point at fractional position (u, v) ∈ [0,1)² inside pixel
    /// (col, row).
    #[inline]
    pub fn film_point(&self, col: u32, row: u32, u: f64, v: f64) -> [f64; 2] {
        self.film().point(col, row, u, v)
    }

    /// Specimen (x, y) of pixel (col, row)'s centre.
    pub fn pixel_center(&self, col: u32, row: u32) -> [f64; 2] {
        self.film_point(col, row, 0.5, 0.5)
    }

    /// The cone of accepted directions, precomputed for [`Cone::sample`].
    #[inline]
    pub fn cone(&self) -> Cone {
        Cone {
            sin_theta_max: self.sin2_theta_max().sqrt(),
            side: self.side.sign(),
        }
    }

    /// Direction inside the cone, cosine-distributed (pdf cos θ / (π sin² θ_max)), drawing
    /// pairs of uniform numbers from `uniform` (see [`Cone::sample`]).
    #[inline]
    pub fn sample_direction(&self, uniform: impl FnMut() -> (f64, f64)) -> [f64; 3] {
        self.cone().sample(uniform)
    }

    /// The estimator's constant a² · π sin² θ_max (docs/physics.md, eq. (26)):
    /// Φ̂ = this · ∫ j T ds.
    pub fn estimator_scale(&self) -> f64 {
        let a = self.pixel_um();
        a * a * std::f64::consts::PI * self.sin2_theta_max()
    }
}

/// The object-space pixel grid on the focal plane (docs/physics.md, eq. (22)): the corner
/// of pixel (0, 0) with the largest y and smallest x, and the pixel a = p / M. Columns run
/// along +x, rows along −y. What [`Objective::film_point`] and the renderer's draw share.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmGeometry {
    pub corner: [f64; 2],
    pub pixel_um: f64,
}

impl FilmGeometry {
    /// Specimen (x, y) of the point at fractional position (u, v) ∈ [0,1)² inside pixel
    /// (col, row).
    #[inline(always)]
    pub fn point(&self, col: u32, row: u32, u: f64, v: f64) -> [f64; 2] {
        let (c, a) = (self.corner, self.pixel_um);
        [c[0] + (col as f64 + u) * a, c[1] - (row as f64 + v) * a]
    }
}

/// sin and cos of (π/4) t for |t| ≤ 1 by their Taylor series to x¹³ and x¹⁴ (x = (π/4) t;
/// the next terms are below (π/4)¹⁵/15! = 2.6e-14 and (π/4)¹⁶/16! = 1.0e-15, far below
/// any length the direction resolves), evaluated in Estrin's scheme (short dependency
/// chains) without a libm call: the concentric map's angle.
#[inline(always)]
fn sin_cos_quarter(t: f64) -> (f64, f64) {
    let x = std::f64::consts::FRAC_PI_4 * t;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let [s0, s1, s2, s3, s4, s5, s6, _] = SIN_SERIES;
    let [c0, c1, c2, c3, c4, c5, c6, c7] = COS_SERIES;
    let s = (s0 + s1 * x2) + x4 * (s2 + s3 * x2) + x8 * ((s4 + s5 * x2) + x4 * s6);
    let c = (c0 + c1 * x2) + x4 * (c2 + c3 * x2) + x8 * ((c4 + c5 * x2) + x4 * (c6 + c7 * x2));
    (x * s, c)
}

/// (−1)ⁿ/(2n+1)! and (−1)ⁿ/(2n)!, n = 0…7.
const SIN_SERIES: [f64; 8] = series(1);
const COS_SERIES: [f64; 8] = series(0);

const fn series(odd: u32) -> [f64; 8] {
    let mut out = [0.0; 8];
    let mut n = 0;
    while n < 8 {
        let m = 2 * n as u32 + odd;
        let mut f = 1.0;
        let mut k = 2;
        while k <= m {
            f *= k as f64;
            k += 1;
        }
        out[n] = if n % 2 == 0 { 1.0 / f } else { -1.0 / f };
        n += 1;
    }
    out
}

/// The objective's cone of accepted directions: sin θ_max and the z-sign of rays toward
/// the objective. What [`Objective::sample_direction`] and the renderer's draw share.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    pub sin_theta_max: f64,
    pub side: f64,
}

impl Cone {
    /// A direction in the cone of half-angle asin(`sin_theta_max`), cosine-distributed
    /// (pdf cos θ / (π sin² θ_max), docs/physics.md, eq. (25)): a uniform point of the disc
    /// of radius sin θ_max, found by rejection from its square (no trigonometry), lifted
    /// onto the hemisphere (Malley's method), its z-sign `side` (toward the objective).
    #[inline]
    pub fn sample(&self, mut uniform: impl FnMut() -> (f64, f64)) -> [f64; 3] {
        let (x, y) = loop {
            let (u, v) = uniform();
            let (x, y) = (2.0 * u - 1.0, 2.0 * v - 1.0);
            if x * x + y * y < 1.0 {
                break (x, y);
            }
        };
        self.lift(x, y)
    }

    /// The same distribution from one point (u, v) of the unit square, mapped onto the
    /// disc by Shirley and Chiu's concentric map (area-preserving, so a stratified square
    /// gives a stratified disc; no rejection, so one point per sample): for samplers whose
    /// numbers must not be thrown away (docs/physics.md, eq. (49)).
    #[inline]
    pub fn map_square(&self, u: f64, v: f64) -> [f64; 3] {
        let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
        let (x, y) = if a == 0.0 && b == 0.0 {
            (0.0, 0.0)
        } else {
            // φ = (π/4) t with |t| ≤ 1 on the branch |a| > |b|, π/2 − (π/4) t on the other,
            // whose cos and sin are the sin and cos of (π/4) t
            if a.abs() > b.abs() {
                let (s, c) = sin_cos_quarter(b / a);
                (a * c, a * s)
            } else {
                let (s, c) = sin_cos_quarter(a / b);
                (b * s, b * c)
            }
        };
        self.lift(x, y)
    }

    /// A point (x, y) of the unit disc, scaled to radius sin θ_max and lifted onto the
    /// hemisphere toward the objective (Malley's method).
    #[inline(always)]
    fn lift(&self, x: f64, y: f64) -> [f64; 3] {
        let (dx, dy) = (x * self.sin_theta_max, y * self.sin_theta_max);
        [dx, dy, (1.0 - dx * dx - dy * dy).sqrt() * self.side]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{pixel_key, SampleStream};

    fn obj() -> Objective {
        Objective {
            na: 0.5,
            immersion_index: 1.33,
            magnification: 10.0,
            pixel_pitch_um: 6.5,
            width: 4,
            height: 2,
            side: Side::PlusZ,
            focus_offset_um: 0.0,
            center_um: [0.0, 0.0],
        }
    }

    #[test]
    fn pixel_grid_runs_along_plus_x_and_minus_y() {
        let o = obj();
        assert!((o.pixel_um() - 0.65).abs() < 1e-12);
        let p00 = o.pixel_center(0, 0);
        let p10 = o.pixel_center(1, 0);
        let p01 = o.pixel_center(0, 1);
        assert!(p10[0] > p00[0] && p01[1] < p00[1]);
        assert!((p00[0] + 1.5 * 0.65).abs() < 1e-12 && (p00[1] - 0.5 * 0.65).abs() < 1e-12);
    }

    #[test]
    fn sampled_directions_are_cosine_distributed_in_the_cone() {
        // Histogram of cos θ against the pdf: P(cos θ ≥ t) = (1 − t²)/sin²θmax·… check the
        // mean of cos θ: E[cos θ] = (2/3)(1 − cos³θm)/sin²θm for the cosine-weighted cone.
        // (the sampler the renderer uses, fed by the renderer's counter-based stream)
        let o = obj();
        let n = 1_000_000;
        let mut sum = 0.0;
        let ct_max = o.theta_max().cos();
        let mut rng = SampleStream::new(pixel_key(1, 2, 3, 4), 5);
        for _ in 0..n {
            let d = o.sample_direction(|| rng.uniform_pair());
            assert!(d[2] >= ct_max - 1e-12);
            sum += d[2];
        }
        // cos θ spans [0.927, 1] with σ ≈ 0.02, so the mean's standard error is ≈ 2e-5
        // relative: 1e-4 is 5 standard errors
        let expect = 2.0 / 3.0 * (1.0 - ct_max.powi(3)) / o.sin2_theta_max();
        assert!((sum / n as f64 / expect - 1.0).abs() < 1e-4);
        let down = Objective {
            side: Side::MinusZ,
            ..o
        };
        assert!(down.sample_direction(|| rng.uniform_pair())[2] < 0.0);
    }

    #[test]
    fn the_quarter_sin_cos_series_is_within_its_truncation_error() {
        for i in -1000..=1000 {
            let t = i as f64 / 1000.0;
            let (s, c) = sin_cos_quarter(t);
            let x = std::f64::consts::FRAC_PI_4 * t;
            // the truncated terms, 2.6e-14 and 1.0e-15 at |t| = 1, plus rounding
            assert!(
                (s - x.sin()).abs() < 3e-14 && (c - x.cos()).abs() < 2e-15,
                "{t}"
            );
        }
    }

    #[test]
    fn concentric_directions_have_the_cone_s_distribution() {
        // the concentric map fed by a 1000 × 1000 grid of cell centres: the mean of cos θ
        // and of ρ² = sin²θ/sin²θ_max (1/2 for a uniform disc) to the grid's quadrature
        // error (the map is area-preserving and piecewise smooth: O(1/√n) near its seams
        // at worst, 1e-3 of 1e-6 cells here)
        let o = obj();
        let c = o.cone();
        let ct_max = o.theta_max().cos();
        let m = 1000;
        let (mut sum, mut rho2) = (0.0, 0.0);
        for i in 0..m {
            for j in 0..m {
                let d = c.map_square((i as f64 + 0.5) / m as f64, (j as f64 + 0.5) / m as f64);
                assert!(d[2] >= ct_max - 1e-12);
                sum += d[2];
                rho2 += (d[0] * d[0] + d[1] * d[1]) / o.sin2_theta_max();
            }
        }
        let n = (m * m) as f64;
        let expect = 2.0 / 3.0 * (1.0 - ct_max.powi(3)) / o.sin2_theta_max();
        assert!((sum / n / expect - 1.0).abs() < 1e-5, "{}", sum / n);
        assert!((rho2 / n - 0.5).abs() < 1e-4, "{}", rho2 / n);
    }
}
