//! The job spec, version 1 (docs/jobspec.md): plain serde data, an API boundary.
//!
//! Parsing ([`parse`]) rejects unknown fields and wrong types with the JSON path; [`validate`]
//! then checks every value's range and names the path, the expected range and the value
//! given; [`JobSpec::fill_defaults`] writes every default out so `job.json` shows the job as
//! understood. Nothing here renders or touches the file system.

mod constraints;
mod error;
mod limits;
mod schema;

pub use constraints::{validate, MAX_LABEL};
pub use error::{SpecError, SpecIssue};
pub use limits::Limits;
pub use schema::{job_spec_schemas, SCHEMAS_PATH};

/// What a dye name in a job refers to: one of the job's custom dyes (matched ignoring
/// case; they shadow the built-ins) or a built-in dye by its table name (matched by name
/// or alias). Two names mean the same dye when their keys are equal; `None`: no such dye.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DyeKey {
    Custom(String),
    Builtin(String),
}

/// The [`DyeKey`] of `name` in a job whose custom dyes are named `custom`.
pub fn dye_key<S: AsRef<str>>(name: &str, custom: &[S]) -> Option<DyeKey> {
    if let Some(c) = custom
        .iter()
        .find(|c| c.as_ref().eq_ignore_ascii_case(name))
    {
        return Some(DyeKey::Custom(c.as_ref().to_ascii_lowercase()));
    }
    crate::physics::dye::find_builtin(name).map(|d| DyeKey::Builtin(d.name.clone()))
}

use crate::physics::spectrum::{LAMBDA_MAX_NM, LAMBDA_MIN_NM};
use constraints::{
    MAX_CHANNEL_NAME, MAX_CONCENTRATION_UM, MAX_EXPOSURE_S, MAX_LIFETIME_NS, MAX_PHOTONS,
    MAX_POWER_W,
};
use schema::{bounded, pair, points, Bound::*};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The whole acquisition (docs/jobspec.md). Beyond what this schema states, a job is
/// refused (422, naming the field) when it breaks a rule between fields, given with each
/// field here, or is over the server's limits: the specimen's voxels, pixels × samples per
/// pixel × sections × channels, and the memory its build and render would take.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JobSpec {
    #[schemars(extend("const" = 1))]
    pub version: u32,
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default)]
    pub seed: u64,
    pub specimen: SpecimenSpec,
    #[serde(default)]
    pub dyes: Vec<DyeSpec>,
    pub sheet: SheetSpec,
    pub objective: ObjectiveSpec,
    #[serde(default)]
    pub camera: CameraSpec,
    #[schemars(length(min = 1))]
    pub channels: Vec<ChannelSpec>,
    /// Exposure per section, s: required with a channel's `power_w`, with dark current,
    /// and with an sCMOS camera's hot pixels or dark-current map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(MAX_EXPOSURE_S)]))]
    pub exposure_s: Option<f64>,
    pub stack: StackSpec,
    /// What the exposures do to the dyes: saturation and photobleaching (docs/jobspec.md
    /// §12.1, docs/physics.md §15).
    #[serde(default)]
    pub acquisition: AcquisitionSpec,
    pub sampling: SamplingSpec,
    #[serde(default)]
    pub outputs: OutputsSpec,
}

/// Ground-state saturation and photobleaching, and the per-dye constants they need.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AcquisitionSpec {
    /// Whether each exposure bleaches the dye it excites, so that later exposures see
    /// fewer molecules (default false).
    #[serde(default)]
    pub bleaching: bool,
    /// Whether the emission saturates as the ground state empties (default true; needs
    /// `exposure_s` and the dye's lifetime).
    #[serde(default = "yes")]
    pub saturation: bool,
    /// Per dye name (built-in or custom): lifetime and bleaching yield, over the table's.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub dyes: BTreeMap<String, DyePhotophysicsSpec>,
}

impl Default for AcquisitionSpec {
    fn default() -> Self {
        Self {
            bleaching: false,
            saturation: true,
            dyes: BTreeMap::new(),
        }
    }
}

/// One dye's photophysical constants, given in the job.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DyePhotophysicsSpec {
    /// Excited-state lifetime, ns.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(MAX_LIFETIME_NS)]))]
    pub lifetime_ns: Option<f64>,
    /// Molecules destroyed per excitation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(0.0), Le(1.0)]))]
    pub bleaching_quantum_yield: Option<f64>,
}

fn default_name() -> String {
    "job".into()
}

/// The annotated fluorescent volume and what fills it.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSpec {
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub voxel_size_um: f64,
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub size_um: [f64; 3],
    /// Corner of the block with the smallest coordinates; default: the block centred on 0.
    #[serde(default)]
    pub origin_um: Option<[f64; 3]>,
    #[serde(default)]
    pub medium: MediumSpec,
    /// What the block's faces do to the light that meets them (docs/physics.md §22):
    /// nothing (`"index_matched"`, the default), or Fresnel reflection and Snell refraction
    /// against `objective.immersion_index` (`"fresnel"`).
    #[serde(default)]
    pub boundaries: BoundariesSpec,
    pub objects: Vec<ObjectSpec>,
}

/// The block's faces against the immersion medium around it.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BoundariesSpec {
    /// Light crosses the faces unchanged, as if the immersion had the block's index.
    #[default]
    IndexMatched,
    /// Fresnel reflection and Snell refraction at every face, the immersion's index
    /// outside (`objective.immersion_index`).
    Fresnel,
}

