//! The excitation field of one section and channel: the sheet attenuated along its path
//! (MODEL.md, "Light sheet": E(p) · exp(−τ(p)), τ a prefix sum of μ_ext(λ_ex) along x per
//! voxel row, exact for piecewise-constant voxels), and the photons the section emits,
//! computed from the model voxel by voxel (MODEL.md, "Fluorescence emission").

use super::scene::{Channel, Scene};
use crate::physics::sheet::{Propagation, Sheet, SheetProfile};
use crate::physics::units;
use crate::specimen::grid::BRICK;
use crate::specimen::Grid;
use rayon::prelude::*;

/// Attenuation of the sheet over the voxels it can reach in one section, stored for the
/// occupied bricks only (memory and time follow the occupied voxels, not the block's size).
#[derive(Clone, Debug)]
pub struct Excitation {
    pub sheet: Sheet,
    /// Sheet position z_s, µm.
    pub z_s: f64,
    /// N_ph, photons over the exposure.
    pub photons: f64,
    /// Half-extent in z of the sheet's support used for integration, µm.
    pub half_support: f64,
    /// Voxel ranges [lo, hi) along z and y where the sheet is non-zero.
    pub iz: (usize, usize),
    pub iy: (usize, usize),
    /// For each brick of the grid's pool: its block of cells in `field`, or NONE.
    brick_field: Vec<u32>,
    /// Per voxel of the bricks the sheet reaches: [exp(−τ) at the face where the sheet enters
    /// it, μ_ext(λ_ex) in µm⁻¹], 512 cells per brick in the grid's in-brick order.
    field: Vec<[f32; 2]>,
    /// σ_d(λ_ex) of each scene dye, µm².
    pub sigma_ex: Vec<f64>,
    /// Photons emitted (into 4π) by each dye over the section's exposure.
    pub emitted_per_dye: Vec<f64>,
    /// Largest photons absorbed per molecule over the exposure (E · σ), for the saturation check.
    pub max_absorbed_per_molecule: f64,
}

const NONE: u32 = u32::MAX;
const CELLS: usize = BRICK * BRICK * BRICK;

/// φ₁(x) = (eˣ − 1)/x, exact to double precision (series near 0).
#[inline]
pub fn phi1(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 + x * (0.5 + x * (1.0 / 6.0 + x / 24.0))
    } else {
        x.exp_m1() / x
    }
}

/// eˣ, with the series near 0 (no libm call for optically thin voxels).
#[inline]
pub fn exp_small(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 + x * (1.0 + x * (0.5 + x / 6.0))
    } else {
        x.exp()
    }
}

/// What one brick row (fixed brick y and z) of the slab produced.
struct BrickRow {
    /// (grid pool brick, its 512 cells)
    bricks: Vec<(usize, Vec<[f32; 2]>)>,
    emitted: Vec<f64>,
    max_abs: f64,
}

impl Excitation {
    /// [exp(−τ_face), μ_ex] of the voxel in grid pool slot `slot`, if the sheet reaches its brick.
    #[inline]
    pub fn cell(&self, slot: usize) -> Option<[f32; 2]> {
        let f = *self.brick_field.get(slot / CELLS)?;
        (f != NONE).then(|| self.field[f as usize * CELLS + slot % CELLS])
    }

    /// Total photons emitted in the section over the exposure.
    pub fn emitted_total(&self) -> f64 {
        // fold from +0.0: an empty float sum is −0.0
        self.emitted_per_dye.iter().fold(0.0, |a, b| a + b)
    }

