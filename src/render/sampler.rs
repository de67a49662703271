//! Where a camera sample's random numbers come from (docs/physics.md §10.1): the
//! `independent` sampler (a counter-based hash per dimension, [`SampleStream`]) or the
//! `sobol` sampler (Owen-scrambled Sobol points, padded per dimension group). Either is a
//! pure function of (seed, section, channel, pixel, sample index, dimension): never of
//! threads or of the order tiles run in.
//!
//! The sobol sampler's dimension groups are the film point (2-D), the aperture point
//! (2-D), the wavelength (1-D) and the first distance along the ray past the sheet (1-D,
//! ratio tracking's first tentative collision). Each group takes the first two (or one)
//! dimensions of the Sobol sequence, with its own digit scramble per dimension and its
//! own shuffle of the sample index, both keyed by the pixel and the group (eq. (48)), so
//! the groups are independent of each other while each is stratified over the pixel's
//! samples. Further numbers (ratio tracking's later collisions) come from a hash stream.

use super::sobol::{self, Block, Scramble};
use crate::physics::objective::Cone;
use crate::rng::{hash_key, mix64, SampleStream};

/// The random numbers one camera sample consumes, by what they are for.
pub trait Dims: Copy {
    /// The point in the pixel, (u, v) ∈ [0, 1)².
    fn film(&mut self) -> (f64, f64);
    /// The direction in the objective's cone, cosine-distributed (eq. (25)).
    fn direction(&mut self, cone: &Cone) -> [f64; 3];
    /// The uniform number that picks the wavelength bin.
    fn wavelength(&mut self) -> f64;
    /// The first uniform number of the walk past the sheet.
    fn distance(&mut self) -> f64;
    /// Any further uniform number.
    fn uniform(&mut self) -> f64;
}

/// The samples of one pixel.
pub trait PixelSampler {
    type Stream: Dims;
    /// The sampler of the pixel whose key is `pixel_key` (`rng::pixel_key`).
    fn new(pixel_key: u64) -> Self;
    /// The random numbers of sample `k`.
    fn stream(&mut self, k: u32) -> Self::Stream;
}

/// Today's sampler: every dimension a hash of the pixel's key, the sample and the
/// dimension's position in the stream (the bytes of every job before samplers existed).
impl Dims for SampleStream {
    #[inline(always)]
    fn film(&mut self) -> (f64, f64) {
        self.uniform_pair()
    }
    #[inline(always)]
    fn direction(&mut self, cone: &Cone) -> [f64; 3] {
        cone.sample(|| self.uniform_pair())
    }
    #[inline(always)]
    fn wavelength(&mut self) -> f64 {
        SampleStream::uniform(self)
    }
    #[inline(always)]
    fn distance(&mut self) -> f64 {
        SampleStream::uniform(self)
    }
    #[inline(always)]
    fn uniform(&mut self) -> f64 {
        SampleStream::uniform(self)
    }
}

/// The independent sampler of one pixel.
#[derive(Clone, Copy, Debug)]
pub struct Independent {
    key: u64,
}

impl PixelSampler for Independent {
    type Stream = SampleStream;
    #[inline(always)]
    fn new(pixel_key: u64) -> Self {
        Self { key: pixel_key }
    }
    #[inline(always)]
    fn stream(&mut self, k: u32) -> SampleStream {
        SampleStream::new(self.key, k as u64)
    }
}

/// The dimension groups of the sobol sampler and the seeds each takes: an index shuffle
/// and one digit scramble per dimension.
const FILM: usize = 0;
const APERTURE: usize = 3;
const WAVELENGTH: usize = 6;
const DISTANCE: usize = 8;
const SEEDS: usize = 10;

/// Keeps the hash stream of the sobol sampler's further numbers apart from the
/// independent sampler's stream of the same pixel and sample.
const REST_KEY: u64 = 0x736f_626f_6c5f_7273; // "sobol_rs"

/// The groups' seeds of one pixel, at the positions above: independent hashes of (pixel
/// key, group), eq. (48).
#[inline(always)]
fn group_seeds(pixel_key: u64) -> [u32; SEEDS] {
    let group = |g: u64| hash_key(&[pixel_key, g]);
    let (f, a, w, d) = (group(1), group(2), group(3), group(4));
    let (f2, a2) = (mix64(f), mix64(a));
    [
        f as u32,
        (f >> 32) as u32,
        f2 as u32,
        a as u32,
        (a >> 32) as u32,
        a2 as u32,
        w as u32,
        (w >> 32) as u32,
        d as u32,
        (d >> 32) as u32,
    ]
}

