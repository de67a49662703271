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
    /// The voxels of the bricks the sheet reaches, with everything the integrator reads.
    pub field: SheetField,
    /// σ_d(λ_ex) of each scene dye, µm².
    pub sigma_ex: Vec<f64>,
    /// Photons emitted (into 4π) by each dye over the section's exposure.
    pub emitted_per_dye: Vec<f64>,
    /// Largest photons absorbed per molecule over the exposure (E · σ), for the saturation check.
    pub max_absorbed_per_molecule: f64,
    /// Largest μ_ext(λ_ex) of the field's cells, µm⁻¹.
    pub max_mu_ex: f64,
}

const NONE: u32 = u32::MAX;
/// Voxels per brick.
pub const CELLS: usize = BRICK * BRICK * BRICK;

/// One voxel of the sheet's field: 16 bytes, one aligned load for the integrator, which
/// then needs neither the grid's arrays nor its brick table inside the sheet.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(16))]
pub struct SheetCell {
    /// exp(−τ) at the face where the sheet enters the voxel.
    pub att: f32,
    /// μ_ext(λ_ex) of the voxel (dyes + medium), µm⁻¹.
    pub mu_ex: f32,
    /// Dye concentration, µM (0 where the voxel holds no dye).
    pub conc: f32,
    /// Scene dye index + 1; 0 for no dye.
    pub dye: u32,
}

/// The sheet's field over the bricks it reaches: a table over the bricks of the slab
/// (every brick column along x, the brick rows of the sheet's y band and z support) that
/// points at 512 cells for each occupied brick, in the grid's in-brick order.
#[derive(Clone, Debug)]
pub struct SheetField {
    /// Brick coordinates of the table's first brick, and the table's size in bricks.
    b0: [usize; 3],
    bn: [usize; 3],
    /// Index in `cells` of each brick's first cell, or NONE.
    table: Vec<u32>,
    cells: Vec<SheetCell>,
}

impl SheetField {
    /// Where brick (bx, by, bz) stands in the table, if inside it.
    #[inline]
    fn entry(&self, bx: usize, by: usize, bz: usize) -> Option<usize> {
        let (ry, rz) = (by.wrapping_sub(self.b0[1]), bz.wrapping_sub(self.b0[2]));
        (bx < self.bn[0] && ry < self.bn[1] && rz < self.bn[2])
            .then(|| (rz * self.bn[1] + ry) * self.bn[0] + bx)
    }

    /// The cells of the brick holding voxel (ix, iy, iz), if the sheet reaches it and it is
    /// occupied.
    #[inline]
    pub fn brick(&self, ix: usize, iy: usize, iz: usize) -> Option<&[SheetCell; CELLS]> {
        let f = self.table[self.entry(ix / BRICK, iy / BRICK, iz / BRICK)?];
        if f == NONE {
            return None;
        }
        let start = f as usize;
        self.cells.get(start..start + CELLS)?.try_into().ok()
    }

    /// The cell of voxel (ix, iy, iz), if its brick is in the field.
    pub fn cell(&self, ix: usize, iy: usize, iz: usize) -> Option<SheetCell> {
        self.brick(ix, iy, iz)
            .map(|b| b[Grid::offset_in_brick(ix, iy, iz)])
    }

    /// Bricks stored.
    pub fn bricks(&self) -> usize {
        self.cells.len() / CELLS
    }
}

/// φ₁(x) = (eˣ − 1)/x, exact to double precision (series near 0).
#[inline]
pub fn phi1(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0)))
    } else {
        x.exp_m1() / x
    }
}

/// eˣ, with the series near 0 (no libm call for optically thin voxels).
#[inline]
pub fn exp_small(x: f64) -> f64 {
    if x.abs() < SERIES_MAX {
        1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0)))
    } else {
        x.exp()
    }
}

/// Below this |x|, [`exp_small`] and [`phi1`] use their series, whose first omitted term
/// (x⁴/24, x⁴/120) is under 5 × 10⁻¹⁸: exact in double precision.
pub const SERIES_MAX: f64 = 1e-4;

/// eˣ to second order, for the walks whose every exponent is below [`SERIES_MAX`]: the
/// relative error, under x³/6 < 1.7 × 10⁻¹³, is far below the f32 precision (6 × 10⁻⁸) at
/// which the attenuation and the image are stored.
#[inline(always)]
pub fn exp_thin(x: f64) -> f64 {
    1.0 + x * (1.0 + x * 0.5)
}

