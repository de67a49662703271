//! From scene to images: the sheet's [`excitation`] (its build) and its [`field`] (the two
//! layouts), the camera-side [`integrator`] and its voxel [`walk`]s, the [`series`] both
//! take near 0, the [`film`] and the [`acquisition`] loop over sections and channels; the [`scatter`]ed
//! light of a scattering medium.

pub mod acquisition;
pub mod adaptive;
pub mod excitation;
pub mod exposure;
pub mod field;
pub mod film;
pub mod fusion;
pub mod index_steps;
pub mod integrator;
pub mod memory;
pub mod pivot;
pub mod sampler;
pub mod scatter;
pub mod series;
pub mod sobol;
pub mod walk;

pub use acquisition::{
    render_one, render_section, render_sections, Control, Progress, RenderError, SectionResult,
};
