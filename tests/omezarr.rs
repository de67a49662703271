//! stack.ome.zarr read back with zarr-python 3 and with ome-zarr-py's reader
//! (tests/python/read_ome_zarr.py, independent readers in the venv .ci/run makes, named by
//! `LSFM_PYTHON`): Zarr v3 with OME-Zarr 0.5 metadata whose scales are the pixel size and z
//! step, level 0 equal to the EXR sections value for value, a pyramid that keeps the mean,
//! the label image, and the sections there as soon as each is written.

use crate::common::{exr_channel, read_json, read_le, run_python, scratch};
use lsfm::files::DataDir;
use lsfm::output::JobWriter;
use lsfm::render::{render_section, Control};
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::path::Path;

const W: usize = 300;
const H: usize = 200;
const Z: usize = 3;

fn job() -> Value {
    json!({
        "version": 1, "name": "zarr-check", "seed": 3,
        "specimen": { "voxel_size_um": 0.5, "size_um": [40, 30, 12],
            "objects": [
                { "type": "sphere", "center_um": [-5, 0, 0], "radius_um": 6, "dye": "EGFP",
                  "concentration_uM": 5.0, "label": 3 },
                { "type": "box", "center_um": [8, 4, 0], "size_um": [8, 8, 8], "dye": "mCherry",
                  "concentration_uM": 5.0, "label": 9 }
            ] },
        "sheet": { "thickness_um": 3.0 },
        "objective": { "na": 0.5, "magnification": 50, "pixel_pitch_um": 6.5, "pixels": [W, H] },
        "channels": [
            { "name": "GFP", "excitation_nm": 488, "photons": 1e12, "filter": { "bandpass_nm": [525, 50] } },
            { "name": "RFP", "excitation_nm": 561, "photons": 1e12, "filter": { "bandpass_nm": [620, 60] } }
        ],
        "stack": { "start_um": -3.0, "step_um": 3.0, "count": Z },
        "sampling": { "samples_per_pixel": 2 }
    })
}

/// Runs the readers on `dir`'s store: zarr-python's JSON, level 0's image (c, z, y, x) and
/// labels, after checking that ome-zarr-py reads the same.
fn read_with_zarr_python(dir: &Path, store: &str) -> (Value, Vec<f32>, Vec<u32>) {
    let meta = run_python(
        "read_ome_zarr.py",
        &[dir.join(store).as_os_str(), dir.as_os_str()],
    );
    let image = read_le(&dir.join("image.f32"), f32::from_le_bytes);
    let labels = read_le(&dir.join("labels.u32"), u32::from_le_bytes);
    ome_zarr_py_reads_the_same(dir, &meta, &image, &labels);
    (meta, image, labels)
}

/// ome-zarr-py's reader (what napari-ome-zarr is built on) takes the store for OME-Zarr
/// 0.5 and finds the image and its label image, with zarr-python's shapes, scales, channel
/// names and label values, and the same level-0 values.
fn ome_zarr_py_reads_the_same(dir: &Path, meta: &Value, image: &[f32], labels: &[u32]) {
    let ozp = &meta["ome_zarr_py"];
    let nodes = ozp["nodes"].as_array().expect("ome-zarr-py's nodes");
    let has = |n: &Value, spec: &str| n["specs"].as_array().unwrap().iter().any(|s| s == spec);
    let images: Vec<&Value> = nodes
        .iter()
        .filter(|n| has(n, "Multiscales") && !has(n, "Label"))
        .collect();
    let label_nodes: Vec<&Value> = nodes.iter().filter(|n| has(n, "Label")).collect();
    assert_eq!((images.len(), label_nodes.len()), (1, 1), "{ozp}");
    let (img, lab) = (images[0], label_nodes[0]);
    assert_eq!(img["format"], json!("0.5"), "{ozp}");
    assert_eq!(lab["format"], json!("0.5"), "{ozp}");
    assert_eq!(img["shapes"], meta["shapes"], "{ozp}");
    assert_eq!(lab["shapes"], meta["label_shapes"], "{ozp}");
    let ms = &meta["ome"]["multiscales"][0];
    let scales: Vec<Value> = ms["datasets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["coordinateTransformations"][0]["scale"].clone())
        .collect();
    assert_eq!(img["scales"], json!(scales), "{ozp}");
    assert_eq!(lab["scales"], json!(scales), "{ozp}");
    let names: Vec<Value> = meta["ome"]["omero"]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["label"].clone())
        .collect();
    assert_eq!(img["channel_names"], json!(names), "{ozp}");
    // (the specimen's store names no colours: none there either)
    let colours: Vec<Value> = meta["labels_ome"]["image-label"]["colors"]
        .as_array()
        .map(|a| a.iter().map(|c| c["label-value"].clone()).collect())
        .unwrap_or_default();
    assert_eq!(lab["label_values"], json!(colours), "{ozp}");
    assert_eq!(
        read_le(&dir.join("ome_image.f32"), f32::from_le_bytes),
        image,
        "ome-zarr-py's level 0"
    );
    assert_eq!(
        read_le(&dir.join("ome_labels.u32"), u32::from_le_bytes),
        labels,
        "ome-zarr-py's labels"
    );
}

