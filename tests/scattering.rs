//! Multiple scattering in the renderer (docs/physics.md §19): the walk of the renderer's
//! pass against the adding-doubling slab table, the ballistic layer against the
//! Beer–Lambert render, the layers adding up to the channel, a weakly scattering medium
//! against a clear one, and the refusals.
//!
//! Tolerances: a Monte Carlo total within 4 of its standard errors (estimated from the
//! photons' own spread, docs/physics.md, eq. (92)); deterministic comparisons exact or
//! within f32 rounding.

use crate::common::{exr_channel, minimal_job, reference_dir, render_fresh, set, sole_issue};
use lsfm::render::excitation::Excitation;
use lsfm::render::scatter::{scatter, walk::FACES};
use lsfm::render::Control;
use lsfm::spec::Limits;
use serde_json::{json, Value};

/// A bead-and-sphere block like scenes/gfp-beads.json, one section, a scattering medium.
fn beads(medium: Value) -> Value {
    json!({
        "version": 1,
        "name": "scattering-beads",
        "seed": 7,
        "specimen": {
            "voxel_size_um": 0.5,
            "size_um": [60, 60, 40],
            "medium": medium,
            "objects": [
                { "type": "beads", "count": 200, "radius_um": 0.1, "dye": "EGFP",
                  "concentration_uM": 100.0, "seed": 3 },
                { "type": "sphere", "center_um": [10, -5, 0], "radius_um": 5,
                  "dye": "EGFP", "concentration_uM": 2.0 }
            ]
        },
        "sheet": { "profile": "gaussian", "thickness_um": 3.0 },
        "objective": { "na": 0.5, "immersion_index": 1.33, "magnification": 20,
                       "pixel_pitch_um": 6.5, "pixels": [96, 96] },
        "channels": [ { "name": "GFP", "excitation_nm": 488, "photons": 1e12,
                        "filter": { "bandpass_nm": [525, 50] } } ],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 4, "scattering_photons": 20000 }
    })
}

fn sum(v: &[f32]) -> f64 {
    v.iter().map(|&x| x as f64).sum()
}

#[test]
fn the_ballistic_layer_is_the_beer_lambert_render_and_the_layers_add_up() {
    let medium = json!({ "scattering_per_um": 0.02, "anisotropy": 0.9 });
    let (with, dir) = render_fresh(&beads(medium.clone()), "scatter-on");
    let mut off = medium;
    off["multiple_scattering"] = json!(false);
    let (without, dir_off) = render_fresh(&beads(off), "scatter-off");
    // the camera pass is the same with and without: its image is the ballistic layer, bit
    // for bit, and the extinction-only job writes no scattering layers or block
    let ballistic = exr_channel(&dir, 0, "GFP.ballistic");
    assert_eq!(ballistic, exr_channel(&dir_off, 0, "GFP"));
    assert!(without["sections"][0]["channels"][0]
        .get("scattering")
        .is_none());
    let img = exr_channel(&dir, 0, "GFP");
    let ex = exr_channel(&dir, 0, "GFP.scattered_excitation");
    let em = exr_channel(&dir, 0, "GFP.scattered_emission");
    for i in 0..img.len() {
        let parts = ballistic[i] as f64 + ex[i] as f64 + em[i] as f64;
        assert!(
            (img[i] as f64 - parts).abs() <= 1e-6 * img[i].abs() as f64 + 1e-6,
            "pixel {i}: {} vs {parts}",
            img[i]
        );
    }
    // a medium of optical depth 1.2 across the block scatters most of the sheet: both
    // scattered images carry light, and the report's split matches the layers
    let sc = &with["sections"][0]["channels"][0]["scattering"];
    let d = &sc["detected_photoelectrons"];
    for (key, layer) in [
        ("ballistic", &ballistic),
        ("scattered_excitation", &ex),
        ("scattered_emission", &em),
    ] {
        let v = d[key].as_f64().unwrap();
        assert!(v > 0.0, "{key}: {v}");
        assert!(
            (v / sum(layer) - 1.0).abs() < 1e-5,
            "{key}: {v} vs {}",
            sum(layer)
        );
    }
    // every sheet photon accounted for: injected = absorbed + escaped within 4 SE
    let b = &sc["sheet_photons"];
    let u = &b["unaccounted"];
    assert!(
        u["photons"].as_f64().unwrap().abs() <= 4.0 * u["standard_error"].as_f64().unwrap(),
        "{b:#}"
    );
    assert_eq!(sc["sheet_photons_traced"], 20000);
    assert_eq!(b["escaped"].as_object().unwrap().len(), FACES.len());
}

