//! The camera-side estimator (docs/physics.md §7 and §10). Each camera sample picks q uniform in
//! its pixel (on the focal plane), ω cosine-distributed in the objective's cone, and one
//! emission wavelength bin λ* from a fixed pdf p(λ); it returns
//!
//!   Φ̂(λ*) = a² π sin²θ_max · ∫ j(q + sω, λ*) T_cam(q + sω, λ*) ds,
//!   j = E(p) Σ_d σ_d(λ_ex) N_d(p) φ_d em_d(λ*) / (4π)            (docs/physics.md, eq. (17))
//!
//! and the pixel gets Φ̂ F Q / p(λ*), the film spectra Φ̂ / p(λ*) and Φ̂ F / p(λ*) in bin λ*:
//! unbiased for e_P = ∫ Φ F Q dλ and for Φ(λ) itself.
//!
//! The integral along the ray is exact for piecewise-constant voxels: the ray is walked
//! voxel by voxel (3-D DDA, no step size) through the sheet's support, and on each segment
//! the product of the sheet profile, its attenuation exp(−τ) (linear in s inside a voxel) and
//! the transmittance toward the objective (also exponential in s) is integrated in closed
//! form (an exponential for the uniform slab, an erf for the Gaussian). Past the sheet, the
//! transmittance to the specimen's exit is the medium's exp(−μ L) times the dyes' part,
//! estimated without bias by ratio tracking against a majorant (Novák et al. 2014) when the
//! majorant's optical depth is below 1, and walked exactly otherwise.

use super::excitation::{
    exp_small, exp_thin, phi1, phi1_thin, Excitation, Field, SheetCell, SheetField, SheetSlab,
    SERIES_MAX,
};
use crate::physics::objective::cone_direction;
use crate::physics::sheet::{erf_diff, Propagation, SheetProfile};
use crate::physics::spectrum::N_BINS;
use crate::physics::units::MOLECULES_PER_UM3_PER_UM;
use crate::rng::{AliasTable, SampleStream};
use crate::scene::{Channel, Scene};
use crate::specimen::grid::BRICK;
use crate::specimen::Grid;

/// Optical depth of the majorant below which the dyes' transmittance past the sheet is
/// estimated by ratio tracking (expected look-ups = this depth) instead of walked exactly.
const RATIO_TRACKING_MAX_DEPTH: f64 = 1.0;

/// Share of the wavelength pdf that follows the filtered, QE-weighted emission (low noise in
/// the image); the rest follows the plain emission, so the unfiltered film spectrum is
/// sampled wherever a dye emits.
const FILTERED_SHARE: f64 = 0.75;

/// What one camera sample contributes.
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleValue {
    /// Φ̂ F Q / p: expected photoelectrons (estimate).
    pub pixel: f64,
    /// Wavelength bin, and Φ̂ / p and Φ̂ F / p for the film spectra.
    pub bin: usize,
    pub unfiltered: f64,
    pub filtered: f64,
}

/// A drawn camera sample: its point q on the focal plane, direction ω and the ray's ranges,
/// wavelength bin, and its random stream where the draw left it.
#[derive(Clone, Copy, Debug)]
pub struct CameraRay {
    q: [f64; 3],
    w: [f64; 3],
    /// 1/ω per axis.
    inv: [f64; 3],
    /// The ray's range in the sheet's support (empty where it misses: s.0 ≥ s.1), and where
    /// it leaves the block.
    span: (f64, f64),
    s_exit: f64,
    b: usize,
    rng: SampleStream,
}

/// Everything fixed for one section and channel, precomputed per wavelength bin.
pub struct ChannelPass<'a> {
    pub scene: &'a Scene,
    pub exc: &'a Excitation,
    n_dyes: usize,
    /// Per bin b and dye d, at [b (n_dyes + 1) + d + 1]: [σ_d(λ_ex) φ_d em_d(λ_b), σ_d(λ_b)]
    /// · 602.214, the emission per µM per unit irradiance (per nm) and the extinction per
    /// µM at the emission bin; index 0 of each bin is zero, for voxels without dye (one
    /// look-up and one bounds check per voxel for both).
    coef: Vec<[f64; 2]>,
    mu_m: Vec<f64>,
    majorant: Vec<f64>,
    /// Per bin: whether every exponent of the walk through the sheet stays below
    /// [`SERIES_MAX`] (bounded from the largest μ of the field and of the dyes at the bin),
    /// so its exponentials are their second-order series with no test and no libm call
    /// (within 2 × 10⁻¹³ of the tested path, which takes its third-order series there).
    thin: Vec<bool>,
    w_pixel: Vec<f64>,
    w_unf: Vec<f64>,
    w_filt: Vec<f64>,
    alias: Option<AliasTable>,
    /// a² π sin²θ_max / (4π).
    scale: f64,
    z_f: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    /// Film corner (x, y) of pixel (0, 0) and the object-space pixel size.
    corner: [f64; 2],
    pixel_um: f64,
    sin_theta_max: f64,
    /// z-sign of rays travelling to the objective.
    side: f64,
    /// The sheet's extent in y.
    y_band: [f64; 2],
}