/// φ₁(x) to second order, for |x| < [`SERIES_MAX`] (relative error under x³/24).
#[inline(always)]
pub fn phi1_thin(x: f64) -> f64 {
    1.0 + x * (0.5 + x * (1.0 / 6.0))
}

/// What one brick row (fixed brick y and z) of the slab produced, besides its cells.
struct BrickRow {
    emitted: Vec<f64>,
    max_abs: f64,
    max_mu: f64,
}

impl Excitation {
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
        let iz = g.index_range(2, z_s - half_support, z_s + half_support);
        let (b0, b1) = (
            sheet.center_y_um - sheet.height_um / 2.0,
            sheet.center_y_um + sheet.height_um / 2.0,
        );
        let iy = g.index_range(1, b0, b1);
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
        // The table first: the field's occupied bricks, row by row in the order below, each
        // at its place in one allocation of cells; then each brick row (8 × 8 voxel rows
        // along x) fills its own part in parallel, and the sums are merged in row order, so
        // they do not depend on the thread count.
        let (first_brick, bn) = match (brick_rows.first(), brick_rows.last()) {
            (Some(&(by0, bz0)), Some(&(by1, bz1))) => {
                ([0, by0, bz0], [nbx, by1 + 1 - by0, bz1 + 1 - bz0])
            }
            _ => ([0; 3], [0; 3]),
        };
        let mut field = SheetField {
            b0: first_brick,
            bn,
            table: vec![NONE; bn[0] * bn[1] * bn[2]],
            cells: Vec::new(),
        };
        let mut row_start = Vec::with_capacity(brick_rows.len() + 1);
        let mut next = 0;
        for &(by, bz) in &brick_rows {
            row_start.push(next);
            for bx in 0..nbx {
                if g.brick_base(bx * BRICK, by * BRICK, bz * BRICK).is_some() {
                    if let Some(e) = field.entry(bx, by, bz) {
                        field.table[e] = next as u32;
                        next += CELLS;
                    }
                }
            }
        }
        row_start.push(next);
        let mut cells = vec![SheetCell::default(); next];
        let mut parts: Vec<&mut [SheetCell]> = Vec::with_capacity(brick_rows.len());
        let mut rest = cells.as_mut_slice();
        for w in row_start.windows(2) {
            let (part, tail) = rest.split_at_mut(w[1] - w[0]);
            parts.push(part);
            rest = tail;
        }
        let index = &field;
        let rows: Vec<BrickRow> = parts
            .into_par_iter()
            .zip(brick_rows.par_iter().zip(&row_start))
            .map(|(part, (&(by, bz), &first))| {
                let mut out = BrickRow {
                    emitted: vec![0.0; nd],
                    max_abs: 0.0,
                    max_mu: 0.0,
                };
                // by brick x: the grid's pool base of each present brick, and where its
                // cells start in this row's part (from the table)
                let present: Vec<Option<(usize, usize)>> = (0..nbx)
                    .map(|bx| {
                        let base = g.brick_base(bx * BRICK, by * BRICK, bz * BRICK)?;
                        Some((base, index.table[index.entry(bx, by, bz)?] as usize - first))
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
                            let Some((base, start)) = present[bx] else {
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
                                out.max_mu = out.max_mu.max(m as f32 as f64);
                                part[start + Grid::offset_in_brick(jx, jy, jz)] = SheetCell {
                                    att: a as f32,
                                    mu_ex: m as f32,
                                    conc: if dye > 0 { c } else { 0.0 },
                                    dye: dye as u32,
                                };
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
                out
            })
            .collect();
        field.cells = cells;
        let mut emitted_per_dye = vec![0.0; nd];
        let mut max_absorbed_per_molecule: f64 = 0.0;
        let mut max_mu_ex: f64 = 0.0;
        for r in rows {
            max_mu_ex = max_mu_ex.max(r.max_mu);
            for (d, e) in r.emitted.iter().enumerate() {
                emitted_per_dye[d] += e;
            }
            max_absorbed_per_molecule = max_absorbed_per_molecule.max(r.max_abs);
        }
        Self {
            sheet,
            z_s,
            photons: n_ph,
            half_support,
            iz,
            iy,
            field,
            sigma_ex,
            emitted_per_dye,
            max_absorbed_per_molecule,
            max_mu_ex,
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
            assert!(g.brick_base(ix, 20, 20).is_some());
            e.field.cell(ix, 20, 20).unwrap().att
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
        assert!(e.field.bricks() <= 3 * 3 * 2, "{}", e.field.bricks());
    }
}
