//! Owen-scrambled Sobol points (docs/physics.md §10.1, eqs. (45)–(47)).
//!
//! A Sobol point's digits are the product of a generator matrix C_j over GF(2) with the
//! bits of its index, eq. (45); the matrices come from the primitive polynomials and
//! initial direction numbers m_k of Joe and Kuo (2008), built once by the recurrence of
//! eq. (46). The nested uniform (Owen) scramble of eq. (47) flips each digit of a point by
//! a random function of the digits above it; [`owen`] does this in one pass of
//! bijections that each change bit k of the bit-reversed word by a function of the bits
//! below it only. The same scramble applied to a sample's index shuffles the order of the
//! points without breaking the nets: indices 0..2ᵐ go to one aligned block of 2ᵐ indices,
//! whose points are a (0, m, 2)-net in the first two dimensions.

/// Joe–Kuo's table (new-joe-kuo-6.21201, dimensions 2–13; dimension 1 is the van der
/// Corput sequence): degree s of the primitive polynomial, its inner coefficients a
/// (a₁ the most significant bit) and the initial direction numbers m₁…m_s.
const JOE_KUO: [(u32, u32, [u32; 5]); 12] = [
    (1, 0, [1, 0, 0, 0, 0]),
    (2, 1, [1, 3, 0, 0, 0]),
    (3, 1, [1, 3, 1, 0, 0]),
    (3, 2, [1, 1, 1, 0, 0]),
    (4, 1, [1, 1, 3, 3, 0]),
    (4, 4, [1, 3, 5, 13, 0]),
    (5, 2, [1, 1, 5, 5, 17]),
    (5, 4, [1, 1, 5, 5, 5]),
    (5, 7, [1, 1, 7, 11, 19]),
    (5, 11, [1, 1, 5, 1, 1]),
    (5, 13, [1, 1, 1, 3, 11]),
    (5, 14, [1, 3, 5, 5, 31]),
];

/// Dimensions of the Sobol sequence this module generates.
pub const DIMENSIONS: usize = JOE_KUO.len() + 1;

/// The generator matrices as 32 columns each: column k is what index bit k adds (XOR) to
/// the point's 32-bit fraction, eq. (45).
const MATRICES: [[u32; 32]; DIMENSIONS] = matrices();

const fn matrices() -> [[u32; 32]; DIMENSIONS] {
    let mut out = [[0u32; 32]; DIMENSIONS];
    // dimension 0: the identity in bit-reversed order (van der Corput)
    let mut k = 0;
    while k < 32 {
        out[0][k] = 1 << (31 - k);
        k += 1;
    }
    let mut j = 0;
    while j < JOE_KUO.len() {
        let (s, a, m0) = JOE_KUO[j];
        let s = s as usize;
        // m_k for k = 1…32 (index k − 1), eq. (46)
        let mut m = [0u32; 32];
        let mut k = 0;
        while k < 32 {
            if k < s {
                m[k] = m0[k];
            } else {
                let mut v = m[k - s] ^ (m[k - s] << s);
                let mut i = 1;
                while i < s {
                    // a_i: bit s − 1 − i of a
                    if (a >> (s - 1 - i)) & 1 == 1 {
                        v ^= m[k - i] << i;
                    }
                    i += 1;
                }
                m[k] = v;
            }
            // v_k = m_k / 2^k as a 32-bit fraction; m_k < 2^k, so the shift never drops bits
            out[j + 1][k] = m[k] << (31 - k);
            k += 1;
        }
        j += 1;
    }
    out
}

/// The 32-bit fraction of Sobol point `index` in dimension `dim` (< [`DIMENSIONS`]):
/// C_dim · bits(index) over GF(2), eq. (45).
#[inline(always)]
pub fn sobol(index: u32, dim: usize) -> u32 {
    if dim == 0 {
        return index.reverse_bits();
    }
    let c = &MATRICES[dim];
    let (mut v, mut x) = (index, 0u32);
    while v != 0 {
        x ^= c[v.trailing_zeros() as usize];
        v &= v - 1;
    }
    x
}

/// A nested uniform scramble of the 32-bit word `x` with bit 31 as the root, eq. (47):
/// bit k of the result is bit k of `x` flipped by a function of `seed` and of the bits of
/// `x` above k. In the bit-reversed word every step below is a bijection that changes bit k
/// by a function of the bits below k only (adding a constant: carries run upward;
/// multiplying by an odd number: x + x·even; XOR with an even multiple of itself), so
/// their composition is such a scramble; the seed enters as additions and as odd
/// multipliers, so that the flips of the leading digits are uniform over seeds (tested).
#[inline(always)]
pub fn owen(x: u32, seed: u32) -> u32 {
    Scramble::new(seed)
        .reversed(x.reverse_bits())
        .reverse_bits()
}

/// The scramble of [`owen`] for one seed, its constants derived once, applied to words in
/// bit-reversed order (bit 0 the root): `owen(x, s) = reversed(x.reverse_bits())
/// .reverse_bits()`, so that chains of scrambles and Sobol matrices need not reverse each
/// word twice.
#[derive(Clone, Copy, Debug)]
pub struct Scramble {
    s1: u32,
    s2: u32,
    s3: u32,
    m1: u32,
    m2: u32,
    e3: u32,
}

