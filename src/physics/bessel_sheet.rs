//! The scanned Bessel light sheet (docs/physics.md §20): a beam focused through an annular
//! pupil, na_inner ≤ n sin θ ≤ na_outer, scanned along y during the exposure. Its field is
//! the scalar Debye integral over the annulus (eq. (94)); the sheet is the beam's intensity
//! integrated along the scan (eq. (95)), per photon normalised by the power every plane
//! carries (eq. (96)). One table per channel holds that profile over the specimen's x-range,
//! with its integrals, so the renderer reads it as it reads the Gaussian's closed forms.

use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

use super::psf::gauss_legendre;

/// Energy fraction per plane the table's support may leave out: the renderer integrates the
/// sheet over |z − z_s| ≤ h, h the smallest half-width holding 1 − this at every plane.
pub const BESSEL_SUPPORT_LOSS: f64 = 1e-3;

/// Largest number of x planes of a table (the profile is linear between them).
const MAX_PLANES: usize = 96;

/// Gauss–Legendre nodes per panel of the θ quadrature.
const PANEL_NODES: usize = 16;

/// The largest sin θ the ring may reach (its Gaussian tail is cut there).
const MAX_SIN: f64 = 0.999;

/// The annular pupil of a Bessel sheet and the light it passes (what a channel resolves).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BesselPupil {
    /// n sin θ of the annulus's outer and inner edges.
    pub na_outer: f64,
    pub na_inner: f64,
    /// Refractive index of the medium the beam focuses in.
    pub n: f64,
    /// Excitation wavelength in vacuum, nm.
    pub lambda_ex_nm: f64,
    /// Where the focus lies along x, µm.
    pub focus_x_um: f64,
}

impl BesselPupil {
    /// Wavenumber in the medium k = 2π n / λ, µm⁻¹.
    pub fn k(&self) -> f64 {
        TAU * self.n / (self.lambda_ex_nm * 1e-3)
    }

    /// The ring in sin θ: its centre s̄, its Gaussian half-width w_s (the 1/e² points of
    /// the pupil's intensity at na_inner / n and na_outer / n) and the angles θ it spans,
    /// ±2 w_s about s̄ (docs/physics.md, eq. (94a)).
    fn ring(&self) -> (f64, f64, f64, f64) {
        let s1 = self.na_inner / self.n;
        let s2 = self.na_outer / self.n;
        let (centre, half) = ((s1 + s2) / 2.0, (s2 - s1) / 2.0);
        let lo = (centre - 2.0 * half).max(0.0);
        let hi = (centre + 2.0 * half).min(MAX_SIN);
        (centre, half, lo.asin(), hi.asin())
    }

    /// The pupil's amplitude at sin θ = s: exp(−((s − s̄)/w_s)²) (eq. (94a)).
    #[inline]
    fn amplitude(s: f64, centre: f64, half: f64) -> f64 {
        let d = (s - centre) / half;
        (-d * d).exp()
    }

    /// Composite Gauss–Legendre nodes over the ring's θ: per node (weight · a(sin θ) ·
    /// √cos θ · sin θ, sin θ, cos θ), the factors of eq. (94), with at least `panels` panels.
    fn nodes(&self, panels: usize) -> Vec<(f64, f64, f64)> {
        let (centre, half, t1, t2) = self.ring();
        let (gx, gw) = gauss_legendre(PANEL_NODES);
        let h = (t2 - t1) / panels as f64;
        let mut out = Vec::with_capacity(panels * PANEL_NODES);
        for p in 0..panels {
            for (&x, &w) in gx.iter().zip(&gw) {
                let (s, c) = (t1 + (p as f64 + x) * h).sin_cos();
                out.push((
                    w * h * Self::amplitude(s, centre, half) * c.sqrt() * s,
                    s,
                    c,
                ));
            }
        }
        out
    }

