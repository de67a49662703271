//! Next-event estimation toward the objective (docs/physics.md §19.2, eq. (90)): from a
//! point that emits or scatters light, one direction uniform in the objective's cone, the
//! transmittance along it out of the block, and the pixel the telecentric objective maps
//! that ray to, or, with a diffraction PSF, the pixel of the point's image offset by a
//! draw from the PSF (eq. (90b)). With index steps inside the block (docs/physics.md §24)
//! the direction comes from a defensive mixture over the cone and the whole sphere and is
//! traced through the steps to the face it leaves by (eqs. (141)–(142)).

use super::walk::{exit, trace_out, transmittance, Indices, LegOptics, Vertex};
use crate::physics::boundary::Faces;
use crate::physics::objective::{FilmGeometry, Objective};
use crate::physics::psf::PsfTable;
use crate::physics::transport::phase::{hg_pdf_cos, scatter_hg, uniform_direction};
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
    /// With refracting faces (docs/physics.md §22): the faces and cos θ_max of the
    /// objective's cone outside the block; `cos_max` is then that of the cone of
    /// directions inside that can refract into it (eq. (122)).
    faces: Option<(Faces, f64)>,
    /// With index steps inside the block (docs/physics.md §24): each medium's n.
    steps: Option<Indices<'a>>,
}

