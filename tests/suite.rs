//! Every integration test, in one test binary: each file beside this one is a module of it,
//! so the library is linked once for the suite instead of once per file (most of CI's build
//! time). Run one file's tests with `cargo test --test suite <file>::`, for example
//! `cargo test --test suite photophysics::`.

mod common;
mod pg_common;
mod service_common;

mod bench_cluster;
mod bessel;
mod boundaries;
mod camera;
mod diffraction;
mod index_mismatch;
mod layering;
mod omezarr;
mod outputs;
mod photophysics;
mod physics;
mod pivot;
mod python_client;
mod queue;
mod queue_store;
mod reference_data;
mod resume;
mod sampling;
mod scattering;
mod section_cost;
mod service_api;
mod service_errors;
mod service_openapi;
mod service_restart;
mod service_schemathesis;
mod service_security;
mod service_store;
mod service_warnings;
mod service_zarr;
mod sides;
mod slab;
mod spec_errors;
mod spec_schema;
mod specimen_meshes;
mod specimen_ometiff;
mod specimen_parse_errors;
mod specimen_swc;
mod specimen_tissue;
mod specimen_volumes;
mod specimen_warnings;
mod viewer;
