//! Objects the block crops, and specimens without dye: a mesh partly outside the block is
//! cropped with a warning (`lsfm check` on stderr, summary.json, specimen.json), one wholly
//! outside adds nothing, and a specimen that holds no dye at all is refused as a bad job
//! (exit 2, naming `specimen.objects`). Zero SWC radii read as half a voxel warn the same way.

use crate::common;

use lsfm::files::DataDir;
use lsfm::job;
use lsfm::render::Control;
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::path::Path;

/// A 2 µm cube of OBJ faces, outward, about the origin.
const CUBE: &str =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

/// A job on a 16 × 16 × 8 µm block (x, y in ±8, z in ±4) holding `objects`.
fn job_with(objects: Value) -> Value {
    let mut j = common::minimal_job();
    common::set(&mut j, "/specimen/size_um", json!([16, 16, 8]));
    common::set(&mut j, "/specimen/voxel_size_um", json!(0.5));
    common::set(&mut j, "/specimen/objects", objects);
    j
}

fn mesh_at(position: [f64; 3]) -> Value {
    json!({ "type": "mesh", "file": "cube.obj", "position_um": position,
            "dye": "EGFP", "concentration_uM": 1 })
}

fn box_inside() -> Value {
    json!({ "type": "box", "center_um": [0, 0, 0], "size_um": [2, 2, 2],
            "dye": "EGFP", "concentration_uM": 1 })
}

fn data(tag: &str) -> std::path::PathBuf {
    let d = common::scratch(tag);
    std::fs::write(d.join("cube.obj"), CUBE).unwrap();
    d
}

fn prepare(j: &Value, d: &Path) -> Result<job::Prepared, job::JobError> {
    job::prepare(&j.to_string(), &Limits::local(), &DataDir::confined(d))
}

#[test]
fn a_mesh_inside_the_block_gives_no_warning() {
    let d = data("warn-inside");
    let p = prepare(&job_with(json!([mesh_at([0.0; 3])])), &d).unwrap();
    assert!(p.scene.warnings.is_empty(), "{:?}", p.scene.warnings);
}

#[test]
fn a_mesh_partly_outside_is_cropped_with_a_warning_in_summary_json() {
    let d = data("warn-partly");
    // x from 7.5 to 9.5: past the face at x = 8
    let j = job_with(json!([mesh_at([8.5, 0.0, 0.0])]));
    let mut p = prepare(&j, &d).unwrap();
    assert_eq!(p.scene.warnings.len(), 1, "{:?}", p.scene.warnings);
    let w = p.scene.warnings[0].clone();
    assert!(
        w.starts_with("specimen.objects[0]: ") && w.contains("cropped"),
        "{w}"
    );
    let out = d.join("out");
    job::run_to_dir(&mut p, &out, &Control::default(), false, |_| {}).unwrap();
    let summary = common::read_json(&out.join("summary.json"));
    assert_eq!(summary["warnings"], json!([w]), "{summary}");
}

#[test]
fn a_mesh_wholly_outside_warns_and_a_specimen_without_dye_is_refused() {
    let d = data("warn-outside");
    // beside a box inside: the job is valid, the mesh's warning says it adds nothing
    let p = prepare(
        &job_with(json!([box_inside(), mesh_at([20.0, 0.0, 0.0])])),
        &d,
    )
    .unwrap();
    assert_eq!(p.scene.warnings.len(), 1, "{:?}", p.scene.warnings);
    assert!(
        p.scene.warnings[0].starts_with("specimen.objects[1]: ")
            && p.scene.warnings[0].contains("wholly outside"),
        "{:?}",
        p.scene.warnings
    );
    // alone: the specimen holds no dye, a bad job naming specimen.objects
    let e = prepare(&job_with(json!([mesh_at([20.0, 0.0, 0.0])])), &d)
        .expect_err("a specimen without dye is refused");
    assert!(e.is_input_error(), "{e}");
    let issues = e.issues();
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert_eq!(issues[0].path, "specimen.objects");
    assert!(issues[0].message.contains("holds no dye"), "{issues:?}");
    assert!(issues[0].message.contains("wholly outside"), "{issues:?}");
}

#[test]
fn lsfm_check_prints_the_warning_and_refuses_a_specimen_without_dye() {
    let d = data("warn-cli");
    let run = |j: &Value| {
        std::fs::write(d.join("job.json"), j.to_string()).unwrap();
        std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
            .args(["check", "job.json"])
            .current_dir(&d)
            .output()
            .unwrap()
    };
    let o = run(&job_with(json!([mesh_at([8.5, 0.0, 0.0])])));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: specimen.objects[0]: ") && stderr.contains("cropped"),
        "{stderr}"
    );
    let o = run(&job_with(json!([mesh_at([0.0, 0.0, 30.0])])));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("specimen.objects: the specimen holds no dye"),
        "{stderr}"
    );
}

#[test]
fn spheres_boxes_layers_and_neurons_warn_when_cropped() {
    let d = data("warn-shapes");
    std::fs::write(d.join("n.swc"), "1 1 0 0 0 2 -1\n2 3 12 0 0 0.5 1\n").unwrap();
    let j = job_with(json!([
        { "type": "sphere", "center_um": [7, 0, 0], "radius_um": 2, "dye": "EGFP", "concentration_uM": 1 },
        { "type": "box", "center_um": [0, 0, 0], "size_um": [16, 16, 8], "dye": "EGFP", "concentration_uM": 1 },
        { "type": "layer", "z_um": 3.5, "thickness_um": 2, "dye": "EGFP", "concentration_uM": 1 },
        { "type": "swc", "file": "n.swc", "dye": "EGFP", "concentration_uM": 1 }
    ]));
    let p = prepare(&j, &d).unwrap();
    let w = &p.scene.warnings;
    // the box is the block itself: not cropped
    assert_eq!(w.len(), 3, "{w:?}");
    for (k, what) in [(0, "sphere"), (2, "layer"), (3, "neuron")] {
        assert!(
            w.iter()
                .any(|x| x.starts_with(&format!("specimen.objects[{k}]: the {what}"))),
            "{what}: {w:?}"
        );
    }
}

#[test]
fn zero_radii_read_as_half_a_voxel_warn_with_the_file_and_line() {
    let d = data("warn-zero-radii");
    std::fs::write(
        d.join("z.swc"),
        "1 1 0 0 0 2 -1\n2 3 3 0 0 0 1\n3 3 5 0 0 0 2\n",
    )
    .unwrap();
    let obj = |zero: &str| {
        json!([{ "type": "swc", "file": "z.swc", "dye": "EGFP", "concentration_uM": 1,
                 "zero_radii": zero }])
    };
    let e = prepare(&job_with(obj("refuse")), &d).expect_err("refused");
    let msg = e.to_string();
    assert!(
        msg.contains("specimen.objects[0].file: z.swc: line 2") && msg.contains("\"zero_radii\""),
        "{msg}"
    );
    assert!(!msg.contains("negative_radii"), "{msg}");
    let p = prepare(&job_with(obj("min_voxel")), &d).unwrap();
    assert_eq!(p.scene.warnings.len(), 1, "{:?}", p.scene.warnings);
    let w = &p.scene.warnings[0];
    assert!(
        w.starts_with(
            "specimen.objects[0].file: z.swc: 2 point(s) of radius 0 (the first on line 2)"
        ) && w.contains("0.25 µm"),
        "{w}"
    );
}
