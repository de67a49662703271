//! The acquisition loop: for each section of the stack and each channel, the excitation
//! field, the camera pass over the film's tiles (in parallel with rayon), the label image and
//! the spectra. One loop serves the CLI and the service: results go to a sink, progress to
//! shared counters, and a cancellation flag is checked between tiles.

use super::adaptive;
use super::excitation::Excitation;
use super::exposure::{exposures, fields, is_linear, sheets, Exposure};
use super::film::{render_tile, tiles, TileResult};
use super::fusion;
use super::integrator::ChannelPass;
use super::scatter::{self, Budget, Scattered, Source, Tally};
use crate::physics::noise;
use crate::physics::sheet::{Propagation, Sides};
use crate::physics::spectrum::N_BINS;
use crate::scene::Scene;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use thiserror::Error;

/// Fluorescence lifetime assumed by the saturation warning, s (GFP-like: about 3 ns).
pub const LIFETIME_S: f64 = 3e-9;

/// Why a render stopped.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RenderError {
    #[error("cancelled")]
    Cancelled,
    #[error("section {0} does not exist (the stack has {1})")]
    NoSuchSection(usize, usize),
    #[error("the sink refused section {section}: {message}")]
    Sink { section: usize, message: String },
    /// A result that is not a finite number: written out it would pass for an image.
    #[error("section {section}, channel {channel:?}: {what} is not finite ({value}); the inputs overflow the arithmetic")]
    NotFinite {
        section: usize,
        channel: String,
        what: &'static str,
        value: f64,
    },
}

impl SectionResult {
    /// The first value of the section that is not finite: a pixel, a total or a spectrum bin.
    pub fn check_finite(&self) -> Result<(), RenderError> {
        for ch in &self.channels {
            let fail = |what, value: f64| RenderError::NotFinite {
                section: self.index,
                channel: ch.name.clone(),
                what,
                value,
            };
            let totals = [
                ("the emitted photons", ch.emitted_photons),
                ("the detected photoelectrons", ch.detected_photoelectrons),
            ];
            if let Some((what, v)) = totals.into_iter().find(|(_, v)| !v.is_finite()) {
                return Err(fail(what, v));
            }
            if let Some(v) = ch.expected_e.iter().find(|v| !v.is_finite()) {
                return Err(fail("a pixel", *v as f64));
            }
            if let Some(v) = ch.counts.iter().flatten().find(|v| !v.is_finite()) {
                return Err(fail("a camera count", *v as f64));
            }
            let sp = &ch.spectra;
            for bins in [&sp.emitted, &sp.film_unfiltered, &sp.film_filtered] {
                if let Some(v) = bins.iter().find(|v| !v.is_finite()) {
                    return Err(fail("a spectrum bin", *v));
                }
            }
        }
        Ok(())
    }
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
    /// With a two-sided sheet: each side's expected photoelectrons alone, −x side first
    /// (docs/formats.md: the `<channel>.from_minus_x` layers); empty with one side.
    pub sides: Vec<SideImage>,
    /// With multiple scattering: the image split by the light's history (docs/formats.md:
    /// the `<channel>.ballistic`, `.scattered_excitation` and `.scattered_emission` layers)
    /// and where the sheet's photons went.
    pub history: Option<HistoryImage>,
    pub spectra: SectionSpectra,
    pub emitted_photons: f64,
    pub detected_photoelectrons: f64,
    /// Camera samples taken (fewer than pixels × samples_per_pixel where adaptive sampling
    /// stopped tiles early).
    pub samples: u64,
    /// The image's relative noise estimated from each pixel's two halves over the pixels
    /// above 1 % of the brightest (docs/physics.md, eq. (51)); `None` with one sample per
    /// pixel or nothing bright.
    pub estimated_relative_noise: Option<f64>,
    /// Voxels the samples looked at (segments walked plus transmittance look-ups).
    pub voxels_visited: u64,
    pub seconds: f64,
    /// Photons absorbed per molecule over the exposure at the brightest voxel.
    pub max_absorbed_per_molecule: f64,
    pub warnings: Vec<String>,
}