/// The share of a next-event direction drawn in the cone where index steps may turn light
/// on its way out; the rest is uniform over the sphere, so that every direction whose
/// light the steps bring into the objective's cone has a density (eq. (141)).
const IN_CONE: f64 = 0.8;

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
            faces: None,
            steps: None,
        }
    }

    /// The camera seeing through refracting faces where `faces` is given (docs/physics.md
    /// §22): directions are then drawn inside the block, in the cone whose light can leave
    /// through the face toward the objective or through a side and refract into the
    /// objective's cone (eq. (122)), and each is refracted out through the face it meets.
    pub fn with_faces(mut self, faces: Option<Faces>) -> Self {
        let Some(f) = faces else {
            return self;
        };
        let cos_out = self.cos_max;
        let sin_out2 = 1.0 - cos_out * cos_out;
        let r = f.n_outside / f.n_block;
        // through the face toward the objective: sin θ_in = (n_out/n_block) sin θ_out
        let sin_in2 = r * r * sin_out2;
        let through_top = if sin_in2 < 1.0 {
            (1.0 - sin_in2).sqrt()
        } else {
            0.0
        };
        // through a side: the direction's component along z scales by n_block/n_out
        let through_side = (r * cos_out).min(1.0);
        self.cos_max = through_top.min(through_side);
        self.solid_angle = 2.0 * std::f64::consts::PI * (1.0 - self.cos_max);
        self.faces = Some((f, cos_out));
        self
    }

    /// The camera seeing through the index steps inside the block where `steps` (each
    /// medium index's n) is given (docs/physics.md §24): each direction is drawn from the
    /// mixture of eq. (141) and traced through the steps to the block's surface and out.
    pub fn with_steps(mut self, steps: Option<Indices<'a>>) -> Self {
        self.steps = steps;
        self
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
        if let Some(n) = self.steps {
            let w = self.mixture_direction(stream);
            let value = weight * density(w) / self.mixture_pdf(w);
            return self.through_steps(grid, op, n, pos, w, value, stream);
        }
        let w = self.direction(stream);
        let (pixel, leave) = self.leaving(grid, pos, w, bin)?;
        let value = weight * density(w) * self.solid_angle;
        if value.is_nan() || value <= 0.0 {
            return None;
        }
        let photons = value * transmittance(grid, op, pos, w) * leave;
        (photons > 0.0).then_some(Hit { pixel, photons })
    }

    /// The pixel that light from `pos` along `w` reaches and the fraction its face lets
    /// out toward the objective: without refracting faces, [`Self::image_pixel`] and 1;
    /// with them, the ray refracted out through the face it meets (eqs. (59)–(60)), its
    /// pixel that of the refracted ray's focal-plane point, and 1 − R.
    #[inline]
    fn leaving(&self, grid: &Grid, pos: DVec3, w: DVec3, bin: usize) -> Option<(u32, f64)> {
        let Some((faces, cos_out)) = self.faces else {
            return Some((self.image_pixel(pos, w, bin)?, 1.0));
        };
        let (s, face) = exit(pos, w, grid.origin_um, grid.max_um());
        let (out, t) = faces.leave(w, face)?;
        if out.z * self.side < cos_out {
            return None;
        }
        let e = pos + w * s;
        let q = e + out * ((self.z_f - e.z) / out.z);
        Some((self.pixel_at(q.x, q.y)?, t))
    }

    /// The light a scattering `v` sends into the cone: its weight in photons arriving along
    /// its direction, turned by Henyey–Greenstein with the g of the medium it scattered in
    /// (the background's or an object's, docs/physics.md §23). Two directions, one uniform in the cone and
    /// one from the phase function (kept where it falls in the cone), combined by the
    /// balance heuristic (eq. (90a)): each estimate is W ρ(ω) T / (1/Ω + ρ(ω)), at most W T,
    /// so a strongly forward phase function makes no outliers.
    pub fn estimate_scattering(
        &self,
        grid: &Grid,
        op: &LegOptics,
        v: &Vertex,
        bin: usize,
        stream: &mut SampleStream,
    ) -> [Option<Hit>; 2] {
        let (pos, weight, dir_in) = (v.pos, v.weight, v.dir);
        let two_pi = 2.0 * std::f64::consts::PI;
        let rho = |w: DVec3| hg_pdf_cos(v.g, dir_in.dot(w)) / two_pi;
        let inv_omega = 1.0 / self.solid_angle;
        let mis = |w: DVec3| {
            let r = rho(w);
            r / (inv_omega + r)
        };
        if let Some(n) = self.steps {
            // the balance heuristic between the mixture and the phase function (eq. (143))
            let mixed = self.mixture_direction(stream);
            let by_phase = scatter_hg(dir_in, v.g, stream);
            return [mixed, by_phase].map(|w| {
                let r = rho(w);
                let value = weight * r / (self.mixture_pdf(w) + r);
                self.through_steps(grid, op, n, pos, w, value, stream)
            });
        }
        let uniform = self.direction(stream);
        let by_phase = scatter_hg(dir_in, v.g, stream);
        [uniform, by_phase].map(|w| {
            let (pixel, leave) = self.leaving(grid, pos, w, bin)?;
            let value = weight * mis(w);
            if value.is_nan() || value <= 0.0 {
                return None;
            }
            let photons = value * transmittance(grid, op, pos, w) * leave;
            (photons > 0.0).then_some(Hit { pixel, photons })
        })
    }

    /// Light `value` from `pos` along `w` traced through the index steps to the block's
    /// surface ([`trace_out`]), out through its face (refracted, 1 − R, where the faces
    /// refract) and to the pixel of the ray outside, if that lies in the objective's cone:
    /// the hit with the path's transmittance (eq. (142)).
    #[allow(clippy::too_many_arguments)]
    fn through_steps(
        &self,
        grid: &Grid,
        op: &LegOptics,
        n: Indices,
        pos: DVec3,
        w: DVec3,
        value: f64,
        stream: &mut SampleStream,
    ) -> Option<Hit> {
        if value.is_nan() || value <= 0.0 {
            return None;
        }
        let (at, inside, face, t) = trace_out(grid, op, n, pos, w, stream)?;
        let (out, leave) = match self.faces {
            None => (inside, 1.0),
            Some((f, _)) => f.leave(inside, face)?,
        };
        let pixel = self.pixel_of(at, out)?;
        let photons = value * t * leave;
        (photons > 0.0).then_some(Hit { pixel, photons })
    }

    /// A direction from eq. (141)'s mixture: with probability [`IN_CONE`] uniform in the
    /// cone, else uniform over the sphere.
    fn mixture_direction(&self, stream: &mut SampleStream) -> DVec3 {
        if stream.uniform() < IN_CONE {
            return self.direction(stream);
        }
        let (u, v) = stream.uniform_pair();
        uniform_direction(u, v)
    }

    /// The mixture's density over solid angle at `w` (eq. (141)).
    fn mixture_pdf(&self, w: DVec3) -> f64 {
        let cone = if w.z * self.side >= self.cos_max {
            IN_CONE / self.solid_angle
        } else {
            0.0
        };
        cone + (1.0 - IN_CONE) / (4.0 * std::f64::consts::PI)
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

    /// The pixel (row-major index) the objective maps the ray from `pos` along `w` to
    /// (a ray outside the block, where faces refract), where `w` lies in its cone and the ray's focal-plane point on the sensor (eq. (22)).
    pub fn pixel_of(&self, pos: DVec3, w: DVec3) -> Option<u32> {
        let cos_max = self.faces.map_or(self.cos_max, |f| f.1);
        if w.z.is_nan() || w.z * self.side < cos_max {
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
