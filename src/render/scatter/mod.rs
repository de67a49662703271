//! Multiple scattering of the sheet and of the fluorescence (docs/physics.md §19), added
//! to the camera-side estimator's ballistic image. Sheet photons enter the block with the
//! sheet's profile and random-walk through it ([`walk`]); along every leg the dyes'
//! absorption makes one emission point. From an emission point of a scattered leg the
//! fluorescence goes to the camera unscattered by next-event estimation ([`camera`]): the
//! `scattered_excitation` image. From every emission point the fluorescence random-walks
//! too, and each of its scatterings sends light to the camera: the `scattered_emission`
//! image. The first leg's emission reaching the camera unscattered is the ballistic image
//! the camera pass already computes exactly, so nothing is counted twice.
//!
//! Photon i's random numbers are keyed by (seed, section, channel, side, i); photons are
//! cut into fixed chunks, each walked on one thread in photon order, and the chunks'
//! pixel estimates are added in chunk order: the images do not depend on the threads.

mod camera;
#[cfg(test)]
mod media_tests;
pub mod spread;
#[cfg(test)]
mod step_tests;
pub mod walk;

use super::acquisition::{Control, RenderError};
use super::excitation::Excitation;
use crate::physics::bessel_sheet::BesselEnvelope;
use crate::physics::sheet::{Propagation, Sheet, SheetProfile};
use crate::physics::spectrum::N_BINS;
use crate::physics::transport::phase::uniform_direction;
use crate::physics::units::MOLECULES_PER_UM3_PER_UM;
use crate::rng::{hash_key, AliasTable, SampleStream};
use crate::scene::Scene;
use camera::Camera;
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;
use walk::{Emission, Fate, LegOptics, MediumOptics, Vertex, Walker};

/// Photons per chunk, and chunks walked in parallel before their estimates are merged
/// (what bounds the memory the estimates take).
const CHUNK: u64 = 256;
const BATCH: u64 = 256;

/// Key of the scattering pass's streams, apart from the camera samples'.
const STREAM_TAG: u64 = 0x5ca7_7e12;
/// Key of the PSF offsets of the scattered light's images (eq. (90b)).
const PSF_TAG: u64 = 0x9_5f0f_f5e7;
/// Key of a pivoted sheet's photon directions (eq. (106)), apart from the walks' streams
/// so that a sweep's photons walk with the straight sheet's random numbers.
const PIVOT_TAG: u64 = 0x9_1707_5eed;

/// A sum over photons and the sum of squares of each photon's part: a total with its
/// standard error.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Total {
    pub sum: f64,
    pub sum2: f64,
}

impl Total {
    pub(super) fn add(&mut self, x: f64) {
        self.sum += x;
        self.sum2 += x * x;
    }

    fn merge(&mut self, o: &Total) {
        self.sum += o.sum;
        self.sum2 += o.sum2;
    }

    /// The standard error of the sum over `n` photons, √(n/(n−1) · (Σx² − (Σx)²/n)).
    pub fn standard_error(&self, n: u64) -> f64 {
        if n < 2 {
            return 0.0;
        }
        let n = n as f64;
        ((self.sum2 - self.sum * self.sum / n).max(0.0) * n / (n - 1.0)).sqrt()
    }
}

/// Where the sheet's photons went (docs/physics.md, eq. (92)): injected through the entry
/// face, absorbed by the dyes unscattered and after a scattering, absorbed by the medium,
/// and left through each face of the block, photons with their standard errors.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Budget {
    /// Sheet photons traced.
    pub photons: u64,
    pub injected: Total,
    pub dyes_ballistic: Total,
    pub dyes_scattered: Total,
    pub medium: Total,
    pub escaped: [Total; 6],
    /// Injected minus everything above, photon by photon: zero for the uniform sheet
    /// (up to rounding), zero in expectation for the Gaussian, whose weight follows the
    /// profile's ratio along the first leg (eq. (87)).
    pub unaccounted: Total,
}

impl Budget {
    fn add_photon(&mut self, injected: f64, f: &Fate) {
        self.photons += 1;
        self.injected.add(injected);
        let out = f.dyes_ballistic + f.dyes_scattered + f.medium + f.escaped.iter().sum::<f64>();
        self.unaccounted.add(injected - out);
        self.dyes_ballistic.add(f.dyes_ballistic);
        self.dyes_scattered.add(f.dyes_scattered);
        self.medium.add(f.medium);
        for (t, x) in self.escaped.iter_mut().zip(f.escaped) {
            t.add(x);
        }
    }

    /// Adds another pass's budget (the other side of a two-sided sheet).
    pub fn merge(&mut self, o: &Budget) {
        self.photons += o.photons;
        self.injected.merge(&o.injected);
        self.dyes_ballistic.merge(&o.dyes_ballistic);
        self.dyes_scattered.merge(&o.dyes_scattered);
        self.medium.merge(&o.medium);
        for (t, x) in self.escaped.iter_mut().zip(&o.escaped) {
            t.merge(x);
        }
        self.unaccounted.merge(&o.unaccounted);
    }
}

