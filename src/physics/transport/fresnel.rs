//! Light meeting a boundary between refractive indices n₁ (the side it comes from) and n₂
//! (docs/physics.md §14, eqs. (59)–(60)): the unpolarised Fresnel reflectance, Snell
//! refraction with total internal reflection, and the mirror reflection.

use glam::DVec3;

/// Unpolarised Fresnel reflectance for light going from index `n1` into index `n2` with
/// `cos_i` = cos θᵢ ∈ [0, 1] the cosine of its angle to the normal (eq. (59)): the mean of
/// the s and p reflectances; 1 beyond the critical angle (total internal reflection) and
/// exactly 0 between equal indices.
#[inline]
pub fn reflectance(n1: f64, n2: f64, cos_i: f64) -> f64 {
    if n1 == n2 {
        return 0.0;
    }
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// The direction of light with unit direction `d` refracted through a surface whose unit
/// `normal` points back toward the side it comes from (d · normal ≤ 0), from index `n1`
/// into `n2` (Snell's law, eq. (60)); `None` beyond the critical angle (total internal
/// reflection).
#[inline]
pub fn refract(d: DVec3, normal: DVec3, n1: f64, n2: f64) -> Option<DVec3> {
    let eta = n1 / n2;
    let cos_i = -d.dot(normal);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(d * eta + normal * (eta * cos_i - cos_t))
}

/// The mirror reflection of the direction `d` off a surface with unit normal `normal`
/// (either orientation).
#[inline]
pub fn reflect(d: DVec3, normal: DVec3) -> DVec3 {
    d - normal * (2.0 * d.dot(normal))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_reflects_the_square_of_the_index_contrast() {
        for (n1, n2) in [
            (1.0, 1.33),
            (1.33, 1.0),
            (1.0, 1.5),
            (1.37, 1.0),
            (1.0, 4.0),
        ] {
            let r = ((n1 - n2) / (n1 + n2)) * ((n1 - n2) / (n1 + n2));
            assert!((reflectance(n1, n2, 1.0) - r).abs() < 1e-15, "{n1} → {n2}");
        }
        assert_eq!(reflectance(1.4, 1.4, 0.3), 0.0);
        // grazing incidence reflects everything
        assert!((reflectance(1.0, 1.5, 0.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let (n1, n2) = (1.5f64, 1.0f64);
        let crit = (n2 / n1).asin();
        for dth in [1e-6, 0.01, 0.3] {
            let th = crit + dth;
            assert_eq!(reflectance(n1, n2, th.cos()), 1.0);
            let d = DVec3::new(th.sin(), 0.0, -th.cos());
            assert!(refract(d, DVec3::Z, n1, n2).is_none());
        }
        // just inside it light still gets through, and R rises toward 1
        let r = reflectance(n1, n2, (crit - 1e-3).cos());
        assert!(r < 1.0 && r > 0.5, "{r}");
        // never beyond it going into the denser medium
        for k in 0..=100 {
            let c = k as f64 / 100.0;
            assert!(reflectance(n2, n1, c) < 1.0 || c == 0.0);
        }
    }

    #[test]
    fn refraction_obeys_snell_and_reciprocity_and_brewster() {
        for (n1, n2) in [(1.0, 1.33), (1.37, 1.0), (1.5, 1.2)] {
            for k in 1..90 {
                let th = (k as f64).to_radians();
                let d = DVec3::new(th.sin(), 0.0, -th.cos());
                let Some(t) = refract(d, DVec3::Z, n1, n2) else {
                    assert!(n1 * th.sin() > n2);
                    continue;
                };
                assert!((t.length() - 1.0).abs() < 1e-14);
                assert!(t.z < 0.0 && t.y == 0.0);
                // n₁ sin θᵢ = n₂ sin θₜ
                assert!((n1 * th.sin() - n2 * t.x).abs() < 1e-14);
                // the reflectance is the same both ways along a path (Stokes' relations)
                let back = reflectance(n2, n1, -t.z);
                assert!((reflectance(n1, n2, th.cos()) - back).abs() < 1e-13);
            }
            // at Brewster's angle tan θ_B = n₂/n₁ the p wave is not reflected: R = rs²/2
            let tb = (n2 / n1).atan();
            let ct = (1.0 - (n1 / n2 * tb.sin()).powi(2)).sqrt();
            let rs = (n1 * tb.cos() - n2 * ct) / (n1 * tb.cos() + n2 * ct);
            assert!((reflectance(n1, n2, tb.cos()) - rs * rs / 2.0).abs() < 1e-15);
        }
        let d = DVec3::new(0.6, 0.0, -0.8);
        assert_eq!(reflect(d, DVec3::Z), DVec3::new(0.6, 0.0, 0.8));
        assert_eq!(reflect(d, -DVec3::Z), DVec3::new(0.6, 0.0, 0.8));
    }
}