impl<'a> ChannelPass<'a> {
    pub fn new(scene: &'a Scene, channel: &Channel, exc: &'a Excitation, z_f: f64) -> Self {
        let nd = scene.dyes.len();
        let f = channel.transmission.values();
        let q = scene.qe.values();
        // per bin, index 0 is "no dye" (zero), index d + 1 dye d
        let mut coef = vec![[0.0; 2]; N_BINS * (nd + 1)];
        let mut majorant = vec![0.0; N_BINS];
        let mu_m = scene.medium.mu_ext().values().to_vec();
        let total: f64 = exc.emitted_total();
        let mut pdf = vec![0.0; N_BINS];
        for (d, dye) in scene.dyes.iter().enumerate() {
            let sig = dye.sigma_spectrum();
            let em = dye.emission.values();
            for b in 0..N_BINS {
                coef[b * (nd + 1) + d + 1] = [
                    exc.sigma_ex[d] * dye.phi * em[b] * MOLECULES_PER_UM3_PER_UM,
                    sig.bin(b) * MOLECULES_PER_UM3_PER_UM,
                ];
                majorant[b] = f64::max(majorant[b], sig.bin(b) * scene.max_density[d]);
            }
            let w = if total > 0.0 {
                exc.emitted_per_dye[d] / total
            } else {
                0.0
            };
            let eta: f64 = (0..N_BINS).map(|b| em[b] * f[b] * q[b]).sum();
            let share = if eta > 0.0 { FILTERED_SHARE } else { 0.0 };
            for b in 0..N_BINS {
                let filtered = if eta > 0.0 {
                    em[b] * f[b] * q[b] / eta
                } else {
                    0.0
                };
                pdf[b] += w * (share * filtered + (1.0 - share) * em[b]);
            }
        }
        let alias = AliasTable::new(&pdf);
        let pmf = alias
            .as_ref()
            .map(|a| a.pmf.clone())
            .unwrap_or_else(|| vec![0.0; N_BINS]);
        let inv = |b: usize| if pmf[b] > 0.0 { 1.0 / pmf[b] } else { 0.0 };
        // the walk's exponents: μ_ex d0 with d0 ≤ v; (μ_cam − μ_ex κ) l and μ_cam l with
        // |κ| ≤ sin θ_max and l ≤ v√3, the longest chord of a voxel (10 % margin for the
        // rounding of the products the bounds stand for)
        let (v, sin_max) = (scene.grid.voxel_um, scene.objective.sin2_theta_max().sqrt());
        let limit = 0.9 * SERIES_MAX;
        let thin: Vec<bool> = (0..N_BINS)
            .map(|b| {
                let mu_cam = majorant[b] + mu_m[b];
                exc.max_mu_ex * v < limit
                    && (mu_cam + exc.max_mu_ex * sin_max) * v * 3f64.sqrt() < limit
            })
            .collect();
        let o = &scene.objective;
        Self {
            scene,
            exc,
            n_dyes: nd,
            coef,
            mu_m,
            thin,
            majorant,
            w_pixel: (0..N_BINS).map(|b| f[b] * q[b] * inv(b)).collect(),
            w_unf: (0..N_BINS).map(inv).collect(),
            w_filt: (0..N_BINS).map(|b| f[b] * inv(b)).collect(),
            alias,
            scale: o.estimator_scale() / (4.0 * std::f64::consts::PI),
            z_f,
            lo: scene.grid.origin_um,
            hi: scene.grid.max_um(),
            corner: o.corner_um(),
            pixel_um: o.pixel_um(),
            sin_theta_max: o.sin2_theta_max().sqrt(),
            side: o.side.sign(),
            y_band: [
                exc.sheet.center_y_um - exc.sheet.height_um / 2.0,
                exc.sheet.center_y_um + exc.sheet.height_um / 2.0,
            ],
        }
    }

    /// Whether anything emits in this pass (else every sample is zero).
    pub fn emits(&self) -> bool {
        self.alias.is_some()
    }

    /// One camera sample of pixel (col, row).
    #[inline]
    pub fn sample(
        &self,
        col: u32,
        row: u32,
        rng: &mut SampleStream,
        visited: &mut u64,
    ) -> SampleValue {
        match self.draw(col, row, *rng) {
            Some(ray) => self.evaluate(ray, visited),
            None => SampleValue::default(),
        }
    }

    /// Draws a camera sample's ray of pixel (col, row) from its stream: q uniform in the
    /// pixel, ω cosine-distributed in the cone, the wavelength bin from p(λ). `None` when
    /// nothing emits. Apart from [`Self::evaluate`] so that a tile can draw the next
    /// sample's ray before it walks this one's: the draw is a chain of latencies (hashes,
    /// the disc's rejection, a square root) that then overlaps the walk.
    #[inline(always)]
    pub fn draw(&self, col: u32, row: u32, mut rng: SampleStream) -> Option<CameraRay> {
        let alias = self.alias.as_ref()?;
        let (u1, u2) = rng.uniform_pair();
        let q = [
            self.corner[0] + (col as f64 + u1) * self.pixel_um,
            self.corner[1] - (row as f64 + u2) * self.pixel_um,
            self.z_f,
        ];
        let w = cone_direction(self.sin_theta_max, self.side, || rng.uniform_pair());
        let b = alias.sample(rng.uniform());
        let inv = [1.0 / w[0], 1.0 / w[1], 1.0 / w[2]];
        // emission range: the sheet's support in z, the sheet's height in y, the block
        let exc = self.exc;
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        let z_band = (exc.z_s - exc.half_support, exc.z_s + exc.half_support);
        let (span, s_exit) = match self.clip_block(q, inv, all) {
            Some(block) => {
                let s = clip_slab(q[2], inv[2], z_band.0, z_band.1, block);
                let s = clip_slab(q[1], inv[1], self.y_band[0], self.y_band[1], s);
                (self.local_support(q, w, inv, s), block.1)
            }
            None => ((0.0, 0.0), 0.0),
        };
        Some(CameraRay {
            q,
            w,
            inv,
            span,
            s_exit,
            b,
            rng,
        })
    }

    /// The value of a drawn camera sample (its stream goes on in the walk past the sheet).
    #[inline(always)]
    pub fn evaluate(&self, ray: CameraRay, visited: &mut u64) -> SampleValue {
        let b = ray.b;
        let mut rng = ray.rng;
        let s = self.trace(&ray, &mut rng, visited);
        if s == 0.0 {
            return SampleValue {
                bin: b,
                ..Default::default()
            };
        }
        let phi = self.scale * s;
        SampleValue {
            pixel: phi * self.w_pixel[b],
            bin: b,
            unfiltered: phi * self.w_unf[b],
            filtered: phi * self.w_filt[b],
        }
    }

    /// The ray's range `s` in the sheet's support over the whole block, narrowed to the
    /// support ±3 w(x) over the x the ray spans in it (w grows away from the waist, so its
    /// largest value there is at an end): a Gaussian sheet's support is widest far from the
    /// waist, and a ray near the waist need not walk the width it has there. Past the
    /// narrowed range the transmittance to the objective is taken from the grid as before
    /// (docs/physics.md §11: the renderer integrates the sheet over ±3 w(x)).
    #[inline(always)]
    fn local_support(&self, q: [f64; 3], w: [f64; 3], inv: [f64; 3], s: (f64, f64)) -> (f64, f64) {
        let gaussian = matches!(self.exc.sheet.profile, SheetProfile::Gaussian { .. });
        if !gaussian || s.0 >= s.1 {
            return s;
        }
        let h = self
            .exc
            .sheet
            .max_half_support(q[0] + s.0 * w[0], q[0] + s.1 * w[0]);
        let z_s = self.exc.z_s;
        clip_slab(q[2], inv[2], z_s - h, z_s + h, s)
    }

    /// Parameter range [s0, s1] of the ray inside the block, if any (`inv` = 1/d).
    #[inline]
    fn clip_block(&self, o: [f64; 3], inv: [f64; 3], mut s: (f64, f64)) -> Option<(f64, f64)> {
        for k in 0..3 {
            s = clip_slab(o[k], inv[k], self.lo[k], self.hi[k], s);
        }
        (s.0 < s.1).then_some(s)
    }

