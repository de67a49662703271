//! Tissue blocks from SWC files (a directory with random placement, or a placement CSV) and
//! imported volumes, through a whole job: labels per neuron, sparse labelling, cropping at the
//! block's faces, the TIFF volume's mapping to concentration and labels.

use lsfm::files::DataDir;
use lsfm::spec::Limits;
use std::path::{Path, PathBuf};

const HEAD: &str = r#"{ "version": 1, "seed": 4,
  "sheet": { "thickness_um": 3.0 },
  "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
  "channels": [ { "name": "GFP", "excitation_nm": 488, "photons": 1e10 } ],
  "stack": { "start_um": 0.0, "count": 1 },
  "sampling": { "samples_per_pixel": 1 },
  "specimen": { "voxel_size_um": 0.5, "size_um": [60, 60, 30], "objects": "#;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("neurons")).unwrap();
    // a star of three dendrites, 40 µm long: wider than the block is tall
    std::fs::write(
        d.join("neurons/a.swc"),
        "1 1 0 0 0 5 -1\n2 3 40 0 0 1 1\n3 3 0 40 0 1 1\n4 2 0 0 -40 0.5 1\n",
    )
    .unwrap();
    std::fs::write(
        d.join("neurons/b.swc"),
        "1 1 0 0 0 4 -1\n2 4 0 30 0 1.5 1\n",
    )
    .unwrap();
    std::fs::write(d.join("neurons/notes.txt"), "not a neuron").unwrap();
    d
}

fn export(d: &Path, objects: &str) -> serde_json::Value {
    let spec = lsfm::spec::load(&format!("{HEAD}{objects} }} }}"), &Limits::default()).unwrap();
    lsfm::commands::specimen::export(&spec, &DataDir::confined(d), &d.join("out")).unwrap()
}

#[test]
fn tissue_from_a_directory_gives_each_neuron_its_label_and_a_dye_from_the_list() {
    let d = dir("tissue-dir");
    let s = export(
        &d,
        r#"[ { "type": "tissue", "directory": "neurons", "count": 12, "dyes": ["EGFP", "mCherry"],
               "concentration_uM": 2, "label": 500, "orientation": "random" } ]"#,
    );
    assert_eq!(s["dyes"], serde_json::json!(["EGFP", "mCherry"]));
    let neurons = s["neurons"].as_array().unwrap();
    assert_eq!(neurons.len(), 12);
    let labels: Vec<u64> = neurons
        .iter()
        .map(|n| n["label"].as_u64().unwrap())
        .collect();
    assert_eq!(labels, (500..512).collect::<Vec<_>>());
    assert!(
        neurons.iter().any(|n| n["dye"] == "mCherry") && neurons.iter().any(|n| n["dye"] == "EGFP")
    );
    assert!(neurons
        .iter()
        .all(|n| n["source"] == "neurons/a.swc" || n["source"] == "neurons/b.swc"));
    // cropped at the faces: each neuron's voxels inside the block hold less than its frusta
    for n in neurons {
        let (v, f) = (
            n["voxelized_volume_um3"].as_f64().unwrap(),
            n["frusta_volume_um3"].as_f64().unwrap(),
        );
        assert!(v < 1.2 * f, "{n}");
    }
    assert!(s["labels"].as_array().unwrap().len() >= 10);
}

#[test]
fn sparse_labelling_voxelizes_only_the_labelled_neurons() {
    let d = dir("tissue-sparse");
    let s = export(
        &d,
        r#"[ { "type": "tissue", "files": ["neurons/b.swc"], "count": 400, "labelled_fraction": 0.05,
               "dyes": ["EGFP"], "concentration_uM": 2 } ]"#,
    );
    let n = s["neurons"].as_array().unwrap().len();
    // binomial(400, 0.05): mean 20, sd 4.4
    assert!((6..=34).contains(&n), "{n}");
}

#[test]
fn placement_csv_puts_neurons_where_it_says() {
    let d = dir("tissue-csv");
    std::fs::write(
        d.join("place.csv"),
        "file,x,y,z,rotation_deg\nneurons/b.swc,-15,0,0,0\nneurons/b.swc,15,0,0,180\n",
    )
    .unwrap();
    let s = export(
        &d,
        r#"[ { "type": "tissue", "placement_csv": "place.csv", "dyes": ["EGFP"], "concentration_uM": 2, "label": 7 } ]"#,
    );
    let neurons = s["neurons"].as_array().unwrap();
    assert_eq!(neurons.len(), 2);
    assert_eq!(
        neurons[0]["position_um"],
        serde_json::json!([-15.0, 0.0, 0.0])
    );
    assert_eq!(neurons[1]["label"], 8);
    std::fs::write(
        d.join("bad.csv"),
        "neurons/b.swc,1,2,3\nneurons/b.swc,1,two,3\n",
    )
    .unwrap();
    let spec = lsfm::spec::load(
        &format!(
            "{HEAD}{} }} }}",
            r#"[ { "type": "tissue", "placement_csv": "bad.csv", "dyes": ["EGFP"], "concentration_uM": 2 } ]"#
        ),
        &Limits::default(),
    )
    .unwrap();
    let e = lsfm::commands::specimen::export(&spec, &DataDir::confined(&d), &d.join("out"))
        .unwrap_err();
    assert!(e.to_string().contains("bad.csv: line 2"), "{e}");
}

