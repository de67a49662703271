//! The detection objective's point spread function by diffraction (docs/physics.md §16):
//! the Debye integrals of the circular pupil, scalar (eq. (74)) or vectorial for an
//! isotropic emitter (Richards–Wolf, eq. (75)), normalised to the objective's collection
//! efficiency by Parseval's theorem (eq. (76)), and tabulated once per job in the
//! dimensionless coordinates a = kρ, b = k|Δz| (k = 2πn/λ), where one table serves every
//! wavelength (eq. (77)). The renderer draws an emitter's lateral offset from the table
//! (eq. (78)); `lsfm psf` and summary.json read its density.

use std::f64::consts::PI;

use super::index_mismatch::PupilPhase;

/// Which model of the detection PSF a job renders with (`objective.psf`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PsfModel {
    /// Geometric optics: the defocus disc of the finite aperture (the founding paper).
    Geometric,
    /// Scalar Debye diffraction of the circular pupil, non-paraxial (eq. (74)).
    Scalar,
    /// Vectorial (Richards–Wolf) diffraction for unpolarised, isotropic emission (eq. (75)).
    Vectorial,
}

impl PsfModel {
    pub fn name(self) -> &'static str {
        match self {
            PsfModel::Geometric => "geometric",
            PsfModel::Scalar => "scalar",
            PsfModel::Vectorial => "vectorial",
        }
    }
}

/// Radial step of the table in v = a sin α (the Airy pattern's first zero is at v = 3.83,
/// its FWHM 3.23): 13 points across the FWHM in focus.
const DV: f64 = 0.25;

/// Radius beyond the geometric defocus disc to which each plane is tabulated, in v: 40π,
/// 20 λ/NA, past which the in-focus pattern holds about 2/(π v) = 0.5 % of its energy
/// (folded back into the table by its normalisation, eq. (78); summary.json reports the
/// fraction for the job's planes).
const V_TAIL: f64 = 40.0 * PI;

/// Phase step between planes: Δb (1 − cos α) = 0.25 rad, the largest change of the
/// pupil's defocus phase from one plane to the next.
pub const PHASE_STEP: f64 = 0.25;

/// Work past which a table is refused (multiply-adds of its build): about 2 s on one core.
pub const MAX_TABLE_WORK: f64 = 4e9;

/// The pupil integrals of one model at one point, from the quadrature of [`Pupil`].
struct Pupil {
    /// Gauss–Legendre nodes on [0, α]: cos θ, sin θ.
    cos: Vec<f64>,
    sin: Vec<f64>,
    /// Per Bessel order m (one for the scalar model, three for the vectorial one), the
    /// weight times the pupil function A_m(θ) of eqs. (74)–(75).
    amp: Vec<Vec<f64>>,
    /// What each order's |U_m|² counts in the intensity: 1 (scalar); 1, 2, 1 (vectorial).
    order_weight: Vec<f64>,
    /// k² h / I: the normalisation of eq. (76).
    norm: f64,
}

impl Pupil {
    fn new(model: PsfModel, sin_alpha: f64, nodes: usize) -> Self {
        let alpha = sin_alpha.asin();
        let (x, w) = gauss_legendre(nodes);
        let theta: Vec<f64> = x.iter().map(|t| alpha * t).collect();
        let (cos, sin): (Vec<f64>, Vec<f64>) = theta.iter().map(|t| (t.cos(), t.sin())).unzip();
        let wt: Vec<f64> = w.iter().map(|w| alpha * w).collect();
        let apod = |i: usize| wt[i] * cos[i].sqrt() * sin[i];
        let n = theta.len();
        let (amp, order_weight, norm) = match model {
            PsfModel::Vectorial => (
                vec![
                    (0..n).map(|i| apod(i) * (1.0 + cos[i])).collect(),
                    (0..n).map(|i| apod(i) * sin[i]).collect(),
                    (0..n).map(|i| apod(i) * (1.0 - cos[i])).collect(),
                ],
                vec![1.0, 2.0, 1.0],
                1.0 / (16.0 * PI),
            ),
            _ => (
                vec![(0..n).map(apod).collect()],
                vec![1.0],
                1.0 / (4.0 * PI),
            ),
        };
        Self {
            cos,
            sin,
            amp,
            order_weight,
            norm,
        }
    }

