//! The camera ray as a polyline where the block holds index steps (docs/physics.md §25).
//! From where the ray leaves the block toward the objective it is traced back, voxel by
//! voxel; at each voxel face between two indices it reflects or refracts
//! ([`cross`], eqs. (145)–(147)), and each straight piece between two such faces is
//! integrated as a straight ray is (eqs. (32)–(34) through the sheet's support, its
//! transmittance exact voxel by voxel), times the radiance factors and transmittances of
//! the pieces nearer the objective (eq. (148)).

use super::{CameraRay, ChannelPass};
use crate::render::index_steps::{cross, entry_face, Crossing};
use crate::render::sampler::Dims;
use crate::render::walk::{clip_slab, Segment, VoxelWalk};
use glam::DVec3;

/// Most faces between indices one camera ray is followed across. A ray caught by total
/// internal reflection in a thin layer crosses the block in about (block width) / (2 ×
/// layer thickness × tan θ) reflections, a few hundred for a one-voxel layer across a
/// 500-voxel block; what lies past this many is left out (docs/physics.md §25).
pub(super) const MAX_CROSSINGS: usize = 4096;

impl ChannelPass<'_> {
    /// ∫ j T ds over the camera ray's polyline, each piece times the factors nearer the
    /// objective (eq. (148)); one uniform number from the sample's stream at each face
    /// between indices where 0 < R < 1. Never inlined: it stays out of the straight ray's
    /// hot loop, as `trace_psf` does.
    #[inline(never)]
    pub(super) fn trace_polyline<S: Dims>(
        &self,
        cam: &CameraRay<S>,
        rng: &mut S,
        visited: &mut u64,
    ) -> f64 {
        let Some(steps) = self.steps.as_ref() else {
            return 0.0;
        };
        if cam.span.0 >= cam.span.1 {
            return 0.0;
        }
        let g = &self.scene.grid;
        let b = cam.b;
        // the near end of the piece (toward the objective) and the traced direction u,
        // against the light's; the index the traced ray is in
        let mut near = [0, 1, 2].map(|k| cam.q[k] + cam.s_exit * cam.w[k]);
        let mut u = DVec3::from_array(cam.w.map(|x| -x));
        // the index of the first voxel: the block's face lets the ray out unrefracted
        // whatever the index there (index-matched faces; refracting ones keep objects of
        // another index off the faces, docs/physics.md §24)
        let mut n_near = None;
        let mut weight = 1.0;
        let mut total = 0.0;
        for _ in 0..=MAX_CROSSINGS {
            let ua = u.to_array();
            let inv_u = ua.map(|x| 1.0 / x);
            let Some((_, t_end)) = self.clip_block(near, inv_u, (0.0, f64::INFINITY)) else {
                break;
            };
            // back along u to the first face between indices, or out of the block
            let mut tau = 0.0;
            let mut face = None;
            for seg in VoxelWalk::new(g, near, ua, inv_u, 0.0, t_end) {
                *visited += 1;
                let m = g.medium_at(seg.slot);
                let n = steps.index(m);
                match n_near {
                    None => n_near = Some(n),
                    Some(here) if here != n => {
                        face = Some((seg, here, n));
                        break;
                    }
                    _ => {}
                }
                tau += self.mu_of(&seg, m, b) * (seg.s_leave - seg.s_enter);
            }
            let t_far = face.map_or(t_end, |(seg, _, _)| seg.s_enter);
            // the piece: the light runs along d = −u, from near − t_far d to near
            let d = ua.map(|x| -x);
            total += weight * self.piece(near, d, t_far, b, visited);
            weight *= (-tau).exp();
            let Some((seg, n_here, n_far)) = face else {
                break;
            };
            if weight == 0.0 {
                break;
            }
            let p = [0, 1, 2].map(|k| near[k] + t_far * ua[k]);
            match cross(u, entry_face(g, &seg, near, ua).0, n_here, n_far, || {
                rng.uniform()
            }) {
                Crossing::Reflected(r) => u = r,
                Crossing::Refracted(t, k) => {
                    u = t;
                    weight *= k;
                    n_near = Some(n_far);
                }
            }
            near = p;
        }
        total
    }

    /// One straight piece o + s d, s ∈ [−len, 0] (d toward the objective): ∫ j T ds over
    /// its part in the sheet's support, T the transmittance to its near end o.
    fn piece(&self, o: [f64; 3], d: [f64; 3], len: f64, b: usize, visited: &mut u64) -> f64 {
        let exc = self.exc;
        let inv = d.map(|x| 1.0 / x);
        let (z0, z1) = (exc.z_s - exc.half_support, exc.z_s + exc.half_support);
        let s = clip_slab(o[2], inv[2], z0, z1, (-len, 0.0));
        let s = clip_slab(o[1], inv[1], self.y_band.0, self.y_band.1, s);
        let s = self.local_support(o, d, inv, s);
        if s.0 >= s.1 {
            return 0.0;
        }
        let sum = self.through_sheet(o, d, inv, s, b, visited);
        if sum == 0.0 {
            return 0.0;
        }
        sum * (-self.optical_depth(o, d, inv, (s.1, 0.0), b, visited)).exp()
    }

    /// The optical depth at bin b along o + s d over `range`, voxel by voxel (exact).
    fn optical_depth(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        inv: [f64; 3],
        (s0, s1): (f64, f64),
        b: usize,
        visited: &mut u64,
    ) -> f64 {
        let g = &self.scene.grid;
        let mut tau = 0.0;
        for seg in VoxelWalk::new(g, o, d, inv, s0, s1) {
            *visited += 1;
            tau += self.mu_of(&seg, g.medium_at(seg.slot), b) * (seg.s_leave - seg.s_enter);
        }
        tau
    }

    /// μ at bin b of a walk's segment of medium index m: its dye's σ c and its medium's
    /// μ_a + μ_s (eq. (128)); the background's over a run of empty bricks.
    #[inline]
    fn mu_of(&self, seg: &Segment, m: u8, b: usize) -> f64 {
        if seg.slot == usize::MAX {
            return self.mu_m[b];
        }
        let dye = (seg.tag >> 24) as usize;
        let cell = m as usize * (self.scene.dyes.len() + 1) + dye;
        let i = b * self.stride + cell;
        let sigma = self.coef.get(i).map_or(0.0, |c| c[1]);
        let mu = self.mu_cell.get(i).copied().unwrap_or(self.mu_m[b]);
        sigma * seg.concentration as f64 + mu
    }
}
