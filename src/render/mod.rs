//! From scene to images: the build step ([`scene`]), the counter-based [`sampler`], the
//! sheet's [`excitation`] field, the camera-side [`integrator`], the [`film`] and the
//! acquisition loop over sections and channels ([`stack`]).

pub mod excitation;
pub mod film;
pub mod integrator;
pub mod sampler;
pub mod scene;
pub mod stack;

pub use scene::{build, DataDir, Scene};
pub use stack::{render_section, render_sections, Control, Progress, RenderError, SectionResult};
