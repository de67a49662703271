//! Check C16 of docs/physics.md §12: index steps inside the block (§24). A scattering slab
//! given as a box object of index 1.4 in a clear block of index 1, index-matched faces, its
//! total reflectance and transmittance from the renderer's pass against `lsfm slab`'s
//! kernel for the same slab in air; and a clear slab of index 1.5 against eq. (139).

use super::checks::{prepare, row, CheckResult, Effort};
use super::slab::simulate;
use crate::physics::transport::fresnel::reflectance;
use crate::physics::transport::slab::{Slab, SlabParams};
use crate::physics::transport::tally::Fraction;
use crate::render::excitation::Excitation;
use crate::render::scatter::scatter;
use crate::render::scatter::walk::{LegOptics, MediumOptics, Walker};
use crate::render::Control;
use crate::rng::SampleStream;
use glam::DVec3;
use serde_json::{json, Value};

/// A 10 µm slab (a box object of index `n`, albedo a, optical thickness b, g) across an
/// 800 µm block of index 1, 10 µm of clear background before and after it along the sheet,
/// under a uniform 2 µm sheet at normal incidence (a 2 µm dyed box far out in a corner, as
/// a job needs a dye); `photons` sheet photons.
fn slab_job(a: f64, b: f64, g: f64, n: f64, photons: u64) -> Value {
    let mu_t = b / 10.0;
    json!({
        "version": 1, "name": "c16",
        "specimen": { "voxel_size_um": 2.0, "size_um": [30, 800, 800],
            "medium": { "refractive_index": 1.0 },
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 800, 800],
                          "dye": "EGFP", "concentration_uM": 0.0,
                          "medium": { "refractive_index": n, "scattering_per_um": a * mu_t,
                                      "absorption_per_um": (1.0 - a) * mu_t, "anisotropy": g } },
                        { "type": "box", "center_um": [10, 390, 390], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }] },
        "sheet": { "profile": "uniform", "thickness_um": 2.0, "height_um": 2.0 },
        "objective": { "na": 0.5, "immersion_index": 1.0, "magnification": 10,
                       "pixel_pitch_um": 10.0, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e10 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1, "scattering_photons": photons }
    })
}

/// The transmitted fraction of a clear 10 µm slab of index 1.5 in a clear block of index 1
/// at normal incidence, walked by the pass's walker, `photons` photons: its value and
/// standard error (each photon leaves whole, so a binomial fraction).
fn clear_slab(photons: u64) -> (f64, f64) {
    let doc = json!({
        "version": 1, "name": "c16-clear",
        "specimen": { "voxel_size_um": 1.0, "size_um": [30, 40, 40],
            "medium": { "refractive_index": 1.0 },
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 40, 40],
                          "dye": "EGFP", "concentration_uM": 0.0,
                          "medium": { "refractive_index": 1.5 } },
                        { "type": "box", "center_um": [10, 18, 18], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }] },
        "sheet": { "profile": "uniform", "thickness_um": 2.0 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 10.0, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e10 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    });
    let p = prepare(&doc);
    let s = &p.scene;
    let steps = s.refractive_indices();
    let media = [MediumOptics::default()];
    let op = LegOptics {
        mu_a: 0.0,
        mu_s: 0.0,
        g: 0.0,
        sigma_per_um: &[0.0],
        media: &media,
    };
    let mut walker = Walker::new(&s.grid, &[]).with_steps(steps.as_deref());
    let mut through = 0;
    for i in 0..photons {
        let mut st = SampleStream::new(16, i);
        let fate = walker.walk(
            &op,
            DVec3::new(s.grid.origin_um[0], 0.3, -0.2),
            DVec3::X,
            1.0,
            &|_| 1.0,
            &mut st,
            &mut Vec::new(),
            &mut Vec::new(),
        );
        // clear: a photon leaves whole, through one face or the other
        through += u64::from(fate.escaped[1] > 0.5);
    }
    let f = Fraction::of_count(through, photons);
    (f.value, f.standard_error)
}

pub fn check_steps(e: Effort) -> Vec<CheckResult> {
    let photons = if e.seeds >= 16 { 1_000_000 } else { 100_000 };
    let mut rows = Vec::new();
    let (a, b, g, n) = (0.9, 2.0, 0.75, 1.4);
    let p = prepare(&slab_job(a, b, g, n, photons));
    let s = &p.scene;
    let exc = Excitation::compute(s, &s.channels[0], s.sections_z[0]);
    let budget = scatter(s, 0, 0, &exc, &Control::default())
        .unwrap_or_else(|e| panic!("check C16's pass: {e}"))
        .budget;
    let kernel = Slab::new(SlabParams::in_air(a, b, g, n))
        .map(|k| simulate(&k, photons, 16).fractions())
        .unwrap_or_else(|e| panic!("check C16's slab: {e}"));
    let inj = budget.injected.sum;
    let lateral = budget.escaped[2..].iter().map(|t| t.sum).sum::<f64>() / inj;
    for (what, t, want) in [
        ("R", &budget.escaped[0], kernel.reflectance),
        ("T", &budget.escaped[1], kernel.transmittance),
    ] {
        let se = t.standard_error(budget.photons) / inj;
        let both = (se * se + want.standard_error * want.standard_error).sqrt();
        rows.push(row(
            &format!("16 index steps: slab {what}, a {a} b {b} g {g}, box of n {n} in n 1"),
            want.value,
            t.sum / inj,
            (4.0 * both + lateral) / want.value,
            format!(
                "{photons} sheet photons against `lsfm slab`'s kernel (as many photons, the \
                 slab in air); tolerance 4 combined SE plus the lateral share {lateral:.1e}"
            ),
        ));
    }
    let (t, se) = clear_slab(photons);
    let r = reflectance(1.0, 1.5, 1.0);
    let want = (1.0 - r) / (1.0 + r);
    rows.push(row(
        "16 index steps: clear slab of n 1.5 in n 1, T = (1 − R)/(1 + R)",
        want,
        t,
        4.0 * se.max(1e-6) / want,
        format!("eq. (139), {photons} photons; tolerance 4 SE (± {se:.1e})"),
    ));
    rows
}