    /// The power every plane x carries, ∫∫ |U|² dy dz = (2π / k²) ∫ a(s)² s dθ over the
    /// ring (eq. (96), Parseval's theorem for the Hankel transform: it does not depend on x).
    pub fn plane_power(&self) -> f64 {
        let (centre, half, t1, t2) = self.ring();
        let (gx, gw) = gauss_legendre(PANEL_NODES);
        let panels = 64;
        let h = (t2 - t1) / panels as f64;
        let mut sum = 0.0;
        for p in 0..panels {
            for (&x, &w) in gx.iter().zip(&gw) {
                let s = (t1 + (p as f64 + x) * h).sin();
                let a = Self::amplitude(s, centre, half);
                sum += w * h * a * a * s;
            }
        }
        let k = self.k();
        TAU * sum / (k * k)
    }

    /// The beam's intensity on its axis at distance ξ from the focus, |∫ a √cos θ sin θ
    /// e^{ikξ cos θ} dθ|² (eq. (94) at ρ = 0).
    pub fn on_axis(&self, xi: f64) -> f64 {
        let (_, _, t1, t2) = self.ring();
        let k = self.k();
        let turns = k * xi.abs() * (t1.cos() - t2.cos()) / PI;
        let (mut re, mut im) = (0.0, 0.0);
        for (a, _, c) in self.nodes((turns.ceil() as usize).clamp(4, 4096)) {
            let (s, co) = (k * xi * c).sin_cos();
            re += a * co;
            im += a * s;
        }
        re * re + im * im
    }

    /// The full width at half maximum of the on-axis intensity along x, µm: the beam's
    /// propagation length (eq. (97)), found on a grid fine against it.
    pub fn propagation_fwhm(&self) -> f64 {
        let s1 = self.na_inner / self.n;
        let s2 = self.na_outer / self.n;
        // the thin-annulus estimate 4 · 1.3916 / (k Δ cos θ) sets the search's scale
        let dc = (1.0 - s1 * s1).sqrt() - (1.0 - s2 * s2).sqrt();
        let guess = 4.0 * 1.391_557 / (self.k() * dc);
        let peak = self.on_axis(0.0);
        let step = guess / 1000.0;
        let mut prev = peak;
        for i in 1..20_000 {
            let here = self.on_axis(i as f64 * step);
            if here < 0.5 * peak {
                // linear between the two samples
                let xi = (i - 1) as f64 * step + step * (prev - 0.5 * peak) / (prev - here);
                return 2.0 * xi;
            }
            prev = here;
        }
        f64::INFINITY
    }
}

/// The profile across a scanned Bessel sheet over an x-range: per plane x_i, the density
/// p(x_i, ζ) per µm at ζ = |z − z_s| = j Δζ (∫ p dζ over all z is 1 − the loss outside the
/// support), with its integrals from ζ = 0, all exact for p linear in ζ between nodes and
/// in x between planes.
#[derive(Clone, Debug, PartialEq)]
pub struct BesselSheet {
    pub pupil: BesselPupil,
    x0: f64,
    dx: f64,
    planes: usize,
    dz: f64,
    nodes: usize,
    /// p, planes × nodes.
    p: Vec<f64>,
    /// ∫₀^ζ p, planes × nodes.
    cum: Vec<f64>,
    /// ∫₀^ζ ζ' p, planes × nodes.
    mom: Vec<f64>,
    /// The support's half-width h, µm.
    pub half_support: f64,
    /// The largest energy fraction any plane has outside ±h.
    pub support_loss: f64,
    /// The largest relative difference between a plane's computed power and eq. (96):
    /// the quadrature's error, reported.
    pub power_error: f64,
    /// FWHM of the profile's main lobe at the focus, µm.
    pub main_lobe_fwhm_um: f64,
    /// FWHM of the on-axis intensity along x, µm (eq. (97)).
    pub propagation_fwhm_um: f64,
}