/// The background medium (docs/physics.md §4, docs/jobspec.md §5).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MediumSpec {
    #[serde(default = "water_index")]
    #[schemars(transform = bounded([Ge(1.0), Le(3.0)]))]
    pub refractive_index: f64,
    /// μ_a, µm⁻¹: a number, or `[[nm, value], ...]` linearly interpolated.
    #[serde(default)]
    #[schemars(with = "AbsorptionValue")]
    pub absorption_per_um: SpectralValue,
    /// μ_s, µm⁻¹: removes light from the sheet and from the detected rays, and with
    /// `multiple_scattering` sends it on (docs/physics.md §19).
    #[serde(default)]
    pub scattering_per_um: SpectralValue,
    /// Henyey–Greenstein g of the scattering, within (−1, 1).
    #[serde(default = "default_anisotropy")]
    #[schemars(transform = bounded([Gt(-1.0), Lt(1.0)]))]
    pub anisotropy: f64,
    /// Whether scattered light goes on (multiple scattering of the sheet and of the
    /// fluorescence, docs/physics.md §19; default true) or is only removed from the
    /// ballistic paths (Beer–Lambert, the model of Abdellah et al. 2015).
    #[serde(default = "yes")]
    pub multiple_scattering: bool,
}

/// An object's own medium (docs/physics.md §23): the fields given replace the background's
/// (`specimen.medium`) in the voxels the object takes; those left out are the background's
/// (`JobSpec::fill_defaults` writes them in).
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectMediumSpec {
    /// μ_a, µm⁻¹: a number, or `[[nm, value], ...]` linearly interpolated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<AbsorptionValue>")]
    pub absorption_per_um: Option<SpectralValue>,
    /// μ_s, µm⁻¹: a number, a table or the power law, as the background's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scattering_per_um: Option<SpectralValue>,
    /// Henyey–Greenstein g, within (−1, 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(-1.0), Lt(1.0)]))]
    pub anisotropy: Option<f64>,
    /// Within [1, 3]. Where it differs from `specimen.medium.refractive_index`, light
    /// refracts at the object's voxel faces (docs/physics.md §24); refused then with a
    /// diffraction PSF, a pivot, a Bessel sheet, or an object reaching a `"fresnel"` face.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refractive_index: Option<f64>,
}

impl ObjectMediumSpec {
    /// Whether every field given equals the background's `bg` (then the object's voxels
    /// stay in the background medium).
    pub fn is_background(&self, bg: &MediumSpec) -> bool {
        self.absorption_per_um
            .as_ref()
            .is_none_or(|a| *a == bg.absorption_per_um)
            && self
                .scattering_per_um
                .as_ref()
                .is_none_or(|s| *s == bg.scattering_per_um)
            && self.anisotropy.is_none_or(|g| g == bg.anisotropy)
            && self
                .refractive_index
                .is_none_or(|n| n == bg.refractive_index)
    }
}

fn water_index() -> f64 {
    1.33
}
fn default_anisotropy() -> f64 {
    0.9
}

impl Default for MediumSpec {
    fn default() -> Self {
        Self {
            refractive_index: water_index(),
            absorption_per_um: SpectralValue::default(),
            scattering_per_um: SpectralValue::default(),
            anisotropy: default_anisotropy(),
            multiple_scattering: true,
        }
    }
}