/// The face a sheet enters from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SheetSide {
    MinusX,
    PlusX,
}

impl SheetSide {
    /// The EXR layer suffix of this side's image.
    pub fn layer(&self) -> &'static str {
        match self {
            SheetSide::MinusX => "from_minus_x",
            SheetSide::PlusX => "from_plus_x",
        }
    }
}

/// A channel's image split by the light's history (docs/physics.md §19): neither the sheet
/// nor the fluorescence scattered, the sheet scattered and the fluorescence not, the
/// fluorescence scattered; they add up to the channel's image.
#[derive(Clone, Debug)]
pub struct HistoryImage {
    pub ballistic: Vec<f32>,
    pub scattered_excitation: Vec<f32>,
    pub scattered_emission: Vec<f32>,
    /// The sheet photons' budget (eq. (92)), every exposure and side together.
    pub budget: Budget,
    /// Where the dyes saturate or bleach: the scattered sheet light's share of the dyes'
    /// fluence, Σ F_s V / (Σ F̄ V + Σ F_s V) (docs/physics.md, eq. (137)), every exposure
    /// and side together.
    pub scattered_fluence_share: Option<f64>,
}

/// One side's image of a two-sided sheet: the expected photoelectrons it alone gives.
#[derive(Clone, Debug)]
pub struct SideImage {
    pub from: SheetSide,
    pub expected_e: Vec<f32>,
}

/// A dye's active fraction: its molecules not yet bleached over those before the first
/// exposure, in the focal plane's voxel layer (None where the plane is outside the block or
/// holds none of the dye) and in the whole block.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActiveFraction {
    pub dye: String,
    pub plane: Option<f64>,
    pub block: Option<f64>,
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
    /// With bleaching: each dye's active fraction after the section's exposures.
    pub active: Vec<ActiveFraction>,
    pub seconds: f64,
}

/// Samples a section of the scene costs.
pub fn samples_per_section(scene: &Scene) -> u64 {
    scene.objective.width as u64
        * scene.objective.height as u64
        * scene.samples_per_pixel as u64
        * scene.channels.len() as u64
        * scene.sheet.sides.sheets() as u64
}

/// Renders section `k` of the stack with the concentrations the scene holds now (an
/// exposure's bleaching is not applied: [`render_sections`] does that).
pub fn render_section(
    scene: &Scene,
    k: usize,
    ctl: &Control,
) -> Result<SectionResult, RenderError> {
    let (z_s, span) = section_span(scene, k)?;
    let _e = span.enter();
    let t0 = Instant::now();
    let mut channels = Vec::new();
    for (c, ch) in scene.channels.iter().enumerate() {
        let tc = Instant::now();
        let mut shots = Vec::new();
        for e in exposures(scene, ch) {
            shots.push(render_exposure(scene, k, c, z_s, e, ctl)?.0);
        }
        channels.push(channel_image(scene, k, c, shots, tc));
    }
    Ok(finish_section(scene, k, channels, t0, ctl))
}

/// Renders section `k`, each exposure bleaching the dye before the next (docs/physics.md,
/// eq. (70)).
fn render_section_bleaching(
    scene: &mut Scene,
    k: usize,
    ctl: &Control,
) -> Result<SectionResult, RenderError> {
    let (z_s, span) = section_span(scene, k)?;
    let _e = span.enter();
    let t0 = Instant::now();
    let mut channels = Vec::new();
    for c in 0..scene.channels.len() {
        let tc = Instant::now();
        let mut shots = Vec::new();
        for e in exposures(scene, &scene.channels[c]) {
            let (shot, survival) = render_exposure(scene, k, c, z_s, e, ctl)?;
            scene.grid.scale_slots(&survival);
            shots.push(shot);
        }
        channels.push(channel_image(scene, k, c, shots, tc));
    }
    Ok(finish_section(scene, k, channels, t0, ctl))
}