    /// ∫ Σ_d σ_d(λ_ex) N_d φ_d em_d(λ_b) E T_cam ds along the ray o + s d (d toward the
    /// objective), photons/µm² per nm per unit solid angle × 4π. Counts the voxels it looks at
    /// in `visited`.
    #[inline(always)]
    fn trace(&self, cam: &CameraRay, rng: &mut SampleStream, visited: &mut u64) -> f64 {
        let exc = self.exc;
        let (o, d, inv, b) = (cam.q, cam.w, cam.inv, cam.b);
        let (s0, s1) = cam.span;
        if s0 >= s1 {
            return 0.0;
        }

        let stride = self.n_dyes + 1;
        let coef = &self.coef[b * stride..(b + 1) * stride];
        let mu_m = self.mu_m[b];
        let ray = SheetRay {
            o,
            d,
            inv,
            span: (s0, s1),
            coef,
            mu_m,
        };
        // the uniform slab's irradiance E₀ is constant in it, so its walks integrate 1 and
        // the sum takes E₀ once at the end; the Gaussian's integral carries its own
        let e0 = exc.uniform_irradiance();
        // the sheet's integral over one piece (s_a, l, slope), per profile and bin
        let thin = |_: f64, l: f64, slope: f64| l * phi1_thin(slope * l);
        let thick = |_: f64, l: f64, slope: f64| l * phi1(slope * l);
        let gaussian = |sa: f64, l: f64, slope: f64| gaussian_segment(exc, o, d, sa, l, slope);
        let (sum, w) = match (&exc.field, e0) {
            (Field::Slab(slab), Some(_)) if self.thin[b] => {
                self.walk_layers::<true, true>(&ray, slab, visited, thin)
            }
            (Field::Slab(slab), Some(_)) => {
                self.walk_layers::<true, false>(&ray, slab, visited, thick)
            }
            (Field::Slab(slab), None) => {
                self.walk_layers::<false, false>(&ray, slab, visited, gaussian)
            }
            (Field::Bricks(f), Some(_)) if self.thin[b] => {
                self.walk_sheet::<true, true>(&ray, f, visited, thin)
            }
            (Field::Bricks(f), Some(_)) => self.walk_sheet::<true, false>(&ray, f, visited, thick),
            (Field::Bricks(f), None) => self.walk_sheet::<false, false>(&ray, f, visited, gaussian),
        };
        if sum == 0.0 {
            return 0.0;
        }
        let mut sum = sum * e0.unwrap_or(1.0) / w;
        // past the sheet: to the block's exit
        let s_exit = cam.s_exit;
        let len = s_exit - s1;
        if len <= 0.0 {
            return sum;
        }
        if mu_m > 0.0 {
            sum *= (-mu_m * len).exp();
        }
        let maj = self.majorant[b];
        let g = &self.scene.grid;
        if maj <= 0.0 {
            return sum;
        }
        if maj * len <= RATIO_TRACKING_MAX_DEPTH {
            // Ratio tracking: tentative collisions at rate `maj`, each weighting by the
            // null fraction 1 − μ/maj. The first distance −ln(1−u)/maj passes the exit
            // exactly when 1 − u < e^{−maj·len}, which needs no logarithm (the usual case).
            let mut t = s1;
            let mut u = 1.0 - rng.uniform();
            // u < e^{−x}, decided by 1 − x ≤ e^{−x} ≤ 1 − x + x²/2 and libm only in between
            let x = maj * len;
            if u < 1.0 - x || (u < 1.0 - x + 0.5 * x * x && u < (-x).exp()) {
                return sum;
            }
            loop {
                t -= u.ln() / maj;
                if t >= s_exit {
                    break;
                }
                let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
                *visited += 1;
                if let Some([ix, iy, iz]) = g.voxel_of(p) {
                    let (tag, c) = g.raw(ix, iy, iz);
                    let dye = (tag >> 24) as usize;
                    if dye > 0 {
                        sum *= 1.0 - (coef[dye][1] * c as f64 / maj).min(1.0);
                    }
                }
                u = 1.0 - rng.uniform();
            }
        } else {
            let mut tau = 0.0;
            for seg in VoxelWalk::new(g, o, d, inv, s1, s_exit) {
                *visited += 1;
                let dye = (seg.tag >> 24) as usize;
                if dye > 0 {
                    tau += coef[dye][1] * seg.concentration as f64 * (seg.s_leave - seg.s_enter);
                }
            }
            sum *= (-tau).exp();
        }
        sum
    }
}

