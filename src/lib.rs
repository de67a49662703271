//! `lsfm`, the in silico light sheet fluorescence microscope.
//!
//! A job spec ([`spec`], JSON, ../shared/JOBSPEC.md) is validated, then built into a
//! [`render::Scene`]: the annotated fluorescent volume ([`specimen`]) with its dyes, the
//! light sheet, the objective and camera ([`physics`]). The renderer ([`render`]) forward-
//! computes each section of the z-stack with the camera-side Monte Carlo estimator of
//! MODEL.md, counted in photons, and the [`output`] writers turn sections into EXR, PNG and
//! JSON files. [`validate`] runs MODEL.md's checks; [`bench`] measures the renderer; the
//! command line lives in [`cli`].

pub mod bench;
pub mod cli;
pub mod job;
pub mod output;
pub mod physics;
pub mod render;
pub mod service;
pub mod spec;
pub mod specimen;
pub mod validate;
