//! One photon's random walk through the specimen's voxels (docs/physics.md §19.1): free
//! paths between scatterings drawn from the medium's μ_s, absorption by the dyes and the
//! medium carried as the photon's weight along each leg, exact voxel by voxel, a
//! Henyey–Greenstein turn at each scattering, until the photon leaves the block. Where
//! objects carry their own media (docs/physics.md §23) the free path, the absorption, the
//! turn and the transmittance take each voxel's medium (eqs. (129)–(130)). Where their
//! refractive indices differ (docs/physics.md §24) a leg stops at the voxel face between
//! two indices and the photon is reflected with Fresnel's R or refracted by Snell's law
//! there, its free path's optical depth carried on (eqs. (138)–(140)); [`trace_out`]
//! follows a next-event estimate's direction through the same faces.

use crate::physics::boundary::Faces;
use crate::physics::transport::phase::scatter_hg;
use crate::physics::transport::walk::optical_depth;
use crate::render::index_steps::{cross, entry_face, index_of, Crossing};
use crate::render::walk::{Segment, VoxelWalk};
use crate::rng::SampleStream;
use crate::specimen::Grid;
use glam::DVec3;
use std::collections::HashMap;

/// Below this fraction of its starting weight a photon plays Russian roulette (eq. (90)).
const ROULETTE_BELOW: f64 = 1e-3;
/// A photon that survives the roulette carries 1/this of the weight on.
const ROULETTE_SURVIVAL: f64 = 0.1;
/// Legs after which a walk is cut (its weight counted as lost in the medium): far beyond
/// what the spec's bound on the expected scatterings lets through.
const MAX_LEGS: usize = 1 << 20;

/// The faces of the block, in the order of summary.json's `escaped` (−x, +x, −y, +y, −z, +z).
pub const FACES: [&str; 6] = ["-x", "+x", "-y", "+y", "-z", "+z"];

/// What absorbs and scatters one wavelength: the background medium's μ_a and μ_s (µm⁻¹),
/// its g, σ_d(λ) · 602.214 per dye (µm⁻¹ per µM), and the objects' own media at the same
/// wavelength, medium index m ≥ 1 at `media[m − 1]` (empty without them).
#[derive(Clone, Copy, Debug)]
pub struct LegOptics<'a> {
    pub mu_a: f64,
    pub mu_s: f64,
    pub g: f64,
    pub sigma_per_um: &'a [f64],
    pub media: &'a [MediumOptics],
}

/// One object medium's μ_a, μ_s (µm⁻¹) and g at one wavelength.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MediumOptics {
    pub mu_a: f64,
    pub mu_s: f64,
    pub g: f64,
}

impl LegOptics<'_> {
    /// The optics of medium index `m` (0 = the background).
    #[inline]
    pub fn medium(&self, m: u8) -> MediumOptics {
        match m {
            0 => self.background(),
            m => self
                .media
                .get(m as usize - 1)
                .copied()
                .unwrap_or(self.background()),
        }
    }

    fn background(&self) -> MediumOptics {
        MediumOptics {
            mu_a: self.mu_a,
            mu_s: self.mu_s,
            g: self.g,
        }
    }

    /// Whether light scatters anywhere: in the background or in an object's medium.
    pub fn scatters(&self) -> bool {
        self.mu_s > 0.0 || self.media.iter().any(|m| m.mu_s > 0.0)
    }

    /// Whether the walk must look up each voxel's medium: the grid holds media and some
    /// medium differs from the background at this wavelength.
    fn heterogeneous(&self, g: &Grid) -> bool {
        g.has_media() && self.media.iter().any(|m| *m != self.background())
    }
}

/// Where a photon's energy went, per photon: absorbed by the dyes on the first leg
/// (ballistic) and on later legs, absorbed by the medium, left through each face.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fate {
    pub dyes_ballistic: f64,
    pub dyes_scattered: f64,
    pub medium: f64,
    pub escaped: [f64; 6],
    /// Where the photon left the block and in which direction (inside it; `None` if it
    /// did not).
    pub exit: Option<(DVec3, DVec3)>,
    /// Whether its last leg began at a face's reflection (eq. (123)) rather than at its
    /// start or a scattering: light next-event estimation does not predict.
    pub left_after_reflection: bool,
}

