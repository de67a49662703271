//! The Henyey–Greenstein phase function (docs/physics.md §14, eqs. (53)–(56)): its density
//! in cos θ, its CDF, exact inverse-CDF sampling that is stable as g → 0, and the turn of a
//! direction by a deflection θ and an azimuth φ.

use crate::rng::SampleStream;
use glam::DVec3;

/// Density of cos θ under Henyey–Greenstein with anisotropy g, on [−1, 1] (eq. (53) times
/// 2π, the azimuth integrated out).
pub fn hg_pdf_cos(g: f64, cos_theta: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * cos_theta;
    0.5 * (1.0 - g * g) / (d * d.sqrt())
}

/// P(cos θ ≤ mu) under Henyey–Greenstein with anisotropy g (eq. (54)), in a form without
/// 1/g: (1 − g)(1 + μ) / (d (1 + g + d)), d = √(1 + g² − 2gμ).
pub fn hg_cdf_cos(g: f64, mu: f64) -> f64 {
    let d = (1.0 + g * g - 2.0 * g * mu).sqrt();
    (1.0 - g) * (1.0 + mu) / (d * (1.0 + g + d))
}

/// cos θ drawn from Henyey–Greenstein with anisotropy g ∈ (−1, 1) by the exact inverse of
/// its CDF, from one uniform number `xi` ∈ [0, 1) (eq. (55)). The form used has no 1/g:
/// with u = 2ξ − 1 it is (u + g)/(1 + g u) + g (1 − u²)(1 − g²) / (2 (1 + g u)²), which is
/// exactly u (isotropic) at g = 0 and loses no precision for small |g|.
#[inline]
pub fn sample_hg_cos(g: f64, xi: f64) -> f64 {
    let u = 2.0 * xi - 1.0;
    let inv_t = 1.0 / (1.0 + g * u);
    let c = inv_t * ((u + g) + 0.5 * g * (1.0 - u * u) * (1.0 - g * g) * inv_t);
    c.clamp(-1.0, 1.0)
}

/// Two unit vectors that make a right-handed orthonormal basis with the unit vector `n`
/// (branch-free, continuous except across n.z = 0's sign; Duff et al. 2017).
#[inline]
pub fn orthonormal_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A uniform azimuth as a point (a, b) of the unit disc, 0 < a² + b² ≤ 1, whose angle is
/// the azimuth (eq. (56)): drawn by rejection from the square (accepted with probability
/// π/4), so no trigonometric function is evaluated. Each try takes one hash of `stream`
/// split into two 32-bit uniforms, far finer than any angle that matters here.
#[inline]
pub fn sample_azimuth(stream: &mut SampleStream) -> (f64, f64) {
    loop {
        let (u, v) = stream.uniform_pair();
        let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
        let r2 = a * a + b * b;
        if r2 <= 1.0 && r2 > 0.0 {
            return (a, b);
        }
    }
}

/// The unit direction deflected from the unit vector `dir` by the polar angle whose cosine
/// is `cos_theta`, at the azimuth of the non-zero vector (a, b) about it (for example
/// (cos φ, sin φ), or a point of [`sample_azimuth`]) (eq. (56)). One Newton step toward
/// unit length keeps rounding from building up over a long walk.
#[inline]
pub fn deflect(dir: DVec3, cos_theta: f64, a: f64, b: f64) -> DVec3 {
    let k = ((1.0 - cos_theta * cos_theta).max(0.0) / (a * a + b * b)).sqrt();
    let (t1, t2) = orthonormal_basis(dir);
    let w = t1 * (k * a) + t2 * (k * b) + dir * cos_theta;
    w * (1.5 - 0.5 * w.length_squared())
}

/// A direction uniform over the sphere from two uniforms: cos θ = 1 − 2u, φ = 2πv.
#[inline]
pub fn uniform_direction(u: f64, v: f64) -> DVec3 {
    let c = 1.0 - 2.0 * u;
    let s = (1.0 - c * c).max(0.0).sqrt();
    let (sin_phi, cos_phi) = (2.0 * std::f64::consts::PI * v).sin_cos();
    DVec3::new(s * cos_phi, s * sin_phi, c)
}

