//! The command harnesses on top of everything: the physics checks of `lsfm validate`
//! ([`checks`]), the benchmarks ([`bench`], [`bench_noise`], [`bench_specimen`],
//! [`bench_service`], [`bench_transport`], [`bench_cluster`] with its throwaway database
//! [`pg_cluster`]), `lsfm specimen` ([`specimen`]) and `lsfm slab`
//! ([`slab`], with [`photon_chunks`], the thread-independent photon loop it shares with
//! `bench_transport`).

pub mod bench;
pub mod bench_cluster;
pub mod bench_noise;
pub mod bench_scattering;
pub mod bench_service;
pub mod bench_specimen;
pub mod bench_transport;
pub mod checks;
pub mod checks_boundaries;
pub mod checks_diffraction;
pub mod checks_index_mismatch;
pub mod checks_scattering;
pub mod checks_sheets;
pub mod checks_steps;
pub mod checks_transport;
pub mod pg_cluster;
pub mod photon_chunks;
pub mod psf_export;
pub mod slab;
pub mod specimen;