/// The scattered light of one section, channel and side: the two images (expected
/// photoelectrons per pixel), each pixel's squared error, the photons per bin reaching the
/// film before and after the filter, and the sheet photons' budget.
#[derive(Clone, Debug)]
pub struct Scattered {
    pub excitation: Vec<f64>,
    pub emission: Vec<f64>,
    pub error2: Vec<f64>,
    pub film_unfiltered: Vec<f64>,
    pub film_filtered: Vec<f64>,
    pub budget: Budget,
    /// With [`Pass::tally`] on: the scattered sheet light's fluence in each dye voxel it
    /// reached, F_s (photons/µm², eq. (135)), by grid slot.
    pub fluence: HashMap<usize, f64>,
}

/// What the pass needs of one side's exposure: its sheet, the sheet's position z_s and
/// the photons N_ph entering the block.
#[derive(Clone, Copy, Debug)]
pub struct Source<'a> {
    pub sheet: &'a Sheet,
    pub z_s: f64,
    pub photons: f64,
}

impl<'a> Source<'a> {
    /// The source of the field `exc`.
    pub fn of(exc: &'a Excitation) -> Self {
        Self {
            sheet: &exc.sheet,
            z_s: exc.z_s,
            photons: exc.photons,
        }
    }
}

/// What a pass computes: the images with or without the scattered fluence's tally, or
/// only the tally (what a resumed job's replayed exposures need; the sheet photons walk
/// with the same random numbers, their fluorescence not walked).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tally {
    Off,
    Also,
    Only,
}

/// One camera estimate of a chunk: pixel, wavelength bin, image (0: scattered excitation,
/// 1: scattered emission) and photons.
#[derive(Clone, Copy, Debug)]
struct Splat {
    pixel: u32,
    bin: u16,
    image: u8,
    photons: f64,
}

/// Everything fixed for one section, channel and side.
struct Pass<'a> {
    scene: &'a Scene,
    exc: Source<'a>,
    tally: Tally,
    key: u64,
    /// Each sheet photon's weight.
    w0: f64,
    /// The sheet's y band inside the block.
    band: (f64, f64),
    /// The Gaussian's widest radius over the block (the launch profile's), µm.
    w_max: f64,
    /// The Bessel sheet's launch density over ζ (eq. (105)).
    envelope: Option<BesselEnvelope>,
    ex: LegOptics<'a>,
    phi: &'a [f64],
    /// Per bin: μ_a, μ_s, and σ_d · 602.214 for each dye at [b · dyes + d].
    mu_a: Vec<f64>,
    mu_s: Vec<f64>,
    sigma_em: &'a [f64],
    /// Per bin, the objects' own media (docs/physics.md §23) at [b · media + m − 1].
    media_em: Vec<MediumOptics>,
    emission: Vec<Option<AliasTable>>,
    camera: Camera<'a>,
    /// With index steps inside the block (docs/physics.md §24): each medium index's n.
    steps: Option<&'a [f64]>,
}

/// The multiple-scattering pass of channel c in section k for the side whose field is
/// `exc`, with the scene's [`Scene::scattering_photons`] photons (none without).
pub fn scatter(
    scene: &Scene,
    k: usize,
    c: usize,
    exc: &Excitation,
    ctl: &Control,
) -> Result<Scattered, RenderError> {
    scatter_from(scene, k, c, Source::of(exc), Tally::Off, ctl)
}

