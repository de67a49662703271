//! The transverse spread of a pencil beam under the renderer's walk (docs/physics.md
//! §19.5): photons start at a point along +x and random-walk ([`super::walk`]); their mean
//! squared distance from the start's axis along z at path length s has an exact form for
//! any phase function in an unbounded medium (eq. (93)), the Fermi–Eyges growth
//! μ_s (1 − g²) s³ / 9 at small s. What `lsfm validate` compares (check C13).

use super::walk::{LegOptics, Walker};
use super::Total;
use crate::rng::{hash_key, SampleStream};
use crate::specimen::Grid;
use glam::DVec3;

/// The exact ⟨(z(s) − z₀)²⟩ of photons that start along +x in an unbounded medium of
/// scattering coefficient μ_s and Henyey–Greenstein g, at path length s (eq. (93)): with
/// a = μ_s (1 − g) and b = μ_s (1 − g²) (HG's first two Legendre moments g and g²),
/// (2/3) [s/a − (1 − e^{−as})/a² − ((1 − e^{−bs})/b − (1 − e^{−as})/a)/(a − b)]; g ≠ 0, 1.
pub fn exact_z2(mu_s: f64, g: f64, s: f64) -> f64 {
    let a = mu_s * (1.0 - g);
    let b = mu_s * (1.0 - g * g);
    let ea = -(-a * s).exp_m1();
    let eb = -(-b * s).exp_m1();
    2.0 / 3.0 * (s / a - ea / (a * a) - (eb / b - ea / a) / (a - b))
}

/// ⟨(z(s) − z₀)²⟩ over `photons` photons walked from `start` along +x through `grid` with
/// `op`, at each of the path lengths `lengths` (ascending), as totals over the photons
/// (divide by the count): each photon's path is its polyline from the start through its
/// scattering points; one reaching the block's surface before the longest length is a
/// defect of the caller's block (it panics: the block must hold every path).
pub fn pencil_z2(
    grid: &Grid,
    op: &LegOptics,
    start: DVec3,
    lengths: &[f64],
    photons: u64,
    seed: u64,
) -> Vec<Total> {
    let key = hash_key(&[seed, 0x5b_7ead]);
    let mut walker = Walker::new(grid, &[]);
    let (mut em, mut vertices) = (Vec::new(), Vec::new());
    let mut out = vec![Total::default(); lengths.len()];
    for i in 0..photons {
        let mut st = SampleStream::new(key, i);
        vertices.clear();
        let fate = walker.walk(
            op,
            start,
            DVec3::X,
            1.0,
            &|_| 1.0,
            &mut st,
            &mut em,
            &mut vertices,
        );
        let (exit, _) = fate.exit.unwrap_or((start, DVec3::X));
        let points: Vec<DVec3> = std::iter::once(start)
            .chain(vertices.iter().map(|v| v.pos))
            .chain(std::iter::once(exit))
            .collect();
        let (mut k, mut travelled) = (0, 0.0);
        for leg in points.windows(2) {
            let l = (leg[1] - leg[0]).length();
            while k < lengths.len() && lengths[k] <= travelled + l {
                let p = leg[0] + (leg[1] - leg[0]) * ((lengths[k] - travelled) / l.max(1e-300));
                out[k].add((p.z - start.z).powi(2));
                k += 1;
            }
            travelled += l;
        }
        assert!(
            k == lengths.len(),
            "photon {i} left the block after {travelled} µm, before {} µm",
            lengths[lengths.len() - 1]
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exact_spread_grows_as_fermi_eyges_at_small_path_lengths_and_diffusively_later() {
        let (mu, g) = (0.1, 0.9);
        let b = mu * (1.0 - g * g);
        let s = 0.5;
        assert!((exact_z2(mu, g, s) / (b * s.powi(3) / 9.0) - 1.0).abs() < 0.01);
        // long paths: diffusion, ⟨z²⟩ → (2/3) s / a, a = μ_s (1 − g)
        let s = 1e5;
        let a = mu * (1.0 - g);
        assert!((exact_z2(mu, g, s) / (2.0 / 3.0 * s / a) - 1.0).abs() < 0.01);
    }
}