    /// Computes the field of the section at z_s for `channel`: for every voxel row along x
    /// inside the sheet's support, τ accumulates voxel by voxel in the direction of travel
    /// (empty bricks add the medium's μ over their length), and each dye voxel's emission
    /// ∫_voxel E σ N φ dV is summed exactly (MODEL.md, "Light sheet" and "Fluorescence emission").
    pub fn compute(scene: &Scene, channel: &Channel, z_s: f64) -> Self {
        let g = &scene.grid;
        let sheet = scene.sheet_for(channel);
        let v = g.voxel_um;
        let lo = g.origin_um;
        let hi = g.max_um();
        let half_support = sheet.max_half_support(lo[0], hi[0]);
        let range = |k: usize, a: f64, b: f64| -> (usize, usize) {
            let t0 = ((a - lo[k]) / v).floor().clamp(0.0, g.dims[k] as f64) as usize;
            let t1 = ((b - lo[k]) / v).ceil().clamp(0.0, g.dims[k] as f64) as usize;
            (t0, t1.max(t0))
        };
        let iz = range(2, z_s - half_support, z_s + half_support);
        let (b0, b1) = (
            sheet.center_y_um - sheet.height_um / 2.0,
            sheet.center_y_um + sheet.height_um / 2.0,
        );
        let iy = range(1, b0, b1);
        let sigma_ex: Vec<f64> = scene
            .dyes
            .iter()
            .map(|d| d.sigma(channel.lambda_ex_nm))
            .collect();
        let phi: Vec<f64> = scene.dyes.iter().map(|d| d.phi).collect();
        let mu_m = scene.medium.mu_ext_at(channel.lambda_ex_nm);
        let n_ph = channel.photons;
        let nd = scene.dyes.len();
        let [nx, _, _] = g.dims;
        let [nbx, _, _] = g.brick_dims();
        let brick_rows: Vec<(usize, usize)> = if iz.0 < iz.1 && iy.0 < iy.1 {
            let (bz0, bz1) = (iz.0 / BRICK, (iz.1 - 1) / BRICK + 1);
            let (by0, by1) = (iy.0 / BRICK, (iy.1 - 1) / BRICK + 1);
            (bz0..bz1)
                .flat_map(|bz| (by0..by1).map(move |by| (by, bz)))
                .collect()
        } else {
            Vec::new()
        };
        // One brick row (8 × 8 voxel rows along x) per task; results are merged in task
        // order, so the sums do not depend on the thread count.
        let rows: Vec<BrickRow> = brick_rows
            .par_iter()
            .map(|&(by, bz)| {
                let mut out = BrickRow {
                    bricks: Vec::new(),
                    emitted: vec![0.0; nd],
                    max_abs: 0.0,
                };
                let present: Vec<Option<usize>> = (0..nbx)
                    .map(|bx| g.brick_base(bx * BRICK, by * BRICK, bz * BRICK))
                    .collect();
                let mut cells: Vec<Vec<[f32; 2]>> = present
                    .iter()
                    .map(|p| {
                        if p.is_some() {
                            vec![[0f32; 2]; CELLS]
                        } else {
                            Vec::new()
                        }
                    })
                    .collect();
                for jz in bz * BRICK..((bz + 1) * BRICK).min(g.dims[2]) {
                    let (z0, z1) = (lo[2] + jz as f64 * v, lo[2] + (jz + 1) as f64 * v);
                    let in_z = (iz.0..iz.1).contains(&jz);
                    for jy in by * BRICK..((by + 1) * BRICK).min(g.dims[1]) {
                        let (y0, y1) = (lo[1] + jy as f64 * v, lo[1] + (jy + 1) as f64 * v);
                        let oy = if in_z {
                            (y1.min(b1) - y0.max(b0)).max(0.0)
                        } else {
                            0.0
                        };
                        let mut tau = 0.0f64;
                        for step in 0..nbx {
                            let bx = match sheet.propagation {
                                Propagation::PlusX => step,
                                Propagation::MinusX => nbx - 1 - step,
                            };
                            let x_lo = bx * BRICK;
                            let x_hi = (x_lo + BRICK).min(nx);
                            let Some(base) = present[bx] else {
                                tau += mu_m * (x_hi - x_lo) as f64 * v;
                                continue;
                            };
                            for k in 0..(x_hi - x_lo) {
                                let jx = match sheet.propagation {
                                    Propagation::PlusX => x_lo + k,
                                    Propagation::MinusX => x_hi - 1 - k,
                                };
                                let (tag, c) = g.raw_in(base, jx, jy, jz);
                                let dye = (tag >> 24) as usize;
                                let n = units::number_density(c as f64);
                                let m = if dye > 0 { sigma_ex[dye - 1] * n } else { 0.0 } + mu_m;
                                let a = (-tau).exp();
                                cells[bx][Grid::offset_in_brick(jx, jy, jz)] = [a as f32, m as f32];
                                if dye > 0 && oy > 0.0 {
                                    let xc = lo[0] + (jx as f64 + 0.5) * v;
                                    // ∫_voxel E dV = N_ph · overlap_y · ∫ profile dz / H · ∫ exp(−τ) dx
                                    // (the beam radius w(x) taken at the voxel centre)
                                    let ez = sheet.z_integral_per_photon(xc, z0, z1, z_s);
                                    let e_dv = n_ph * oy * ez * a * v * phi1(-m * v);
                                    out.emitted[dye - 1] +=
                                        sigma_ex[dye - 1] * n * phi[dye - 1] * e_dv;
                                    let zc = z_s.clamp(z0, z1);
                                    let peak =
                                        n_ph * sheet.irradiance_per_photon(
                                            xc,
                                            sheet.center_y_um,
                                            zc,
                                            z_s,
                                        ) * a;
                                    out.max_abs = out.max_abs.max(peak * sigma_ex[dye - 1]);
                                }
                                tau += m * v;
                            }
                        }
                    }
                }
                for (bx, p) in present.iter().enumerate() {
                    if let Some(base) = p {
                        out.bricks
                            .push((base / CELLS, std::mem::take(&mut cells[bx])));
                    }
                }
                out
            })
            .collect();
        let mut brick_field = vec![NONE; g.bricks_present()];
        let mut field = Vec::new();
        let mut emitted_per_dye = vec![0.0; nd];
        let mut max_absorbed_per_molecule: f64 = 0.0;
        for r in rows {
            for (d, e) in r.emitted.iter().enumerate() {
                emitted_per_dye[d] += e;
            }
            max_absorbed_per_molecule = max_absorbed_per_molecule.max(r.max_abs);
            for (b, cells) in r.bricks {
                brick_field[b] = (field.len() / CELLS) as u32;
                field.extend_from_slice(&cells);
            }
        }
        Self {
            sheet,
            z_s,
            photons: n_ph,
            half_support,
            iz,
            iy,
            brick_field,
            field,
            sigma_ex,
            emitted_per_dye,
            max_absorbed_per_molecule,
        }
    }