#[test]
fn a_swept_bessel_sheet_scatters_and_its_photons_are_accounted_for() {
    // docs/physics.md §19.1, eqs. (105)–(106): the launch of a Bessel sheet swept ±8°; the
    // ballistic layer is still the extinction-only render, the layers add up, both
    // scattered layers carry light, and the sheet photons' budget balances within 4 SE
    let mut job = beads(json!({ "scattering_per_um": 0.02, "anisotropy": 0.9 }));
    job["sheet"] = json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3,
                           "pivot_deg": 8.0 });
    let (with, dir) = render_fresh(&job, "scatter-bessel-pivot");
    let mut off = job.clone();
    off["specimen"]["medium"]["multiple_scattering"] = json!(false);
    let (_, dir_off) = render_fresh(&off, "scatter-bessel-pivot-off");
    let ballistic = exr_channel(&dir, 0, "GFP.ballistic");
    assert_eq!(ballistic, exr_channel(&dir_off, 0, "GFP"));
    let img = exr_channel(&dir, 0, "GFP");
    let ex = exr_channel(&dir, 0, "GFP.scattered_excitation");
    let em = exr_channel(&dir, 0, "GFP.scattered_emission");
    assert!(sum(&ex) > 0.0 && sum(&em) > 0.0);
    for i in 0..img.len() {
        let parts = ballistic[i] as f64 + ex[i] as f64 + em[i] as f64;
        assert!(
            (img[i] as f64 - parts).abs() <= 1e-6 * img[i].abs() as f64 + 1e-6,
            "pixel {i}: {} vs {parts}",
            img[i]
        );
    }
    let b = &with["sections"][0]["channels"][0]["scattering"]["sheet_photons"];
    let u = &b["unaccounted"];
    assert!(
        u["photons"].as_f64().unwrap().abs() <= 4.0 * u["standard_error"].as_f64().unwrap(),
        "{b:#}"
    );
}

#[test]
fn a_weakly_scattering_medium_renders_as_a_clear_one() {
    // μ_s = 10⁻⁶/µm over a 60 µm block: the scattered light is about μ_s L ≈ 6 × 10⁻⁵ of
    // the ballistic, and the ballistic image differs from the clear medium's by the same
    let (weak, dir) = render_fresh(
        &beads(json!({ "scattering_per_um": 1e-6, "anisotropy": 0.9 })),
        "scatter-weak",
    );
    let (_, dir_clear) = render_fresh(&beads(json!({})), "scatter-clear");
    let clear = exr_channel(&dir_clear, 0, "GFP");
    let total = exr_channel(&dir, 0, "GFP");
    let rel = (sum(&total) / sum(&clear) - 1.0).abs();
    assert!(rel < 1e-3, "weak vs clear: {rel}");
    let d = &weak["sections"][0]["channels"][0]["scattering"]["detected_photoelectrons"];
    let scattered =
        d["scattered_excitation"].as_f64().unwrap() + d["scattered_emission"].as_f64().unwrap();
    assert!(
        scattered < 1e-3 * sum(&clear),
        "scattered {scattered} of {}",
        sum(&clear)
    );
}