impl BesselSheet {
    /// Builds the table for `pupil` over x in [x_lo, x_hi] (the specimen's extent).
    pub fn build(pupil: BesselPupil, x_lo: f64, x_hi: f64) -> Self {
        let k = pupil.k();
        let s2 = pupil.na_outer / pupil.n;
        let s1 = pupil.na_inner / pupil.n;
        let lambda_m = pupil.lambda_ex_nm * 1e-3 / pupil.n;
        // ρ grid fine against the main lobe (J₀'s first zero at 2.405 / (k s₂)), and wide
        // enough for the cone of rays at the farthest plane plus the focal field's extent,
        // which is set by the annulus's width
        let dz = lambda_m / (24.0 * s2);
        let far = (x_lo - pupil.focus_x_um)
            .abs()
            .max((x_hi - pupil.focus_x_um).abs());
        let (_, _, _, t_hi) = pupil.ring();
        let tan2 = t_hi.tan();
        // the Bessel–Gauss beam's envelope: the ring's transform falls as exp(−(kρ w_s/2)²)
        let margin = 4.0 / (k * (s2 - s1) / 4.0);
        let rho_max = far * tan2 + margin;
        let nodes = (rho_max / dz).ceil() as usize + 2;

        let propagation = pupil.propagation_fwhm();
        let planes = if x_hi > x_lo {
            (((x_hi - x_lo) / (propagation / 8.0)).ceil() as usize + 1).clamp(2, MAX_PLANES)
        } else {
            2
        };
        let dx = ((x_hi - x_lo) / (planes - 1) as f64).max(1e-9);

        let quad = ThetaQuadrature::new(&pupil, nodes, dz, far);
        let xs: Vec<f64> = (0..planes).map(|i| x_lo + i as f64 * dx).collect();
        let computed: Vec<Vec<f64>> = xs
            .par_iter()
            .map(|&x| quad.plane(x - pupil.focus_x_um))
            .collect();
        let focus = quad.plane(0.0);

        // each plane carries the sheet's photons: normalised by its own computed power,
        // which eq. (96) gives exactly (the difference is the quadrature's error, reported)
        let power = pupil.plane_power();
        let mut p = Vec::with_capacity(planes * nodes);
        let mut power_error = 0.0f64;
        for pl in &computed {
            let total = 2.0 * trapezoid(pl, dz);
            power_error = power_error.max((total / power - 1.0).abs());
            p.extend(pl.iter().map(|q| q / total));
        }
        let (cum, mom) = integrals(&p, planes, nodes, dz);
        // the support: the smallest ζ holding 1 − loss of every plane's energy
        let mut last = 0;
        for i in 0..planes {
            let row = &cum[i * nodes..(i + 1) * nodes];
            let total = row[nodes - 1];
            let j = row
                .iter()
                .position(|&c| 2.0 * (total - c) <= BESSEL_SUPPORT_LOSS)
                .unwrap_or(nodes - 1);
            last = last.max(j);
        }
        let keep = (last + 2).min(nodes);
        let support_loss = (0..planes)
            .map(|i| 1.0 - 2.0 * cum[i * nodes + keep - 1])
            .fold(0.0f64, f64::max);
        let trim = |v: &[f64]| -> Vec<f64> {
            (0..planes)
                .flat_map(|i| v[i * nodes..i * nodes + keep].iter().copied())
                .collect()
        };
        let main_lobe_fwhm_um = 2.0 * half_max_width(&focus, dz);
        BesselSheet {
            pupil,
            x0: x_lo,
            dx,
            planes,
            dz,
            nodes: keep,
            p: trim(&p),
            cum: trim(&cum),
            mom: trim(&mom),
            half_support: (keep - 1) as f64 * dz,
            support_loss,
            power_error,
            main_lobe_fwhm_um,
            propagation_fwhm_um: propagation,
        }
    }

    /// The planes x is between and the weight of the second (clamped to the table's range).
    #[inline]
    fn planes_at(&self, x: f64) -> (usize, usize, f64) {
        let t = ((x - self.x0) / self.dx).clamp(0.0, (self.planes - 1) as f64);
        let i = (t as usize).min(self.planes - 2);
        (i, i + 1, t - i as f64)
    }

    /// The node cell ζ is in and the offset in it; `None` past the support.
    #[inline]
    fn cell(&self, zeta: f64) -> Option<(usize, f64)> {
        let t = zeta / self.dz;
        if t >= (self.nodes - 1) as f64 {
            return None;
        }
        let j = t as usize;
        Some((j, zeta - j as f64 * self.dz))
    }

