//! Photons in parallel with a result that does not depend on threads: photon i's random
//! numbers are keyed by (seed, i) by the caller, the photons are cut into chunks of a fixed
//! size, each chunk is tallied in photon order on one thread, and the chunks' tallies are
//! added in chunk order. Shared by `lsfm slab` and `lsfm bench-transport`.

use rayon::prelude::*;

/// Photons per chunk: large enough that a chunk's tally costs nothing next to its walks,
/// small enough to balance 2–128 threads on 10⁶ photons.
pub const CHUNK: u64 = 1 << 13;

/// A tally that chunks add up.
pub trait Tally: Default + Send {
    /// Adds another chunk's tally into this one.
    fn add(&mut self, other: &Self);
}

impl Tally for crate::physics::transport::slab::SlabCounts {
    fn add(&mut self, other: &Self) {
        crate::physics::transport::slab::SlabCounts::add(self, other);
    }
}

/// Runs `photon(i, &mut tally)` for i in 0..photons on the current rayon pool and returns
/// the sum of the chunks' tallies taken in chunk order.
pub fn run<T: Tally>(photons: u64, photon: impl Fn(u64, &mut T) + Sync) -> T {
    let chunks = photons.div_ceil(CHUNK);
    let parts: Vec<T> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut t = T::default();
            for i in c * CHUNK..((c + 1) * CHUNK).min(photons) {
                photon(i, &mut t);
            }
            t
        })
        .collect();
    let mut total = T::default();
    for p in &parts {
        total.add(p);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floating-point sum, whose value depends on the order of its terms.
    #[derive(Default)]
    struct Sum(f64, u64);
    impl Tally for Sum {
        fn add(&mut self, o: &Self) {
            self.0 += o.0;
            self.1 += o.1;
        }
    }

    #[test]
    fn every_photon_is_run_once_and_the_sum_is_the_same_on_any_pool() {
        let n = 5 * CHUNK + 17;
        let f = |i: u64, t: &mut Sum| {
            t.0 += 1.0 / (1.0 + i as f64).powf(1.3);
            t.1 += i;
        };
        let sums: Vec<(u64, u64)> = [1, 2, 3]
            .iter()
            .map(|&k| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(k)
                    .build()
                    .unwrap();
                let s = pool.install(|| run(n, f));
                (s.0.to_bits(), s.1)
            })
            .collect();
        assert_eq!(sums[0].1, n * (n - 1) / 2);
        assert!(sums.iter().all(|s| *s == sums[0]), "{sums:?}");
        assert_eq!(run(0, f).1, 0);
    }
}
