//! The excitation field of one section and channel: the sheet attenuated along its path
//! (docs/physics.md, eq. (16): E(p) · exp(−τ(p)), τ a prefix sum of μ_ext(λ_ex) along x per
//! voxel row, exact for piecewise-constant voxels), and the photons the section emits,
//! computed from the model voxel by voxel (docs/physics.md, eq. (18)).

use super::field::{BrickBuild, Field, Layout, RowFill, SheetCell, SheetSlab, LAYER_SIN2_MAX};
use super::index_steps::{normal_step_depth, IndexSteps};
use super::pivot::PivotMap;
use super::series::phi1;
use crate::physics::photophysics::{DyePhotophysics, VoxelExposure};
use crate::physics::sheet::{Propagation, Sheet};
use crate::physics::units;
use crate::scene::{Channel, Scene};
use crate::specimen::grid::BRICK;
use crate::specimen::Grid;
use std::collections::HashMap;

/// Fixed-point steps that settle a voxel's mean fluence against its own absorption when
/// the emission saturates or bleaches (each step's change is at most μ v times the last).
const FIXED_POINT_STEPS: usize = 3;

/// The sheet's field over the voxels it can reach in one section (in the layout
/// [`Excitation::compute`] chooses: the dense slab, or the occupied bricks with a cell per
/// dye voxel), and the photons the section emits.
#[derive(Clone, Debug)]
pub struct Excitation {
    /// The channel's sheet.
    pub sheet: Sheet,
    /// Sheet position z_s, µm.
    pub z_s: f64,
    /// N_ph, photons over the exposure that enter the block (all of them, but with
    /// refracting faces, eq. (120)).
    pub photons: f64,
    /// Half-extent in z of the sheet's support used for integration, µm.
    pub half_support: f64,
    /// Voxel ranges [lo, hi) along z and y of the sheet's support and height, over which
    /// the field is built.
    pub iz: (usize, usize),
    pub iy: (usize, usize),
    /// The voxels the sheet reaches, with everything the integrator reads.
    pub field: Field,
    /// σ_d(λ_ex) of each scene dye, µm².
    pub sigma_ex: Vec<f64>,
    /// Photons emitted (into 4π) by each dye over the section's exposure.
    pub emitted_per_dye: Vec<f64>,
    /// Largest photons absorbed per molecule over the exposure (σ s E at the sheet's peak,
    /// eqs. (68)–(69)).
    pub max_absorbed_per_molecule: f64,
    /// The same over the dyes whose emission is linear (no lifetime known, or saturation
    /// off), for the warning that saturation is not modelled for them.
    pub max_absorbed_linear: f64,
    /// With bleaching: each dye voxel the sheet reached, as its grid slot and the active
    /// fraction the exposure leaves, e^{−φ_b n} (eq. (70)); empty otherwise.
    pub survival: Vec<(usize, f64)>,
    /// Largest μ_ext(λ_ex) of the field's cells, µm⁻¹.
    pub max_mu_ex: f64,
    /// Σ ∫_voxel E dV over the dye voxels, the sheet's ballistic fluence times volume
    /// (photons · µm), for the scattered fluence's share (eq. (137)).
    pub fluence_volume: f64,
}

/// What one part of the field's build (a brick row, or a voxel row) produced, besides its
/// cells.
pub struct RowSums {
    emitted: Vec<f64>,
    max_abs: f64,
    max_abs_linear: f64,
    max_mu: f64,
    survival: Vec<(usize, f64)>,
    fluence_volume: f64,
}

