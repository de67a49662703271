//! The Python client (clients/python) against a live server: its generated part is what
//! the pinned openapi-python-client makes of api/openapi.yaml, and tests/python/client_live.py
//! submits a bundled scene with it, follows the events through a connection cut in the
//! middle of an event, and reads the stack (OME-Zarr) and the sections (EXR and OME-Zarr)
//! into numpy; here all of that is held against the server's own files: the section EXRs
//! and summary.json in the job's folder, read with the exr crate.

use crate::service_common::TestServer;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const TOKEN: &str = "py-client-s3cret";

fn python() -> &'static str {
    option_env!("LSFM_PYTHON").unwrap_or("python3")
}

#[test]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with tests/python/requirements.txt (.ci/run makes the venv)"
)]
fn the_generated_python_client_is_what_the_openapi_document_generates() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("clients/python/generate.py");
    let out = Command::new(python())
        .arg(&script)
        .arg("--check")
        .output()
        .unwrap_or_else(|e| panic!("{}: {e}", python()));
    assert!(
        out.status.success(),
        "clients/python/lsfm_client/generated is not what the generator makes of api/openapi.yaml \
         (run python clients/python/generate.py):\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every channel of an EXR on disk by name, f32 and u32 samples alike.
fn exr_file(path: &Path) -> Vec<(String, exr::prelude::FlatSamples)> {
    let img = exr::prelude::read_all_flat_layers_from_file(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.clone()))
        .collect()
}

fn le_f32(path: &Path) -> Vec<f32> {
    crate::common::read_le(path, f32::from_le_bytes)
}