/// The sobol sampler of one pixel: the scrambles of its dimension groups (eq. (48)), and
/// the numbers of the block of eight samples it computed last.
#[derive(Clone, Copy, Debug)]
pub struct Sobol {
    scrambles: [Scramble; SEEDS],
    /// The first sample of the block in `words` (a multiple of 8), or `u32::MAX` before
    /// the first.
    block: u32,
    /// Per group dimension (film 0 and 1, aperture 0 and 1, wavelength, distance), the
    /// 32-bit fractions of the block's eight samples.
    words: [Block; 6],
    rest: u64,
}

impl Sobol {
    /// The numbers of samples `base..base + 8` (`base` a multiple of 8), eqs. (47)–(48):
    /// with O the scramble of [`sobol::owen`], the film group (O(x₀(k)), O(x₁(k))), and for
    /// each other group j = O(k; s_idx) and its dimensions O(x_d(j)). In the bit-reversed
    /// domain where the scrambles work, x₀(j) reversed is j itself, so each group is a
    /// chain of scrambles and bit reversals, each step done to eight samples at once.
    #[inline(always)]
    fn fill(&mut self, base: u32) {
        let s = &self.scrambles;
        let w = &mut self.words;
        // dimension 1 of the film group, in order: one look-up for the block (see
        // `sobol1_reversed_aligned`)
        let film1 = sobol::sobol1_reversed_aligned(base);
        // one sample per iteration, the same steps in every iteration: a loop the
        // compiler runs eight samples wide
        for i in 0..8 {
            let k = base | i as u32;
            let kr = k.reverse_bits();
            let ja = s[APERTURE].reversed(kr).reverse_bits();
            let jw = s[WAVELENGTH].reversed(kr).reverse_bits();
            let jd = s[DISTANCE].reversed(kr).reverse_bits();
            w[0][i] = s[FILM + 1].reversed(k).reverse_bits();
            w[1][i] = s[FILM + 2].reversed(film1[i]).reverse_bits();
            w[2][i] = s[APERTURE + 1].reversed(ja).reverse_bits();
            w[3][i] = s[APERTURE + 2]
                .reversed(sobol::sobol1_reversed(ja))
                .reverse_bits();
            w[4][i] = s[WAVELENGTH + 1].reversed(jw).reverse_bits();
            w[5][i] = s[DISTANCE + 1].reversed(jd).reverse_bits();
        }
        self.block = base;
    }
}

impl PixelSampler for Sobol {
    type Stream = SobolStream;
    #[inline(always)]
    fn new(pixel_key: u64) -> Self {
        Self {
            scrambles: group_seeds(pixel_key).map(Scramble::new),
            block: u32::MAX,
            words: [[0; 8]; 6],
            rest: pixel_key ^ REST_KEY,
        }
    }
    #[inline(always)]
    fn stream(&mut self, k: u32) -> SobolStream {
        if k & !7 != self.block {
            self.fill(k & !7);
        }
        let i = (k & 7) as usize;
        SobolStream {
            words: [
                self.words[0][i],
                self.words[1][i],
                self.words[2][i],
                self.words[3][i],
                self.words[4][i],
                self.words[5][i],
            ],
            k,
            rest_key: self.rest,
            rest: None,
        }
    }
}

/// The numbers of one sample of the sobol sampler: the 32-bit fractions of the film
/// point, the aperture point, the wavelength and the first distance, in that order.
#[derive(Clone, Copy, Debug)]
pub struct SobolStream {
    words: [u32; 6],
    /// The sample index and the key of the hash stream of further numbers, made when
    /// first asked for (rarely).
    k: u32,
    rest_key: u64,
    rest: Option<SampleStream>,
}