impl Scramble {
    #[inline(always)]
    pub fn new(seed: u32) -> Self {
        let s2 = seed.rotate_left(13) ^ 0x2545_f491;
        let m1 = (seed.wrapping_mul(0x8f1b_bcdd) >> 1) | 1;
        let m2 = (s2.wrapping_mul(0xd6e8_feb8 | 1) ^ (seed >> 7)) | 1;
        Self {
            s1: seed,
            s2,
            s3: seed ^ m2,
            m1,
            m2,
            e3: 0x3c6e_f372 ^ (seed << 1),
        }
    }

    /// The scramble of a bit-reversed word: each step changes bit k by a function of the
    /// bits below k only (see [`owen`]).
    #[inline(always)]
    pub fn reversed(&self, mut r: u32) -> u32 {
        r = r.wrapping_add(self.s1);
        r = r.wrapping_mul(self.m1);
        r ^= r.wrapping_mul(0x6a09_e668);
        r = r.wrapping_add(self.s2);
        r ^= r.wrapping_mul(0xbb67_ae86);
        r = r.wrapping_mul(self.m2);
        r ^= r.wrapping_mul(self.e3);
        r.wrapping_add(self.s3)
    }
}

/// Eight words: the sobol sampler computes a pixel's samples eight at a time, in a loop
/// the compiler runs eight lanes wide (exact integer arithmetic, so the same numbers on
/// every CPU as one by one).
pub type Block = [u32; 8];

/// [`sobol1_reversed`] of the aligned block of indices `base..base + 8` (`base` a multiple
/// of 8): the matrix is linear over GF(2) and `base + i = base ⊕ i`, so one look-up for
/// `base` and the columns of the three low bits.
#[inline(always)]
pub fn sobol1_reversed_aligned(base: u32) -> Block {
    let b = sobol1_reversed(base);
    let low = &DIM1_REVERSED[0];
    std::array::from_fn(|i| b ^ low[i])
}

/// Dimension 1's matrix with its columns bit-reversed, as four tables of 256 (the XOR of
/// the columns each byte of an index selects): `sobol1_reversed(j) = sobol(j, 1).reverse_bits()`
/// in four look-ups.
static DIM1_REVERSED: [[u32; 256]; 4] = dim1_tables();

const fn dim1_tables() -> [[u32; 256]; 4] {
    let c = &MATRICES[1];
    let mut t = [[0u32; 256]; 4];
    let mut byte = 0;
    while byte < 4 {
        let mut v = 0;
        while v < 256 {
            let mut x = 0u32;
            let mut b = 0;
            while b < 8 {
                if (v >> b) & 1 == 1 {
                    x ^= c[byte * 8 + b].reverse_bits();
                }
                b += 1;
            }
            t[byte][v] = x;
            v += 1;
        }
        byte += 1;
    }
    t
}

/// `sobol(j, 1).reverse_bits()` by table.
#[inline(always)]
pub fn sobol1_reversed(j: u32) -> u32 {
    let t = &DIM1_REVERSED;
    t[0][(j & 0xff) as usize]
        ^ t[1][((j >> 8) & 0xff) as usize]
        ^ t[2][((j >> 16) & 0xff) as usize]
        ^ t[3][(j >> 24) as usize]
}

/// A 32-bit fraction as a number in [0, 1).
#[inline(always)]
pub fn unit(x: u32) -> f64 {
    x as f64 * (1.0 / 4_294_967_296.0)
}

