//! The film: per-pixel accumulation of camera samples, and the film spectra.
//!
//! A pixel's samples are summed by one thread in sample order; tiles are reduced in tile
//! order. So the bytes of a section depend only on (job, seed), never on the thread count.

use multiversion::multiversion;

use super::integrator::ChannelPass;
use super::sampler::{Independent, PixelSampler, Sobol};
use crate::physics::spectrum::N_BINS;
use crate::rng::pixel_key;
use crate::spec::SamplerSpec;

/// Edge of a square tile of pixels, the unit of parallel work and of cancellation.
pub const TILE: u32 = 16;

/// What one tile produced.
pub struct TileResult {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
    /// Expected photoelectrons per pixel, row-major within the tile.
    pub pixels: Vec<f64>,
    pub film_unfiltered: Vec<f64>,
    pub film_filtered: Vec<f64>,
    /// Voxels looked at by all the tile's samples.
    pub voxels_visited: u64,
    /// Samples each pixel of the tile took.
    pub samples_per_pixel: u32,
    /// Per pixel: the squared error of its mean estimated from its two halves
    /// (docs/physics.md, eq. (50)); NaN for a single sample.
    pub error2: Vec<f64>,
}

/// Raw sums of a batch of samples [k0, k1) of every pixel of a tile (adaptive sampling).
pub struct Batch {
    /// Σ of the samples' pixel values, per pixel, row-major within the tile.
    pub sums: Vec<f64>,
    /// Σ of the samples' film-spectrum values per bin (not yet divided by the count).
    pub film_unfiltered: Vec<f64>,
    pub film_filtered: Vec<f64>,
    pub voxels_visited: u64,
}

/// The squared error of the mean of n_a + n_b samples estimated from the means of its two
/// halves, `a` of n_a samples and `b` of n_b (docs/physics.md, eq. (50)):
/// (ā − b̄)² n_a n_b / (n_a + n_b)², the variance of the mean for independent samples
/// (an overestimate for stratified ones). NaN when a half is empty.
#[inline]
pub fn half_error2(a: f64, n_a: u32, b: f64, n_b: u32) -> f64 {
    if n_a == 0 || n_b == 0 {
        return f64::NAN;
    }
    let (na, nb) = (n_a as f64, n_b as f64);
    let d = a / na - b / nb;
    d * d * na * nb / ((na + nb) * (na + nb))
}

/// The tiles of a W × H sensor, row-major.
pub fn tiles(width: u32, height: u32) -> Vec<(u32, u32, u32, u32)> {
    let mut out = Vec::new();
    for y0 in (0..height).step_by(TILE as usize) {
        for x0 in (0..width).step_by(TILE as usize) {
            out.push((x0, y0, TILE.min(width - x0), TILE.min(height - y0)));
        }
    }
    out
}

/// Renders one tile of a channel pass: `spp` samples per pixel from `sampler`, averaged.
///
/// The tile loop, with everything a sample does inlined into it, is compiled for
/// x86-64-v4 (AVX-512) and x86-64-v3 (AVX2, FMA) besides the baseline, and the best the CPU
/// has is picked at run time; `LSFM_SIMD=off` in the environment keeps the baseline. Rust
/// never fuses a multiply and an add or reorders floating-point sums on its own, so the
/// version picked changes no bit of the output (a test renders both ways).
pub fn render_tile(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    spp: u32,
    sampler: SamplerSpec,
) -> TileResult {
    match (sampler, simd_off()) {
        (SamplerSpec::Independent, true) => tile_loop::<Independent>(pass, keys, tile, spp),
        (SamplerSpec::Independent, false) => tile_dispatched::<Independent>(pass, keys, tile, spp),
        (SamplerSpec::Sobol, true) => tile_loop::<Sobol>(pass, keys, tile, spp),
        (SamplerSpec::Sobol, false) => tile_dispatched::<Sobol>(pass, keys, tile, spp),
    }
}

/// Renders samples [k0, k1) of every pixel of one tile from `sampler`, as raw sums
/// (adaptive sampling's batches; the same draws as [`render_tile`]'s samples k0..k1).
pub fn render_batch(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    range: (u32, u32),
    sampler: SamplerSpec,
) -> Batch {
    match (sampler, simd_off()) {
        (SamplerSpec::Independent, true) => batch_loop::<Independent>(pass, keys, tile, range),
        (SamplerSpec::Independent, false) => {
            batch_dispatched::<Independent>(pass, keys, tile, range)
        }
        (SamplerSpec::Sobol, true) => batch_loop::<Sobol>(pass, keys, tile, range),
        (SamplerSpec::Sobol, false) => batch_dispatched::<Sobol>(pass, keys, tile, range),
    }
}

/// Whether `LSFM_SIMD=off` asks for the baseline build of the tile loop (read once).
fn simd_off() -> bool {
    static OFF: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *OFF.get_or_init(|| std::env::var("LSFM_SIMD").is_ok_and(|v| v == "off"))
}