#[test]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with tests/python/requirements.txt (zarr>=3, ome-zarr; .ci/run makes the venv)"
)]
fn the_stack_reads_back_in_zarr_python_as_sections_finish_and_equals_the_exr() {
    let dir = scratch("omezarr");
    let p = lsfm::job::prepare(
        &job().to_string(),
        &Limits::default(),
        &DataDir::confined(&dir),
    )
    .expect("valid job");
    let mut w = JobWriter::create(&dir, &p.spec, &p.scene).expect("writer");
    let plane = W * H;
    // one section written: it is there, the others read as the fill value
    let first = render_section(&p.scene, 0, &Control::default()).expect("renders");
    w.write_section(&first).expect("writes");
    let (_, image, labels) = read_with_zarr_python(&dir, "stack.ome.zarr");
    for (c, ch) in first.channels.iter().enumerate() {
        let at = |z: usize| &image[(c * Z + z) * plane..(c * Z + z + 1) * plane];
        assert_eq!(at(0), ch.expected_e.as_slice(), "channel {c}, section 0");
        assert!(at(1).iter().chain(at(2)).all(|&v| v == 0.0));
    }
    assert_eq!(&labels[..plane], first.label.as_slice());
    // the rest
    for k in 1..Z {
        let r = render_section(&p.scene, k, &Control::default()).expect("renders");
        w.write_section(&r).expect("writes");
    }
    let (meta, image, labels) = read_with_zarr_python(&dir, "stack.ome.zarr");
    assert_eq!(meta["zarr_format"], json!(3));
    let ome = &meta["ome"];
    assert_eq!(ome["version"], json!("0.5"));
    let ms = &ome["multiscales"][0];
    let axes: Vec<&str> = ms["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(axes, ["c", "z", "y", "x"]);
    // level 0's scale: the pixel size and the z step of summary.json's geometry
    let summary = read_json(&dir.join("summary.json"));
    let px = summary["image"]["pixel_size_um"].as_f64().unwrap();
    let scale = |l: usize| -> Vec<f64> {
        ms["datasets"][l]["coordinateTransformations"][0]["scale"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    assert_eq!(scale(0), vec![1.0, 3.0, px, px]);
    assert_eq!(scale(1), vec![1.0, 3.0, 2.0 * px, 2.0 * px]);
    assert_eq!(meta["shapes"], json!([[2, Z, H, W], [2, Z, H / 2, W / 2]]));
    assert_eq!(
        meta["label_shapes"],
        json!([[1, Z, H, W], [1, Z, H / 2, W / 2]])
    );
    assert!(meta["compressors"][0].as_str().unwrap().contains("Zstd"));
    // level 0 is the EXR sections, value for value
    for (c, name) in ["GFP", "RFP"].iter().enumerate() {
        for z in 0..Z {
            let exr = exr_channel(&dir, z, name);
            assert_eq!(
                &image[(c * Z + z) * plane..(c * Z + z + 1) * plane],
                exr.as_slice(),
                "{name} z {z}"
            );
        }
    }
    assert!(labels.contains(&3) && labels.contains(&9));
    // level 1 averages 2 × 2 blocks of an even-sized level 0: the same mean per plane
    let means = &meta["level_means"];
    for c in 0..2 {
        for z in 0..Z {
            let (m0, m1) = (
                means[0][c][z].as_f64().unwrap(),
                means[1][c][z].as_f64().unwrap(),
            );
            assert!(
                (m1 - m0).abs() <= 1e-6 * m0.abs().max(1e-30),
                "c {c} z {z}: {m0} {m1}"
            );
        }
    }
    // the labels' OME metadata points at its image and colours its labels
    let lab = &meta["labels_ome"];
    assert_eq!(lab["image-label"]["source"]["image"], json!("../../"));
    let values: Vec<u64> = lab["image-label"]["colors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["label-value"].as_u64().unwrap())
        .collect();
    assert_eq!(values, [3, 9]);
}

#[test]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with tests/python/requirements.txt (zarr>=3, ome-zarr; .ci/run makes the venv)"
)]
fn the_specimen_store_holds_only_its_occupied_chunks_and_equals_the_tiffs() {
    let dir = scratch("omezarr-specimen");
    // a 200 × 120 × 40-voxel block, 8 chunks of 64³, with dye in one corner only
    let job = json!({
        "version": 1, "name": "sparse",
        "specimen": { "voxel_size_um": 0.5, "size_um": [100, 60, 20],
            "objects": [{ "type": "sphere", "center_um": [-40, -20, -4], "radius_um": 4,
                          "dye": "EGFP", "concentration_uM": 2.5, "label": 6 }] },
        "sheet": { "thickness_um": 3.0 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
        "channels": [{ "name": "GFP", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] },
        "sampling": { "samples_per_pixel": 1 }
    });
    let spec = lsfm::spec::load(&job.to_string(), &Limits::default()).expect("valid job");
    let summary =
        lsfm::commands::specimen::export(&spec, &DataDir::confined(&dir), &dir).expect("export");
    // one chunk of concentration and one of labels: the sphere lies inside one 64³ chunk
    // three levels (200 × 120 × 40, 100 × 60 × 20, 50 × 30 × 10 voxels), and at each one
    // chunk of concentration and one of labels: the sphere lies inside one 64³ chunk
    assert_eq!(summary["zarr_chunks_written"], json!(6));
    let (meta, zarr, labels) = read_with_zarr_python(&dir, "specimen.ome.zarr");
    assert_eq!(
        meta["shapes"],
        json!([[1, 40, 120, 200], [1, 20, 60, 100], [1, 10, 30, 50]])
    );
    let ds = &meta["ome"]["multiscales"][0]["datasets"];
    let scale = |l: usize| ds[l]["coordinateTransformations"][0]["scale"].clone();
    assert_eq!(scale(0), json!([1.0, 0.5, 0.5, 0.5]));
    assert_eq!(scale(2), json!([1.0, 2.0, 2.0, 2.0]));
    // each level is the mean of the one below over cubes of 2³ (even sizes: no cube past
    // the faces), so the mean over the whole block stays
    let mean = |l: usize| -> f64 {
        let m = meta["level_means"][l][0].as_array().unwrap();
        m.iter().map(|v| v.as_f64().unwrap()).sum::<f64>() / m.len() as f64
    };
    for l in 1..3 {
        assert!(
            (mean(l) / mean(0) - 1.0).abs() < 1e-5,
            "level {l}: {} {}",
            mean(l),
            mean(0)
        );
    }
    // value for value the OME-TIFF's planes (z-major, rows along −y)
    let tiff = crate::specimen_ometiff::read(&dir.join("specimen-concentration.ome.tif"));
    let mut flat = Vec::new();
    for p in &tiff.planes {
        let tiff::decoder::DecodingResult::F32(v) = p else {
            panic!("float32 planes")
        };
        flat.extend_from_slice(v);
    }
    assert_eq!(zarr, flat);
    assert!(zarr.contains(&2.5));
    assert!(labels.contains(&6));
}
