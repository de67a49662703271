//! The acquisition loop: for each section of the stack and each channel, the excitation
//! field, the camera pass over the film's tiles (in parallel with rayon), the label image and
//! the spectra. One loop serves the CLI and the service: results go to a sink, progress to
//! shared counters, and a cancellation flag is checked between tiles.

use super::excitation::Excitation;
use super::film::{render_tile, tiles, TileResult};
use super::integrator::ChannelPass;
use crate::physics::noise;
use crate::physics::spectrum::N_BINS;
use crate::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use thiserror::Error;

/// Fluorescence lifetime assumed by the saturation warning, s (GFP-like: about 3 ns).
pub const LIFETIME_S: f64 = 3e-9;

/// Why a render stopped.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum RenderError {
    #[error("cancelled")]
    Cancelled,
    #[error("section {0} does not exist (the stack has {1})")]
    NoSuchSection(usize, usize),
    #[error("the sink refused section {section}: {message}")]
    Sink { section: usize, message: String },
}

/// Progress counters, shared with whoever watches the render.
#[derive(Debug, Default)]
pub struct Progress {
    pub samples_done: AtomicU64,
    pub samples_total: AtomicU64,
    pub sections_done: AtomicUsize,
    pub sections_total: AtomicUsize,
}

impl Progress {
    /// Fraction of samples rendered, 0..1.
    pub fn fraction(&self) -> f64 {
        let t = self.samples_total.load(Ordering::Relaxed);
        if t == 0 {
            0.0
        } else {
            self.samples_done.load(Ordering::Relaxed) as f64 / t as f64
        }
    }
}

/// What a running render is steered by.
#[derive(Clone, Debug, Default)]
pub struct Control {
    pub cancel: Arc<AtomicBool>,
    pub progress: Arc<Progress>,
}

impl Control {
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Spectra of one section and channel on the 350–800 nm grid, photons per nm.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionSpectra {
    /// Emitted by the scene into 4π (from the model, not sampled).
    pub emitted: Vec<f64>,
    /// Reaching the film before the emission filter (estimated).
    pub film_unfiltered: Vec<f64>,
    /// Reaching the film after the emission filter (estimated).
    pub film_filtered: Vec<f64>,
}

impl SectionSpectra {
    pub fn zero() -> Self {
        Self {
            emitted: vec![0.0; N_BINS],
            film_unfiltered: vec![0.0; N_BINS],
            film_filtered: vec![0.0; N_BINS],
        }
    }