/// Section k's exposures without their images: what a resumed job replays of the sections
/// acquired before, so that the rest see the dye those left (docs/physics.md §15).
fn replay_exposures(scene: &mut Scene, k: usize) {
    let z_s = scene.sections_z[k];
    let _span = tracing::debug_span!("replay_exposure", k, z_um = z_s).entered();
    for c in 0..scene.channels.len() {
        for e in exposures(scene, &scene.channels[c]) {
            // the scattered light's tally alone: its sheet photons walk as the render's did
            let passes = scattered_light(scene, k, c, z_s, &e, Tally::Only, &Control::default());
            let fluence = passes.ok().and_then(|p| p.1);
            let survival = fields(scene, &scene.channels[c], e, z_s, fluence.as_ref()).1;
            scene.grid.scale_slots(&survival);
        }
    }
}

/// An exposure's scattering passes and the scattered fluence per dye voxel.
type Passes = (Vec<Scattered>, Option<HashMap<usize, f64>>);

/// The multiple-scattering passes of exposure `e` of channel c in section k, one per
/// sheet in the order of its fields (none without multiple scattering), and, where its
/// dyes saturate or bleach, the scattered light's fluence per dye voxel, the sides'
/// together (docs/physics.md, eq. (135)). `tally` says whether the images are wanted.
fn scattered_light(
    scene: &Scene,
    k: usize,
    c: usize,
    z_s: f64,
    e: &Exposure,
    tally: Tally,
    ctl: &Control,
) -> Result<Passes, RenderError> {
    let ch = &scene.channels[c];
    if scene.scattering_photons.is_none() {
        return Ok((Vec::new(), None));
    }
    let deposit = !is_linear(scene, ch);
    if !deposit && tally == Tally::Only {
        return Ok((Vec::new(), None));
    }
    let tally = if deposit { tally } else { Tally::Off };
    let photons = Excitation::photons_in(scene, ch);
    let mut passes = Vec::new();
    for sheet in sheets(ch, e) {
        let src = Source {
            sheet: &sheet,
            z_s,
            photons,
        };
        passes.push(scatter::scatter_from(scene, k, c, src, tally, ctl)?);
    }
    let fluence = deposit.then(|| {
        let mut sum: HashMap<usize, f64> = HashMap::new();
        for p in &mut passes {
            for (slot, f) in std::mem::take(&mut p.fluence) {
                *sum.entry(slot).or_default() += f;
            }
        }
        sum
    });
    Ok((passes, fluence))
}

/// Section k's sheet position and tracing span; an error for a section the stack lacks.
fn section_span(scene: &Scene, k: usize) -> Result<(f64, tracing::Span), RenderError> {
    let n = scene.sections_z.len();
    if k >= n {
        return Err(RenderError::NoSuchSection(k, n));
    }
    let z_s = scene.sections_z[k];
    Ok((z_s, tracing::info_span!("section", k, z_um = z_s)))
}

/// The camera pass over one excitation field: each pixel's mean and squared error, the
/// film spectra, the samples taken and the voxels they looked at.
struct Lit {
    means: Vec<f64>,
    error2: Vec<f64>,
    spectra: SectionSpectra,
    /// The means' sum, in tile order.
    detected: f64,
    samples: u64,
    visited: u64,
}

impl Lit {
    /// Adds the scattered light of the same field to the ballistic pass's, returning the
    /// parts by history.
    fn add_scattered(&mut self, sc: Scattered) -> History {
        let ballistic = self.means.clone();
        for (i, m) in self.means.iter_mut().enumerate() {
            *m += sc.excitation[i] + sc.emission[i];
            self.detected += sc.excitation[i] + sc.emission[i];
            self.error2[i] += sc.error2[i];
        }
        for b in 0..N_BINS {
            self.spectra.film_unfiltered[b] += sc.film_unfiltered[b];
            self.spectra.film_filtered[b] += sc.film_filtered[b];
        }
        History {
            ballistic,
            excitation: sc.excitation,
            emission: sc.emission,
            budget: sc.budget,
            fluence: None,
        }
    }
}

