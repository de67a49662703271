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
//! voxel by voxel, with no step size, through the sheet's support ([`super::walk`]: z layer
//! by z layer over the dense slab, or by a 3-D DDA over the bricks, as the field's layout
//! says), and on each piece the product of the sheet profile, its attenuation exp(−τ)
//! (exponential in s inside a voxel) and the transmittance toward the objective (also
//! exponential in s) is integrated in closed form (docs/physics.md, eqs. (32)–(34): an
//! exponential for the uniform slab, an erf for the Gaussian). Past the sheet, the
//! transmittance to the specimen's exit is the medium's exp(−μ L) times the dyes' part,
//! estimated without bias by ratio tracking against a majorant (Novák et al. 2014) when the
//! majorant's optical depth is below 1, and walked exactly otherwise.

use super::excitation::Excitation;
use super::field::{Field, SheetCell};
use super::index_steps::IndexSteps;
use super::sampler::Dims;
use super::series::{exp_small, exp_thin, phi1, phi1_thin, SERIES_MAX};
use super::walk::{clip_slab, walk_layers, walk_sheet, SheetRay, VoxelWalk};
use crate::physics::bessel_sheet::BesselSheet;
use crate::physics::boundary::{leaving_face, Faces};
use crate::physics::objective::{Cone, FilmGeometry};
use crate::physics::psf::PsfTable;
use crate::physics::psf_depth::DepthPsf;
use crate::physics::sheet::{Propagation, Sheet};
use crate::physics::spectrum::N_BINS;
use crate::physics::units::MOLECULES_PER_UM3_PER_UM;
use crate::rng::AliasTable;
#[cfg(test)]
use crate::rng::SampleStream;

#[cfg(test)]
mod media_tests;
mod polyline;
#[cfg(test)]
mod steps_tests;
use crate::scene::{Channel, Scene};
use glam::DVec3;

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
/// wavelength bin, and its random numbers where the draw left them.
#[derive(Clone, Copy, Debug)]
pub struct CameraRay<S> {
    q: [f64; 3],
    w: [f64; 3],
    /// 1/ω per axis.
    inv: [f64; 3],
    /// The ray's range in the sheet's support (empty where it misses: s.0 ≥ s.1), and where
    /// it leaves the block.
    span: (f64, f64),
    s_exit: f64,
    b: usize,
    /// What the radiance along the ray inside the block is multiplied by on its way to the
    /// objective: 1, or across a refracting face t (n_out/n_block)² (eq. (121)).
    gain: f64,
    rng: S,
}

/// A camera ray inside the block: origin, direction, 1/direction and radiance factor.
type RayInside = ([f64; 3], [f64; 3], [f64; 3], f64);

/// Everything fixed for one section and channel, precomputed per wavelength bin.
pub struct ChannelPass<'a> {
    pub scene: &'a Scene,
    pub exc: &'a Excitation,
    /// Per bin b and dye d, at [b stride + m (n_dyes + 1) + d + 1] for each medium m: [σ_d(λ_ex) φ_d em_d(λ_b), σ_d(λ_b)]
    /// · 602.214, the emission per µM per unit irradiance (per nm) and the extinction per
    /// µM at the emission bin; index 0 of each bin is zero, for voxels without dye (one
    /// look-up and one bounds check per voxel for both).
    coef: Vec<[f64; 2]>,
    /// Cell indices per bin: (n_dyes + 1) × (object media + 1), a cell's index being
    /// medium × (n_dyes + 1) + dye (`excitation::cell_index`; just n_dyes + 1 without media).
    stride: usize,
    /// Per bin, at [b stride + k]: μ_a + μ_s of cell index k's medium at λ_b (every entry
    /// the background's without media), the μ the camera's walk adds to the dye's.
    mu_cell: Vec<f64>,
    /// The background's μ_a + μ_s per bin.
    mu_m: Vec<f64>,
    /// With object media (docs/physics.md §23): per bin, at [b (media + 1) + m], medium m's
    /// μ_a + μ_s less the background's, which the exact walk past the sheet adds; empty
    /// without them.
    dmu: Vec<f64>,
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
    /// The objective's pixel grid on the focal plane, and its cone of directions.
    film: FilmGeometry,
    cone: Cone,
    /// The sheet's extent in y.
    y_band: (f64, f64),
    /// With a diffraction PSF: its table and the wavenumber per bin (docs/physics.md §16).
    psf: Option<PsfPass<'a>>,
    /// With index steps inside the block (docs/physics.md §25): each medium's index, and
    /// the camera rays are polylines ([`polyline`]).
    steps: Option<IndexSteps>,
}