impl ChannelPass<'_> {
    /// What every piece of the walk through the sheet needs besides its cell: see
    /// [`SheetPieces::add`].
    #[inline(always)]
    fn pieces<'t>(&self, ray: &SheetRay<'t>) -> SheetPieces<'t> {
        let g = &self.scene.grid;
        let v = g.voxel_um;
        // distance from the voxel's entry face for the sheet: sx·x − x_ref − sv·ix
        let (sx, x_ref, kappa) = match self.exc.sheet.propagation {
            Propagation::PlusX => (1.0, g.origin_um[0], ray.d[0]),
            Propagation::MinusX => (-1.0, -(g.origin_um[0] + v), -ray.d[0]),
        };
        SheetPieces {
            d0_at_0: sx * ray.o[0] - x_ref,
            d0_per_s: sx * ray.d[0],
            sv: sx * v,
            v,
            kappa,
            coef: ray.coef,
            mu_m: ray.mu_m,
        }
    }

    /// The walk through the sheet's support, s0 to s1, over the bricked field's cells:
    /// returns Σ_voxels em_d c exp(−τ_ex(s_a)) e^{τ_cam(s_a)} ∫₀ˡ E(s_a + u) e^{slope·u} du
    /// and e^{τ_cam(s1)}, the optical depth at λ_b accumulated from s0 (so the sum over the
    /// second is the inner-filtered integral). `e_int(s_a, l, slope)` is the sheet's
    /// integral over one segment; `CHEAP` says it may be evaluated for voxels without dye
    /// (it is then multiplied by zero) rather than branched around; `THIN` that every
    /// exponent is below [`SERIES_MAX`] (see `thin`).
    #[inline(always)]
    fn walk_sheet<const CHEAP: bool, const THIN: bool>(
        &self,
        ray: &SheetRay<'_>,
        field: &SheetField,
        visited: &mut u64,
        e_int: impl Fn(f64, f64, f64) -> f64,
    ) -> (f64, f64) {
        let mu_m = ray.mu_m;
        let pieces = self.pieces(ray);
        let mut dda = ray.dda(&self.scene.grid);
        let mut sum = 0.0;
        let mut w = 1.0; // e^{τ_cam(s)}: optical depth at λ_b accumulated from s0
        let mut steps = 0u64;
        if !dda.nonempty() {
            return (sum, w);
        }
        let brick_at = |dda: &Dda| {
            let (ix, iy, iz) = dda.voxel();
            field.brick(ix, iy, iz)
        };
        let mut brick = brick_at(&dda);
        loop {
            let s_enter = dda.s;
            let Some(cells) = brick else {
                // nothing the sheet excites: the medium only, across the absent bricks
                let (s_next, more, crossed) =
                    dda.skip_absent(|[ix, iy, iz]| field.brick(ix, iy, iz).is_some());
                steps += crossed;
                if mu_m > 0.0 {
                    w *= exp_small(mu_m * (s_next - s_enter));
                }
                if !more {
                    break;
                }
                brick = brick_at(&dda);
                continue;
            };
            let (ix, iy, iz) = dda.voxel();
            let (s_next, more, new_brick) = dda.advance();
            let l = s_next - s_enter;
            if l > 0.0 {
                steps += 1;
                let cell = cells.cell(Grid::offset_in_brick(ix, iy, iz));
                let face = pieces.sv * ix as f64;
                pieces.add::<CHEAP, THIN>(cell, face, s_enter, l, &mut sum, &mut w, &e_int);
            }
            if !more {
                break;
            }
            if new_brick {
                brick = brick_at(&dda);
            }
        }
        *visited += steps;
        (sum, w)
    }

    /// The same walk and sum as [`Self::walk_sheet`] over the dense slab, z layer by z
    /// layer: with |ω_x|, |ω_y| ≤ |ω_z| (the slab is built only for θ_max ≤ 45°) a ray
    /// crosses at most one x face and one y face inside a layer. The usual layer is one
    /// piece from z face to z face; a layer with crossings is the pieces [s_a, t₁], [t₁, t₂]
    /// and, where both faces are crossed, [t₂, s_b] (t₁ ≤ t₂ the crossings, each s_b where it
    /// does not happen). The voxel of each piece follows from which crossings came before it.
    #[inline(always)]
    fn walk_layers<const CHEAP: bool, const THIN: bool>(
        &self,
        ray: &SheetRay<'_>,
        slab: &SheetSlab,
        visited: &mut u64,
        e_int: impl Fn(f64, f64, f64) -> f64,
    ) -> (f64, f64) {
        let (s0, s1) = ray.span;
        let pieces = self.pieces(ray);
        let dda = ray.dda(&self.scene.grid);
        let mut sum = 0.0;
        let mut w = 1.0;
        if !dda.nonempty() {
            return (sum, w);
        }
        let [jx, jy, jz] = slab.strides();
        let (jx, jy, jz) = (dda.step[0] * jx, dda.step[1] * jy, dda.step[2] * jz);
        // sv·ix, the entry face's term of d₀, steps by ±sv with ix
        let step_face = dda.step[0] as f64 * pieces.sv;
        let [mut tx, mut ty, mut tz] = dda.t_max;
        let [dtx, dty, dtz] = dda.t_delta;
        let mut idx = slab.index(dda.i);
        let mut face = pieces.sv * dda.i[0] as f64;
        let cells = slab.cells();
        let mut s_a = s0;
        let mut steps = 0u64;
        // (a macro, not a closure: a closure called three times is not inlined)
        macro_rules! piece {
            ($idx:expr, $face:expr, $s:expr, $l:expr) => {{
                let l = $l;
                steps += 1;
                if CHEAP || l > 0.0 {
                    let cell = SheetSlab::cell_at(cells, $idx);
                    pieces.add::<CHEAP, THIN>(cell, $face, $s, l, &mut sum, &mut w, &e_int);
                }
            }};
        }
        loop {
            let s_b = lesser(tz, s1);
            let (cx, cy) = (tx < s_b, ty < s_b);
            if !(cx || cy) {
                // the usual layer: one voxel from face to face
                piece!(idx, face, s_a, s_b - s_a);
            } else {
                // the crossings inside [s_a, s_b] (rounding may leave one a hair before s_a)
                // (a face not crossed lies at or past s_b, so the clamp gives s_b: no branch)
                let ax = lesser(greater(tx, s_a), s_b);
                let ay = lesser(greater(ty, s_a), s_b);
                let (ox, oy) = (if cx { jx } else { 0 }, if cy { jy } else { 0 });
                let face_c = if cx { face + step_face } else { face };
                let (t1, t2, idx_b, face_b) = if ax < ay {
                    (ax, ay, idx + ox, face_c)
                } else {
                    (ay, ax, idx + oy, face)
                };
                piece!(idx, face, s_a, t1 - s_a);
                piece!(idx_b, face_b, t1, t2 - t1);
                if cx && cy {
                    piece!(idx + ox + oy, face_c, t2, s_b - t2);
                }
                idx += ox + oy;
                face = face_c;
                tx = if cx { tx + dtx } else { tx };
                ty = if cy { ty + dty } else { ty };
            }
            if s_b >= s1 {
                break;
            }
            tz += dtz;
            idx += jz;
            s_a = s_b;
        }
        *visited += steps;
        (sum, w)
    }
}

/// The lesser of two numbers that are not NaN (one comparison, where `f64::min` also
/// sorts out NaNs).
#[inline(always)]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The greater of two numbers that are not NaN.
#[inline(always)]
fn greater(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The parts of one piece of the walk through the sheet that do not depend on its cell.
struct SheetPieces<'t> {
    /// d₀ = d0_at_0 + s · d0_per_s − sv · ix: the distance of o + s ω from the entry face
    /// (for the sheet) of the voxel with x index ix.
    d0_at_0: f64,
    d0_per_s: f64,
    sv: f64,
    v: f64,
    kappa: f64,
    coef: &'t [[f64; 2]],
    mu_m: f64,
}

