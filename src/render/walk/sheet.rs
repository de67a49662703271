//! The two walks through the sheet's field (docs/physics.md §10, step 3): `walk_layers`
//! over the dense slab, z layer by z layer, and `walk_sheet` over the bricks, by the DDA.
//! Both add the same pieces through the integrator's `SheetPieces::add`, so they sum the
//! same integral; which one a pass takes follows the field's layout
//! (`Excitation::compute`).

use super::dda::Dda;
use super::{greater, lesser};
use crate::render::field::{SheetField, SheetSlab};
use crate::render::integrator::SheetPieces;
use crate::render::series::exp_small;
use crate::specimen::Grid;

/// A ray through the sheet at one wavelength bin: o + s d (`inv` = 1/d) for s in `span`,
/// and the bin's row of the emission and extinction table and the medium's μ.
#[derive(Clone, Copy)]
pub(in crate::render) struct SheetRay<'t> {
    pub o: [f64; 3],
    pub d: [f64; 3],
    pub inv: [f64; 3],
    pub span: (f64, f64),
    pub coef: &'t [[f64; 2]],
    /// μ_a + μ_s of each cell index's medium (docs/physics.md §23).
    pub mu: &'t [f64],
    /// The background's μ_a + μ_s (where bricks are absent).
    pub mu_m: f64,
}

impl SheetRay<'_> {
    /// The voxel walk's state at the start of the span.
    #[inline(always)]
    fn dda(&self, g: &Grid) -> Dda {
        Dda::new(g, self.o, self.d, self.inv, self.span.0, self.span.1)
    }
}

/// The walk through the sheet's support, s0 to s1, over the bricked field's cells:
/// returns Σ_voxels em_d c exp(−τ_ex(s_a)) e^{τ_cam(s_a)} ∫₀ˡ E(s_a + u) e^{slope·u} du
/// and e^{τ_cam(s1)}, the optical depth at λ_b accumulated from s0 (so the sum over the
/// second is the inner-filtered integral). `e_int(s_a, l, slope)` is the sheet's
/// integral over one segment; `CHEAP` says it may be evaluated for voxels without dye
/// (it is then multiplied by zero) rather than branched around; `THIN` that every
/// exponent is below [`SERIES_MAX`](crate::render::series::SERIES_MAX) (`ChannelPass`'s
/// per-bin `thin`).
#[inline(always)]
pub(in crate::render) fn walk_sheet<const CHEAP: bool, const THIN: bool>(
    g: &Grid,
    ray: &SheetRay<'_>,
    pieces: &SheetPieces<'_>,
    field: &SheetField,
    visited: &mut u64,
    e_int: impl Fn(f64, f64, f64) -> f64,
) -> (f64, f64) {
    let mu_m = ray.mu_m;
    let mut dda = ray.dda(g);
    let mut sum = 0.0;
    let mut w = 1.0; // e^{τ_cam(s)}: optical depth at λ_b accumulated from s0
    let mut steps = 0u64;
    if !dda.nonempty() {
        return (sum, w);
    }
    let brick_at = |dda: &Dda| {
        let (ix, iy, iz) = dda.voxel();
        field.brick(ix, iy, iz)
    };
    let mut brick = brick_at(&dda);
    loop {
        let s_enter = dda.s;
        let Some(cells) = brick else {
            // nothing the sheet excites: the medium only, across the absent bricks
            let (s_next, more, crossed) =
                dda.skip_absent(|[ix, iy, iz]| field.brick(ix, iy, iz).is_some());
            steps += crossed;
            if mu_m > 0.0 {
                w *= exp_small(mu_m * (s_next - s_enter));
            }
            if !more {
                break;
            }
            brick = brick_at(&dda);
            continue;
        };
        let (ix, iy, iz) = dda.voxel();
        let (s_next, more, new_brick) = dda.advance();
        let l = s_next - s_enter;
        if l > 0.0 {
            steps += 1;
            let cell = cells.cell(Grid::offset_in_brick(ix, iy, iz));
            let face = pieces.sv * ix as f64;
            pieces.add::<CHEAP, THIN>(cell, face, s_enter, l, &mut sum, &mut w, &e_int);
        }
        if !more {
            break;
        }
        if new_brick {
            brick = brick_at(&dda);
        }
    }
    *visited += steps;
    (sum, w)
}