/// What the diffraction estimator (eq. (79)) needs besides the pass: the scene's PSF table
/// and k = 2πn/λ per wavelength bin, µm⁻¹.
struct PsfPass<'a> {
    table: PsfTables<'a>,
    k: Vec<f64>,
}

/// The index-matched table (§16) or, with `objective.design`, the aberrated ones (§21).
enum PsfTables<'a> {
    Matched(&'a PsfTable),
    Depth(&'a DepthPsf),
}

impl<'a> ChannelPass<'a> {
    pub fn new(scene: &'a Scene, channel: &Channel, exc: &'a Excitation, z_f: f64) -> Self {
        let nd = scene.dyes.len();
        let f = channel.transmission.values();
        let q = scene.qe.values();
        // per bin, index 0 is "no dye" (zero), index d + 1 dye d; repeated per object medium
        let media: Vec<Vec<f64>> = std::iter::once(&scene.medium)
            .chain(if scene.grid.has_media() {
                &scene.media[..]
            } else {
                &[]
            })
            .map(|m| m.mu_ext().values().to_vec())
            .collect();
        let stride = (nd + 1) * media.len();
        let mut coef = vec![[0.0; 2]; N_BINS * stride];
        let mut majorant = vec![0.0; N_BINS];
        let mu_m = media[0].clone();
        let mu_cell: Vec<f64> = (0..N_BINS * stride)
            .map(|i| media[(i % stride) / (nd + 1)][i / stride])
            .collect();
        let dmu: Vec<f64> = if media.len() > 1 {
            (0..N_BINS)
                .flat_map(|b| media.iter().map(move |m| m[b]).collect::<Vec<_>>())
                .enumerate()
                .map(|(i, mu)| mu - mu_m[i / media.len()])
                .collect()
        } else {
            Vec::new()
        };
        let total: f64 = exc.emitted_total();
        let mut pdf = vec![0.0; N_BINS];
        for (d, dye) in scene.dyes.iter().enumerate() {
            let sig = dye.sigma_spectrum();
            let em = dye.emission.values();
            for b in 0..N_BINS {
                for m in 0..media.len() {
                    coef[b * stride + m * (nd + 1) + d + 1] = [
                        exc.sigma_ex[d] * dye.phi * em[b] * MOLECULES_PER_UM3_PER_UM,
                        sig.bin(b) * MOLECULES_PER_UM3_PER_UM,
                    ];
                }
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
        // (refracted into the block a ray may run in any direction: |κ| ≤ 1 then)
        let v = scene.grid.voxel_um;
        let steps = IndexSteps::of(scene);
        let sin_max = match (scene.faces, &steps) {
            (None, None) => scene.objective.sin2_theta_max().sqrt(),
            _ => 1.0,
        };
        let limit = 0.9 * SERIES_MAX;
        let thin: Vec<bool> = (0..N_BINS)
            .map(|b| {
                let mu_cam = majorant[b] + media.iter().map(|m| m[b]).fold(0.0, f64::max);
                exc.max_mu_ex * v < limit
                    && (mu_cam + exc.max_mu_ex * sin_max) * v * 3f64.sqrt() < limit
            })
            .collect();
        let o = &scene.objective;
        Self {
            scene,
            exc,
            coef,
            stride,
            mu_cell,
            mu_m,
            dmu,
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
            film: o.film(),
            cone: o.cone(),
            y_band: exc.sheet.y_band(),
            psf: scene
                .psf
                .as_deref()
                .map(PsfTables::Matched)
                .or(scene.psf_depth.as_deref().map(PsfTables::Depth))
                .map(|table| PsfPass {
                    table,
                    k: crate::physics::psf::wavenumbers(o.immersion_index),
                }),
            steps,
        }
    }

    /// Whether anything emits in this pass (else every sample is zero).
    pub fn emits(&self) -> bool {
        self.alias.is_some()
    }

    /// One camera sample of pixel (col, row), from the independent sampler's stream.
    #[cfg(test)]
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
    /// the disc's rejection, a square root) that then overlaps the walk. The numbers come
    /// from the job's sampler ([`super::sampler`], docs/physics.md §10.1).
    #[inline(always)]
    pub fn draw<S: Dims>(&self, col: u32, row: u32, mut rng: S) -> Option<CameraRay<S>> {
        let alias = self.alias.as_ref()?;
        let (u1, u2) = rng.film();
        let [qx, qy] = self.film.point(col, row, u1, u2);
        let q = [qx, qy, self.z_f];
        let w = rng.direction(&self.cone);
        let b = alias.sample(rng.wavelength());
        let inv = [1.0 / w[0], 1.0 / w[1], 1.0 / w[2]];
        // a ray not clipped to the sheet (its span empty)
        let unclipped = |q, w, inv, gain, rng| CameraRay {
            q,
            w,
            inv,
            span: (0.0, 0.0),
            s_exit: 0.0,
            b,
            gain,
            rng,
        };
        if self.psf.is_some() {
            // the diffraction estimator draws its own emitter and clips from it
            return Some(unclipped(q, w, inv, 1.0, rng));
        }
        // with refracting faces the ray inside the block is the camera's ray traced back
        // through the face it leaves by (docs/physics.md §22)
        let (q, w, inv, gain) = match self.scene.faces {
            None => (q, w, inv, 1.0),
            Some(faces) => match self.refracted(faces, q, w, inv) {
                Some(r) => r,
                // it misses the block, or nothing inside refracts into it
                None => return Some(unclipped(q, w, inv, 0.0, rng)),
            },
        };
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        if self.steps.is_some() {
            // a polyline from where the ray leaves the block ([`polyline`]): its span is
            // the block's range
            let (span, s_exit) = self
                .clip_block(q, inv, all)
                .map_or(((0.0, 0.0), 0.0), |s| (s, s.1));
            return Some(CameraRay {
                q,
                w,
                inv,
                span,
                s_exit,
                b,
                gain,
                rng,
            });
        }
        // emission range: the sheet's support in z, the sheet's height in y, the block
        let exc = self.exc;
        let z_band = (exc.z_s - exc.half_support, exc.z_s + exc.half_support);
        let (span, s_exit) = match self.clip_block(q, inv, all) {
            Some(block) => {
                let s = clip_slab(q[2], inv[2], z_band.0, z_band.1, block);
                let s = clip_slab(q[1], inv[1], self.y_band.0, self.y_band.1, s);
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
            gain,
            rng,
        })
    }

    /// The camera ray q + s w (w toward the objective) as it runs inside the block: from
    /// the point where it leaves the block, back along the direction that refracts into w
    /// there, with its radiance factor (eq. (121)); `None` where it misses the block or no
    /// direction inside refracts into w.
    #[inline]
    fn refracted(
        &self,
        faces: Faces,
        q: [f64; 3],
        w: [f64; 3],
        inv: [f64; 3],
    ) -> Option<RayInside> {
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        self.clip_block(q, inv, all)?;
        let (s, face) = leaving_face(q, w, self.lo, self.hi);
        let e = [0, 1, 2].map(|k| q[k] + s * w[k]);
        let (inside, gain) = faces.camera_ray_inside(DVec3::from_array(w), face)?;
        let d = inside.to_array();
        Some((e, d, d.map(|x| 1.0 / x), gain))
    }

    /// The value of a drawn camera sample (its stream goes on in the walk past the sheet).
    #[inline(always)]
    pub fn evaluate<S: Dims>(&self, ray: CameraRay<S>, visited: &mut u64) -> SampleValue {
        let b = ray.b;
        let mut rng = ray.rng;
        let s = match &self.psf {
            None if self.steps.is_some() => self.trace_polyline(&ray, &mut rng, visited),
            None => self.trace(&ray, &mut rng, visited),
            Some(psf) => self.trace_psf(&ray, psf, &mut rng, visited),
        };
        if s == 0.0 {
            return SampleValue {
                bin: b,
                ..Default::default()
            };
        }
        let phi = self.scale * s * ray.gain;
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
        if !self.exc.sheet.is_gaussian() || s.0 >= s.1 {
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
    fn trace<S: Dims>(&self, cam: &CameraRay<S>, rng: &mut S, visited: &mut u64) -> f64 {
        let (o, d, inv, b) = (cam.q, cam.w, cam.inv, cam.b);
        let (s0, s1) = cam.span;
        if s0 >= s1 {
            return 0.0;
        }
        let sum = self.through_sheet(o, d, inv, (s0, s1), b, visited);
        if sum == 0.0 {
            return 0.0;
        }
        // past the sheet: to the block's exit
        self.transmitted::<false, S>(sum, o, d, inv, (s1, cam.s_exit), b, rng, visited)
    }

    /// ∫ j T ds along o + s d over s in `(s0, s1)` inside the sheet's support at bin b,
    /// T the transmittance from s to s1 (eqs. (32)–(34), piece by piece voxel by voxel),
    /// photons/µm² per nm per unit solid angle × 4π.
    #[inline(always)]
    fn through_sheet(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        inv: [f64; 3],
        (s0, s1): (f64, f64),
        b: usize,
        visited: &mut u64,
    ) -> f64 {
        let exc = self.exc;
        let stride = self.stride;
        let coef = &self.coef[b * stride..(b + 1) * stride];
        let mu = &self.mu_cell[b * stride..(b + 1) * stride];
        let mu_m = self.mu_m[b];
        let ray = SheetRay {
            o,
            d,
            inv,
            span: (s0, s1),
            coef,
            mu,
            mu_m,
        };
        // the uniform slab's irradiance E₀ is constant in it, so its walks integrate 1 and
        // the sum takes E₀ once at the end; the Gaussian's and Bessel's integrals carry their
        // own
        let e0 = exc.uniform_irradiance();
        // the sheet's integral over one piece (s_a, l, slope), per profile and bin
        let thin = |_: f64, l: f64, slope: f64| l * phi1_thin(slope * l);
        let thick = |_: f64, l: f64, slope: f64| l * phi1(slope * l);
        let gaussian = |sa: f64, l: f64, slope: f64| gaussian_segment(exc, o, d, sa, l, slope);
        let g = &self.scene.grid;
        let pieces = &self.pieces(&ray);
        let bessel = |t, sa: f64, l: f64, slope: f64| bessel_segment(exc, t, o, d, sa, l, slope);
        let (sum, w) = match (&exc.field, e0, exc.sheet.bessel()) {
            (Field::Slab(slab), _, Some(t)) => {
                walk_layers::<false, false>(g, &ray, pieces, slab, visited, |sa, l, slope| {
                    bessel(t, sa, l, slope)
                })
            }
            (Field::Bricks(f), _, Some(t)) => {
                walk_sheet::<false, false>(g, &ray, pieces, f, visited, |sa, l, slope| {
                    bessel(t, sa, l, slope)
                })
            }
            (Field::Slab(slab), Some(_), _) if self.thin[b] => {
                walk_layers::<true, true>(g, &ray, pieces, slab, visited, thin)
            }
            (Field::Slab(slab), Some(_), _) => {
                walk_layers::<true, false>(g, &ray, pieces, slab, visited, thick)
            }
            (Field::Slab(slab), None, _) => {
                walk_layers::<false, false>(g, &ray, pieces, slab, visited, gaussian)
            }
            (Field::Bricks(f), Some(_), _) if self.thin[b] => {
                walk_sheet::<true, true>(g, &ray, pieces, f, visited, thin)
            }
            (Field::Bricks(f), Some(_), _) => {
                walk_sheet::<true, false>(g, &ray, pieces, f, visited, thick)
            }
            (Field::Bricks(f), None, _) => {
                walk_sheet::<false, false>(g, &ray, pieces, f, visited, gaussian)
            }
        };
        if sum == 0.0 {
            return 0.0;
        }
        sum * e0.unwrap_or(1.0) / w
    }

    /// `sum` times the transmittance toward the objective along o + s d over s in
    /// `range` (to the block's exit) at bin b: the medium's exp(−μ L), then the dyes' by
    /// ratio tracking against the bin's majorant when its optical depth is at most
    /// [`RATIO_TRACKING_MAX_DEPTH`], walked exactly otherwise (eq. (24)). `FRESH`: the
    /// first tentative collision takes a further uniform number, not the sampler's
    /// distance dimension (which the diffraction estimator spends on the emitter's depth).
    #[allow(clippy::too_many_arguments)] // the ray's state, kept in registers
    #[inline(always)]
    fn transmitted<const FRESH: bool, S: Dims>(
        &self,
        mut sum: f64,
        o: [f64; 3],
        d: [f64; 3],
        inv: [f64; 3],
        (s1, s_exit): (f64, f64),
        b: usize,
        rng: &mut S,
        visited: &mut u64,
    ) -> f64 {
        let g = &self.scene.grid;
        let stride = self.stride;
        let coef = &self.coef[b * stride..(b + 1) * stride];
        let mu_m = self.mu_m[b];
        let len = s_exit - s1;
        if len <= 0.0 {
            return sum;
        }
        if mu_m > 0.0 {
            sum *= (-mu_m * len).exp();
        }
        // with object media, each voxel's medium less the background's: walked exactly
        let n_media = self.dmu.len() / N_BINS;
        let dmu = self.dmu.get(b * n_media..(b + 1) * n_media).unwrap_or(&[]);
        let maj = self.majorant[b];
        if maj <= 0.0 && dmu.is_empty() {
            return sum;
        }
        if dmu.is_empty() && maj * len <= RATIO_TRACKING_MAX_DEPTH {
            // Ratio tracking: tentative collisions at rate `maj`, each weighting by the
            // null fraction 1 − μ/maj. The first distance −ln(1−u)/maj passes the exit
            // exactly when 1 − u < e^{−maj·len}, which needs no logarithm (the usual case).
            let mut t = s1;
            let mut u = 1.0 - if FRESH { rng.uniform() } else { rng.distance() };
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
                if !dmu.is_empty() && seg.slot != usize::MAX {
                    let m = g.medium_at(seg.slot) as usize;
                    if m != 0 {
                        tau += dmu.get(m).copied().unwrap_or(0.0) * (seg.s_leave - seg.s_enter);
                    }
                }
            }
            sum *= (-tau).exp();
        }
        sum
    }
}

impl ChannelPass<'_> {
    /// Eq. (79) without its constant a² π sin² θ_max / (4π): the emission 4π j at an
    /// emitter drawn at depth z ~ p(z) and lateral offset from the PSF at b = k|z − z_f|,
    /// times the transmittance from it along ω, over p(z) |ω_z|.
    #[inline(never)]
    fn trace_psf<S: Dims>(
        &self,
        cam: &CameraRay<S>,
        psf: &PsfPass<'_>,
        rng: &mut S,
        visited: &mut u64,
    ) -> f64 {
        let exc = self.exc;
        let b = cam.b;
        let Some((z, pdf_z)) = self.depth(cam.q, rng.distance()) else {
            return 0.0;
        };
        let k = psf.k[b];
        let a = match psf.table {
            PsfTables::Matched(t) => {
                t.sample_radius(k * (z - self.z_f).abs(), rng.uniform(), rng.uniform())
            }
            PsfTables::Depth(t) => {
                // eq. (102): depth below the coverslip, signed defocus along the axis
                let d = t.depth_of(z);
                let b = k * (d - t.depth_of(self.z_f));
                let (u_c, u_k) = (rng.uniform(), rng.uniform());
                t.sample_radius(d, k, b, u_c, u_k, rng.uniform(), rng.uniform())
            }
        };
        let rho = a / k;
        let (sin_phi, cos_phi) = (std::f64::consts::TAU * rng.uniform()).sin_cos();
        let r = [cam.q[0] + rho * cos_phi, cam.q[1] + rho * sin_phi, z];
        // the emission at r: its voxel's cell, the sheet's profile and attenuation there
        let g = &self.scene.grid;
        *visited += 1;
        let Some([ix, iy, iz]) = g.voxel_of(r) else {
            return 0.0;
        };
        let Some(cell) = exc.field.cell(ix, iy, iz) else {
            return 0.0;
        };
        if cell.dye == 0 || (z - exc.z_s).abs() > exc.sheet.half_support(r[0]) {
            return 0.0;
        }
        let v = g.voxel_um;
        let face = g.origin_um[0] + ix as f64 * v;
        let d0 = match exc.sheet.propagation {
            Propagation::PlusX => r[0] - face,
            Propagation::MinusX => face + v - r[0],
        };
        let att = cell.att as f64 * (-(cell.mu_ex as f64) * d0.clamp(0.0, v)).exp();
        let irradiance = exc.photons * exc.sheet.irradiance_per_photon(r[0], r[1], z, exc.z_s);
        let em = self.coef[b * self.stride + cell.dye as usize][0] * cell.conc as f64;
        let j = em * att * irradiance;
        if j == 0.0 {
            return 0.0;
        }
        let d = cam.w;
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        let s_exit = self.clip_block(r, cam.inv, all).map_or(0.0, |s| s.1);
        let t = self.transmitted::<true, S>(j, r, d, cam.inv, (0.0, s_exit), b, rng, visited);
        t / (pdf_z * d[2].abs())
    }

    /// The emitter's depth z and its pdf p(z) (docs/physics.md §16): uniform over a uniform
    /// sheet's thickness; for the Gaussian sheet, half a logistic density about z_s of
    /// the profile's standard deviation w/2 at the pixel's x, half uniform over the
    /// support ±3 w_max; for the Bessel sheet, half from its tabulated profile at the
    /// pixel's x, half uniform over its support (§20). `None` where u falls on an end.
    #[inline(always)]
    fn depth(&self, q: [f64; 3], u: f64) -> Option<(f64, f64)> {
        let exc = self.exc;
        let h = exc.half_support;
        if let Some(t) = exc.sheet.bessel() {
            // half from the profile at the pixel's x, half uniform over the support
            let uniform = 1.0 / (2.0 * h);
            // the draw from the profile comes with its pdf; a uniform draw needs it computed
            let (zeta, profile) = if u < 0.5 {
                t.sample(q[0], 2.0 * u)?
            } else {
                let zeta = -h + 2.0 * h * (2.0 * u - 1.0);
                let inside = t.inside(q[0]);
                let p = if inside > 0.0 {
                    t.density(q[0], zeta) / inside
                } else {
                    0.0
                };
                (zeta, p)
            };
            return Some((exc.z_s + zeta, 0.5 * profile + 0.5 * uniform));
        }
        if !exc.sheet.is_gaussian() {
            return (h > 0.0).then(|| (exc.z_s - h + 2.0 * h * u, 1.0 / (2.0 * h)));
        }
        // the logistic of scale s has standard deviation s π/√3
        let s = exc.sheet.w(q[0]) * 3f64.sqrt() / (2.0 * std::f64::consts::PI);
        let z = if u < 0.5 {
            let v = 2.0 * u;
            if v <= 0.0 {
                return None;
            }
            exc.z_s + s * (v / (1.0 - v)).ln()
        } else {
            exc.z_s - h + 2.0 * h * (2.0 * u - 1.0)
        };
        let t = (z - exc.z_s) / s;
        let ch = (0.5 * t).cosh();
        let logistic = 1.0 / (4.0 * s * ch * ch);
        let uniform = if (z - exc.z_s).abs() <= h {
            1.0 / (2.0 * h)
        } else {
            0.0
        };
        Some((z, 0.5 * logistic + 0.5 * uniform))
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
            mu: ray.mu,
        }
    }
}

/// The parts of one piece of the walk through the sheet that do not depend on its cell
/// (the walks of [`super::walk::sheet`] hand each piece to [`SheetPieces::add`]).
pub(super) struct SheetPieces<'t> {
    /// d₀ = d0_at_0 + s · d0_per_s − sv · ix: the distance of o + s ω from the entry face
    /// (for the sheet) of the voxel with x index ix.
    d0_at_0: f64,
    d0_per_s: f64,
    /// ± the voxel size, by the sheet's direction of travel: a voxel's `face` is sv · ix.
    pub(super) sv: f64,
    v: f64,
    kappa: f64,
    coef: &'t [[f64; 2]],
    mu: &'t [f64],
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
    pub(super) fn add<const CHEAP: bool, const THIN: bool>(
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
        let mu_cam = sig * c + self.mu[dye];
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

/// ∫₀ˡ E_bessel(s_a + u) e^{slope·u} du for the Bessel sheet along the piece of o + s d
/// from s_a, of length l: [`Sheet::bessel_piece`] at the piece's midpoint (docs/physics.md,
/// eq. (98)).
///
/// [`Sheet::bessel_piece`]: crate::physics::sheet::Sheet::bessel_piece
#[inline]
fn bessel_segment(
    exc: &Excitation,
    t: &BesselSheet,
    o: [f64; 3],
    d: [f64; 3],
    sa: f64,
    l: f64,
    slope: f64,
) -> f64 {
    let xm = o[0] + (sa + l / 2.0) * d[0];
    let za = o[2] + sa * d[2];
    Sheet::bessel_piece(
        t,
        exc.sheet.height_um,
        exc.photons,
        exc.z_s,
        xm,
        za,
        d[2],
        l,
        slope,
    )
}

/// ∫₀ˡ E_gauss(s_a + u) e^{slope·u} du for the Gaussian sheet along the piece of o + s d
/// from s_a, of length l: [`Sheet::gaussian_piece`] at the piece's start and midpoint
/// (docs/physics.md, eq. (34)).
///
/// [`Sheet::gaussian_piece`]: crate::physics::sheet::Sheet::gaussian_piece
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
    let za = o[2] + sa * d[2];
    exc.sheet
        .gaussian_piece(exc.photons, exc.z_s, xm, za, d[2], l, slope)
}