#[test]
fn a_diffraction_psf_moves_the_scattered_light_without_adding_or_removing_any() {
    // eq. (90b): the PSF's offsets are hashed apart from the photons' streams, so with a
    // sensor wide enough to catch every estimate either way (208 µm against a 60 µm block,
    // its defocus discs and the table's 20 λ/NA rim) the scattered layers' totals are the
    // geometric job's up to the rounding of each pixel to f32 (at most 2⁻²⁴ of the total),
    // while the images differ
    let job = |psf: &str| {
        let mut j = beads(json!({ "scattering_per_um": 0.02, "anisotropy": 0.9 }));
        j["objective"]["magnification"] = json!(5);
        j["objective"]["pixels"] = json!([160, 160]);
        j["objective"]["psf"] = json!(psf);
        j["sampling"]["samples_per_pixel"] = json!(1);
        j
    };
    let (geo, dir_geo) = render_fresh(&job("geometric"), "scatter-psf-geometric");
    let (psf, dir_psf) = render_fresh(&job("scalar"), "scatter-psf-scalar");
    let detected = |s: &Value, key: &str| {
        s["sections"][0]["channels"][0]["scattering"]["detected_photoelectrons"][key]
            .as_f64()
            .unwrap()
    };
    for (key, layer) in [
        ("scattered_excitation", "GFP.scattered_excitation"),
        ("scattered_emission", "GFP.scattered_emission"),
    ] {
        let (a, b) = (detected(&geo, key), detected(&psf, key));
        assert!(a > 0.0 && (b / a - 1.0).abs() < 1e-7, "{key}: {b} vs {a}");
        assert_ne!(
            exr_channel(&dir_geo, 0, layer),
            exr_channel(&dir_psf, 0, layer),
            "{layer}: the PSF moved nothing"
        );
    }
}

/// The reference table's rows of index-matched slabs (n = 1, against air on both sides):
/// albedo, optical thickness, g, R_total, T_total.
fn matched_rows() -> Vec<[f64; 5]> {
    slab_rows()
        .into_iter()
        .filter(|r| r[3] == 1.0)
        .map(|r| [r[0], r[1], r[2], r[4], r[5]])
        .collect()
}

/// Every row of the reference table: albedo, optical thickness, g, n_slab, R_total,
/// T_total.
fn slab_rows() -> Vec<[f64; 6]> {
    let path = reference_dir().join("transport").join("slab-rt.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::trim)
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let c = [
        "albedo",
        "optical_thickness",
        "g",
        "n_slab",
        "R_total",
        "T_total",
    ]
    .map(col);
    lines
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|x| x.trim().parse().expect("number"))
                .collect();
            [v[c[0]], v[c[1]], v[c[2]], v[c[3]], v[c[4]], v[c[5]]]
        })
        .collect()
}

/// A slab's total reflectance and transmittance from the pass's budget, with their
/// standard errors, and the share that left sideways: the light through −x and +x over
/// what was injected, times `t0`, the part of the sheet the entry face let in (R also
/// gains the 1 − t0 it reflected).
struct SlabRt {
    r: f64,
    r_se: f64,
    t: f64,
    t_se: f64,
    lateral: f64,
}

impl SlabRt {
    fn of(budget: &lsfm::render::scatter::Budget, t0: f64) -> Self {
        let n = budget.photons;
        let inj = budget.injected.sum;
        let frac =
            |t: &lsfm::render::scatter::Total| (t.sum / inj * t0, t.standard_error(n) / inj * t0);
        let (r_out, r_se) = frac(&budget.escaped[0]);
        let (t, t_se) = frac(&budget.escaped[1]);
        let lateral = budget.escaped[2..].iter().map(|e| e.sum).sum::<f64>() / inj;
        SlabRt {
            r: r_out + (1.0 - t0),
            r_se,
            t,
            t_se,
            lateral,
        }
    }

    /// How far R and T are from the table's, in their tolerances (4 SE plus the lateral
    /// share, which biases them by at most that), the larger of the two.
    fn misses(&self, r_ref: f64, t_ref: f64) -> f64 {
        let (tol_r, tol_t) = (
            4.0 * self.r_se + self.lateral,
            4.0 * self.t_se + self.lateral,
        );
        ((self.r - r_ref).abs() / tol_r).max((self.t - t_ref).abs() / tol_t)
    }

    /// Asserts R and T within their tolerances of the table's, and little light sideways.
    fn assert_matches(&self, row: &str, r_ref: f64, t_ref: f64) {
        assert!(
            self.lateral < 2e-3,
            "{row}: {} escaped sideways",
            self.lateral
        );
        assert!(
            self.misses(r_ref, t_ref) <= 1.0,
            "{row}: R {} ± {} vs {r_ref}, T {} ± {} vs {t_ref}",
            self.r,
            self.r_se,
            self.t,
            self.t_se
        );
    }
}

