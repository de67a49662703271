//! The scene: everything the renderer needs of a job (the specimen's grid and medium, its
//! dyes, the light sheet, the objective and camera, the channels and sections), with no
//! trace of JSON. [`build`] makes one from a validated job spec.

mod build;

pub use build::{assemble, build, dye_index, optics, scene_dyes, Optics};

use crate::physics::dye::Dye;
use crate::physics::filter::Filter;
use crate::physics::noise::NoiseModel;
use crate::physics::objective::Objective;
use crate::physics::photophysics::DyePhotophysics;
use crate::physics::psf::PsfTable;
use crate::physics::sheet::{Sheet, SheetGeometry};
use crate::physics::spectrum::{bin_wavelength, Spectrum, N_BINS};
use crate::specimen::{Grid, Medium};

/// One acquisition channel as the renderer sees it.
#[derive(Clone, Debug)]
pub struct Channel {
    pub name: String,
    pub lambda_ex_nm: f64,
    /// Photons of the sheet over the exposure, N_ph.
    pub photons: f64,
    /// The scene's sheet at this channel's λ_ex: a Gaussian beam's Rayleigh range
    /// x_R = π w₀² n / λ_ex depends on it (docs/physics.md, eq. (15)).
    pub sheet: Sheet,
    pub filter: Filter,
    /// F(λ) per bin.
    pub transmission: Spectrum,
}

impl Channel {
    /// The channel's detected spectrum per emitted photon, (λ, weight) per bin: the
    /// emission of `dyes` under this channel's excitation, Σ_d σ_d(λ_ex) φ_d em_d(λ),
    /// normalised to one photon, times F(λ) Q(λ) (the weights of docs/physics.md, eq. (80)).
    pub fn detected_spectrum(&self, dyes: &[Dye], qe: &Spectrum) -> Vec<(f64, f64)> {
        let emitted: Vec<f64> = (0..N_BINS)
            .map(|b| {
                dyes.iter()
                    .map(|d| d.sigma(self.lambda_ex_nm) * d.phi * d.emission.bin(b))
                    .sum()
            })
            .collect();
        let total: f64 = emitted.iter().sum();
        let (f, q) = (self.transmission.values(), qe.values());
        (0..N_BINS)
            .map(|b| {
                let w = if total > 0.0 { emitted[b] / total } else { 0.0 };
                (bin_wavelength(b), w * f[b] * q[b])
            })
            .collect()
    }
}

impl Scene {
    /// The medium of medium index `m` (0 = the background).
    pub fn medium_of(&self, m: u8) -> &Medium {
        match m {
            0 => &self.medium,
            m => self.media.get(m as usize - 1).unwrap_or(&self.medium),
        }
    }

    /// Whether some object's medium has a refractive index other than the background's, so
    /// light refracts at its voxel faces (docs/physics.md §24).
    pub fn has_index_steps(&self) -> bool {
        self.media
            .iter()
            .any(|m| m.refractive_index != self.medium.refractive_index)
    }

    /// The refractive index of each medium index (the background's first, then the
    /// objects' media in order) where the scene has index steps (some voxel holds an
    /// object's medium of another index than the background's), for the walks that refract
    /// at them (docs/physics.md §24); `None` without.
    pub fn refractive_indices(&self) -> Option<Vec<f64>> {
        (self.has_index_steps() && self.grid.has_media()).then(|| {
            std::iter::once(&self.medium)
                .chain(&self.media)
                .map(|m| m.refractive_index)
                .collect()
        })
    }
}

