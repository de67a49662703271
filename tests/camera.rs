//! The camera models through a job (docs/jobspec.md §10, docs/physics.md §8): which models
//! give counts, the defaults job.json records, an sCMOS camera's maps written beside the
//! counts and used by them, an EMCCD's amplified counts, and bad camera input refused with
//! the JSON path, the range and the value.

use crate::common;

use common::{minimal_job, read_json, scratch, set, sole_issue};
use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
use lsfm::files::DataDir;
use lsfm::job;
use lsfm::render::Control;
use lsfm::spec::{self, Limits};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

fn job_with_camera(camera: Value) -> Value {
    let mut j = minimal_job();
    set(&mut j, "/camera", camera);
    // a bright flat box filling the film, so every pixel has light
    set(
        &mut j,
        "/specimen/objects",
        json!([{ "type": "box", "center_um": [0, 0, 0], "size_um": [8, 6, 2],
                 "dye": "EGFP", "concentration_uM": 10.0 }]),
    );
    j
}

fn render(job: &Value, dir: &Path) {
    render_with_data(job, dir, Path::new("."));
}

fn render_with_data(job: &Value, dir: &Path, data: &Path) {
    let mut p = job::prepare(
        &job.to_string(),
        &Limits::default(),
        &DataDir::confined(data),
    )
    .expect("valid");
    job::run_to_dir(&mut p, dir, &Control::default(), false, |_| {}).expect("renders");
}

/// A float32 TIFF of `w` × `h` pixels, pixel (col, row) = f(col, row).
fn write_tiff(path: &Path, (w, h): (u32, u32), f: impl Fn(u32, u32) -> f32) {
    use tiff::encoder::{colortype, TiffEncoder};
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf).expect("encoder");
        let px: Vec<f32> = (0..w * h).map(|i| f(i % w, i / w)).collect();
        enc.write_image::<colortype::Gray32Float>(w, h, &px)
            .expect("write");
    }
    std::fs::write(path, buf.into_inner()).expect("write tiff");
}

fn layers(path: &Path) -> BTreeMap<String, Vec<f32>> {
    let image =
        read_all_flat_layers_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    image.layer_data[0]
        .channel_data
        .list
        .iter()
        .filter_map(|c| match &c.sample_data {
            FlatSamples::F32(v) => Some((c.name.to_string(), v.clone())),
            _ => None,
        })
        .collect()
}

#[test]
fn the_ideal_camera_gives_no_counts_and_every_other_model_does() {
    for (camera, counts) in [
        (json!({}), false),
        (json!({ "model": "ideal" }), false),
        (json!({ "noise": {} }), true),
        (json!({ "model": "ccd" }), true),
        (json!({ "model": "scmos" }), true),
        (json!({ "model": "emccd" }), true),
    ] {
        let dir = scratch(&format!(
            "camera-model-{}",
            camera["model"].as_str().unwrap_or("none")
        ));
        render(&job_with_camera(camera.clone()), &dir);
        let l = layers(&dir.join("section-0000.exr"));
        assert_eq!(l.contains_key("counts.GFP"), counts, "{camera}");
        assert_eq!(
            dir.join("camera-maps.exr").exists(),
            camera["model"] == "scmos",
            "{camera}"
        );
        // job.json names the model and the defaults it used
        let j = read_json(&dir.join("job.json"));
        let model = &j["camera"]["model"];
        assert!(model.is_string(), "{j:#}");
        if camera["model"] == "emccd" {
            assert_eq!(j["camera"]["noise"]["em_gain"], 300.0);
            assert_eq!(j["camera"]["noise"]["clock_induced_charge_e"], 0.005);
        }
        if camera["model"] == "scmos" {
            assert_eq!(j["camera"]["noise"]["maps"]["seed"], 0);
        }
    }
}

