//! The samplers and adaptive sampling (docs/physics.md §10.1–10.2, docs/jobspec.md §13):
//! `"independent"` keeps the output of the renderer before samplers existed, bit for bit;
//! `"sobol"` and the adaptive stop are deterministic for any thread count; the adaptive
//! stop takes fewer samples where the image is clean and keeps the brightness check's
//! totals within its tolerance (its bias is far below the target).

use lsfm::commands::checks;
use lsfm::render::{render_section, Control, SectionResult};
use serde_json::{json, Value};

/// A small job with a Gaussian sheet, two dyes and a filter: every dimension group is used
/// (film point, aperture, wavelength; ratio tracking past the sheet through the beads).
fn small_job(spp: u32, sampling: Value) -> Value {
    let mut s = json!({ "samples_per_pixel": spp });
    if let (Some(o), Some(extra)) = (s.as_object_mut(), sampling.as_object()) {
        o.extend(extra.clone());
    }
    json!({ "version": 1, "name": "ind", "seed": 3,
      "specimen": { "voxel_size_um": 0.5, "size_um": [12, 12, 8],
        "objects": [ { "type": "sphere", "center_um": [0, 0, 0], "radius_um": 3, "dye": "EGFP", "concentration_uM": 5.0 },
                     { "type": "beads", "count": 30, "radius_um": 0.1, "dye": "mCherry", "concentration_uM": 100.0, "seed": 2 } ] },
      "sheet": { "profile": "gaussian", "thickness_um": 3.0 },
      "objective": { "na": 0.8, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [32, 32] },
      "channels": [ { "name": "GFP", "excitation_nm": 488, "photons": 1e12, "filter": { "bandpass_nm": [525, 50] } } ],
      "stack": { "z_um": [0.5] },
      "sampling": s })
}

fn render(doc: &Value) -> SectionResult {
    let p = checks::prepare(doc);
    render_section(&p.scene, 0, &Control::default()).unwrap()
}

fn render_with_threads(doc: &Value, threads: usize) -> SectionResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| render(doc))
}

#[test]
fn independent_sampler_gives_the_figures_of_the_renderer_before_samplers() {
    // rendered by the renderer of commit 4343a5c (no sampler field: its only sampler) from
    // this job: summary.json's detected_photoelectrons and spectra.json's film spectra,
    // printed by serde_json to the shortest digits that read back as the same f64
    let r = render(&small_job(7, json!({ "sampler": "independent" })));
    let c = &r.channels[0];
    assert_eq!(c.detected_photoelectrons, 5169422.845303794);
    assert_eq!(c.spectra.film_filtered[157], 206289.73100744575);
    assert_eq!(c.spectra.film_unfiltered[250], 14751.443667004034);
    assert_eq!(c.samples, 32 * 32 * 7);
}

#[test]
fn sobol_and_adaptive_give_the_same_bytes_for_1_and_2_threads() {
    for sampling in [
        json!({ "sampler": "sobol" }),
        json!({ "sampler": "sobol", "target_relative_noise": 0.05 }),
        json!({ "sampler": "independent", "target_relative_noise": 0.05 }),
    ] {
        let doc = small_job(64, sampling.clone());
        let (a, b) = (render_with_threads(&doc, 1), render_with_threads(&doc, 2));
        let (ca, cb) = (&a.channels[0], &b.channels[0]);
        assert_eq!(ca.expected_e, cb.expected_e, "{sampling}");
        assert_eq!(ca.samples, cb.samples, "{sampling}");
        assert_eq!(ca.spectra, cb.spectra, "{sampling}");
        assert_eq!(
            ca.estimated_relative_noise, cb.estimated_relative_noise,
            "{sampling}"
        );
    }
}

#[test]
fn adaptive_sampling_stops_early_near_its_target_and_reports_it() {
    let cap = 256u32;
    let fixed = render(&small_job(cap, json!({ "sampler": "sobol" })));
    let target = 0.1;
    let r = render(&small_job(
        cap,
        json!({ "sampler": "sobol", "target_relative_noise": target }),
    ));
    let c = &r.channels[0];
    let pixels = 32 * 32u64;
    // the image is clean well before the cap: fewer samples, at least the first batches
    assert!(c.samples < pixels * cap as u64 / 2, "{}", c.samples);
    assert!(c.samples >= pixels * 8, "{}", c.samples);
    // every tile stopped at the target (the sample count is far below the cap), so the
    // image's estimate is near it: not exactly at most it, since which pixels count (1 %
    // of the brightest) is decided from the image as it stood at each tile's stop
    let est = c.estimated_relative_noise.expect("an estimate");
    assert!(est <= 1.2 * target, "{est}");
    // and the estimate is honest: the error against the 256-spp render is within 2× of it
    // (the half-difference overestimates stratified samples' error; the reference's own
    // error is far smaller)
    let (mut s, mut n) = (0.0, 0);
    let max = fixed.channels[0]
        .expected_e
        .iter()
        .fold(0f32, |a, &b| a.max(b));
    for (&x, &y) in c.expected_e.iter().zip(&fixed.channels[0].expected_e) {
        if y > 0.01 * max {
            s += ((x - y) as f64 / y as f64).powi(2);
            n += 1;
        }
    }
    let err = (s / n as f64).sqrt();
    assert!(err < 2.0 * target, "error {err} against target {target}");
    println!(
        "samples {} of {}, estimated {est}, measured {err}",
        c.samples,
        pixels * cap as u64
    );
}

