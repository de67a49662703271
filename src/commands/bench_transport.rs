//! `lsfm bench-transport`: MCX's standard `cube60` benchmark on the photon-transport
//! kernel (docs/physics.md §14). A homogeneous cube of 60 × 60 × 60 voxels of 1 mm
//! (μa 0.005 /mm, μs 1.0 /mm, g 0.01, n 1.37) with faces matched to the outside (a photon
//! that reaches one leaves and is gone), a pencil beam entering at the centre of one face
//! along its normal, and a 5 ns time gate (c · 5 ns / 1.37 ≈ 1094 mm of path). Reports
//! photons per millisecond (per core), the absorbed, escaped and gated fractions with
//! their standard errors, and the machine.
//!
//! The medium is homogeneous, so the walk goes from collision to collision and never stops
//! at the voxels' faces (a voxel-walking code such as MCX does): the voxels are the
//! benchmark's description, not work done here.

use super::bench::{cpu_seconds, machine};
use super::photon_chunks::{self, Tally};
use crate::physics::transport::cube::MatchedBox;
use crate::physics::transport::tally::Fraction;
use crate::physics::transport::walk::{gate_path_mm, walk, Fate, Medium, Photon};
use crate::rng::{hash_key, SampleStream};
use glam::DVec3;
use serde_json::{json, Value};
use std::time::Instant;

/// The benchmark's photons by default.
pub const DEFAULT_PHOTONS: u64 = 10_000_000;
/// The goal, photons per millisecond per core.
pub const GOAL_PHOTONS_PER_MS_PER_CORE: f64 = 100.0;
/// MCX's own CPU port on this benchmark, as the issue quotes it: about 3 000 photons/ms on
/// 64 cores (128 threads), about 47 per core.
pub const MCX_CPU_PHOTONS_PER_MS_PER_CORE: f64 = 47.0;

const SIDE_MM: f64 = 60.0;
const MU_A: f64 = 0.005;
const MU_S: f64 = 1.0;
const G: f64 = 0.01;
const N: f64 = 1.37;
const GATE_NS: f64 = 5.0;
const SEED: u64 = 60;
const STREAM_DOMAIN: u64 = 0x6375_6265; // "cube"

/// Outcomes of a run of photons, and their scatterings (integers: order-free sums).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CubeCounts {
    pub photons: u64,
    pub absorbed: u64,
    pub escaped: u64,
    pub gated: u64,
    pub scatterings: u64,
}

impl Tally for CubeCounts {
    fn add(&mut self, o: &Self) {
        self.photons += o.photons;
        self.absorbed += o.absorbed;
        self.escaped += o.escaped;
        self.gated += o.gated;
        self.scatterings += o.scatterings;
    }
}

/// Traces `photons` photons of the benchmark on the current rayon pool.
pub fn simulate(photons: u64) -> CubeCounts {
    let cube = MatchedBox {
        lo: DVec3::ZERO,
        hi: DVec3::splat(SIDE_MM),
    };
    let medium = match Medium::new(MU_A, MU_S, G) {
        Ok(m) => m,
        Err(e) => unreachable!("the benchmark's medium is valid: {e}"),
    };
    let gate = gate_path_mm(GATE_NS, N);
    let source = DVec3::new(SIDE_MM / 2.0, SIDE_MM / 2.0, 0.0);
    let key = hash_key(&[SEED, STREAM_DOMAIN]);
    photon_chunks::run(photons, |i, c: &mut CubeCounts| {
        let mut p = Photon::launch(source, DVec3::Z);
        let fate = walk(&cube, &medium, &mut p, gate, &mut SampleStream::new(key, i));
        c.photons += 1;
        c.scatterings += u64::from(p.scatterings);
        match fate {
            Fate::Absorbed => c.absorbed += 1,
            Fate::Escaped(()) => c.escaped += 1,
            Fate::Gated => c.gated += 1,
        }
    })
}

/// Runs the benchmark with `photons` photons (≥ 2) and returns its figures.
pub fn run(photons: u64) -> Value {
    let threads = rayon::current_num_threads();
    let cpu0 = cpu_seconds();
    let t0 = Instant::now();
    let c = simulate(photons);
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let per_ms = photons as f64 / (wall * 1e3);
    let f = |k| Fraction::of_count(k, c.photons);
    json!({
        "benchmark": "cube60",
        "medium": { "side_mm": SIDE_MM, "voxel_mm": 1.0, "mu_a_per_mm": MU_A, "mu_s_per_mm": MU_S,
                    "g": G, "n": N, "boundary": "matched", "time_gate_ns": GATE_NS,
                    "time_gate_path_mm": gate_path_mm(GATE_NS, N) },
        "photons": c.photons,
        "seed": SEED,
        "threads": threads,
        "seconds": wall,
        "cpu_seconds": cpu,
        "photons_per_ms": per_ms,
        "photons_per_ms_per_core": per_ms / threads as f64,
        "photons_per_cpu_ms": if cpu > 0.0 { json!(photons as f64 / (cpu * 1e3)) } else { Value::Null },
        "goal_photons_per_ms_per_core": GOAL_PHOTONS_PER_MS_PER_CORE,
        "mcx_cpu_photons_per_ms_per_core": MCX_CPU_PHOTONS_PER_MS_PER_CORE,
        "absorbed": f(c.absorbed),
        "escaped": f(c.escaped),
        "gated": f(c.gated),
        "scatterings_per_photon": c.scatterings as f64 / c.photons as f64,
        "machine": machine(),
    })
}

/// The figures as text.
pub fn text(v: &Value) -> String {
    let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let frac = |k: &str| {
        format!(
            "{:.4e} ± {:.1e}",
            v[k]["value"].as_f64().unwrap_or(f64::NAN),
            v[k]["standard_error"].as_f64().unwrap_or(f64::NAN)
        )
    };
    let threads = v["threads"].as_u64().unwrap_or(0);
    format!(
        "cube60: 60³ mm, μa 0.005 /mm, μs 1 /mm, g 0.01, n 1.37, matched faces, 5 ns gate ({:.1} mm); {} photons on {} thread{} ({}, {})\n\
         {:.2} s wall, {:.2} s CPU: {:.1} photons/ms, {:.1} photons/ms per core (goal {}, MCX's CPU port about {})\n\
         absorbed {}  escaped {}  gated {}  ({:.1} scatterings per photon)\n",
        v["medium"]["time_gate_path_mm"].as_f64().unwrap_or(f64::NAN),
        v["photons"],
        threads,
        if threads == 1 { "" } else { "s" },
        v["machine"]["description"].as_str().unwrap_or(""),
        v["machine"]["cpu_model"].as_str().unwrap_or(""),
        num("seconds"),
        num("cpu_seconds"),
        num("photons_per_ms"),
        num("photons_per_ms_per_core"),
        GOAL_PHOTONS_PER_MS_PER_CORE,
        MCX_CPU_PHOTONS_PER_MS_PER_CORE,
        frac("absorbed"),
        frac("escaped"),
        frac("gated"),
        num("scatterings_per_photon"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_photon_ends_one_way_and_the_gate_is_about_1094_mm() {
        let c = simulate(2000);
        assert_eq!(c.photons, 2000);
        assert_eq!(c.absorbed + c.escaped + c.gated, 2000);
        assert!((gate_path_mm(GATE_NS, N) - 1094.1).abs() < 0.1);
    }
}