/// The maps written are the maps used: with no shot or read noise left to blur them (a
/// film lit by 1e-20 photons, zero read noise), each pixel's counts are round(its offset), and a hot pixel
/// adds its dark electrons times its gain. The same camera seed gives the same maps in
/// another job; another seed, another camera.
#[test]
fn an_scmos_cameras_maps_are_written_and_used_and_belong_to_the_camera() {
    let camera = |seed: u64, fraction: f64| {
        json!({ "model": "scmos", "noise": { "read_noise_e": 0.0, "offset_adu": 200,
                "maps": { "seed": seed, "offset_spread_adu": 20.0, "gain_spread": 0.1,
                          "hot_pixel_fraction": fraction, "hot_pixel_dark_e_per_s": 1000.0 } } })
    };
    let dark = |mut j: Value| {
        set(&mut j, "/channels/0/photons", json!(1e-20));
        set(&mut j, "/exposure_s", json!(1.0));
        j
    };
    let (a, b, c) = (scratch("scmos-a"), scratch("scmos-b"), scratch("scmos-c"));
    render(&dark(job_with_camera(camera(7, 0.0))), &a);
    let maps = layers(&a.join("camera-maps.exr"));
    assert_eq!(
        maps.keys().collect::<Vec<_>>(),
        ["dark_e", "gain_adu_per_e", "offset_adu", "read_noise_e"]
    );
    let counts = &layers(&a.join("section-0000.exr"))["counts.GFP"];
    for (i, c) in counts.iter().enumerate() {
        assert_eq!(*c, maps["offset_adu"][i].round(), "pixel {i}");
    }
    // the offsets really differ from pixel to pixel
    assert!(maps["offset_adu"].iter().any(|o| (o - 200.0).abs() > 5.0));
    // the same camera in another job (other job seed, hot pixels on): same offsets and gains
    let mut other = dark(job_with_camera(camera(7, 0.5)));
    set(&mut other, "/seed", json!(99));
    render(&other, &b);
    let maps_b = layers(&b.join("camera-maps.exr"));
    assert_eq!(maps_b["gain_adu_per_e"], maps["gain_adu_per_e"]);
    assert_eq!(maps_b["offset_adu"], maps["offset_adu"]);
    let hot: Vec<usize> = (0..counts.len())
        .filter(|&i| maps_b["dark_e"][i] > 0.0)
        .collect();
    assert!(!hot.is_empty() && hot.len() < counts.len(), "{hot:?}");
    let counts_b = &layers(&b.join("section-0000.exr"))["counts.GFP"];
    for &i in &hot {
        // 1000 e⁻ of dark (Poisson: sd 32) times the pixel's gain, above its offset
        let g = maps_b["gain_adu_per_e"][i] as f64;
        let above = counts_b[i] as f64 - maps_b["offset_adu"][i] as f64;
        assert!(
            (above / g - 1000.0).abs() < 5.0 * 1000f64.sqrt() + 1.0 / g,
            "pixel {i}: {above}"
        );
    }
    render(&dark(job_with_camera(camera(8, 0.0))), &c);
    assert_ne!(
        layers(&c.join("camera-maps.exr"))["offset_adu"],
        maps["offset_adu"]
    );
}

/// An EMCCD multiplies the light before the read-out: the mean counts above offset are
/// gain × em_gain × electrons (within the image's own standard error).
#[test]
fn an_emccd_amplifies_the_light_by_its_register_gain() {
    let dir = scratch("emccd");
    render(
        &job_with_camera(json!({ "model": "emccd", "noise": { "em_gain": 50.0,
            "gain_adu_per_e": 0.01, "read_noise_e": 20.0, "offset_adu": 1000,
            "clock_induced_charge_e": 0.0 } })),
        &dir,
    );
    let l = layers(&dir.join("section-0000.exr"));
    let (e, counts) = (&l["GFP"], &l["counts.GFP"]);
    let n = e.len() as f64;
    let mean_e = e.iter().map(|v| *v as f64).sum::<f64>() / n;
    let mean_above = counts.iter().map(|v| *v as f64 - 1000.0).sum::<f64>() / n;
    // per pixel variance 2λ(gG)² + (g r)² + 1/12 (eq. (66)); the mean's error over n pixels
    let gg = 0.01 * 50.0;
    let se = ((2.0 * mean_e * gg * gg + 0.04 + 1.0 / 12.0) / n).sqrt();
    assert!(mean_e > 10.0, "{mean_e}");
    assert!(
        (mean_above - gg * mean_e).abs() < 5.0 * se,
        "{mean_above} vs {}",
        gg * mean_e
    );
}

