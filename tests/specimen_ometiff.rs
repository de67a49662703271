//! OME-TIFF output read back with the tiff crate: plane count and size, pixel types, the
//! OME-XML's dimensions and physical sizes (µm as raw UTF-8), for the specimen export and
//! for a rendered z-stack; and `lsfm specimen`'s summary.

use lsfm::files::DataDir;
use lsfm::output::ometiff;
use lsfm::spec::Limits;
use lsfm::specimen::{Grid, Voxel};
use std::path::{Path, PathBuf};
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Attribute `name` of the first element `elem` in the XML (a tiny reader, enough here).
pub(crate) fn attr(xml: &str, elem: &str, name: &str) -> String {
    let start = xml
        .find(&format!("<{elem} "))
        .unwrap_or_else(|| panic!("no <{elem}> in {xml}"));
    let tag = &xml[start..start + xml[start..].find('>').unwrap()];
    let key = format!(" {name}=\"");
    let a = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    tag[a..a + tag[a..].find('"').unwrap()].to_string()
}

pub(crate) struct Read {
    pub(crate) xml: String,
    pub(crate) planes: Vec<DecodingResult>,
    pub(crate) dims: (u32, u32),
}

pub(crate) fn read(path: &Path) -> Read {
    let bytes = std::fs::read(path).unwrap();
    let mut d = Decoder::new(std::io::Cursor::new(bytes)).unwrap();
    let xml = d
        .get_tag(Tag::ImageDescription)
        .unwrap()
        .into_string()
        .unwrap();
    let dims = d.dimensions().unwrap();
    let mut planes = vec![d.read_image().unwrap()];
    while d.more_images() {
        d.next_image().unwrap();
        assert_eq!(d.dimensions().unwrap(), dims);
        assert!(
            d.find_tag(Tag::ImageDescription).unwrap().is_none(),
            "XML in the first IFD only"
        );
        planes.push(d.read_image().unwrap());
    }
    Read { xml, planes, dims }
}

#[test]
fn specimen_ome_tiff_has_its_dimensions_and_voxel_size() {
    let dir = tmp("ome-specimen");
    let mut g = Grid::new([5, 4, 3], 0.25, [0.0; 3]);
    g.set(
        1,
        0,
        2,
        Voxel {
            dye: 2,
            concentration: 3.5,
            label: 77,
        },
    );
    g.set(
        4,
        3,
        0,
        Voxel {
            dye: 1,
            concentration: 1.5,
            label: 9,
        },
    );
    let dyes = vec![("EGFP".to_string(), 507.0), ("mCherry".to_string(), 610.0)];
    ometiff::write_specimen(&dir, "t", &g, &dyes).unwrap();

    let c = read(&dir.join(ometiff::SPECIMEN_CONCENTRATION));
    assert_eq!(c.dims, (5, 4));
    assert_eq!(c.planes.len(), 2 * 3, "C × Z planes");
    assert!(c.xml.contains("PhysicalSizeXUnit=\"µm\""), "raw UTF-8 µm");
    assert!(!c.xml.contains("&#181;"));
    assert_eq!(attr(&c.xml, "Pixels", "Type"), "float");
    assert_eq!(attr(&c.xml, "Pixels", "DimensionOrder"), "XYZCT");
    for (k, want) in [
        ("SizeX", "5"),
        ("SizeY", "4"),
        ("SizeZ", "3"),
        ("SizeC", "2"),
        ("SizeT", "1"),
    ] {
        assert_eq!(attr(&c.xml, "Pixels", k), want, "{k}");
    }
    for k in ["PhysicalSizeX", "PhysicalSizeY", "PhysicalSizeZ"] {
        assert_eq!(
            attr(&c.xml, "Pixels", k).parse::<f64>().unwrap(),
            0.25,
            "{k}"
        );
    }
    assert_eq!(attr(&c.xml, "TiffData", "PlaneCount"), "6");
    assert_eq!(attr(&c.xml, "TiffData", "IFD"), "0");
    assert!(!c.xml.contains("UUID"));
    assert_eq!(attr(&c.xml, "Channel", "EmissionWavelength"), "507");
    // plane index z + Z·c; rows run along −y: voxel (1, 0, 2) of dye 2 is row 3 of plane 5
    let DecodingResult::F32(p) = &c.planes[3 + 2] else {
        panic!("float32 planes")
    };
    assert_eq!(p[3 * 5 + 1], 3.5);
    let DecodingResult::F32(p) = &c.planes[0] else {
        panic!()
    };
    assert_eq!(p[4], 1.5);
    assert_eq!(p.iter().filter(|&&x| x != 0.0).count(), 1);

    let l = read(&dir.join(ometiff::SPECIMEN_LABEL));
    assert_eq!(l.planes.len(), 3);
    assert_eq!(attr(&l.xml, "Pixels", "Type"), "uint32");
    let DecodingResult::U32(p) = &l.planes[2] else {
        panic!("uint32 labels")
    };
    assert_eq!(p[3 * 5 + 1], 77);
}

