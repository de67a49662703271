//! The film: per-pixel accumulation of camera samples, and the film spectra.
//!
//! A pixel's samples are summed by one thread in sample order; tiles are reduced in tile
//! order. So the bytes of a section depend only on (job, seed), never on the thread count.

use multiversion::multiversion;

use super::integrator::ChannelPass;
use crate::physics::spectrum::N_BINS;
use crate::rng::{pixel_key, SampleStream};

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

/// Renders one tile of a channel pass: `spp` samples per pixel, averaged.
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
) -> TileResult {
    if simd_off() {
        tile_loop(pass, keys, tile, spp)
    } else {
        tile_dispatched(pass, keys, tile, spp)
    }
}

/// Whether `LSFM_SIMD=off` asks for the baseline build of the tile loop (read once).
fn simd_off() -> bool {
    static OFF: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *OFF.get_or_init(|| std::env::var("LSFM_SIMD").is_ok_and(|v| v == "off"))
}

#[multiversion(targets(
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2+avx512f+avx512bw+avx512cd+avx512dq+avx512vl",
    "x86_64+avx+avx2+fma+bmi1+bmi2+lzcnt+popcnt+sse3+ssse3+sse4.1+sse4.2",
))]
fn tile_dispatched<'a>(
    pass: &ChannelPass<'a>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    spp: u32,
) -> TileResult {
    tile_loop(pass, keys, tile, spp)
}

/// The tile loop itself, inlined into each build of it.
#[inline(always)]
fn tile_loop(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tile: (u32, u32, u32, u32),
    spp: u32,
) -> TileResult {
    let (x0, y0, w, h) = tile;
    let width = pass.scene.objective.width as u64;
    let mut pixels = vec![0.0; (w * h) as usize];
    let mut unf = vec![0.0; N_BINS];
    let mut filt = vec![0.0; N_BINS];
    let mut visited = 0u64;
    if pass.emits() {
        let inv = 1.0 / spp as f64;
        for ty in 0..h {
            for tx in 0..w {
                let (col, row) = (x0 + tx, y0 + ty);
                let key = pixel_key(keys.0, keys.1, keys.2, row as u64 * width + col as u64);
                let mut acc = 0.0;
                // each sample's ray is drawn one sample ahead (see `ChannelPass::draw`)
                let mut next = pass.draw(col, row, SampleStream::new(key, 0));
                for k in 0..spp {
                    let Some(ray) = next else { break };
                    if k + 1 < spp {
                        next = pass.draw(col, row, SampleStream::new(key, k as u64 + 1));
                    }
                    let s = pass.evaluate(ray, &mut visited);
                    if s.unfiltered != 0.0 {
                        acc += s.pixel;
                        unf[s.bin] += s.unfiltered * inv;
                        filt[s.bin] += s.filtered * inv;
                    }
                }
                pixels[(ty * w + tx) as usize] = acc * inv;
            }
        }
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
    }
}