impl SheetPieces<'_> {
    /// Adds the piece [s_a, s_a + l] in voxel `cell` (x index ix, `face` = sv · ix) to the
    /// walk's sum and transmittance: with μ_cam = σ_d(λ_b) c + μ_m toward the objective and the sheet's
    /// attenuation exp(−τ) = att · exp(−μ_ex d₀) at the piece's start (d₀ its distance from
    /// the voxel's entry face for the sheet, docs/physics.md, eq. (16)), it adds
    /// em_d c · att e^{−μ_ex d₀} · w · e_int(s_a, l, μ_cam − μ_ex κ) (κ = the ray's
    /// direction cosine along the sheet's travel, so the sheet's own attenuation inside the
    /// voxel enters the slope) and multiplies w by e^{μ_cam l} (docs/physics.md, eq. (32)).
    #[allow(clippy::too_many_arguments)] // the walk's running state, kept in registers
    #[inline(always)]
    fn add<const CHEAP: bool, const THIN: bool>(
        &self,
        cell: SheetCell,
        face: f64,
        s_a: f64,
        l: f64,
        sum: &mut f64,
        w: &mut f64,
        e_int: &impl Fn(f64, f64, f64) -> f64,
    ) {
        let dye = cell.dye as usize;
        let c = cell.conc as f64;
        let mu_ex = cell.mu_ex as f64;
        let [em, sig] = self.coef[dye];
        let mu_cam = sig * c + self.mu_m;
        let k = em * c;
        if CHEAP || k != 0.0 {
            let d0 = self.d0_at_0 + s_a * self.d0_per_s - face;
            let sheet_att = cell.att as f64
                * if THIN {
                    // d0 is in [0, v] up to rounding, which only the tested path guards
                    exp_thin(-mu_ex * d0)
                } else {
                    exp_small(-mu_ex * d0.clamp(0.0, self.v))
                };
            let slope = mu_cam - mu_ex * self.kappa;
            *sum += k * sheet_att * *w * e_int(s_a, l, slope);
        }
        let x = mu_cam * l;
        *w *= if THIN { exp_thin(x) } else { exp_small(x) };
    }
}

/// A ray through the sheet at one wavelength bin: o + s d (`inv` = 1/d) for s in `span`,
/// and the bin's row of the emission and extinction table and the medium's μ.
#[derive(Clone, Copy)]
struct SheetRay<'t> {
    o: [f64; 3],
    d: [f64; 3],
    inv: [f64; 3],
    span: (f64, f64),
    coef: &'t [[f64; 2]],
    mu_m: f64,
}

impl SheetRay<'_> {
    /// The voxel walk's state at the start of the span.
    #[inline(always)]
    fn dda(&self, g: &Grid) -> Dda {
        Dda::new(g, self.o, self.d, self.inv, self.span.0, self.span.1)
    }
}

/// Intersects the parameter range `s` with the slab lo ≤ o + s·d ≤ hi of one axis
/// (`inv` = 1/d; a ray parallel to the slab keeps `s` inside it and is empty outside).
/// An empty result has s.0 ≥ s.1.
#[inline]
fn clip_slab(o: f64, inv: f64, lo: f64, hi: f64, s: (f64, f64)) -> (f64, f64) {
    if inv.is_infinite() {
        return if o < lo || o > hi {
            (f64::INFINITY, f64::NEG_INFINITY)
        } else {
            s
        };
    }
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    // a finite `inv` makes both finite (no NaN for `f64::max`'s extra care to sort out)
    let (a, b) = (lesser(a, b), greater(a, b));
    (greater(s.0, a), lesser(s.1, b))
}

/// ∫₀ˡ E_gauss(s_a + u) e^{slope·u} du for the Gaussian sheet: with ζ = √2 (z − z_s)/w the
/// exponent −ζ(u)² + slope·u is quadratic in u, so the integral is a difference of erfs
/// (w(x) taken at the segment's midpoint; it changes by (Δx/x_R)² across a voxel).
#[inline]
fn gaussian_segment(
    exc: &Excitation,
    o: [f64; 3],
    d: [f64; 3],
    sa: f64,
    l: f64,
    slope: f64,
) -> f64 {
    let xm = o[0] + (sa + l / 2.0) * d[0];
    let w = exc.sheet.w(xm);
    let pre = exc.photons * (2.0 / std::f64::consts::PI).sqrt() / (exc.sheet.height_um * w);
    let za = o[2] + sa * d[2];
    let zeta0 = std::f64::consts::SQRT_2 * (za - exc.z_s) / w;
    let beta = std::f64::consts::SQRT_2 * d[2] / w;
    let c = slope / (2.0 * beta);
    let diff = erf_diff(zeta0 - c, zeta0 + beta * l - c);
    pre * (c * c - 2.0 * c * zeta0).exp() * std::f64::consts::PI.sqrt() / 2.0 * diff / beta
}

/// One step of a [`VoxelWalk`]: a voxel (or a run of empty bricks, with tag 0, named by
/// the voxel where it starts) and the ray parameters where the ray enters and leaves it.
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    pub ix: usize,
    pub iy: usize,
    pub iz: usize,
    pub s_enter: f64,
    pub s_leave: f64,
    /// Dye << 24 | label of the voxel; 0 for empty space.
    pub tag: u32,
    /// Concentration, µM.
    pub concentration: f32,
    /// The voxel's slot in the grid's brick pool; `usize::MAX` for empty space.
    pub slot: usize,
}

/// The state of a 3-D DDA (Amanatides & Woo) along o + s d over a grid's voxels: the
/// current voxel, the parameters of the next face on each axis, and where the walk is.
/// Plain data, so a walk kept in a local variable lives in registers.
#[derive(Clone, Copy, Debug)]
struct Dda {
    origin: [f64; 3],
    v: f64,
    inv_v: f64,
    dims: [i64; 3],
    o: [f64; 3],
    d: [f64; 3],
    inv: [f64; 3],
    i: [i64; 3],
    t_max: [f64; 3],
    t_delta: [f64; 3],
    step: [i64; 3],
    /// In-brick index of the first voxel of a brick entered along each axis (0 or 7).
    edge: [i64; 3],
    /// Where the current voxel is entered, and the end of the walk.
    s: f64,
    s1: f64,
}

impl Dda {
    /// A walk from s0 to s1 (`inv` = 1/d, infinite where d is 0), in the voxel holding a
    /// point just past s0.
    #[inline(always)]
    fn new(g: &Grid, o: [f64; 3], d: [f64; 3], inv: [f64; 3], s0: f64, s1: f64) -> Self {
        let v = g.voxel_um;
        let dims = g.dims.map(|n| n as i64);
        let mut w = Self {
            origin: g.origin_um,
            v,
            inv_v: 1.0 / v,
            dims,
            o,
            d,
            inv,
            i: [0; 3],
            t_max: [f64::INFINITY; 3],
            t_delta: [f64::INFINITY; 3],
            step: [0; 3],
            edge: [0; 3],
            s: s0,
            s1,
        };
        let sm = s0 + (s1 - s0) * 1e-9;
        // the signs of d decide the steps, without branches (they are random per ray)
        for k in 0..3 {
            let t = (o[k] + sm * d[k] - w.origin[k]) * w.inv_v;
            // truncation equals floor for t ≥ 0; anything below is clamped to voxel 0 anyway
            w.i[k] = (t as i64).clamp(0, dims[k] - 1);
            let (up, down) = (d[k] > 0.0, d[k] < 0.0);
            w.step[k] = up as i64 - down as i64;
            w.t_delta[k] = (v * inv[k]).abs();
            w.edge[k] = if down { BRICK as i64 - 1 } else { 0 };
        }
        w.next_faces();
        w
    }