    /// H(a, b) = k⁻² h(ρ, Δz): the normalised intensity at a = kρ, b = kΔz, by direct
    /// quadrature (eqs. (74)–(76)).
    fn density(&self, a: f64, b: f64) -> f64 {
        let mut total = 0.0;
        for (m, amp) in self.amp.iter().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for ((&w, &sin), &cos) in amp.iter().zip(&self.sin).zip(&self.cos) {
                let j = bessel(m, a * sin) * w;
                let (s, c) = (b * cos).sin_cos();
                re += j * c;
                im += j * s;
            }
            total += self.order_weight[m] * (re * re + im * im);
        }
        total * self.norm
    }

    /// H at (a, b) with the pupil phase `phase` added to the defocus (eq. (102)).
    fn density_with(&self, a: f64, b: f64, phase: &PupilPhase) -> f64 {
        let mut total = 0.0;
        for (m, amp) in self.amp.iter().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for ((&w, &sin), &cos) in amp.iter().zip(&self.sin).zip(&self.cos) {
                let j = bessel(m, a * sin) * w;
                let (s, c) = (b * cos + phase.at(sin).0).sin_cos();
                re += j * c;
                im += j * s;
            }
            total += self.order_weight[m] * (re * re + im * im);
        }
        total * self.norm
    }
}

/// J_m(x) for m = 0, 1, 2.
fn bessel(m: usize, x: f64) -> f64 {
    match m {
        0 => libm::j0(x),
        1 => libm::j1(x),
        _ => libm::jn(2, x),
    }
}

/// Gauss–Legendre nodes and weights of order n on [0, 1] (Newton's iteration on P_n from
/// the Chebyshev guesses).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let p = if n == 1 { z } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * p - pm) / (z * z - 1.0);
            let dz = p / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        // map [-1, 1] to [0, 1]
        x[i] = (1.0 - z) / 2.0;
        x[n - 1 - i] = (1.0 + z) / 2.0;
        w[i] = wi / 2.0;
        w[n - 1 - i] = wi / 2.0;
    }
    (x, w)
}

/// The table of one model and aperture: per plane b_j = j Δb (j = 0..), the normalised
/// intensity H on radii a_i = i Δa and its cumulative energy per bin (eq. (78)).
#[derive(Clone, Debug)]
pub struct PsfTable {
    pub model: PsfModel,
    pub sin_alpha: f64,
    /// Plane and radial steps, in b and a.
    pub db: f64,
    pub da: f64,
    /// b of plane 0: 0 for the index-matched table (symmetric in Δz, read at |b|), the
    /// most negative signed b for an aberrated one (docs/physics.md §21).
    pub b0: f64,
    signed: bool,
    /// Per plane: the start of its radii in `density` and `cdf`, and their count.
    start: Vec<usize>,
    len: Vec<usize>,
    density: Vec<f64>,
    /// Cumulative energy fraction at the bins' outer radii, normalised to 1 per plane.
    cdf: Vec<f64>,
    /// Largest fraction of a plane's energy η past its last radius (folded back).
    pub truncated: f64,
}

/// The size of a table: planes, radii of the largest plane, quadrature nodes, and the
/// multiply-adds its build takes.
#[derive(Clone, Copy, Debug)]
pub struct TablePlan {
    pub planes: usize,
    pub radii: usize,
    pub nodes: usize,
    pub work: f64,
    /// Bytes the built table holds ([`PsfTable::memory_bytes`]), and the Bessel factors
    /// its build holds meanwhile (radii × nodes × orders f64).
    pub bytes: u64,
    pub build_bytes: u64,
    /// Plane and radial steps, in b and a; tan α.
    pub db: f64,
    pub da: f64,
    pub tan_alpha: f64,
}

/// Radii of a plane tabulated out to `a_max` at step `da`, at most `radii`.
fn plane_radii(a_max: f64, da: f64, radii: usize) -> usize {
    ((a_max / da).ceil() as usize + 1).min(radii)
}

/// What [`PsfTable::memory_bytes`] will be for planes holding `sum_radii` radii in all:
/// a density and a cumulative energy per radius, a start and a length per plane.
fn table_bytes(sum_radii: usize, planes: usize) -> u64 {
    (sum_radii * 16 + planes * 16) as u64
}

