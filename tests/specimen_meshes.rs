//! Mesh voxelization against exact volumes: thin closed cylinders (the polygon prism's
//! exact volume, so the facets' area deficit is not mistaken for coverage error), in
//! several orientations and offsets from the voxel lattice; non-manifold meshes (duplicate
//! faces, edges shared by three or four faces); and each mesh's volume in specimen.json.
//! The coverage model is docs/physics.md §4.1.

use crate::common;

use lsfm::files::DataDir;
use lsfm::physics::units::MOLECULES_PER_UM3_PER_UM;
use lsfm::spec::Limits;
use serde_json::{json, Value};
use std::fmt::Write;
use std::path::Path;

/// A closed cylinder of `n` facets, circumradius `r`, from z = −h/2 to h/2, outward, as OBJ.
fn cylinder_obj(n: usize, r: f64, h: f64) -> String {
    let mut s = String::new();
    for z in [-h / 2.0, h / 2.0] {
        for j in 0..n {
            let a = std::f64::consts::TAU * j as f64 / n as f64;
            let _ = writeln!(s, "v {} {} {z}", r * a.cos(), r * a.sin());
        }
    }
    let _ = writeln!(s, "v 0 0 {}\nv 0 0 {}", -h / 2.0, h / 2.0);
    let (bottom, top) = (2 * n + 1, 2 * n + 2);
    for j in 0..n {
        let (a, b) = (1 + j, 1 + (j + 1) % n);
        let _ = writeln!(s, "f {a} {b} {} {}", b + n, a + n);
        let _ = writeln!(s, "f {bottom} {b} {a}");
        let _ = writeln!(s, "f {top} {} {}", a + n, b + n);
    }
    s
}

/// The polygon prism's exact volume: n/2 r² sin(2π/n) × h.
fn prism_volume(n: usize, r: f64, h: f64) -> f64 {
    0.5 * n as f64 * r * r * (std::f64::consts::TAU / n as f64).sin() * h
}