    /// Whether there is anything to walk.
    #[inline(always)]
    fn nonempty(&self) -> bool {
        self.s1 > self.s
    }

    #[inline(always)]
    fn voxel(&self) -> (usize, usize, usize) {
        (self.i[0] as usize, self.i[1] as usize, self.i[2] as usize)
    }

    /// t_max of every axis from the current voxel.
    #[inline(always)]
    fn next_faces(&mut self) {
        // no branches on the steps' signs (random per ray); an axis the ray does not move
        // along keeps t_max infinite
        #[allow(clippy::needless_range_loop)] // five arrays indexed by axis
        for k in 0..3 {
            let face = (self.i[k] + (self.step[k] > 0) as i64) as f64;
            let t = (self.origin[k] + face * self.v - self.o[k]) * self.inv[k];
            self.t_max[k] = if self.step[k] != 0 { t } else { f64::INFINITY };
        }
    }

    /// Leaves the current voxel: returns where the ray leaves it (capped at s1), whether
    /// the walk goes on, and whether the next voxel is in another brick.
    #[inline(always)]
    fn advance(&mut self) -> (f64, bool, bool) {
        let t = &self.t_max;
        let axis = if t[0] < t[1] {
            if t[0] < t[2] {
                0
            } else {
                2
            }
        } else if t[1] < t[2] {
            1
        } else {
            2
        };
        let s_next = self.t_max[axis];
        if s_next >= self.s1 {
            self.s = self.s1;
            return (self.s1, false, false);
        }
        let i = self.i[axis] + self.step[axis];
        self.i[axis] = i;
        self.t_max[axis] += self.t_delta[axis];
        self.s = s_next;
        let inside = (i as u64) < self.dims[axis] as u64;
        (s_next, inside, i & (BRICK as i64 - 1) == self.edge[axis])
    }

    /// Crosses the current (absent) brick and every absent brick after it, each in one
    /// step through the face its exit axis reaches first, until the walk enters a brick
    /// that `present` (given the brick's first voxel) says is there, leaves the grid, or
    /// reaches s1. Returns where it stopped (capped at s1), whether the walk goes on, and
    /// the bricks crossed. Works at brick resolution inside the run (only the stepped
    /// axis's exit moves) and sets the voxel indices once, on entering a present brick.
    #[inline]
    fn skip_absent(&mut self, present: impl Fn([usize; 3]) -> bool) -> (f64, bool, u64) {
        let (origin, v, dims) = (self.origin, self.v, self.dims);
        let b = BRICK as i64;
        // each axis's brick (by its first voxel; i ≥ 0 inside the grid), the voxel beyond
        // its exit face, and where the ray reaches that face (never, on an axis the ray
        // does not move along); no branches on the ray's signs, which are random per ray
        let mut first = self.i.map(|i| i & !(b - 1));
        let exit_of = |k: usize, first: i64, step: i64| {
            let up = step > 0;
            let exit = if up {
                (first + b).min(dims[k])
            } else {
                first - 1
            };
            let face = (exit + !up as i64) as f64;
            let t = (origin[k] + face * v - self.o[k]) * self.inv[k];
            (exit, if step != 0 { t } else { f64::INFINITY })
        };
        let mut exit = [0i64; 3];
        let mut t = [f64::INFINITY; 3];
        for k in 0..3 {
            (exit[k], t[k]) = exit_of(k, first[k], self.step[k]);
        }
        let mut crossed = 0;
        loop {
            crossed += 1;
            // the first axis of the nearest exit (on a brick edge, the lower axis goes first)
            let axis = if t[0] <= t[1] && t[0] <= t[2] {
                0
            } else if t[1] <= t[2] {
                1
            } else {
                2
            };
            let s_next = lesser(t[axis], self.s1);
            self.s = s_next;
            let e = exit[axis];
            if s_next >= self.s1 || e < 0 || e >= dims[axis] {
                return (s_next, false, crossed);
            }
            first[axis] = e & !(b - 1);
            if present(first.map(|f| f as usize)) {
                for k in 0..3 {
                    self.i[k] = if k == axis {
                        e
                    } else {
                        let p = (self.o[k] + s_next * self.d[k] - origin[k]) * self.inv_v;
                        (p.max(0.0) as i64).clamp(first[k], (first[k] + b - 1).min(dims[k] - 1))
                    };
                }
                self.next_faces();
                return (s_next, true, crossed);
            }
            (exit[axis], t[axis]) = exit_of(axis, first[axis], self.step[axis]);
        }
    }
}

/// The voxels of a grid crossed by o + s d for s in [s0, s1], in order (a 3-D DDA). A run
/// of absent (empty) bricks is crossed in one step with tag 0, so the walk's cost follows
/// the occupied bricks, not the block's size.
pub struct VoxelWalk<'g> {
    g: &'g Grid,
    dda: Dda,
    brick: Option<usize>,
    refresh: bool,
    done: bool,
}

impl<'g> VoxelWalk<'g> {
    /// A walk from s0 to s1; `inv` is 1/d component-wise (infinite where d is 0).
    #[inline(always)]
    pub fn new(g: &'g Grid, o: [f64; 3], d: [f64; 3], inv: [f64; 3], s0: f64, s1: f64) -> Self {
        let dda = Dda::new(g, o, d, inv, s0, s1);
        Self {
            g,
            dda,
            brick: None,
            refresh: true,
            done: !dda.nonempty(),
        }
    }
}