/// Dimension `dim` of point `index` of the Sobol sequence, its index shuffled by
/// `index_seed` and its digits scrambled by `dim_seed`: uniform in [0, 1) over seeds.
#[inline(always)]
pub fn scrambled(index: u32, dim: usize, index_seed: u32, dim_seed: u32) -> f64 {
    unit(owen(sobol(owen(index, index_seed), dim), dim_seed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::mix64;

    /// Every dimension is a (0, 1)-sequence: each aligned block of 2ᵐ points puts one point
    /// in each interval [i/2ᵐ, (i+1)/2ᵐ) (true of any primitive polynomial and odd mₖ < 2ᵏ,
    /// so this checks the table's entries and the recurrence).
    #[test]
    fn every_dimension_is_stratified_in_one_dimension() {
        for dim in 0..DIMENSIONS {
            for m in 0..=10u32 {
                let n = 1u32 << m;
                for block in [0u32, 3] {
                    let mut seen = vec![false; n as usize];
                    for i in block * n..(block + 1) * n {
                        let cell = if m == 0 {
                            0
                        } else {
                            (sobol(i, dim) >> (32 - m)) as usize
                        };
                        assert!(
                            !seen[cell],
                            "dim {dim}, m {m}, block {block}: cell {cell} twice"
                        );
                        seen[cell] = true;
                    }
                }
            }
        }
    }

    /// Counts of points per elementary box of area 2⁻ᵐ: every box once, for every shape.
    fn is_net(points: &[(u32, u32)], m: u32) -> bool {
        (0..=m).all(|a| {
            let b = m - a;
            let mut count = vec![0u32; 1 << m];
            for &(x, y) in points {
                let cx = if a == 0 { 0 } else { x >> (32 - a) };
                let cy = if b == 0 { 0 } else { y >> (32 - b) };
                count[((cx << b) | cy) as usize] += 1;
            }
            count.iter().all(|&c| c == 1)
        })
    }

    /// Dimensions 0 and 1 form a (0, 2)-sequence; scrambling the digits and shuffling the
    /// index (both by [`owen`]) keep every prefix of 2ᵐ points a (0, m, 2)-net.
    #[test]
    fn first_two_dimensions_are_nets_scrambled_and_shuffled() {
        for seed in 0..20u64 {
            let h = mix64(seed);
            let (si, s0, s1) = (h as u32, (h >> 32) as u32, mix64(h) as u32);
            for m in 0..=9u32 {
                let n = 1u32 << m;
                let plain: Vec<(u32, u32)> = (0..n).map(|i| (sobol(i, 0), sobol(i, 1))).collect();
                assert!(is_net(&plain, m), "plain, m {m}");
                let pts: Vec<(u32, u32)> = (0..n)
                    .map(|i| {
                        let j = owen(i, si);
                        (owen(sobol(j, 0), s0), owen(sobol(j, 1), s1))
                    })
                    .collect();
                assert!(is_net(&pts, m), "seed {seed}, m {m}");
            }
        }
    }

    #[test]
    fn the_fast_paths_equal_the_definitions() {
        for t in 0..2000u64 {
            let h = mix64(t);
            let k = (mix64(h ^ 1) as u32) >> (t % 32);
            assert_eq!(sobol1_reversed(k), sobol(k, 1).reverse_bits());
            let base = k & !7;
            let aligned = sobol1_reversed_aligned(base);
            for (i, &a) in aligned.iter().enumerate() {
                assert_eq!(a, sobol(base + i as u32, 1).reverse_bits());
            }
        }
    }

    #[test]
    fn owen_is_a_bijection_that_keeps_prefixes() {
        // a nested scramble maps every aligned block of 2^k words onto an aligned block
        let seed = 0x1234_5678;
        for k in [1u32, 4, 8] {
            let n = 1u32 << k;
            for block in [0u32, 7, 1000] {
                let out: Vec<u32> = (block * n..(block + 1) * n)
                    .map(|x| owen(x, seed))
                    .collect();
                let hi = out[0] >> k;
                assert!(out.iter().all(|y| y >> k == hi), "k {k}, block {block}");
                let mut low: Vec<u32> = out.iter().map(|y| y & (n - 1)).collect();
                low.sort_unstable();
                assert!(low.iter().enumerate().all(|(i, &y)| y == i as u32));
            }
        }
    }

    /// An Owen scramble flips digit ℓ + 1 by an independent fair coin for each value of the
    /// ℓ digits above it: over seeds, the flip pattern of levels 0–3 (a function of the
    /// 2^ℓ prefixes) must be uniform over all 2^(2^ℓ) patterns.
    #[test]
    fn leading_digit_flips_are_uniform_over_seeds() {
        let seeds = 1u64 << 17;
        for level in 0..=3u32 {
            let prefixes = 1u32 << level;
            let patterns = 1usize << prefixes;
            let mut count = vec![0u32; patterns];
            for s in 0..seeds {
                let seed = mix64(s ^ 0xabcdef) as u32;
                let mut pattern = 0usize;
                for p in 0..prefixes {
                    // the word with prefix p in its top `level` bits, digit level+1 = 0
                    let x = if level == 0 { 0 } else { p << (32 - level) };
                    let flip = (owen(x, seed) >> (31 - level)) & 1;
                    pattern |= (flip as usize) << p;
                }
                count[pattern] += 1;
            }
            let expected = seeds as f64 / patterns as f64;
            let sd = (expected * (1.0 - 1.0 / patterns as f64)).sqrt();
            for (p, &c) in count.iter().enumerate() {
                // 5 standard deviations of a binomial count (256 patterns at most)
                assert!(
                    (c as f64 - expected).abs() < 5.0 * sd,
                    "level {level}, pattern {p}: {c} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn scrambled_points_are_uniform_over_seeds() {
        // mean and variance of one point over seeds: 1/2 and 1/12 (standard errors
        // 1/√(12 n) = 1.3e-3 and 1.2e-3 for n = 50 000; 5 sigma)
        let n = 50_000u64;
        for (index, dim) in [(0u32, 0usize), (5, 1), (1000, 2)] {
            let (mut s, mut s2) = (0.0, 0.0);
            for k in 0..n {
                let h = mix64(k);
                let u = scrambled(index, dim, h as u32, (h >> 32) as u32);
                s += u;
                s2 += u * u;
            }
            let m = s / n as f64;
            let v = s2 / n as f64 - m * m;
            assert!((m - 0.5).abs() < 6.5e-3, "{index} {dim}: mean {m}");
            assert!((v - 1.0 / 12.0).abs() < 6e-3, "{index} {dim}: variance {v}");
        }
    }
}