/// Everything the build of one voxel row along x needs.
struct RowBuild<'a> {
    g: &'a Grid,
    sheet: &'a Sheet,
    sigma_ex: &'a [f64],
    phi: &'a [f64],
    /// Each dye's saturation and bleaching under this channel (linear where both are 0).
    photo: &'a [DyePhotophysics],
    /// μ_a + μ_s at λ_ex of each medium index: [0] the background's, [m] the objects'
    /// (docs/physics.md §23).
    mu_media: &'a [f64],
    /// Cell indices per medium: a cell's `dye` is medium × stride + dye ([`cell_index`]).
    stride: usize,
    /// With index steps (docs/physics.md §25): each medium index's refractive index, so
    /// that each x face between two indices adds its −ln T₀ to τ (eq. (144)).
    steps: Option<&'a IndexSteps>,
    /// Whether to record each voxel's survival (bleaching on).
    deplete: bool,
    n_ph: f64,
    z_s: f64,
    iz: (usize, usize),
    band: (f64, f64),
    /// Of a two-sided sheet lit at once, the other side's field: its fluence adds to this
    /// side's in each voxel's exposure (docs/physics.md, eq. (81)).
    other: Option<&'a Field>,
    /// With multiple scattering where the dyes saturate or bleach: the scattered sheet
    /// light's fluence F_s per dye voxel (grid slot, photons/µm²), added to each voxel's
    /// fluence as the other side's is (docs/physics.md, eq. (136)).
    scattered: Option<&'a HashMap<usize, f64>>,
    /// Of a pivoted sheet, the sweep-averaged transmittance at each voxel's entry face
    /// (docs/physics.md, eq. (84)), in place of the straight path's exp(−τ).
    pivot: Option<&'a PivotMap>,
}

