//! Objects that reach past the block's faces: where an object's box lies against the block,
//! and the warnings that say so. The block crops every object (voxels exist only inside
//! it); a warning makes that visible where a cropped or wholly outside object would
//! otherwise go unnoticed (`lsfm check`, summary.json, specimen.json, the service's job
//! status).

/// Where an object's bounding box lies against the block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Crop {
    /// Wholly inside: nothing is cropped.
    Inside,
    /// Partly outside: cut at the block's faces.
    Partly,
    /// Wholly outside: nothing of it is in the specimen.
    Outside,
}

/// How far past a face a box may reach before it counts as cropped, relative to the block's
/// size (rounding of a box given as the block itself, or placed flush with a face).
const SLACK: f64 = 1e-9;

/// Where the box [lo, hi] lies against the block [origin, max].
pub fn classify(lo: [f64; 3], hi: [f64; 3], block: [[f64; 3]; 2]) -> Crop {
    let [b0, b1] = block;
    let slack = |k: usize| SLACK * (b1[k] - b0[k]).abs().max(1.0);
    if (0..3).any(|k| hi[k] <= b0[k] + slack(k) || lo[k] >= b1[k] - slack(k)) {
        return Crop::Outside;
    }
    if (0..3).all(|k| lo[k] >= b0[k] - slack(k) && hi[k] <= b1[k] + slack(k)) {
        Crop::Inside
    } else {
        Crop::Partly
    }
}

/// The warning for object `path` (of `what`, e.g. "mesh") placed as `crop`, if any.
pub fn warning(path: &str, what: &str, crop: Crop) -> Option<String> {
    match crop {
        Crop::Inside => None,
        Crop::Partly => Some(format!(
            "{path}: the {what} reaches past the block's faces and is cropped there"
        )),
        Crop::Outside => Some(format!(
            "{path}: the {what} lies wholly outside the block and adds nothing to the specimen"
        )),
    }
}

/// The warning for a population at `path` (neurons, beads) of which `partly` members are
/// cropped and `outside` lie wholly outside, of `total`.
pub fn population_warning(
    path: &str,
    what: &str,
    total: usize,
    partly: usize,
    outside: usize,
) -> Option<String> {
    match (partly, outside) {
        (0, 0) => None,
        _ => Some(format!(
            "{path}: of {total} {what}, {partly} reach past the block's faces and are cropped, {outside} lie wholly outside the block"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_inside_flush_across_and_outside_the_block() {
        let block = [[-10.0; 3], [10.0; 3]];
        assert_eq!(classify([-10.0; 3], [10.0; 3], block), Crop::Inside);
        assert_eq!(classify([-1.0; 3], [1.0; 3], block), Crop::Inside);
        assert_eq!(classify([5.0; 3], [15.0; 3], block), Crop::Partly);
        assert_eq!(classify([10.0, 0.0, 0.0], [12.0; 3], block), Crop::Outside);
        assert_eq!(classify([-30.0; 3], [-20.0; 3], block), Crop::Outside);
    }
}