/// The renderer's scattering pass on a slab 10 µm thick along the sheet and 800 µm
/// across, of index `n`, given as a box object with its own medium in the middle of a
/// clear block of index 1 (10 µm of it before and after the slab), the block's faces
/// index-matched to the immersion's 1: only the slab's own faces refract
/// (docs/physics.md §24). Its budget.
fn stepped_slab_budget(albedo: f64, b: f64, g: f64, n: f64) -> lsfm::render::scatter::Budget {
    let mu_t = b / 10.0;
    let mut job = minimal_job();
    set(
        &mut job,
        "/specimen",
        json!({
            "voxel_size_um": 2.0, "size_um": [30, 800, 800],
            "medium": { "refractive_index": 1.0 },
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [10, 800, 800],
                          "dye": "EGFP", "concentration_uM": 0.0,
                          "medium": { "refractive_index": n, "scattering_per_um": albedo * mu_t,
                                      "absorption_per_um": (1.0 - albedo) * mu_t,
                                      "anisotropy": g } },
                        { "type": "box", "center_um": [10, 390, 390], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }]
        }),
    );
    set(
        &mut job,
        "/sheet",
        json!({ "profile": "uniform", "thickness_um": 2.0, "height_um": 2.0 }),
    );
    set(&mut job, "/objective/immersion_index", json!(1.0));
    set(&mut job, "/sampling/scattering_photons", json!(200_000));
    let p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined("."),
    )
    .expect("valid job");
    let scene = &p.scene;
    assert!(scene.has_index_steps() && scene.faces.is_none());
    let exc = Excitation::compute(scene, &scene.channels[0], scene.sections_z[0]);
    scatter(scene, 0, 0, &exc, &Control::default())
        .expect("renders")
        .budget
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs LSFM_REFERENCE_DIR (the reference data set) at build time"
)]
fn through_index_steps_inside_the_block_the_walk_reflects_and_transmits_as_the_slab_table() {
    // the table's slabs of n 1.33–1.5 in air, now an object of that index in a clear block
    // of index 1: the sheet meets the slab's first face at normal incidence, the walk
    // reflects or refracts there and at every later crossing of its faces (eq. (138)), and
    // what leaves through −x and +x is the slab's total reflectance (specular included)
    // and transmittance, within 4 SE plus the lateral share
    let rows: Vec<[f64; 6]> = slab_rows().into_iter().filter(|r| r[3] != 1.0).collect();
    assert!(rows.len() >= 4, "mismatched rows: {rows:?}");
    for [albedo, b, g, n_slab, r_ref, t_ref] in rows {
        let budget = stepped_slab_budget(albedo, b, g, n_slab);
        let rt = SlabRt::of(&budget, 1.0);
        let row = format!("albedo {albedo}, b {b}, g {g}, n {n_slab}");
        eprintln!(
            "{row}: R {:.5} ± {:.5} (table {r_ref}), T {:.5} ± {:.5} (table {t_ref}), lateral {:.1e}",
            rt.r, rt.r_se, rt.t, rt.t_se, rt.lateral
        );
        rt.assert_matches(&row, r_ref, t_ref);
    }
}