const JOB: &str = r#"{
  "version": 1, "name": "ome-stack", "seed": 3,
  "specimen": { "voxel_size_um": 0.5, "size_um": [40, 40, 20],
    "objects": [
      { "type": "procedural_neurons", "count": 6, "dyes": ["EGFP", "mCherry"],
        "concentration_uM": 5, "arbor_radius_um": 20, "axon_length_um": 30,
        "soma_radius_um": 4, "label": 100 },
      { "type": "sphere", "center_um": [0, 0, 0], "radius_um": 3, "dye": "EGFP",
        "concentration_uM": 2 } ] },
  "sheet": { "thickness_um": 3.0 },
  "objective": { "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [24, 16] },
  "channels": [
    { "name": "GFP", "excitation_nm": 488, "photons": 1e12, "filter": { "bandpass_nm": [525, 50] } },
    { "name": "RFP", "excitation_nm": 561, "photons": 1e12, "filter": { "bandpass_nm": [610, 60] } } ],
  "stack": { "start_um": -2.0, "step_um": 1.5, "count": 3 },
  "sampling": { "samples_per_pixel": 2 },
  "outputs": { "exr": true, "png": false, "spectra": false }
}"#;

#[test]
fn rendered_stack_is_one_ome_tiff_with_pixel_size_and_z_step() {
    let dir = tmp("ome-stack");
    std::fs::write(dir.join("job.src.json"), JOB).unwrap();
    let mut job = lsfm::job::prepare(JOB, &Limits::default(), &DataDir::confined(&dir)).unwrap();
    assert_eq!(
        job.scene.dyes.len(),
        2,
        "both dyes of the neuron list get an index"
    );
    let out = dir.join("out");
    lsfm::job::run_to_dir(&mut job, &out, &Default::default(), false, |_| {}).unwrap();
    let s = read(&out.join(ometiff::STACK));
    assert_eq!(s.dims, (24, 16));
    assert_eq!(s.planes.len(), 2 * 3);
    assert_eq!(attr(&s.xml, "Pixels", "SizeZ"), "3");
    assert_eq!(attr(&s.xml, "Pixels", "SizeC"), "2");
    let px: f64 = attr(&s.xml, "Pixels", "PhysicalSizeX").parse().unwrap();
    assert!((px - 6.5 / 20.0).abs() < 1e-12, "object-space pixel {px}");
    let pz: f64 = attr(&s.xml, "Pixels", "PhysicalSizeZ").parse().unwrap();
    assert!((pz - 1.5).abs() < 1e-12);
    assert_eq!(attr(&s.xml, "Channel", "Name"), "GFP");
    assert!(s.xml.contains("Name=\"RFP\""));
    assert!(
        !std::fs::read_dir(&out).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".stack-")),
        "per-section planes are removed once the stack is written"
    );
}

#[test]
fn specimen_export_writes_tiffs_and_a_summary_per_label_and_neuron() {
    let dir = tmp("ome-export");
    let spec = lsfm::spec::load(JOB, &Limits::default()).unwrap();
    let summary = lsfm::commands::specimen::export(&spec, &DataDir::confined(&dir), &dir).unwrap();
    assert!(dir.join(ometiff::SPECIMEN_CONCENTRATION).exists());
    assert!(dir.join(ometiff::SPECIMEN_LABEL).exists());
    let labels = summary["labels"].as_array().unwrap();
    assert!(labels.iter().any(|l| l["label"] == 2), "the sphere's label");
    assert!(labels.iter().any(|l| l["label"].as_u64().unwrap() >= 100));
    let neurons = summary["neurons"].as_array().unwrap();
    assert_eq!(neurons.len(), 6);
    for n in neurons {
        assert!(n["voxelized_volume_um3"].as_f64().unwrap() > 0.0);
    }
    let text = std::fs::read_to_string(dir.join("specimen.json")).unwrap();
    assert!(text.contains("\"neurons\""));
}