    /// Uniform slab irradiance inside the slab, photons/µm² (N_ph / (H T)).
    pub fn uniform_irradiance(&self) -> Option<f64> {
        match self.sheet.profile {
            SheetProfile::Uniform { thickness_um } => {
                Some(self.photons / (self.sheet.height_um * thickness_um))
            }
            SheetProfile::Gaussian { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cube(from: &str, size: f64) -> crate::job::Prepared {
        crate::validate::prepare(&json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [size, 20, 20],
                          "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 10, 10],
                                        "dye": "EGFP", "concentration_uM": 5000 }] },
            "sheet": { "thickness_um": 4, "from": from },
            "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
        }))
    }

    #[test]
    fn sheet_attenuates_along_its_direction_of_travel_and_either_side_emits_the_same() {
        let (a, b) = (cube("-x", 20.0), cube("+x", 20.0));
        let ea = Excitation::compute(&a.scene, &a.scene.channels[0], 0.0);
        let eb = Excitation::compute(&b.scene, &b.scene.channels[0], 0.0);
        assert!((ea.emitted_total() / eb.emitted_total() - 1.0).abs() < 1e-9);
        // exp(−τ) at the entry face of the cube's first and last voxels along x, mid-row
        let g = &a.scene.grid;
        let att = |e: &Excitation, ix: usize| {
            let base = g.brick_base(ix, 20, 20).unwrap();
            e.cell(base + Grid::offset_in_brick(ix, 20, 20)).unwrap()[0]
        };
        assert!(att(&ea, 29) < att(&ea, 10) && att(&eb, 10) < att(&eb, 29));
        // the emitted total is the absorbed fraction of the photons reaching the cube:
        // E · L² · (1 − e^{−σNL}) · φ per unit height, σN from the dye (MODEL.md check 1)
        let d = &a.scene.dyes[0];
        let mu = d.sigma(488.0) * crate::physics::units::number_density(5000.0);
        let expect = 1e12 / (20.0 * 4.0) * 10.0 * 4.0 * (1.0 - (-mu * 10.0).exp()) * d.phi;
        assert!(
            (ea.emitted_total() / expect - 1.0).abs() < 1e-6,
            "{} {}",
            ea.emitted_total(),
            expect
        );
    }

    #[test]
    fn an_empty_block_stores_no_field() {
        let p = cube("-x", 400.0);
        let e = Excitation::compute(&p.scene, &p.scene.channels[0], 0.0);
        // only the bricks of the cube inside the slab (a 4 µm slab over a 10 µm cube)
        assert!(e.field.len() <= 3 * 3 * 2 * CELLS, "{}", e.field.len());
    }
}
