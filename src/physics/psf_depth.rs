//! The detection PSF with the Gibson–Lanni aberration of a refractive-index mismatch
//! (docs/physics.md §21): one aberrated table of src/physics/psf.rs (signed defocus b,
//! radius a) per node of a grid in c = k d, the depth's phase, and κ = k, the wavenumber
//! (needed only where the immersion or coverslip differs from the design), built once per
//! job. The renderer picks a node with the weights of linear interpolation in c and κ, then
//! a plane and radius in it as for the index-matched table (eq. (103)).

use super::index_mismatch::{IndexMismatch, PupilPhase};
use super::psf::{PsfModel, PsfTable, PHASE_STEP};

/// One axis of the node grid: nodes x0 + i·dx, i < n.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub x0: f64,
    pub dx: f64,
    pub n: usize,
}

impl Axis {
    /// Nodes over [lo, hi] at most `step` apart (one node where the range or the step
    /// vanishes, or the step is unbounded).
    fn over(lo: f64, hi: f64, step: f64) -> Self {
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
            || !step.is_finite()
            || step <= 0.0
        {
            return Axis {
                x0: 0.5 * (lo + hi),
                dx: 1.0,
                n: 1,
            };
        }
        let n = ((hi - lo) / step).ceil() as usize + 1;
        Axis {
            x0: lo,
            dx: (hi - lo) / (n - 1) as f64,
            n,
        }
    }

    fn at(&self, i: usize) -> f64 {
        self.x0 + i as f64 * self.dx
    }

    /// The node of x: i or i + 1 with the weights of linear interpolation (`u` uniform),
    /// clamped to the ends.
    #[inline]
    fn pick(&self, x: f64, u: f64) -> usize {
        if self.n == 1 {
            return 0;
        }
        let t = ((x - self.x0) / self.dx).clamp(0.0, (self.n - 1) as f64);
        let i = (t as usize).min(self.n - 1);
        if i + 1 < self.n && u < t - i as f64 {
            i + 1
        } else {
            i
        }
    }

    /// The two nodes around x and the weight of the second.
    fn weights(&self, x: f64) -> (usize, usize, f64) {
        if self.n == 1 {
            return (0, 0, 0.0);
        }
        let t = ((x - self.x0) / self.dx).clamp(0.0, (self.n - 1) as f64);
        let i = (t as usize).min(self.n - 2);
        (i, i + 1, t - i as f64)
    }
}

/// The size of a job's aberrated tables.
#[derive(Clone, Copy, Debug)]
pub struct DepthPlan {
    pub depth: Axis,
    pub k: Axis,
    /// Multiply-adds of the build, all tables together, and their largest plane count.
    pub work: f64,
    pub planes: usize,
    pub radii: usize,
    pub b_max: f64,
    /// Bytes the built tables hold, all together, and the largest one build holds
    /// meanwhile (see [`TablePlan`](crate::physics::psf::TablePlan)).
    pub bytes: u64,
    pub build_bytes: u64,
}

/// The aberrated PSF of a job: its tables on the (c, κ) grid.
#[derive(Clone, Debug)]
pub struct DepthPsf {
    pub model: PsfModel,
    pub mismatch: IndexMismatch,
    /// The coverslip's inner face, z = `surface_z`, on the block's face toward the
    /// objective; `toward` = ±1, the z-sign of the direction to the objective: the depth
    /// of z is d = toward · (surface_z − z) (eq. (99)).
    pub surface_z: f64,
    pub toward: f64,
    pub plan: DepthPlan,
    /// Node (l, m) at l·k.n + m.
    tables: Vec<PsfTable>,
    /// Largest fraction of a plane's energy past its last radius, over every table.
    pub truncated: f64,
}

impl DepthPsf {
    /// The plan for emitters at depths `depth_um` below the coverslip and wavenumbers
    /// `k_range` (µm⁻¹), defocus |b| ≤ `b_max`: node steps from the largest change of the
    /// aberration's phase across the pupil, Δc · spread(D) = Δκ · spread(C) = 0.25 rad
    /// (the defocus planes' rule, eq. (103)).
    pub fn plan(
        model: PsfModel,
        mismatch: IndexMismatch,
        depth_um: (f64, f64),
        k_range: (f64, f64),
        b_max: f64,
    ) -> DepthPlan {
        let (spread_d, spread_c) = mismatch.spreads();
        let depth = Axis::over(
            k_range.0 * depth_um.0.max(0.0),
            k_range.1 * depth_um.1.max(0.0),
            PHASE_STEP / spread_d,
        );
        let k = Axis::over(k_range.0, k_range.1, PHASE_STEP / spread_c);
        let sin_alpha = mismatch.sin_alpha();
        let (mut work, mut planes, mut radii) = (0.0, 0, 0);
        let (mut bytes, mut build_bytes) = (0u64, 0u64);
        for l in 0..depth.n {
            for m in 0..k.n {
                let phase = PupilPhase {
                    mismatch,
                    depth: depth.at(l),
                    k: k.at(m),
                };
                let (p, _) = PsfTable::plan_aberrated(model, sin_alpha, b_max, &phase);
                work += p.work;
                bytes += p.bytes;
                build_bytes = build_bytes.max(p.build_bytes);
                planes = planes.max(p.planes);
                radii = radii.max(p.radii);
            }
        }
        DepthPlan {
            depth,
            k,
            work,
            planes,
            radii,
            b_max,
            bytes,
            build_bytes,
        }
    }