/// Check C1's verdict (docs/physics.md, eq. (38)) on the brightness cube for 4 seeds:
/// the mean total within 4 standard errors of F_det and within 1 %.
fn brightness_passes(spp: u32, sampling: Value) {
    let photons = 1e12;
    let job = |seed: u64| {
        let mut j = checks::brightness_job("+z", photons, seed, spp);
        if let (Some(o), Some(extra)) = (j["sampling"].as_object_mut(), sampling.as_object()) {
            o.extend(extra.clone());
        }
        j
    };
    let totals: Vec<f64> = (1..=4)
        .map(|seed| render(&job(seed)).channels[0].detected_photoelectrons)
        .collect();
    let p = checks::prepare(&job(1));
    let f_det = checks::brightness_expected(&p, photons);
    let row = checks::brightness_row("+z", &totals, f_det, spp);
    println!("{sampling}: {totals:?} against {f_det}: {row:?}");
    assert!(row.pass, "{sampling}: {row:?}");
}

#[test]
fn brightness_totals_stay_within_the_fbe_tolerance_with_sobol_and_the_adaptive_stop() {
    // fixed counts are unbiased for either sampler; with the adaptive stop the bias is
    // bounded by the target's square (docs/physics.md, eq. (52)): 2.5e-3 at 5 %, inside
    // check C1's tolerance (4 standard errors of the seeds' mean, at most 1 %)
    brightness_passes(4, json!({ "sampler": "sobol" }));
    brightness_passes(
        64,
        json!({ "sampler": "sobol", "target_relative_noise": 0.05 }),
    );
    brightness_passes(
        64,
        json!({ "sampler": "independent", "target_relative_noise": 0.05 }),
    );
}

#[test]
fn bench_noise_quick_reports_errors_that_fall_with_samples() {
    let v = lsfm::commands::bench_noise::run(true);
    assert!(v.get("error").is_none(), "{v:#}");
    assert!(v["machine"]["description"].is_string(), "{}", v["machine"]);
    assert!(v["machine"]["cpu_model"].is_string());
    let scenes = v["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    for s in scenes {
        let runs = s["runs"].as_array().unwrap();
        let err = |sampler: &str, spp: u64| {
            runs.iter()
                .find(|r| {
                    r["sampler"] == sampler
                        && r["samples_per_pixel"] == spp
                        && r["target_relative_noise"].is_null()
                })
                .and_then(|r| r["relative_rms_error"].as_f64())
                .unwrap_or_else(|| panic!("no run {sampler} {spp} in {s:#}"))
        };
        for r in runs {
            assert!(r["cpu_seconds"].as_f64().unwrap() >= 0.0);
            assert!(r["samples"].as_u64().unwrap() > 0);
        }
        // independent: error ∝ 1/√spp, so 1 → 8 spp divides it by √8 = 2.8; the per-pixel
        // RMS over thousands of pixels fluctuates by a few per cent, so halving is a
        // bound no fair render misses and a broken sampler (error flat in spp) fails
        let (i1, i8) = (err("independent", 1), err("independent", 8));
        assert!(i8 < i1 / 2.0, "{}: independent {i1} → {i8}", s["scene"]);
        assert!(i8 > i1 / 5.0, "{}: independent {i1} → {i8}", s["scene"]);
        // sobol is never worse than independent at 8 spp beyond the same fluctuation
        let s8 = err("sobol", 8);
        assert!(
            s8 < 1.1 * i8,
            "{}: sobol {s8} vs independent {i8}",
            s["scene"]
        );
        let derived = s["to_1_percent"].as_array().unwrap();
        let names: Vec<&str> = derived
            .iter()
            .map(|d| d["sampler"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["independent", "sobol", "sobol+adaptive"]);
        // the samples to 1 % follow from the error law; the CPU seconds from the cost fit,
        // which runs this short (and other tests' threads in the process's CPU clock) may
        // leave without a rising cost: then none is given, never a negative one
        let ind = &derived[0];
        assert!(ind["samples_per_pixel"].as_f64().unwrap() > 8.0, "{ind}");
        for d in derived {
            assert!(
                d["cpu_seconds"].is_null() || d["cpu_seconds"].as_f64().unwrap() > 0.0,
                "{d}"
            );
        }
        // the fitted exponent of the independent sampler is the 1/√N law's, within the
        // fluctuation of a fit over 4 and 8 spp
        let alpha = ind["alpha"].as_f64().unwrap();
        assert!((alpha - 0.5).abs() < 0.2, "alpha {alpha}");
    }
}

/// `lsfm bench --quick --sampler S` renders the dense block with the sampler named, so the
/// two samplers' CPU per sample compare in one binary; both estimate the same image: the
/// totals agree within 1 %. (At 8 spp a pixel's relative error is about 0.5 and the 65 536
/// pixels' errors are independent, so the total's relative error is about 0.5/√65 536 =
/// 0.2 % per sampler: 1 % is over 3 standard errors of the difference.)
#[test]
fn bench_renders_with_the_sampler_named_and_both_agree() {
    let ind = lsfm::commands::bench::run(true, "independent", "geometric", false).json();
    let sob = lsfm::commands::bench::run(true, "sobol", "geometric", false).json();
    for (v, name) in [(&ind, "independent"), (&sob, "sobol")] {
        assert!(v.get("error").is_none(), "{v:#}");
        assert_eq!(v["sampler"], name);
        assert_eq!(v["samples"], 256 * 256 * 8);
        assert!(v["cpu_ns_per_sample"].as_f64().unwrap() > 0.0);
    }
    let (a, b) = (
        ind["detected_photoelectrons"].as_f64().unwrap(),
        sob["detected_photoelectrons"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 0.01 * a, "independent {a:e}, sobol {b:e}");
}
