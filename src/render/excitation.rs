//! The excitation field of one section and channel: the sheet attenuated along its path
//! (MODEL.md, "Light sheet": E(p) · exp(−τ(p)), τ a prefix sum of μ_ext(λ_ex) along x per
//! voxel row, exact for piecewise-constant voxels), and the photons the section emits,
//! computed from the model voxel by voxel (MODEL.md, "Fluorescence emission").

use super::scene::{Channel, Scene};
use crate::physics::sheet::{Propagation, Sheet, SheetProfile};
use crate::physics::units;
use rayon::prelude::*;

/// Attenuation of the sheet over the voxels it can reach in one section.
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
    nx: usize,
    /// Per voxel: [exp(−τ) at the face where the sheet enters it, μ_ext(λ_ex) in µm⁻¹],
    /// together so one cache line serves both.
    pub field: Vec<[f32; 2]>,
    /// σ_d(λ_ex) of each scene dye, µm².
    pub sigma_ex: Vec<f64>,
    /// Photons emitted (into 4π) by each dye over the section's exposure.
    pub emitted_per_dye: Vec<f64>,
    /// Largest photons absorbed per molecule over the exposure (E · σ), for the saturation check.
    pub max_absorbed_per_molecule: f64,
}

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

impl Excitation {
    /// Index of voxel (ix, iy, iz) in the field, if the sheet reaches it.
    #[inline]
    pub fn index(&self, ix: usize, iy: usize, iz: usize) -> Option<usize> {
        // one unsigned comparison per axis (below the range wraps to a huge number)
        let (jz, jy) = (iz.wrapping_sub(self.iz.0), iy.wrapping_sub(self.iy.0));
        let ny = self.iy.1 - self.iy.0;
        (jz < self.iz.1 - self.iz.0 && jy < ny).then(|| (jz * ny + jy) * self.nx + ix)
    }

    /// Total photons emitted in the section over the exposure.
    pub fn emitted_total(&self) -> f64 {
        self.emitted_per_dye.iter().sum()
    }

    /// Computes the field of section `k` for `channel`.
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
        let iy = range(
            1,
            sheet.center_y_um - sheet.height_um / 2.0,
            sheet.center_y_um + sheet.height_um / 2.0,
        );
        let nx = g.dims[0];
        let ny = iy.1 - iy.0;
        let rows = (iz.1 - iz.0) * ny;
        let sigma_ex: Vec<f64> = scene
            .dyes
            .iter()
            .map(|d| d.sigma(channel.lambda_ex_nm))
            .collect();
        let phi: Vec<f64> = scene.dyes.iter().map(|d| d.phi).collect();
        let mu_m = scene.medium.mu_ext_at(channel.lambda_ex_nm);
        let n_ph = channel.photons;
        let mut field = vec![[0f32; 2]; rows * nx];
        let nd = scene.dyes.len();

        // One row (fixed y, z) per task: rows are independent, and their results are
        // reduced in row order, so the sums do not depend on the thread count.
        let per_row: Vec<(Vec<f64>, f64)> = field
            .par_chunks_mut(nx.max(1))
            .enumerate()
            .map(|(r, cells)| {
                let jz = iz.0 + r / ny.max(1);
                let jy = iy.0 + r % ny.max(1);
                let (z0, z1) = (lo[2] + jz as f64 * v, lo[2] + (jz + 1) as f64 * v);
                let (y0, y1) = (lo[1] + jy as f64 * v, lo[1] + (jy + 1) as f64 * v);
                let (b0, b1) = (
                    sheet.center_y_um - sheet.height_um / 2.0,
                    sheet.center_y_um + sheet.height_um / 2.0,
                );
                let oy = (y1.min(b1) - y0.max(b0)).max(0.0);
                let mut emitted = vec![0.0; nd];
                let mut max_abs: f64 = 0.0;
                let mut tau = 0.0f64;
                for step in 0..nx {
                    let jx = match sheet.propagation {
                        Propagation::PlusX => step,
                        Propagation::MinusX => nx - 1 - step,
                    };
                    let (tag, c) = g.raw(jx, jy, jz);
                    let dye = (tag >> 24) as usize;
                    let n = units::number_density(c as f64);
                    let m = if dye > 0 { sigma_ex[dye - 1] * n } else { 0.0 } + mu_m;
                    let a = (-tau).exp();
                    cells[jx] = [a as f32, m as f32];
                    if dye > 0 && oy > 0.0 {
                        let xc = lo[0] + (jx as f64 + 0.5) * v;
                        // ∫_voxel E dV = N_ph · overlap_y · ∫ profile dz / H · ∫ exp(−τ) dx
                        // (the beam radius w(x) taken at the voxel centre)
                        let ez = sheet.z_integral_per_photon(xc, z0, z1, z_s);
                        let ex = a * v * phi1(-m * v);
                        let e_dv = n_ph * oy * ez * ex;
                        emitted[dye - 1] += sigma_ex[dye - 1] * n * phi[dye - 1] * e_dv;
                        let zc = z_s.clamp(z0, z1);
                        let peak =
                            n_ph * sheet.irradiance_per_photon(xc, sheet.center_y_um, zc, z_s) * a;
                        max_abs = max_abs.max(peak * sigma_ex[dye - 1]);
                    }
                    tau += m * v;
                }
                (emitted, max_abs)
            })
            .collect();
        let mut emitted_per_dye = vec![0.0; nd];
        let mut max_absorbed_per_molecule: f64 = 0.0;
        for (e, m) in per_row {
            for d in 0..nd {
                emitted_per_dye[d] += e[d];
            }
            max_absorbed_per_molecule = max_absorbed_per_molecule.max(m);
        }
        Self {
            sheet,
            z_s,
            photons: n_ph,
            half_support,
            iz,
            iy,
            nx,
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
