//! `GET /v1/jobs/{id}/zarr/{path}`: a job's stack.ome.zarr as a static store over HTTP
//! (docs/formats.md §4.2): zarr-python opens it by URL and reads what the EXRs hold; byte
//! ranges, ETags, 404 for a key that is not there or leaves the store, 416 for a range
//! outside the object, and CORS headers only for the origins the service allows.

use crate::service_common::{client, exr_channel, submit, tiny_job, wait_job, TestServer};
use std::time::Duration;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_s_ome_zarr_is_served_with_ranges_etags_and_cors() {
    let srv = TestServer::start("zarr-http", |c| {
        c.cors_origins = vec!["http://viewer.example".into()]
    })
    .await;
    let c = client();
    let id = submit(&c, &srv.base, &tiny_job("zarr-http")).await;
    wait_job(&c, &srv.base, &id, Duration::from_secs(60), |v| {
        v["status"] == "done"
    })
    .await;
    let url = |k: &str| srv.url(&format!("/v1/jobs/{id}/zarr/{k}"));
    // the group's metadata, with its ETag and no CORS headers for an unknown origin
    let r = c
        .get(url("zarr.json"))
        .header("origin", "http://evil.example")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.headers().get("access-control-allow-origin").is_none());
    assert_eq!(r.headers()["content-type"], "application/json");
    let etag = r.headers()["etag"].to_str().unwrap().to_string();
    let whole = r.bytes().await.unwrap();
    assert!(String::from_utf8_lossy(&whole).contains("\"multiscales\""));
    // an allowed origin gets them
    let r = c
        .get(url("zarr.json"))
        .header("origin", "http://viewer.example")
        .send()
        .await
        .unwrap();
    assert_eq!(
        r.headers()["access-control-allow-origin"],
        "http://viewer.example"
    );
    // If-None-Match: 304
    let r = c
        .get(url("zarr.json"))
        .header("if-none-match", &etag)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 304);
    // a byte range: 206 with those bytes; outside the object: 416
    let r = c
        .get(url("zarr.json"))
        .header("range", "bytes=2-9")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 206);
    assert_eq!(
        r.headers()["content-range"].to_str().unwrap(),
        format!("bytes 2-9/{}", whole.len())
    );
    assert_eq!(r.bytes().await.unwrap(), whole[2..10]);
    let r = c
        .get(url("zarr.json"))
        .header("range", format!("bytes={}-", whole.len()))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 416);
    assert_eq!(
        r.headers()["content-range"].to_str().unwrap(),
        format!("bytes */{}", whole.len())
    );
    // keys that are not there, or would leave the store: 404
    for k in [
        "nope.json",
        "0/c/9/9/9/9",
        "..%2Fjob.json",
        "0/../../job.json",
    ] {
        let r = c.get(url(k)).send().await.unwrap();
        assert_eq!(r.status(), 404, "{k}");
    }
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with tests/python/requirements.txt (.ci/run makes the venv)"
)]
async fn zarr_python_opens_a_job_by_url_and_reads_the_sections() {
    let srv = TestServer::start("zarr-python-http", |_| {}).await;
    let c = client();
    let id = submit(&c, &srv.base, &tiny_job("zarr-python-http")).await;
    wait_job(&c, &srv.base, &id, Duration::from_secs(60), |v| {
        v["status"] == "done"
    })
    .await;
    let url = srv.url(&format!("/v1/jobs/{id}/zarr"));
    run_zarr_python(&srv, &c, &id, &url).await;
    srv.stop().await;
}

async fn run_zarr_python(srv: &TestServer, c: &reqwest::Client, id: &str, store_url: &str) {
    let url = std::ffi::OsString::from(store_url.trim_end_matches('/'));
    let v = tokio::task::spawn_blocking(move || {
        crate::common::run_python("read_ome_zarr_http.py", &[url.as_os_str()])
    })
    .await
    .unwrap();
    assert_eq!(v["shape"], serde_json::json!([1, 4, 32, 32]));
    for k in 0..4 {
        let exr = c
            .get(srv.url(&format!("/v1/jobs/{id}/sections/{k}")))
            .send()
            .await
            .unwrap()
            .bytes()
            .await
            .unwrap();
        let exr::image::FlatSamples::F32(px) = exr_channel(&exr, "GFP") else {
            panic!("float channel")
        };
        let want: f64 = px.iter().map(|&x| x as f64).sum();
        let got = v["plane_sums"][0][k].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "section {k}: {got} {want}"
        );
    }
}