impl RowFill for RowBuild<'_> {
    type Sums = RowSums;

    fn grid(&self) -> &Grid {
        self.g
    }

    fn sums(&self) -> RowSums {
        RowSums {
            emitted: vec![0.0; self.sigma_ex.len()],
            max_abs: 0.0,
            max_abs_linear: 0.0,
            max_mu: 0.0,
            survival: Vec::new(),
            fluence_volume: 0.0,
        }
    }

    /// Fills voxel row (jy, jz): walks it brick by brick in the sheet's direction of travel,
    /// accumulating τ voxel by voxel (an absent brick adds the medium's μ over its length),
    /// hands every dye voxel to `put` (x index, cell; the others keep the empty cell, with
    /// which the walk takes only the medium's μ), and adds each dye
    /// voxel's emission ∫_voxel E σ N φ dV to `out` (docs/physics.md, eqs. (16) and
    /// (18)). `bases` holds the grid's pool base of each brick along x.
    fn fill_row(
        &self,
        jy: usize,
        jz: usize,
        bases: &[Option<usize>],
        out: &mut RowSums,
        mut put: impl FnMut(usize, SheetCell),
    ) {
        let (g, sheet) = (self.g, self.sheet);
        let (v, lo, nx) = (g.voxel_um, g.origin_um, g.dims[0]);
        let nbx = bases.len();
        let (z0, z1) = (lo[2] + jz as f64 * v, lo[2] + (jz + 1) as f64 * v);
        let (y0, y1) = (lo[1] + jy as f64 * v, lo[1] + (jy + 1) as f64 * v);
        let oy = if (self.iz.0..self.iz.1).contains(&jz) {
            (y1.min(self.band.1) - y0.max(self.band.0)).max(0.0)
        } else {
            0.0
        };
        let mut tau = 0.0f64;
        // the index of the voxel the sheet last crossed: none before its first, since the
        // block's face lets the sheet in unrefracted whatever the index there (§24)
        let mut n_prev: Option<f64> = None;
        // a face between two indices keeps T₀ of the sheet (eq. (144))
        let mut cross = |medium: u8, tau: &mut f64| {
            if let Some(s) = self.steps {
                let n = s.index(medium);
                match n_prev {
                    Some(p) if p != n => *tau += normal_step_depth(p, n),
                    _ => {}
                }
                n_prev = Some(n);
            }
        };
        for step in 0..nbx {
            let bx = match sheet.propagation {
                Propagation::PlusX => step,
                Propagation::MinusX => nbx - 1 - step,
            };
            let x_lo = bx * BRICK;
            let x_hi = (x_lo + BRICK).min(nx);
            let Some(base) = bases[bx] else {
                // an absent brick holds no object's medium: the background's
                cross(0, &mut tau);
                tau += self.mu_media[0] * (x_hi - x_lo) as f64 * v;
                continue;
            };
            for k in 0..(x_hi - x_lo) {
                let jx = match sheet.propagation {
                    Propagation::PlusX => x_lo + k,
                    Propagation::MinusX => x_hi - 1 - k,
                };
                let (tag, c) = g.raw_in(base, jx, jy, jz);
                let dye = (tag >> 24) as usize;
                // the voxel's medium (0, the background's, on a grid without media)
                let medium = g.medium_at(base + Grid::offset_in_brick(jx, jy, jz)) as usize;
                cross(medium as u8, &mut tau);
                let mu_m = self.mu_media[medium];
                if dye == 0 {
                    out.max_mu = out.max_mu.max(mu_m as f32 as f64);
                    if medium != 0 {
                        // an object's medium without dye: a cell of no emission whose μ
                        // the camera's walk takes (docs/physics.md §23)
                        let a = self
                            .pivot
                            .and_then(|p| p.att(jx, jy, jz))
                            .unwrap_or_else(|| (-tau).exp());
                        put(
                            jx,
                            SheetCell {
                                att: a as f32,
                                mu_ex: mu_m as f32,
                                conc: 0.0,
                                dye: cell_index(medium, 0, self.stride),
                            },
                        );
                    }
                    // else the empty cell: the walk takes only the background's μ there
                    tau += mu_m * v;
                    continue;
                }
                let n = units::number_density(c as f64);
                let (sig, photo) = (self.sigma_ex[dye - 1], &self.photo[dye - 1]);
                let xc = lo[0] + (jx as f64 + 0.5) * v;
                let a = self
                    .pivot
                    .and_then(|p| p.att(jx, jy, jz))
                    .unwrap_or_else(|| (-tau).exp());
                // ∫_voxel E dV = N_ph · overlap_y · ∫ profile dz / H · ∫ exp(−τ) dx
                // (the beam radius w(x) taken at the voxel centre), without the last factor's
                // exp(−μ x) average φ1(−μ v), which depends on the voxel's own μ
                let unattenuated = if oy > 0.0 {
                    self.n_ph * oy * sheet.z_integral_per_photon(xc, z0, z1, self.z_s) * v
                } else {
                    0.0
                };
                let lit = unattenuated * a;
                // the molecules' response to the exposure: linear, or saturating and
                // bleaching at the voxel's mean fluence, which depends on how much the voxel
                // itself absorbs (three fixed-point steps; docs/physics.md §15, eq. (72))
                let mut f = 1.0;
                let mut exposure = None;
                let slot = base + Grid::offset_in_brick(jx, jy, jz);
                let f_s = self
                    .scattered
                    .and_then(|m| m.get(&slot))
                    .copied()
                    .unwrap_or(0.0);
                if !photo.is_linear() && (lit > 0.0 || f_s > 0.0) {
                    // the other side's ∫_voxel E dV, lit at once (the same profile and height)
                    let other = self
                        .other
                        .and_then(|f| f.cell(jx, jy, jz))
                        .map_or(0.0, |o| {
                            unattenuated * o.att as f64 * phi1(-(o.mu_ex as f64) * v)
                        });
                    for _ in 0..FIXED_POINT_STEPS {
                        let m = sig * n * f + mu_m;
                        let e_dv = lit * phi1(-m * v) + other;
                        // the scattered light's fluence held fixed (eq. (136))
                        let e = VoxelExposure::at(sig, e_dv / (v * v * v) + f_s, photo);
                        f = e.effective();
                        exposure = Some(e);
                    }
                }
                let (c_eff, n_eff) = if exposure.is_some() {
                    ((c as f64 * f) as f32, n * f)
                } else {
                    (c, n)
                };
                let m = sig * n_eff + mu_m;
                out.max_mu = out.max_mu.max(m as f32 as f64);
                put(
                    jx,
                    SheetCell {
                        att: a as f32,
                        mu_ex: m as f32,
                        conc: c_eff,
                        dye: cell_index(medium, dye, self.stride),
                    },
                );
                if let Some(e) = exposure {
                    if self.deplete {
                        out.survival.push((slot, e.survival));
                    }
                }
                if oy > 0.0 {
                    let e_dv = lit * phi1(-m * v);
                    out.fluence_volume += e_dv;
                    out.emitted[dye - 1] += sig * n_eff * self.phi[dye - 1] * e_dv;
                    let zc = self.z_s.clamp(z0, z1);
                    let peak = self.n_ph
                        * sheet.irradiance_per_photon(xc, sheet.center_y_um, zc, self.z_s)
                        * a;
                    let absorbed = sig * peak / (1.0 + photo.saturation_per_fluence * peak);
                    out.max_abs = out.max_abs.max(absorbed);
                    if photo.saturation_per_fluence == 0.0 {
                        out.max_abs_linear = out.max_abs_linear.max(absorbed);
                    }
                }
                tau += m * v;
            }
        }
    }
}