impl PsfTable {
    /// The plan of a table reaching b_max = k_max |Δz|_max.
    pub fn plan(model: PsfModel, sin_alpha: f64, b_max: f64) -> TablePlan {
        let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
        let tan_alpha = sin_alpha / cos_alpha;
        let db = PHASE_STEP / (1.0 - cos_alpha);
        let planes = (b_max / db).ceil() as usize + 2;
        let a_max = (planes as f64 * db) * tan_alpha + V_TAIL / sin_alpha;
        let da = DV / sin_alpha;
        let radii = (a_max / da).ceil() as usize + 1;
        let phase = a_max * sin_alpha + planes as f64 * db * (1.0 - cos_alpha);
        let nodes = (0.75 * phase).ceil() as usize + 24;
        let orders = if model == PsfModel::Vectorial { 3 } else { 1 };
        // per plane, its radii (which grow with b) times the nodes, twice (re, im)
        let mean_radii = (V_TAIL / sin_alpha + 0.5 * planes as f64 * db * tan_alpha) / da;
        let work = planes as f64 * mean_radii * nodes as f64 * 2.0 * orders as f64
            + (radii * nodes * orders) as f64 * 20.0;
        let sum_radii: usize = (0..planes)
            .map(|j| plane_radii(j as f64 * db * tan_alpha + V_TAIL / sin_alpha, da, radii))
            .sum();
        TablePlan {
            planes,
            radii,
            nodes,
            work,
            bytes: table_bytes(sum_radii, planes),
            build_bytes: (radii * nodes * orders * 8) as u64,
            db,
            da,
            tan_alpha,
        }
    }

    /// Builds the table of `model` (not geometric) for sin α = NA/n out to b_max: the
    /// Bessel factors once per radius and node, then each plane as a product with its
    /// defocus phases (planes in parallel: the table is the same on any pool).
    pub fn build(model: PsfModel, sin_alpha: f64, b_max: f64) -> Self {
        let plan = Self::plan(model, sin_alpha, b_max);
        let (db, da, tan_alpha) = (plan.db, plan.da, plan.tan_alpha);
        let planes: Vec<(f64, usize)> = (0..plan.planes)
            .map(|j| {
                let b = j as f64 * db;
                let a_max = b * tan_alpha + V_TAIL / sin_alpha;
                (b, plane_radii(a_max, da, plan.radii))
            })
            .collect();
        Self::build_planes(model, sin_alpha, &plan, &planes, None)
    }

