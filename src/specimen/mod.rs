//! The specimen: the annotated fluorescent grid ([`grid`]), the background medium, and the
//! procedural objects that fill it ([`shapes`]).

pub mod grid;
pub mod shapes;

pub use grid::{Grid, Voxel};

use crate::physics::spectrum::Spectrum;
use crate::spec::{ObjectSpec, SpecimenSpec};
use shapes::Fill;
use thiserror::Error;

/// Errors filling the specimen, each with the JSON path of the object at fault.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct SpecimenError {
    pub path: String,
    pub message: String,
}

/// The background medium (MODEL.md, "Specimen"): refractive index, absorption μ_a(λ) and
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
/// dye name to its 1-based index in the scene's dye table.
pub fn build_grid(
    spec: &SpecimenSpec,
    seed: u64,
    dye_index: &dyn Fn(&str) -> Option<u8>,
) -> Result<Grid, SpecimenError> {
    let dims = grid_dims(spec.size_um, spec.voxel_size_um);
    let origin = spec
        .origin_um
        .unwrap_or([0, 1, 2].map(|k| -spec.size_um[k] / 2.0));
    let mut g = Grid::new(dims, spec.voxel_size_um, origin);
    for (i, o) in spec.objects.iter().enumerate() {
        let path = format!("specimen.objects[{i}]");
        let (dye, concentration, label) = o.fluor();
        let dye = dye_index(dye).ok_or_else(|| SpecimenError {
            path: format!("{path}.dye"),
            message: format!("no such dye: {dye:?}"),
        })?;
        let fill = Fill {
            dye,
            concentration,
            label: label.unwrap_or(i as u32 + 1),
        };
        match o {
            ObjectSpec::Box {
                center_um, size_um, ..
            } => shapes::fill_box(&mut g, *center_um, *size_um, fill),
            ObjectSpec::Sphere {
                center_um,
                radius_um,
                ..
            } => shapes::fill_sphere(&mut g, *center_um, *radius_um, fill),
            ObjectSpec::Layer {
                z_um, thickness_um, ..
            } => shapes::fill_layer(&mut g, *z_um, *thickness_um, fill),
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
                shapes::fill_beads(&mut g, &pos, *radius_um, fill)
            }
        }
    }
    Ok(g)
}
