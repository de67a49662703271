//! What a job writes (docs/jobspec.md §17), read back from the files: the
//! section EXRs (channels looked up by name, docs/formats.md §2), the label image and its
//! orientation, spectra.json, summary.json, PNG previews, camera counts, byte-for-byte
//! determinism across runs and thread counts, and the scenes shipped in scenes/.

use crate::common;

use common::{read_json, scratch};
use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
use lsfm::files::DataDir;
use lsfm::job::{self, Prepared};
use lsfm::render::Control;
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Object-space pixel a = pitch / M = 5 µm / 10.
const A: f64 = 0.5;
const W: usize = 24;
const H: usize = 16;
/// The box (label 5, EGFP) sits at +x, +y and the sphere (label 9, mCherry) at −x, −y, so
/// a flip of either image axis moves them to pixels that must read 0.
const BOX_CENTRE: [f64; 3] = [3.0, 1.5, 0.0];
const BOX_SIZE: [f64; 3] = [3.0, 2.0, 2.0];
const SPHERE_CENTRE: [f64; 3] = [-3.0, -1.5, 0.0];
const SPHERE_R: f64 = 1.5;
const SECTIONS_Z: [f64; 2] = [0.25, -0.75];

/// The tiny two-channel job of these tests. Voxel faces lie on multiples of 0.5 µm and the
/// box faces on voxel faces, so box voxels are wholly inside or outside the box; pixel
/// and section centres fall on voxel centres (no ties in the label lookup).
fn tiny_job(pixels: [usize; 2], seed: u64) -> Value {
    json!({
        "version": 1,
        "name": "tiny",
        "seed": seed,
        "specimen": {
            "voxel_size_um": 0.5,
            "size_um": [16, 12, 8],
            "objects": [
                { "type": "box", "center_um": BOX_CENTRE, "size_um": BOX_SIZE,
                  "dye": "EGFP", "concentration_uM": 5.0, "label": 5 },
                { "type": "sphere", "center_um": SPHERE_CENTRE, "radius_um": SPHERE_R,
                  "dye": "mCherry", "concentration_uM": 5.0, "label": 9 }
            ]
        },
        "sheet": { "thickness_um": 2.0 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 5.0,
                       "pixels": pixels },
        "channels": [
            { "name": "GFP", "excitation_nm": 488, "photons": 1e12,
              "filter": { "bandpass_nm": [525, 50] } },
            { "name": "RFP", "excitation_nm": 561, "photons": 1e12,
              "filter": { "longpass_nm": 600 } }
        ],
        "stack": { "z_um": SECTIONS_Z },
        "sampling": { "samples_per_pixel": 4 }
    })
}

fn prepare(job: &Value) -> Prepared {
    job::prepare(
        &job.to_string(),
        &Limits::default(),
        &DataDir::confined("."),
    )
    .expect("valid")
}

fn render(job: &Value, dir: &Path) {
    job::run_to_dir(&mut prepare(job), dir, &Control::default(), false, |_| {}).expect("renders");
}

/// One section EXR: size and channels by name.
struct Section {
    width: usize,
    height: usize,
    f32s: BTreeMap<String, Vec<f32>>,
    u32s: BTreeMap<String, Vec<u32>>,
}

fn read_section(path: &Path) -> Section {
    let image =
        read_all_flat_layers_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(image.layer_data.len(), 1, "one layer");
    let layer = &image.layer_data[0];
    let mut s = Section {
        width: layer.size.width(),
        height: layer.size.height(),
        f32s: BTreeMap::new(),
        u32s: BTreeMap::new(),
    };
    for c in &layer.channel_data.list {
        let name = c.name.to_string();
        match &c.sample_data {
            FlatSamples::F32(v) => {
                s.f32s.insert(name, v.clone());
            }
            FlatSamples::U32(v) => {
                s.u32s.insert(name, v.clone());
            }
            FlatSamples::F16(_) => panic!("channel {name} is f16"),
        }
    }
    s
}

/// Specimen (x, y) of pixel (col, row)'s centre per docs/physics.md, eq. (22): columns
/// along +x, rows along −y, the image centred on the optical axis at x = y = 0.
fn pixel_centre(col: usize, row: usize) -> [f64; 2] {
    [
        -(W as f64) * A / 2.0 + (col as f64 + 0.5) * A,
        (H as f64) * A / 2.0 - (row as f64 + 0.5) * A,
    ]
}