/// A pass's image by history, before it becomes the channel's [`HistoryImage`].
struct History {
    ballistic: Vec<f64>,
    excitation: Vec<f64>,
    emission: Vec<f64>,
    budget: Budget,
    /// Σ F_s V and Σ F̄ V where the dyes saturate or bleach (eq. (137)).
    fluence: Option<(f64, f64)>,
}

impl History {
    fn add(&mut self, o: &History) {
        for (a, b) in [
            (&mut self.ballistic, &o.ballistic),
            (&mut self.excitation, &o.excitation),
            (&mut self.emission, &o.emission),
        ] {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self.budget.merge(&o.budget);
        self.fluence = merge_fluence(self.fluence, o.fluence);
    }

    /// The scattered fluence's share of the fluence sums (eq. (137)).
    fn share(&self) -> Option<f64> {
        fluence_share(self.fluence)
    }

    fn layers(&self) -> [Vec<f32>; 3] {
        [&self.ballistic, &self.excitation, &self.emission]
            .map(|v| v.iter().map(|&x| x as f32).collect())
    }
}

/// One exposure of a channel: the sum of its fields' passes, each field's image with a
/// two-sided sheet (its side's, for the per-side layers), and what the fields emitted and
/// absorbed.
struct Shot {
    lit: Lit,
    sides: Vec<(Propagation, Vec<f64>)>,
    history: Option<History>,
    emitted: f64,
    max_absorbed: f64,
    max_absorbed_linear: f64,
}

impl Shot {
    /// Adds the pass over the other side's field, lit at once: the passes share their
    /// sample keys, so their errors are bounded by full correlation, σ ≤ σ₁ + σ₂; a
    /// molecule absorbs from both.
    fn add(&mut self, o: Shot) {
        for (i, m) in o.lit.means.iter().enumerate() {
            self.lit.means[i] += m;
            let e = self.lit.error2[i].sqrt() + o.lit.error2[i].sqrt();
            self.lit.error2[i] = e * e;
        }
        self.lit.spectra.add(&o.lit.spectra);
        self.lit.detected += o.lit.detected;
        self.lit.samples += o.lit.samples;
        self.lit.visited += o.lit.visited;
        self.sides.extend(o.sides);
        match (&mut self.history, o.history) {
            (Some(a), Some(b)) => a.add(&b),
            (None, h) => self.history = h,
            _ => {}
        }
        self.emitted += o.emitted;
        self.max_absorbed += o.max_absorbed;
        self.max_absorbed_linear += o.max_absorbed_linear;
    }
}

/// Exposure `e` of channel c in section k: its fields, the camera pass over each (with
/// the channel's sample keys, so a side renders as the one-sided job from its face does),
/// and the survival it leaves (with bleaching).
fn render_exposure(
    scene: &Scene,
    k: usize,
    c: usize,
    z_s: f64,
    e: Exposure,
    ctl: &Control,
) -> Result<(Shot, Vec<(usize, f64)>), RenderError> {
    let ch = &scene.channels[c];
    let tc = Instant::now();
    // the scattering pass first: where the dyes saturate or bleach, its fluence enters
    // the field's (eq. (136)); it needs only the sheets
    let (passes, fluence) = scattered_light(scene, k, c, z_s, &e, Tally::Also, ctl)?;
    let (excs, survival) = fields(scene, ch, e, z_s, fluence.as_ref());
    // the scattered light's share of the dyes' fluence (eq. (137))
    let share = fluence.as_ref().map(|m| {
        let v3 = scene.grid.voxel_um.powi(3);
        let mut slots: Vec<(&usize, &f64)> = m.iter().collect();
        slots.sort_by_key(|&(slot, _)| *slot);
        let scattered: f64 = slots.iter().map(|&(_, f)| f * v3).sum();
        let ballistic: f64 = excs.iter().map(|x| x.fluence_volume).sum();
        (scattered, ballistic)
    });
    let mut passes = passes.into_iter();
    let mut shot: Option<Shot> = None;
    for exc in &excs {
        tracing::debug!(
            channel = %ch.name,
            layout = ?exc.field.layout(),
            field_mib = exc.field.memory_bytes() as f64 / (1u64 << 20) as f64,
            seconds = tc.elapsed().as_secs_f64(),
            "excitation field built"
        );
        let mut lit = light(scene, k, c, exc, ctl)?;
        let history = passes.next().map(|sc| lit.add_scattered(sc));
        // each side's own image, kept for its layer only where there are two
        let side =
            (scene.sheet.sides != Sides::One).then(|| (exc.sheet.propagation, lit.means.clone()));
        let one = Shot {
            lit,
            sides: side.into_iter().collect(),
            history,
            emitted: exc.emitted_total(),
            max_absorbed: exc.max_absorbed_per_molecule,
            max_absorbed_linear: exc.max_absorbed_linear,
        };
        match &mut shot {
            None => shot = Some(one),
            Some(s) => s.add(one),
        }
    }
    let mut shot = shot.ok_or(RenderError::Cancelled)?;
    if let Some(h) = &mut shot.history {
        h.fluence = share;
    }
    Ok((shot, survival))
}

/// Two exposures' (Σ F_s V, Σ F̄ V) together.
fn merge_fluence(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0 + b.0, a.1 + b.1)),
        (a, b) => a.or(b),
    }
}