/// A constant or a tabulated function of wavelength; for `scattering_per_um` also the
/// tissue power law of the reduced scattering coefficient.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum SpectralValue {
    Constant(#[schemars(transform = bounded([Ge(0.0)]))] f64),
    /// `[[nm, value], ...]`, wavelengths increasing.
    Table(#[schemars(transform = points(1, [Ge(0.0)]))] Vec<[f64; 2]>),
    Reduced(ReducedScattering),
}

/// The schema of `absorption_per_um`: a [`SpectralValue`] without the power law, which is
/// for scattering only.
#[derive(JsonSchema)]
#[schemars(untagged)]
#[allow(dead_code)]
enum AbsorptionValue {
    Constant(#[schemars(transform = bounded([Ge(0.0)]))] f64),
    /// `[[nm, value], ...]`, wavelengths increasing.
    Table(#[schemars(transform = points(1, [Ge(0.0)]))] Vec<[f64; 2]>),
}

/// μ_s′(λ) = a (λ / λ_ref)^−b, the power law tissue optics fits to the reduced scattering
/// coefficient; μ_s = μ_s′ / (1 − g) with the medium's g (docs/physics.md §4, eq. (9a)).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReducedScattering {
    /// μ_s′ at `ref_nm`, µm⁻¹.
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub a_per_um: f64,
    /// The power, ≥ 0 (about 1–2 for tissues).
    #[schemars(transform = bounded([Ge(0.0), Le(5.0)]))]
    pub b: f64,
    /// The reference wavelength, nm (default 500).
    #[serde(default = "default_reference_nm")]
    #[schemars(transform = bounded([Ge(LAMBDA_MIN_NM), Le(LAMBDA_MAX_NM)]))]
    pub ref_nm: f64,
}

fn default_reference_nm() -> f64 {
    500.0
}

impl Default for SpectralValue {
    fn default() -> Self {
        SpectralValue::Constant(0.0)
    }
}

/// A procedural object of the specimen.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectSpec {
    Box {
        center_um: [f64; 3],
        #[schemars(transform = bounded([Gt(0.0)]))]
        size_um: [f64; 3],
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        /// Optical properties of the object's voxels, in place of `specimen.medium`'s
        /// (docs/physics.md §23); unset fields are the background's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        medium: Option<ObjectMediumSpec>,
    },
    Sphere {
        center_um: [f64; 3],
        #[schemars(transform = bounded([Gt(0.0)]))]
        radius_um: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        /// Optical properties of the object's voxels, in place of `specimen.medium`'s
        /// (docs/physics.md §23); unset fields are the background's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        medium: Option<ObjectMediumSpec>,
    },
    /// Sub-resolution beads at uniform random positions in the block (or in `region_um`).
    Beads {
        #[schemars(transform = bounded([Le(10_000_000.0)]))]
        count: u32,
        #[schemars(transform = bounded([Gt(0.0)]))]
        radius_um: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[serde(default)]
        seed: Option<u64>,
        /// `[[xmin, ymin, zmin], [xmax, ymax, zmax]]`; default: the whole block.
        #[serde(default)]
        region_um: Option<[[f64; 3]; 2]>,
        /// Explicit positions instead of random ones (then `count` must match their number).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        positions_um: Option<Vec<[f64; 3]>>,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        /// Refused: a bead is sub-voxel, and a voxel carries one medium (docs/physics.md §23).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        medium: Option<ObjectMediumSpec>,
    },
    /// A thin fluorescent layer normal to z, spanning the block in x and y.
    #[serde(alias = "plane")]
    Layer {
        z_um: f64,
        #[schemars(transform = bounded([Gt(0.0)]))]
        thickness_um: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        /// Optical properties of the object's voxels, in place of `specimen.medium`'s
        /// (docs/physics.md §23); unset fields are the background's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        medium: Option<ObjectMediumSpec>,
    },
    // ---- virtual specimens from morphologies, meshes and volumes (api/specimen.md) ----
    /// A neuron from an SWC file, its soma placed at `position_um`.
    Swc {
        /// Path relative to the job's data directory.
        file: String,
        #[serde(default)]
        position_um: [f64; 3],
        /// Rotations about x, then y, then z (fixed axes), degrees.
        #[serde(default)]
        rotation_deg: [f64; 3],
        #[schemars(transform = bounded([Gt(0.0)]))]
        #[serde(default = "unit_scale")]
        scale: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        #[schemars(length(min = 1))]
        #[serde(default = "all_compartments")]
        compartments: Vec<Compartment>,
        #[serde(default)]
        negative_radii: NegativeRadii,
        #[serde(default)]
        zero_radii: ZeroRadii,
    },
    /// A block of many neurons from SWC files, each with its own label (`label`, `label`+1, …
    /// in placement order), cropped at the block's faces.
    Tissue {
        /// SWC files (relative to the data directory); or give `directory`.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        files: Vec<String>,
        /// A directory whose `*.swc` files (sorted by name) are used.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        directory: Option<String>,
        /// CSV rows `file,x,y,z,rotation_deg` (rotation about y); replaces random placement.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        placement_csv: Option<String>,
        /// Neurons placed at random (files used in turn); default: one per file.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(transform = bounded([Ge(1.0), Le(1_000_000.0)]))]
        count: Option<u32>,
        /// Where somata are placed, `[[min], [max]]`; default: the block.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region_um: Option<[[f64; 3]; 2]>,
        #[serde(default)]
        orientation: Orientation,
        /// Fraction of the neurons that carry a dye (sparse labelling).
        #[schemars(transform = bounded([Ge(0.0), Le(1.0)]))]
        #[serde(default = "unit_scale")]
        labelled_fraction: f64,
        /// Each labelled neuron draws one of these from the seed.
        /// Built-in dyes or the job's `dyes`, as for `dye`.
        #[schemars(length(min = 1))]
        dyes: Vec<String>,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Gt(0.0)]))]
        #[serde(default = "unit_scale")]
        scale: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        seed: Option<u64>,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        #[schemars(length(min = 1))]
        #[serde(default = "all_compartments")]
        compartments: Vec<Compartment>,
        #[serde(default)]
        negative_radii: NegativeRadii,
        #[serde(default)]
        zero_radii: ZeroRadii,
    },
    /// Synthetic neurons (soma, dendritic trees, an axon) generated from the seed.
    ProceduralNeurons {
        #[schemars(transform = bounded([Ge(1.0), Le(1_000_000.0)]))]
        count: u32,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        region_um: Option<[[f64; 3]; 2]>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        seed: Option<u64>,
        #[schemars(transform = bounded([Ge(0.0), Le(1.0)]))]
        #[serde(default = "unit_scale")]
        labelled_fraction: f64,
        /// Built-in dyes or the job's `dyes`, as for `dye`.
        #[schemars(length(min = 1))]
        dyes: Vec<String>,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        #[schemars(length(min = 1))]
        #[serde(default = "all_compartments")]
        compartments: Vec<Compartment>,
        #[serde(default = "default_soma_radius")]
        #[schemars(transform = bounded([Ge(0.5), Le(50.0)]))]
        soma_radius_um: f64,
        /// Reach of the basal dendrites from the soma.
        #[serde(default = "default_arbor_radius")]
        #[schemars(transform = bounded([Ge(5.0), Le(2000.0)]))]
        arbor_radius_um: f64,
        #[serde(default = "default_axon_length")]
        #[schemars(transform = bounded([Ge(0.0), Le(5000.0)]))]
        axon_length_um: f64,
        #[serde(default)]
        orientation: Orientation,
    },
    /// A closed surface mesh (OBJ, PLY or STL, in µm × `scale`), solid-voxelized.
    Mesh {
        file: String,
        #[serde(default)]
        position_um: [f64; 3],
        #[serde(default)]
        rotation_deg: [f64; 3],
        #[schemars(transform = bounded([Gt(0.0)]))]
        #[serde(default = "unit_scale")]
        scale: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
    },
    /// An imported volume: a multi-page TIFF (8/16/32-bit) or raw samples with a JSON header.
    /// A voxel's concentration is `concentration_uM` × `scale` × value where
    /// value ≥ `threshold`, else the voxel is left empty.
    Volume {
        file: String,
        /// For raw files: the JSON header; default: `file` + ".json".
        #[serde(default, skip_serializing_if = "Option::is_none")]
        header: Option<String>,
        #[schemars(transform = bounded([Gt(0.0)]))]
        voxel_size_um: [f64; 3],
        /// Corner of the volume's first voxel; default: the volume centred on 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        position_um: Option<[f64; 3]>,
        /// Relative intensity per unit of sample value (e.g. 1/255 for 8-bit data).
        #[schemars(transform = bounded([Gt(0.0)]))]
        #[serde(default = "unit_scale")]
        scale: f64,
        #[serde(default)]
        threshold: f64,
        /// A built-in dye (`GET /v1/dyes`, `lsfm dyes`; by name or alias) or one of the
        /// job's `dyes`, matched ignoring case.
        dye: String,
        /// Concentration at relative intensity 1, µM.
        #[schemars(transform = bounded([Ge(0.0), Le(MAX_CONCENTRATION_UM)]))]
        #[serde(rename = "concentration_uM")]
        concentration_um: f64,
        #[schemars(transform = bounded([Ge(1.0), Le(MAX_LABEL as f64)]))]
        #[serde(default)]
        label: Option<u32>,
        /// A volume of the same shape whose integer values are the labels (0 = `label`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        labels_file: Option<String>,
    },
}