    /// The plan of an aberrated table (docs/physics.md §21): signed planes b_j = b0 + j Δb
    /// over ±b_max with the pupil phase `phase` added to the defocus, each plane tabulated
    /// out to the largest lateral reach of its rays, max_s |∂(b cos θ + Ψ)/∂s|, plus the
    /// tail of [`V_TAIL`]; the quadrature resolves the total phase across the pupil.
    pub fn plan_aberrated(
        model: PsfModel,
        sin_alpha: f64,
        b_max: f64,
        phase: &PupilPhase,
    ) -> (TablePlan, Vec<(f64, usize)>) {
        let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
        let tan_alpha = sin_alpha / cos_alpha;
        let db = PHASE_STEP / (1.0 - cos_alpha);
        let half = (b_max / db).ceil() as usize + 1;
        let b0 = -(half as f64) * db;
        let da = DV / sin_alpha;
        // the phase and its slope on a grid of sines
        let grid: Vec<(f64, f64, f64)> = (0..=128)
            .map(|i| {
                let s = sin_alpha * i as f64 / 128.0;
                let (p, dp) = phase.at(s);
                (s, p, dp)
            })
            .collect();
        let (lo, hi) = grid
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), g| {
                (l.min(g.1), h.max(g.1))
            });
        let planes: Vec<(f64, usize)> = (0..=2 * half)
            .map(|j| {
                let b = b0 + j as f64 * db;
                let reach = grid
                    .iter()
                    .map(|&(s, _, dp)| (dp - b * s / (1.0 - s * s).sqrt()).abs())
                    .fold(0.0, f64::max);
                let a_max = reach + V_TAIL / sin_alpha;
                (b, (a_max / da).ceil() as usize + 1)
            })
            .collect();
        let radii = planes.iter().map(|p| p.1).max().unwrap_or(1);
        let a_max = radii as f64 * da;
        let phase_span = a_max * sin_alpha + (half as f64 * db) * (1.0 - cos_alpha) + (hi - lo);
        let nodes = (0.75 * phase_span).ceil() as usize + 24;
        let orders = if model == PsfModel::Vectorial { 3 } else { 1 };
        let sum_radii: usize = planes.iter().map(|p| p.1).sum();
        let work = sum_radii as f64 * nodes as f64 * 2.0 * orders as f64
            + (radii * nodes * orders) as f64 * 20.0;
        let plan = TablePlan {
            planes: planes.len(),
            radii,
            nodes,
            work,
            bytes: table_bytes(sum_radii, planes.len()),
            build_bytes: (radii * nodes * orders * 8) as u64,
            db,
            da,
            tan_alpha,
        };
        (plan, planes)
    }

    /// Builds the aberrated table of [`PsfTable::plan_aberrated`].
    pub fn build_aberrated(
        model: PsfModel,
        sin_alpha: f64,
        b_max: f64,
        phase: &PupilPhase,
    ) -> Self {
        let (plan, planes) = Self::plan_aberrated(model, sin_alpha, b_max, phase);
        Self::build_planes(model, sin_alpha, &plan, &planes, Some(phase))
    }

    /// The table on `planes` (b and its count of radii), with the pupil phase `phase` (in
    /// the sines of the quadrature's nodes) added to the defocus where given.
    fn build_planes(
        model: PsfModel,
        sin_alpha: f64,
        plan: &TablePlan,
        layout: &[(f64, usize)],
        phase: Option<&PupilPhase>,
    ) -> Self {
        use rayon::prelude::*;
        let b0 = match phase {
            Some(_) => layout.first().map_or(0.0, |p| p.0),
            None => 0.0,
        };
        let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
        let (db, da) = (plan.db, plan.da);
        let pupil = Pupil::new(model, sin_alpha, plan.nodes);
        let nodes = plan.nodes;
        let extra: Option<Vec<f64>> = phase.map(|p| pupil.sin.iter().map(|&s| p.at(s).0).collect());
        // the Bessel factors J_m(a_i sin θ_n) times the pupil's weights, per order
        let matrix: Vec<Vec<f64>> = pupil
            .amp
            .iter()
            .enumerate()
            .map(|(m, amp)| {
                let sin = &pupil.sin;
                (0..plan.radii)
                    .into_par_iter()
                    .flat_map_iter(|i| {
                        let a = i as f64 * da;
                        (0..nodes).map(move |n| bessel(m, a * sin[n]) * amp[n])
                    })
                    .collect()
            })
            .collect();
        let planes: Vec<(Vec<f64>, Vec<f64>, f64)> = layout
            .par_iter()
            .map(|&(b, radii)| {
                let (s, c): (Vec<f64>, Vec<f64>) = match &extra {
                    None => pupil.cos.iter().map(|&c| (b * c).sin_cos()).unzip(),
                    Some(e) => pupil
                        .cos
                        .iter()
                        .zip(e)
                        .map(|(&c, &e)| (b * c + e).sin_cos())
                        .unzip(),
                };
                let mut h = vec![0.0; radii];
                for (m, mat) in matrix.iter().enumerate() {
                    for (i, hi) in h.iter_mut().enumerate() {
                        let row = &mat[i * nodes..(i + 1) * nodes];
                        let (mut re, mut im) = (0.0, 0.0);
                        for n in 0..nodes {
                            re += row[n] * c[n];
                            im += row[n] * s[n];
                        }
                        *hi += pupil.order_weight[m] * (re * re + im * im);
                    }
                }
                h.iter_mut().for_each(|v| *v *= pupil.norm);
                // energy per bin: the trapezoid of 2π a H over [a_i, a_i+1]
                let mut cdf = Vec::with_capacity(radii);
                let mut e = 0.0;
                cdf.push(0.0);
                for i in 0..radii - 1 {
                    let (a0, a1) = (i as f64 * da, (i + 1) as f64 * da);
                    e += PI * (a0 * h[i] + a1 * h[i + 1]) * da;
                    cdf.push(e);
                }
                let eta = (1.0 - cos_alpha) / 2.0;
                let truncated = (1.0 - e / eta).max(0.0);
                if e > 0.0 {
                    cdf.iter_mut().for_each(|v| *v /= e);
                }
                (h, cdf, truncated)
            })
            .collect();
        let mut table = PsfTable {
            model,
            sin_alpha,
            db,
            da,
            b0,
            signed: phase.is_some(),
            start: Vec::with_capacity(planes.len()),
            len: Vec::with_capacity(planes.len()),
            density: Vec::new(),
            cdf: Vec::new(),
            truncated: 0.0,
        };
        for (h, cdf, truncated) in planes {
            table.start.push(table.density.len());
            table.len.push(h.len());
            table.density.extend_from_slice(&h);
            table.cdf.extend_from_slice(&cdf);
            table.truncated = table.truncated.max(truncated);
        }
        table
    }

    /// The largest b the table reaches.
    pub fn b_max(&self) -> f64 {
        self.b0 + (self.start.len() - 1) as f64 * self.db
    }

    /// Bytes the table holds.
    pub fn memory_bytes(&self) -> usize {
        (self.density.len() + self.cdf.len()) * 8 + self.start.len() * 16
    }

    /// A radius a drawn from the normalised intensity at b = k|Δz| (eq. (78); the signed
    /// b = k(d − d_f) of eq. (102) for an aberrated table): plane j or j + 1 with the
    /// weights of linear interpolation in b (`u_plane`), then the bin of the plane's
    /// cumulative energy that `u_r` falls in, and within it a radius uniform in area.
    #[inline]
    pub fn sample_radius(&self, b: f64, u_plane: f64, u_r: f64) -> f64 {
        // b − 0 is b, bit for bit: the index-matched table reads as it always did
        let t = (b - self.b0) / self.db;
        let last = self.start.len() - 1;
        let j0 = (t as usize).min(last);
        let j = if j0 < last && u_plane < t - j0 as f64 {
            j0 + 1
        } else {
            j0
        };
        let cdf = &self.cdf[self.start[j]..self.start[j] + self.len[j]];
        // the first bin edge above u_r
        let i = cdf.partition_point(|&c| c <= u_r).clamp(1, cdf.len() - 1);
        let (c0, c1) = (cdf[i - 1], cdf[i]);
        let f = if c1 > c0 { (u_r - c0) / (c1 - c0) } else { 0.5 };
        let (a0, a1) = ((i - 1) as f64 * self.da, i as f64 * self.da);
        (a0 * a0 + f * (a1 * a1 - a0 * a0)).sqrt()
    }

    /// The share of the collection efficiency (1 − cos α)/2 within radius `a` at `b`:
    /// ∫₀ᵃ 2π a' H(a', b) da' / η by the midpoint rule on 2000 steps.
    pub fn encircled_energy(&self, a: f64, b: f64) -> f64 {
        let eta = (1.0 - (1.0 - self.sin_alpha * self.sin_alpha).sqrt()) / 2.0;
        let n = 2000;
        let da = a / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * da;
                2.0 * PI * r * self.density(r, b) * da
            })
            .sum::<f64>()
            / eta
    }

    /// H(a, b), the normalised intensity (k⁻² h), interpolated bilinearly in the table; 0
    /// past a plane's last radius (b signed for an aberrated table, else read at |b|).
    pub fn density(&self, a: f64, b: f64) -> f64 {
        let x = if self.signed { b - self.b0 } else { b.abs() };
        let t = (x / self.db).clamp(0.0, (self.start.len() - 1) as f64);
        let j0 = (t as usize).min(self.start.len() - 1);
        let j1 = (j0 + 1).min(self.start.len() - 1);
        let f = t - j0 as f64;
        let at = |j: usize| {
            let h = &self.density[self.start[j]..self.start[j] + self.len[j]];
            let x = a / self.da;
            let i = x as usize;
            if i + 1 >= h.len() {
                return 0.0;
            }
            let g = x - i as f64;
            h[i] * (1.0 - g) + h[i + 1] * g
        };
        at(j0) * (1.0 - f) + at(j1) * f
    }
}