/// The renderer's scattering pass on a block 10 µm thick along the sheet, 80 times wider
/// across it, of index `n` in air with the faces `boundaries`: its budget.
fn slab_budget(
    albedo: f64,
    b: f64,
    g: f64,
    n: f64,
    boundaries: &str,
) -> lsfm::render::scatter::Budget {
    let mu_t = b / 10.0;
    let mut job = minimal_job();
    set(
        &mut job,
        "/specimen",
        json!({
            "voxel_size_um": 2.0, "size_um": [10, 800, 800], "boundaries": boundaries,
            "medium": { "refractive_index": n, "scattering_per_um": albedo * mu_t,
                        "absorption_per_um": (1.0 - albedo) * mu_t, "anisotropy": g },
            "objects": [{ "type": "box", "center_um": [0, 390, 390], "size_um": [2, 2, 2],
                          "dye": "EGFP", "concentration_uM": 1.0 }]
        }),
    );
    set(
        &mut job,
        "/sheet",
        json!({ "profile": "uniform", "thickness_um": 2.0, "height_um": 2.0 }),
    );
    set(&mut job, "/objective/immersion_index", json!(1.0));
    set(&mut job, "/sampling/scattering_photons", json!(200_000));
    let p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined("."),
    )
    .expect("valid job");
    let scene = &p.scene;
    let exc = Excitation::compute(scene, &scene.channels[0], scene.sections_z[0]);
    scatter(scene, 0, 0, &exc, &Control::default())
        .expect("renders")
        .budget
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs LSFM_REFERENCE_DIR (the reference data set) at build time"
)]
fn through_fresnel_faces_the_renderers_walk_reflects_and_transmits_as_the_slab_table() {
    // the table's slabs of n 1.33–1.5 in air: with specimen.boundaries "fresnel" the sheet
    // enters through its face (1 − R₀ of it, eq. (120)) and the walk reflects at the faces
    // by Fresnel (eq. (123)), so R_total = R₀ + (1 − R₀) (out through −x) / injected and
    // T_total = (1 − R₀) (out through +x) / injected. The same slabs with index-matched
    // faces miss them by far more than the tolerance, so the comparison can fail
    let rows: Vec<[f64; 6]> = slab_rows().into_iter().filter(|r| r[3] != 1.0).collect();
    assert!(rows.len() >= 4, "mismatched rows: {rows:?}");
    for [albedo, b, g, n_slab, r_ref, t_ref] in rows {
        let r0 = ((n_slab - 1.0) / (n_slab + 1.0)).powi(2);
        let row = format!("albedo {albedo}, b {b}, g {g}, n {n_slab}");
        let mut misses = 0.0f64;
        for boundaries in ["fresnel", "index_matched"] {
            let budget = slab_budget(albedo, b, g, n_slab, boundaries);
            let t0 = if boundaries == "fresnel" {
                1.0 - r0
            } else {
                1.0
            };
            let rt = SlabRt::of(&budget, t0);
            if boundaries == "fresnel" {
                rt.assert_matches(&row, r_ref, t_ref);
            } else {
                misses = misses.max(rt.misses(r_ref, t_ref));
            }
        }
        assert!(
            misses > 2.0,
            "{row}: index-matched faces are within {misses} tolerances"
        );
    }
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs LSFM_REFERENCE_DIR (the reference data set) at build time"
)]
fn the_renderers_walk_reflects_and_transmits_as_the_slab_table() {
    // a block 10 µm thick along the sheet, 80 times wider across it: the sheet enters at
    // normal incidence, and what leaves through −x and +x is the slab's total reflectance
    // and transmittance (lateral escapes, bounded below, bias them by at most their share)
    let rows = matched_rows();
    assert!(rows.len() >= 4, "matched rows: {rows:?}");
    for [albedo, b, g, r_ref, t_ref] in rows {
        let budget = slab_budget(albedo, b, g, 1.0, "index_matched");
        SlabRt::of(&budget, 1.0).assert_matches(
            &format!("albedo {albedo}, b {b}, g {g}"),
            r_ref,
            t_ref,
        );
    }
}

#[test]
fn scattering_inputs_out_of_range_are_refused_with_path_range_and_value() {
    let base = beads(json!({ "scattering_per_um": 0.02 }));
    let mut j = base.clone();
    set(&mut j, "/specimen/medium/anisotropy", json!(1.0));
    sole_issue(&j, "specimen.medium.anisotropy", &["(−1, 1)", "got 1"]);
    let mut j = base.clone();
    set(&mut j, "/sampling/scattering_photons", json!(10));
    sole_issue(
        &j,
        "sampling.scattering_photons",
        &["1000–1000000000", "got 10"],
    );
    // a pivot and a Bessel sheet are traced like the others (docs/physics.md §19.1)
    let mut j = base.clone();
    set(&mut j, "/sheet/pivot_deg", json!(10.0));
    assert!(lsfm::spec::load(&j.to_string(), &Limits::default()).is_ok());
    set(
        &mut j,
        "/sheet",
        json!({ "profile": "bessel", "na_outer": 0.35, "na_inner": 0.3, "pivot_deg": 5.0 }),
    );
    assert!(lsfm::spec::load(&j.to_string(), &Limits::default()).is_ok());
    let mut j = base.clone();
    set(&mut j, "/specimen/medium/scattering_per_um", json!(10.0));
    sole_issue(
        &j,
        "specimen.medium.scattering_per_um",
        &["intractable", "1.640e4", "1e4"],
    );
    let mut j = base;
    set(&mut j, "/channels/0/name", json!("GFP.ballistic"));
    sole_issue(&j, "channels[0].name", &["reserved", "scattering"]);
}

