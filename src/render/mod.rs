//! From scene to images: the sheet's [`excitation`] field, the camera-side [`integrator`],
//! the [`film`] and the [`acquisition`] loop over sections and channels.

pub mod acquisition;
pub mod excitation;
pub mod film;
pub mod integrator;

pub use acquisition::{
    render_section, render_sections, Control, Progress, RenderError, SectionResult,
};
