//! Next-event estimation toward the objective (docs/physics.md §19.2, eq. (90)): from a
//! point that emits or scatters light, one direction uniform in the objective's cone, the
//! transmittance along it out of the block, and the pixel the telecentric objective maps
//! that ray to, or, with a diffraction PSF, the pixel of the point's image offset by a
//! draw from the PSF (eq. (90b)).

use super::walk::{transmittance, LegOptics};
use crate::physics::objective::{FilmGeometry, Objective};
use crate::physics::psf::PsfTable;
use crate::physics::transport::phase::{hg_pdf_cos, scatter_hg};
use crate::rng::{hash_uniforms, SampleStream};
use crate::specimen::Grid;
use glam::DVec3;

/// The objective as next-event estimation sees it.
#[derive(Clone, Debug)]
pub struct Camera<'a> {
    film: FilmGeometry,
    width: u32,
    height: u32,
    /// cos θ_max, the cone's solid angle 2π(1 − cos θ_max), and the z-sign toward the
    /// objective.
    cos_max: f64,
    solid_angle: f64,
    side: f64,
    z_f: f64,
    /// The job's diffraction PSF (`objective.psf` scalar or vectorial) and k = 2πn/λ per
    /// wavelength bin; `None` for the geometric model.
    psf: Option<(&'a PsfTable, Vec<f64>)>,
    /// The key of the PSF's offsets, which are hashed from it and the light's point,
    /// direction and bin rather than drawn from the photon's stream, so the photon's walk
    /// and weights are those of the geometric model, draw for draw.
    psf_key: u64,
}

/// One estimate: the pixel (row-major index) and the photons that reach it.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub pixel: u32,
    pub photons: f64,
}

impl<'a> Camera<'a> {
    /// The camera of focal plane `z_f`, imaging with `psf` (the scene's table) where given,
    /// its offsets keyed by `psf_key`.
    pub fn new(o: &Objective, z_f: f64, psf: Option<&'a PsfTable>, psf_key: u64) -> Self {
        let cos_max = o.theta_max().cos();
        Self {
            film: o.film(),
            width: o.width,
            height: o.height,
            cos_max,
            solid_angle: 2.0 * std::f64::consts::PI * (1.0 - cos_max),
            side: o.side.sign(),
            z_f,
            psf: psf.map(|t| (t, crate::physics::psf::wavenumbers(o.immersion_index))),
            psf_key,
        }
    }