/// SWC structure types a neuron object includes.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Compartment {
    Soma,
    Axon,
    Basal,
    Apical,
    /// SWC types other than 1–4.
    Other,
}

fn all_compartments() -> Vec<Compartment> {
    use Compartment::*;
    vec![Soma, Axon, Basal, Apical, Other]
}

/// What a negative SWC radius means: an error (the default), or its absolute value (some
/// archived NeuroMorpho.Org reconstructions carry a stray sign). Zero radii: [`ZeroRadii`].
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum NegativeRadii {
    #[default]
    Error,
    Absolute,
}

/// What a zero SWC radius on a neurite point or a one-point soma means: an error (the
/// default; `"refuse"` is accepted for it), or half the specimen's voxel edge, in µm after
/// `scale` (`"min_voxel"`), with a warning naming the file and the number of points. A soma
/// given by several points (an outline, or a stack) needs no radii: MorphIO writes 0 there.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ZeroRadii {
    #[default]
    #[serde(alias = "refuse")]
    Error,
    MinVoxel,
}

/// How placed neurons are turned: `random` (uniform over all rotations) or `upright`
/// (about the y axis only, keeping the file's +y, the pia side in NeuroMorpho.Org files).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    #[default]
    Random,
    Upright,
}

/// Default seed of the neuron population that is object `i` of a job seeded `job_seed`.
pub fn population_seed(job_seed: u64, i: usize) -> u64 {
    job_seed ^ (i as u64).wrapping_mul(0x9e37)
}

fn unit_scale() -> f64 {
    1.0
}
fn default_soma_radius() -> f64 {
    6.0
}
fn default_arbor_radius() -> f64 {
    120.0
}
fn default_axon_length() -> f64 {
    250.0
}

impl ObjectSpec {
    /// Every dye the object may use (several for tissue and procedural neurons).
    pub fn dye_names(&self) -> Vec<&str> {
        match self {
            ObjectSpec::Tissue { dyes, .. } | ObjectSpec::ProceduralNeurons { dyes, .. } => {
                dyes.iter().map(String::as_str).collect()
            }
            o => vec![o.fluor().0],
        }
    }
}