fn inside_box(p: [f64; 2], z: f64) -> bool {
    (0..2).all(|k| (p[k] - BOX_CENTRE[k]).abs() < BOX_SIZE[k] / 2.0)
        && (z - BOX_CENTRE[2]).abs() < BOX_SIZE[2] / 2.0
}

/// Distance from the sphere's cross-section circle at height z (negative inside).
fn sphere_margin(p: [f64; 2], z: f64) -> f64 {
    let r2 = SPHERE_R * SPHERE_R - (z - SPHERE_CENTRE[2]).powi(2);
    let d = ((p[0] - SPHERE_CENTRE[0]).powi(2) + (p[1] - SPHERE_CENTRE[1]).powi(2)).sqrt();
    d - r2.max(0.0).sqrt()
}

fn channel_json<'a>(spectra: &'a Value, name: &str) -> &'a Value {
    spectra["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no channel {name} in spectra.json"))
}

fn values(v: &Value) -> Vec<f64> {
    v["values"]
        .as_array()
        .expect("values")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rel_diff(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn section_exr_has_a_float_layer_per_channel_and_a_uint_label_layer() {
    let dir = scratch("exr-layout");
    render(&tiny_job([W, H], 1), &dir);
    let spectra = read_json(&dir.join("spectra.json"));
    for (k, z) in SECTIONS_Z.iter().enumerate() {
        let s = read_section(&dir.join(format!("section-{k:04}.exr")));
        assert_eq!((s.width, s.height), (W, H), "width × height, not swapped");
        let names: Vec<&str> = s.f32s.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            ["GFP", "RFP"],
            "one f32 layer per channel, named by it"
        );
        assert_eq!(s.u32s.keys().collect::<Vec<_>>(), ["label"]);
        for name in ["GFP", "RFP"] {
            let img = &s.f32s[name];
            assert_eq!(img.len(), W * H);
            assert!(img.iter().all(|v| v.is_finite() && *v >= 0.0));
            let sum: f64 = img.iter().map(|v| *v as f64).sum();
            let sec = &channel_json(&spectra, name)["sections"][k];
            assert_eq!(sec["index"], k);
            assert_eq!(sec["z_um"], *z);
            let detected = sec["detected_photoelectrons"].as_f64().unwrap();
            assert!(detected > 0.0, "{name} section {k} saw light");
            // each pixel is rounded to f32 (relative 6e-8); the sum is taken in f64
            assert!(
                rel_diff(sum, detected) < 1e-6,
                "{name} section {k}: EXR sums to {sum}, spectra.json says {detected}"
            );
        }
    }
}

#[test]
fn label_layer_is_the_ground_truth_under_pixel_centres_with_rows_along_minus_y() {
    let dir = scratch("labels");
    render(&tiny_job([W, H], 1), &dir);
    let half_diag = 0.5 * 3f64.sqrt() / 2.0; // a voxel's half diagonal: sphere edge slack
    for (k, z) in SECTIONS_Z.iter().enumerate() {
        let s = read_section(&dir.join(format!("section-{k:04}.exr")));
        let label = &s.u32s["label"];
        let (mut fives, mut nines) = (0, 0);
        for row in 0..H {
            for col in 0..W {
                let p = pixel_centre(col, row);
                let l = label[row * W + col];
                if inside_box(p, *z) {
                    assert_eq!(l, 5, "pixel ({col}, {row}) at {p:?} lies in the box");
                    fives += 1;
                } else if sphere_margin(p, *z) < -half_diag {
                    assert_eq!(l, 9, "pixel ({col}, {row}) at {p:?} lies in the sphere");
                    nines += 1;
                } else if sphere_margin(p, *z) > half_diag {
                    assert_eq!(l, 0, "pixel ({col}, {row}) at {p:?} is outside");
                }
            }
        }
        // the box's footprint is 3 × 2 µm = 6 × 4 pixels
        assert_eq!(fives, 24, "section {k}");
        assert!(nines > 4, "section {k}: {nines} sphere pixels");
        // orientation, independently of the formula: the box (x > 0, y > 0) is in the
        // right half and the top half (row 0 at the largest y)
        assert_eq!(label[4 * W + 17], 5, "x = 2.75, y = 1.75");
        assert_eq!(label[(H - 1 - 4) * W + 17], 0, "mirrored in y");
        assert_eq!(label[4 * W + (W - 1 - 17)], 0, "mirrored in x");
    }
}

fn centroid(img: &[f32]) -> [f64; 2] {
    let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
    for row in 0..H {
        for col in 0..W {
            let w = img[row * W + col] as f64;
            let p = pixel_centre(col, row);
            sx += w * p[0];
            sy += w * p[1];
            sw += w;
        }
    }
    [sx / sw, sy / sw]
}

#[test]
fn channel_images_put_each_dye_where_its_object_is_for_either_objective_side() {
    // docs/formats.md §1: columns along +x and rows along −y "for either objective side" — an
    // objective looking from −z must not mirror the image
    for side in ["+z", "-z"] {
        let dir = scratch(&format!("centroids{side}"));
        let mut j = tiny_job([W, H], 1);
        j["objective"]["side"] = json!(side);
        render(&j, &dir);
        let s = read_section(&dir.join("section-0000.exr"));
        // EGFP is excited at 488 and passes 525/50; mCherry is excited at 561 and passes
        // 600 LP. The other dye leaks a little into each channel, so the centroid is only
        // required to lie in the right object's footprint (a flipped axis puts it 3–6 µm
        // away, over the other object or empty space).
        let g = centroid(&s.f32s["GFP"]);
        assert!(
            inside_box(g, 0.0),
            "{side}: GFP centroid {g:?} not over the box"
        );
        let r = centroid(&s.f32s["RFP"]);
        assert!(
            sphere_margin(r, 0.0) < 0.0,
            "{side}: RFP centroid {r:?} not over the sphere"
        );
    }
}

#[test]
fn image_is_centred_on_the_objective_axis() {
    // objective.center_um moves the optical axis: the box centre (3, 1.5) is then imaged
    // at the sensor's centre
    let dir = scratch("axis");
    let mut j = tiny_job([W, H], 1);
    j["objective"]["center_um"] = json!([3.0, 1.5]);
    render(&j, &dir);
    let s = read_json(&dir.join("summary.json"));
    let c = pixel_centre(0, 0);
    assert_eq!(
        s["image"]["pixel_00_center_um"],
        json!([c[0] + 3.0, c[1] + 1.5])
    );
    let sec = read_section(&dir.join("section-0000.exr"));
    let label = &sec.u32s["label"];
    // the four pixels around the sensor centre, and the box's 6 × 4 footprint in all
    for (col, row) in [(11, 7), (12, 7), (11, 8), (12, 8)] {
        assert_eq!(label[row * W + col], 5);
    }
    assert_eq!(label.iter().filter(|l| **l == 5).count(), 24);
    let g = centroid(&sec.f32s["GFP"]);
    assert!(g[0].abs() < 0.5 && g[1].abs() < 0.5, "GFP centroid {g:?}");
}

#[test]
fn cli_render_writes_the_same_bytes_as_the_library() {
    // docs/jobspec.md: the same job and seed give the same bytes through any front end
    let dir = scratch("cli-render");
    let job_path = dir.join("tiny.json");
    std::fs::write(&job_path, tiny_job([W, H], 4).to_string()).unwrap();
    let (cli, lib) = (dir.join("cli"), dir.join("lib"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(["render", job_path.to_str().unwrap(), "--out"])
        .arg(&cli)
        .args(["--threads", "2"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("section    2/2"),
        "a line per section:\n{stdout}"
    );
    render(&tiny_job([W, H], 4), &lib);
    for k in 0..SECTIONS_Z.len() {
        let f = format!("section-{k:04}.exr");
        assert!(
            std::fs::read(cli.join(&f)).unwrap() == std::fs::read(lib.join(&f)).unwrap(),
            "{f} differs between the CLI and the library"
        );
    }
    assert_eq!(
        read_json(&cli.join("job.json")),
        read_json(&lib.join("job.json"))
    );
}

#[test]
fn the_simd_builds_of_the_renderer_write_the_baselines_bytes() {
    // film::render_tile picks an AVX-512 or AVX2 build of the tile loop at run time;
    // LSFM_SIMD=off keeps the baseline build. Both must give the same bytes: the tiny job
    // (uniform sheet, dense slab walk) and a Gaussian sheet at NA 1.0 over beads (the
    // bricks' DDA walk, per-ray supports). On a CPU without AVX2 both runs are the baseline.
    let mut gaussian = tiny_job([W, H], 6);
    gaussian["sheet"] = json!({ "profile": "gaussian", "thickness_um": 1.5 });
    gaussian["objective"]["na"] = json!(1.0);
    gaussian["specimen"]["objects"]
        .as_array_mut()
        .unwrap()
        .push(
            json!({ "type": "beads", "count": 40, "radius_um": 0.2, "dye": "EGFP",
                      "concentration_uM": 100.0, "seed": 2 }),
        );
    for (name, job) in [("uniform", tiny_job([W, H], 5)), ("gaussian", gaussian)] {
        let dir = scratch(&format!("simd-{name}"));
        let job_path = dir.join("job.json");
        std::fs::write(&job_path, job.to_string()).unwrap();
        let run = |out: &str, simd_off: bool| {
            let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"));
            c.args(["render", job_path.to_str().unwrap(), "--out"])
                .arg(dir.join(out))
                .env_remove("LSFM_SIMD");
            if simd_off {
                c.env("LSFM_SIMD", "off");
            }
            let o = c.output().unwrap();
            assert_eq!(
                o.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
        };
        run("best", false);
        run("baseline", true);
        // which build each run took, as its summary.json says, against what this CPU has
        let best = lsfm::render::film::tile_build();
        let build =
            |out: &str| read_json(&dir.join(out).join("summary.json"))["renderer_build"].clone();
        eprintln!("{name}: the best build on this CPU is {best}; comparing it with the baseline");
        assert_eq!(build("best"), json!(best));
        assert_eq!(build("baseline"), json!("baseline"));
        let mut files: Vec<String> = (0..SECTIONS_Z.len())
            .map(|k| format!("section-{k:04}.exr"))
            .collect();
        files.push("spectra.json".into());
        for f in files {
            let (a, b) = (
                std::fs::read(dir.join("best").join(&f)).unwrap(),
                std::fs::read(dir.join("baseline").join(&f)).unwrap(),
            );
            assert!(
                a == b,
                "{name}: {f} differs between the SIMD and the baseline builds"
            );
        }
    }
}

#[test]
fn summary_json_has_pixel_size_and_pixel_00_centre() {
    let dir = scratch("summary");
    render(&tiny_job([W, H], 1), &dir);
    let s = read_json(&dir.join("summary.json"));
    let im = &s["image"];
    assert_eq!(im["width"], W);
    assert_eq!(im["height"], H);
    assert_eq!(
        im["pixel_size_um"].as_f64(),
        Some(A),
        "pitch / magnification"
    );
    let c = pixel_centre(0, 0);
    assert_eq!(im["pixel_00_center_um"], json!(c));
    assert_eq!(c, [-5.75, 3.75]);
    assert_eq!(s["sections_done"], 2);
    let secs = s["sections"].as_array().unwrap();
    assert_eq!(secs.len(), 2);
    for (k, sec) in secs.iter().enumerate() {
        assert_eq!(sec["index"], k);
        assert_eq!(sec["file"], format!("section-{k:04}.exr"));
        let chans = sec["channels"].as_array().unwrap();
        assert_eq!(chans.len(), 2);
        for ch in chans {
            assert_eq!(ch["samples"], (W * H * 4) as u64, "pixels × spp");
            assert!(ch["detected_photoelectrons"].as_f64().unwrap() > 0.0);
            assert!(ch["seconds"].as_f64().unwrap() >= 0.0);
        }
    }
}

#[test]
fn spectra_json_has_per_section_and_summed_spectra_on_the_451_nm_grid() {
    let dir = scratch("spectra");
    render(&tiny_job([W, H], 1), &dir);
    let sp = read_json(&dir.join("spectra.json"));
    assert_eq!(sp["channels"].as_array().unwrap().len(), 2);
    for name in ["GFP", "RFP"] {
        let ch = channel_json(&sp, name);
        let secs = ch["sections"].as_array().unwrap();
        assert_eq!(secs.len(), SECTIONS_Z.len());
        for key in ["emitted", "film_unfiltered", "film_filtered"] {
            let total = &ch["spectra"][key];
            assert_eq!(total["start_nm"], 350.0);
            assert_eq!(total["step_nm"], 1.0);
            let summed = values(total);
            assert_eq!(summed.len(), 451, "{name} {key}");
            let mut by_hand = vec![0.0; 451];
            for s in secs {
                assert_eq!(s["spectra"][key]["start_nm"], 350.0);
                let v = values(&s["spectra"][key]);
                assert_eq!(v.len(), 451);
                assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{name} {key}");
                for (a, b) in by_hand.iter_mut().zip(&v) {
                    *a += b;
                }
            }
            for (i, (a, b)) in summed.iter().zip(&by_hand).enumerate() {
                assert!(
                    rel_diff(*a, *b) < 1e-12 || (*a - *b).abs() < 1e-300,
                    "{name} {key} bin {i}: summed {a}, sections add to {b}"
                );
            }
        }
        for key in ["emitted_photons", "detected_photoelectrons"] {
            let total = ch[key].as_f64().unwrap();
            let by_hand: f64 = secs.iter().map(|s| s[key].as_f64().unwrap()).sum();
            assert!(
                total > 0.0 && rel_diff(total, by_hand) < 1e-12,
                "{name} {key}"
            );
        }
        // what passes the filter is at most what reaches it, bin by bin; with the ideal QE
        // of this job the filtered film spectrum integrates to the detected photoelectrons
        let unf = values(&ch["spectra"]["film_unfiltered"]);
        let fil = values(&ch["spectra"]["film_filtered"]);
        for (i, (u, f)) in unf.iter().zip(&fil).enumerate() {
            assert!(*f <= *u * (1.0 + 1e-12), "{name} bin {i}: {f} > {u}");
        }
        let detected = ch["detected_photoelectrons"].as_f64().unwrap();
        let film: f64 = fil.iter().sum();
        assert!(
            rel_diff(film, detected) < 1e-9,
            "{name}: ∫ film_filtered = {film}, detected = {detected}"
        );
        // the ideal bandpass / longpass block everything outside their band
        let gfp_band = |i: usize| (500..=550).contains(&(350 + i));
        for (i, f) in fil.iter().enumerate() {
            let open = if name == "GFP" {
                gfp_band(i)
            } else {
                350 + i >= 600
            };
            if !open {
                assert_eq!(*f, 0.0, "{name}: light at {} nm passed the filter", 350 + i);
            }
        }
        // far less is detected than emitted (collection fraction (1 − cos θ)/2 ≈ 3.7 %)
        let emitted = ch["emitted_photons"].as_f64().unwrap();
        assert!(detected < 0.04 * emitted, "{name}: {detected} of {emitted}");
    }
}

#[test]
fn png_previews_exist_and_decode_at_the_sensor_size() {
    let dir = scratch("png");
    render(&tiny_job([W, H], 1), &dir);
    for k in 0..SECTIONS_Z.len() {
        let p = dir.join(format!("section-{k:04}.png"));
        let img = image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((img.width() as usize, img.height() as usize), (W, H));
    }
}

/// The preview's scale of one channel: its 99.9th percentile of positive values (docs/formats.md).
fn p999(v: &[f32]) -> f32 {
    let mut s: Vec<f32> = v.iter().copied().filter(|x| *x > 0.0).collect();
    s.sort_by(f32::total_cmp);
    let k = ((s.len() as f64 * 0.999) as usize).min(s.len() - 1);
    s[k]
}

#[test]
fn png_preview_is_the_sqrt_tone_curve_of_each_channel_tinted_and_summed() {
    // two channels: GFP tinted green, RFP magenta, each scaled to its 99.9th percentile,
    // square-root tone curve, summed and clipped; one channel: grey. Read back from the
    // EXR and the PNG of the same section, every pixel within 1 of 255 (f32 rounding).
    for (name, channels) in [("two", 2usize), ("one", 1)] {
        let dir = scratch(&format!("png-tone-{name}"));
        let mut j = tiny_job([W, H], 3);
        j["channels"].as_array_mut().unwrap().truncate(channels);
        render(&j, &dir);
        let exr = read_section(&dir.join("section-0000.exr"));
        let png = image::open(dir.join("section-0000.png")).unwrap().to_rgb8();
        let tints: &[[f32; 3]] = if channels == 1 {
            &[[1.0, 1.0, 1.0]]
        } else {
            &[[0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]
        };
        let planes: Vec<&Vec<f32>> = ["GFP", "RFP"][..channels]
            .iter()
            .map(|c| &exr.f32s[*c])
            .collect();
        let scales: Vec<f32> = planes.iter().map(|p| p999(p)).collect();
        let mut lit = 0;
        for (i, px) in png.pixels().enumerate() {
            let mut want = [0f32; 3];
            for (c, plane) in planes.iter().enumerate() {
                let t = (plane[i] / scales[c]).clamp(0.0, 1.0).sqrt();
                for (w, tint) in want.iter_mut().zip(tints[c]) {
                    *w += t * tint;
                }
            }
            for (k, (got, want)) in px.0.iter().zip(want).enumerate() {
                let w = (want.clamp(0.0, 1.0) * 255.0).round();
                assert!(
                    (*got as f32 - w).abs() <= 1.0,
                    "{name}: pixel {i} component {k}: {got} against {w}"
                );
            }
            lit += usize::from(px.0.iter().any(|&v| v > 0));
            if channels == 1 {
                assert!(px.0[0] == px.0[1] && px.0[1] == px.0[2], "grey: {:?}", px.0);
            }
        }
        assert!(lit > 0, "{name}: a black preview");
        if channels == 2 {
            // the box is EGFP (green only) and the sphere mCherry (magenta, red + blue)
            assert!(
                png.pixels().any(|p| p.0[1] > 100 && p.0[0] < 20),
                "no green object"
            );
            assert!(
                png.pixels().any(|p| p.0[0] > 100 && p.0[2] > 100),
                "no magenta object"
            );
        }
    }
}

#[test]
fn outputs_flags_turn_files_off() {
    let dir = scratch("flags");
    let mut j = tiny_job([W, H], 1);
    j["outputs"] = json!({ "png": false, "spectra": false });
    render(&j, &dir);
    assert!(dir.join("section-0000.exr").is_file());
    assert!(!dir.join("section-0000.png").exists());
    assert!(!dir.join("spectra.json").exists());
    assert!(dir.join("summary.json").is_file());
}

fn noisy(bit_depth: u32, dir: &Path) -> Section {
    let mut j = tiny_job([W, H], 1);
    j["camera"] = json!({ "noise": { "read_noise_e": 1.5, "offset_adu": 100,
                                     "bit_depth": bit_depth } });
    render(&j, dir);
    read_section(&dir.join("section-0000.exr"))
}

#[test]
fn camera_noise_adds_a_counts_layer_per_channel() {
    let s = noisy(16, &scratch("noise"));
    let names: Vec<&str> = s.f32s.keys().map(String::as_str).collect();
    assert_eq!(names, ["GFP", "RFP", "counts.GFP", "counts.RFP"]);
    for name in ["GFP", "RFP"] {
        let counts = &s.f32s[&format!("counts.{name}")];
        let expected = &s.f32s[name];
        assert_eq!(counts.len(), W * H);
        // no pixel near the 16-bit ceiling, so the mean below is not clipped
        assert!(expected.iter().all(|e| *e < 60_000.0));
        // whole ADU, never below 0
        assert!(counts.iter().all(|c| c.fract() == 0.0 && *c >= 0.0));
        // mean = offset + expected photoelectrons (gain 1), within 5 standard errors of
        // shot, read and rounding noise (+ 0.5 ADU for rounding bias)
        let n = (W * H) as f64;
        let mean_counts: f64 = counts.iter().map(|c| *c as f64).sum::<f64>() / n;
        let mean_e: f64 = expected.iter().map(|c| *c as f64).sum::<f64>() / n;
        let sd_of_mean = ((mean_e + 1.5f64 * 1.5 + 1.0 / 12.0) / n).sqrt();
        assert!(
            (mean_counts - 100.0 - mean_e).abs() < 5.0 * sd_of_mean + 0.5,
            "{name}: mean counts {mean_counts}, expected 100 + {mean_e}"
        );
    }
    // the expected-photoelectron layers do not change when noise is added
    let quiet = scratch("noise-off");
    render(&tiny_job([W, H], 1), &quiet);
    let q = read_section(&quiet.join("section-0000.exr"));
    assert_eq!(q.f32s["GFP"], s.f32s["GFP"]);
    assert_eq!(q.f32s.len(), 2, "no counts layers without camera.noise");
}

#[test]
fn camera_counts_clip_at_the_bit_depth() {
    let s = noisy(8, &scratch("noise-8bit"));
    let counts = &s.f32s["counts.GFP"];
    assert!(counts.iter().all(|c| (0.0..=255.0).contains(c)));
    // the box is brighter than 255 − 100 photoelectrons: those pixels saturate
    assert!(s.f32s["GFP"].iter().any(|e| *e > 1000.0));
    assert!(counts.contains(&255.0));
}

#[test]
fn same_job_twice_gives_identical_exr_bytes() {
    let (a, b, c) = (scratch("det-a"), scratch("det-b"), scratch("det-c"));
    render(&tiny_job([W, H], 7), &a);
    render(&tiny_job([W, H], 7), &b);
    render(&tiny_job([W, H], 8), &c);
    for k in 0..SECTIONS_Z.len() {
        let f = format!("section-{k:04}.exr");
        let (x, y, z) = (
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            std::fs::read(c.join(&f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two runs of the same job");
        // and the bytes do depend on the seed (the comparison above can fail)
        assert!(x != z, "{f} does not depend on the seed");
    }
}

#[test]
fn one_and_two_threads_give_identical_exr_bytes() {
    // 64 × 48 pixels: 12 tiles of 16², so two threads really share the work
    let job = tiny_job([64, 48], 3);
    let mut prepared = prepare(&job);
    let mut bytes = Vec::new();
    for threads in [1, 2] {
        let dir = scratch(&format!("threads-{threads}"));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            job::run_to_dir(&mut prepared, &dir, &Control::default(), false, |_| {}).unwrap()
        });
        let files: Vec<Vec<u8>> = (0..SECTIONS_Z.len())
            .map(|k| std::fs::read(dir.join(format!("section-{k:04}.exr"))).unwrap())
            .collect();
        bytes.push(files);
    }
    assert_eq!(bytes[0].len(), SECTIONS_Z.len());
    for (k, (one, two)) in bytes[0].iter().zip(&bytes[1]).enumerate() {
        assert!(one == two, "section {k}: 1 thread and 2 threads differ");
    }
}

#[test]
fn every_scene_in_scenes_dir_is_a_valid_job() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let p = job::prepare(&text, &Limits::default(), &DataDir::confined(&scenes))
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!p.scene.sections_z.is_empty(), "{}", path.display());
        assert!(
            p.scene.grid.bricks_present() > 0,
            "{}: empty specimen",
            path.display()
        );
        n += 1;
    }
    for must in ["gfp-beads.json", "two-colour.json", "brightness-cube.json"] {
        assert!(scenes.join(must).is_file(), "scenes/{must} missing");
    }
    assert!(n >= 3);
}

#[test]
fn brightness_cube_scene_gives_the_figures_the_readme_quotes() {
    // README, scenes table: expected F_det = 1.09335e8 photoelectrons, rendered 1.09364e8
    // (the default sampler, sobol, since samplers exist; the independent sampler's figure,
    // 1.09331e8, is the renderer's before them, tests/sampling.rs keeps those bytes).
    // The expectation is the closed form of check C1 (docs/physics.md, eq. (38)); the
    // render is fixed by the scene's seed, so both figures hold to the digits quoted, and
    // the render lies within check C1's 1 % bound of the closed form.
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let text = std::fs::read_to_string(scenes.join("brightness-cube.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let p = lsfm::commands::checks::prepare(&doc);
    // F_det = N_ph/(H T) · L² (1 − e^{−σNL}) · φ · (1 − cos θ_max)/2: the 10 µm cube inside
    // the 12 µm slab of height 16 µm, σ at 488 nm, N for 100 µM; the dye does not absorb
    // its own emission (excitation 470–500 nm, emission 540–580 nm), filter and QE are 1
    let (h, t, l) = (16.0, 12.0, 10.0);
    let photons = doc["channels"][0]["photons"].as_f64().unwrap();
    let dye = &p.scene.dyes[0];
    let sigma_n = dye.sigma(488.0) * lsfm::physics::units::number_density(100.0);
    let expected = photons / (h * t)
        * l
        * l
        * (1.0 - (-sigma_n * l).exp())
        * dye.phi
        * p.scene.objective.collection_fraction();
    let r = lsfm::render::render_section(&p.scene, 0, &Control::default()).unwrap();
    let rendered = r.channels[0].detected_photoelectrons;
    let quoted = |x: f64, q: f64| (x / q - 1.0).abs() < 0.5e-5;
    println!("expected {expected:.6e}, rendered {rendered:.6e}");
    assert!(quoted(expected, 1.09335e8), "expected {expected:.5e}");
    assert!(quoted(rendered, 1.09364e8), "rendered {rendered:.5e}");
    assert!((rendered / expected - 1.0).abs() < 0.01);
}
