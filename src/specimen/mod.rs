//! The specimen: the annotated fluorescent grid ([`grid`]), the background medium, and what
//! fills it: procedural shapes ([`shapes`]), neurons from SWC files ([`swc`], [`neuron`]),
//! synthetic neurons ([`procedural`]), blocks of many neurons ([`tissue`]), closed surface
//! meshes ([`mesh`]) and imported volumes ([`volume`]). Files are read at build time through
//! the job's data directory; the renderer does no I/O.

pub mod crop;
pub mod footprint;
pub mod grid;
pub mod mesh;
pub mod neuron;
pub mod procedural;
pub mod shapes;
pub mod swc;
pub mod tissue;
pub mod volume;

pub use grid::{Grid, Voxel};

use crate::files::{BuildError, DataDir};
use crate::physics::spectrum::Spectrum;
use crate::spec::{Compartment, NegativeRadii, ObjectSpec, Orientation, SpecimenSpec, ZeroRadii};
use neuron::{Compartments, Placement};
use shapes::Fill;
use thiserror::Error;

/// Errors filling the specimen, each with the JSON path of the object at fault; `more` holds
/// the further failures found in the same pass (every bad file of a tissue).
#[derive(Debug, Error)]
#[error("{path}: {message}{}", crate::files::more_text(more))]
pub struct SpecimenError {
    pub path: String,
    pub message: String,
    pub more: Vec<(String, String)>,
}

impl SpecimenError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
            more: Vec::new(),
        }
    }

    /// One error holding all of `errors` (None when there are none), the first as its own.
    fn gather(errors: Vec<SpecimenError>) -> Option<Self> {
        let mut it = errors.into_iter();
        let mut first = it.next()?;
        for e in it {
            first.more.push((e.path, e.message));
            first.more.extend(e.more);
        }
        Some(first)
    }
}

impl From<SpecimenError> for BuildError {
    fn from(e: SpecimenError) -> Self {
        BuildError {
            path: e.path,
            message: e.message,
            more: e.more,
        }
    }
}

/// The background medium (docs/physics.md §4, eq. (9)): refractive index, absorption μ_a(λ) and
/// scattering μ_s(λ), µm⁻¹, with the Henyey–Greenstein g of its phase function (§19).
#[derive(Clone, Debug, PartialEq)]
pub struct Medium {
    pub refractive_index: f64,
    pub mu_a: Spectrum,
    pub mu_s: Spectrum,
    pub anisotropy: f64,
}

impl Medium {
    /// The medium's part of μ_ext(λ) = Σ σ N + μ_a + μ_s, per bin.
    pub fn mu_ext(&self) -> Spectrum {
        Spectrum::from_bins(
            self.mu_a
                .values()
                .iter()
                .zip(self.mu_s.values())
                .map(|(a, s)| a + s)
                .collect(),
        )
    }

    /// The medium's μ_a + μ_s at any wavelength.
    pub fn mu_ext_at(&self, lambda_nm: f64) -> f64 {
        self.mu_a.at(lambda_nm) + self.mu_s.at(lambda_nm)
    }
}

/// The block's corner with the smallest coordinates, µm: `origin_um`, else the block
/// centred on 0.
pub fn block_origin(spec: &SpecimenSpec) -> [f64; 3] {
    spec.origin_um
        .unwrap_or([0, 1, 2].map(|k| -spec.size_um[k] / 2.0))
}

/// Voxel counts along each axis for a block of `size` at `voxel` (at least one voxel).
pub fn grid_dims(size_um: [f64; 3], voxel_um: f64) -> [usize; 3] {
    size_um.map(|s| ((s / voxel_um).round().max(1.0)) as usize)
}

/// Builds the grid of a validated specimen spec with defaults filled in. `dye_index` maps a
/// dye name to its 1-based index in the scene's dye table; files the objects name are read
/// through `data`. The grid may take at most `budget_bytes` (see [`build_specimen_within`]).
pub fn build_grid(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
    budget_bytes: u64,
) -> Result<Grid, SpecimenError> {
    build_specimen_within(spec, seed, dye_index, data, budget_bytes).map(|(g, _)| g)
}

