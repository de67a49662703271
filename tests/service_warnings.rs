//! The service shows the build's warnings in the job's status, and refuses a specimen that
//! holds no dye with 422 naming `specimen.objects`.

use crate::service_common;

use serde_json::Value;
use service_common::*;

/// The tiny job with its sphere moved to `center` (the block is 40 × 40 × 20 µm about 0).
fn job_with_sphere_at(name: &str, center: [f64; 3], with_beads: bool) -> String {
    let mut j: Value = serde_json::from_str(&tiny_job(name)).unwrap();
    j["specimen"]["objects"][0]["center_um"] = serde_json::json!(center);
    if !with_beads {
        j["specimen"]["objects"].as_array_mut().unwrap().truncate(1);
    }
    j.to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn job_status_holds_the_warnings_and_a_dyeless_specimen_gets_422() {
    let s = TestServer::start("warnings", |_| {}).await;
    let c = client();
    // z from 5 to 17: past the face at z = 10
    let id = submit(
        &c,
        &s.base,
        &job_with_sphere_at("cropped", [0.0, 0.0, 11.0], true),
    )
    .await;
    let v = get_json(&c, &s.url(&format!("/v1/jobs/{id}"))).await;
    let w = v["warnings"].as_array().expect("warnings in the status");
    assert_eq!(w.len(), 1, "{v}");
    assert!(
        w[0].as_str()
            .unwrap()
            .starts_with("specimen.objects[0]: the sphere"),
        "{v}"
    );
    // the same job, nothing cropped: an empty list
    let id = submit(&c, &s.base, &tiny_job("inside")).await;
    let v = get_json(&c, &s.url(&format!("/v1/jobs/{id}"))).await;
    assert_eq!(v["warnings"], serde_json::json!([]), "{v}");
    // only the sphere, wholly outside: 422
    let r = c
        .post(s.url("/v1/jobs"))
        .header("content-type", "application/json")
        .body(job_with_sphere_at("outside", [0.0, 0.0, 40.0], false))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 422);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["issues"][0]["path"], "specimen.objects", "{v}");
    assert!(
        v["issues"][0]["message"]
            .as_str()
            .unwrap()
            .contains("holds no dye"),
        "{v}"
    );
    s.stop().await;
}