/// A point on a leg where the dyes emit: chosen among the leg's dye voxels in proportion
/// to what each emits, with the leg's whole emission as its weight (eq. (88)).
#[derive(Clone, Copy, Debug)]
pub struct Emission {
    /// 0 for the first leg (the excitation unscattered), else the leg's number.
    pub leg: usize,
    pub pos: DVec3,
    /// Scene dye index.
    pub dye: usize,
    /// Photons the dyes emit along the leg, into 4π.
    pub photons: f64,
}

/// A scattering event: where, the direction the photon arrived in, its weight there and
/// the Henyey–Greenstein g of the medium it scattered in.
#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    pub pos: DVec3,
    pub dir: DVec3,
    pub weight: f64,
    pub g: f64,
}

/// A dye piece of a leg: where it starts (ray parameter), its length, its μ_abs, the
/// weight entering it (with the first leg's profile ratio), its dye and emission.
#[derive(Clone, Copy, Debug)]
struct Piece {
    s0: f64,
    l: f64,
    mu: f64,
    dye: usize,
    emitted: f64,
}

/// The distance from `p` (inside the box) along `d` to the box's surface, and the face
/// it leaves through (index into [`FACES`]).
#[inline]
pub fn exit(p: DVec3, d: DVec3, lo: [f64; 3], hi: [f64; 3]) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for k in 0..3 {
        let (s, face) = if d[k] > 0.0 {
            ((hi[k] - p[k]) / d[k], 2 * k + 1)
        } else if d[k] < 0.0 {
            ((lo[k] - p[k]) / d[k], 2 * k)
        } else {
            continue;
        };
        if s < best.0 {
            best = (s.max(0.0), face);
        }
    }
    best
}

/// 1/d per axis, infinite where d is 0 (what the voxel walks take).
#[inline]
pub fn inverse(d: DVec3) -> [f64; 3] {
    [0, 1, 2].map(|k| {
        if d[k] != 0.0 {
            1.0 / d[k]
        } else {
            f64::INFINITY
        }
    })
}

/// The transmittance exp(−∫ μ_ext) from `p` along `d` to where the ray leaves the block:
/// the background's μ_a + μ_s over the whole length, the dyes voxel by voxel (eq. (24)),
/// and in an object medium's voxel its μ_a + μ_s in place of the background's (eq. (130)).
pub fn transmittance(g: &Grid, op: &LegOptics, p: DVec3, d: DVec3) -> f64 {
    let (s_exit, _) = exit(p, d, g.origin_um, g.max_um());
    let mu_bg = op.mu_a + op.mu_s;
    let mut tau = mu_bg * s_exit;
    let media = op.heterogeneous(g);
    for seg in VoxelWalk::new(g, p.to_array(), d.to_array(), inverse(d), 0.0, s_exit) {
        let l = seg.s_leave - seg.s_enter;
        let dye = (seg.tag >> 24) as usize;
        if dye > 0 {
            tau += op.sigma_per_um[dye - 1] * seg.concentration as f64 * l;
        }
        if media {
            let m = g.medium_at(seg.slot);
            if m != 0 {
                let o = op.medium(m);
                tau += (o.mu_a + o.mu_s - mu_bg) * l;
            }
        }
    }
    (-tau).exp()
}

/// Index steps that one light path may cross before it counts as trapped (lost): a path
/// between two faces of total internal reflection that never scatters ends at a side of
/// the block long before this.
const MAX_STEPS: usize = 1 << 16;

/// The refractive index of each medium index (0 = the background's, m ≥ 1 an object
/// medium's), where some differ: light refracts at the voxel faces between them
/// (docs/physics.md §24).
pub type Indices<'a> = &'a [f64];

/// A voxel face between two refractive indices that a leg reaches: where (ray
/// parameter), its axis, its coordinate along that axis, and the indices before and past
/// it.
#[derive(Clone, Copy, Debug)]
struct Step {
    s: f64,
    axis: usize,
    face: f64,
    n1: f64,
    n2: f64,
}

