//! Adaptive sampling toward a target relative noise (docs/physics.md §10.2, eqs. (50)–(52)).
//!
//! Every tile takes its samples in batches whose boundaries double (b₀, 2b₀, 4b₀, … up to
//! the cap `samples_per_pixel`); after each batch past the first, each pixel's error is
//! estimated from the difference of its two halves (the samples before the batch and the
//! batch itself, eq. (50)), and a tile stops once the RMS of its pixels' relative errors,
//! over the pixels above 1 % of the image's brightest, is at most the target (eq. (51)).
//! All tiles run one batch in parallel, then the decisions are taken in tile order from
//! the image as it stands: a decision depends only on the samples, never on threads, so
//! the bytes of a section are the same for any thread count.

use super::film::{half_error2, render_batch, Batch, TileResult};
use super::integrator::ChannelPass;
use crate::physics::spectrum::N_BINS;
use crate::spec::SamplerSpec;
use rayon::prelude::*;

/// Pixels below this fraction of the image's brightest count neither in a tile's stop rule
/// nor in the section's estimated noise (the same mask as `lsfm bench --noise`).
pub const BRIGHT_FRACTION: f64 = 0.01;

/// Samples before the first decision: the first two batches end at
/// `FIRST_BATCH` and 2 · `FIRST_BATCH` (fewer where the cap is smaller).
pub const FIRST_BATCH: u32 = 4;

/// The relative noise of an image estimated from its pixels' means and squared errors
/// (eq. (51)): √(mean of e²/m² over the pixels with m above [`BRIGHT_FRACTION`] of
/// `max`). `None` when no pixel is that bright or an error is unknown (one sample).
pub fn relative_noise(means: &[f64], error2: &[f64], max: f64) -> Option<f64> {
    let thr = BRIGHT_FRACTION * max;
    let (mut s, mut n) = (0.0, 0usize);
    for (&m, &e2) in means.iter().zip(error2) {
        if m > thr && m > 0.0 {
            s += e2 / (m * m);
            n += 1;
        }
    }
    (n > 0 && s.is_finite()).then(|| (s / n as f64).sqrt())
}

/// The batch boundaries for a cap of `spp` samples per pixel: b₀ = min(FIRST_BATCH,
/// ⌊spp/2⌋) (at least 1), then doubling, the last one the cap.
pub fn batch_ends(spp: u32) -> Vec<u32> {
    let mut ends = vec![FIRST_BATCH.min(spp / 2).max(1).min(spp)];
    while let Some(&last) = ends.last() {
        if last >= spp {
            break;
        }
        ends.push(last.saturating_mul(2).min(spp));
    }
    ends
}

/// A tile's running sums.
struct TileState {
    tile: (u32, u32, u32, u32),
    /// Σ over the samples taken, per pixel; and Σ before the last batch.
    sums: Vec<f64>,
    before: Vec<f64>,
    unf: Vec<f64>,
    filt: Vec<f64>,
    visited: u64,
    /// Samples taken, and before the last batch.
    n: u32,
    n_before: u32,
    done: bool,
}

impl TileState {
    fn add(&mut self, b: Batch, end: u32) {
        self.before.copy_from_slice(&self.sums);
        self.n_before = self.n;
        for (s, x) in self.sums.iter_mut().zip(&b.sums) {
            *s += x;
        }
        for k in 0..N_BINS {
            self.unf[k] += b.film_unfiltered[k];
            self.filt[k] += b.film_filtered[k];
        }
        self.visited += b.voxels_visited;
        self.n = end;
    }

    fn error2(&self, i: usize) -> f64 {
        half_error2(
            self.before[i],
            self.n_before,
            self.sums[i] - self.before[i],
            self.n - self.n_before,
        )
    }

    fn result(self) -> TileResult {
        let inv = if self.n > 0 { 1.0 / self.n as f64 } else { 0.0 };
        let (x0, y0, w, h) = self.tile;
        let error2 = (0..self.sums.len()).map(|i| self.error2(i)).collect();
        TileResult {
            x0,
            y0,
            w,
            h,
            pixels: self.sums.iter().map(|s| s * inv).collect(),
            film_unfiltered: self.unf.iter().map(|s| s * inv).collect(),
            film_filtered: self.filt.iter().map(|s| s * inv).collect(),
            voxels_visited: self.visited,
            samples_per_pixel: self.n,
            error2,
        }
    }
}