/// What building the specimen found out: one record per voxelized neuron, and the warnings
/// (each naming the JSON path of its object) that `lsfm check`, summary.json, specimen.json
/// and the service's job status show.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SpecimenReport {
    pub neurons: Vec<tissue::NeuronRecord>,
    pub meshes: Vec<mesh::MeshRecord>,
    pub warnings: Vec<String>,
}

fn compartments(v: &[Compartment]) -> Compartments {
    let has = |c| v.contains(&c);
    Compartments {
        soma: has(Compartment::Soma),
        axon: has(Compartment::Axon),
        basal: has(Compartment::Basal),
        apical: has(Compartment::Apical),
        other: has(Compartment::Other),
    }
}

fn build_err(e: BuildError) -> SpecimenError {
    SpecimenError {
        path: e.path,
        message: e.message,
        more: e.more,
    }
}

/// Reads and parses an SWC file named by the spec.
pub fn read_swc(
    data: &DataDir,
    json_path: &str,
    file: &str,
    rules: swc::RadiusRules,
) -> Result<swc::Morphology, SpecimenError> {
    let text = data.read_text(json_path, file).map_err(build_err)?;
    swc::parse_with(&text, rules).map_err(|e| SpecimenError::new(json_path, format!("{file}: {e}")))
}

/// The `*.swc` files of a directory (relative paths, sorted by name).
fn list_swc(data: &DataDir, json_path: &str, dir: &str) -> Result<Vec<String>, SpecimenError> {
    let names: Vec<String> = data
        .list_dir(json_path, dir)
        .map_err(build_err)?
        .into_iter()
        .filter(|n| n.to_ascii_lowercase().ends_with(".swc"))
        .collect();
    if names.is_empty() {
        return Err(SpecimenError::new(
            json_path.to_string(),
            format!("no .swc files in {dir:?}"),
        ));
    }
    let base = dir.trim_end_matches('/');
    Ok(names.into_iter().map(|n| format!("{base}/{n}")).collect())
}

/// Builds the grid and the report of a validated specimen spec (see [`build_grid`]): the
/// objects are filled in the spec's order, each by the function for its type.
pub fn build_specimen(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
) -> Result<(Grid, SpecimenReport), SpecimenError> {
    build_specimen_within(spec, seed, dye_index, data, u64::MAX)
}

/// [`build_specimen`] with the grid's arrays held to `budget_bytes`: the object whose voxels
/// would take the grid past it is an error naming that object and the budget (the build
/// stops there rather than the allocator aborting the process).
pub fn build_specimen_within(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
    budget_bytes: u64,
) -> Result<(Grid, SpecimenReport), SpecimenError> {
    run_builder(spec, seed, dye_index, data, budget_bytes, false)
}

/// Checks a specimen as its build would — every file it names read and parsed, every dye and
/// placement resolved — without filling a voxel: what `lsfm check` and a submission to the
/// service do (the grid is built when the job renders). The report holds the warnings known
/// without voxels (objects cropped by the block: shapes, beads, meshes, volumes); those of
/// neurons, and whether the specimen holds any dye, come with the build.
pub fn survey(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
) -> Result<SpecimenReport, SpecimenError> {
    run_builder(spec, seed, dye_index, data, u64::MAX, true).map(|(_, r)| r)
}