#[test]
fn the_size_estimate_bounds_the_specimen_files_written() {
    let dir = tmp("ome-size");
    let spec = lsfm::spec::load(JOB, &Limits::default()).unwrap();
    let summary = lsfm::commands::specimen::export(&spec, &DataDir::confined(&dir), &dir).unwrap();
    let dims: Vec<usize> = summary["dims"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap() as usize)
        .collect();
    let dyes = summary["dyes"].as_array().unwrap().len();
    let written: u64 = [ometiff::SPECIMEN_CONCENTRATION, ometiff::SPECIMEN_LABEL]
        .iter()
        .map(|f| std::fs::metadata(dir.join(f)).unwrap().len())
        .sum();
    let estimate = ometiff::specimen_bytes([dims[0], dims[1], dims[2]], dyes);
    assert!(written <= estimate, "{written} > {estimate}");
}

#[test]
fn dense_files_larger_than_the_free_disk_are_refused_before_the_build() {
    let dir = tmp("ome-no-room");
    let free = lsfm::machine::free_disk_bytes(&dir).unwrap();
    // eight dyes: 36 bytes a voxel; a block of 2 × free / 36 voxels cannot fit
    let voxels = 2 * free / 36;
    let edge = (voxels as f64).cbrt().ceil();
    assert!(
        edge.powi(3) <= 1.6e10,
        "this disk has {free} bytes free: more than a block within the voxel limit can fill"
    );
    let dyes = [
        "EGFP",
        "mCherry",
        "mNeonGreen",
        "mOrange2",
        "ECFP",
        "EYFP",
        "mTurquoise",
        "mScarlet",
    ];
    let objects: Vec<serde_json::Value> = dyes
        .iter()
        .enumerate()
        .map(|(i, d)| {
            serde_json::json!({ "type": "sphere", "center_um": [i as f64, 0, 0],
                "radius_um": 0.5, "dye": d, "concentration_uM": 1 })
        })
        .collect();
    let job = serde_json::json!({
        "version": 1, "name": "too-big",
        "specimen": { "voxel_size_um": 1.0, "size_um": [edge, edge, edge], "objects": objects },
        "sheet": { "profile": "uniform", "thickness_um": 3 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 6.5, "pixels": [8, 8] },
        "channels": [{ "name": "c", "excitation_nm": 488, "photons": 1e12 }],
        "stack": { "z_um": [0.0] }, "sampling": { "samples_per_pixel": 1 }
    });
    let path = dir.join("job.json");
    std::fs::write(&path, job.to_string()).unwrap();
    let out = dir.join("out");
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(["specimen"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("free") && err.contains("need about"), "{err}");
    // refused from the spec, before the build and before the output folder is made
    assert!(!out.exists());
}

#[test]
fn a_sparse_specimen_is_written_compressed_and_reads_back_exactly() {
    // a 256 × 256 × 16 grid with one 8³ brick of dye: 4 MiB per file dense
    let dir = tmp("ome-sparse");
    let mut g = Grid::new([256, 256, 16], 0.5, [0.0; 3]);
    for (ix, iy, iz) in
        (0..8).flat_map(|x| (0..8).flat_map(move |y| (0..8).map(move |z| (x, y, z))))
    {
        g.set(
            100 + ix,
            40 + iy,
            4 + iz,
            Voxel {
                dye: 1,
                concentration: 2.0 + ix as f32,
                label: 5,
            },
        );
    }
    ometiff::write_specimen(&dir, "sparse", &g, &[("EGFP".to_string(), 507.0)]).unwrap();
    let path = dir.join(ometiff::SPECIMEN_CONCENTRATION);
    let mut d = Decoder::new(std::io::Cursor::new(std::fs::read(&path).unwrap())).unwrap();
    // TIFF compression 8: Adobe Deflate, which Bio-Formats and tifffile read
    assert_eq!(d.get_tag_u32(Tag::Compression).unwrap(), 8);
    let dense = 256 * 256 * 16 * 4;
    let written = std::fs::metadata(&path).unwrap().len();
    assert!(written * 20 < dense, "{written} bytes for {dense} dense");
    // every value back: the brick's concentrations where it is, zeros elsewhere
    let c = read(&path);
    for (z, plane) in c.planes.iter().enumerate() {
        let DecodingResult::F32(v) = plane else {
            panic!("float32 planes")
        };
        for (k, &x) in v.iter().enumerate() {
            let (row, ix) = (k / 256, k % 256);
            let iy = 255 - row;
            let inside = (100..108).contains(&ix) && (40..48).contains(&iy) && (4..12).contains(&z);
            let want = if inside { 2.0 + (ix - 100) as f32 } else { 0.0 };
            assert_eq!(x, want, "({ix}, {iy}, {z})");
        }
    }
}