/// A cell's `dye` field: medium index × stride + dye index (stride = the scene's dyes + 1),
/// so a cell names its dye and its medium in one index (the dye alone on a grid without
/// media; docs/physics.md §23).
#[inline]
pub fn cell_index(medium: usize, dye: usize, stride: usize) -> u32 {
    (medium * stride + dye) as u32
}

impl Excitation {
    /// Total photons emitted in the section over the exposure.
    pub fn emitted_total(&self) -> f64 {
        // fold from +0.0: an empty float sum is −0.0
        self.emitted_per_dye.iter().fold(0.0, |a, b| a + b)
    }

    /// Computes the field of the section at z_s for `channel`: for every voxel row along x
    /// inside the sheet's support, τ accumulates voxel by voxel in the direction of travel,
    /// and each dye voxel's emission ∫_voxel E σ N φ dV is summed exactly (docs/physics.md,
    /// eqs. (16) and (18)). The layout is the dense slab where the
    /// integrator can walk it layer by layer (θ_max ≤ 45°) and it takes at most twice the
    /// cells of the occupied bricks; the bricks otherwise.
    pub fn compute(scene: &Scene, channel: &Channel, z_s: f64) -> Self {
        Self::compute_with(scene, channel, z_s, None)
    }

    /// [`Excitation::compute`] with the layout forced when `layout` is given.
    pub fn compute_with(
        scene: &Scene,
        channel: &Channel,
        z_s: f64,
        layout: Option<Layout>,
    ) -> Self {
        Self::compute_side(
            scene,
            channel,
            channel.sheet.clone(),
            z_s,
            None,
            None,
            layout,
        )
    }