fn run_builder(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
    budget_bytes: u64,
    dry: bool,
) -> Result<(Grid, SpecimenReport), SpecimenError> {
    let dims = grid_dims(spec.size_um, spec.voxel_size_um);
    let origin = block_origin(spec);
    let table = Grid::table_bytes(dims);
    if table > budget_bytes {
        return Err(over_budget("specimen", budget_bytes));
    }
    let g = Grid::new(dims, spec.voxel_size_um, origin).with_budget(budget_bytes);
    // a medium index per voxel only where some object carries a medium (docs/physics.md §23)
    let g = if spec
        .objects
        .iter()
        .any(|o| object_medium_index(o, &spec.medium, &mut 0) != 0)
    {
        g.with_media()
    } else {
        g
    };
    let mut b = Builder {
        block: [g.origin_um, g.max_um()],
        g,
        dry,
        may_hold_dye: false,
        report: SpecimenReport::default(),
        seed,
        dye_index,
        data,
    };
    let mut media = 0u8;
    for (i, o) in spec.objects.iter().enumerate() {
        let mut obj = Object::new(i, o, seed);
        obj.medium = object_medium_index(o, &spec.medium, &mut media);
        // where neurons lie is known once they are voxelized
        if matches!(
            o,
            ObjectSpec::Swc { .. }
                | ObjectSpec::Tissue { .. }
                | ObjectSpec::ProceduralNeurons { .. }
        ) {
            b.may_hold_dye = true;
        }
        match o {
            ObjectSpec::Box {
                center_um, size_um, ..
            } => b.add_box(&obj, *center_um, *size_um)?,
            ObjectSpec::Sphere {
                center_um,
                radius_um,
                ..
            } => b.add_sphere(&obj, *center_um, *radius_um)?,
            ObjectSpec::Beads {
                count,
                radius_um,
                seed: bead_seed,
                region_um,
                positions_um,
                ..
            } => b.add_beads(
                &obj,
                *count,
                *radius_um,
                *bead_seed,
                *region_um,
                positions_um.as_deref(),
            )?,
            ObjectSpec::Layer {
                z_um, thickness_um, ..
            } => b.add_layer(&obj, *z_um, *thickness_um)?,
            ObjectSpec::Swc {
                file,
                position_um,
                rotation_deg,
                scale,
                compartments,
                negative_radii,
                zero_radii,
                ..
            } => b.add_swc(
                &obj,
                file,
                placement(*position_um, *rotation_deg, *scale),
                compartments,
                (*negative_radii, *zero_radii),
            )?,
            ObjectSpec::Tissue {
                files,
                directory,
                placement_csv,
                count,
                region_um,
                orientation,
                labelled_fraction,
                dyes,
                scale,
                seed: own_seed,
                compartments,
                negative_radii,
                zero_radii,
                ..
            } => b.add_tissue(
                &obj,
                &TissueFields {
                    files,
                    directory: directory.as_deref(),
                    placement_csv: placement_csv.as_deref(),
                    count: *count,
                    region_um: *region_um,
                    orientation: *orientation,
                    labelled_fraction: *labelled_fraction,
                    dyes,
                    scale: *scale,
                    seed: *own_seed,
                    compartments,
                    negative_radii: *negative_radii,
                    zero_radii: *zero_radii,
                },
            )?,
            ObjectSpec::ProceduralNeurons {
                count,
                region_um,
                seed: own_seed,
                labelled_fraction,
                dyes,
                compartments,
                soma_radius_um,
                arbor_radius_um,
                axon_length_um,
                orientation,
                ..
            } => b.add_procedural_neurons(
                &obj,
                &ProceduralFields {
                    count: *count,
                    region_um: *region_um,
                    seed: *own_seed,
                    labelled_fraction: *labelled_fraction,
                    dyes,
                    compartments,
                    params: procedural::NeuronParams {
                        soma_radius_um: *soma_radius_um,
                        arbor_radius_um: *arbor_radius_um,
                        axon_length_um: *axon_length_um,
                    },
                    orientation: *orientation,
                },
            )?,
            ObjectSpec::Mesh {
                file,
                position_um,
                rotation_deg,
                scale,
                ..
            } => b.add_mesh(&obj, file, placement(*position_um, *rotation_deg, *scale))?,
            ObjectSpec::Volume {
                file,
                header,
                voxel_size_um,
                position_um,
                scale,
                threshold,
                labels_file,
                ..
            } => b.add_volume(
                &obj,
                file,
                header.as_deref(),
                labels_file.as_deref(),
                &volume::Mapping {
                    voxel_size_um: *voxel_size_um,
                    position_um: *position_um,
                    scale: *scale,
                    threshold: *threshold,
                    max_concentration: obj.concentration,
                },
            )?,
        }
        if b.g.over_budget() {
            return Err(over_budget(&obj.path, budget_bytes));
        }
    }
    // a survey fills nothing: it refuses a specimen whose every object lies wholly outside
    // the block; the build, one whose grid holds no dye
    let none = if dry {
        !b.may_hold_dye
    } else {
        !b.g.holds_dye()
    };
    if none {
        let mut message = String::from(
            "the specimen holds no dye: no object puts any inside the block (see specimen.size_um and origin_um)",
        );
        for w in &b.report.warnings {
            message += &format!("; {w}");
        }
        return Err(SpecimenError::new("specimen.objects", message));
    }
    Ok((b.g, b.report))
}