/// H(a, b) of `model` by direct quadrature with enough nodes for the point: the reference
/// the tables are built to match, and the in-focus and on-axis profiles of summary.json.
pub fn density_direct(model: PsfModel, sin_alpha: f64, a: f64, b: f64) -> f64 {
    let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
    let phase = a * sin_alpha + b.abs() * (1.0 - cos_alpha);
    let nodes = (0.75 * phase).ceil() as usize + 48;
    Pupil::new(model, sin_alpha, nodes).density(a, b)
}

/// k = 2πn/λ, per µm, at every wavelength bin's centre: the scale of the table's a = kρ
/// and b = k|Δz| (eq. (77)) in a medium of index n.
pub fn wavenumbers(n: f64) -> Vec<f64> {
    (0..crate::physics::spectrum::N_BINS)
        .map(|b| {
            2.0 * std::f64::consts::PI * n / (crate::physics::spectrum::bin_wavelength(b) * 1e-3)
        })
        .collect()
}

/// H(a, b) of `model` with the aberration `phase` (docs/physics.md §21, b signed) by direct
/// quadrature resolving the defocus, the Bessel factor and the aberration's phase.
pub fn density_direct_aberrated(
    model: PsfModel,
    sin_alpha: f64,
    a: f64,
    b: f64,
    phase: &PupilPhase,
) -> f64 {
    let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
    let (lo, hi) = (0..=64).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), i| {
        let p = phase.at(sin_alpha * i as f64 / 64.0).0;
        (l.min(p), h.max(p))
    });
    let span = a * sin_alpha + b.abs() * (1.0 - cos_alpha) + (hi - lo);
    let nodes = (0.75 * span).ceil() as usize + 48;
    Pupil::new(model, sin_alpha, nodes).density_with(a, b, phase)
}

