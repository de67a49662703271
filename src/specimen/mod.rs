//! The specimen: the annotated fluorescent grid ([`grid`]), the background medium, and what
//! fills it: procedural shapes ([`shapes`]), neurons from SWC files ([`swc`], [`neuron`]),
//! synthetic neurons ([`procedural`]), blocks of many neurons ([`tissue`]), closed surface
//! meshes ([`mesh`]) and imported volumes ([`volume`]). Files are read at build time through
//! the job's data directory; the renderer does no I/O.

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
use crate::spec::{Compartment, NegativeRadii, ObjectSpec, SpecimenSpec};
use neuron::{Compartments, Placement};
use shapes::Fill;
use thiserror::Error;

/// Errors filling the specimen, each with the JSON path of the object at fault.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct SpecimenError {
    pub path: String,
    pub message: String,
}

/// The background medium (docs/physics.md §4, eq. (9)): refractive index, absorption μ_a(λ) and
/// scattering μ_s(λ), µm⁻¹. Scattering only removes light here (no in-scattering yet).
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

/// Voxel counts along each axis for a block of `size` at `voxel` (at least one voxel).
pub fn grid_dims(size_um: [f64; 3], voxel_um: f64) -> [usize; 3] {
    size_um.map(|s| ((s / voxel_um).round().max(1.0)) as usize)
}

/// Builds the grid of a validated specimen spec with defaults filled in. `dye_index` maps a
/// dye name to its 1-based index in the scene's dye table; files the objects name are read
/// through `data`.
pub fn build_grid(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
) -> Result<Grid, SpecimenError> {
    build_specimen(spec, seed, dye_index, data).map(|(g, _)| g)
}

/// What building the specimen found out: one record per voxelized neuron.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SpecimenReport {
    pub neurons: Vec<tissue::NeuronRecord>,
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
    }
}

/// Reads and parses an SWC file named by the spec.
pub fn read_swc(
    data: &DataDir,
    json_path: &str,
    file: &str,
    negative: NegativeRadii,
) -> Result<swc::Morphology, SpecimenError> {
    let text = data.read_text(json_path, file).map_err(build_err)?;
    swc::parse_with(&text, negative == NegativeRadii::Absolute).map_err(|e| SpecimenError {
        path: json_path.to_string(),
        message: format!("{file}: {e}"),
    })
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
        return Err(SpecimenError {
            path: json_path.to_string(),
            message: format!("no .swc files in {dir:?}"),
        });
    }
    let base = dir.trim_end_matches('/');
    Ok(names.into_iter().map(|n| format!("{base}/{n}")).collect())
}