    /// [`Excitation::compute_with`] for `sheet`, the channel's or its other side
    /// ([`Sheet::reversed`]); with `other`, the field of the other side lit at once, whose
    /// fluence each voxel's saturation and bleaching see beside this side's (eq. (81));
    /// with `scattered`, the scattered sheet light's fluence per dye voxel, which they see
    /// too (eq. (136)).
    #[allow(clippy::too_many_arguments)] // one exposure's inputs
    pub fn compute_side(
        scene: &Scene,
        channel: &Channel,
        sheet: Sheet,
        z_s: f64,
        other: Option<&Excitation>,
        scattered: Option<&HashMap<usize, f64>>,
        layout: Option<Layout>,
    ) -> Self {
        let g = &scene.grid;
        let lo = g.origin_um;
        let hi = g.max_um();
        // the sheet's photons inside the block: with refracting faces, less what its entry
        // face reflects at normal incidence (docs/physics.md, eq. (120))
        let photons = Self::photons_in(scene, channel);
        let half_support = sheet.max_half_support(lo[0], hi[0]);
        let iz = g.index_range(2, z_s - half_support, z_s + half_support);
        let band = sheet.y_band();
        let iy = g.index_range(1, band.0, band.1);
        let sigma_ex: Vec<f64> = scene
            .dyes
            .iter()
            .map(|d| d.sigma(channel.lambda_ex_nm))
            .collect();
        let phi: Vec<f64> = scene.dyes.iter().map(|d| d.phi).collect();
        let photo: Vec<DyePhotophysics> = (0..scene.dyes.len())
            .map(|d| scene.photophysics(channel, d))
            .collect();
        let mu_media: Vec<f64> = std::iter::once(&scene.medium)
            .chain(&scene.media)
            .map(|m| m.mu_ext_at(channel.lambda_ex_nm))
            .collect();
        let stride = scene.dyes.len() + 1;
        let steps = IndexSteps::of(scene);
        let mut build = RowBuild {
            steps: steps.as_ref(),
            g,
            sheet: &sheet,
            sigma_ex: &sigma_ex,
            phi: &phi,
            photo: &photo,
            deplete: scene.bleaching,
            mu_media: &mu_media,
            stride,
            n_ph: photons,
            z_s,
            iz,
            band,
            other: other.map(|o| &o.field),
            scattered,
            pivot: None,
        };
        let bricks = BrickBuild::plan(g, iz, iy);
        let slab_cells = SheetSlab::cells_for(g, iz, iy);
        // with index steps a camera ray may run in any direction (refracted, reflected):
        // only the DDA over the bricks walks it
        let layout = layout.unwrap_or(
            if steps.is_none()
                && scene.objective.sin2_theta_max() <= LAYER_SIN2_MAX
                && slab_cells <= 2 * bricks.slots()
            {
                Layout::Slab
            } else {
                Layout::Bricks
            },
        );
        // the plan is spent by a build: a second build (a pivoted sheet's) plans again
        let mut plan = Some(bricks);
        let mut run = |build: &RowBuild| match layout {
            Layout::Bricks => {
                let p = plan.take().unwrap_or_else(|| BrickBuild::plan(g, iz, iy));
                let (f, rows) = p.build(build);
                (Field::Bricks(f), rows)
            }
            Layout::Slab => {
                let (s, rows) = SheetSlab::build(build, iz, iy);
                (Field::Slab(s), rows)
            }
        };
        // μ_ext(λ_ex) of a voxel with its dye's molecules all active (linear), and whether
        // it holds dye (the voxels whose transmittance the field keeps)
        let linear_mu = |ix: usize, jy: usize, jz: usize| -> (f64, bool) {
            let (tag, c) = g.raw(ix, jy, jz);
            let mu_m = mu_media[g.medium(ix, jy, jz) as usize];
            match (tag >> 24) as usize {
                0 => (mu_m, false),
                d => (
                    sigma_ex[d - 1] * units::number_density(c as f64) + mu_m,
                    true,
                ),
            }
        };
        let (field, rows) = if sheet.pivot_rad > 0.0 {
            // a pivoted sheet: the sweep-averaged transmittance of eq. (84) over the
            // voxels' μ; where a dye saturates or bleaches its μ depends on the fluence,
            // so the μ are those the straight sheet's field settled (docs/physics.md §18)
            let settled = photo.iter().any(|p| !p.is_linear()).then(|| run(&build).0);
            let map = PivotMap::build(
                g.dims,
                g.voxel_um,
                iy,
                iz,
                sheet.propagation,
                sheet.pivot_rad,
                |ix, jy, jz| match settled.as_ref().and_then(|f| f.cell(ix, jy, jz)) {
                    Some(c) if c.dye as usize % stride > 0 => (c.mu_ex as f64, true),
                    _ => linear_mu(ix, jy, jz),
                },
            );
            build.pivot = Some(&map);
            run(&build)
        } else {
            run(&build)
        };
        let nd = sigma_ex.len();
        let mut emitted_per_dye = vec![0.0; nd];
        let mut max_absorbed_per_molecule: f64 = 0.0;
        let mut max_absorbed_linear: f64 = 0.0;
        let mut max_mu_ex: f64 = 0.0;
        let mut survival = Vec::new();
        let mut fluence_volume = 0.0;
        for mut r in rows {
            fluence_volume += r.fluence_volume;
            max_mu_ex = max_mu_ex.max(r.max_mu);
            for (d, e) in r.emitted.iter().enumerate() {
                emitted_per_dye[d] += e;
            }
            max_absorbed_per_molecule = max_absorbed_per_molecule.max(r.max_abs);
            max_absorbed_linear = max_absorbed_linear.max(r.max_abs_linear);
            survival.append(&mut r.survival);
        }
        Self {
            sheet,
            z_s,
            photons,
            half_support,
            iz,
            iy,
            field,
            sigma_ex,
            emitted_per_dye,
            max_absorbed_per_molecule,
            max_absorbed_linear,
            survival,
            max_mu_ex,
            fluence_volume,
        }
    }

