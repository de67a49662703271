//! `lsfm`, the in silico light sheet fluorescence microscope.
//!
//! A job spec ([`spec`], JSON, docs/jobspec.md) is validated, then built into a
//! [`render::Scene`]: the annotated fluorescent volume ([`specimen`]) with its dyes, the
//! light sheet, the objective and camera ([`physics`]). The renderer ([`render`]) forward-
//! computes each section of the z-stack with the camera-side Monte Carlo estimator of
//! docs/physics.md §10, counted in photons, and the [`output`] writers turn sections into
//! EXR, PNG and JSON files. [`validate`] runs the checks of docs/physics.md §12; [`bench`]
//! measures the renderer; the command line lives in [`cli`].

// Which module may use which: the layers of ARCHITECTURE.md ("Layers"), kept true by
// tests/layering.rs.
pub mod cli;
pub mod commands;
pub mod files;
pub mod job;
pub mod machine;
pub mod output;
pub mod physics;
pub mod queue;
pub mod render;
pub mod rng;
pub mod scene;
pub mod service;
pub mod spec;
pub mod specimen;