/// Everything the renderer needs, with no trace of JSON.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub seed: u64,
    pub grid: Grid,
    pub medium: Medium,
    /// The objects' own media: a voxel of medium index m ≥ 1 ([`Grid::medium`]) is in
    /// `media[m − 1]`, index 0 in `medium` (docs/physics.md §23).
    pub media: Vec<Medium>,
    /// The dyes of the specimen; voxel dye index i refers to `dyes[i - 1]`.
    pub dyes: Vec<Dye>,
    /// Largest number density of each dye in the grid, molecules/µm³ (majorants).
    pub max_density: Vec<f64>,
    /// The sheet as the job describes it, for every channel (each channel has its own
    /// [`Channel::sheet`]).
    pub sheet: SheetGeometry,
    pub objective: Objective,
    /// Camera quantum efficiency Q(λ) per bin.
    pub qe: Spectrum,
    pub channels: Vec<Channel>,
    /// Sheet position z_s of each section.
    pub sections_z: Vec<f64>,
    /// The most samples a pixel takes (all of them when `target_relative_noise` is unset).
    pub samples_per_pixel: u32,
    /// Where the camera samples' random numbers come from.
    pub sampler: crate::spec::SamplerSpec,
    /// Adaptive sampling's target: a tile stops once its estimated relative noise is at
    /// most this (docs/physics.md §10.2).
    pub target_relative_noise: Option<f64>,
    pub exposure_s: Option<f64>,
    /// Whether the emission saturates (the job asks, and an exposure gives the irradiance
    /// a time scale; a dye without a lifetime stays linear), and whether exposures bleach
    /// (docs/physics.md §15).
    pub saturation: bool,
    pub bleaching: bool,
    /// The section indices in the order they are acquired.
    pub order: Vec<usize>,
    pub noise: Option<NoiseModel>,
    /// The diffraction PSF's table (docs/physics.md §16), shared by every section and
    /// channel; `None` for the geometric model.
    pub psf: Option<std::sync::Arc<PsfTable>>,
    /// With `objective.design`: the aberrated PSF's tables in its place (docs/physics.md
    /// §21), shared the same way.
    pub psf_depth: Option<std::sync::Arc<crate::physics::psf_depth::DepthPsf>>,
    /// With multiple scattering (a scattering medium, the background or an object's, and `multiple_scattering` on): the
    /// sheet photons traced per exposure, channel and side (docs/physics.md §19).
    pub scattering_photons: Option<u64>,
    /// With `specimen.boundaries: "fresnel"` and an immersion index other than the block's:
    /// the faces that reflect and refract (docs/physics.md §22); `None` where light crosses
    /// them unchanged.
    pub faces: Option<crate::physics::boundary::Faces>,
    /// What the build found worth telling (objects cropped by the block, zero radii read as
    /// half a voxel), each naming its JSON path: `lsfm check` and `render` print them,
    /// summary.json and the service's job status hold them.
    pub warnings: Vec<String>,
}

impl Scene {
    /// The sheet's thickness as reported (its first channel's [`Sheet::thickness_fwhm`]:
    /// a Bessel sheet's main lobe depends on λ_ex; the other profiles' do not).
    ///
    /// [`Sheet::thickness_fwhm`]: crate::physics::sheet::Sheet::thickness_fwhm
    pub fn sheet_thickness_fwhm(&self) -> f64 {
        self.channels
            .first()
            .map_or(0.0, |c| c.sheet.thickness_fwhm())
    }

    /// Dye d's photophysics under `channel`'s excitation (docs/physics.md, eqs. (68)–(70)).
    pub fn photophysics(&self, channel: &Channel, d: usize) -> DyePhotophysics {
        let dye = &self.dyes[d];
        let saturation_per_fluence = match (self.saturation, self.exposure_s, dye.lifetime_ns) {
            (true, Some(t), Some(tau)) if t > 0.0 => {
                dye.sigma(channel.lambda_ex_nm) * tau * 1e-9 / t
            }
            _ => 0.0,
        };
        let bleaching_yield = match (self.bleaching, dye.bleaching_yield) {
            (true, Some(y)) => y,
            _ => 0.0,
        };
        DyePhotophysics {
            saturation_per_fluence,
            bleaching_yield,
        }
    }

    /// Focal plane of section k: z_f = z_s + focus offset.
    pub fn focal_z(&self, k: usize) -> f64 {
        self.sections_z[k] + self.objective.focus_offset_um
    }
}

/// The scene of a job document the crate's own unit tests write: parsed, validated, its
/// defaults filled and built, as `lsfm render` would. Panics on a bad document (a defect of
/// the test that wrote it).
/// What a test's job spec that must be refused is refused with: each issue as "path:
/// message", one per line. Panics if it is accepted (a defect of the test).
#[cfg(test)]
pub(crate) fn refusal_of_test_json(doc: &serde_json::Value) -> String {
    match crate::spec::load(&doc.to_string(), &crate::spec::Limits::default()) {
        Ok(_) => panic!("accepted: {doc}"),
        Err(e) => e
            .issues()
            .iter()
            .map(|i| format!("{}: {}", i.path, i.message))
            .collect::<Vec<_>>()
            .join("\n"),
    }
}

#[cfg(test)]
pub(crate) fn from_test_json(doc: &serde_json::Value) -> Scene {
    let spec = crate::spec::load(&doc.to_string(), &crate::spec::Limits::default())
        .unwrap_or_else(|e| panic!("test job spec: {e}"));
    build(&spec, &crate::files::DataDir::confined("."), u64::MAX)
        .unwrap_or_else(|e| panic!("test scene: {e}"))
}