    /// Adds another section's spectra bin by bin.
    pub fn add(&mut self, o: &SectionSpectra) {
        for (a, b) in [
            (&mut self.emitted, &o.emitted),
            (&mut self.film_unfiltered, &o.film_unfiltered),
            (&mut self.film_filtered, &o.film_filtered),
        ] {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
    }
}

/// One channel of a rendered section.
#[derive(Clone, Debug)]
pub struct ChannelImage {
    pub name: String,
    /// Expected photoelectrons per pixel, row-major (row 0 at the largest y).
    pub expected_e: Vec<f32>,
    /// Camera counts (ADU) when the job has a noise model.
    pub counts: Option<Vec<f32>>,
    pub spectra: SectionSpectra,
    pub emitted_photons: f64,
    pub detected_photoelectrons: f64,
    pub samples: u64,
    /// Voxels the samples looked at (segments walked plus transmittance look-ups).
    pub voxels_visited: u64,
    pub seconds: f64,
    /// Photons absorbed per molecule over the exposure at the brightest voxel.
    pub max_absorbed_per_molecule: f64,
    pub warnings: Vec<String>,
}

/// One rendered section.
#[derive(Clone, Debug)]
pub struct SectionResult {
    pub index: usize,
    pub z_um: f64,
    pub focal_z_um: f64,
    pub width: u32,
    pub height: u32,
    pub channels: Vec<ChannelImage>,
    /// Ground-truth label at the focal plane under each pixel's centre.
    pub label: Vec<u32>,
    pub seconds: f64,
}

/// Samples a section of the scene costs.
pub fn samples_per_section(scene: &Scene) -> u64 {
    scene.objective.width as u64
        * scene.objective.height as u64
        * scene.samples_per_pixel as u64
        * scene.channels.len() as u64
}

/// Renders section `k` of the stack.
pub fn render_section(
    scene: &Scene,
    k: usize,
    ctl: &Control,
) -> Result<SectionResult, RenderError> {
    let n = scene.sections_z.len();
    if k >= n {
        return Err(RenderError::NoSuchSection(k, n));
    }
    let z_s = scene.sections_z[k];
    let z_f = scene.focal_z(k);
    let span = tracing::info_span!("section", k, z_um = z_s);
    let _e = span.enter();
    let t0 = Instant::now();
    let o = &scene.objective;
    let (w, h) = (o.width, o.height);
    let spp = scene.samples_per_pixel;
    let tile_list = tiles(w, h);
    let mut channels = Vec::new();
    for (c, ch) in scene.channels.iter().enumerate() {
        let tc = Instant::now();
        let exc = Excitation::compute(scene, ch, z_s);
        tracing::debug!(
            channel = %ch.name,
            layout = ?exc.field.layout(),
            field_mib = exc.field.memory_bytes() as f64 / (1u64 << 20) as f64,
            seconds = tc.elapsed().as_secs_f64(),
            "excitation field built"
        );
        let pass = ChannelPass::new(scene, ch, &exc, z_f);
        let keys = (scene.seed, k as u64, c as u64);
        let results: Vec<Option<TileResult>> = tile_list
            .par_iter()
            .map(|t| {
                if ctl.is_cancelled() {
                    return None;
                }
                let r = render_tile(&pass, keys, *t, spp);
                ctl.progress
                    .samples_done
                    .fetch_add(t.2 as u64 * t.3 as u64 * spp as u64, Ordering::Relaxed);
                Some(r)
            })
            .collect();
        if ctl.is_cancelled() {
            return Err(RenderError::Cancelled);
        }
        let mut image = vec![0f32; (w * h) as usize];
        let mut spectra = SectionSpectra::zero();
        let mut detected = 0.0;
        let mut visited = 0u64;
        for t in results.into_iter().flatten() {
            visited += t.voxels_visited;
            for ty in 0..t.h {
                for tx in 0..t.w {
                    let v = t.pixels[(ty * t.w + tx) as usize];
                    detected += v;
                    image[((t.y0 + ty) * w + t.x0 + tx) as usize] = v as f32;
                }
            }
            for b in 0..N_BINS {
                spectra.film_unfiltered[b] += t.film_unfiltered[b];
                spectra.film_filtered[b] += t.film_filtered[b];
            }
        }
        for (d, dye) in scene.dyes.iter().enumerate() {
            for b in 0..N_BINS {
                spectra.emitted[b] += exc.emitted_per_dye[d] * dye.emission.bin(b);
            }
        }
        let mut warnings = Vec::new();
        if let Some(t) = scene.exposure_s {
            // one excitation cycle per lifetime at most: warn from a tenth of that
            let cycles = t / LIFETIME_S;
            if exc.max_absorbed_per_molecule > 0.1 * cycles {
                let msg = format!(
                    "channel {}: up to {:.3e} photons absorbed per molecule in {t} s, over 10% of the {:.3e} \
                     excitation cycles a {LIFETIME_S:e} s lifetime allows: ground-state saturation is not modelled",
                    ch.name, exc.max_absorbed_per_molecule, cycles
                );
                tracing::warn!("{msg}");
                warnings.push(msg);
            }
        }
        let counts = scene
            .noise
            .as_ref()
            .map(|m| noise::apply(m, &image, k as u64, c as u64));
        channels.push(ChannelImage {
            name: ch.name.clone(),
            expected_e: image,
            counts,
            spectra,
            emitted_photons: exc.emitted_total(),
            detected_photoelectrons: detected,
            samples: w as u64 * h as u64 * spp as u64,
            voxels_visited: visited,
            seconds: tc.elapsed().as_secs_f64(),
            max_absorbed_per_molecule: exc.max_absorbed_per_molecule,
            warnings,
        });
    }
    let mut label = vec![0u32; (w * h) as usize];
    for row in 0..h {
        for col in 0..w {
            let [x, y] = o.pixel_center(col, row);
            if let Some([ix, iy, iz]) = scene.grid.voxel_of([x, y, z_f]) {
                label[(row * w + col) as usize] = scene.grid.get(ix, iy, iz).label;
            }
        }
    }
    ctl.progress.sections_done.fetch_add(1, Ordering::Relaxed);
    Ok(SectionResult {
        index: k,
        z_um: z_s,
        focal_z_um: z_f,
        width: w,
        height: h,
        channels,
        label,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Renders the listed sections in order, handing each to `sink` as soon as it is done.
pub fn render_sections(
    scene: &Scene,
    sections: &[usize],
    ctl: &Control,
    mut sink: impl FnMut(SectionResult) -> Result<(), String>,
) -> Result<(), RenderError> {
    let _span =
        tracing::info_span!("render", job = %scene.name, sections = sections.len()).entered();
    ctl.progress.samples_total.fetch_add(
        samples_per_section(scene) * sections.len() as u64,
        Ordering::Relaxed,
    );
    ctl.progress
        .sections_total
        .fetch_add(sections.len(), Ordering::Relaxed);
    for &k in sections {
        let r = render_section(scene, k, ctl)?;
        sink(r).map_err(|message| RenderError::Sink {
            section: k,
            message,
        })?;
    }
    Ok(())
}