impl Dims for SobolStream {
    #[inline(always)]
    fn film(&mut self) -> (f64, f64) {
        (sobol::unit(self.words[0]), sobol::unit(self.words[1]))
    }
    #[inline(always)]
    fn direction(&mut self, cone: &Cone) -> [f64; 3] {
        cone.map_square(sobol::unit(self.words[2]), sobol::unit(self.words[3]))
    }
    #[inline(always)]
    fn wavelength(&mut self) -> f64 {
        sobol::unit(self.words[4])
    }
    #[inline(always)]
    fn distance(&mut self) -> f64 {
        sobol::unit(self.words[5])
    }
    #[inline(always)]
    fn uniform(&mut self) -> f64 {
        let (key, k) = (self.rest_key, self.k);
        self.rest
            .get_or_insert_with(|| SampleStream::new(key, k as u64))
            .uniform()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::pixel_key;

    /// The film points of 2ᵐ samples of a pixel fill every elementary box of area 2⁻ᵐ once
    /// (the stratification the sampler is for), and so do the aperture's square points;
    /// the two groups are not the same points (their scrambles differ).
    #[test]
    fn a_pixels_film_and_aperture_points_are_nets() {
        for px in 0..4u64 {
            let mut s = Sobol::new(pixel_key(9, 1, 0, px));
            let n = 64u32;
            let mut film = vec![0u32; 64];
            let mut ap = vec![0u32; 64];
            let mut same = 0;
            for k in 0..n {
                let mut st = s.stream(k);
                let (u, v) = st.film();
                film[(u * 8.0) as usize * 8 + (v * 8.0) as usize] += 1;
                let (a, b) = (sobol::unit(st.words[2]), sobol::unit(st.words[3]));
                ap[(a * 8.0) as usize * 8 + (b * 8.0) as usize] += 1;
                same += (u == a) as u32;
                // the 1-D groups: one sample per interval of 1/64
                assert!(st.wavelength() < 1.0 && st.distance() < 1.0);
            }
            assert!(film.iter().all(|&c| c == 1), "{film:?}");
            assert!(ap.iter().all(|&c| c == 1), "{ap:?}");
            assert!(same < 2);
        }
    }

    /// The lane-parallel stream gives the numbers of eqs. (47)–(48) as written: film
    /// (O(x₀(k); s₁), O(x₁(k); s₂)), and O(x_d(O(k; s_idx)); s_d) for the other groups.
    #[test]
    fn the_stream_is_the_definition() {
        use sobol::{owen, sobol as x};
        for px in 0..64u64 {
            let key = pixel_key(11, 2, 1, px * 7919);
            let (mut pixel, s) = (Sobol::new(key), group_seeds(key));
            for t in 0..64u64 {
                let k = (mix64(px ^ t << 8) as u32) >> (t % 32);
                let (ja, jw, jd) = (
                    owen(k, s[APERTURE]),
                    owen(k, s[WAVELENGTH]),
                    owen(k, s[DISTANCE]),
                );
                let expected = [
                    owen(x(k, 0), s[FILM + 1]),
                    owen(x(k, 1), s[FILM + 2]),
                    owen(x(ja, 0), s[APERTURE + 1]),
                    owen(x(ja, 1), s[APERTURE + 2]),
                    owen(x(jw, 0), s[WAVELENGTH + 1]),
                    owen(x(jd, 0), s[DISTANCE + 1]),
                ];
                assert_eq!(pixel.stream(k).words, expected, "pixel {px}, sample {k}");
            }
        }
    }

    #[test]
    fn one_dimensional_groups_are_stratified() {
        let mut s = Sobol::new(pixel_key(3, 0, 1, 17));
        let n = 32u32;
        let mut w = vec![0u32; n as usize];
        let mut d = vec![0u32; n as usize];
        for k in 0..n {
            let mut st = s.stream(k);
            w[(st.wavelength() * n as f64) as usize] += 1;
            d[(st.distance() * n as f64) as usize] += 1;
        }
        assert!(w.iter().all(|&c| c == 1) && d.iter().all(|&c| c == 1));
    }

    /// Across pixels, the film point of sample 0 and its wavelength number are uncorrelated
    /// (different groups are padded apart): covariance 0 within 5 standard errors
    /// (√(1/144/n) = 4.2e-4 for n = 40 000 independent pixels).
    #[test]
    fn groups_are_uncorrelated_across_pixels() {
        let n = 40_000u64;
        let (mut su, mut sw, mut suw) = (0.0, 0.0, 0.0);
        for px in 0..n {
            let mut pixel = Sobol::new(pixel_key(5, 0, 0, px));
            let mut st = pixel.stream(3);
            let (u, _) = st.film();
            let w = st.wavelength();
            su += u;
            sw += w;
            suw += u * w;
        }
        let (mu, mw) = (su / n as f64, sw / n as f64);
        let cov = suw / n as f64 - mu * mw;
        let se = (1.0 / 144.0 / n as f64).sqrt();
        assert!(cov.abs() < 5.0 * se, "{cov}");
        assert!((mu - 0.5).abs() < 5.0 * (1.0 / 12.0 / n as f64).sqrt());
    }
}