impl ObjectSpec {
    /// The dye name, concentration and label slot shared by every object type.
    pub fn fluor(&self) -> (&str, f64, Option<u32>) {
        match self {
            ObjectSpec::Box {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Sphere {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Beads {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Layer {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Swc {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Mesh {
                dye,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::Volume {
                dye,
                concentration_um,
                label,
                ..
            } => (dye, *concentration_um, *label),
            // several dyes: the first stands for the object (validate checks them all)
            ObjectSpec::Tissue {
                dyes,
                concentration_um,
                label,
                ..
            }
            | ObjectSpec::ProceduralNeurons {
                dyes,
                concentration_um,
                label,
                ..
            } => (
                dyes.first().map_or("", String::as_str),
                *concentration_um,
                *label,
            ),
        }
    }

    /// The object's own medium, where its type carries one.
    pub fn medium(&self) -> Option<&ObjectMediumSpec> {
        match self {
            ObjectSpec::Box { medium, .. }
            | ObjectSpec::Sphere { medium, .. }
            | ObjectSpec::Beads { medium, .. }
            | ObjectSpec::Layer { medium, .. } => medium.as_ref(),
            _ => None,
        }
    }

    fn medium_mut(&mut self) -> Option<&mut ObjectMediumSpec> {
        match self {
            ObjectSpec::Box { medium, .. }
            | ObjectSpec::Sphere { medium, .. }
            | ObjectSpec::Beads { medium, .. }
            | ObjectSpec::Layer { medium, .. } => medium.as_mut(),
            _ => None,
        }
    }

    fn label_mut(&mut self) -> &mut Option<u32> {
        match self {
            ObjectSpec::Box { label, .. }
            | ObjectSpec::Sphere { label, .. }
            | ObjectSpec::Beads { label, .. }
            | ObjectSpec::Layer { label, .. }
            | ObjectSpec::Swc { label, .. }
            | ObjectSpec::Tissue { label, .. }
            | ObjectSpec::ProceduralNeurons { label, .. }
            | ObjectSpec::Mesh { label, .. }
            | ObjectSpec::Volume { label, .. } => label,
        }
    }
}

/// A custom dye defined in the job.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DyeSpec {
    pub name: String,
    /// ε at the excitation peak, M⁻¹ cm⁻¹.
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub extinction_coefficient: f64,
    #[schemars(transform = bounded([Gt(0.0), Le(1.0)]))]
    pub quantum_yield: f64,
    pub excitation: SpectrumSource,
    pub emission: SpectrumSource,
}

/// Spectrum points inline, or a two-column CSV file (`wavelength_nm,value`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum SpectrumSource {
    /// `[[nm, value], ...]`, wavelengths increasing, not zero everywhere on 350–800 nm.
    Points(#[schemars(transform = points(2, [Ge(0.0)]))] Vec<[f64; 2]>),
    Csv {
        /// Path relative to the job's data directory.
        csv: String,
    },
}

/// The light sheet (docs/physics.md §5, docs/jobspec.md §8).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SheetSpec {
    #[serde(default)]
    pub profile: SheetProfileSpec,
    /// Uniform: slab thickness T; Gaussian: FWHM at the waist; required for both, refused
    /// for `"bessel"`, whose thickness follows from its pupil.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub thickness_um: Option<f64>,
    /// Bessel only (required there): n sin θ of the annular pupil's outer edge, the outer
    /// 1/e² point of the Bessel–Gauss ring (docs/physics.md §20); below the medium's
    /// refractive index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub na_outer: Option<f64>,
    /// Bessel only (required there): n sin θ of the ring's inner 1/e² point; below
    /// `na_outer`, by at least 10⁻³ times the medium's refractive index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub na_inner: Option<f64>,
    /// Height H along y; default: the specimen's size along y.
    #[serde(default)]
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub height_um: Option<f64>,
    /// Centre of the sheet along y; default: the specimen's centre.
    #[serde(default)]
    pub center_y_um: Option<f64>,
    /// Gaussian and Bessel: where the waist (the focus) lies along x; default: the
    /// specimen's centre.
    #[serde(default)]
    pub waist_x_um: Option<f64>,
    #[serde(default)]
    pub from: SheetFrom,
    /// With `"from": "both"`: both sides at once (`simultaneous`, the default) or as two
    /// exposures fused per pixel (`sum`, `mean`, `contrast`; docs/physics.md §17).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fusion: Option<FusionSpec>,
    /// `"fusion": "contrast"` only: the scale σ₁ of the local-contrast weight, pixels
    /// (default 2; eq. (82)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(0.5), Le(64.0)]))]
    pub fusion_sigma_px: Option<f64>,
    /// Pivot scanning: the half-angle, degrees, over which the sheet's direction is swept
    /// in the xy plane during the exposure (docs/physics.md §18); none: no sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Lt(90.0)]))]
    pub pivot_deg: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SheetProfileSpec {
    #[default]
    Uniform,
    Gaussian,
    /// A scanned Bessel–Gauss beam from an annular pupil (docs/physics.md §20).
    Bessel,
}

/// The side the sheet enters from; it then travels along the opposite direction.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
pub enum SheetFrom {
    #[default]
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+x")]
    PlusX,
    /// Two opposed sheets, one from each side (docs/physics.md §17).
    #[serde(rename = "both")]
    Both,
}

/// How a two-sided sheet's two sides make one image (docs/physics.md §17).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FusionSpec {
    /// Both sides lit at once: one exposure.
    Simultaneous,
    /// Two exposures, one per side, added pixel by pixel.
    Sum,
    /// Two exposures averaged pixel by pixel.
    Mean,
    /// Two exposures weighted per pixel by their local contrast (eq. (82)).
    Contrast,
}

/// The detection objective and camera geometry (docs/physics.md §7, docs/jobspec.md §9).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// Numerical aperture: below `immersion_index`.
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub na: f64,
    #[serde(default = "water_index")]
    #[schemars(transform = bounded([Ge(1.0), Le(3.0)]))]
    pub immersion_index: f64,
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub magnification: f64,
    #[schemars(transform = bounded([Gt(0.0)]))]
    pub pixel_pitch_um: f64,
    /// Sensor width × height in pixels.
    #[schemars(transform = bounded([Ge(1.0), Le(Limits::service().max_pixels_per_axis as f64)]))]
    pub pixels: [u32; 2],
    #[serde(default)]
    pub side: ObjectiveSide,
    #[serde(default)]
    pub focus_offset_um: f64,
    /// Optical axis position (x, y) in the specimen frame: the centre of the image.
    #[serde(default)]
    pub center_um: [f64; 2],
    /// The detection PSF (docs/physics.md §16): `geometric` (§7, the founding paper's
    /// model), `scalar` or `vectorial` diffraction of the circular pupil.
    #[serde(default)]
    pub psf: PsfSpec,
    /// The conditions the objective was designed for (docs/physics.md §21): with it the
    /// diffraction PSF carries the Gibson–Lanni aberration of the refractive-index
    /// mismatch and changes with the emitter's depth below the coverslip; without it the
    /// system is index-matched.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<DesignSpec>,
    /// The coverslip in use, on the block's face toward the objective (docs/physics.md
    /// §21); default: the one the objective was designed for (`design.coverslip`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverslip: Option<CoverslipSpec>,
}

/// `objective.design`: the immersion, coverslip and working distance the objective is
/// corrected for (Gibson & Lanni 1991).
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The immersion index the objective was designed for; default: `objective.immersion_index`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(1.0), Le(3.0)]))]
    pub immersion_index: Option<f64>,
    /// The coverslip the objective was designed for; none: a dipping objective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverslip: Option<CoverslipSpec>,
    /// The design working distance (immersion layer), µm: matters only where the immersion
    /// in use differs from the design's.
    #[serde(default = "default_working_distance")]
    #[schemars(transform = bounded([Ge(0.0), Le(1e5)]))]
    pub working_distance_um: f64,
}

fn default_working_distance() -> f64 {
    150.0
}

