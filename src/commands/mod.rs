//! The command harnesses on top of everything: the physics checks of `lsfm validate`
//! ([`checks`]), the benchmarks ([`bench`], [`bench_noise`], [`bench_specimen`], [`bench_service`]) and
//! `lsfm specimen` ([`specimen`]).

pub mod bench;
pub mod bench_noise;
pub mod bench_service;
pub mod bench_specimen;
pub mod checks;
pub mod specimen;
