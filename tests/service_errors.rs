//! Bad input at the socket: every case answers with its status code and names the field or
//! the limit; nothing is queued unless the whole spec is valid; the token guards /v1.

use crate::service_common as common;

use common::*;
use serde_json::{json, Value};

async fn post(c: &reqwest::Client, url: &str, ctype: Option<&str>, body: String) -> (u16, Value) {
    let mut r = c.post(url).body(body);
    if let Some(t) = ctype {
        r = r.header("content-type", t);
    }
    let r = r.send().await.unwrap();
    let status = r.status().as_u16();
    let ct = r.headers()["content-type"].to_str().unwrap().to_string();
    assert!(
        ct.starts_with("application/json"),
        "error bodies are JSON, got {ct}"
    );
    (status, r.json().await.unwrap())
}

fn paths(v: &Value) -> Vec<String> {
    v["issues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["path"].as_str().unwrap().to_string())
        .collect()
}

fn with(job: &str, f: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(job).unwrap();
    f(&mut v);
    v.to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_bad_submission_gets_its_status_and_names_the_field() {
    let srv = TestServer::start("errors", |c| {
        c.max_body_bytes = 4000;
        c.limits.max_samples = 1_000_000;
        c.limits.max_voxels = 100_000;
        c.limits.max_pixels_per_axis = 256;
    })
    .await;
    let c = client();
    let url = srv.url("/v1/jobs");
    let good = tiny_job("good");
    let json = Some("application/json");

    // 400: not JSON
    let (s, v) = post(&c, &url, json, "{\"version\": 1,".into()).await;
    assert_eq!(s, 400, "{v}");
    assert!(v["error"].as_str().unwrap().contains("JSON"), "{v}");

    // 422: several invalid values, every path listed
    let bad = with(&good, |v| {
        v["sheet"]["thickness_um"] = json!(-5);
        v["channels"][0]["excitation_nm"] = json!(900);
        v["sampling"]["samples_per_pixel"] = json!(0);
    });
    let (s, v) = post(&c, &url, json, bad).await;
    assert_eq!(s, 422, "{v}");
    let p = paths(&v);
    for want in [
        "sheet.thickness_um",
        "channels[0].excitation_nm",
        "sampling.samples_per_pixel",
    ] {
        assert!(p.iter().any(|x| x == want), "{want} not named in {v}");
    }
    assert!(v["issues"].to_string().contains("got -5"), "{v}");

    // 422: an unknown field is named, not ignored
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| v["sheet"]["thicknes_um"] = json!(3)),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(v["issues"].to_string().contains("thicknes_um"), "{v}");

    // 422: a wrong type
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| v["stack"]["count"] = json!("ten")),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(v["issues"].to_string().contains("stack"), "{v}");

    // 422: an unknown dye names the object
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| {
            v["specimen"]["objects"][0]["dye"] = json!("NoSuchDye")
        }),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(
        paths(&v)
            .iter()
            .any(|p| p.starts_with("specimen.objects[0]")),
        "{v}"
    );

    // 422: the work limit (pixels × samples × sections × channels), naming the limit
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| v["sampling"]["samples_per_pixel"] = json!(1000)),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(
        paths(&v).contains(&"sampling.samples_per_pixel".to_string()),
        "{v}"
    );
    assert!(v["issues"].to_string().contains("limit of 1000000"), "{v}");

    // 422: the voxel limit
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| v["specimen"]["voxel_size_um"] = json!(0.2)),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(
        v["issues"].to_string().contains("100000"),
        "voxel limit named: {v}"
    );

    // 422: pixels per axis
    let (s, v) = post(
        &c,
        &url,
        json,
        with(&good, |v| v["objective"]["pixels"] = json!([512, 32])),
    )
    .await;
    assert_eq!(s, 422, "{v}");
    assert!(
        paths(&v).iter().any(|p| p.starts_with("objective.pixels")),
        "{v}"
    );

    // 422: no spec field may read a file outside the server's directories
    for evil in ["../../etc/passwd", "/etc/passwd"] {
        let bad = with(&good, |v| {
            v["dyes"] = json!([{ "name": "evil", "extinction_coefficient": 1000, "quantum_yield": 0.5,
                                  "excitation": { "csv": evil }, "emission": [[500, 0], [520, 1], [540, 0]] }]);
            v["specimen"]["objects"][0]["dye"] = json!("evil");
        });
        let (s, v) = post(&c, &url, json, bad).await;
        assert_eq!(s, 422, "{evil}: {v}");
        assert!(
            paths(&v)
                .iter()
                .any(|p| p.starts_with("dyes[0].excitation")),
            "{v}"
        );
    }

    // 413: body over the limit, naming it
    let big = format!("{good}{}", " ".repeat(5000));
    let (s, v) = post(&c, &url, json, big).await;
    assert_eq!(s, 413, "{v}");
    assert!(v["error"].as_str().unwrap().contains("4000"), "{v}");
    assert!(
        v["error"].as_str().unwrap().contains("max-body-bytes"),
        "{v}"
    );

    // 413 also when the body comes chunked, without a Content-Length to refuse early
    let chunks: Vec<Result<String, std::io::Error>> =
        (0..10).map(|_| Ok(" ".repeat(1000))).collect();
    let r = c
        .post(&url)
        .header("content-type", "application/json")
        .body(reqwest::Body::wrap_stream(futures_util::stream::iter(
            chunks,
        )))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 413);
    assert!(r.headers().get("content-length").is_some());
    let v: Value = r.json().await.unwrap();
    assert!(v["error"].as_str().unwrap().contains("4000"), "{v}");

    // 415: wrong or missing content type
    let (s, v) = post(&c, &url, Some("text/plain"), good.clone()).await;
    assert_eq!(s, 415, "{v}");
    assert!(v["error"].as_str().unwrap().contains("text/plain"), "{v}");
    let (s, _) = post(&c, &url, None, good.clone()).await;
    assert_eq!(s, 415);
    let (s, _) = post(
        &c,
        &url,
        Some("application/json; charset=utf-8"),
        good.clone(),
    )
    .await;
    assert_eq!(s, 202, "a charset parameter is fine");

    // nothing but the one valid job was queued
    let v = get_json(&c, &srv.url("/v1/jobs")).await;
    assert_eq!(v["jobs"].as_array().unwrap().len(), 1, "{v}");
    let id = v["jobs"][0]["id"].as_str().unwrap().to_string();
    srv.stop().await;
    let _ = id;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_past_max_memory_is_refused_with_its_estimate_and_nothing_is_queued() {
    let srv = TestServer::start("memory", |c| c.limits.max_memory_bytes = 64 << 20).await;
    let c = client();
    let url = srv.url("/v1/jobs");
    // a 2048² film: about 100 MiB however small the specimen
    let film = with(&tiny_job("film"), |v| {
        v["objective"]["pixels"] = json!([2048, 2048])
    });
    let (code, v) = post(&c, &url, Some("application/json"), film).await;
    assert_eq!(code, 422, "{v}");
    assert_eq!(paths(&v), ["objective.pixels"], "{v}");
    let msg = v["issues"][0]["message"].as_str().unwrap_or_default();
    assert!(
        msg.contains("the film") && msg.contains("64.00 MiB"),
        "{msg}"
    );
    // a box filling a block of 320³ voxels: 250 MiB of bricks for sure (more than the
    // sheet's field)
    let grid = with(&tiny_job("grid"), |v| {
        v["specimen"] = json!({ "voxel_size_um": 0.25, "size_um": [80, 80, 80],
            "objects": [{ "type": "box", "center_um": [0, 0, 0], "size_um": [80, 80, 80],
                "dye": "EGFP", "concentration_uM": 1 }] });
    });
    let (code, v) = post(&c, &url, Some("application/json"), grid).await;
    assert_eq!(code, 422, "{v}");
    assert_eq!(paths(&v), ["specimen"], "{v}");
    // what fits is accepted, and only it was queued
    let id = submit(&c, &srv.base, &tiny_job("fits")).await;
    let list: Value = c
        .get(url.clone())
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let jobs = list["jobs"].as_array().map_or(0, Vec::len);
    assert_eq!(jobs, 1, "{list}");
    assert!(!id.is_empty());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lookups_of_what_does_not_exist_are_404_and_bad_parameters_400() {
    let srv = TestServer::start("notfound", |_| {}).await;
    let c = client();
    let id = submit(&c, &srv.base, &tiny_job("t")).await;
    wait_job(
        &c,
        &srv.base,
        &id,
        std::time::Duration::from_secs(60),
        |v| v["status"] == "done",
    )
    .await;
    let status = |path: String| {
        let c = c.clone();
        let url = srv.url(&path);
        async move {
            let r = c.get(url).send().await.unwrap();
            let s = r.status().as_u16();
            (s, r.json::<Value>().await.unwrap())
        }
    };
    for p in [
        "/v1/jobs/0123456789abcdef".to_string(),
        "/v1/jobs/..%2F..%2Fetc".to_string(),
        "/v1/jobs/nope/sections/0".to_string(),
        format!("/v1/jobs/{id}/sections/4"),
        format!("/v1/jobs/{id}/sections/-1"),
        format!("/v1/jobs/{id}/sections/x"),
        "/v1/nothing".to_string(),
    ] {
        let (s, v) = status(p.clone()).await;
        assert_eq!(s, 404, "{p}: {v}");
        assert!(v["error"].is_string());
    }
    let (s, v) = status(format!("/v1/jobs/{id}/sections/0?format=tiff")).await;
    assert_eq!(s, 400);
    assert_eq!(v["issues"][0]["path"], "format");
    let (s, v) = status("/v1/jobs?status=finished".into()).await;
    assert_eq!(s, 400);
    assert_eq!(v["issues"][0]["path"], "status");
    let (s, v) = status("/v1/jobs?colour=red".into()).await;
    assert_eq!(s, 400);
    assert_eq!(v["issues"][0]["path"], "colour");
    let r = c.put(srv.url("/v1/jobs")).send().await.unwrap();
    assert_eq!(r.status(), 405);
    assert!(r.json::<Value>().await.unwrap()["error"].is_string());
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn token_guards_every_v1_route_and_healthz_stays_open() {
    let srv = TestServer::start("auth", |c| c.token = Some("s3cret".into())).await;
    let c = client();
    for (m, p) in [
        ("GET", "/v1/jobs"),
        ("POST", "/v1/jobs"),
        ("GET", "/v1/dyes"),
        ("GET", "/v1/jobs/0123456789abcdef/events"),
    ] {
        let req = |auth: Option<&str>| {
            let mut r = c
                .request(m.parse().unwrap(), srv.url(p))
                .header("content-type", "application/json")
                .body(tiny_job("a"));
            if let Some(a) = auth {
                r = r.header("authorization", a);
            }
            r.send()
        };
        let r = req(None).await.unwrap();
        assert_eq!(r.status(), 401, "{m} {p}");
        assert!(r.headers()["www-authenticate"]
            .to_str()
            .unwrap()
            .starts_with("Bearer"));
        assert_eq!(
            req(Some("Bearer wrong")).await.unwrap().status(),
            403,
            "{m} {p}"
        );
        assert_eq!(
            req(Some("Basic czNjcmV0")).await.unwrap().status(),
            401,
            "{m} {p}"
        );
        let ok = req(Some("Bearer s3cret")).await.unwrap().status().as_u16();
        assert!(ok != 401 && ok != 403, "{m} {p}: {ok}");
    }
    let r = c.get(srv.url("/healthz")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    srv.stop().await;
}