/// The same walk and sum as [`walk_sheet`] over the dense slab, z layer by z
/// layer: with |ω_x|, |ω_y| ≤ |ω_z| (the slab is built only for θ_max ≤ 45°) a ray
/// crosses at most one x face and one y face inside a layer. The usual layer is one
/// piece from z face to z face; a layer with crossings is the pieces [s_a, t₁], [t₁, t₂]
/// and, where both faces are crossed, [t₂, s_b] (t₁ ≤ t₂ the crossings, each s_b where it
/// does not happen). The voxel of each piece follows from which crossings came before it.
#[inline(always)]
pub(in crate::render) fn walk_layers<const CHEAP: bool, const THIN: bool>(
    g: &Grid,
    ray: &SheetRay<'_>,
    pieces: &SheetPieces<'_>,
    slab: &SheetSlab,
    visited: &mut u64,
    e_int: impl Fn(f64, f64, f64) -> f64,
) -> (f64, f64) {
    let (s0, s1) = ray.span;
    let dda = ray.dda(g);
    let mut sum = 0.0;
    let mut w = 1.0;
    if !dda.nonempty() {
        return (sum, w);
    }
    let [jx, jy, jz] = slab.strides();
    let (jx, jy, jz) = (dda.step[0] * jx, dda.step[1] * jy, dda.step[2] * jz);
    // sv·ix, the entry face's term of d₀, steps by ±sv with ix
    let step_face = dda.step[0] as f64 * pieces.sv;
    let [mut tx, mut ty, mut tz] = dda.t_max;
    let [dtx, dty, dtz] = dda.t_delta;
    let mut idx = slab.index(dda.i);
    let mut face = pieces.sv * dda.i[0] as f64;
    let cells = slab.cells();
    let mut s_a = s0;
    let mut steps = 0u64;
    // (a macro, not a closure: a closure called three times is not inlined)
    macro_rules! piece {
        ($idx:expr, $face:expr, $s:expr, $l:expr) => {{
            let l = $l;
            steps += 1;
            if CHEAP || l > 0.0 {
                let cell = SheetSlab::cell_at(cells, $idx);
                pieces.add::<CHEAP, THIN>(cell, $face, $s, l, &mut sum, &mut w, &e_int);
            }
        }};
    }
    loop {
        let s_b = lesser(tz, s1);
        let (cx, cy) = (tx < s_b, ty < s_b);
        if !(cx || cy) {
            // the usual layer: one voxel from face to face
            piece!(idx, face, s_a, s_b - s_a);
        } else {
            // the crossings inside [s_a, s_b] (rounding may leave one a hair before s_a)
            // (a face not crossed lies at or past s_b, so the clamp gives s_b: no branch)
            let ax = lesser(greater(tx, s_a), s_b);
            let ay = lesser(greater(ty, s_a), s_b);
            let (ox, oy) = (if cx { jx } else { 0 }, if cy { jy } else { 0 });
            let face_c = if cx { face + step_face } else { face };
            let (t1, t2, idx_b, face_b) = if ax < ay {
                (ax, ay, idx + ox, face_c)
            } else {
                (ay, ax, idx + oy, face)
            };
            piece!(idx, face, s_a, t1 - s_a);
            piece!(idx_b, face_b, t1, t2 - t1);
            if cx && cy {
                piece!(idx + ox + oy, face_c, t2, s_b - t2);
            }
            idx += ox + oy;
            face = face_c;
            tx = if cx { tx + dtx } else { tx };
            ty = if cy { ty + dty } else { ty };
        }
        if s_b >= s1 {
            break;
        }
        tz += dtz;
        idx += jz;
        s_a = s_b;
    }
    *visited += steps;
    (sum, w)
}