    /// Builds the tables of `plan` (in parallel; the same on any pool).
    pub fn build(
        model: PsfModel,
        mismatch: IndexMismatch,
        plan: DepthPlan,
        surface_z: f64,
        toward: f64,
    ) -> Self {
        use rayon::prelude::*;
        let sin_alpha = mismatch.sin_alpha();
        let nodes: Vec<(usize, usize)> = (0..plan.depth.n)
            .flat_map(|l| (0..plan.k.n).map(move |m| (l, m)))
            .collect();
        let tables: Vec<PsfTable> = nodes
            .par_iter()
            .map(|&(l, m)| {
                let phase = PupilPhase {
                    mismatch,
                    depth: plan.depth.at(l),
                    k: plan.k.at(m),
                };
                PsfTable::build_aberrated(model, sin_alpha, plan.b_max, &phase)
            })
            .collect();
        let truncated = tables.iter().map(|t| t.truncated).fold(0.0, f64::max);
        DepthPsf {
            model,
            mismatch,
            surface_z,
            toward,
            plan,
            tables,
            truncated,
        }
    }

    /// The depth below the coverslip of the plane z, µm (eq. (99)).
    #[inline]
    pub fn depth_of(&self, z: f64) -> f64 {
        self.toward * (self.surface_z - z)
    }

    /// Bytes the tables hold.
    pub fn memory_bytes(&self) -> usize {
        self.tables.iter().map(PsfTable::memory_bytes).sum()
    }

    fn table(&self, l: usize, m: usize) -> &PsfTable {
        &self.tables[l * self.plan.k.n + m]
    }

    /// A radius a = kρ for an emitter at depth `d_um` seen at wavenumber `k` and signed
    /// defocus b = k(d − d_f): a node picked by linear interpolation in c = k d and in κ
    /// (`u_c`, `u_k`), then [`PsfTable::sample_radius`] in its table.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn sample_radius(
        &self,
        d_um: f64,
        k: f64,
        b: f64,
        u_c: f64,
        u_k: f64,
        u_plane: f64,
        u_r: f64,
    ) -> f64 {
        let l = self.plan.depth.pick(k * d_um, u_c);
        let m = self.plan.k.pick(k, u_k);
        self.table(l, m).sample_radius(b, u_plane, u_r)
    }

    /// H(a, b) at depth `d_um` and wavenumber `k`: the tables' densities interpolated
    /// linearly in c and κ, the density the renderer realises (eq. (103)).
    pub fn density(&self, a: f64, b: f64, d_um: f64, k: f64) -> f64 {
        let (l0, l1, fl) = self.plan.depth.weights(k * d_um);
        let (m0, m1, fm) = self.plan.k.weights(k);
        let at = |l, m| self.table(l, m).density(a, b);
        (1.0 - fl) * ((1.0 - fm) * at(l0, m0) + fm * at(l0, m1))
            + fl * ((1.0 - fm) * at(l1, m0) + fm * at(l1, m1))
    }
}