/// A Henyey–Greenstein scattering of `dir` with anisotropy g, its random numbers from
/// `stream` (eqs. (55), (56)).
#[inline]
pub fn scatter_hg(dir: DVec3, g: f64, stream: &mut SampleStream) -> DVec3 {
    let cos_theta = sample_hg_cos(g, stream.uniform());
    let (a, b) = sample_azimuth(stream);
    deflect(dir, cos_theta, a, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{hash_key, SampleStream};

    /// The textbook inverse CDF, with its 1/g (fine away from g = 0).
    fn textbook(g: f64, xi: f64) -> f64 {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * xi);
        (1.0 + g * g - s * s) / (2.0 * g)
    }

    #[test]
    fn sampling_inverts_the_cdf_exactly_for_every_g() {
        for g in [-0.99, -0.7, -0.1, -1e-9, 0.0, 1e-9, 0.01, 0.5, 0.9, 0.99] {
            for k in 0..=1000 {
                let xi = k as f64 / 1000.0;
                let mu = sample_hg_cos(g, xi);
                assert!((-1.0..=1.0).contains(&mu));
                // F(F⁻¹(ξ)) = ξ up to rounding: μ's last bits (a few ε) move F by
                // ε·p(μ), up to 1e-12 where p peaks (10⁴ at |g| = 0.99)
                let back = hg_cdf_cos(g, mu);
                let tol = 1e-14 + 8.0 * f64::EPSILON * hg_pdf_cos(g, mu);
                assert!((back - xi).abs() < tol, "g {g} ξ {xi}: F(μ) = {back}");
            }
        }
        // g = 0 is the isotropic 2ξ − 1 exactly, and the form agrees with the textbook
        // one where that is well conditioned
        for k in 0..100 {
            let xi = (k as f64 + 0.5) / 100.0;
            assert_eq!(sample_hg_cos(0.0, xi), 2.0 * xi - 1.0);
            for g in [0.3, -0.6, 0.95] {
                assert!((sample_hg_cos(g, xi) - textbook(g, xi)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn pdf_is_normalised_and_the_derivative_of_the_cdf() {
        for g in [-0.8, 0.0, 0.3, 0.9] {
            let n = 200_000;
            let h = 2.0 / n as f64;
            // midpoint rule; for g = 0.9 the peak at μ = 1 is 1.9/0.01³/2 = 950, smooth on h
            let total: f64 = (0..n)
                .map(|i| hg_pdf_cos(g, -1.0 + (i as f64 + 0.5) * h) * h)
                .sum();
            assert!((total - 1.0).abs() < 1e-6, "g {g}: ∫p = {total}");
            for mu in [-0.9, -0.2, 0.4, 0.8] {
                let d = 1e-6;
                let num = (hg_cdf_cos(g, mu + d) - hg_cdf_cos(g, mu - d)) / (2.0 * d);
                let p = hg_pdf_cos(g, mu);
                assert!((num - p).abs() < 1e-6 * p.max(1.0), "g {g} μ {mu}");
            }
        }
    }

    #[test]
    fn sampled_mean_cosine_is_g_and_second_moment_is_one_plus_two_g_squared_over_three() {
        // HG's Legendre moments are gˡ: E[μ] = g, E[P₂(μ)] = g², i.e. E[μ²] = (1 + 2g²)/3
        let n = 400_000u64;
        for g in [-0.5f64, 0.0, 0.01, 0.75, 0.9] {
            let key = hash_key(&[0x4847, g.to_bits()]);
            let (mut s1, mut s2, mut s1sq, mut s2sq) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let mu = sample_hg_cos(g, SampleStream::new(key, i).uniform());
                s1 += mu;
                s1sq += mu * mu;
                s2 += mu * mu;
                s2sq += mu.powi(4);
            }
            let nf = n as f64;
            let (m1, m2) = (s1 / nf, s2 / nf);
            // standard errors from the samples' own variances; 4 of them
            let se1 = ((s1sq / nf - m1 * m1) / (nf - 1.0)).sqrt();
            let se2 = ((s2sq / nf - m2 * m2) / (nf - 1.0)).sqrt();
            assert!((m1 - g).abs() < 4.0 * se1, "g {g}: ⟨μ⟩ = {m1} ± {se1}");
            let e2 = (1.0 + 2.0 * g * g) / 3.0;
            assert!((m2 - e2).abs() < 4.0 * se2, "g {g}: ⟨μ²⟩ = {m2} ± {se2}");
        }
    }

    #[test]
    fn deflection_keeps_the_angle_to_the_old_direction_and_a_uniform_azimuth() {
        let dirs = [
            DVec3::Z,
            -DVec3::Z,
            DVec3::X,
            DVec3::new(0.3, -0.4, 0.5).normalize(),
            DVec3::new(1e-12, 0.0, -1.0).normalize(),
        ];
        for d in dirs {
            let (t1, t2) = orthonormal_basis(d);
            assert!(t1.dot(d).abs() < 1e-15 && t2.dot(d).abs() < 1e-15);
            assert!(t1.dot(t2).abs() < 1e-15);
            assert!((t1.cross(t2) - d).length() < 1e-15);
            let n = 20_000;
            let mut mean = DVec3::ZERO;
            for i in 0..n {
                let phi = 2.0 * std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
                // the azimuth's vector need not be of unit length
                let w = deflect(d, 0.3, 2.0 * phi.cos(), 2.0 * phi.sin());
                assert!((w.length() - 1.0).abs() < 1e-15);
                assert!((w.dot(d) - 0.3).abs() < 1e-14);
                mean += w / n as f64;
            }
            // stratified azimuths: the mean is the cone's axis times cos θ, up to O(1/n²)
            assert!((mean - d * 0.3).length() < 1e-6, "{d}: {mean}");
        }
    }

    #[test]
    fn sampled_azimuths_are_uniform() {
        // 8 equal sectors: each count is binomial(n, 1/8), SE √(n · 1/8 · 7/8); and the
        // first two Fourier moments E[cos φ], E[sin 2φ]… vanish (SE √(1/(2n)))
        let n = 200_000;
        let mut st = SampleStream::new(hash_key(&[0xa21]), 0);
        let mut bins = [0u32; 8];
        let (mut c1, mut s1, mut c2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let (a, b) = sample_azimuth(&mut st);
            let r2 = a * a + b * b;
            assert!(r2 > 0.0 && r2 <= 1.0);
            let phi = b.atan2(a);
            let k = ((phi + std::f64::consts::PI) / (std::f64::consts::PI / 4.0)) as usize;
            bins[k.min(7)] += 1;
            c1 += phi.cos();
            s1 += phi.sin();
            c2 += (2.0 * phi).cos();
        }
        let nf = n as f64;
        let se_bin = (nf / 8.0 * 7.0 / 8.0).sqrt();
        for c in bins {
            assert!((c as f64 - nf / 8.0).abs() < 4.0 * se_bin, "{bins:?}");
        }
        let se = (0.5 / nf).sqrt();
        for m in [c1, s1, c2] {
            assert!((m / nf).abs() < 4.0 * se, "{c1} {s1} {c2}");
        }
    }
}
