//! Helpers shared by the integration tests: a tiny valid job spec to mutate, scratch
//! directories, and the reference-data directory ($LSFM_REFERENCE_DIR: the reference data
//! set, kept outside the repository and never copied here).
//!
//! Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use lsfm::spec::{self, Limits, SpecIssue};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The smallest job that names only the required fields (docs/jobspec.md §3): one EGFP
/// box, one channel given in photons, one section, 1 sample per pixel.
pub fn minimal_job() -> Value {
    json!({
        "version": 1,
        "specimen": {
            "voxel_size_um": 1.0,
            "size_um": [8, 6, 4],
            "objects": [
                { "type": "box", "center_um": [0, 0, 0], "size_um": [2, 2, 2],
                  "dye": "EGFP", "concentration_uM": 1.0 }
            ]
        },
        "sheet": { "thickness_um": 2.0 },
        "objective": { "na": 0.5, "magnification": 10, "pixel_pitch_um": 10.0,
                       "pixels": [8, 6] },
        "channels": [ { "name": "GFP", "excitation_nm": 488, "photons": 1e10 } ],
        "stack": { "z_um": [0.5] },
        "sampling": { "samples_per_pixel": 1 }
    })
}

/// Sets the value at a JSON pointer (`/sheet/thickness_um`), creating the last key of an
/// object if it is not there.
pub fn set(job: &mut Value, pointer: &str, v: Value) {
    let (parent, key) = pointer.rsplit_once('/').expect("pointer starts with /");
    let p = job
        .pointer_mut(parent)
        .unwrap_or_else(|| panic!("no {parent} in the job"));
    match p {
        Value::Object(m) => {
            m.insert(key.to_string(), v);
        }
        Value::Array(a) => {
            let i: usize = key.parse().expect("array index");
            a[i] = v;
        }
        other => panic!("{parent} is not a container: {other}"),
    }
}

/// Removes the key at a JSON pointer (it must exist).
pub fn remove(job: &mut Value, pointer: &str) {
    let (parent, key) = pointer.rsplit_once('/').expect("pointer starts with /");
    let m = job
        .pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .unwrap_or_else(|| panic!("no object {parent} in the job"));
    assert!(m.remove(key).is_some(), "no {pointer} to remove");
}

/// A fresh, empty scratch directory for one test, under Cargo's per-target temp dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("lsfm-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Renders `job` in process into a fresh scratch directory named `name`: its summary.json
/// and the directory.
pub fn render_fresh(job: &Value, name: &str) -> (Value, PathBuf) {
    let dir = scratch(name);
    let mut p = lsfm::job::prepare(
        &job.to_string(),
        &Limits::default(),
        &lsfm::files::DataDir::confined(&dir),
    )
    .expect("valid job");
    lsfm::job::run_to_dir(&mut p, &dir, &Default::default(), false, |_| {}).expect("renders");
    (read_json(&dir.join("summary.json")), dir)
}

/// The reference data directory of `LSFM_REFERENCE_DIR`. Tests that call this are marked
/// `#[cfg_attr(not(lsfm_reference_data), ignore = …)]` (build.rs sets the cfg when the
/// variable is set at build time), so here it must be there: a missing or wrong directory
/// fails the test instead of skipping it.
pub fn reference_dir() -> PathBuf {
    let d = std::env::var_os("LSFM_REFERENCE_DIR")
        .filter(|d| !d.is_empty())
        .unwrap_or_else(|| panic!("LSFM_REFERENCE_DIR was set at build time but is not set now"));
    let p = PathBuf::from(d);
    assert!(
        p.is_dir(),
        "LSFM_REFERENCE_DIR={} is not a directory",
        p.display()
    );
    p
}

/// Reads a two-column `wavelength_nm,value` CSV with a header line.
pub fn read_csv(path: &Path) -> Vec<[f64; 2]> {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    text.lines()
        .filter_map(|l| {
            let mut it = l.split(',').map(str::trim);
            let a = it.next()?.parse::<f64>().ok()?;
            let b = it.next()?.parse::<f64>().ok()?;
            Some([a, b])
        })
        .collect()
}

/// Reads a JSON file.
pub fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs the `lsfm` binary with `args` in `cwd`, with no backtrace asked for (so that a
/// panic shows as one, see [`assert_no_panic`]).
pub fn run_lsfm(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run lsfm")
}

/// A command's stderr shows no panic: bad input is an error message, never a crash.
pub fn assert_no_panic(stderr: &str) {
    for bad in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        assert!(!stderr.contains(bad), "stderr has {bad:?}:\n{stderr}");
    }
}

/// All issues of a job that must be refused.
pub fn issues(job: &Value) -> Vec<SpecIssue> {
    match spec::load(&job.to_string(), &Limits::default()) {
        Ok(_) => panic!("job was accepted but must be refused:\n{job:#}"),
        Err(e) => e.issues(),
    }
}

/// The one issue of a job with exactly one fault; checks its path and that its message
/// contains every fragment (the expected range, the value given).
pub fn sole_issue(job: &Value, path: &str, fragments: &[&str]) -> SpecIssue {
    let all = issues(job);
    assert_eq!(all.len(), 1, "expected one issue at {path}, got {all:?}");
    let i = all.into_iter().next().unwrap();
    assert_eq!(i.path, path, "wrong path in {i:?}");
    for f in fragments {
        assert!(i.message.contains(f), "{i:?} does not say {f:?}");
    }
    // the one-line form users see starts with the path
    assert!(i.to_string().starts_with(path), "{i}");
    i
}

/// Channel `name` of section k's EXR in `dir` (the expected photoelectrons, f32, row-major).
pub fn exr_channel(dir: &Path, k: usize, name: &str) -> Vec<f32> {
    let path = dir.join(format!("section-{k:04}.exr"));
    let img = exr::prelude::read_all_flat_layers_from_file(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .and_then(|c| match &c.sample_data {
            exr::prelude::FlatSamples::F32(v) => Some(v.clone()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no f32 channel {name} in {}", path.display()))
}

/// Runs tests/python/`script` with `args` under `LSFM_PYTHON` (the interpreter the build saw:
/// the tests that call this are ignored without it), asserting it succeeds; its stdout as
/// JSON.
pub fn run_python(script: &str, args: &[&std::ffi::OsStr]) -> Value {
    let python = option_env!("LSFM_PYTHON").unwrap_or("python3");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python")
        .join(script);
    let out = Command::new(python)
        .arg(&path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{python}: {e}"));
    assert!(
        out.status.success(),
        "{script} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{script}'s JSON: {e}"))
}

/// A little-endian file of 4-byte values, as `f` reads each.
pub fn read_le<T>(path: &Path, f: fn([u8; 4]) -> T) -> Vec<T> {
    std::fs::read(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .chunks_exact(4)
        .map(|b| f([b[0], b[1], b[2], b[3]]))
        .collect()
}