impl Iterator for VoxelWalk<'_> {
    type Item = Segment;

    #[inline(always)]
    fn next(&mut self) -> Option<Segment> {
        while !self.done {
            let (ix, iy, iz) = self.dda.voxel();
            if self.refresh {
                self.brick = self.g.brick_base(ix, iy, iz);
                self.refresh = false;
            }
            let s_enter = self.dda.s;
            // the piece's end, and its voxel's (tag, concentration, pool slot)
            let (s_next, (tag, concentration, slot)) = match self.brick {
                None => {
                    let g = self.g;
                    let (s_next, more, _) = self
                        .dda
                        .skip_absent(|[x, y, z]| g.brick_base(x, y, z).is_some());
                    self.done = !more;
                    self.refresh = true;
                    (s_next, (0, 0.0, usize::MAX))
                }
                Some(base) => {
                    let (s_next, more, new_brick) = self.dda.advance();
                    self.done = !more;
                    self.refresh = new_brick;
                    let slot = base + Grid::offset_in_brick(ix, iy, iz);
                    let (tag, c) = self.g.raw_at(slot);
                    (s_next, (tag, c, slot))
                }
            };
            if s_next > s_enter {
                return Some(Segment {
                    ix,
                    iy,
                    iz,
                    s_enter,
                    s_leave: s_next,
                    tag,
                    concentration,
                    slot,
                });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::specimen::Voxel;

    /// Two dyes in spheres and a box with gaps between them (absent bricks), in a sheet of
    /// `profile` from `from`, at concentration × `scale`.
    fn two_dye_block(profile: &str, from: &str, scale: f64, side: &str) -> crate::scene::Scene {
        crate::scene::from_test_json(&serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [40, 40, 16],
                "objects": [
                    { "type": "sphere", "center_um": [-9, 5, 0.3], "radius_um": 7,
                      "dye": "EGFP", "concentration_uM": 2.0 * scale },
                    { "type": "box", "center_um": [10, -8, -0.2], "size_um": [9, 7, 6],
                      "dye": "mCherry", "concentration_uM": 3.0 * scale },
                    { "type": "sphere", "center_um": [12, 12, 1], "radius_um": 3,
                      "dye": "EGFP", "concentration_uM": 1.0 * scale }]},
            "sheet": { "profile": profile, "thickness_um": 3.0, "from": from },
            "objective": { "na": 0.85, "immersion_index": 1.33, "magnification": 10, "side": side,
                           "pixel_pitch_um": 6.5, "pixels": [64, 64] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.4] }, "sampling": { "samples_per_pixel": 1 }
        }))
    }

    #[test]
    fn layer_walk_over_the_slab_equals_the_dda_over_the_bricks_ray_by_ray() {
        use crate::render::excitation::Layout;
        // thin bins (µM) and thick ones (mM, where the exact exponentials run); uniform and
        // Gaussian sheets; both propagation directions and both camera sides
        let cases = [
            ("uniform", "-x", 1.0, "+z"),
            ("uniform", "+x", 1000.0, "-z"),
            ("gaussian", "+x", 1.0, "-z"),
            ("gaussian", "-x", 1000.0, "+z"),
        ];
        for (profile, from, scale, side) in cases {
            let sc = &two_dye_block(profile, from, scale, side);
            let ch = &sc.channels[0];
            let eb = Excitation::compute_with(sc, ch, 0.4, Some(Layout::Bricks));
            let es = Excitation::compute_with(sc, ch, 0.4, Some(Layout::Slab));
            assert_eq!(eb.field.layout(), Layout::Bricks);
            assert_eq!(es.field.layout(), Layout::Slab);
            let rel = (eb.emitted_total() / es.emitted_total() - 1.0).abs();
            assert!(rel < 1e-12, "{profile} {from}: emitted {rel:e}");
            let pb = ChannelPass::new(sc, ch, &eb, 0.4);
            let ps = ChannelPass::new(sc, ch, &es, 0.4);
            let (mut vb, mut vs) = (0u64, 0u64);
            let (mut nonzero, mut worst) = (0, 0.0f64);
            for i in 0..20_000u64 {
                let (col, row) = ((i % 64) as u32, ((i / 64) % 64) as u32);
                let a = pb.sample(col, row, &mut SampleStream::new(i, 7), &mut vb);
                let b = ps.sample(col, row, &mut SampleStream::new(i, 7), &mut vs);
                assert_eq!(a.bin, b.bin);
                let scale = a.pixel.abs().max(b.pixel.abs()).max(a.unfiltered.abs());
                if scale > 0.0 {
                    nonzero += 1;
                    worst = worst.max((a.unfiltered - b.unfiltered).abs() / scale);
                }
            }
            assert!(
                nonzero > 2000,
                "{profile} {from}: {nonzero} samples hit the dyes"
            );
            assert!(
                worst < 1e-11,
                "{profile} {from} {scale}: worst relative {worst:e}"
            );
        }
    }

    fn ray() -> ([f64; 3], [f64; 3]) {
        let n = (0.3f64 * 0.3 + 0.2 * 0.2 + 1.0).sqrt();
        ([0.3, 7.2, 0.1], [0.3 / n, -0.2 / n, 1.0 / n])
    }

    fn segments(g: &Grid, s1: f64) -> Vec<(usize, usize, usize, f64, f64, u32)> {
        let (o, d) = ray();
        VoxelWalk::new(g, o, d, d.map(|c| 1.0 / c), 0.0, s1)
            .map(|q| (q.ix, q.iy, q.iz, q.s_enter, q.s_leave, q.tag))
            .collect()
    }

    #[test]
    fn walk_covers_the_range_in_order_with_exact_lengths() {
        let mut g = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    g.set(
                        x,
                        y,
                        z,
                        Voxel {
                            dye: 1,
                            concentration: 1.0,
                            label: 1,
                        },
                    );
                }
            }
        }
        let (o, d) = ray();
        let segs = segments(&g, 10.0);
        let total: f64 = segs.iter().map(|s| s.4 - s.3).sum();
        assert!((total - 10.0).abs() < 1e-12);
        for w in segs.windows(2) {
            assert!((w[0].4 - w[1].3).abs() < 1e-12);
        }
        // every segment's midpoint lies in its voxel
        for (x, y, z, a, b, _) in segs {
            let m = (a + b) / 2.0;
            let p = [o[0] + m * d[0], o[1] + m * d[1], o[2] + m * d[2]];
            assert_eq!([x, y, z], p.map(|c| (c / 0.5).floor() as usize));
        }
    }

    #[test]
    fn walk_tiles_random_rays_with_voxels_that_hold_their_pieces() {
        // rays in every direction class, including axis-parallel ones and ones through
        // voxel edges, over a dense grid: the pieces are contiguous, sum to the range, and
        // each piece's midpoint lies in the voxel the walk names
        let mut g = Grid::new([24, 24, 24], 0.5, [-6.0, -6.0, -6.0]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    let v = Voxel {
                        dye: 1,
                        concentration: 1.0,
                        label: 1,
                    };
                    g.set(x, y, z, v);
                }
            }
        }
        for k in 0..500u64 {
            let u = crate::rng::hash_uniforms::<6>(&[k]);
            let mut d = [u[0] - 0.5, u[1] - 0.5, u[2] - 0.5];
            match k % 5 {
                0 => d[0] = 0.0,
                1 => (d[0], d[1]) = (0.0, 0.0),
                2 => d[1] = d[0], // through edges when o is on a voxel corner
                _ => {}
            }
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|c| c / n);
            let mut o = [u[3] * 4.0 - 2.0, u[4] * 4.0 - 2.0, u[5] * 4.0 - 2.0];
            if k % 5 == 2 {
                o = o.map(|c| (c * 2.0).round() / 2.0);
            }
            let (s0, s1) = (-3.0, 3.0);
            let segs: Vec<Segment> = VoxelWalk::new(&g, o, d, d.map(|c| 1.0 / c), s0, s1).collect();
            assert!((segs[0].s_enter - s0).abs() < 1e-12, "ray {k}");
            assert!((segs[segs.len() - 1].s_leave - s1).abs() < 1e-12, "ray {k}");
            for w in segs.windows(2) {
                assert!((w[0].s_leave - w[1].s_enter).abs() < 1e-12, "ray {k}");
            }
            for q in &segs {
                assert!(q.s_leave > q.s_enter, "ray {k}");
                let m = (q.s_enter + q.s_leave) / 2.0;
                let p = [o[0] + m * d[0], o[1] + m * d[1], o[2] + m * d[2]];
                let v = p.map(|c| ((c + 6.0) / 0.5).floor() as usize);
                // a piece shorter than rounding may sit on a face: accept either side
                let near =
                    |a: usize, b: usize| a.abs_diff(b) <= usize::from(q.s_leave - q.s_enter < 1e-9);
                assert!(
                    near(v[0], q.ix) && near(v[1], q.iy) && near(v[2], q.iz),
                    "ray {k}: {:?} vs {:?}",
                    v,
                    (q.ix, q.iy, q.iz)
                );
            }
        }
    }

    #[test]
    fn walk_over_random_absent_bricks_sees_the_voxels_of_the_dense_walk() {
        // half the bricks absent at random: every ray, in every direction class, meets the
        // same occupied voxels over the same pieces as over the grid with every brick
        // present, and covers the range with contiguous pieces
        let (mut sparse, mut dense) = (
            Grid::new([40, 40, 40], 0.5, [-10.0; 3]),
            Grid::new([40, 40, 40], 0.5, [-10.0; 3]),
        );
        for z in 0..40 {
            for y in 0..40 {
                for x in 0..40 {
                    let brick = crate::rng::hash_uniforms::<1>(&[
                        (x / 8) as u64,
                        (y / 8) as u64,
                        (z / 8) as u64,
                    ])[0];
                    let v = Voxel {
                        dye: 1,
                        concentration: 1.0,
                        label: 1,
                    };
                    if brick < 0.5 {
                        sparse.set(x, y, z, v);
                        dense.set(x, y, z, v);
                    } else {
                        dense.set(
                            x,
                            y,
                            z,
                            Voxel {
                                label: 1,
                                ..Voxel::default()
                            },
                        );
                    }
                }
            }
        }
        for k in 0..400u64 {
            let u = crate::rng::hash_uniforms::<6>(&[k, 1]);
            let mut d = [u[0] - 0.5, u[1] - 0.5, u[2] - 0.5];
            match k % 4 {
                0 => d[0] = 0.0,
                1 => (d[0], d[1]) = (0.0, 0.0),
                _ => {}
            }
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|c| c / n);
            let o = [u[3] * 8.0 - 4.0, u[4] * 8.0 - 4.0, u[5] * 8.0 - 4.0];
            let walk = |g: &Grid| -> Vec<Segment> {
                VoxelWalk::new(g, o, d, d.map(|c| 1.0 / c), -9.0, 9.0).collect()
            };
            let (a, b) = (walk(&sparse), walk(&dense));
            // the same voxels, over the same pieces up to rounding (re-entering the grid
            // after a run of absent bricks computes the next faces afresh, where the dense
            // walk adds up its steps)
            let dyed = |s: &[Segment]| -> Vec<Segment> {
                s.iter().filter(|q| q.tag >> 24 == 1).copied().collect()
            };
            let (da, db) = (dyed(&a), dyed(&b));
            assert_eq!(da.len(), db.len(), "ray {k}");
            for (p, q) in da.iter().zip(&db) {
                assert_eq!((p.ix, p.iy, p.iz), (q.ix, q.iy, q.iz), "ray {k}");
                assert!((p.s_enter - q.s_enter).abs() < 1e-12, "ray {k}");
                assert!((p.s_leave - q.s_leave).abs() < 1e-12, "ray {k}");
            }
            assert!((a[0].s_enter + 9.0).abs() < 1e-12, "ray {k}");
            for w in a.windows(2) {
                assert!((w[0].s_leave - w[1].s_enter).abs() < 1e-12, "ray {k}");
            }
        }
    }

    #[test]
    fn walk_crosses_empty_bricks_in_one_step_and_sees_the_same_voxels() {
        // one occupied brick on the ray's path; the rest of the block is empty
        let mut sparse = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        let mut dense = Grid::new([24, 24, 24], 0.5, [0.0; 3]);
        for z in 0..24 {
            for y in 0..24 {
                for x in 0..24 {
                    let inside = x < 8 && (8..16).contains(&y) && (8..16).contains(&z);
                    let v = Voxel {
                        dye: if inside { 1 } else { 0 },
                        concentration: 1.0,
                        label: 1,
                    };
                    dense.set(
                        x,
                        y,
                        z,
                        if inside {
                            v
                        } else {
                            Voxel {
                                label: 1,
                                ..Voxel::default()
                            }
                        },
                    );
                    if inside {
                        sparse.set(x, y, z, v);
                    }
                }
            }
        }
        let a = segments(&sparse, 10.0);
        let b = segments(&dense, 10.0);
        assert!(a.len() < b.len(), "{} vs {}", a.len(), b.len());
        let occupied = |s: &[(usize, usize, usize, f64, f64, u32)]| -> Vec<(usize, usize, usize)> {
            s.iter()
                .filter(|x| x.5 >> 24 == 1)
                .map(|x| (x.0, x.1, x.2))
                .collect()
        };
        assert!(!occupied(&a).is_empty());
        assert_eq!(occupied(&a), occupied(&b));
        let len =
            |s: &[(usize, usize, usize, f64, f64, u32)]| s.iter().map(|x| x.4 - x.3).sum::<f64>();
        assert!((len(&a) - len(&b)).abs() < 1e-12);
        for w in a.windows(2) {
            assert!((w[0].4 - w[1].3).abs() < 1e-12);
        }
    }
}