/// The error of a specimen whose grid would not fit its memory budget.
fn over_budget(path: &str, budget_bytes: u64) -> SpecimenError {
    SpecimenError::new(
        path,
        format!(
            "the specimen's grid needs more memory than the job may give it ({}; use larger \
             voxels or a smaller block, or raise lsfm serve's --max-memory)",
            crate::machine::format_bytes(budget_bytes)
        ),
    )
}

/// p' = position + R · (scale · p), R from `rotation_deg` (see [`neuron::rotation_from_deg`]).
fn placement(position_um: [f64; 3], rotation_deg: [f64; 3], scale: f64) -> Placement {
    Placement {
        position: position_um,
        rotation: neuron::rotation_from_deg(rotation_deg),
        scale,
    }
}

/// One object of the spec as its filler sees it.
struct Object<'a> {
    /// Its place in `specimen.objects`, and the JSON path of that.
    index: usize,
    path: String,
    /// The dye of a one-dye object (of tissue and procedural neurons, the first of `dyes`,
    /// which their fillers do not use: they take the whole list).
    dye_name: &'a str,
    concentration: f64,
    /// The label given, else the object's 1-based index (a population's first label).
    label: u32,
    /// Decorrelates the object's sample lattices from the other objects'.
    salt: u64,
    /// The index of its own medium in the scene's media ([`object_medium_index`]), 0 for
    /// none.
    medium: u8,
}

/// The medium index of object `o` (docs/physics.md §23): the objects of a type that carries
/// a medium (box, sphere, layer) and give one other than the background's `bg` count 1, 2, …
/// in spec order (`next` is the last handed out); 0 for the rest (a medium equal to the
/// background's is the background). The scene's media table follows the same order.
pub fn object_medium_index(o: &ObjectSpec, bg: &crate::spec::MediumSpec, next: &mut u8) -> u8 {
    let carries = matches!(
        o,
        ObjectSpec::Box { .. } | ObjectSpec::Sphere { .. } | ObjectSpec::Layer { .. }
    );
    if carries && o.medium().is_some_and(|m| !m.is_background(bg)) {
        *next = next.saturating_add(1);
        *next
    } else {
        0
    }
}

impl<'a> Object<'a> {
    fn new(index: usize, o: &'a ObjectSpec, seed: u64) -> Self {
        let (dye_name, concentration, label) = o.fluor();
        Self {
            index,
            path: format!("specimen.objects[{index}]"),
            dye_name,
            concentration,
            label: label.unwrap_or(index as u32 + 1),
            salt: crate::rng::hash_key(&[seed, index as u64, 0x5a17]),
            medium: 0,
        }
    }
}

/// A tissue object's fields (`ObjectSpec::Tissue`).
struct TissueFields<'a> {
    files: &'a [String],
    directory: Option<&'a str>,
    placement_csv: Option<&'a str>,
    count: Option<u32>,
    region_um: Option<[[f64; 3]; 2]>,
    orientation: Orientation,
    labelled_fraction: f64,
    dyes: &'a [String],
    scale: f64,
    seed: Option<u64>,
    compartments: &'a [Compartment],
    negative_radii: NegativeRadii,
    zero_radii: ZeroRadii,
}

/// A procedural_neurons object's fields (`ObjectSpec::ProceduralNeurons`).
struct ProceduralFields<'a> {
    count: u32,
    region_um: Option<[[f64; 3]; 2]>,
    seed: Option<u64>,
    labelled_fraction: f64,
    dyes: &'a [String],
    compartments: &'a [Compartment],
    params: procedural::NeuronParams,
    orientation: Orientation,
}

/// The specimen being built, and what filling every object needs: the spec's seed, the
/// block's corners, the scene's dye table and the data directory.
struct Builder<'a> {
    g: Grid,
    /// A survey: every file read and checked, no voxel filled (see [`survey`]).
    dry: bool,
    /// Some object reaches into the block (or may: neurons are placed when voxelized).
    may_hold_dye: bool,
    report: SpecimenReport,
    seed: u64,
    block: [[f64; 3]; 2],
    dye_index: &'a dyn Fn(&str) -> Option<u8>,
    data: &'a DataDir,
}