/// A coverslip: its refractive index and thickness (both required).
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CoverslipSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(1.0), Le(3.0)]))]
    pub index: Option<f64>,
    /// µm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(1e4)]))]
    pub thickness_um: Option<f64>,
}

/// `objective.psf`.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PsfSpec {
    #[default]
    Geometric,
    Scalar,
    Vectorial,
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
pub enum ObjectiveSide {
    #[default]
    #[serde(rename = "+z")]
    PlusZ,
    #[serde(rename = "-z")]
    MinusZ,
}

/// Camera properties beyond the geometry: quantum efficiency, the sensor model and its
/// noise parameters.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    #[serde(default)]
    pub qe: CurveSpec,
    /// The sensor (docs/jobspec.md §10): `ideal` (expected photoelectrons only), `ccd`,
    /// `scmos` or `emccd`. Default: `ccd` when `noise` is given, else `ideal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<CameraModelSpec>,
    /// The sensor's noise parameters; with any model but `ideal`, sections also get a
    /// `counts.<channel>` layer of simulated camera counts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
}

impl CameraSpec {
    /// The sensor as given, or its default: `ccd` with a noise block, else `ideal`.
    pub fn sensor(&self) -> CameraModelSpec {
        self.model.unwrap_or(if self.noise.is_some() {
            CameraModelSpec::Ccd
        } else {
            CameraModelSpec::Ideal
        })
    }
}

/// The camera's sensor (docs/physics.md §8).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CameraModelSpec {
    /// Expected photoelectrons, no counts.
    Ideal,
    /// One offset, gain and read noise for every pixel (eq. (29)).
    Ccd,
    /// Per-pixel offset, gain, read noise and dark maps, the camera's fixed pattern.
    Scmos,
    /// An electron-multiplying register before the read-out.
    Emccd,
}

/// An sCMOS camera's fixed pattern, drawn once per camera from `seed` (not the job's seed:
/// the same camera gives the same maps in every job).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PixelMapsSpec {
    #[serde(default)]
    pub seed: u64,
    /// Standard deviation of the pixels' offsets around `offset_adu`.
    #[serde(default = "default_offset_spread")]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub offset_spread_adu: f64,
    /// Relative standard deviation of the pixels' gains around `gain_adu_per_e`.
    #[serde(default = "default_gain_spread")]
    #[schemars(transform = bounded([Ge(0.0), Le(1.0)]))]
    pub gain_spread: f64,
    /// Standard deviation of the pixels' read noise around `read_noise_e` (log-normal).
    #[serde(default = "default_read_spread")]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub read_noise_spread_e: f64,
    /// Fraction of hot pixels, and the extra dark current each has.
    #[serde(default)]
    #[schemars(transform = bounded([Ge(0.0), Le(1.0)]))]
    pub hot_pixel_fraction: f64,
    #[serde(default)]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub hot_pixel_dark_e_per_s: f64,
    /// A measured camera's maps, each a sensor-sized image (TIFF, or raw with a JSON
    /// header as for volumes): offsets in ADU, gains in ADU/e⁻, read noise in e⁻ rms,
    /// dark current in e⁻/s. A map given replaces the drawn one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain_file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub read_noise_file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dark_current_file: Option<String>,
}

impl Default for PixelMapsSpec {
    fn default() -> Self {
        Self {
            seed: 0,
            offset_spread_adu: default_offset_spread(),
            gain_spread: default_gain_spread(),
            read_noise_spread_e: default_read_spread(),
            hot_pixel_fraction: 0.0,
            hot_pixel_dark_e_per_s: 0.0,
            offset_file: None,
            gain_file: None,
            read_noise_file: None,
            dark_current_file: None,
        }
    }
}

fn default_offset_spread() -> f64 {
    1.5
}
fn default_gain_spread() -> f64 {
    0.015
}
fn default_read_spread() -> f64 {
    0.5
}

/// A curve over wavelength in 0..1: ideal (1 everywhere), inline points, or a CSV file.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum CurveSpec {
    #[default]
    Ideal,
    /// `[[nm, value], ...]`, wavelengths increasing, values within 0–1.
    Tabulated(#[schemars(transform = points(2, [Ge(0.0), Le(1.0)]))] Vec<[f64; 2]>),
    Csv(String),
}

/// sCMOS/CCD noise: shot noise always; read, dark, gain, offset and bit depth as given.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    #[serde(default = "default_read_noise")]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub read_noise_e: f64,
    #[serde(default)]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub dark_current_e_per_s: f64,
    #[serde(default = "one")]
    #[schemars(transform = bounded([Gt(0.0), Le(1e6)]))]
    pub gain_adu_per_e: f64,
    #[serde(default = "default_offset")]
    #[schemars(transform = bounded([Ge(0.0)]))]
    pub offset_adu: f64,
    #[serde(default = "default_bits")]
    #[schemars(transform = bounded([Ge(8.0), Le(32.0)]))]
    pub bit_depth: u32,
    /// Seed of the noise; default: the job's seed.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Electrons a pixel holds before it saturates; default: no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(1e9)]))]
    pub full_well_e: Option<f64>,
    /// EMCCD only: the mean gain of the electron-multiplying register (default 300).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(1.0), Le(10_000.0)]))]
    pub em_gain: Option<f64>,
    /// EMCCD only: clock-induced charge, electrons per pixel and frame (default 0.005).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(0.0), Le(10.0)]))]
    pub clock_induced_charge_e: Option<f64>,
    /// sCMOS only: the per-pixel maps (default: drawn with the default spreads).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maps: Option<PixelMapsSpec>,
}