/// Σ F_s V / (Σ F̄ V + Σ F_s V) (eq. (137)); `None` without the sums or with no fluence.
fn fluence_share(f: Option<(f64, f64)>) -> Option<f64> {
    f.and_then(|(s, b)| (s + b > 0.0).then(|| s / (s + b)))
}

/// The camera pass of channel c in section k over the field `exc`.
fn light(
    scene: &Scene,
    k: usize,
    c: usize,
    exc: &Excitation,
    ctl: &Control,
) -> Result<Lit, RenderError> {
    let ch = &scene.channels[c];
    let (w, h) = (scene.objective.width, scene.objective.height);
    let pass = ChannelPass::new(scene, ch, exc, scene.focal_z(k));
    let keys = (scene.seed, k as u64, c as u64);
    let results = render_tiles(scene, &pass, keys, &tiles(w, h), ctl)?;
    let mut means = vec![0f64; (w * h) as usize];
    let mut error2 = vec![0f64; (w * h) as usize];
    let mut spectra = SectionSpectra::zero();
    let mut visited = 0u64;
    let mut samples = 0u64;
    let mut detected = 0.0;
    for t in results {
        visited += t.voxels_visited;
        samples += t.w as u64 * t.h as u64 * t.samples_per_pixel as u64;
        for ty in 0..t.h {
            for tx in 0..t.w {
                let i = ((t.y0 + ty) * w + t.x0 + tx) as usize;
                means[i] = t.pixels[(ty * t.w + tx) as usize];
                detected += means[i];
                error2[i] = t.error2[(ty * t.w + tx) as usize];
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
    Ok(Lit {
        means,
        error2,
        spectra,
        detected,
        samples,
        visited,
    })
}

/// Channel c's image of section k from its exposures: one, or two fused pixel by pixel
/// (docs/physics.md §17), the expected image and the camera counts each with the weights
/// their own exposures give. The totals and spectra count every exposure's photons.
fn channel_image(scene: &Scene, k: usize, c: usize, shots: Vec<Shot>, tc: Instant) -> ChannelImage {
    let ch = &scene.channels[c];
    let width = scene.objective.width as usize;
    let mut spectra = SectionSpectra::zero();
    let (mut emitted, mut detected, mut samples, mut visited) = (0.0, 0.0, 0u64, 0u64);
    let (mut max_abs, mut max_abs_linear) = (0.0f64, 0.0f64);
    let mut sides = Vec::new();
    for s in &shots {
        spectra.add(&s.lit.spectra);
        emitted += s.emitted;
        detected += s.lit.detected;
        samples += s.lit.samples;
        visited += s.lit.visited;
        max_abs = max_abs.max(s.max_absorbed);
        max_abs_linear = max_abs_linear.max(s.max_absorbed_linear);
        for (p, m) in &s.sides {
            sides.push(SideImage {
                from: match p {
                    Propagation::PlusX => SheetSide::MinusX,
                    Propagation::MinusX => SheetSide::PlusX,
                },
                expected_e: m.iter().map(|&v| v as f32).collect(),
            });
        }
    }
    // the second exposure's camera noise is its own: keyed apart from the first's
    let count = |image: &[f32], shot: usize| {
        scene
            .noise
            .as_ref()
            .map(|m| noise::apply(m, image, k as u64, c as u64 | (shot as u64) << 32))
    };
    let expected = |s: &Shot| -> Vec<f32> { s.lit.means.iter().map(|&v| v as f32).collect() };
    let mut history = None;
    let (image, counts, means, error2) = match (scene.sheet.sides, shots.as_slice()) {
        (Sides::Both(fusion), [a, b]) => {
            let (ia, ib) = (expected(a), expected(b));
            let wts = fusion::weights(fusion, &ia, &ib, width);
            // the history layers fused with the image's weights, so they add up to it
            if let (Some(ha), Some(hb)) = (&a.history, &b.history) {
                let [la, lb] = [ha.layers(), hb.layers()];
                let fuse = |i: usize| fusion::apply(&wts, &la[i], &lb[i]);
                let mut budget = ha.budget;
                budget.merge(&hb.budget);
                history = Some(HistoryImage {
                    ballistic: fuse(0),
                    scattered_excitation: fuse(1),
                    scattered_emission: fuse(2),
                    budget,
                    scattered_fluence_share: fluence_share(merge_fluence(ha.fluence, hb.fluence)),
                });
            }
            let image = fusion::apply(&wts, &ia, &ib);
            let counts = match (count(&ia, 0), count(&ib, 1)) {
                (Some(ca), Some(cb)) => Some(fusion::apply(
                    &fusion::weights(fusion, &ca, &cb, width),
                    &ca,
                    &cb,
                )),
                _ => None,
            };
            let means: Vec<f64> = image.iter().map(|&v| v as f64).collect();
            let error2 = wts
                .iter()
                .enumerate()
                .map(|(i, &(wa, wb))| {
                    let e = wa * a.lit.error2[i].sqrt() + wb * b.lit.error2[i].sqrt();
                    e * e
                })
                .collect();
            (image, counts, means, error2)
        }
        _ => {
            let s = &shots[0];
            if let Some(h) = &s.history {
                let [ballistic, scattered_excitation, scattered_emission] = h.layers();
                history = Some(HistoryImage {
                    ballistic,
                    scattered_excitation,
                    scattered_emission,
                    budget: h.budget,
                    scattered_fluence_share: h.share(),
                });
            }
            let image = expected(s);
            let counts = count(&image, 0);
            (image, counts, s.lit.means.clone(), s.lit.error2.clone())
        }
    };
    let mut warnings = Vec::new();
    if let Some(t) = scene.exposure_s {
        // one excitation cycle per lifetime at most: warn from a tenth of that, for the dyes
        // whose saturation is not modelled
        let cycles = t / LIFETIME_S;
        if max_abs_linear > 0.1 * cycles {
            let why = if scene.saturation {
                "a dye without a known lifetime (give acquisition.dyes.<dye>.lifetime_ns)"
            } else {
                "acquisition.saturation is false"
            };
            let msg = format!(
                "channel {}: up to {:.3e} photons absorbed per molecule in {t} s, over 10% of the {:.3e} \
                 excitation cycles a {LIFETIME_S:e} s lifetime allows: ground-state saturation is not modelled \
                 ({why})",
                ch.name, max_abs_linear, cycles
            );
            tracing::warn!("{msg}");
            warnings.push(msg);
        }
    }
    ChannelImage {
        name: ch.name.clone(),
        expected_e: image,
        counts,
        sides,
        history,
        spectra,
        emitted_photons: emitted,
        detected_photoelectrons: detected,
        samples,
        estimated_relative_noise: adaptive::relative_noise(
            &means,
            &error2,
            means.iter().copied().fold(0.0, f64::max),
        ),
        voxels_visited: visited,
        seconds: tc.elapsed().as_secs_f64(),
        max_absorbed_per_molecule: max_abs,
        warnings,
    }
}

/// Section k's result from its channels: the label image at the focal plane, timings.
fn finish_section(
    scene: &Scene,
    k: usize,
    channels: Vec<ChannelImage>,
    t0: Instant,
    ctl: &Control,
) -> SectionResult {
    let o = &scene.objective;
    let (w, h) = (o.width, o.height);
    let z_f = scene.focal_z(k);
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
    SectionResult {
        index: k,
        z_um: scene.sections_z[k],
        focal_z_um: z_f,
        width: w,
        height: h,
        channels,
        label,
        active: Vec::new(),
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// The tiles of one section and channel: all `samples_per_pixel` samples of every pixel,
/// or adaptively toward the job's target noise. Progress counts samples as they are
/// taken, and those adaptive sampling did not need once a channel is done.
fn render_tiles(
    scene: &Scene,
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile_list: &[(u32, u32, u32, u32)],
    ctl: &Control,
) -> Result<Vec<TileResult>, RenderError> {
    let spp = scene.samples_per_pixel;
    let done = |n: u64| {
        ctl.progress.samples_done.fetch_add(n, Ordering::Relaxed);
    };
    let results = match scene.target_relative_noise {
        Some(target) => {
            adaptive::render_tiles(pass, keys, tile_list, spp, target, scene.sampler, |n| {
                done(n);
                !ctl.is_cancelled()
            })
        }
        None => tile_list
            .par_iter()
            .map(|t| {
                if ctl.is_cancelled() {
                    return None;
                }
                let r = render_tile(pass, keys, *t, spp, scene.sampler);
                done(t.2 as u64 * t.3 as u64 * spp as u64);
                Some(r)
            })
            .collect(),
    };
    let results = match results {
        Some(r) if !ctl.is_cancelled() => r,
        _ => return Err(RenderError::Cancelled),
    };
    let planned = scene.objective.width as u64 * scene.objective.height as u64 * spp as u64;
    let taken: u64 = results
        .iter()
        .map(|t| t.w as u64 * t.h as u64 * t.samples_per_pixel as u64)
        .sum();
    done(planned.saturating_sub(taken));
    Ok(results)
}

/// Renders the listed sections in the stack's acquisition order, handing each to `sink` as
/// soon as it is done. With bleaching, the scene's concentrations follow the exposures: the
/// sections acquired before a listed one and not listed (a resumed job's finished ones) are
/// exposed again without their images, so each section sees the dye every exposure before
/// it left, whichever sections a run renders.
pub fn render_sections(
    scene: &mut Scene,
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
    let n = scene.sections_z.len();
    if let Some(&k) = sections.iter().find(|&&k| k >= n) {
        return Err(RenderError::NoSuchSection(k, n));
    }
    let wanted: std::collections::BTreeSet<usize> = sections.iter().copied().collect();
    let order = scene.order.clone();
    // the acquisition up to the last section wanted
    let Some(last) = order.iter().rposition(|k| wanted.contains(k)) else {
        return Ok(());
    };
    let census = scene
        .bleaching
        .then(|| Census::new(&scene.grid, scene.dyes.len()));
    for &k in &order[..=last] {
        let r = match (&census, wanted.contains(&k)) {
            (None, true) => render_section(scene, k, ctl)?,
            (None, false) => continue,
            (Some(_), false) => {
                if ctl.is_cancelled() {
                    return Err(RenderError::Cancelled);
                }
                replay_exposures(scene, k);
                continue;
            }
            (Some(census), true) => {
                let mut r = render_section_bleaching(scene, k, ctl)?;
                r.active = census.active(scene, scene.focal_z(k));
                r
            }
        };
        r.check_finite()?;
        sink(r).map_err(|message| RenderError::Sink {
            section: k,
            message,
        })?;
    }
    Ok(())
}

/// Section `k` alone, as [`render_sections`] renders it for `&[k]`: from the shared scene
/// when the dyes do not bleach (the scene is only read), on a copy otherwise (the sections
/// acquired before `k` bleach it first, so the bytes are those of `k` in a whole run).
pub fn render_one(scene: &Scene, k: usize, ctl: &Control) -> Result<SectionResult, RenderError> {
    if scene.bleaching {
        let mut copy = scene.clone();
        let mut out = None;
        render_sections(&mut copy, &[k], ctl, |r| {
            out = Some(r);
            Ok(())
        })?;
        return out.ok_or(RenderError::NoSuchSection(k, scene.sections_z.len()));
    }
    let _span = tracing::info_span!("render", job = %scene.name, sections = 1).entered();
    ctl.progress
        .samples_total
        .fetch_add(samples_per_section(scene), Ordering::Relaxed);
    ctl.progress.sections_total.fetch_add(1, Ordering::Relaxed);
    let n = scene.sections_z.len();
    if k >= n {
        return Err(RenderError::NoSuchSection(k, n));
    }
    let r = render_section(scene, k, ctl)?;
    r.check_finite()?;
    Ok(r)
}

/// Each dye's molecules before the first exposure, per voxel layer along z and in the
/// block, for the active fractions summary.json reports (docs/physics.md, eq. (73)).
struct Census {
    /// [iz][dye] sums of the concentration, µM × voxels.
    layers: Vec<Vec<f64>>,
}

impl Census {
    fn new(grid: &crate::specimen::Grid, n_dyes: usize) -> Self {
        Self {
            layers: layer_sums(grid, n_dyes),
        }
    }

    /// The active fraction of each dye now, in the voxel layer holding `z_f` and in the block.
    fn active(&self, scene: &Scene, z_f: f64) -> Vec<ActiveFraction> {
        let now = layer_sums(&scene.grid, scene.dyes.len());
        let g = &scene.grid;
        let iz = ((z_f - g.origin_um[2]) / g.voxel_um).floor();
        let plane = (iz >= 0.0 && (iz as usize) < g.dims[2]).then_some(iz as usize);
        let ratio = |a: f64, b: f64| (b > 0.0).then(|| a / b);
        scene
            .dyes
            .iter()
            .enumerate()
            .map(|(d, dye)| {
                let total = |l: &[Vec<f64>]| l.iter().map(|x| x[d]).fold(0.0, |a, b| a + b);
                ActiveFraction {
                    dye: dye.name.clone(),
                    plane: plane.and_then(|iz| ratio(now[iz][d], self.layers[iz][d])),
                    block: ratio(total(&now), total(&self.layers)),
                }
            })
            .collect()
    }
}

/// Per voxel layer along z and dye, the sum of the concentrations.
fn layer_sums(grid: &crate::specimen::Grid, n_dyes: usize) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; n_dyes]; grid.dims[2]];
    grid.for_each_occupied(|_, _, iz, tag, c| {
        let d = (tag >> 24) as usize;
        if d > 0 && d <= n_dyes {
            out[iz][d - 1] += c as f64;
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_with_a_value_that_is_not_finite_is_refused() {
        let scene = crate::scene::from_test_json(&serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 1.0, "size_um": [8, 8, 8],
                "objects": [{ "type": "sphere", "center_um": [0, 0, 0], "radius_um": 2,
                              "dye": "EGFP", "concentration_uM": 1.0 }] },
            "sheet": { "thickness_um": 2.0 },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e10 }],
            "stack": { "z_um": [0] },
            "sampling": { "samples_per_pixel": 2 }
        }));
        let good = render_section(&scene, 0, &Control::default()).unwrap();
        assert_eq!(good.check_finite(), Ok(()));
        let mut bad = good.clone();
        bad.channels[0].expected_e[3] = f32::INFINITY;
        assert!(matches!(
            bad.check_finite(),
            Err(RenderError::NotFinite {
                what: "a pixel",
                ..
            })
        ));
        let mut bad = good;
        bad.channels[0].spectra.film_filtered[100] = f64::NAN;
        assert!(matches!(
            bad.check_finite(),
            Err(RenderError::NotFinite {
                what: "a spectrum bin",
                ..
            })
        ));
    }
}
