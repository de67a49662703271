//! The voxel walks: a ray through the sheet's support and past it, voxel by voxel and with
//! no step size, so that the integrator's per-voxel closed forms (docs/physics.md §10, step 3)
//! sum to the exact integral over piecewise-constant voxels.
//!
//! - [`dda`]: `Dda`, the state of a 3-D DDA (Amanatides & Woo) that crosses a run
//!   of absent bricks in one step, and [`VoxelWalk`], the walk over the grid past the sheet;
//! - [`sheet`]: the two walks through the sheet's field, `walk_layers` over the dense
//!   slab (z layer by z layer, no DDA state) and `walk_sheet` over the bricks (the DDA),
//!   both handing each piece to the integrator's `SheetPieces::add`;
//! - `clip_slab`, a ray's parameter range inside one axis's slab.

pub mod dda;
pub mod sheet;

pub use dda::{Segment, VoxelWalk};
pub(super) use sheet::{walk_layers, walk_sheet, SheetRay};

/// The lesser of two numbers that are not NaN (one comparison, where `f64::min` also
/// sorts out NaNs).
#[inline(always)]
pub(super) fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The greater of two numbers that are not NaN.
#[inline(always)]
pub(super) fn greater(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Intersects the parameter range `s` with the slab lo ≤ o + s·d ≤ hi of one axis
/// (`inv` = 1/d; a ray parallel to the slab keeps `s` inside it and is empty outside).
/// An empty result has s.0 ≥ s.1.
#[inline]
pub(super) fn clip_slab(o: f64, inv: f64, lo: f64, hi: f64, s: (f64, f64)) -> (f64, f64) {
    if inv.is_infinite() {
        return if o < lo || o > hi {
            (f64::INFINITY, f64::NEG_INFINITY)
        } else {
            s
        };
    }
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    // a finite `inv` makes both finite (no NaN for `f64::max`'s extra care to sort out)
    let (a, b) = (lesser(a, b), greater(a, b));
    (greater(s.0, a), lesser(s.1, b))
}