    /// p and its integrals from 0 to ζ ≥ 0 on plane i: (p, ∫₀^ζ p, ∫₀^ζ ζ' p).
    #[inline]
    fn on_plane(&self, i: usize, zeta: f64) -> (f64, f64, f64) {
        let base = i * self.nodes;
        let Some((j, tau)) = self.cell(zeta) else {
            let last = base + self.nodes - 1;
            return (0.0, self.cum[last], self.mom[last]);
        };
        let (pa, pb) = (self.p[base + j], self.p[base + j + 1]);
        let s = (pb - pa) / self.dz;
        let (c, m) = cell_integrals(pa, s, j as f64 * self.dz, tau);
        (pa + s * tau, self.cum[base + j] + c, self.mom[base + j] + m)
    }

    /// (p, F, G) at x and signed ζ: the density per µm, F(ζ) = ∫₀^ζ p (odd in ζ) and
    /// G(ζ) = ∫₀^ζ ζ' p (even), linear in x between planes.
    #[inline]
    fn at(&self, x: f64, zeta: f64) -> (f64, f64, f64) {
        let (i, i1, w) = self.planes_at(x);
        let a = zeta.abs();
        let (pa, ca, ma) = self.on_plane(i, a);
        let (pb, cb, mb) = self.on_plane(i1, a);
        let lerp = |u: f64, v: f64| u + w * (v - u);
        (lerp(pa, pb), zeta.signum() * lerp(ca, cb), lerp(ma, mb))
    }

    /// The density p(x, ζ) per µm of the sheet's photons at ζ = z − z_s (eq. (96)).
    #[inline]
    pub fn density(&self, x: f64, zeta: f64) -> f64 {
        self.at(x, zeta).0
    }

    /// ∫ p dζ over [ζ₀, ζ₁] at x.
    #[inline]
    pub fn integral(&self, x: f64, z0: f64, z1: f64) -> f64 {
        self.at(x, z1).1 - self.at(x, z0).1
    }

    /// (∫ p dζ, ∫ ζ p dζ) over [ζ₀, ζ₁] at x.
    #[inline]
    pub fn integral_and_moment(&self, x: f64, z0: f64, z1: f64) -> (f64, f64) {
        let (_, f0, g0) = self.at(x, z0);
        let (_, f1, g1) = self.at(x, z1);
        (f1 - f0, g1 - g0)
    }

    /// The energy inside the support at x, ∫ p over ±h.
    #[inline]
    pub fn inside(&self, x: f64) -> f64 {
        2.0 * self.at(x, self.half_support).1
    }