impl Default for NoiseSpec {
    fn default() -> Self {
        Self {
            read_noise_e: default_read_noise(),
            dark_current_e_per_s: 0.0,
            gain_adu_per_e: one(),
            offset_adu: default_offset(),
            bit_depth: default_bits(),
            seed: None,
            full_well_e: None,
            em_gain: None,
            clock_induced_charge_e: None,
            maps: None,
        }
    }
}

/// Default scale of the contrast fusion's weight, pixels (docs/physics.md, eq. (82)).
pub const DEFAULT_FUSION_SIGMA_PX: f64 = 2.0;

/// Defaults of an EMCCD's register.
pub const DEFAULT_EM_GAIN: f64 = 300.0;
pub const DEFAULT_CIC_E: f64 = 0.005;

fn default_read_noise() -> f64 {
    1.6
}
fn one() -> f64 {
    1.0
}
fn default_offset() -> f64 {
    100.0
}
fn default_bits() -> u32 {
    16
}

/// One detection channel: an excitation line, its power and an emission filter.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Unique among the channels: printable ASCII without slashes or surrounding spaces,
    /// and not `label`, `counts.…` or a name ending in `.from_minus_x`, `.from_plus_x`,
    /// `.ballistic`, `.scattered_excitation` or `.scattered_emission` (the EXR's other
    /// layers).
    #[schemars(length(min = 1, max = MAX_CHANNEL_NAME))]
    pub name: String,
    #[schemars(transform = bounded([Ge(LAMBDA_MIN_NM), Le(LAMBDA_MAX_NM)]))]
    pub excitation_nm: f64,
    /// Laser power, W, with `exposure_s`; give either this or `photons`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(MAX_POWER_W)]))]
    pub power_w: Option<f64>,
    /// Total photons of the sheet over the exposure (instead of `power_w`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Le(MAX_PHOTONS)]))]
    pub photons: Option<f64>,
    #[serde(default)]
    pub filter: FilterSpec,
}

/// Emission filter transmission.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum FilterSpec {
    #[default]
    None,
    /// `[centre, width]`, ideal edges.
    BandpassNm(
        #[schemars(transform = pair([Ge(LAMBDA_MIN_NM), Le(LAMBDA_MAX_NM)], [Gt(0.0)]))] [f64; 2],
    ),
    /// Transmits λ ≥ edge.
    LongpassNm(#[schemars(transform = bounded([Ge(LAMBDA_MIN_NM), Le(LAMBDA_MAX_NM)]))] f64),
    /// Transmits λ ≤ edge.
    ShortpassNm(#[schemars(transform = bounded([Ge(LAMBDA_MIN_NM), Le(LAMBDA_MAX_NM)]))] f64),
    /// `[[nm, transmission], ...]`, wavelengths increasing, values within 0–1.
    Tabulated(#[schemars(transform = points(2, [Ge(0.0), Le(1.0)]))] Vec<[f64; 2]>),
    /// A two-column CSV, path relative to the job's data directory.
    Csv(String),
}

/// The z of the sheet (and focal plane) of each section: either `z_um`, or `start_um` and
/// `count` (with `step_um` when `count` > 1).
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StackSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_um: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_um: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Ge(1.0), Le(Limits::service().max_sections as f64)]))]
    pub count: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(length(min = 1, max = Limits::service().max_sections))]
    pub z_um: Option<Vec<f64>>,
    /// The order the sections are acquired in (default ascending index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<StackOrderSpec>,
}

/// `stack.order`: `"ascending"`, `"descending"`, or every section index once, in order
/// (each index below the number of sections).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum StackOrderSpec {
    Named(StackOrderName),
    List(Vec<u32>),
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StackOrderName {
    Ascending,
    Descending,
}

impl StackSpec {
    /// The section indices in the order they are acquired; the given list as it is (the
    /// validation checks it is a permutation).
    pub fn acquisition_order(&self, n: usize) -> Vec<usize> {
        match &self.order {
            None | Some(StackOrderSpec::Named(StackOrderName::Ascending)) => (0..n).collect(),
            Some(StackOrderSpec::Named(StackOrderName::Descending)) => (0..n).rev().collect(),
            Some(StackOrderSpec::List(l)) => l.iter().map(|&k| k as usize).collect(),
        }
    }

