//! Every file reader's error (SWC, placement CSV, OBJ, PLY, STL, raw volume headers, TIFF)
//! names the file as the job gave it, the place in it (line and field, byte, page or
//! triangle) and what was expected there, and never repeats the file's text: each file
//! below holds a secret-looking token exactly where the reader stops, and the error must
//! not contain it (nor any other part of the file).

use lsfm::files::DataDir;
use lsfm::spec::Limits;
use std::path::{Path, PathBuf};

const SECRET: &str = "lsfm-secret-7f3a1c";
/// A secret that parses as an integer (an SWC id), which an error must not quote either.
const NUMERIC_SECRET: &str = "918273645";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn job(object: &str) -> String {
    format!(
        r#"{{ "version": 1,
  "sheet": {{ "thickness_um": 3.0 }},
  "objective": {{ "na": 0.5, "magnification": 20, "pixel_pitch_um": 6.5, "pixels": [8, 8] }},
  "channels": [ {{ "name": "GFP", "excitation_nm": 488, "photons": 1e10 }} ],
  "stack": {{ "z_um": [0.0] }}, "sampling": {{ "samples_per_pixel": 1 }},
  "specimen": {{ "voxel_size_um": 0.5, "size_um": [20, 20, 20], "objects": [ {object} ] }} }}"#
    )
}

/// The error the build gives for a file `name` holding `bytes`, named by `object`; it must
/// name the file and `place`, and hold neither secret.
fn check(d: &Path, name: &str, bytes: &[u8], object: &str, place: &str) {
    std::fs::write(d.join(name), bytes).unwrap();
    let e = lsfm::job::prepare(&job(object), &Limits::local(), &DataDir::confined(d))
        .err()
        .unwrap_or_else(|| panic!("{name}: a malformed file was accepted"));
    let text = e.to_string();
    let issues: Vec<String> = e.issues().iter().map(|i| i.to_string()).collect();
    for t in issues.iter().chain(std::iter::once(&text)) {
        assert!(
            !t.contains(SECRET) && !t.contains(NUMERIC_SECRET),
            "{name}: the error repeats the file: {t}"
        );
        assert!(t.contains(&format!("{name}: {place}")), "{name}: {t}");
    }
}

fn swc(file: &str) -> String {
    format!(r#"{{ "type": "swc", "file": "{file}", "dye": "EGFP", "concentration_uM": 1 }}"#)
}

fn mesh(file: &str) -> String {
    format!(r#"{{ "type": "mesh", "file": "{file}", "dye": "EGFP", "concentration_uM": 1 }}"#)
}

#[test]
fn swc_errors_name_line_and_field_and_never_quote_the_file() {
    let d = dir("parse-errors-swc");
    let s = SECRET;
    let n = NUMERIC_SECRET;
    check(
        &d,
        "value.swc",
        format!("1 1 0 0 0 5 -1\n2 3 1 {s} 0 1 1\n").as_bytes(),
        &swc("value.swc"),
        "line 2: field 4 (y): expected a finite number",
    );
    check(
        &d,
        "id.swc",
        format!("{n} 1 0 0 0 5 -1\n{n} 3 1 0 0 1 {n}\n").as_bytes(),
        &swc("id.swc"),
        "line 2: field 1 (id)",
    );
    check(
        &d,
        "parent.swc",
        format!("1 1 0 0 0 5 -1\n2 3 1 0 0 1 {n}\n").as_bytes(),
        &swc("parent.swc"),
        "line 2: field 7 (parent)",
    );
    check(
        &d,
        "columns.swc",
        format!("1 1 0 0 0 5 -1 {s}\n").as_bytes(),
        &swc("columns.swc"),
        "line 1: expected 7 fields",
    );
}

#[test]
fn placement_csv_errors_name_line_and_field_and_never_quote_the_file() {
    let d = dir("parse-errors-csv");
    std::fs::write(d.join("a.swc"), "1 1 0 0 0 5 -1\n").unwrap();
    check(
        &d,
        "place.csv",
        format!("a.swc,1,2,3\na.swc,1,{SECRET},3\n").as_bytes(),
        r#"{ "type": "tissue", "placement_csv": "place.csv", "dyes": ["EGFP"], "concentration_uM": 1 }"#,
        "line 2, field 3: expected a finite number",
    );
}

#[test]
fn mesh_errors_name_line_field_or_byte_and_never_quote_the_file() {
    let d = dir("parse-errors-mesh");
    let s = SECRET;
    check(
        &d,
        "vertex.obj",
        format!("v 0 0 0\nv 1 0 {s}\n").as_bytes(),
        &mesh("vertex.obj"),
        "line 2, field 4: expected three finite numbers",
    );
    check(
        &d,
        "face.obj",
        format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 {s}\n").as_bytes(),
        &mesh("face.obj"),
        "line 4, field 4: expected a face corner",
    );
    check(
        &d,
        "ascii.stl",
        format!("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 {s} 0\n").as_bytes(),
        &mesh("ascii.stl"),
        "line 4, field 3: expected three finite numbers",
    );
    let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    check(
        &d,
        "body.ply",
        format!("{head}0 0 0\n1 0 0\n0 1 {s}\n3 0 1 2\n").as_bytes(),
        &mesh("body.ply"),
        "line 12, field 3: expected a number",
    );
    check(
        &d,
        "format.ply",
        format!("ply\nformat {s} 1.0\nelement vertex 0\nend_header\n").as_bytes(),
        &mesh("format.ply"),
        "line 2: expected format ascii",
    );
    check(
        &d,
        "property.ply",
        format!("ply\nformat ascii 1.0\nelement vertex 1\nproperty {s} x\nend_header\n").as_bytes(),
        &mesh("property.ply"),
        "line 4: expected property TYPE NAME",
    );
}

#[test]
fn volume_errors_name_the_file_and_place_and_never_quote_it() {
    let d = dir("parse-errors-volume");
    let s = SECRET;
    std::fs::write(d.join("v.raw"), [1u8]).unwrap();
    let raw = r#"{ "type": "volume", "file": "v.raw", "voxel_size_um": [1, 1, 1], "dye": "EGFP", "concentration_uM": 1 }"#;
    // an unknown field: serde_json's own message would quote its name
    check(
        &d,
        "v.raw.json",
        format!("{{\"size\": [1, 1, 1],\n \"dtype\": \"uint8\", \"{s}\": 1}}").as_bytes(),
        raw,
        "line 2, field",
    );
    // a bad value: serde_json would quote the string
    check(
        &d,
        "v.raw.json",
        format!("{{\"size\": [1, 1, 1], \"dtype\": \"{s}\"}}").as_bytes(),
        raw,
        "the file: expected dtype",
    );
    check(
        &d,
        "v.raw.json",
        format!("{{\"size\": [1, 1, {s}], \"dtype\": \"uint8\"}}").as_bytes(),
        raw,
        "line 1, field",
    );
    // a TIFF whose first directory offset points past the end, the secret in its bytes
    let mut tiff = b"II*\0\xff\xff\x00\x00".to_vec();
    tiff.extend_from_slice(s.as_bytes());
    check(
        &d,
        "v.tif",
        &tiff,
        r#"{ "type": "volume", "file": "v.tif", "voxel_size_um": [1, 1, 1], "dye": "EGFP", "concentration_uM": 1 }"#,
        "",
    );
}