/// Builds the grid and the report of a validated specimen spec (see [`build_grid`]).
pub fn build_specimen(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
    data: &DataDir,
) -> Result<(Grid, SpecimenReport), SpecimenError> {
    let dims = grid_dims(spec.size_um, spec.voxel_size_um);
    let origin = spec
        .origin_um
        .unwrap_or([0, 1, 2].map(|k| -spec.size_um[k] / 2.0));
    let mut g = Grid::new(dims, spec.voxel_size_um, origin);
    let mut report = SpecimenReport::default();
    let block = [g.origin_um, g.max_um()];
    for (i, o) in spec.objects.iter().enumerate() {
        let path = format!("specimen.objects[{i}]");
        let (dye_name, concentration, label) = o.fluor();
        let label = label.unwrap_or(i as u32 + 1);
        let lookup = |name: &str, p: String| {
            dye_index(name).ok_or_else(|| SpecimenError {
                path: p,
                message: format!("no such dye: {name:?}"),
            })
        };
        let fill = || -> Result<Fill, SpecimenError> {
            Ok(Fill {
                dye: lookup(dye_name, format!("{path}.dye"))?,
                concentration,
                label,
            })
        };
        let salt = crate::rng::hash_key(&[seed, i as u64, 0x5a17]);
        match o {
            ObjectSpec::Box {
                center_um, size_um, ..
            } => shapes::fill_box(&mut g, *center_um, *size_um, fill()?),
            ObjectSpec::Sphere {
                center_um,
                radius_um,
                ..
            } => shapes::fill_sphere(&mut g, *center_um, *radius_um, fill()?),
            ObjectSpec::Layer {
                z_um, thickness_um, ..
            } => shapes::fill_layer(&mut g, *z_um, *thickness_um, fill()?),
            ObjectSpec::Beads {
                count,
                radius_um,
                seed: bead_seed,
                region_um,
                positions_um,
                ..
            } => {
                let pos = match positions_um {
                    Some(p) => p.clone(),
                    None => shapes::bead_positions(
                        &g,
                        *count,
                        bead_seed.unwrap_or(seed ^ i as u64),
                        *region_um,
                    ),
                };
                shapes::fill_beads(&mut g, &pos, *radius_um, fill()?)
            }
            ObjectSpec::Swc {
                file,
                position_um,
                rotation_deg,
                scale,
                compartments: comps,
                negative_radii,
                ..
            } => {
                let f = fill()?;
                let m = read_swc(data, &format!("{path}.file"), file, *negative_radii)?;
                let placed = [tissue::Placed {
                    morphology: 0,
                    placement: Placement {
                        position: *position_um,
                        rotation: neuron::rotation_from_deg(*rotation_deg),
                        scale: *scale,
                    },
                    label,
                    dye: Some(0),
                }];
                report.neurons.extend(tissue::fill_population(
                    &mut g,
                    &[m],
                    std::slice::from_ref(file),
                    &placed,
                    &[(f.dye, dye_name.to_string())],
                    concentration,
                    compartments(comps),
                    salt,
                ));
            }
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
                compartments: comps,
                negative_radii,
                ..
            } => {
                let dyes = dye_list(dyes, &lookup, &path)?;
                let tseed = own_seed.unwrap_or(crate::spec::population_seed(seed, i));
                let (sources, placed) = match placement_csv {
                    Some(csv) => {
                        let jp = format!("{path}.placement_csv");
                        let text = data.read_text(&jp, csv).map_err(build_err)?;
                        let rows =
                            tissue::parse_placement_csv(&text).map_err(|m| SpecimenError {
                                path: jp.clone(),
                                message: format!("{csv}: {m}"),
                            })?;
                        let mut sources: Vec<String> = Vec::new();
                        let mut placed = Vec::new();
                        for (k, r) in rows.iter().enumerate() {
                            let m = match sources.iter().position(|s| s == &r.file) {
                                Some(m) => m,
                                None => {
                                    sources.push(r.file.clone());
                                    sources.len() - 1
                                }
                            };
                            let u = crate::rng::hash_uniforms::<2>(&[0x0071_550e, tseed, k as u64]);
                            placed.push(tissue::Placed {
                                morphology: m,
                                placement: Placement {
                                    position: r.position,
                                    rotation: neuron::rotation_from_deg([0.0, r.rotation_deg, 0.0]),
                                    scale: *scale,
                                },
                                label: label + k as u32,
                                dye: (u[0] < *labelled_fraction).then(|| {
                                    ((u[1] * dyes.len() as f64) as usize).min(dyes.len() - 1)
                                }),
                            });
                        }
                        (sources, placed)
                    }
                    None => {
                        let sources = match directory {
                            Some(d) => list_swc(data, &format!("{path}.directory"), d)?,
                            None => files.clone(),
                        };
                        let n = count.map_or(sources.len(), |c| c as usize);
                        let placed = tissue::random_placement(
                            n,
                            sources.len(),
                            region_um.unwrap_or(block),
                            *orientation,
                            *scale,
                            *labelled_fraction,
                            dyes.len(),
                            label,
                            tseed,
                        );
                        (sources, placed)
                    }
                };
                let check = crate::spec::MAX_LABEL;
                if placed.last().is_some_and(|p| p.label > check) {
                    return Err(SpecimenError {
                        path: format!("{path}.label"),
                        message: format!("labels run past {check} with {} neurons", placed.len()),
                    });
                }
                // parse only the files a labelled neuron uses
                let mut morphs = Vec::with_capacity(sources.len());
                for (k, f) in sources.iter().enumerate() {
                    let used = placed.iter().any(|p| p.morphology == k && p.dye.is_some());
                    let jp = match (placement_csv, directory) {
                        (Some(_), _) => format!("{path}.placement_csv"),
                        (None, Some(_)) => format!("{path}.directory"),
                        _ => format!("{path}.files[{k}]"),
                    };
                    morphs.push(if used {
                        read_swc(data, &jp, f, *negative_radii)?
                    } else {
                        swc::Morphology {
                            points: Vec::new(),
                            soma: swc::Soma::None,
                        }
                    });
                }
                report.neurons.extend(tissue::fill_population(
                    &mut g,
                    &morphs,
                    &sources,
                    &placed,
                    &dyes,
                    concentration,
                    compartments(comps),
                    salt,
                ));
            }
            ObjectSpec::ProceduralNeurons {
                count,
                region_um,
                seed: own_seed,
                labelled_fraction,
                dyes,
                compartments: comps,
                soma_radius_um,
                arbor_radius_um,
                axon_length_um,
                orientation,
                ..
            } => {
                let dyes = dye_list(dyes, &lookup, &path)?;
                let pseed = own_seed.unwrap_or(crate::spec::population_seed(seed, i));
                let mut placed = tissue::random_placement(
                    *count as usize,
                    *count as usize,
                    region_um.unwrap_or(block),
                    *orientation,
                    1.0,
                    *labelled_fraction,
                    dyes.len(),
                    label,
                    pseed,
                );
                let params = procedural::NeuronParams {
                    soma_radius_um: *soma_radius_um,
                    arbor_radius_um: *arbor_radius_um,
                    axon_length_um: *axon_length_um,
                };
                use rayon::prelude::*;
                let wanted: Vec<usize> = placed
                    .iter()
                    .filter(|p| p.dye.is_some())
                    .map(|p| p.morphology)
                    .collect();
                let morphs: Vec<swc::Morphology> = wanted
                    .par_iter()
                    .map(|&k| procedural::generate(pseed, k as u64, &params))
                    .collect();
                let sources: Vec<String> =
                    wanted.iter().map(|k| format!("procedural #{k}")).collect();
                for (next, p) in placed.iter_mut().filter(|p| p.dye.is_some()).enumerate() {
                    p.morphology = next;
                }
                report.neurons.extend(tissue::fill_population(
                    &mut g,
                    &morphs,
                    &sources,
                    &placed,
                    &dyes,
                    concentration,
                    compartments(comps),
                    salt,
                ));
            }
            ObjectSpec::Mesh {
                file,
                position_um,
                rotation_deg,
                scale,
                ..
            } => {
                let f = fill()?;
                let jp = format!("{path}.file");
                let bytes = data.read_bytes(&jp, file).map_err(build_err)?;
                let m = mesh::parse(file, &bytes).map_err(|e| SpecimenError {
                    path: jp.clone(),
                    message: format!("{file}: {e}"),
                })?;
                let place = Placement {
                    position: *position_um,
                    rotation: neuron::rotation_from_deg(*rotation_deg),
                    scale: *scale,
                };
                mesh::fill(&mut g, &m.placed(&place), f, salt).map_err(|e| SpecimenError {
                    path: jp,
                    message: format!("{file}: {e}"),
                })?;
            }
            ObjectSpec::Volume {
                file,
                header,
                voxel_size_um,
                position_um,
                scale,
                threshold,
                labels_file,
                ..
            } => {
                let f = fill()?;
                let jp = format!("{path}.file");
                let vol = volume::read(data, &jp, file, header.as_deref())?;
                let labels = match labels_file {
                    Some(l) => Some(volume::read(data, &format!("{path}.labels_file"), l, None)?),
                    None => None,
                };
                volume::fill(
                    &mut g,
                    &vol,
                    labels.as_ref(),
                    &volume::Mapping {
                        voxel_size_um: *voxel_size_um,
                        position_um: *position_um,
                        scale: *scale,
                        threshold: *threshold,
                        max_concentration: concentration,
                    },
                    f,
                )
                .map_err(|m| SpecimenError {
                    path: format!("{path}.labels_file"),
                    message: m,
                })?;
            }
        }
    }
    Ok((g, report))
}

/// (scene index, name) of each dye of a multi-dye object.
fn dye_list(
    dyes: &[String],
    lookup: &dyn Fn(&str, String) -> Result<u8, SpecimenError>,
    path: &str,
) -> Result<Vec<(u8, String)>, SpecimenError> {
    if dyes.is_empty() {
        return Err(SpecimenError {
            path: format!("{path}.dyes"),
            message: "needs at least one dye".into(),
        });
    }
    dyes.iter()
        .enumerate()
        .map(|(j, d)| Ok((lookup(d, format!("{path}.dyes[{j}]"))?, d.clone())))
        .collect()
}