impl Step {
    /// The face through which a ray from `p` along `d` enters `seg`'s voxel (the one its
    /// segment is named by): of the voxel's near faces, the one reached last (a voxel's
    /// entry parameter is the largest of its slabs'), at parameter `seg.s_enter`.
    fn entering(g: &Grid, seg: &Segment, p: DVec3, d: DVec3, n1: f64, n2: f64) -> Self {
        let (axis, face) = entry_face(g, seg, p.to_array(), d.to_array());
        Step {
            s: seg.s_enter,
            axis,
            face,
            n1,
            n2,
        }
    }

    /// The direction past the face of light arriving along `d`: reflected with the
    /// unpolarised Fresnel reflectance R(θ) (eq. (59); total internal reflection past the
    /// critical angle) on one uniform from `stream`, else refracted by Snell's law (eq.
    /// (60)) (eq. (138)); and whether it was reflected.
    fn cross(&self, d: DVec3, stream: &mut SampleStream) -> (DVec3, bool) {
        // the camera's traced rays make the same choice (src/render/index_steps.rs)
        match cross(d, self.axis, self.n1, self.n2, || stream.uniform()) {
            Crossing::Refracted(t, _) => (t, false),
            Crossing::Reflected(m) => (m, true),
        }
    }

    /// A point on the face, a billionth of a voxel into the voxel that light along `d`
    /// (its direction past the face) goes on in, so that the next walk starts there.
    fn restart(&self, g: &Grid, p: DVec3, d: DVec3) -> DVec3 {
        let mut q = p;
        q[self.axis] = self.face + d[self.axis].signum() * 1e-9 * g.voxel_um;
        q
    }
}

/// How a stretch of a leg ends: at a scattering (with the g of the voxel it happens in),
/// at an index step, or at the block's surface.
#[derive(Clone, Copy, Debug)]
enum End {
    Collision(f64),
    Step(Step),
    Surface,
}

/// The stretch of a free path of optical depth `tau` (in μ_s) from `p` along `d`, walked
/// voxel by voxel with each voxel's μ_s (eq. (129)), up to the first of: its end, with
/// index steps `n` a voxel face past which the refractive index differs from the first
/// voxel's, and `s_exit`; the parameter it stops at, how, and the optical depth it used.
fn stretch(
    g: &Grid,
    op: &LegOptics,
    n: Option<Indices>,
    p: DVec3,
    d: DVec3,
    tau: f64,
    s_exit: f64,
) -> (f64, End, f64) {
    let mut acc = 0.0;
    let mut here = None;
    for seg in VoxelWalk::new(g, p.to_array(), d.to_array(), inverse(d), 0.0, s_exit) {
        let m = g.medium_at(seg.slot);
        if let Some(n) = n {
            let nm = index_of(n, m);
            match here {
                None => here = Some(nm),
                Some(n1) if n1 != nm => {
                    return (
                        seg.s_enter,
                        End::Step(Step::entering(g, &seg, p, d, n1, nm)),
                        acc,
                    )
                }
                _ => {}
            }
        }
        let o = op.medium(m);
        let step = o.mu_s * (seg.s_leave - seg.s_enter);
        if o.mu_s > 0.0 && acc + step >= tau {
            let s = seg.s_enter + (tau - acc) / o.mu_s;
            return (s.clamp(seg.s_enter, seg.s_leave), End::Collision(o.g), tau);
        }
        acc += step;
    }
    (s_exit, End::Surface, acc)
}