/// Renders the tiles of a channel pass adaptively: at most `spp` samples per pixel, each
/// tile stopping at `target` relative noise (eq. (51)). `on_batch` is told the samples of
/// each batch as it ends and may ask to stop (returns false): then `None`.
pub fn render_tiles(
    pass: &ChannelPass<'_>,
    keys: (u64, u64, u64),
    tiles: &[(u32, u32, u32, u32)],
    spp: u32,
    target: f64,
    sampler: SamplerSpec,
    on_batch: impl Fn(u64) -> bool + Sync,
) -> Option<Vec<TileResult>> {
    let mut state: Vec<TileState> = tiles
        .iter()
        .map(|&t| {
            let n = (t.2 * t.3) as usize;
            TileState {
                tile: t,
                sums: vec![0.0; n],
                before: vec![0.0; n],
                unf: vec![0.0; N_BINS],
                filt: vec![0.0; N_BINS],
                visited: 0,
                n: 0,
                n_before: 0,
                done: false,
            }
        })
        .collect();
    for (j, &end) in batch_ends(spp).iter().enumerate() {
        let cancelled = std::sync::atomic::AtomicBool::new(false);
        let batches: Vec<Option<Batch>> = state
            .par_iter()
            .map(|s| {
                if s.done || cancelled.load(std::sync::atomic::Ordering::Relaxed) {
                    return None;
                }
                let b = render_batch(pass, keys, s.tile, (s.n, end), sampler);
                if !on_batch(s.tile.2 as u64 * s.tile.3 as u64 * (end - s.n) as u64) {
                    cancelled.store(true, std::sync::atomic::Ordering::Relaxed);
                }
                Some(b)
            })
            .collect();
        if cancelled.into_inner() {
            return None;
        }
        for (s, b) in state.iter_mut().zip(batches) {
            if let Some(b) = b {
                s.add(b, end);
            }
        }
        if j == 0 {
            continue;
        }
        // the decisions, in tile order, from the image as it stands (eq. (51))
        let max = state
            .iter()
            .flat_map(|s| s.sums.iter().map(move |x| x / s.n.max(1) as f64))
            .fold(0.0, f64::max);
        for s in state.iter_mut().filter(|s| !s.done) {
            let inv = 1.0 / s.n as f64;
            let means: Vec<f64> = s.sums.iter().map(|x| x * inv).collect();
            let e2: Vec<f64> = (0..means.len()).map(|i| s.error2(i)).collect();
            s.done = s.n >= spp
                || match relative_noise(&means, &e2, max) {
                    // no pixel that counts: nothing to refine
                    None => true,
                    Some(r) => r <= target,
                };
        }
        if state.iter().all(|s| s.done) {
            break;
        }
    }
    Some(state.into_iter().map(TileState::result).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_double_up_to_the_cap() {
        assert_eq!(batch_ends(1), [1]);
        assert_eq!(batch_ends(2), [1, 2]);
        assert_eq!(batch_ends(5), [2, 4, 5]);
        assert_eq!(batch_ends(8), [4, 8]);
        assert_eq!(batch_ends(100), [4, 8, 16, 32, 64, 100]);
    }

    #[test]
    fn relative_noise_counts_bright_pixels_only() {
        // two bright pixels with relative errors 0.1 and 0.2, one below 1 % of the max
        let m = [100.0, 50.0, 0.5];
        let e2 = [0.01 * 100.0 * 100.0, 0.04 * 50.0 * 50.0, 1.0];
        let r = relative_noise(&m, &e2, 100.0).unwrap();
        assert!((r - (0.025f64).sqrt()).abs() < 1e-12, "{r}");
        assert_eq!(relative_noise(&[0.0; 3], &[0.0; 3], 0.0), None);
    }
}