fn le_u32(path: &Path) -> Vec<u32> {
    crate::common::read_le(path, u32::from_le_bytes)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with tests/python/requirements.txt (.ci/run makes the venv)"
)]
async fn the_python_client_follows_a_job_across_a_cut_and_reads_what_the_server_wrote() {
    let srv = TestServer::start("python-client", |c| c.token = Some(TOKEN.into())).await;
    let scratch = crate::common::scratch("python-client");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/two-colour.json");
    let args: Vec<std::ffi::OsString> = vec![
        srv.base.clone().into(),
        TOKEN.into(),
        scene.into(),
        scratch.clone().into(),
    ];
    let t0 = Instant::now();
    let v = tokio::task::spawn_blocking(move || {
        let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        crate::common::run_python("client_live.py", &refs)
    })
    .await
    .unwrap();
    let elapsed = t0.elapsed();
    let id = v["id"].as_str().unwrap();
    let dir: PathBuf = srv.data.join("jobs").join(id).join("out");
    let summary = crate::common::read_json(&dir.join("summary.json"));
    let job = &v["job"];
    let channels: Vec<&str> = job["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    let n = summary["sections_total"].as_u64().unwrap() as usize;
    let (w, h) = (
        summary["image"]["width"].as_u64().unwrap() as usize,
        summary["image"]["height"].as_u64().unwrap() as usize,
    );
    assert_eq!(v["status"], "done", "{v}");
    assert_eq!(summary["sections_done"].as_u64(), Some(n as u64));
    assert!(n >= 3, "the scene needs sections after the cut: {n}");

    // the events: each section exactly once, one terminal event, `done`, last
    let events = v["events"].as_array().unwrap();
    let names: Vec<&str> = events.iter().map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(names.last(), Some(&"done"), "{names:?}");
    assert_eq!(
        names
            .iter()
            .filter(|n| ["done", "failed", "cancelled"].contains(n))
            .count(),
        1,
        "{names:?}"
    );
    let mut sections: Vec<u64> = events
        .iter()
        .filter(|e| e["name"] == "section")
        .map(|e| e["data"]["index"].as_u64().unwrap())
        .collect();
    sections.sort_unstable();
    assert_eq!(sections, (0..n as u64).collect::<Vec<_>>(), "{names:?}");
    for e in events.iter().filter(|e| e["name"] == "section") {
        let k = e["data"]["index"].as_u64().unwrap();
        assert_eq!(e["data"]["url"], format!("/v1/jobs/{id}/sections/{k}"));
    }
    // the cut: one connection broken inside the second section event, before the end; the
    // client had section 0 from it, not section 1 (half an event is no event), and got
    // the rest on one new connection, whose snapshot sent section 0 again: left out
    let cut = &v["proxy"]["cut"];
    assert_eq!(cut["section_events_begun"], 2, "{v}");
    assert_eq!(cut["terminal_relayed"], false, "{v}");
    assert_eq!(v["reconnects"], 1, "{v}");
    assert_eq!(v["proxy"]["connections"], 2, "{v}");
    let on = |conn: u64| -> Vec<&Value> {
        events
            .iter()
            .filter(|e| e["connection"].as_u64() == Some(conn))
            .collect()
    };
    let before: Vec<u64> = on(0)
        .iter()
        .filter(|e| e["name"] == "section")
        .map(|e| e["data"]["index"].as_u64().unwrap())
        .collect();
    assert_eq!(before, [0], "{names:?}");
    let after = on(1);
    assert_eq!(
        after[0]["name"], "progress",
        "the snapshot comes first: {v}"
    );
    // sections 0 and 1 were done when the cut came: the snapshot has both
    assert!(
        after[0]["data"]["sections_done"].as_u64().unwrap() >= 2,
        "{v}"
    );
    assert_eq!(v["repeats"], 1, "section 0, in the snapshot again: {v}");

    // the stack: channels × z × y × x of the job, in its channels' order, and its scale
    // the z step and the pixel size summary.json gives
    let s = &v["stack"];
    assert_eq!(s["shape"], serde_json::json!([channels.len(), n, h, w]));
    assert_eq!(s["labels_shape"], serde_json::json!([n, h, w]));
    assert_eq!(s["dtype"], "float32");
    assert_eq!(s["channels"], serde_json::json!(channels));
    assert_eq!(s["axes"], serde_json::json!(["c", "z", "y", "x"]));
    let px = summary["image"]["pixel_size_um"].as_f64().unwrap();
    let z: Vec<f64> = summary["sections_z_um"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let step = z[1] - z[0];
    // the store's scale is computed from the same f64s (the job's pitch, magnification and
    // step): equal to rounding
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let scale: Vec<f64> = s["scale"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        scale.len() == 4
            && scale[0] == 1.0
            && close(scale[1], step)
            && close(scale[2], px)
            && close(scale[3], px),
        "{scale:?}: step {step}, pixel {px}"
    );
    assert!(close(s["pixel_size_um"].as_f64().unwrap(), px));
    assert!(close(s["z_step_um"].as_f64().unwrap(), step));

    // every value: the stack, each section's EXR and each section from the store, as the
    // client read them, equal the job's EXR files on the server's disk
    let stack = le_f32(&scratch.join("stack.f32"));
    let labels = le_u32(&scratch.join("labels.u32"));
    let plane = w * h;
    let mut lit = 0;
    for k in 0..n {
        let disk = exr_file(&dir.join(format!("section-{k:04}.exr")));
        let mut exr_names: Vec<&str> = disk.iter().map(|(n, _)| n.as_str()).collect();
        exr_names.sort_unstable();
        let mut client_exr: Vec<&str> = v["sections"][format!("exr-{k}")]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        client_exr.sort_unstable();
        assert_eq!(client_exr, exr_names, "section {k}: the EXR's channels");
        for (name, samples) in &disk {
            match samples {
                exr::prelude::FlatSamples::F32(want) => {
                    let got = le_f32(&scratch.join(format!("exr-{k}-{name}.f32")));
                    assert_eq!(&got, want, "EXR section {k} {name}");
                    if let Some(c) = channels.iter().position(|c| *c == name.as_str()) {
                        let zarr = le_f32(&scratch.join(format!("zarr-{k}-{name}.f32")));
                        assert_eq!(&zarr, want, "zarr section {k} {name}");
                        let at = (c * n + k) * plane;
                        assert_eq!(&stack[at..at + plane], want.as_slice(), "stack {k} {name}");
                        lit += want.iter().filter(|&&x| x > 0.0).count();
                    }
                }
                exr::prelude::FlatSamples::U32(want) => {
                    assert_eq!(name, "label");
                    let got = le_u32(&scratch.join(format!("exr-{k}-label.u32")));
                    assert_eq!(&got, want, "EXR section {k} label");
                    let zarr = le_u32(&scratch.join(format!("zarr-{k}-label.u32")));
                    assert_eq!(&zarr, want, "zarr section {k} label");
                    assert_eq!(&labels[k * plane..(k + 1) * plane], want.as_slice());
                }
                _ => panic!("{name}: neither float32 nor uint32"),
            }
        }
    }
    assert!(lit > 0, "an image with light in it");
    assert!(labels.iter().any(|&l| l != 0), "labels in the sections");
    // a wrong token: the client raises the server's 403
    assert_eq!(v["wrong_token"]["status"], 403, "{v}");
    eprintln!("the client's run took {elapsed:?}");
    srv.stop().await;
}