impl Builder<'_> {
    /// The scene's index of dye `name`, which the spec names at `path`.
    fn dye(&self, name: &str, path: String) -> Result<u8, SpecimenError> {
        (self.dye_index)(name)
            .ok_or_else(|| SpecimenError::new(path, format!("no such dye: {name:?}")))
    }

    /// What a one-dye object writes into its voxels.
    fn fill(&self, obj: &Object) -> Result<Fill, SpecimenError> {
        Ok(Fill {
            dye: self.dye(obj.dye_name, format!("{}.dye", obj.path))?,
            concentration: obj.concentration,
            label: obj.label,
            medium: obj.medium,
        })
    }

    /// (scene index, name) of each dye of a multi-dye object.
    fn dye_list(&self, dyes: &[String], path: &str) -> Result<Vec<(u8, String)>, SpecimenError> {
        if dyes.is_empty() {
            return Err(SpecimenError::new(
                format!("{path}.dyes"),
                "needs at least one dye",
            ));
        }
        dyes.iter()
            .enumerate()
            .map(|(j, d)| Ok((self.dye(d, format!("{path}.dyes[{j}]"))?, d.clone())))
            .collect()
    }

    /// Warns when object `obj` (a `what`) with bounding box [lo, hi] is cropped by the block.
    fn warn_crop(&mut self, obj: &Object, what: &str, lo: [f64; 3], hi: [f64; 3]) {
        let c = crop::classify(lo, hi, self.block);
        self.may_hold_dye |= c != crop::Crop::Outside;
        self.report
            .warnings
            .extend(crop::warning(&obj.path, what, c));
    }

    /// Voxelizes a population of labelled neurons (tissue, procedural), keeping their records
    /// and the warning for those the block crops.
    fn fill_neurons(
        &mut self,
        obj: &Object,
        morphs: &[swc::Morphology],
        sources: &[String],
        placed: &[tissue::Placed],
        dyes: &[(u8, String)],
        comps: &[Compartment],
    ) {
        let records = tissue::fill_population(
            &mut self.g,
            morphs,
            sources,
            placed,
            dyes,
            obj.concentration,
            compartments(comps),
            obj.salt,
        );
        self.warn_population(obj, "labelled neurons", &records);
        self.report.neurons.extend(records);
    }

    /// Warns when members of a population (neurons) reach past the block's faces.
    fn warn_population(&mut self, obj: &Object, what: &str, records: &[tissue::NeuronRecord]) {
        let count = |c: crop::Crop| records.iter().filter(|r| r.crop == c).count();
        self.report.warnings.extend(crop::population_warning(
            &obj.path,
            what,
            records.len(),
            count(crop::Crop::Partly),
            count(crop::Crop::Outside),
        ));
    }

    /// How an SWC object's radii are read: a zero radius, where it is allowed, becomes half
    /// a voxel in the specimen (in the file's units: divided by the object's `scale`).
    fn radius_rules(
        &self,
        (negative, zero): (NegativeRadii, ZeroRadii),
        scale: f64,
    ) -> swc::RadiusRules {
        swc::RadiusRules {
            abs_negative: negative == NegativeRadii::Absolute,
            zero_as: (zero == ZeroRadii::MinVoxel).then(|| self.g.voxel_um / 2.0 / scale),
        }
    }

    /// Reads an SWC file under `rules`, with a warning when zero radii were replaced.
    fn read_swc(
        &mut self,
        json_path: &str,
        file: &str,
        rules: swc::RadiusRules,
    ) -> Result<swc::Morphology, SpecimenError> {
        let m = read_swc(self.data, json_path, file, rules)?;
        if let Some(first) = m.zero_radius_lines.first() {
            self.report.warnings.push(format!(
                "{json_path}: {file}: {} point(s) of radius 0 (the first on line {first}) read as half a voxel, {} µm (\"zero_radii\": \"min_voxel\")",
                m.zero_radius_lines.len(),
                self.g.voxel_um / 2.0
            ));
        }
        Ok(m)
    }

    fn add_box(
        &mut self,
        obj: &Object,
        center_um: [f64; 3],
        size_um: [f64; 3],
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        if !self.dry {
            // a survey reads and checks, and fills nothing
            shapes::fill_box(&mut self.g, center_um, size_um, fill);
        }
        let half = size_um.map(|s| s / 2.0);
        self.warn_crop(
            obj,
            "box",
            [0, 1, 2].map(|k| center_um[k] - half[k]),
            [0, 1, 2].map(|k| center_um[k] + half[k]),
        );
        Ok(())
    }

    fn add_sphere(
        &mut self,
        obj: &Object,
        center_um: [f64; 3],
        radius_um: f64,
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        if !self.dry {
            // a survey reads and checks, and fills nothing
            shapes::fill_sphere(&mut self.g, center_um, radius_um, fill);
        }
        self.warn_crop(
            obj,
            "sphere",
            center_um.map(|c| c - radius_um),
            center_um.map(|c| c + radius_um),
        );
        Ok(())
    }

    /// Beads at `positions_um`, else at `count` positions drawn from the bead seed (by
    /// default the spec's seed and the object's index) in `region_um` or the block.
    fn add_beads(
        &mut self,
        obj: &Object,
        count: u32,
        radius_um: f64,
        bead_seed: Option<u64>,
        region_um: Option<[[f64; 3]; 2]>,
        positions_um: Option<&[[f64; 3]]>,
    ) -> Result<(), SpecimenError> {
        let drawn;
        let positions = match positions_um {
            Some(p) => p,
            None => {
                let seed = bead_seed.unwrap_or(self.seed ^ obj.index as u64);
                drawn = shapes::bead_positions(&self.g, count, seed, region_um);
                &drawn
            }
        };
        let fill = self.fill(obj)?;
        if !self.dry {
            // a survey reads and checks, and fills nothing
            shapes::fill_beads(&mut self.g, positions, radius_um, fill);
        }
        // a bead under half a voxel goes to the voxel of its centre: only that point counts
        let reach = if radius_um >= self.g.voxel_um / 2.0 {
            radius_um
        } else {
            0.0
        };
        let crops: Vec<crop::Crop> = positions
            .iter()
            .map(|p| crop::classify(p.map(|c| c - reach), p.map(|c| c + reach), self.block))
            .collect();
        let count = |c: crop::Crop| crops.iter().filter(|&&x| x == c).count();
        self.may_hold_dye |= count(crop::Crop::Outside) < crops.len();
        self.report.warnings.extend(crop::population_warning(
            &obj.path,
            "beads",
            crops.len(),
            count(crop::Crop::Partly),
            count(crop::Crop::Outside),
        ));
        Ok(())
    }

    /// A layer (or plane) spanning the block in x and y.
    fn add_layer(
        &mut self,
        obj: &Object,
        z_um: f64,
        thickness_um: f64,
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        if !self.dry {
            // a survey reads and checks, and fills nothing
            shapes::fill_layer(&mut self.g, z_um, thickness_um, fill);
        }
        let [b0, b1] = self.block;
        let t = thickness_um / 2.0;
        self.warn_crop(
            obj,
            "layer",
            [b0[0], b0[1], z_um - t],
            [b1[0], b1[1], z_um + t],
        );
        Ok(())
    }

    /// One neuron from an SWC file, voxelized as a population of one.
    fn add_swc(
        &mut self,
        obj: &Object,
        file: &str,
        placement: Placement,
        comps: &[Compartment],
        radii: (NegativeRadii, ZeroRadii),
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        let rules = self.radius_rules(radii, placement.scale);
        let morphology = self.read_swc(&format!("{}.file", obj.path), file, rules)?;
        let placed = [tissue::Placed {
            morphology: 0,
            placement,
            label: obj.label,
            dye: Some(0),
        }];
        if self.dry {
            return Ok(()); // surveyed: read and checked, not filled
        }
        let records = tissue::fill_population(
            &mut self.g,
            &[morphology],
            &[file.to_string()],
            &placed,
            &[(fill.dye, obj.dye_name.to_string())],
            obj.concentration,
            compartments(comps),
            obj.salt,
        );
        for r in &records {
            let w = crop::warning(&obj.path, "neuron", r.crop);
            self.report.warnings.extend(w);
        }
        self.report.neurons.extend(records);
        Ok(())
    }

    /// Many SWC neurons, placed from a CSV or at random, each its own label; only the files
    /// a labelled neuron uses are read.
    fn add_tissue(&mut self, obj: &Object, t: &TissueFields) -> Result<(), SpecimenError> {
        let path = &obj.path;
        let dyes = self.dye_list(t.dyes, path)?;
        let seed = t
            .seed
            .unwrap_or(crate::spec::population_seed(self.seed, obj.index));
        let (sources, placed) = match t.placement_csv {
            Some(csv) => self.csv_placement(obj, t, csv, dyes.len(), seed)?,
            None => {
                let sources = match t.directory {
                    Some(d) => list_swc(self.data, &format!("{path}.directory"), d)?,
                    None => t.files.to_vec(),
                };
                let n = t.count.map_or(sources.len(), |c| c as usize);
                let placed = tissue::random_placement(
                    n,
                    sources.len(),
                    t.region_um.unwrap_or(self.block),
                    t.orientation,
                    t.scale,
                    t.labelled_fraction,
                    dyes.len(),
                    obj.label,
                    seed,
                );
                (sources, placed)
            }
        };
        let max_label = crate::spec::MAX_LABEL;
        if placed.last().is_some_and(|p| p.label > max_label) {
            return Err(SpecimenError::new(
                format!("{path}.label"),
                format!("labels run past {max_label} with {} neurons", placed.len()),
            ));
        }
        // every file is read before any error is returned, so each bad one is named
        let rules = self.radius_rules((t.negative_radii, t.zero_radii), t.scale);
        let mut morphs = Vec::with_capacity(sources.len());
        let mut errors = Vec::new();
        for (k, f) in sources.iter().enumerate() {
            let used = placed.iter().any(|p| p.morphology == k && p.dye.is_some());
            let json_path = match (t.placement_csv, t.directory) {
                (Some(_), _) => format!("{path}.placement_csv"),
                (None, Some(_)) => format!("{path}.directory"),
                _ => format!("{path}.files[{k}]"),
            };
            let read = if used {
                self.read_swc(&json_path, f, rules)
            } else {
                Ok(swc::Morphology {
                    points: Vec::new(),
                    soma: swc::Soma::None,
                    zero_radius_lines: Vec::new(),
                })
            };
            match read {
                Ok(m) => morphs.push(m),
                Err(e) => errors.push(e),
            }
        }
        if let Some(e) = SpecimenError::gather(errors) {
            return Err(e);
        }
        if self.dry {
            return Ok(()); // surveyed: read and checked, not filled
        }
        self.fill_neurons(obj, &morphs, &sources, &placed, &dyes, t.compartments);
        Ok(())
    }

    /// A tissue's neurons from its placement CSV, one a row: the files the rows name (each
    /// once, in the order of first use) and the neurons, labelled with probability
    /// `labelled_fraction` and given one of `n_dyes` dyes, both drawn from `seed` and the row.
    fn csv_placement(
        &self,
        obj: &Object,
        t: &TissueFields,
        csv: &str,
        n_dyes: usize,
        seed: u64,
    ) -> Result<(Vec<String>, Vec<tissue::Placed>), SpecimenError> {
        let json_path = format!("{}.placement_csv", obj.path);
        let text = self.data.read_text(&json_path, csv).map_err(build_err)?;
        let rows = tissue::parse_placement_csv(&text)
            .map_err(|m| SpecimenError::new(json_path.clone(), format!("{csv}: {m}")))?;
        let mut sources: Vec<String> = Vec::new();
        let mut placed = Vec::new();
        for (k, r) in rows.iter().enumerate() {
            let morphology = match sources.iter().position(|s| s == &r.file) {
                Some(m) => m,
                None => {
                    sources.push(r.file.clone());
                    sources.len() - 1
                }
            };
            let u = crate::rng::hash_uniforms::<2>(&[0x0071_550e, seed, k as u64]);
            placed.push(tissue::Placed {
                morphology,
                placement: Placement {
                    position: r.position,
                    rotation: neuron::rotation_from_deg([0.0, r.rotation_deg, 0.0]),
                    scale: t.scale,
                },
                label: obj.label + k as u32,
                dye: (u[0] < t.labelled_fraction)
                    .then(|| ((u[1] * n_dyes as f64) as usize).min(n_dyes - 1)),
            });
        }
        Ok((sources, placed))
    }

    /// Synthetic neurons from the seed, placed at random; only the labelled ones are
    /// generated.
    fn add_procedural_neurons(
        &mut self,
        obj: &Object,
        p: &ProceduralFields,
    ) -> Result<(), SpecimenError> {
        use rayon::prelude::*;
        let dyes = self.dye_list(p.dyes, &obj.path)?;
        if self.dry {
            return Ok(()); // generated from the seed: nothing to read or check
        }
        let seed = p
            .seed
            .unwrap_or(crate::spec::population_seed(self.seed, obj.index));
        let mut placed = tissue::random_placement(
            p.count as usize,
            p.count as usize,
            p.region_um.unwrap_or(self.block),
            p.orientation,
            1.0,
            p.labelled_fraction,
            dyes.len(),
            obj.label,
            seed,
        );
        let wanted: Vec<usize> = placed
            .iter()
            .filter(|n| n.dye.is_some())
            .map(|n| n.morphology)
            .collect();
        let morphs: Vec<swc::Morphology> = wanted
            .par_iter()
            .map(|&k| procedural::generate(seed, k as u64, &p.params))
            .collect();
        let sources: Vec<String> = wanted.iter().map(|k| format!("procedural #{k}")).collect();
        for (next, n) in placed.iter_mut().filter(|n| n.dye.is_some()).enumerate() {
            n.morphology = next;
        }
        self.fill_neurons(obj, &morphs, &sources, &placed, &dyes, p.compartments);
        Ok(())
    }

    /// A closed surface mesh, solid-voxelized.
    fn add_mesh(
        &mut self,
        obj: &Object,
        file: &str,
        placement: Placement,
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        let json_path = format!("{}.file", obj.path);
        let bytes = self.data.read_bytes(&json_path, file).map_err(build_err)?;
        let at = |e: mesh::MeshError| SpecimenError::new(json_path.clone(), format!("{file}: {e}"));
        let m = mesh::parse(file, &bytes).map_err(at)?.placed(&placement);
        let (lo, hi) = m.bounds();
        let crop = crop::classify(lo, hi, self.block);
        self.may_hold_dye |= crop != crop::Crop::Outside;
        self.report
            .warnings
            .extend(crop::warning(&obj.path, "mesh", crop));
        if self.dry {
            return Ok(()); // surveyed: read and checked, not filled
        }
        let voxelized = mesh::fill(&mut self.g, &m, fill, obj.salt).map_err(at)?;
        self.report.meshes.push(mesh::MeshRecord {
            label: obj.label,
            dye: obj.dye_name.to_string(),
            source: file.to_string(),
            mesh_volume_um3: m.volume(),
            voxelized_volume_um3: voxelized,
            crop,
        });
        Ok(())
    }

    /// An imported volume (and its labels), mapped to concentration and labels.
    fn add_volume(
        &mut self,
        obj: &Object,
        file: &str,
        header: Option<&str>,
        labels_file: Option<&str>,
        mapping: &volume::Mapping,
    ) -> Result<(), SpecimenError> {
        let fill = self.fill(obj)?;
        let vol = volume::read(self.data, &format!("{}.file", obj.path), file, header)?;
        let labels = match labels_file {
            Some(l) => Some(volume::read(
                self.data,
                &format!("{}.labels_file", obj.path),
                l,
                None,
            )?),
            None => None,
        };
        let (lo, hi) = volume::extent(&vol, mapping);
        self.warn_crop(obj, "volume", lo, hi);
        if self.dry {
            return Ok(()); // surveyed: read and checked, not filled
        }
        volume::fill(&mut self.g, &vol, labels.as_ref(), mapping, fill)
            .map_err(|message| SpecimenError::new(format!("{}.labels_file", obj.path), message))?;
        Ok(())
    }
}
