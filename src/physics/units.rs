//! Physical constants and unit conversions (docs/physics.md §1, eqs. (1)–(3)).

/// Molecules per µm³ at 1 µM: N_A · 1e-6 mol/L / 1e15 µm³/L (docs/physics.md, eq. (2)).
pub const MOLECULES_PER_UM3_PER_UM: f64 = 602.214_076;

/// σ(λ) [µm²] = SIGMA_PER_EPSILON · ε [M⁻¹ cm⁻¹] · ex(λ): ln 10 · 1000 / N_A in cm², times 1e8 µm²/cm²
/// (docs/physics.md, eq. (1): 3.8235e-13).
pub const SIGMA_PER_EPSILON: f64 = 3.823_5e-13;

/// Planck constant times the speed of light, J·m (CODATA 2018 exact values).
pub const HC_J_M: f64 = 6.626_070_15e-34 * 299_792_458.0;

/// Photons in the exposure from laser power: N_ph = P · t · λ / (h c)
/// (docs/physics.md, eq. (3)).
pub fn photons_from_power(power_w: f64, exposure_s: f64, lambda_nm: f64) -> f64 {
    power_w * exposure_s * lambda_nm * 1e-9 / HC_J_M
}

/// Number density N [molecules/µm³] of a dye at concentration c [µM].
pub fn number_density(concentration_um: f64) -> f64 {
    MOLECULES_PER_UM3_PER_UM * concentration_um
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_milliwatt_for_ten_ms_at_488_nm_is_2_46e13_photons() {
        // 1e-3 W · 1e-2 s · 488e-9 m / (6.626e-34 · 2.998e8) = 2.4567e13
        let n = photons_from_power(1e-3, 1e-2, 488.0);
        assert!((n / 2.4567e13 - 1.0).abs() < 1e-4, "{n}");
    }

    #[test]
    fn sigma_constant_matches_ln10_1000_over_avogadro() {
        let exact = std::f64::consts::LN_10 * 1000.0 / 6.022_140_76e23 * 1e8;
        assert!((SIGMA_PER_EPSILON / exact - 1.0).abs() < 1e-4);
    }
}