#[cfg(test)]
mod tests {
    use crate::render::excitation::Excitation;
    use crate::render::integrator::ChannelPass;
    use crate::rng::SampleStream;

    /// Two dyes in spheres and a box with gaps between them (absent bricks), in a sheet of
    /// `profile` from `from`, at concentration × `scale`.
    fn two_dye_block(profile: &str, from: &str, scale: f64, side: &str) -> crate::scene::Scene {
        crate::scene::from_test_json(&serde_json::json!({
            "version": 1,
            "specimen": { "voxel_size_um": 0.5, "size_um": [40, 40, 16],
                "objects": [
                    { "type": "sphere", "center_um": [-9, 5, 0.3], "radius_um": 7,
                      "dye": "EGFP", "concentration_uM": 2.0 * scale },
                    { "type": "box", "center_um": [10, -8, -0.2], "size_um": [9, 7, 6],
                      "dye": "mCherry", "concentration_uM": 3.0 * scale },
                    { "type": "sphere", "center_um": [12, 12, 1], "radius_um": 3,
                      "dye": "EGFP", "concentration_uM": 1.0 * scale }]},
            "sheet": { "profile": profile, "thickness_um": 3.0, "from": from },
            "objective": { "na": 0.85, "immersion_index": 1.33, "magnification": 10, "side": side,
                           "pixel_pitch_um": 6.5, "pixels": [64, 64] },
            "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
            "stack": { "z_um": [0.4] }, "sampling": { "samples_per_pixel": 1 }
        }))
    }

    #[test]
    fn layer_walk_over_the_slab_equals_the_dda_over_the_bricks_ray_by_ray() {
        use crate::render::field::Layout;
        // thin bins (µM) and thick ones (mM, where the exact exponentials run); uniform and
        // Gaussian sheets; both propagation directions and both camera sides
        let cases = [
            ("uniform", "-x", 1.0, "+z"),
            ("uniform", "+x", 1000.0, "-z"),
            ("gaussian", "+x", 1.0, "-z"),
            ("gaussian", "-x", 1000.0, "+z"),
        ];
        for (profile, from, scale, side) in cases {
            let sc = &two_dye_block(profile, from, scale, side);
            let ch = &sc.channels[0];
            let eb = Excitation::compute_with(sc, ch, 0.4, Some(Layout::Bricks));
            let es = Excitation::compute_with(sc, ch, 0.4, Some(Layout::Slab));
            assert_eq!(eb.field.layout(), Layout::Bricks);
            assert_eq!(es.field.layout(), Layout::Slab);
            let rel = (eb.emitted_total() / es.emitted_total() - 1.0).abs();
            assert!(rel < 1e-12, "{profile} {from}: emitted {rel:e}");
            let pb = ChannelPass::new(sc, ch, &eb, 0.4);
            let ps = ChannelPass::new(sc, ch, &es, 0.4);
            let (mut vb, mut vs) = (0u64, 0u64);
            let (mut nonzero, mut worst) = (0, 0.0f64);
            for i in 0..20_000u64 {
                let (col, row) = ((i % 64) as u32, ((i / 64) % 64) as u32);
                let a = pb.sample(col, row, &mut SampleStream::new(i, 7), &mut vb);
                let b = ps.sample(col, row, &mut SampleStream::new(i, 7), &mut vs);
                assert_eq!(a.bin, b.bin);
                let scale = a.pixel.abs().max(b.pixel.abs()).max(a.unfiltered.abs());
                if scale > 0.0 {
                    nonzero += 1;
                    worst = worst.max((a.unfiltered - b.unfiltered).abs() / scale);
                }
            }
            assert!(
                nonzero > 2000,
                "{profile} {from}: {nonzero} samples hit the dyes"
            );
            assert!(
                worst < 1e-11,
                "{profile} {from} {scale}: worst relative {worst:e}"
            );
        }
    }
}
