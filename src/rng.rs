//! Counter-based sampling: every random number is a hash of (seed, section, channel, pixel,
//! sample index, dimension), so a job's output depends only on its spec and seed, never on
//! threads or scheduling. No generator state is carried between samples.

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// Hash of a key of several words.
#[inline]
pub fn hash_key(words: &[u64]) -> u64 {
    let mut h = 0x6c73_666d_u64; // "lsfm"
    for w in words {
        h = mix64(h ^ w.wrapping_mul(GOLDEN).wrapping_add(GOLDEN));
    }
    h
}

/// Top 53 bits as a uniform number in [0, 1).
#[inline]
pub fn to_unit(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `N` uniform numbers from a key.
pub fn hash_uniforms<const N: usize>(words: &[u64]) -> [f64; N] {
    let h = hash_key(words);
    std::array::from_fn(|i| to_unit(mix64(h.wrapping_add((i as u64 + 1).wrapping_mul(GOLDEN)))))
}

/// The stream of one camera sample: dimension d gives `mix64(base + (d+1)·φ)`.
#[derive(Clone, Copy, Debug)]
pub struct SampleStream {
    base: u64,
    next_dim: u64,
}

impl SampleStream {
    /// The stream of sample `sample` of the pixel whose key is `pixel_key`.
    #[inline]
    pub fn new(pixel_key: u64, sample: u64) -> Self {
        Self {
            base: mix64(pixel_key ^ sample.wrapping_mul(GOLDEN)),
            next_dim: 0,
        }
    }

    /// The hash of the next dimension.
    #[inline]
    fn next_hash(&mut self) -> u64 {
        self.next_dim += 1;
        mix64(self.base.wrapping_add(self.next_dim.wrapping_mul(GOLDEN)))
    }

    /// The next uniform number in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        to_unit(self.next_hash())
    }

    /// The next two uniform numbers in [0, 1), 32 bits each from one hash: for the
    /// dimensions (pixel position, disc point) where 2⁻³² is far below any length scale.
    #[inline]
    pub fn uniform_pair(&mut self) -> (f64, f64) {
        let x = self.next_hash();
        const UNIT32: f64 = 1.0 / (1u64 << 32) as f64;
        ((x >> 32) as f64 * UNIT32, (x & 0xffff_ffff) as f64 * UNIT32)
    }
}

/// Key of a pixel of a section and channel of a job.
#[inline]
pub fn pixel_key(seed: u64, section: u64, channel: u64, pixel: u64) -> u64 {
    hash_key(&[seed, section, channel, pixel])
}

/// Walker/Vose alias table over discrete bins: O(1) sampling from one uniform number.
#[derive(Clone, Debug)]
pub struct AliasTable {
    prob: Vec<f64>,
    alias: Vec<u32>,
    /// Normalised probability of each bin.
    pub pmf: Vec<f64>,
}

impl AliasTable {
    /// From non-negative weights with a positive sum.
    pub fn new(weights: &[f64]) -> Option<Self> {
        let total: f64 = weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) || weights.iter().any(|w| *w < 0.0) {
            return None;
        }
        let n = weights.len();
        let pmf: Vec<f64> = weights.iter().map(|w| w / total).collect();
        let mut scaled: Vec<f64> = pmf.iter().map(|p| p * n as f64).collect();
        let mut prob = vec![1.0; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
            prob[s] = scaled[s];
            alias[s] = l as u32;
            scaled[l] -= 1.0 - scaled[s];
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        Some(Self { prob, alias, pmf })
    }

    /// A bin from a uniform number in [0, 1).
    #[inline]
    pub fn sample(&self, u: f64) -> usize {
        let n = self.prob.len();
        let t = u * n as f64;
        let i = (t as usize).min(n - 1);
        if t - (i as f64) < self.prob[i] {
            i
        } else {
            self.alias[i] as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_have_mean_one_half_and_variance_one_twelfth() {
        let n = 200_000u64;
        let (mut s, mut s2) = (0.0, 0.0);
        let mut st = SampleStream::new(pixel_key(1, 2, 3, 4), 0);
        for k in 0..n {
            let u = if k % 2 == 0 {
                st.uniform()
            } else {
                SampleStream::new(pixel_key(1, 2, 3, k), k).uniform()
            };
            s += u;
            s2 += u * u;
        }
        let m = s / n as f64;
        let var = s2 / n as f64 - m * m;
        // standard error of the mean: sqrt(1/12/n) = 6.5e-4; 5 sigma
        assert!((m - 0.5).abs() < 3.3e-3, "{m}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "{var}");
        // both halves of a pair: same mean, and uncorrelated (standard error of the
        // covariance: sqrt((1/9 − 1/16)/n) = 4.9e-4; 5 sigma)
        let (mut su, mut sv, mut suv) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let (u, v) = SampleStream::new(pixel_key(1, 2, 3, k), k).uniform_pair();
            su += u;
            sv += v;
            suv += u * v;
        }
        let (mu, mv) = (su / n as f64, sv / n as f64);
        assert!(
            (mu - 0.5).abs() < 3.3e-3 && (mv - 0.5).abs() < 3.3e-3,
            "{mu} {mv}"
        );
        let cov = suv / n as f64 - mu * mv;
        assert!(cov.abs() < 2.5e-3, "{cov}");
    }

    #[test]
    fn alias_table_histogram_matches_its_weights() {
        let w = [1.0, 0.0, 3.0, 6.0];
        let t = AliasTable::new(&w).unwrap();
        let n = 100_000;
        let mut h = [0usize; 4];
        for i in 0..n {
            h[t.sample((i as f64 + 0.5) / n as f64)] += 1;
        }
        for k in 0..4 {
            let p = w[k] / 10.0;
            // stratified inputs: the histogram is exact up to one count per bin boundary
            assert!(
                (h[k] as f64 / n as f64 - p).abs() < 1e-3,
                "bin {k}: {}",
                h[k]
            );
        }
        assert!(AliasTable::new(&[0.0, 0.0]).is_none());
    }
}