    /// Section positions; empty when the stack is malformed (validation reports why).
    pub fn positions(&self) -> Vec<f64> {
        match (&self.z_um, self.start_um, self.step_um, self.count) {
            (Some(z), None, None, None) => z.clone(),
            (None, Some(s), step, Some(n)) => {
                (0..n).map(|k| s + k as f64 * step.unwrap_or(0.0)).collect()
            }
            _ => Vec::new(),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SamplingSpec {
    /// The most samples a pixel takes (all of them without a target noise).
    #[schemars(transform = bounded([Ge(1.0), Le((1u32 << 20) as f64)]))]
    pub samples_per_pixel: u32,
    /// Where the camera samples' random numbers come from (docs/jobspec.md §13).
    #[serde(default)]
    pub sampler: SamplerSpec,
    /// Adaptive sampling: each tile stops once its estimated relative noise is at most
    /// this (0 < x < 1), within `samples_per_pixel`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(transform = bounded([Gt(0.0), Lt(1.0)]))]
    pub target_relative_noise: Option<f64>,
    /// Sheet photons traced per exposure, channel and side for the multiple-scattering
    /// pass (docs/physics.md §19), where the medium scatters.
    #[serde(default = "default_scattering_photons")]
    #[schemars(transform = bounded([Ge(1000.0), Le(1e9)]))]
    pub scattering_photons: u64,
}

fn default_scattering_photons() -> u64 {
    200_000
}

/// The camera samples' random numbers: `"independent"` (a hash per dimension, the output of
/// jobs before samplers existed) or `"sobol"` (Owen-scrambled Sobol points per dimension
/// group, docs/physics.md §10.1).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SamplerSpec {
    Independent,
    #[default]
    Sobol,
}

#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    #[serde(default = "yes")]
    pub exr: bool,
    #[serde(default = "yes")]
    pub png: bool,
    #[serde(default = "yes")]
    pub spectra: bool,
    /// The whole z-stack as one `stack.ome.tif` (channels × z, float32).
    #[serde(default = "yes")]
    pub ome_tiff: bool,
    /// The z-stack as OME-Zarr 0.5, `stack.ome.zarr`, written as sections finish (with a
    /// pyramid and the label image; docs/formats.md §4.2).
    #[serde(default = "yes")]
    pub ome_zarr: bool,
}

fn yes() -> bool {
    true
}

impl Default for OutputsSpec {
    fn default() -> Self {
        Self {
            exr: true,
            png: true,
            spectra: true,
            ome_tiff: true,
            ome_zarr: true,
        }
    }
}

impl JobSpec {
    /// Writes out every default that depends on other fields, so the spec reads as understood.
    pub fn fill_defaults(&mut self) {
        let sp = &mut self.specimen;
        let origin = *sp.origin_um.get_or_insert([
            -sp.size_um[0] / 2.0,
            -sp.size_um[1] / 2.0,
            -sp.size_um[2] / 2.0,
        ]);
        let centre = [
            origin[0] + sp.size_um[0] / 2.0,
            origin[1] + sp.size_um[1] / 2.0,
        ];
        let background = sp.medium.clone();
        for (i, o) in sp.objects.iter_mut().enumerate() {
            // an object's medium: what it leaves out is the background's
            if let Some(m) = o.medium_mut() {
                m.absorption_per_um
                    .get_or_insert_with(|| background.absorption_per_um.clone());
                m.scattering_per_um
                    .get_or_insert_with(|| background.scattering_per_um.clone());
                m.anisotropy.get_or_insert(background.anisotropy);
                m.refractive_index
                    .get_or_insert(background.refractive_index);
            }
            let l = o.label_mut();
            if l.is_none() {
                *l = Some(i as u32 + 1);
            }
            // neuron populations: the seed and region they will use (docs/jobspec.md §15)
            if let ObjectSpec::Tissue {
                seed, region_um, ..
            }
            | ObjectSpec::ProceduralNeurons {
                seed, region_um, ..
            } = o
            {
                seed.get_or_insert(population_seed(self.seed, i));
                region_um.get_or_insert([origin, [0, 1, 2].map(|k| origin[k] + sp.size_um[k])]);
            }
        }
        self.sheet.height_um.get_or_insert(sp.size_um[1]);
        self.sheet.center_y_um.get_or_insert(centre[1]);
        // the camera: a noise block alone means today's CCD model; any other sensor gets
        // the default noise parameters and its own (docs/jobspec.md §10)
        let cam = &mut self.camera;
        let model = *cam.model.get_or_insert(cam.sensor());
        if model != CameraModelSpec::Ideal {
            let n = cam.noise.get_or_insert_with(NoiseSpec::default);
            match model {
                CameraModelSpec::Emccd => {
                    n.em_gain.get_or_insert(DEFAULT_EM_GAIN);
                    n.clock_induced_charge_e.get_or_insert(DEFAULT_CIC_E);
                }
                CameraModelSpec::Scmos => {
                    n.maps.get_or_insert_with(PixelMapsSpec::default);
                }
                _ => {}
            }
        }
        if self.sheet.profile != SheetProfileSpec::Uniform {
            self.sheet.waist_x_um.get_or_insert(centre[0]);
        }
        if self.sheet.from == SheetFrom::Both {
            let fusion = *self.sheet.fusion.get_or_insert(FusionSpec::Simultaneous);
            if fusion == FusionSpec::Contrast {
                self.sheet
                    .fusion_sigma_px
                    .get_or_insert(DEFAULT_FUSION_SIGMA_PX);
            }
        }
        self.stack
            .order
            .get_or_insert(StackOrderSpec::Named(StackOrderName::Ascending));
    }
}

/// Parses a job spec from JSON text: syntax, types and unknown fields, each error with its
/// JSON path. Values are not range-checked here (see [`validate`]).
pub fn parse(text: &str) -> Result<JobSpec, SpecError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let spec: JobSpec = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let kind = if inner.is_syntax() || inner.is_eof() {
            "syntax"
        } else {
            "schema"
        };
        let mut path = if path == "." || path == "?" {
            String::new()
        } else {
            path
        };
        let message = inner.to_string();
        // Objects are tagged by "type": serde buffers them, so the tracked path stops at the
        // object (`specimen.objects[0]`). Append the unknown field's name to reach it.
        if let Some(field) = message
            .strip_prefix("unknown field `")
            .and_then(|m| m.split('`').next())
        {
            let last = path.rsplit(['.', ']']).next().unwrap_or("");
            if last != field {
                path = if path.is_empty() {
                    field.to_string()
                } else {
                    format!("{path}.{field}")
                };
            }
        }
        SpecError::Parse {
            path,
            message,
            kind,
        }
    })?;
    // one document: anything but whitespace after it is refused, not ignored
    de.end().map_err(|e| SpecError::Parse {
        path: String::new(),
        message: format!("{e} (after the end of the job document)"),
        kind: "syntax",
    })?;
    Ok(spec)
}

/// Parses, validates and fills in the defaults: the one entry point for a job document.
pub fn load(text: &str, limits: &Limits) -> Result<JobSpec, SpecError> {
    let mut spec = parse(text)?;
    let issues = validate(&spec, limits);
    if !issues.is_empty() {
        return Err(SpecError::Invalid(issues));
    }
    spec.fill_defaults();
    Ok(spec)
}