/// [`scatter`] for the side `exc` lights, before its field is built, with the scattered
/// fluence's tally as `tally` asks.
pub fn scatter_from(
    scene: &Scene,
    k: usize,
    c: usize,
    exc: Source<'_>,
    tally: Tally,
    ctl: &Control,
) -> Result<Scattered, RenderError> {
    let ch = &scene.channels[c];
    let g = &scene.grid;
    let m = &scene.medium;
    let nd = scene.dyes.len();
    let sigma_ex: Vec<f64> = scene
        .dyes
        .iter()
        .map(|d| d.sigma(ch.lambda_ex_nm) * MOLECULES_PER_UM3_PER_UM)
        .collect();
    let phi: Vec<f64> = scene.dyes.iter().map(|d| d.phi).collect();
    let mut sigma_em = vec![0.0; N_BINS * nd];
    for (d, dye) in scene.dyes.iter().enumerate() {
        let s = dye.sigma_spectrum();
        for b in 0..N_BINS {
            sigma_em[b * nd + d] = s.bin(b) * MOLECULES_PER_UM3_PER_UM;
        }
    }
    let optics_at = |b: Option<usize>| -> Vec<MediumOptics> {
        let at =
            |s: &crate::physics::spectrum::Spectrum| b.map_or(s.at(ch.lambda_ex_nm), |b| s.bin(b));
        let media = scene.media.iter();
        media
            .map(|m| MediumOptics {
                mu_a: at(&m.mu_a),
                mu_s: at(&m.mu_s),
                g: m.anisotropy,
            })
            .collect()
    };
    let media_ex = optics_at(None);
    let media_em: Vec<MediumOptics> = (0..N_BINS).flat_map(|b| optics_at(Some(b))).collect();
    let (lo, hi) = (g.origin_um, g.max_um());
    let sheet_band = exc.sheet.y_band();
    let band = (sheet_band.0.max(lo[1]), sheet_band.1.min(hi[1]));
    let photons = scene.scattering_photons.unwrap_or(0);
    let w_max = exc.sheet.w(lo[0]).max(exc.sheet.w(hi[0]));
    let steps = scene.refractive_indices();
    let pass = Pass {
        scene,
        exc,
        tally,
        key: hash_key(&[
            scene.seed,
            k as u64,
            c as u64,
            (exc.sheet.propagation == Propagation::MinusX) as u64,
            STREAM_TAG,
        ]),
        w0: if photons > 0 && band.1 > band.0 {
            exc.photons * (band.1 - band.0) / exc.sheet.height_um / photons as f64
        } else {
            0.0
        },
        band,
        w_max,
        envelope: exc.sheet.bessel().map(|t| t.envelope()),
        ex: LegOptics {
            mu_a: m.mu_a.at(ch.lambda_ex_nm),
            mu_s: m.mu_s.at(ch.lambda_ex_nm),
            g: m.anisotropy,
            sigma_per_um: &sigma_ex,
            media: &media_ex,
        },
        phi: &phi,
        mu_a: m.mu_a.values().to_vec(),
        mu_s: m.mu_s.values().to_vec(),
        sigma_em: &sigma_em,
        media_em,
        emission: scene
            .dyes
            .iter()
            .map(|d| AliasTable::new(d.emission.values()))
            .collect(),
        camera: Camera::new(
            &scene.objective,
            scene.focal_z(k),
            scene.psf.as_deref(),
            hash_key(&[scene.seed, k as u64, c as u64, PSF_TAG]),
        )
        .with_faces(scene.faces)
        .with_steps(steps.as_deref()),
        steps: steps.as_deref(),
    };
    let _span = tracing::debug_span!("scatter", k, channel = %ch.name, photons).entered();
    let fq: Vec<f64> = (0..N_BINS)
        .map(|b| ch.transmission.bin(b) * scene.qe.bin(b))
        .collect();
    let n_pix = pass.camera.pixels();
    let mut out = Scattered {
        excitation: vec![0.0; n_pix],
        emission: vec![0.0; n_pix],
        error2: vec![0.0; n_pix],
        film_unfiltered: vec![0.0; N_BINS],
        film_filtered: vec![0.0; N_BINS],
        budget: Budget::default(),
        fluence: HashMap::new(),
    };
    if pass.w0 == 0.0 {
        return Ok(out);
    }
    let chunks = photons.div_ceil(CHUNK);
    let mut first = 0;
    while first < chunks {
        if ctl.is_cancelled() {
            return Err(RenderError::Cancelled);
        }
        let last = (first + BATCH).min(chunks);
        let parts: Vec<Chunk> = (first..last)
            .into_par_iter()
            .map(|i| pass.chunk(i * CHUNK, ((i + 1) * CHUNK).min(photons)))
            .collect();
        // in chunk order: each voxel's sum is added in the same order for any threads
        for (splats, budget, tally) in parts {
            out.budget.merge(&budget);
            for (slot, t) in tally {
                *out.fluence.entry(slot).or_default() += t;
            }
            for s in splats {
                let b = s.bin as usize;
                let e = s.photons * fq[b];
                let image = if s.image == 0 {
                    &mut out.excitation
                } else {
                    &mut out.emission
                };
                image[s.pixel as usize] += e;
                out.error2[s.pixel as usize] += e * e;
                out.film_unfiltered[b] += s.photons;
                out.film_filtered[b] += s.photons * ch.transmission.bin(b);
            }
        }
        first = last;
    }
    // track length per voxel over its volume: the fluence (eq. (135))
    let v3 = g.voxel_um.powi(3);
    for f in out.fluence.values_mut() {
        *f /= v3;
    }
    Ok(out)
}

/// A chunk's camera estimates, budget and track lengths per dye voxel.
type Chunk = (Vec<Splat>, Budget, HashMap<usize, f64>);