    /// A depth ζ drawn from p(x, ·) over the support by inverting its integral (exact for
    /// the interpolated profile), and its pdf p / ∫p; `None` where the plane holds nothing.
    pub fn sample(&self, x: f64, u: f64) -> Option<(f64, f64)> {
        let total = self.inside(x);
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let (i, i1, w) = self.planes_at(x);
        let (sign, v) = if u < 0.5 {
            (-1.0, 1.0 - 2.0 * u)
        } else {
            (1.0, 2.0 * u - 1.0)
        };
        let target = v * total / 2.0;
        let n = self.nodes;
        let cum_at = |j: usize| {
            let (a, b) = (self.cum[i * n + j], self.cum[i1 * n + j]);
            a + w * (b - a)
        };
        // the last node whose integral is below the target
        let (mut lo, mut hi) = (0usize, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if cum_at(mid) <= target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let p_at = |j: usize| {
            let (a, b) = (self.p[i * n + j], self.p[i1 * n + j]);
            a + w * (b - a)
        };
        let (pa, pb) = (p_at(lo), p_at(lo + 1));
        let s = (pb - pa) / self.dz;
        let r = target - cum_at(lo);
        // pa τ + s τ²/2 = r on [0, Δζ]
        let tau = if s.abs() < 1e-300 {
            if pa > 0.0 {
                r / pa
            } else {
                0.0
            }
        } else {
            let disc = (pa * pa + 2.0 * s * r).max(0.0);
            2.0 * r / (pa + disc.sqrt())
        };
        let zeta = (lo as f64 * self.dz + tau.clamp(0.0, self.dz)) * sign;
        let pdf = self.density(x, zeta) / total;
        (pdf > 0.0).then_some((zeta, pdf))
    }
}

/// A density over ζ that bounds the sheet's profile at every x: the largest p over the
/// table's planes at each node, linear between nodes (so it bounds every plane's
/// interpolant, and their interpolation in x, from above), normalised over the support.
/// The scattering pass draws its photons' depths from it and weights their first leg by
/// p(x, ζ) / q(ζ) (docs/physics.md §19.1, eq. (105)).
#[derive(Clone, Debug, PartialEq)]
pub struct BesselEnvelope {
    dz: f64,
    /// q at the nodes ζ_j = j Δζ, with ∫ q dζ over ±h = 1.
    q: Vec<f64>,
    /// ∫₀^ζ_j q.
    cum: Vec<f64>,
    /// ∫ max_i p(x_i, ζ) dζ over ±h before normalisation: the largest ratio p / q, ≥ 1.
    pub bound: f64,
}

impl BesselSheet {
    /// The launch density of the sheet's photons in the scattering pass.
    pub fn envelope(&self) -> BesselEnvelope {
        let n = self.nodes;
        let mut q: Vec<f64> = (0..n)
            .map(|j| {
                (0..self.planes)
                    .map(|i| self.p[i * n + j])
                    .fold(0.0, f64::max)
            })
            .collect();
        let (mut cum, _) = integrals(&q, 1, n, self.dz);
        let bound = 2.0 * cum[n - 1];
        if bound > 0.0 {
            q.iter_mut().for_each(|v| *v /= bound);
            cum.iter_mut().for_each(|v| *v /= bound);
        }
        BesselEnvelope {
            dz: self.dz,
            q,
            cum,
            bound,
        }
    }
}

impl BesselEnvelope {
    /// q(ζ), per µm (0 past the support).
    pub fn density(&self, zeta: f64) -> f64 {
        let t = zeta.abs() / self.dz;
        // NaN and past the support: nothing
        if t.is_nan() || t >= (self.q.len() - 1) as f64 {
            return 0.0;
        }
        let j = t as usize;
        let f = t - j as f64;
        self.q[j] + f * (self.q[j + 1] - self.q[j])
    }

    /// ζ drawn from q by inverting its integral (exact for the linear interpolant): u < ½
    /// below the sheet's centre, u ≥ ½ above.
    pub fn sample(&self, u: f64) -> f64 {
        let (sign, v) = if u < 0.5 {
            (-1.0, 1.0 - 2.0 * u)
        } else {
            (1.0, 2.0 * u - 1.0)
        };
        let n = self.q.len();
        let target = v * self.cum[n - 1];
        // the last node whose integral is at most the target
        let j = self
            .cum
            .partition_point(|&c| c <= target)
            .saturating_sub(1)
            .min(n - 2);
        let (pa, pb) = (self.q[j], self.q[j + 1]);
        let s = (pb - pa) / self.dz;
        let r = target - self.cum[j];
        // pa τ + s τ²/2 = r on [0, Δζ]
        let disc = (pa * pa + 2.0 * s * r).max(0.0);
        let denom = pa + disc.sqrt();
        let tau = if denom > 0.0 { 2.0 * r / denom } else { 0.0 };
        sign * (j as f64 * self.dz + tau.clamp(0.0, self.dz))
    }
}

/// The θ quadrature of eq. (94) and the Bessel factors J₀(k ρ_j sin θ) on the ρ grid,
/// computed once and shared by every plane.
struct ThetaQuadrature {
    /// Per node: weight · a(sin θ) · √cos θ · sin θ, and cos θ.
    amp: Vec<f64>,
    cos: Vec<f64>,
    /// J₀(k ρ_j sin θ_m), rows ρ_j = j Δρ, columns the nodes.
    j0: Vec<f64>,
    nodes: usize,
    /// The wavenumber k and the ρ (and ζ) grid's step Δρ.
    k: f64,
    dz: f64,
}

impl ThetaQuadrature {
    fn new(pupil: &BesselPupil, rows: usize, dz: f64, far: f64) -> Self {
        let k = pupil.k();
        let rho_max = rows as f64 * dz;
        let (_, _, t1, t2) = pupil.ring();
        // panels short against the oscillations of J₀(kρ sinθ) and e^{ikξ cosθ} in θ
        let phase = k * rho_max * (t2 - t1) + k * far * (t1.cos() - t2.cos());
        let panels = ((phase / PI).ceil() as usize).clamp(2, 20_000);
        let q = pupil.nodes(panels);
        let nodes = q.len();
        let j0: Vec<f64> = (0..rows)
            .into_par_iter()
            .flat_map_iter(|j| {
                let rho = j as f64 * dz;
                q.iter().map(move |&(_, s, _)| libm::j0(k * rho * s))
            })
            .collect();
        ThetaQuadrature {
            amp: q.iter().map(|n| n.0).collect(),
            cos: q.iter().map(|n| n.2).collect(),
            j0,
            nodes,
            k,
            dz,
        }
    }

