//! Check C11 of docs/physics.md §12: the photon-transport kernel of §14 (the code `lsfm
//! slab` runs) against a published slab and against the closed forms of a slab that only
//! absorbs.

use super::checks::{row, CheckResult, Effort};
use super::slab;
use crate::physics::transport::fresnel::reflectance;
use crate::physics::transport::slab::{SlabFractions, SlabParams};

/// van de Hulst's values for the slab MCML's paper checks (albedo 0.9, optical thickness
/// 2, g 0.75, index-matched): total reflectance 0.09739 and total transmittance 0.66096
/// (H. C. van de Hulst, Multiple Light Scattering, 1980, as quoted by Wang, Jacques and
/// Zheng, Comput. Methods Programs Biomed. 47:131, 1995).
pub(super) const VAN_DE_HULST: (f64, f64) = (0.09739, 0.66096);

/// The tables' own precision: their last digit.
const TABLE_PRECISION: f64 = 1e-5;

fn run(p: SlabParams, photons: u64) -> SlabFractions {
    // the parameters are ours: a refusal is a defect of this module
    slab::run(p, photons, 0)
        .unwrap_or_else(|e| panic!("check C11's slab is refused: {e}"))
        .fractions
}

pub fn check_transport(e: Effort) -> Vec<CheckResult> {
    let photons = if e.seeds >= 16 { 1_000_000 } else { 200_000 };
    let mut rows = Vec::new();
    let f = run(SlabParams::in_air(0.9, 2.0, 0.75, 1.0), photons);
    for (name, got, want) in [
        (
            "11 slab R, a 0.9 b 2 g 0.75 n 1 (van de Hulst)",
            f.reflectance,
            VAN_DE_HULST.0,
        ),
        (
            "11 slab T, a 0.9 b 2 g 0.75 n 1 (van de Hulst)",
            f.transmittance,
            VAN_DE_HULST.1,
        ),
    ] {
        rows.push(row(
            name,
            want,
            got.value,
            (4.0 * got.standard_error + TABLE_PRECISION) / want,
            format!("{photons} photons; tolerance 4 standard errors"),
        ));
    }
    // a pure absorber of index 1.4 in air: every photon stays on the normal, so the slab
    // is a Fabry–Perot of intensities (eq. (62)): T = (1 − R)² e^{−b} / (1 − R² e^{−2b}),
    // R_total = R + (1 − R)² R e^{−2b} / (1 − R² e^{−2b}), R the face's reflectance
    let p = SlabParams::in_air(0.0, 1.0, 0.0, 1.4);
    let r = reflectance(1.0, 1.4, 1.0);
    let e2 = (-2.0 * p.optical_thickness).exp();
    let t_want = (1.0 - r) * (1.0 - r) * (-p.optical_thickness).exp() / (1.0 - r * r * e2);
    let r_want = r + (1.0 - r) * (1.0 - r) * r * e2 / (1.0 - r * r * e2);
    let f = run(p, photons);
    for (name, got, want) in [
        (
            "11 absorbing slab R (Fresnel, n 1.4, b 1)",
            f.reflectance,
            r_want,
        ),
        (
            "11 absorbing slab T (Fresnel, n 1.4, b 1)",
            f.transmittance,
            t_want,
        ),
    ] {
        rows.push(row(
            name,
            want,
            got.value,
            4.0 * got.standard_error.max(1e-12) / want,
            format!("{photons} photons; tolerance 4 standard errors"),
        ));
    }
    rows
}