impl Pass<'_> {
    /// Photons i0..i1, in order: their camera estimates and budget.
    fn chunk(&self, i0: u64, i1: u64) -> Chunk {
        let g = &self.scene.grid;
        let faces = self.scene.faces;
        let mut sheet_walker = Walker::new(g, self.phi)
            .with_faces(faces)
            .with_steps(self.steps)
            .with_tally(self.tally != Tally::Off);
        let mut light_walker = Walker::new(g, &[]).with_faces(faces).with_steps(self.steps);
        let (mut emissions, mut vertices) = (Vec::new(), Vec::new());
        let mut light_vertices = Vec::new();
        let mut splats = Vec::new();
        let mut budget = Budget::default();
        for i in i0..i1 {
            let mut st = SampleStream::new(self.key, i);
            emissions.clear();
            vertices.clear();
            let Some((pos, dir, w, ratio)) = self.launch(i, &mut st) else {
                budget.add_photon(0.0, &Fate::default());
                continue;
            };
            let injected = w * ratio(pos.x);
            let fate = sheet_walker.walk(
                &self.ex,
                pos,
                dir,
                w,
                &ratio,
                &mut st,
                &mut emissions,
                &mut vertices,
            );
            budget.add_photon(injected, &fate);
            if self.tally == Tally::Only {
                continue;
            }
            for e in &emissions {
                self.fluoresce(
                    e,
                    &mut light_walker,
                    &mut st,
                    &mut light_vertices,
                    &mut splats,
                );
            }
        }
        (splats, budget, sheet_walker.take_tally())
    }

    /// A sheet photon's entry point on the block's surface, its direction, its weight, and
    /// the ratio of the sheet's profile at x to the launch profile at the photon's height
    /// (eqs. (87), (105)): y uniform in the band, z from the profile (the Gaussian at its
    /// widest radius over the block, the Bessel sheet from its envelope); a pivoted sheet's
    /// direction uniform over the sweep (eq. (106)), drawn from photon i's own stream of
    /// directions. `None` for a photon whose z misses the block.
    #[allow(clippy::type_complexity)]
    fn launch(
        &self,
        i: u64,
        st: &mut SampleStream,
    ) -> Option<(DVec3, DVec3, f64, Box<dyn Fn(f64) -> f64>)> {
        let g = &self.scene.grid;
        let (lo, hi) = (g.origin_um, g.max_um());
        let sheet = self.exc.sheet;
        let u_y = st.uniform();
        let y = self.band.0 + u_y * (self.band.1 - self.band.0);
        let (zeta, ratio): (f64, Box<dyn Fn(f64) -> f64>) = match &sheet.profile {
            SheetProfile::Bessel(table) => {
                let env = self.envelope.as_ref()?;
                let zeta = env.sample(st.uniform());
                let q = env.density(zeta);
                // q is 0 past the support and never NaN (a finite table)
                if q <= 0.0 {
                    return None;
                }
                let table = table.clone();
                (zeta, Box::new(move |x| table.density(x, zeta) / q))
            }
            SheetProfile::Uniform { thickness_um } => {
                ((st.uniform() - 0.5) * thickness_um, Box::new(|_| 1.0))
            }
            SheetProfile::Gaussian { .. } => {
                // Box–Muller: a normal of standard deviation w_max / 2, the profile
                // exp(−2ζ²/w²) at w = w_max
                let (u1, u2) = (st.uniform(), st.uniform());
                let n = (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                let zeta = 0.5 * self.w_max * n;
                let w_max = self.w_max;
                let sheet = sheet.clone();
                (
                    zeta,
                    Box::new(move |x| {
                        let w = sheet.w(x);
                        w_max / w
                            * (-2.0 * zeta * zeta * (1.0 / (w * w) - 1.0 / (w_max * w_max))).exp()
                    }),
                )
            }
        };
        let z = self.exc.z_s + zeta;
        if !(z >= lo[2] && z < hi[2]) {
            return None;
        }
        let (x, dx) = match sheet.propagation {
            Propagation::PlusX => (lo[0], 1.0),
            Propagation::MinusX => (hi[0], -1.0),
        };
        if sheet.pivot_rad > 0.0 {
            return Some(self.swept(i, u_y, x, dx, z, ratio));
        }
        Some((
            DVec3::new(x, y, z),
            DVec3::new(dx, 0.0, 0.0),
            self.w0,
            ratio,
        ))
    }

    /// A pivoted sheet's photon (eq. (106)): θ uniform over ±θ_p, its line's height y₀ at
    /// the entry face uniform over the lines that cross the band inside the block (those
    /// entering through a side included: they start where they cross it), its weight
    /// cos θ (b + L |tan θ|) / b times the straight sheet's (b the band's width, L the
    /// block's length), so that every swept direction carries the straight sheet's
    /// irradiance across each x plane; the profile's ratio is 0 where the line is outside
    /// the sheet's height band.
    #[allow(clippy::type_complexity)]
    fn swept(
        &self,
        i: u64,
        u_y: f64,
        x: f64,
        dx: f64,
        z: f64,
        profile: Box<dyn Fn(f64) -> f64>,
    ) -> (DVec3, DVec3, f64, Box<dyn Fn(f64) -> f64>) {
        let g = &self.scene.grid;
        let (lo, hi) = (g.origin_um, g.max_um());
        let theta_p = self.exc.sheet.pivot_rad;
        let u = SampleStream::new(hash_key(&[self.key, PIVOT_TAG]), i).uniform();
        let theta = theta_p * (2.0 * u - 1.0);
        let (sin, cos) = theta.sin_cos();
        let t = sin / cos;
        let length = hi[0] - lo[0];
        let b = self.band.1 - self.band.0;
        let y0 = self.band.0 - length * t.max(0.0) + u_y * (b + length * t.abs());
        // along the line from the entry face to where it enters the block's y range
        let along = if y0 < lo[1] {
            (lo[1] - y0) / t
        } else if y0 > hi[1] {
            (hi[1] - y0) / t
        } else {
            0.0
        };
        let pos = DVec3::new(x + dx * along, (y0 + along * t).clamp(lo[1], hi[1]), z);
        let dir = DVec3::new(dx * cos, sin, 0.0);
        let w = self.w0 * cos * (b + length * t.abs()) / b;
        // the sheet's own band (not cut to the block), with a margin for the rounding of
        // a leg that ends on a side of the block
        let band = self.exc.sheet.y_band();
        let margin = 1e-9 * (1.0 + band.0.abs().max(band.1.abs()));
        let (px, slope) = (pos.x, t * dx);
        let ratio = Box::new(move |xq: f64| {
            let yq = pos.y + (xq - px) * slope;
            if yq >= band.0 - margin && yq <= band.1 + margin {
                profile(xq)
            } else {
                0.0
            }
        });
        (pos, dir, w, ratio)
    }

    /// The fluorescence of one emission point: its wavelength from the dye's emission, to
    /// the camera unscattered if the excitation was scattered (the ballistic image holds
    /// the rest), and its own walk, each scattering sending light to the camera.
    fn fluoresce(
        &self,
        e: &Emission,
        walker: &mut Walker<'_>,
        st: &mut SampleStream,
        vertices: &mut Vec<Vertex>,
        splats: &mut Vec<Splat>,
    ) {
        let Some(em) = &self.emission[e.dye] else {
            return;
        };
        let b = em.sample(st.uniform());
        let nd = self.scene.dyes.len();
        let nm = self.scene.media.len();
        let op = LegOptics {
            mu_a: self.mu_a[b],
            mu_s: self.mu_s[b],
            g: self.ex.g,
            sigma_per_um: &self.sigma_em[b * nd..(b + 1) * nd],
            media: &self.media_em[b * nm..(b + 1) * nm],
        };
        let g = &self.scene.grid;
        let isotropic = 1.0 / (4.0 * std::f64::consts::PI);
        if e.leg > 0 {
            if let Some(h) = self
                .camera
                .estimate(g, &op, e.pos, e.photons, b, |_| isotropic, st)
            {
                splats.push(Splat {
                    pixel: h.pixel,
                    bin: b as u16,
                    image: 0,
                    photons: h.photons,
                });
            }
        }
        if !op.scatters() {
            return;
        }
        let (u, v) = (st.uniform(), st.uniform());
        let dir = uniform_direction(u, v);
        vertices.clear();
        let mut no_emission = Vec::new();
        walker.walk(
            &op,
            e.pos,
            dir,
            e.photons,
            &|_| 1.0,
            st,
            &mut no_emission,
            vertices,
        );
        for vx in vertices.iter() {
            for h in self
                .camera
                .estimate_scattering(g, &op, vx, b, st)
                .into_iter()
                .flatten()
            {
                splats.push(Splat {
                    pixel: h.pixel,
                    bin: b as u16,
                    image: 1,
                    photons: h.photons,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::walk::LegOptics;
    use super::*;
    use serde_json::json;

    fn block(medium: serde_json::Value, profile: &str) -> Scene {
        block_with(
            medium,
            json!({ "profile": profile, "thickness_um": 6 }),
            20_000,
        )
    }

    /// The box of [`block`] under `sheet`, `photons` sheet photons.
    fn block_with(medium: serde_json::Value, sheet: serde_json::Value, photons: u64) -> Scene {
        crate::scene::from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [60, 60, 60], "medium": medium,
                          "objects": [{ "type": "box", "center_um": [5, 0, 0], "size_um": [30, 30, 30],
                                        "dye": "EGFP", "concentration_uM": 50 }] },
            "sheet": sheet,
            "objective": { "na": 0.8, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [200, 200] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] },
            "sampling": { "samples_per_pixel": 1, "scattering_photons": photons }
        }))
    }

    /// The sheets of the budget tests: the straight ones, a Bessel sheet, and swept ones
    /// (eqs. (105), (106)), with whether each photon's parts add up to its weight exactly.
    fn sheets() -> Vec<(&'static str, serde_json::Value, bool)> {
        vec![
            (
                "uniform",
                json!({ "profile": "uniform", "thickness_um": 6 }),
                true,
            ),
            (
                "gaussian",
                json!({ "profile": "gaussian", "thickness_um": 6 }),
                false,
            ),
            (
                "bessel",
                json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3 }),
                false,
            ),
            (
                "uniform ±10°",
                json!({ "profile": "uniform", "thickness_um": 6, "pivot_deg": 10 }),
                true,
            ),
            (
                "gaussian ±15° from +x",
                json!({ "profile": "gaussian", "thickness_um": 6, "pivot_deg": 15, "from": "+x" }),
                false,
            ),
            (
                "bessel ±10°",
                json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3, "pivot_deg": 10 }),
                false,
            ),
        ]
    }

    /// |a − b| within 4 combined standard errors.
    fn agree(a: &Total, b: &Total, n: u64) -> (f64, f64) {
        let se = (a.standard_error(n).powi(2) + b.standard_error(n).powi(2)).sqrt();
        ((a.sum - b.sum).abs(), 4.0 * se)
    }

    #[test]
    fn next_event_estimates_equal_the_escapes_they_predict() {
        // light from a point in a scattering, absorbing block: what next-event estimation
        // sends to the sensor (unscattered, and from each scattering) has the expectation
        // of the photons that leave the block inside the cone and land on the sensor
        let scene = block(
            json!({ "scattering_per_um": 0.04, "absorption_per_um": 0.002,
                                  "anisotropy": 0.8 }),
            "uniform",
        );
        next_event_estimates_match_escapes(&scene, &op_of_block(&[]), None, &mut |_| {});
    }

    #[test]
    fn through_refracting_faces_next_event_estimates_equal_the_escapes_they_predict() {
        // the same through faces between a block of n 1.45 and air (a dry objective): the
        // estimates refract out through the face each direction meets, transmitted 1 − R
        // (eqs. (122)–(123)), and the walk reflects at the faces; escapes whose last leg
        // began at a reflection are the mirror paths estimation leaves out (§22)
        let scene = block(
            json!({ "scattering_per_um": 0.04, "absorption_per_um": 0.002,
                    "anisotropy": 0.8, "refractive_index": 1.45 }),
            "uniform",
        );
        let faces = crate::physics::boundary::Faces::between(1.45, 1.0);
        next_event_estimates_match_escapes(&scene, &op_of_block(&[]), faces, &mut |_| {});
    }

    /// The optics of [`block`]'s medium at the test's one bin, with the objects' own
    /// `media`: the box's dye absorbs the light too (μ 0.015 /µm at its 50 µM), in the walk
    /// and in the estimates' transmittance alike.
    pub(super) fn op_of_block(media: &[walk::MediumOptics]) -> LegOptics<'_> {
        LegOptics {
            mu_a: 0.002,
            mu_s: 0.04,
            g: 0.8,
            sigma_per_um: &[3e-4],
            media,
        }
    }

    /// Light from a point at (4, −3, 2) µm in `scene`'s block with the optics `op`, through
    /// `faces` where given, 2 × 10⁵ photons: what next-event estimation sends to the sensor
    /// (unscattered, and from each scattering, every one of which `on_vertex` also sees)
    /// against the photons that leave the block inside the cone and land on the sensor,
    /// within 4 combined standard errors; through the scene's index steps where it has
    /// them.
    pub(super) fn next_event_estimates_match_escapes(
        scene: &Scene,
        op: &LegOptics,
        faces: Option<crate::physics::boundary::Faces>,
        on_vertex: &mut dyn FnMut(&Vertex),
    ) {
        let g = &scene.grid;
        let mut objective = scene.objective;
        if let Some(f) = faces {
            objective.immersion_index = f.n_outside;
        }
        // through the scene's index steps where it has them (docs/physics.md §24)
        let steps = scene.refractive_indices();
        let cam = Camera::new(&objective, 3.0, None, 0)
            .with_faces(faces)
            .with_steps(steps.as_deref());
        let mut walker = Walker::new(g, &[])
            .with_faces(faces)
            .with_steps(steps.as_deref());
        let (mut em, mut vertices) = (Vec::new(), Vec::new());
        let [mut nee_direct, mut nee_scattered, mut direct, mut scattered] = [Total::default(); 4];
        let n = 200_000;
        let two_pi = 2.0 * std::f64::consts::PI;
        for i in 0..n {
            let mut st = SampleStream::new(99, i);
            let pos = DVec3::new(4.0, -3.0, 2.0);
            let c = 1.0 - 2.0 * st.uniform();
            let (sp, cp) = (two_pi * st.uniform()).sin_cos();
            let s = (1.0 - c * c).sqrt();
            let dir = DVec3::new(s * cp, s * sp, c);
            let hit = |h: Option<camera::Hit>| h.map_or(0.0, |h| h.photons);
            let iso = 1.0 / (2.0 * two_pi);
            nee_direct.add(hit(cam.estimate(g, op, pos, 1.0, 0, |_| iso, &mut st)));
            vertices.clear();
            let fate = walker.walk(op, pos, dir, 1.0, &|_| 1.0, &mut st, &mut em, &mut vertices);
            let mut sum = 0.0;
            for v in &vertices {
                on_vertex(v);
                for h in cam.estimate_scattering(g, op, v, 0, &mut st) {
                    sum += hit(h);
                }
            }
            nee_scattered.add(sum);
            // where it left, outside: refracted through its face
            let outside = |(p, d): (DVec3, DVec3)| match faces {
                None => Some((p, d)),
                Some(f) => {
                    let face = walk::exit(p - d * 1e-9, d, g.origin_um, g.max_um()).1;
                    f.leave(d, face).map(|(out, _)| (p, out))
                }
            };
            let landed = fate
                .exit
                .filter(|_| !fate.left_after_reflection)
                .and_then(outside)
                .filter(|(p, d)| cam.pixel_of(*p, *d).is_some())
                .map_or(0.0, |_| fate.escaped.iter().sum::<f64>());
            if vertices.is_empty() {
                direct.add(landed);
                scattered.add(0.0);
            } else {
                direct.add(0.0);
                scattered.add(landed);
            }
        }
        for (a, b, what) in [
            (&nee_direct, &direct, "unscattered"),
            (&nee_scattered, &scattered, "scattered"),
        ] {
            let (d, tol) = agree(a, b, n);
            assert!(
                b.sum > 0.01 * n as f64,
                "{what}: too few escapes to compare: {b:?}"
            );
            assert!(
                d <= tol,
                "{what}: next-event {} vs escapes {} (4 SE = {tol})",
                a.sum,
                b.sum
            );
        }
    }

    #[test]
    fn with_a_diffraction_psf_light_lands_as_the_psf_spreads_it() {
        // eq. (90b): a point's light reaches the pixels in the shares of the PSF integrated
        // over each pixel, in focus and 1.5 µm from it (within the table's reach)
        let scene = crate::scene::from_test_json(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [20, 20, 20],
                          "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [4, 4, 4],
                                        "dye": "EGFP", "concentration_uM": 1 }] },
            "sheet": { "profile": "uniform", "thickness_um": 6 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 2.0,
                           "pixels": [41, 41], "psf": "scalar" },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] },
            "sampling": { "samples_per_pixel": 1 }
        }));
        let table = scene.psf.as_deref().expect("a scalar job has a PSF table");
        let o = &scene.objective;
        let cam = Camera::new(o, 0.0, Some(table), 5);
        let op = LegOptics {
            mu_a: 0.0,
            mu_s: 0.0,
            g: 0.0,
            sigma_per_um: &[0.0],
            media: &[],
        };
        let bin = 160; // 510 nm
        let k = crate::physics::psf::wavenumbers(o.immersion_index)[bin];
        let eta = (1.0 - o.theta_max().cos()) / 2.0;
        let centre = o.pixel_center(20, 20);
        let a = o.pixel_um();
        for dz in [0.0, -1.5] {
            let pos = DVec3::new(centre[0], centre[1], dz);
            // the 3×3 pixels about the point: the table's density integrated over them
            let sub = 24;
            let mut expected = 0.0;
            for i in 0..3 * sub {
                for j in 0..3 * sub {
                    let x = (i as f64 + 0.5) / sub as f64 * a - 1.5 * a;
                    let y = (j as f64 + 0.5) / sub as f64 * a - 1.5 * a;
                    let rho = (x * x + y * y).sqrt();
                    expected += table.density(k * rho, k * dz.abs()) * (k * a / sub as f64).powi(2);
                }
            }
            expected /= eta;
            let n = 100_000;
            let mut near = 0u32;
            for i in 0..n {
                let mut st = SampleStream::new(7, i);
                if let Some(h) = cam.estimate(&scene.grid, &op, pos, 1.0, bin, |_| 0.25, &mut st) {
                    let (row, col) = (h.pixel / o.width, h.pixel % o.width);
                    if row.abs_diff(20) <= 1 && col.abs_diff(20) <= 1 {
                        near += 1;
                    }
                }
            }
            let p = near as f64 / n as f64;
            let se = (expected * (1.0 - expected) / n as f64).sqrt();
            assert!(
                (p - expected).abs() <= 4.0 * se,
                "Δz {dz}: {p} of the light in the 3×3 pixels against the table's {expected} (SE {se})"
            );
        }
    }

    #[test]
    fn sheet_photons_are_all_accounted_for() {
        let ctl = Control::default();
        for (profile, sheet, exact) in sheets() {
            let scene = block_with(
                json!({ "scattering_per_um": 0.03, "absorption_per_um": 0.001 }),
                sheet,
                20_000,
            );
            let ch = &scene.channels[0];
            let exc = Excitation::compute(&scene, ch, 0.0);
            let b = scatter(&scene, 0, 0, &exc, &ctl).unwrap().budget;
            let n = b.photons;
            assert_eq!(n, 20_000);
            let inj = b.injected.sum;
            // the whole sheet enters the block: N_ph within the sheet's support; a swept
            // sheet's lines carry cos θ of it across the entry face and as much again as
            // L |tan θ| / b through the sides (eq. (106)), on average over the sweep
            // N_ph (sin θ_p + (1 − cos θ_p) L / b) / θ_p
            let tp = exc.sheet.pivot_rad;
            let want = if tp > 0.0 {
                1e12 * (tp.sin() + (1.0 - tp.cos()) * 60.0 / 60.0) / tp
            } else {
                1e12
            };
            assert!(
                (inj / want - 1.0).abs() < 1e-2,
                "{profile}: injected {inj} of {want}"
            );
            let u = b.unaccounted;
            if exact {
                assert!(u.sum.abs() < 1e-9 * inj, "{profile}: {u:?}");
            } else {
                assert!(
                    u.sum.abs() <= 4.0 * u.standard_error(n),
                    "{profile}: {u:?} of {inj}"
                );
            }
            // the unscattered leg's dye absorption estimates the field's exactly computed
            // one (eq. (18); no saturation without an exposure time); a swept sheet's field
            // takes the sweep's mean transmittance by the midpoint rule (eq. (84)), whose
            // error (2 × 10⁻⁵) is far inside the estimate's 4 SE
            let phi = scene.dyes[0].phi;
            let mc = b.dyes_ballistic.sum * phi;
            let se = b.dyes_ballistic.standard_error(n) * phi;
            let exact = exc.emitted_total();
            assert!(
                (mc - exact).abs() <= 4.0 * se && se < 0.03 * exact,
                "{profile}: sheet photons {mc} ± {se} vs the field's {exact}"
            );
        }
    }

    #[test]
    fn the_images_do_not_depend_on_the_threads() {
        for sheet in [
            json!({ "profile": "gaussian", "thickness_um": 6 }),
            json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3, "pivot_deg": 10 }),
        ] {
            let scene = block_with(json!({ "scattering_per_um": 0.03 }), sheet, 20_000);
            let exc = Excitation::compute(&scene, &scene.channels[0], 0.0);
            let run = |threads| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| scatter(&scene, 0, 0, &exc, &Control::default()).unwrap())
            };
            let (a, b) = (run(1), run(3));
            assert!(a.emission.iter().sum::<f64>() > 0.0 && a.excitation.iter().sum::<f64>() > 0.0);
            assert_eq!(a.excitation, b.excitation);
            assert_eq!(a.emission, b.emission);
            assert_eq!(a.budget, b.budget);
        }
    }

    #[test]
    fn a_sweep_of_a_ten_thousandth_of_a_degree_scatters_as_the_straight_sheet() {
        // the sweep's directions come from their own streams, so its photons walk with the
        // straight sheet's random numbers, tilted by at most 1.7 × 10⁻⁶ rad: the scattered
        // images and the budget agree within the Monte Carlo error of either (4 SE)
        let medium = json!({ "scattering_per_um": 0.03, "absorption_per_um": 0.001 });
        let run = |pivot: Option<f64>| {
            let mut sheet = json!({ "profile": "gaussian", "thickness_um": 6 });
            if let Some(p) = pivot {
                sheet["pivot_deg"] = json!(p);
            }
            let scene = block_with(medium.clone(), sheet, 20_000);
            let exc = Excitation::compute(&scene, &scene.channels[0], 0.0);
            scatter(&scene, 0, 0, &exc, &Control::default()).unwrap()
        };
        let (straight, swept) = (run(None), run(Some(1e-4)));
        let n = straight.budget.photons;
        for (a, b, what) in [
            (
                &straight.budget.dyes_scattered,
                &swept.budget.dyes_scattered,
                "dyes scattered",
            ),
            (&straight.budget.medium, &swept.budget.medium, "medium"),
            (
                &straight.budget.escaped[1],
                &swept.budget.escaped[1],
                "escaped +x",
            ),
        ] {
            let se = a.standard_error(n);
            assert!(
                a.sum > 0.0 && (a.sum - b.sum).abs() <= 4.0 * se,
                "{what}: {a:?} vs {b:?}"
            );
        }
        for (a, b, what) in [
            (
                &straight.excitation,
                &swept.excitation,
                "scattered excitation",
            ),
            (&straight.emission, &swept.emission, "scattered emission"),
        ] {
            let (sa, sb) = (a.iter().sum::<f64>(), b.iter().sum::<f64>());
            let se = straight.error2.iter().sum::<f64>().sqrt();
            assert!(
                sa > 0.0 && (sa - sb).abs() <= 4.0 * se,
                "{what}: {sa} vs {sb} (SE {se})"
            );
            let peak = a.iter().fold(0.0f64, |m, v| m.max(*v));
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-3 * peak,
                "{what}: a pixel differs by {worst} of {peak}"
            );
        }
    }
}