    /// N_ph of `channel`: its photons that enter the block (all of them, but with
    /// refracting faces, less what the entry face reflects at normal incidence, eq. (120)).
    pub fn photons_in(scene: &Scene, channel: &Channel) -> f64 {
        channel.photons * scene.faces.map_or(1.0, |f| f.entry_transmission())
    }

    /// Uniform slab irradiance inside the slab, photons/µm² (N_ph / (H T)); `None` for the
    /// Gaussian.
    pub fn uniform_irradiance(&self) -> Option<f64> {
        self.sheet.uniform_irradiance(self.photons)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cube(from: &str, size: f64) -> crate::scene::Scene {
        crate::scene::from_test_json(&json!({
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
        let ea = Excitation::compute(&a, &a.channels[0], 0.0);
        let eb = Excitation::compute(&b, &b.channels[0], 0.0);
        assert!((ea.emitted_total() / eb.emitted_total() - 1.0).abs() < 1e-9);
        // exp(−τ) at the entry face of the cube's first and last voxels along x, mid-row
        let g = &a.grid;
        let att = |e: &Excitation, ix: usize| {
            assert!(g.brick_base(ix, 20, 20).is_some());
            e.field.cell(ix, 20, 20).unwrap().att
        };
        assert!(att(&ea, 29) < att(&ea, 10) && att(&eb, 10) < att(&eb, 29));
        // the emitted total is the absorbed fraction of the photons reaching the cube:
        // E · L² · (1 − e^{−σNL}) · φ per unit height, σN from the dye (docs/physics.md,
        // check C1)
        let d = &a.dyes[0];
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
    fn a_mostly_empty_slab_is_stored_as_bricks_and_a_full_one_as_the_dense_slab() {
        let p = cube("-x", 400.0);
        let e = Excitation::compute(&p, &p.channels[0], 0.0);
        // only the bricks of the cube inside the slab (a 4 µm slab over a 10 µm cube): the
        // dense slab would take far more than twice their cells, so the bricks are chosen
        let Field::Bricks(f) = &e.field else {
            panic!("a mostly empty slab is stored as bricks");
        };
        assert!(f.bricks() <= 3 * 3 * 2, "{}", f.bricks());
        // a block the cube mostly fills is stored as the dense slab (θ_max = 22° here): at
        // z_s = 2 µm the slab's 8 voxel layers span two brick layers of 3 × 3 occupied
        // bricks (9 216 cells), the padded slab takes 26 × 42 × 10 = 10 920
        let p = cube("-x", 12.0);
        let e = Excitation::compute(&p, &p.channels[0], 2.0);
        assert_eq!(e.field.layout(), Layout::Slab);
    }

    #[test]
    fn both_layouts_hold_the_same_cells() {
        let p = cube("+x", 20.0);
        let ch = &p.channels[0];
        let b = Excitation::compute_with(&p, ch, 0.3, Some(Layout::Bricks));
        let s = Excitation::compute_with(&p, ch, 0.3, Some(Layout::Slab));
        let g = &p.grid;
        let mut seen = 0;
        for iz in s.iz.0..s.iz.1 {
            for iy in s.iy.0..s.iy.1 {
                for ix in 0..g.dims[0] {
                    let cs = s.field.cell(ix, iy, iz).unwrap_or_default();
                    match b.field.cell(ix, iy, iz) {
                        Some(cb) => {
                            assert_eq!(cs, cb, "({ix}, {iy}, {iz})");
                            seen += (cb.dye > 0) as usize;
                        }
                        // an absent brick: the slab holds an empty cell
                        None => assert_eq!(cs.dye, 0),
                    }
                }
            }
        }
        assert!(seen > 1000, "{seen}");
        assert!((b.emitted_total() / s.emitted_total() - 1.0).abs() < 1e-12);
    }
}