#[test]
fn bad_camera_input_is_refused_with_its_path_range_and_value() {
    let j = |camera: Value| job_with_camera(camera);
    sole_issue(
        &j(json!({ "model": "ideal", "noise": {} })),
        "camera.noise",
        &["ideal"],
    );
    sole_issue(
        &j(json!({ "model": "ccd", "noise": { "bit_depth": 4 } })),
        "camera.noise.bit_depth",
        &["8–32", "4"],
    );
    sole_issue(
        &j(json!({ "model": "ccd", "noise": { "gain_adu_per_e": -1 } })),
        "camera.noise.gain_adu_per_e",
        &["> 0", "-1"],
    );
    sole_issue(
        &j(json!({ "model": "ccd", "noise": { "read_noise_e": -0.5 } })),
        "camera.noise.read_noise_e",
        &["≥ 0", "-0.5"],
    );
    sole_issue(
        &j(json!({ "model": "ccd", "noise": { "full_well_e": 0 } })),
        "camera.noise.full_well_e",
        &["> 0", "0"],
    );
    sole_issue(
        &j(json!({ "model": "ccd", "noise": { "em_gain": 100 } })),
        "camera.noise.em_gain",
        &["emccd"],
    );
    sole_issue(
        &j(json!({ "model": "emccd", "noise": { "em_gain": 0.5 } })),
        "camera.noise.em_gain",
        &["1–10000", "0.5"],
    );
    sole_issue(
        &j(json!({ "model": "emccd", "noise": { "clock_induced_charge_e": -1 } })),
        "camera.noise.clock_induced_charge_e",
        &["0–10", "-1"],
    );
    sole_issue(
        &j(json!({ "model": "emccd", "noise": { "maps": {} } })),
        "camera.noise.maps",
        &["scmos"],
    );
    sole_issue(
        &j(json!({ "model": "scmos", "noise": { "maps": { "gain_spread": 2 } } })),
        "camera.noise.maps.gain_spread",
        &["0–1", "2"],
    );
    sole_issue(
        &j(json!({ "model": "scmos", "noise": { "maps": { "hot_pixel_fraction": -0.1 } } })),
        "camera.noise.maps.hot_pixel_fraction",
        &["0–1", "-0.1"],
    );
    sole_issue(
        &j(json!({ "model": "scmos", "noise": { "maps": { "read_noise_spread_e": -1 } } })),
        "camera.noise.maps.read_noise_spread_e",
        &["≥ 0", "-1"],
    );
    sole_issue(
        &j(json!({ "model": "scmos", "noise": { "maps": { "dark_current_file": "dark.tif" } } })),
        "exposure_s",
        &["dark_current_file"],
    );
    // an unknown model: a parse error naming the path and the variants
    let e = spec::load(
        &j(json!({ "model": "cmos" })).to_string(),
        &Limits::default(),
    )
    .expect_err("unknown model");
    let text = e.to_string();
    assert!(
        text.contains("camera.model") && text.contains("scmos"),
        "{text}"
    );
}

/// A measured camera: maps given as files replace the drawn ones, pixel (column, row) of
/// the image being the sensor's; the maps file written is what they gave; a map of the
/// wrong shape or with a value out of range is refused with its path.
#[test]
fn an_scmos_camera_can_be_given_its_measured_maps() {
    let data = scratch("scmos-files-data");
    // minimal_job's sensor: 8 × 6
    write_tiff(&data.join("offset.tif"), (8, 6), |c, r| {
        100.0 + c as f32 + 10.0 * r as f32
    });
    write_tiff(&data.join("gain.tif"), (8, 6), |c, _| 0.5 + 0.1 * c as f32);
    write_tiff(&data.join("small.tif"), (4, 6), |_, _| 1.0);
    write_tiff(&data.join("negative.tif"), (8, 6), |c, r| {
        if (c, r) == (3, 2) {
            -1.0
        } else {
            1.0
        }
    });
    let camera = |offset: &str| {
        json!({ "model": "scmos", "noise": { "read_noise_e": 0.0,
                "maps": { "offset_file": offset, "gain_file": "gain.tif" } } })
    };
    let mut j = job_with_camera(camera("offset.tif"));
    set(&mut j, "/channels/0/photons", json!(1e-20));
    let out = scratch("scmos-files");
    render_with_data(&j, &out, &data);
    let maps = layers(&out.join("camera-maps.exr"));
    let counts = &layers(&out.join("section-0000.exr"))["counts.GFP"];
    for i in 0..48 {
        let (c, r) = ((i % 8) as f32, (i / 8) as f32);
        assert_eq!(maps["offset_adu"][i], 100.0 + c + 10.0 * r, "pixel {i}");
        assert_eq!(maps["gain_adu_per_e"][i], 0.5 + 0.1 * c, "pixel {i}");
        assert_eq!(counts[i], (100.0 + c + 10.0 * r).round(), "pixel {i}");
    }
    for (file, fragments) in [
        ("small.tif", vec!["8 × 6", "4 × 6 × 1"]),
        ("negative.tif", vec!["column 3, row 2", "≥ 0"]),
        ("missing.tif", vec!["missing.tif"]),
    ] {
        let j = job_with_camera(camera(file));
        let e = job::prepare(
            &j.to_string(),
            &Limits::default(),
            &DataDir::confined(&data),
        )
        .err()
        .unwrap_or_else(|| panic!("{file} was accepted"));
        let text = e.to_string();
        assert!(text.contains("camera.noise.maps.offset_file"), "{text}");
        for f in fragments {
            assert!(text.contains(f), "{file}: {text} lacks {f:?}");
        }
    }
}