#[test]
fn the_tissue_power_law_gives_mu_s_from_the_reduced_coefficient() {
    // μs′ = 0.002 (λ/500)^−1.2 /µm with g 0.9: μs = μs′/(1 − g) (docs/physics.md, eq. (9a))
    let mut job = beads(
        json!({ "scattering_per_um": { "a_per_um": 0.002, "b": 1.2 },
                               "anisotropy": 0.9 }),
    );
    set(&mut job, "/sampling/scattering_photons", json!(1000));
    let p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined("."),
    )
    .expect("valid job");
    let mu_s = &p.scene.medium.mu_s;
    for nm in [400.0, 500.0, 700.0] {
        let want = 0.002 * (nm / 500.0f64).powf(-1.2) / 0.1;
        assert!(
            (mu_s.at(nm) / want - 1.0).abs() < 1e-9,
            "{nm} nm: {} vs {want}",
            mu_s.at(nm)
        );
    }
    assert_eq!(p.scene.scattering_photons, Some(1000));
    let mut j = job.clone();
    set(&mut j, "/specimen/medium/scattering_per_um/b", json!(7.0));
    sole_issue(&j, "specimen.medium.scattering_per_um.b", &["0–5", "got 7"]);
    let mut j = job;
    set(
        &mut j,
        "/specimen/medium/absorption_per_um",
        json!({ "a_per_um": 0.1, "b": 1.0 }),
    );
    sole_issue(
        &j,
        "specimen.medium.absorption_per_um",
        &["power law", "scattering_per_um"],
    );
}

/// The scattering pass of `job`'s first section and channel on `threads` threads.
fn scattered_with_threads(job: &Value, threads: usize) -> lsfm::render::scatter::Scattered {
    let p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined("."),
    )
    .expect("valid job");
    let scene = &p.scene;
    let exc = Excitation::compute(scene, &scene.channels[0], scene.sections_z[0]);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(|| scatter(scene, 0, 0, &exc, &Control::default()).expect("renders"))
}

#[test]
fn an_object_medium_equal_to_the_background_renders_the_bytes_of_no_medium() {
    // docs/physics.md §23: a medium equal to the background's field by field is the
    // background, with multiple scattering as without: the section's bytes are those of
    // the job whose sphere carries no medium
    let medium = json!({ "scattering_per_um": 0.02, "absorption_per_um": 0.001,
                         "anisotropy": 0.9 });
    let plain = beads(medium.clone());
    let mut same = plain.clone();
    same["specimen"]["objects"][1]["medium"] = medium;
    let (_, a) = render_fresh(&plain, "mscat-plain");
    let (_, b) = render_fresh(&same, "mscat-same-medium");
    let bytes = |d: &std::path::Path| std::fs::read(d.join("section-0000.exr")).expect("exr");
    assert!(sum(&exr_channel(&a, 0, "GFP.scattered_emission")) > 0.0);
    assert!(bytes(&a) == bytes(&b), "the sections' bytes differ");
}

#[test]
#[cfg_attr(
    not(lsfm_reference_data),
    ignore = "needs LSFM_REFERENCE_DIR (the reference data set) at build time"
)]
fn the_walk_through_an_objects_medium_reflects_and_transmits_as_the_slab_table() {
    // the slab is a box of its own medium 10 µm thick across a clear, non-absorbing
    // background block 30 µm long: the sheet crosses 10 µm of background at normal
    // incidence, the slab, and 10 µm more, so what leaves through −x and +x is the slab's
    // total reflectance and transmittance (eqs. (129)–(130)); lateral escapes, bounded
    // below, bias them by at most their share
    let rows = matched_rows();
    assert!(rows.len() >= 4, "matched rows: {rows:?}");
    for [albedo, b, g, r_ref, t_ref] in rows {
        let mu_t = b / 10.0;
        let mut job = minimal_job();
        set(
            &mut job,
            "/specimen",
            json!({
                "voxel_size_um": 2.0, "size_um": [30, 800, 800],
                "medium": { "refractive_index": 1.0 },
                "objects": [
                    { "type": "box", "center_um": [0, 0, 0], "size_um": [10, 800, 800],
                      "dye": "EGFP", "concentration_uM": 0.0,
                      "medium": { "scattering_per_um": albedo * mu_t,
                                  "absorption_per_um": (1.0 - albedo) * mu_t, "anisotropy": g } },
                    { "type": "box", "center_um": [-14, 390, 390], "size_um": [2, 2, 2],
                      "dye": "EGFP", "concentration_uM": 1.0 }
                ]
            }),
        );
        set(
            &mut job,
            "/sheet",
            json!({ "profile": "uniform", "thickness_um": 2.0, "height_um": 2.0 }),
        );
        set(&mut job, "/objective/immersion_index", json!(1.0));
        set(&mut job, "/sampling/scattering_photons", json!(200_000));
        let budget = scattered_with_threads(&job, 2).budget;
        SlabRt::of(&budget, 1.0).assert_matches(
            &format!("albedo {albedo}, b {b}, g {g}"),
            r_ref,
            t_ref,
        );
    }
}