/// Where light from `p` along `d` leaves the block, crossing the index steps on its way
/// (each a reflect-or-refract choice on one uniform from `stream`, eq. (138)), unscattered:
/// the point on the surface, its direction there (inside), the face, and the
/// transmittance exp(−∫ μ_ext) along the whole path (dyes, μ_a and μ_s of each voxel's
/// medium, as in eq. (142)). `None` for light trapped past [`MAX_STEPS`] steps.
pub fn trace_out(
    g: &Grid,
    op: &LegOptics,
    n: Indices,
    p: DVec3,
    d: DVec3,
    stream: &mut SampleStream,
) -> Option<(DVec3, DVec3, usize, f64)> {
    let (lo, hi) = (g.origin_um, g.max_um());
    let (mut pos, mut dir) = (p, d);
    let mut tau = 0.0;
    for _ in 0..MAX_STEPS {
        let (s_exit, face) = exit(pos, dir, lo, hi);
        let mut here = None;
        let mut step = None;
        for seg in VoxelWalk::new(g, pos.to_array(), dir.to_array(), inverse(dir), 0.0, s_exit) {
            let m = g.medium_at(seg.slot);
            let nm = index_of(n, m);
            match here {
                None => here = Some(nm),
                Some(n1) if n1 != nm => {
                    step = Some(Step::entering(g, &seg, pos, dir, n1, nm));
                    break;
                }
                _ => {}
            }
            let o = op.medium(m);
            let dye = (seg.tag >> 24) as usize;
            let mu_d = match dye {
                0 => 0.0,
                d => op.sigma_per_um[d - 1] * seg.concentration as f64,
            };
            tau += (o.mu_a + o.mu_s + mu_d) * (seg.s_leave - seg.s_enter);
        }
        let Some(st) = step else {
            return Some((pos + dir * s_exit, dir, face, (-tau).exp()));
        };
        let at = pos + dir * st.s;
        dir = st.cross(dir, stream).0;
        pos = st.restart(g, at, dir);
    }
    None
}

/// What a walk reports besides the photon's fate.
pub struct Walker<'a> {
    pub grid: &'a Grid,
    /// Quantum yield per dye; empty for a walk whose absorption emits nothing (the
    /// fluorescence's own walk: its absorption by the dyes is the inner-filter loss).
    pub phi: &'a [f64],
    /// With refracting faces (docs/physics.md §22): the walk meets them by Fresnel
    /// reflection or leaves through them.
    faces: Option<Faces>,
    /// With index steps inside the block (docs/physics.md §24): each medium's n.
    steps: Option<Indices<'a>>,
    pieces: Vec<Piece>,
    /// With [`Walker::with_tally`]: per dye voxel (grid slot), the scattered legs' expected
    /// track length weighted by the photon's weight, Σ w (1 − e^{−μl})/μ (eq. (135)).
    tally: Option<HashMap<usize, f64>>,
}

impl<'a> Walker<'a> {
    pub fn new(grid: &'a Grid, phi: &'a [f64]) -> Self {
        Self {
            grid,
            phi,
            faces: None,
            steps: None,
            pieces: Vec::new(),
            tally: None,
        }
    }

    /// The walk scoring, where `on`, each dye voxel's weighted track length on the legs
    /// after a scattering (eq. (135)), for [`Walker::take_tally`].
    pub fn with_tally(mut self, on: bool) -> Self {
        self.tally = on.then(HashMap::new);
        self
    }

