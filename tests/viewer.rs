//! The viewer page at `/` (viewer/, src/service/viewer.rs) and the raw pixels it reads
//! (`GET /v1/jobs/{id}/sections/{k}/pixels/{layer}`): served without the token while /v1
//! keeps needing it, the pixels equal the EXR's, bad layers and sections refused; and the
//! page itself in a real Chromium (Playwright), submitting a job through the page.

use crate::service_common::{client, exr_channel, job, TestServer};
use serde_json::Value;
use std::time::Duration;

const TOKEN: &str = "viewer-s3cret";

async fn submit_with_token(c: &reqwest::Client, base: &str, body: &str) -> String {
    let r = c
        .post(format!("{base}/v1/jobs"))
        .bearer_auth(TOKEN)
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = r.status();
    let v: Value = r.json().await.unwrap();
    assert_eq!(status, 202, "{v}");
    v["id"].as_str().unwrap().to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_is_open_and_the_pixels_it_reads_equal_the_exr() {
    let srv = TestServer::start("viewer-routes", |c| c.token = Some(TOKEN.into())).await;
    let c = client();
    // the page and its assets need no token; the API still does
    let r = c.get(srv.url("/")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/html"));
    let csp = r.headers()["content-security-policy"].to_str().unwrap();
    assert!(csp.contains("script-src 'self'"), "{csp}");
    assert!(r.text().await.unwrap().contains("/viewer/app.js"));
    let r = c.get(srv.url("/viewer/app.js")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.text().await.unwrap().contains("textContent"));
    let scenes: Value = c
        .get(srv.url("/viewer/scenes.json"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let files: Vec<&str> = scenes["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["file"].as_str().unwrap())
        .collect();
    assert!(files.contains(&"gfp-beads.json"), "{files:?}");
    let r = c.get(srv.url("/viewer/nope.js")).send().await.unwrap();
    assert_eq!(r.status(), 404);
    assert_eq!(
        c.get(srv.url("/v1/jobs")).send().await.unwrap().status(),
        401
    );

    let id = submit_with_token(&c, &srv.base, &job("viewer-pixels", 24, 4, 3)).await;
    let authed = client();
    let get = |path: String| {
        let req = authed.get(srv.url(&path)).bearer_auth(TOKEN);
        async move { req.send().await.unwrap() }
    };
    wait_job_authed(&authed, &srv, &id).await;
    let exr = get(format!("/v1/jobs/{id}/sections/1"))
        .await
        .bytes()
        .await
        .unwrap();
    let r = get(format!("/v1/jobs/{id}/sections/1/pixels/0")).await;
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["x-lsfm-width"], "24");
    assert_eq!(r.headers()["x-lsfm-height"], "24");
    assert_eq!(r.headers()["x-lsfm-sample-type"], "float32");
    let raw = r.bytes().await.unwrap();
    let got: Vec<f32> = raw
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let exr::image::FlatSamples::F32(want) = exr_channel(&exr, "GFP") else {
        panic!("GFP is float32")
    };
    assert_eq!(got, want);
    assert!(got.iter().any(|&v| v > 0.0));
    let r = get(format!("/v1/jobs/{id}/sections/1/pixels/label")).await;
    assert_eq!(r.headers()["x-lsfm-sample-type"], "uint32");
    let raw = r.bytes().await.unwrap();
    let got: Vec<u32> = raw
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let exr::image::FlatSamples::U32(want) = exr_channel(&exr, "label") else {
        panic!("label is uint32")
    };
    assert_eq!(got, want);
    // bad input: a clear 4xx
    for (path, status, words) in [
        ("sections/1/pixels/GFP", 400, "layer"),
        ("sections/1/pixels/1", 404, "no channel 1"),
        ("sections/3/pixels/0", 404, "no section 3"),
    ] {
        let r = get(format!("/v1/jobs/{id}/{path}")).await;
        assert_eq!(r.status(), status, "{path}");
        let v: Value = r.json().await.unwrap();
        assert!(v["error"].as_str().unwrap().contains(words), "{path}: {v}");
    }
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/sections/1/pixels/0")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 401);
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_chromium)),
    ignore = "needs LSFM_PYTHON (with playwright, tests/python/requirements.txt) and LSFM_CHROMIUM (the OS's Chromium, e.g. /usr/bin/chromium): .ci/run sets both"
)]
async fn a_job_submitted_through_the_page_is_drawn_in_chromium() {
    let srv = TestServer::start("viewer-browser", |c| c.token = Some(TOKEN.into())).await;
    let name = "<img src=x onerror=\"window.__xss=1\">&amp; beads";
    let job_text = job(name, 32, 4, 3);
    let args: Vec<std::ffi::OsString> = vec![
        srv.base.clone().into(),
        TOKEN.into(),
        option_env!("LSFM_CHROMIUM").unwrap_or("chromium").into(),
        job_text.into(),
    ];
    let v = tokio::task::spawn_blocking(move || {
        let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        crate::common::run_python("viewer_browser.py", &refs)
    })
    .await
    .unwrap();
    assert_eq!(v["scene_name"], "gfp-beads", "{v}");
    assert!(v["refusal"].as_str().unwrap().contains("specimen"), "{v}");
    // the section: drawn at the sensor's size, not blank
    let s = &v["section"];
    assert_eq!(
        (s["width"].as_u64(), s["height"].as_u64()),
        (Some(32), Some(32))
    );
    assert!(s["levels"].as_u64().unwrap() > 10, "{v}");
    assert!(s["lit"].as_f64().unwrap() > 0.05, "{v}");
    assert_eq!(s["coloured"], 0.0, "grey without the overlay: {v}");
    assert!(v["overlay"]["coloured"].as_f64().unwrap() > 0.01, "{v}");
    // the spectra: each curve drawn inside the plot
    for curve in ["emitted", "film_unfiltered", "film_filtered"] {
        assert!(v["spectra"][curve].as_u64().unwrap() > 30, "{curve}: {v}");
    }
    // the name with markup in it is shown as text, and nothing of it ran
    let e = &v["escaping"];
    assert_eq!(e["images"], 0, "{v}");
    assert_eq!(e["in_list"], true, "{v}");
    assert!(e["title"].as_str().unwrap().starts_with(name), "{v}");
    assert_eq!(e["script_ran"], false, "{v}");
    assert_eq!(v["errors"], serde_json::json!([]), "{v}");
    let c = client();
    let jobs: Value = c
        .get(srv.url("/v1/jobs"))
        .bearer_auth(TOKEN)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = jobs["jobs"][0]["id"].as_str().unwrap().to_string();
    let done = wait_job_authed(&c, &srv, &id).await;
    assert_eq!(done["name"], name);
    srv.stop().await;
}

async fn wait_job_authed(c: &reqwest::Client, srv: &TestServer, id: &str) -> Value {
    let t0 = std::time::Instant::now();
    loop {
        let v: Value = c
            .get(srv.url(&format!("/v1/jobs/{id}")))
            .bearer_auth(TOKEN)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if v["status"] == "done" {
            return v;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "{v}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}