    /// Pixels on the sensor.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The light a point at `pos` sends into the cone at wavelength bin `bin`, `weight`
    /// photons spread over directions with solid-angle density `density(ω)`: one ω
    /// uniform in the cone (pdf 1/Ω), its transmittance out of the block, and its pixel
    /// ([`Self::image_pixel`], eq. (90)); `None` off the sensor or where nothing passes.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate(
        &self,
        grid: &Grid,
        op: &LegOptics,
        pos: DVec3,
        weight: f64,
        bin: usize,
        density: impl Fn(DVec3) -> f64,
        stream: &mut SampleStream,
    ) -> Option<Hit> {
        let w = self.direction(stream);
        let pixel = self.image_pixel(pos, w, bin)?;
        let value = weight * density(w) * self.solid_angle;
        if value.is_nan() || value <= 0.0 {
            return None;
        }
        let photons = value * transmittance(grid, op, pos, w);
        (photons > 0.0).then_some(Hit { pixel, photons })
    }

    /// The light a scattering at `pos` sends into the cone: `weight` photons arriving along
    /// `dir_in`, turned by Henyey–Greenstein g. Two directions, one uniform in the cone and
    /// one from the phase function (kept where it falls in the cone), combined by the
    /// balance heuristic (eq. (90a)): each estimate is W ρ(ω) T / (1/Ω + ρ(ω)), at most W T,
    /// so a strongly forward phase function makes no outliers.
    #[allow(clippy::too_many_arguments)]
    pub fn estimate_scattering(
        &self,
        grid: &Grid,
        op: &LegOptics,
        pos: DVec3,
        weight: f64,
        bin: usize,
        dir_in: DVec3,
        stream: &mut SampleStream,
    ) -> [Option<Hit>; 2] {
        let two_pi = 2.0 * std::f64::consts::PI;
        let rho = |w: DVec3| hg_pdf_cos(op.g, dir_in.dot(w)) / two_pi;
        let inv_omega = 1.0 / self.solid_angle;
        let mis = |w: DVec3| {
            let r = rho(w);
            r / (inv_omega + r)
        };
        let uniform = self.direction(stream);
        let by_phase = scatter_hg(dir_in, op.g, stream);
        [uniform, by_phase].map(|w| {
            let pixel = self.image_pixel(pos, w, bin)?;
            let value = weight * mis(w);
            if value.is_nan() || value <= 0.0 {
                return None;
            }
            let photons = value * transmittance(grid, op, pos, w);
            (photons > 0.0).then_some(Hit { pixel, photons })
        })
    }

    /// A direction uniform in the cone.
    fn direction(&self, stream: &mut SampleStream) -> DVec3 {
        let (u, v) = stream.uniform_pair();
        let c = 1.0 - u * (1.0 - self.cos_max);
        let s = (1.0 - c * c).max(0.0).sqrt();
        let (sin_phi, cos_phi) = (2.0 * std::f64::consts::PI * v).sin_cos();
        DVec3::new(s * cos_phi, s * sin_phi, self.side * c)
    }

    /// The pixel (row-major index) that light from `pos` along `w`, in bin `bin`, reaches,
    /// where `w` lies in the cone and the point on the sensor: with a diffraction PSF and
    /// the point's defocus b = k|z_f − z| within the table's reach, the pixel of the
    /// point's image offset by a radius drawn from the table at b and a uniform azimuth
    /// (eq. (90b), the draw of eq. (78), its numbers hashed from the camera's key and the
    /// light's point, direction and bin); otherwise the ray's focal-plane point (eq. (22)).
    pub fn image_pixel(&self, pos: DVec3, w: DVec3, bin: usize) -> Option<u32> {
        if let Some((table, k)) = &self.psf {
            let k = k[bin];
            let b = k * (self.z_f - pos.z).abs();
            if w.z * self.side >= self.cos_max && b <= table.b_max() {
                let [u_plane, u_r, u_phi] = hash_uniforms::<3>(&[
                    self.psf_key,
                    pos.x.to_bits(),
                    pos.y.to_bits(),
                    pos.z.to_bits(),
                    w.x.to_bits(),
                    w.y.to_bits(),
                    bin as u64,
                ]);
                let rho = table.sample_radius(b, u_plane, u_r) / k;
                let (sin_phi, cos_phi) = (std::f64::consts::TAU * u_phi).sin_cos();
                return self.pixel_at(pos.x + rho * cos_phi, pos.y + rho * sin_phi);
            }
        }
        self.pixel_of(pos, w)
    }

    /// The pixel (row-major index) the objective maps the ray from `pos` along `w` to,
    /// where `w` lies in its cone and the ray's focal-plane point on the sensor (eq. (22)).
    pub fn pixel_of(&self, pos: DVec3, w: DVec3) -> Option<u32> {
        if w.z.is_nan() || w.z * self.side < self.cos_max {
            return None;
        }
        let q = pos + w * ((self.z_f - pos.z) / w.z);
        self.pixel_at(q.x, q.y)
    }

    /// The pixel (row-major index) of the focal-plane point (x, y), if on the sensor.
    fn pixel_at(&self, x: f64, y: f64) -> Option<u32> {
        let a = self.film.pixel_um;
        let col = ((x - self.film.corner[0]) / a).floor();
        let row = ((self.film.corner[1] - y) / a).floor();
        (col >= 0.0 && row >= 0.0 && col < self.width as f64 && row < self.height as f64)
            .then(|| row as u32 * self.width + col as u32)
    }
}