/// Which build of the tile loop [`render_tile`] runs on this CPU: `"avx512"`, `"avx2"` or
/// `"baseline"` (multiversion's choice: the first of its targets whose features the CPU
/// has; `LSFM_SIMD=off` forces the baseline). summary.json and `lsfm bench` report it.
pub fn tile_build() -> &'static str {
    if simd_off() {
        return "baseline";
    }
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! has {
            ($($f:tt),*) => { $(std::is_x86_feature_detected!($f))&&* };
        }
        if has!(
            "avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "popcnt", "sse3", "ssse3", "sse4.1",
            "sse4.2"
        ) {
            if has!("avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl") {
                return "avx512";
            }
            return "avx2";
        }
    }
    "baseline"
}

#[multiversion(targets(
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2",
))]
fn tile_dispatched<P: PixelSampler>(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    spp: u32,
) -> TileResult {
    tile_loop::<P>(pass, keys, tile, spp)
}

#[multiversion(targets(
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2",
))]
fn batch_dispatched<P: PixelSampler>(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    range: (u32, u32),
) -> Batch {
    batch_loop::<P>(pass, keys, tile, range)
}

/// The tile loop itself, inlined into each build of it.
#[inline(always)]
fn tile_loop<P: PixelSampler>(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    spp: u32,
) -> TileResult {
    let (x0, y0, w, h) = tile;
    let width = pass.scene.objective.width as u64;
    let mut pixels = vec![0.0; (w * h) as usize];
    let mut error2 = vec![f64::NAN; (w * h) as usize];
    let mut unf = vec![0.0; N_BINS];
    let mut filt = vec![0.0; N_BINS];
    let mut visited = 0u64;
    // the two halves of the error estimate: samples below `half`, and the rest
    let half = spp / 2;
    if pass.emits() {
        let inv = 1.0 / spp as f64;
        for ty in 0..h {
            for tx in 0..w {
                let (col, row) = (x0 + tx, y0 + ty);
                let key = pixel_key(keys.0, keys.1, keys.2, row as u64 * width + col as u64);
                let mut sampler = P::new(key);
                let (mut acc, mut first) = (0.0, 0.0);
                // each sample's ray is drawn one sample ahead (see `ChannelPass::draw`)
                let mut next = pass.draw(col, row, sampler.stream(0));
                for k in 0..spp {
                    let Some(ray) = next else { break };
                    if k + 1 < spp {
                        next = pass.draw(col, row, sampler.stream(k + 1));
                    }
                    let s = pass.evaluate(ray, &mut visited);
                    if s.unfiltered != 0.0 {
                        acc += s.pixel;
                        unf[s.bin] += s.unfiltered * inv;
                        filt[s.bin] += s.filtered * inv;
                    }
                    if k + 1 == half {
                        first = acc;
                    }
                }
                let i = (ty * w + tx) as usize;
                pixels[i] = acc * inv;
                error2[i] = half_error2(first, half, acc - first, spp - half);
            }
        }
    } else {
        error2.fill(0.0);
    }
    TileResult {
        x0,
        y0,
        w,
        h,
        pixels,
        film_unfiltered: unf,
        film_filtered: filt,
        voxels_visited: visited,
        samples_per_pixel: spp,
        error2,
    }
}

/// The batch loop: samples [k0, k1) of each pixel, summed in sample order.
#[inline(always)]
fn batch_loop<P: PixelSampler>(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    (k0, k1): (u32, u32),
) -> Batch {
    let (x0, y0, w, h) = tile;
    let width = pass.scene.objective.width as u64;
    let mut sums = vec![0.0; (w * h) as usize];
    let mut unf = vec![0.0; N_BINS];
    let mut filt = vec![0.0; N_BINS];
    let mut visited = 0u64;
    if pass.emits() && k0 < k1 {
        for ty in 0..h {
            for tx in 0..w {
                let (col, row) = (x0 + tx, y0 + ty);
                let key = pixel_key(keys.0, keys.1, keys.2, row as u64 * width + col as u64);
                let mut sampler = P::new(key);
                let mut acc = 0.0;
                let mut next = pass.draw(col, row, sampler.stream(k0));
                for k in k0..k1 {
                    let Some(ray) = next else { break };
                    if k + 1 < k1 {
                        next = pass.draw(col, row, sampler.stream(k + 1));
                    }
                    let s = pass.evaluate(ray, &mut visited);
                    if s.unfiltered != 0.0 {
                        acc += s.pixel;
                        unf[s.bin] += s.unfiltered;
                        filt[s.bin] += s.filtered;
                    }
                }
                sums[(ty * w + tx) as usize] = acc;
            }
        }
    }
    Batch {
        sums,
        film_unfiltered: unf,
        film_filtered: filt,
        voxels_visited: visited,
    }
}
