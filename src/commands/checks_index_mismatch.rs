//! Check C14 of docs/physics.md §12: the Gibson–Lanni aberration of a refractive-index
//! mismatch (§21). The axial focal shift against its small-aperture ratio n_s/n_i and its
//! high-NA bracket (eq. (104)), the matched limit against §16's table, and the collection
//! efficiency in every plane of aberrated tables.

use super::checks::{row, CheckResult, Effort};
use crate::physics::index_mismatch::IndexMismatch;
use crate::physics::psf::{PsfModel, PsfTable};
use crate::physics::psf_depth::{brightest_focus, marginal_ratio, DepthPsf};

/// A water-dipping objective of aperture `na` looking into a medium of index 1.45, with
/// the design's coverslip thicker by `extra_glass_um`.
fn dipping(na: f64, n_specimen: f64, extra_glass_um: f64) -> IndexMismatch {
    IndexMismatch {
        na,
        n_specimen,
        n_immersion: 1.33,
        n_immersion_design: 1.33,
        working_distance_um: 150.0,
        n_coverslip: 1.52,
        t_coverslip_um: 170.0 + extra_glass_um,
        n_coverslip_design: 1.52,
        t_coverslip_design_um: 170.0,
    }
}

pub fn check_index_mismatch(_e: Effort) -> Vec<CheckResult> {
    let mut rows = Vec::new();
    let k = 2.0 * std::f64::consts::PI * 1.33 / 0.52;
    let paraxial = 1.45 / 1.33;
    // the small-aperture focal shift: d / d_f* → n_s / n_i
    let m = dipping(0.2, 1.45, 0.0);
    let ratio = 100.0 / brightest_focus(PsfModel::Scalar, &m, 100.0, k);
    rows.push(row(
        "14 focal shift d/d_f, NA 0.2, water into n 1.45",
        paraxial,
        ratio,
        0.004 / paraxial,
        format!(
            "paraxial n_s/n_i; the marginal ray's {:.4}; depth 100 µm, 520 nm",
            marginal_ratio(&m)
        ),
    ));
    // at NA 0.8 between the paraxial and the marginal ratio
    let m = dipping(0.8, 1.45, 0.0);
    let ratio = 50.0 / brightest_focus(PsfModel::Vectorial, &m, 50.0, k);
    let marginal = marginal_ratio(&m);
    let mid = 0.5 * (paraxial + marginal);
    rows.push(row(
        "14 focal shift d/d_f, NA 0.8 (vectorial), within paraxial–marginal",
        mid,
        ratio,
        (0.5 * (marginal - paraxial) + 0.004) / mid,
        format!("paraxial {paraxial:.4}, marginal tan θ_i / tan θ_s {marginal:.4}; depth 50 µm"),
    ));
    // the matched limit: the design itself is §16's table
    let m = dipping(0.8, 1.33, 0.0);
    let plan = DepthPsf::plan(PsfModel::Vectorial, m, (5.0, 15.0), (k, k), 20.0);
    let t = DepthPsf::build(PsfModel::Vectorial, m, plan, 0.0, 1.0);
    let matched = PsfTable::build(PsfModel::Vectorial, m.sin_alpha(), 20.0);
    let peak = matched.density(0.0, 0.0);
    let worst = [
        (0.0, 0.0),
        (1.7, 0.0),
        (3.3, -7.1),
        (3.3, 7.1),
        (12.0, -18.0),
    ]
    .iter()
    .map(|&(a, b)| (t.density(a, b, 9.0, k) - matched.density(a, b)).abs() / peak)
    .fold(0.0, f64::max);
    rows.push(row(
        "14 matched design vs the index-matched table (max deviation / peak)",
        0.0,
        worst,
        1e-9,
        "NA 0.8 water, vectorial; 5 points (a, b) either side of focus".into(),
    ));
    // energy: every plane of aberrated tables holds the collection efficiency
    let m = dipping(0.8, 1.45, 2.0);
    let plan = DepthPsf::plan(PsfModel::Scalar, m, (0.0, 20.0), (k, k), 20.0);
    let t = DepthPsf::build(PsfModel::Scalar, m, plan, 0.0, 1.0);
    rows.push(row(
        "14 aberrated plane energy / collection efficiency",
        1.0,
        1.0 - t.truncated,
        0.01,
        format!(
            "the smallest over {} tables' planes (depths 0–20 µm into n 1.45, coverslip 2 µm too thick)",
            plan.depth.n * plan.k.n
        ),
    ));
    rows
}