/// Builds a specimen of `objects` (files in `d`) on a 30 µm block at `voxel` µm and returns
/// specimen.json.
fn export(d: &Path, voxel: f64, objects: Value) -> Value {
    let mut j = common::minimal_job();
    common::set(&mut j, "/specimen/size_um", json!([30, 30, 30]));
    common::set(&mut j, "/specimen/voxel_size_um", json!(voxel));
    common::set(&mut j, "/specimen/objects", objects);
    let spec = lsfm::spec::load(&j.to_string(), &Limits::local()).unwrap();
    lsfm::commands::specimen::export(&spec, &DataDir::confined(d), &d.join("out"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Σ coverage × voxel volume of label 1, from the molecules in specimen.json's label table
/// (concentration 1 µM): the grid itself, not the filler's own sum.
fn covered_volume(s: &Value) -> f64 {
    let l = &s["labels"][0];
    assert_eq!(l["label"], 1, "{s}");
    l["molecules"].as_f64().unwrap() / MOLECULES_PER_UM3_PER_UM
}

fn mesh(file: &str, position: [f64; 3], rotation: [f64; 3]) -> Value {
    json!({ "type": "mesh", "file": file, "position_um": position, "rotation_deg": rotation,
            "dye": "EGFP", "concentration_uM": 1, "label": 1 })
}

/// Relative errors of a cylinder's covered volume, over orientations and lattice offsets.
fn cylinder_errors(tag: &str, r: f64, voxel: f64) -> Vec<f64> {
    let d = common::scratch(tag);
    let (n, h) = (96, 16.0);
    std::fs::write(d.join("cyl.obj"), cylinder_obj(n, r, h)).unwrap();
    let exact = prism_volume(n, r, h);
    let cases: [([f64; 3], [f64; 3]); 6] = [
        ([0.0; 3], [0.0; 3]),
        ([0.13, 0.29, 0.07], [0.0; 3]),
        ([0.0; 3], [0.0, 90.0, 0.0]),
        ([0.21, 0.11, 0.37], [90.0, 0.0, 0.0]),
        ([0.0; 3], [33.0, 47.0, 0.0]),
        ([0.31, 0.05, 0.17], [71.0, 12.0, 25.0]),
    ];
    let mut errs = Vec::new();
    for (pos, rot) in cases {
        let s = export(&d, voxel, json!([mesh("cyl.obj", pos, rot)]));
        let m = &s["meshes"][0];
        let mesh_volume = m["mesh_volume_um3"].as_f64().unwrap();
        assert!((mesh_volume / exact - 1.0).abs() < 1e-9, "{m}");
        let covered = covered_volume(&s);
        let own = m["voxelized_volume_um3"].as_f64().unwrap();
        assert!((own / covered - 1.0).abs() < 1e-5, "{own} vs {covered}");
        let e = covered / exact - 1.0;
        println!("r {r} µm, voxel {voxel} µm, position {pos:?}, rotation {rot:?}: covered {covered:.4} µm³, exact {exact:.4} µm³, error {:+.2} %", 100.0 * e);
        errs.push(e);
    }
    errs
}

#[test]
fn a_cylinder_two_voxels_across_is_covered_within_3_percent() {
    // r = 0.5 µm at 0.5 µm voxels. The coverage is unbiased (docs/physics.md §4.1), and a
    // ray's inside length is exact; what remains is the spread of 4 × 4 jittered rays per
    // voxel column over the few columns the cylinder's outline crosses. The tolerance 3 %
    // is the issue's; the errors measured are listed by the test's output.
    for e in cylinder_errors("mesh-cylinder-2vox", 0.5, 0.5) {
        assert!(e.abs() < 0.03, "{:+.2} %", 100.0 * e);
    }
}

#[test]
fn a_thinner_cylinder_is_not_biased_high() {
    // r = 0.3 µm at 0.5 µm voxels: 1.2 voxels across, 24.5 % too large with the earlier
    // distance-ramp coverage. Mean over the six placements within 3 %, each within 6 %
    // (fewer jittered rays cross so thin an outline, so the spread per placement is larger).
    let errs = cylinder_errors("mesh-cylinder-thin", 0.3, 0.5);
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    assert!(mean.abs() < 0.03, "mean {:+.2} %", 100.0 * mean);
    for e in errs {
        assert!(e.abs() < 0.06, "{:+.2} %", 100.0 * e);
    }
}

/// A 4 µm cube about `c`, outward, as OBJ lines (vertex indices from `base` + 1).
fn cube(c: [f64; 3], half: f64, base: usize, faces_twice: bool) -> (String, String) {
    let mut v = String::new();
    for k in 0..8 {
        let p = [k & 1, (k >> 1) & 1, (k >> 2) & 1].map(|b| if b == 1 { half } else { -half });
        let _ = writeln!(v, "v {} {} {}", c[0] + p[0], c[1] + p[1], c[2] + p[2]);
    }
    // corners: bit 0 x, bit 1 y, bit 2 z
    let quads = [
        [0, 2, 3, 1], // z−
        [4, 5, 7, 6], // z+
        [0, 1, 5, 4], // y−
        [2, 6, 7, 3], // y+
        [0, 4, 6, 2], // x−
        [1, 3, 7, 5], // x+
    ];
    let mut f = String::new();
    for q in quads {
        for _ in 0..if faces_twice { 2 } else { 1 } {
            let i = q.map(|k| base + k + 1);
            let _ = writeln!(f, "f {} {} {} {}", i[0], i[1], i[2], i[3]);
        }
    }
    (v, f)
}

/// A cube of half-edge `half` about `c` with its four sides split at mid-height and an inner
/// face there, as OBJ: vertex (i, j, l) is corner x = i, y = j at level l of 0, 1, 2.
fn split_cube(c: [f64; 3], half: f64) -> String {
    let mut s = String::new();
    for l in 0..3 {
        for j in 0..2 {
            for i in 0..2 {
                let at = |b: usize, k: usize| c[k] + if b == 1 { half } else { -half };
                let z = c[2] - half + l as f64 * half;
                let _ = writeln!(s, "v {} {} {z}", at(i, 0), at(j, 1));
            }
        }
    }
    let id = |i: usize, j: usize, l: usize| 1 + i + 2 * j + 4 * l;
    let mut quad = |q: [usize; 4]| {
        let _ = writeln!(s, "f {} {} {} {}", q[0], q[1], q[2], q[3]);
    };
    quad([id(0, 0, 0), id(0, 1, 0), id(1, 1, 0), id(1, 0, 0)]);
    quad([id(0, 0, 2), id(1, 0, 2), id(1, 1, 2), id(0, 1, 2)]);
    quad([id(0, 0, 1), id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)]);
    for l in 0..2 {
        quad([id(0, 0, l), id(1, 0, l), id(1, 0, l + 1), id(0, 0, l + 1)]);
        quad([id(0, 1, l), id(0, 1, l + 1), id(1, 1, l + 1), id(1, 1, l)]);
        quad([id(0, 0, l), id(0, 0, l + 1), id(0, 1, l + 1), id(0, 1, l)]);
        quad([id(1, 0, l), id(1, 1, l), id(1, 1, l + 1), id(1, 0, l + 1)]);
    }
    s
}

#[test]
fn non_manifold_meshes_are_read_as_their_winding_number_allows() {
    let d = common::scratch("mesh-non-manifold");
    let off = [0.13, 0.21, 0.08];
    // every face twice: winding number 2 inside, the same solid
    let (v, f) = cube(off, 2.0, 0, true);
    std::fs::write(d.join("twice.obj"), format!("{v}{f}")).unwrap();
    // two cubes sharing a face (its edges used by four faces): a 8 × 4 × 4 box
    let (v1, f1) = cube([off[0] - 2.0, off[1], off[2]], 2.0, 0, false);
    let (v2, f2) = cube([off[0] + 2.0, off[1], off[2]], 2.0, 8, false);
    std::fs::write(d.join("pair.obj"), format!("{v1}{v2}{f1}{f2}")).unwrap();
    // a cube split by an inner face at mid-height, its sides split there too: the inner
    // face's edges are each shared by three faces. The winding number is 1 ± the inner
    // face's solid angle / 4π, above ½ throughout: the cube
    std::fs::write(d.join("split.obj"), split_cube(off, 2.0)).unwrap();
    for (file, expected) in [
        ("twice.obj", 64.0),
        ("pair.obj", 128.0),
        ("split.obj", 64.0),
    ] {
        let s = export(&d, 0.5, json!([mesh(file, [0.0; 3], [0.0; 3])]));
        let covered = covered_volume(&s);
        println!("{file}: covered {covered:.3} µm³, expected {expected} µm³");
        // faces off the lattice by a fraction of a voxel: boundary voxels are partial, and
        // 16 jittered rays per column estimate each; 1 % covers their spread over 100+
        // boundary columns
        assert!(
            (covered / expected - 1.0).abs() < 0.01,
            "{file}: {covered} vs {expected}"
        );
    }
}

#[test]
fn specimen_json_reports_each_meshs_volume() {
    let d = common::scratch("mesh-volume-report");
    let (v, f) = cube([0.0; 3], 2.0, 0, false);
    std::fs::write(d.join("cube.obj"), format!("{v}{f}")).unwrap();
    let s = export(&d, 0.5, json!([mesh("cube.obj", [0.0; 3], [0.0; 3])]));
    let m = &s["meshes"][0];
    assert_eq!(m["source"], "cube.obj", "{m}");
    assert_eq!(m["label"], 1, "{m}");
    assert_eq!(m["crop"], "inside", "{m}");
    assert!(
        (m["mesh_volume_um3"].as_f64().unwrap() - 64.0).abs() < 1e-9,
        "{m}"
    );
    // faces on voxel faces: every voxel wholly in or out
    assert!(
        (m["voxelized_volume_um3"].as_f64().unwrap() - 64.0).abs() < 1e-9,
        "{m}"
    );
}