    /// The track lengths scored since the last call (photons · µm per grid slot).
    pub fn take_tally(&mut self) -> HashMap<usize, f64> {
        self.tally.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// The walk with the block's faces reflecting by Fresnel's reflectance where `faces`
    /// is given (eq. (123)).
    pub fn with_faces(mut self, faces: Option<Faces>) -> Self {
        self.faces = faces;
        self
    }

    /// The walk refracting at the voxel faces between refractive indices where `steps`
    /// (each medium index's n) is given (docs/physics.md §24, eqs. (138)–(140)).
    pub fn with_steps(mut self, steps: Option<Indices<'a>>) -> Self {
        self.steps = steps;
        self
    }

    /// Walks a photon of weight `w` from `pos` along `dir` until it leaves the block:
    /// each leg runs to a free path drawn from μ_s (or to the block's surface), the
    /// weight falls by the leg's absorption voxel by voxel, and a scattering turns the
    /// direction by Henyey–Greenstein (eqs. (86)–(90)). On the first leg the weight is
    /// multiplied by `first(x)` at each piece's midpoint and at the leg's end (a sheet
    /// photon's profile ratio, eq. (87); 1 elsewhere). With index steps a leg stops at
    /// each and goes on reflected or refracted with the optical depth it has left; the
    /// first leg runs through the steps the photon is transmitted at, up to its first
    /// scattering or reflection (eq. (140)). Emission points (with `phi`) go to
    /// `emissions`, scattering vertices to `vertices`; the fate is returned.
    #[allow(clippy::too_many_arguments)] // one photon's state
    pub fn walk(
        &mut self,
        op: &LegOptics,
        mut pos: DVec3,
        mut dir: DVec3,
        mut w: f64,
        first: &dyn Fn(f64) -> f64,
        stream: &mut SampleStream,
        emissions: &mut Vec<Emission>,
        vertices: &mut Vec<Vertex>,
    ) -> Fate {
        let g = self.grid;
        let (lo, hi) = (g.origin_um, g.max_um());
        let mut fate = Fate::default();
        let w_min = w * ROULETTE_BELOW;
        let mut reflected = false;
        // with object media, each voxel's own μ_s, μ_a and g (eqs. (129)–(130)); without,
        // the background's over the whole leg, draw for draw as before
        let media = op.heterogeneous(g);
        let scatters = if media || self.steps.is_some() {
            op.scatters()
        } else {
            op.mu_s > 0.0
        };
        // the first leg (the photon unscattered and unreflected), and with index steps
        // the optical depth a free path has left where it stopped at one
        let mut ballistic = true;
        let mut carried: Option<f64> = None;
        for leg in 0..MAX_LEGS {
            let first_leg = ballistic;
            let (s_exit, face) = exit(pos, dir, lo, hi);
            let mut step = None;
            let (s_col, g_col) = if self.steps.is_none() && !scatters {
                (f64::INFINITY, op.g)
            } else if self.steps.is_some() || media {
                // voxel by voxel: each voxel's μ_s and g, and the index steps
                let tau = match carried.take() {
                    Some(t) => t,
                    None if scatters => optical_depth(stream.uniform()),
                    None => f64::INFINITY,
                };
                match stretch(g, op, self.steps, pos, dir, tau, s_exit) {
                    (s, End::Collision(gc), _) => (s, gc),
                    (_, End::Step(st), used) => {
                        carried = Some(tau - used);
                        step = Some(st);
                        (f64::INFINITY, op.g)
                    }
                    (_, End::Surface, _) => (f64::INFINITY, op.g),
                }
            } else {
                (optical_depth(stream.uniform()) / op.mu_s, op.g)
            };
            let s_end = step.map_or(s_col.min(s_exit), |st| st.s);
            let ratio = |s: f64| {
                if first_leg {
                    first(pos.x + dir.x * s)
                } else {
                    1.0
                }
            };
            // the leg voxel by voxel: absorbed weight, and the dye pieces' emission
            self.pieces.clear();
            let mut emitted = 0.0;
            let mut wl = w;
            let mut medium_run = 0.0;
            for seg in VoxelWalk::new(g, pos.to_array(), dir.to_array(), inverse(dir), 0.0, s_end) {
                let l = seg.s_leave - seg.s_enter;
                let dye = (seg.tag >> 24) as usize;
                let m = if media { g.medium_at(seg.slot) } else { 0 };
                let mu_a = if m != 0 { op.medium(m).mu_a } else { op.mu_a };
                if dye == 0 && m == 0 {
                    medium_run += l;
                    continue;
                }
                // the medium's absorption up to here, at once
                if medium_run > 0.0 {
                    let a = -wl * (-op.mu_a * medium_run).exp_m1();
                    fate.medium += a * ratio(seg.s_enter - 0.5 * medium_run);
                    wl -= a;
                    medium_run = 0.0;
                }
                let mu_d = match dye {
                    0 => 0.0,
                    d => op.sigma_per_um[d - 1] * seg.concentration as f64,
                };
                let mu = mu_d + mu_a;
                let a = -wl * (-mu * l).exp_m1();
                let r = ratio(seg.s_enter + 0.5 * l);
                let (a_dye, a_medium) = if mu > 0.0 {
                    (a * mu_d / mu, a * mu_a / mu)
                } else {
                    (0.0, 0.0)
                };
                if first_leg {
                    fate.dyes_ballistic += a_dye * r;
                } else {
                    fate.dyes_scattered += a_dye * r;
                    if let Some(t) = &mut self.tally {
                        // the expected path length in the voxel, w (1 − e^{−μl})/μ
                        let track = if mu * l > 1e-12 { a / mu } else { wl * l };
                        *t.entry(seg.slot).or_default() += track;
                    }
                }
                fate.medium += a_medium * r;
                wl -= a;
                if let Some(phi) = dye.checked_sub(1).and_then(|d| self.phi.get(d)) {
                    let e = a_dye * r * phi;
                    if e > 0.0 {
                        emitted += e;
                        self.pieces.push(Piece {
                            s0: seg.s_enter,
                            l,
                            mu,
                            dye: dye - 1,
                            emitted: e,
                        });
                    }
                }
            }
            if medium_run > 0.0 {
                let a = -wl * (-op.mu_a * medium_run).exp_m1();
                fate.medium += a * ratio(s_end - 0.5 * medium_run);
                wl -= a;
            }
            if emitted > 0.0 {
                let number = if first_leg { 0 } else { leg.max(1) };
                emissions.push(self.pick(number, pos, dir, emitted, stream));
            }
            if let Some(st) = step {
                // reflected or refracted at the index step, on one uniform (eq. (138)); a
                // reflection ends the first leg, a transmission carries it on with the
                // profile's ratio still to apply (eq. (140))
                let at = pos + dir * st.s;
                let (d, reflected_here) = st.cross(dir, stream);
                ballistic = first_leg && !reflected_here;
                w = if ballistic { wl } else { wl * ratio(s_end) };
                dir = d;
                pos = st.restart(g, at, dir);
                continue;
            }
            ballistic = false;
            w = wl * ratio(s_end);
            if s_col >= s_exit {
                let at = pos + dir * s_exit;
                // a refracting face reflects the photon back in with probability R (eq.
                // (123)): a mirror turn, not a scattering, and the walk goes on from it
                if let Some(f) = &self.faces {
                    let r = f.reflectance_inside(dir, face);
                    if r > 0.0 && stream.uniform() < r {
                        pos = at;
                        dir[face / 2] = -dir[face / 2];
                        reflected = true;
                        continue;
                    }
                }
                fate.escaped[face] += w;
                fate.exit = Some((at, dir));
                fate.left_after_reflection = reflected;
                return fate;
            }
            pos += dir * s_col;
            vertices.push(Vertex {
                pos,
                dir,
                weight: w,
                g: g_col,
            });
            dir = scatter_hg(dir, g_col, stream);
            reflected = false;
            if w < w_min {
                if stream.uniform() < ROULETTE_SURVIVAL {
                    w /= ROULETTE_SURVIVAL;
                } else {
                    return fate;
                }
            }
        }
        fate.medium += w;
        fate
    }

    /// One emission point of the leg from `pos` along `dir`: a piece in proportion to its
    /// emission, then a distance into it with density ∝ e^{−μ u} (the weight's fall there).
    fn pick(
        &self,
        leg: usize,
        pos: DVec3,
        dir: DVec3,
        emitted: f64,
        stream: &mut SampleStream,
    ) -> Emission {
        let target = stream.uniform() * emitted;
        let mut acc = 0.0;
        let mut chosen = self.pieces[self.pieces.len() - 1];
        for p in &self.pieces {
            acc += p.emitted;
            if target < acc {
                chosen = *p;
                break;
            }
        }
        let xi = stream.uniform();
        let u = if chosen.mu * chosen.l > 1e-12 {
            -(xi * (-chosen.mu * chosen.l).exp_m1()).ln_1p() / chosen.mu
        } else {
            xi * chosen.l
        };
        Emission {
            leg,
            pos: pos + dir * (chosen.s0 + u.clamp(0.0, chosen.l)),
            dye: chosen.dye,
            photons: emitted,
        }
    }
}