/// A block of scattering background with a box of a more scattering, absorbing medium
/// holding dye and a dye-free layer of a third medium, under a uniform sheet.
fn mixed_media_job() -> Value {
    let mut job = beads(
        json!({ "scattering_per_um": 0.01, "absorption_per_um": 0.001,
                                "anisotropy": 0.9 }),
    );
    job["sheet"] = json!({ "profile": "uniform", "thickness_um": 3.0 });
    job["specimen"]["objects"] = json!([
        { "type": "box", "center_um": [0, 0, 0], "size_um": [20, 20, 10],
          "dye": "EGFP", "concentration_uM": 5.0,
          "medium": { "scattering_per_um": 0.08, "absorption_per_um": 0.004, "anisotropy": 0.5 } },
        { "type": "layer", "z_um": 8.0, "thickness_um": 4.0, "dye": "EGFP", "concentration_uM": 0.0,
          "medium": { "scattering_per_um": 0.03, "absorption_per_um": 0.01, "anisotropy": 0.7 } },
        { "type": "sphere", "center_um": [15, -5, 0], "radius_um": 5,
          "dye": "EGFP", "concentration_uM": 2.0 }
    ]);
    job
}

#[test]
fn with_mixed_media_the_sheet_budget_balances_and_the_threads_change_no_byte() {
    // docs/physics.md §19.3 with the objects' own media: each photon's parts add up to its
    // weight (the uniform sheet: exactly, up to rounding), the unscattered legs' dye
    // absorption estimates the field's exactly computed one (eq. (18) through each voxel's
    // medium, within 4 SE), and 1 and 3 threads give the same images and budget
    let job = mixed_media_job();
    let one = scattered_with_threads(&job, 1);
    let three = scattered_with_threads(&job, 3);
    assert_eq!(one.excitation, three.excitation);
    assert_eq!(one.emission, three.emission);
    assert_eq!(one.budget, three.budget);
    let b = one.budget;
    let (n, inj) = (b.photons, b.injected.sum);
    assert!(b.dyes_scattered.sum > 0.0 && b.medium.sum > 0.0, "{b:?}");
    assert!(one.emission.iter().sum::<f64>() > 0.0 && one.excitation.iter().sum::<f64>() > 0.0);
    assert!(
        b.unaccounted.sum.abs() < 1e-9 * inj,
        "unaccounted {:?} of {inj}",
        b.unaccounted
    );
    let p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined("."),
    )
    .expect("valid job");
    let scene = &p.scene;
    assert!(scene.grid.has_media());
    let exc = Excitation::compute(scene, &scene.channels[0], scene.sections_z[0]);
    let phi = scene.dyes[0].phi;
    let (mc, se) = (
        b.dyes_ballistic.sum * phi,
        b.dyes_ballistic.standard_error(n) * phi,
    );
    let exact = exc.emitted_total();
    assert!(
        (mc - exact).abs() <= 4.0 * se && se < 0.05 * exact,
        "sheet photons {mc} ± {se} vs the field's {exact}"
    );
}

#[test]
fn check_c16_passes() {
    // `lsfm validate`'s index-step rows (docs/physics.md §12, C16) at the quick effort
    let rows = lsfm::commands::checks_steps::check_steps(lsfm::commands::checks::Effort::new(true));
    assert_eq!(rows.len(), 3);
    for r in rows {
        println!(
            "{}: {} vs {} (tol {})",
            r.check, r.measured, r.expected, r.tolerance
        );
        assert!(r.pass, "{r:?}");
    }
}