/// The nominal focal depth d_f at which an emitter at depth `d_um` is brightest on axis
/// (wavenumber `k`): the maximum of H(0, k(d − d_f)) over d_f by direct quadrature, on a
/// grid of 1/40 of the depth of field refined by golden section. `d_um / d_f` is the axial
/// focal-shift ratio (eq. (104)).
pub fn brightest_focus(model: PsfModel, mismatch: &IndexMismatch, d_um: f64, k: f64) -> f64 {
    let sin_alpha = mismatch.sin_alpha();
    let phase = PupilPhase {
        mismatch: *mismatch,
        depth: k * d_um,
        k,
    };
    let on_axis = |d_f: f64| {
        super::psf::density_direct_aberrated(model, sin_alpha, 0.0, k * (d_um - d_f), &phase)
    };
    // the search: from the matched focus past the marginal ray's, either way
    let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
    let dof = std::f64::consts::PI / (k * (1.0 - cos_alpha));
    let marginal = d_um / marginal_ratio(mismatch);
    let paraxial = d_um * mismatch.n_immersion / mismatch.n_specimen;
    let lo = marginal.min(paraxial).min(d_um) - 4.0 * dof;
    let hi = marginal.max(paraxial).max(d_um) + 4.0 * dof;
    let step = dof / 40.0;
    let n = ((hi - lo) / step).ceil() as usize;
    let mut best = (lo, f64::NEG_INFINITY);
    for i in 0..=n {
        let x = lo + i as f64 * step;
        let v = on_axis(x);
        if v > best.1 {
            best = (x, v);
        }
    }
    let (mut a, mut b) = (best.0 - step, best.0 + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if on_axis(x1) > on_axis(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    0.5 * (a + b)
}

/// The marginal ray's focal-shift ratio d / d_f = tan θ_i / tan θ_s (eq. (104)): where the
/// ray at the pupil's edge crosses the axis.
pub fn marginal_ratio(mismatch: &IndexMismatch) -> f64 {
    let s = mismatch.sin_alpha();
    let ni_s = mismatch.n_immersion * s;
    let tan_s = ni_s / (mismatch.n_specimen.powi(2) - ni_s * ni_s).sqrt();
    let tan_i = s / (1.0 - s * s).sqrt();
    tan_i / tan_s
}

/// The PSF an emitter at one depth shows (docs/physics.md §21, summary.json): where it is
/// brightest, and the widths there, at one wavenumber.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthProfile {
    /// The nominal focal depth at which it is brightest on axis, and d / d_f.
    pub focus_depth_um: f64,
    pub focal_shift_ratio: f64,
    /// FWHM across, in that focal plane, and along the nominal focus (the stage's travel).
    pub lateral_fwhm_um: f64,
    pub axial_fwhm_um: f64,
}

/// The [`DepthProfile`] a channel shows for an emitter at depth `d_um`, at its detected
/// spectrum's weighted mean wavelength λ (k = 2πn/λ, n the immersion's), with λ; `None`
/// for a spectrum that detects nothing or a depth ≤ 0 (summary.json and `lsfm psf`).
pub fn channel_profile_at_depth(
    model: PsfModel,
    mismatch: &IndexMismatch,
    n: f64,
    spectrum: &[(f64, f64)],
    d_um: f64,
) -> Option<(f64, DepthProfile)> {
    let total: f64 = spectrum.iter().map(|s| s.1).sum();
    if total <= 0.0 || d_um <= 0.0 {
        return None;
    }
    let lambda = spectrum.iter().map(|s| s.0 * s.1).sum::<f64>() / total;
    let k = 2.0 * std::f64::consts::PI * n / (lambda * 1e-3);
    Some((lambda, profile_at_depth(model, mismatch, d_um, k)))
}

/// [`DepthProfile`] of an emitter at depth `d_um` (> 0) at wavenumber `k`, by direct
/// quadrature and bisection.
pub fn profile_at_depth(
    model: PsfModel,
    mismatch: &IndexMismatch,
    d_um: f64,
    k: f64,
) -> DepthProfile {
    let sin_alpha = mismatch.sin_alpha();
    let phase = PupilPhase {
        mismatch: *mismatch,
        depth: k * d_um,
        k,
    };
    let h = |rho: f64, d_f: f64| {
        super::psf::density_direct_aberrated(model, sin_alpha, k * rho, k * (d_um - d_f), &phase)
    };
    let d_f = brightest_focus(model, mismatch, d_um, k);
    let peak = h(0.0, d_f);
    // the half-maximum crossing of f from x = 0 outward in steps of `step`
    let crossing = |f: &dyn Fn(f64) -> f64, step: f64| {
        let mut x = 0.0;
        while f(x + step) > 0.5 * peak && x < 1e3 * step.abs() {
            x += step;
        }
        let (mut lo, mut hi) = (x, x + step);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.5 * peak {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let lateral_step = 0.1 / (k * sin_alpha);
    let lateral = 2.0 * crossing(&|r| h(r, d_f), lateral_step);
    let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
    let axial_step = 0.1 / (k * (1.0 - cos_alpha));
    let up = crossing(&|x| h(0.0, d_f + x), axial_step);
    let down = crossing(&|x| h(0.0, d_f + x), -axial_step);
    DepthProfile {
        focus_depth_um: d_f,
        focal_shift_ratio: if d_f > 0.0 { d_um / d_f } else { f64::NAN },
        lateral_fwhm_um: lateral,
        axial_fwhm_um: (up - down).abs(),
    }
}