#[test]
fn a_tissue_with_several_bad_files_names_every_one() {
    let d = dir("tissue-bad-files");
    std::fs::write(d.join("neurons/c.swc"), "1 1 0 0 0 5 -1\n2 3 1 0 0 1 9\n").unwrap();
    std::fs::write(d.join("neurons/d.swc"), "1 1 0 0 0 5 -1\n2 3 x 0 0 1 1\n").unwrap();
    let load = |objects: &str| {
        lsfm::spec::load(&format!("{HEAD}{objects} }} }}"), &Limits::default()).unwrap()
    };
    // files: each bad file under its own JSON path, the good one not at all
    let spec = load(
        r#"[ { "type": "tissue", "files": ["neurons/c.swc", "neurons/a.swc", "neurons/d.swc"],
               "dyes": ["EGFP"], "concentration_uM": 2 } ]"#,
    );
    let e = lsfm::job::prepare(
        &serde_json::to_string(&spec).unwrap(),
        &Limits::default(),
        &DataDir::confined(&d),
    )
    .expect_err("bad files refused");
    let issues: Vec<String> = e.issues().iter().map(|i| i.to_string()).collect();
    assert_eq!(issues.len(), 2, "{issues:?}");
    assert!(
        issues[0].starts_with("specimen.objects[0].files[0]: neurons/c.swc: line 2"),
        "{issues:?}"
    );
    assert!(
        issues[1].starts_with("specimen.objects[0].files[2]: neurons/d.swc: line 2"),
        "{issues:?}"
    );
    // a directory: both bad files named, under the directory's path
    std::fs::remove_file(d.join("neurons/notes.txt")).unwrap();
    let spec = load(
        r#"[ { "type": "tissue", "directory": "neurons", "dyes": ["EGFP"], "concentration_uM": 2 } ]"#,
    );
    let e = lsfm::commands::specimen::export(&spec, &DataDir::confined(&d), &d.join("out"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("neurons/c.swc: line 2") && e.contains("neurons/d.swc: line 2"),
        "{e}"
    );
}

#[test]
fn tiff_volume_maps_values_to_concentration_and_a_label_volume_to_labels() {
    use tiff::encoder::{colortype, TiffEncoder};
    let d = dir("volume");
    let write = |name: &str, f: &dyn Fn(u16, u16, u16) -> u16| {
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut enc = TiffEncoder::new(&mut buf).unwrap();
            for z in 0..4u16 {
                let page: Vec<u16> = (0..20u16 * 10).map(|i| f(i % 20, i / 20, z)).collect();
                enc.write_image::<colortype::Gray16>(20, 10, &page).unwrap();
            }
        }
        std::fs::write(d.join(name), buf.into_inner()).unwrap();
    };
    // value = 100 · x; labels: 3 on the left half, 9 on the right
    write("vol.tif", &|x, _, _| 100 * x);
    write("lab.tif", &|x, _, _| if x < 10 { 3 } else { 9 });
    let spec = lsfm::spec::load(
        &format!(
            "{HEAD}{} }} }}",
            r#"[ { "type": "volume", "file": "vol.tif", "voxel_size_um": [1, 1, 2],
                   "position_um": [0, 0, 0], "scale": 0.001, "threshold": 250,
                   "dye": "EGFP", "concentration_uM": 4, "labels_file": "lab.tif" } ]"#
        ),
        &Limits::default(),
    )
    .unwrap();
    let job = lsfm::job::prepare(
        &serde_json::to_string(&spec).unwrap(),
        &Limits::default(),
        &DataDir::confined(&d),
    )
    .unwrap();
    let g = &job.scene.grid;
    let at = |p: [f64; 3]| {
        let [x, y, z] = g.voxel_of(p).unwrap();
        g.get(x, y, z)
    };
    // sample x = 12 (value 1200): 4 µM × 0.001 × 1200 = 4.8 µM, label 9
    let v = at([12.5, 3.0, 1.0]);
    assert!(
        (v.concentration - 4.8).abs() < 1e-5 && v.label == 9,
        "{v:?}"
    );
    assert_eq!(at([5.5, 3.0, 7.0]).label, 3);
    // below the threshold (x = 2: value 200) and outside the volume: empty
    assert_eq!(at([2.5, 3.0, 1.0]).dye, 0);
    assert_eq!(at([-2.0, 3.0, 1.0]).dye, 0);
    assert_eq!(at([5.5, 3.0, 8.5]).dye, 0, "the volume is 4 × 2 µm deep");
}