/// Lateral (in focus) and axial (on axis) FWHM, µm, of the PSF averaged over the detected
/// spectrum: h_eff(ρ, Δz) = Σ_λ w(λ) k² H(kρ, kΔz) with k = 2πn/λ, the weights w summing
/// to 1 (eq. (79)).
pub fn effective_fwhm(
    model: PsfModel,
    sin_alpha: f64,
    n: f64,
    spectrum: &[(f64, f64)],
) -> (f64, f64) {
    let total: f64 = spectrum.iter().map(|s| s.1).sum();
    if total <= 0.0 || model == PsfModel::Geometric {
        return (0.0, 0.0);
    }
    // the profiles in a and b, tabulated once and interpolated per wavelength
    let (a_max, b_max) = (
        12.0 / sin_alpha,
        40.0 / (1.0 - (1.0 - sin_alpha * sin_alpha).sqrt()),
    );
    let steps = 600;
    let pupil_a = Pupil::new(model, sin_alpha, (0.75 * 12.0) as usize + 48);
    let radial: Vec<f64> = (0..=steps)
        .map(|i| pupil_a.density(a_max * i as f64 / steps as f64, 0.0))
        .collect();
    let nodes_b = (0.75 * 40.0) as usize + 48;
    let pupil_b = Pupil::new(model, sin_alpha, nodes_b);
    let axial: Vec<f64> = (0..=steps)
        .map(|i| pupil_b.density(0.0, b_max * i as f64 / steps as f64))
        .collect();
    let interp = |tab: &[f64], top: f64, x: f64| {
        let t = x / top * steps as f64;
        let i = t as usize;
        if i >= steps {
            return 0.0;
        }
        let f = t - i as f64;
        tab[i] * (1.0 - f) + tab[i + 1] * f
    };
    let k = |lambda_nm: f64| 2.0 * PI * n / (lambda_nm * 1e-3);
    let eff = |tab: &[f64], top: f64, x_um: f64| {
        spectrum
            .iter()
            .map(|&(l, w)| {
                let k = k(l);
                w / total * k * k * interp(tab, top, k * x_um)
            })
            .sum::<f64>()
    };
    let k_min = spectrum
        .iter()
        .filter(|s| s.1 > 0.0)
        .map(|s| k(s.0))
        .fold(f64::INFINITY, f64::min);
    let half_width = |tab: &[f64], top: f64| {
        let peak = eff(tab, top, 0.0);
        let (mut lo, mut hi) = (0.0, top / k_min);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if eff(tab, top, mid) > 0.5 * peak {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    (
        2.0 * half_width(&radial, a_max),
        2.0 * half_width(&axial, b_max),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let (x, w) = gauss_legendre(7);
        for p in 0..14 {
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p)).sum();
            assert!((q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14, "x^{p}: {q}");
        }
    }

    /// Eq. (76): every plane of the table holds the collection efficiency (1 − cos α)/2 up
    /// to its truncated tail, which is below 1 %.
    #[test]
    fn planes_hold_the_collection_efficiency() {
        for model in [PsfModel::Scalar, PsfModel::Vectorial] {
            let t = PsfTable::build(model, 0.6, 30.0);
            assert!(t.truncated < 0.01, "{model:?}: truncated {}", t.truncated);
        }
    }

    /// The table matches the direct quadrature at points between its nodes.
    #[test]
    fn table_matches_direct_quadrature() {
        let s = 0.8;
        let t = PsfTable::build(PsfModel::Vectorial, s, 20.0);
        let peak = density_direct(PsfModel::Vectorial, s, 0.0, 0.0);
        for (a, b) in [
            (0.0, 0.0),
            (1.3, 0.0),
            (2.9, 3.1),
            (6.0, 11.0),
            (15.0, 19.0),
        ] {
            let direct = density_direct(PsfModel::Vectorial, s, a, b);
            let table = t.density(a, b);
            assert!(
                (table - direct).abs() < 3e-3 * peak,
                "({a}, {b}): {table} vs {direct}"
            );
        }
    }
}