    /// The plane at distance ξ from the focus: |U(ρ)|² on the ρ grid (eq. (94)), then its
    /// integral along the scan direction y at each ζ (eq. (95)): q(ξ, ζ) on the ζ grid,
    /// before normalisation.
    fn plane(&self, xi: f64) -> Vec<f64> {
        let k = self.k;
        let phase: Vec<(f64, f64)> = self
            .amp
            .iter()
            .zip(&self.cos)
            .map(|(&a, &c)| {
                let (s, co) = (k * xi * c).sin_cos();
                (a * co, a * s)
            })
            .collect();
        let intensity: Vec<f64> = self
            .j0
            .chunks_exact(self.nodes)
            .map(|row| {
                let (mut re, mut im) = (0.0, 0.0);
                for (&b, &(a, s)) in row.iter().zip(&phase) {
                    re += b * a;
                    im += b * s;
                }
                re * re + im * im
            })
            .collect();
        project(&intensity, self.dz)
    }
}

/// q(ζ) = ∫ I(√(y² + ζ²)) dy over all y (eq. (95)) for I linear in ρ between the grid's
/// nodes ρ_j = j Δ: in ρ the integral is the Abel transform 2 ∫_ζ I(ρ) ρ / √(ρ² − ζ²) dρ,
/// whose pieces are exact for a linear I.
fn project(intensity: &[f64], d: f64) -> Vec<f64> {
    let n = intensity.len();
    (0..n)
        .into_par_iter()
        .map(|i| {
            let z = i as f64 * d;
            let z2 = z * z;
            // the primitives of ρ/√(ρ²−z²) and ρ²/√(ρ²−z²) at ρ
            let prim = |r: f64| {
                let s = (r * r - z2).max(0.0).sqrt();
                (s, 0.5 * (r * s + z2 * (r + s).max(f64::MIN_POSITIVE).ln()))
            };
            let mut total = 0.0;
            let mut a = prim(z);
            for j in i..n - 1 {
                let (ra, rb) = (j as f64 * d, (j + 1) as f64 * d);
                let b = prim(rb);
                let (ia, ib) = (intensity[j], intensity[j + 1]);
                let slope = (ib - ia) / d;
                // I(ρ) = (ia − slope ra) + slope ρ on the cell
                total += (ia - slope * ra) * (b.0 - a.0) + slope * (b.1 - a.1);
                a = b;
            }
            2.0 * total
        })
        .collect()
}

/// ∫₀^∞ of a profile sampled at ζ_j = j Δ (linear between nodes).
fn trapezoid(v: &[f64], d: f64) -> f64 {
    v.windows(2).map(|w| 0.5 * (w[0] + w[1]) * d).sum()
}

/// Per plane, ∫₀^ζ p and ∫₀^ζ ζ' p at every node, exact for p linear between nodes.
fn integrals(p: &[f64], planes: usize, nodes: usize, d: f64) -> (Vec<f64>, Vec<f64>) {
    let mut cum = vec![0.0; planes * nodes];
    let mut mom = vec![0.0; planes * nodes];
    for i in 0..planes {
        let b = i * nodes;
        for j in 0..nodes - 1 {
            let (pa, pb) = (p[b + j], p[b + j + 1]);
            let (c, m) = cell_integrals(pa, (pb - pa) / d, j as f64 * d, d);
            cum[b + j + 1] = cum[b + j] + c;
            mom[b + j + 1] = mom[b + j] + m;
        }
    }
    (cum, mom)
}

/// Over the first τ of a node cell that starts at ζ_j, where p = p_j + s (ζ − ζ_j):
/// (∫ p, ∫ ζ p).
#[inline]
fn cell_integrals(pj: f64, s: f64, zj: f64, tau: f64) -> (f64, f64) {
    let t2 = tau * tau;
    (
        pj * tau + s * t2 / 2.0,
        zj * pj * tau + (zj * s + pj) * t2 / 2.0 + s * t2 * tau / 3.0,
    )
}

/// The ζ where a profile peaked at ζ = 0 first falls to half its peak (linear between nodes).
fn half_max_width(q: &[f64], d: f64) -> f64 {
    let half = q[0] / 2.0;
    for j in 1..q.len() {
        if q[j] < half {
            return d * ((j - 1) as f64 + (q[j - 1] - half) / (q[j - 1] - q[j]));
        }
    }
    d * (q.len() - 1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pupil() -> BesselPupil {
        BesselPupil {
            na_outer: 0.35,
            na_inner: 0.30,
            n: 1.33,
            lambda_ex_nm: 488.0,
            focus_x_um: 0.0,
        }
    }

    #[test]
    fn integrals_are_consistent_with_the_density() {
        let t = BesselSheet::build(pupil(), -40.0, 40.0);
        for &x in &[-33.0, 0.0, 12.5] {
            // F' = p by finite differences, and F(h) − F(−h) = inside
            for &z in &[0.13, 0.9, 2.7] {
                let e = 1e-5;
                let d = (t.integral(x, z - e, z + e)) / (2.0 * e);
                assert!(
                    (d - t.density(x, z)).abs() < 1e-6 * t.density(x, 0.0),
                    "{x} {z}"
                );
            }
            let inside = t.integral(x, -t.half_support, t.half_support);
            assert!((inside - t.inside(x)).abs() < 1e-12);
            assert!(
                inside > 1.0 - BESSEL_SUPPORT_LOSS - 1e-9 && inside <= 1.0 + 2e-3,
                "{inside}"
            );
        }
    }

    #[test]
    fn the_envelope_bounds_every_plane_and_its_draws_follow_it() {
        // eq. (105): q ≥ p(x, ζ) / bound at every x and ζ (so the first-leg ratio is at
        // most the bound), ∫ q = 1, and ζ(u) inverts q's integral
        let t = BesselSheet::build(pupil(), -40.0, 40.0);
        let e = t.envelope();
        assert!(e.bound >= 1.0 - BESSEL_SUPPORT_LOSS, "{}", e.bound);
        for i in 0..=80 {
            let x = -40.0 + i as f64;
            for j in 0..200 {
                let z = (j as f64 - 100.0) * t.half_support / 100.0;
                assert!(
                    t.density(x, z) <= e.bound * e.density(z) * (1.0 + 1e-12) + 1e-300,
                    "{x} {z}"
                );
            }
        }
        let m = 20_000;
        let total: f64 = (0..m)
            .map(|k| e.density(((k as f64 + 0.5) / m as f64 - 0.5) * 2.0 * t.half_support))
            .sum::<f64>()
            * 2.0
            * t.half_support
            / m as f64;
        assert!((total - 1.0).abs() < 1e-4, "{total}");
        for &u in &[0.01, 0.3, 0.5001, 0.77, 0.999] {
            let z = e.sample(u);
            // F(z) by a fine midpoint sum of q from 0
            let k = 20_000;
            let f: f64 = (0..k)
                .map(|i| e.density((i as f64 + 0.5) / k as f64 * z))
                .sum::<f64>()
                * z
                / k as f64;
            assert!((0.5 + f - u).abs() < 1e-6, "{u}: {z} {f}");
        }
    }

    #[test]
    fn sampling_inverts_the_integral() {
        let t = BesselSheet::build(pupil(), -40.0, 40.0);
        for &u in &[0.01, 0.3, 0.5001, 0.77, 0.999] {
            let (z, pdf) = t.sample(7.0, u).unwrap();
            let f = 0.5 + t.integral(7.0, 0.0, z) / t.inside(7.0);
            assert!((f - u).abs() < 1e-9, "{u} {f}");
            assert!((pdf - t.density(7.0, z) / t.inside(7.0)).abs() < 1e-12);
        }
    }
}
