//! From scene to images: the sheet's [`excitation`] field, the camera-side [`integrator`]
//! and its voxel [`walk`]s, the [`film`] and the [`acquisition`] loop over sections and
//! channels.

pub mod acquisition;
pub mod excitation;
pub mod film;
pub mod integrator;
pub mod walk;

pub use acquisition::{
    render_section, render_sections, Control, Progress, RenderError, SectionResult,
};
