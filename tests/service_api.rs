//! The HTTP API at the socket: submit, watch, fetch, cancel, stream, and the same bytes as
//! `lsfm render`.

use crate::service_common as common;

use common::*;
use serde_json::Value;
use std::time::{Duration, Instant};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn submit_events_sections_are_byte_identical_to_cli_render() {
    let srv = TestServer::start("identical", |_| {}).await;
    let c = client();
    let text = tiny_job("identical");
    let r = c
        .post(srv.url("/v1/jobs"))
        .header("content-type", "application/json")
        .body(text.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let v: Value = r.json().await.unwrap();
    let id = v["id"].as_str().unwrap().to_string();
    assert_eq!(location, format!("/v1/jobs/{id}"));
    assert_eq!(v["status_url"], location.as_str());

    // events: a section event per section, with its URL, then done
    let resp = c
        .get(srv.url(&format!("/v1/jobs/{id}/events")))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.headers()["content-type"], "text/event-stream");
    let mut sse = Sse::new(resp);
    let mut sections = Vec::new();
    let mut kinds = Vec::new();
    while let Some((ev, data)) = sse.next(Duration::from_secs(60)).await {
        kinds.push(ev.clone());
        match ev.as_str() {
            "section" => sections.push(data["url"].as_str().unwrap().to_string()),
            "done" => break,
            "progress" => assert!(data["percent"].as_f64().unwrap() <= 100.0),
            other => panic!("unexpected event {other}: {data}"),
        }
    }
    assert_eq!(kinds.first().map(String::as_str), Some("progress"));
    assert_eq!(kinds.last().map(String::as_str), Some("done"));
    assert_eq!(sections.len(), 4, "{kinds:?}");

    let cli = cli_render(&text, "identical-cli");
    for (k, url) in sections.iter().enumerate() {
        assert_eq!(url, &format!("/v1/jobs/{id}/sections/{k}"));
        let r = c.get(srv.url(url)).send().await.unwrap();
        assert_eq!(r.status(), 200);
        assert_eq!(r.headers()["content-type"], "image/x-exr");
        let api = r.bytes().await.unwrap();
        let file = std::fs::read(cli.join(format!("section-{k:04}.exr"))).unwrap();
        assert!(
            api[..] == file[..],
            "section {k}: EXR bytes differ from lsfm render"
        );
        // and it decodes: the photoelectron channel and the label channel by name
        match exr_channel(&api, "GFP") {
            exr::image::FlatSamples::F32(v) => {
                assert_eq!(v.len(), 32 * 32);
                assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0));
                assert!(v.iter().any(|x| *x > 0.0), "section {k} is dark");
            }
            other => panic!("GFP is not f32: {other:?}"),
        }
        assert!(matches!(
            exr_channel(&api, "label"),
            exr::image::FlatSamples::U32(_)
        ));
        let png = c
            .get(srv.url(&format!("{url}?format=png")))
            .send()
            .await
            .unwrap();
        assert_eq!(png.status(), 200);
        assert_eq!(png.headers()["content-type"], "image/png");
        let png = png.bytes().await.unwrap();
        assert_eq!(
            &png[..],
            &std::fs::read(cli.join(format!("section-{k:04}.png"))).unwrap()[..]
        );
    }
    // spectra: the same document as the CLI's
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/spectra")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let api: Value = r.json().await.unwrap();
    let file: Value =
        serde_json::from_slice(&std::fs::read(cli.join("spectra.json")).unwrap()).unwrap();
    assert_eq!(api, file);
    assert_eq!(api["sections_done"], 4);

    // the record: done, 100 %, links to every section
    let v = get_json(&c, &srv.url(&format!("/v1/jobs/{id}"))).await;
    assert_eq!(v["status"], "done");
    assert_eq!(v["progress"]["sections_done"], 4);
    assert_eq!(v["progress"]["percent"], 100.0);
    assert_eq!(v["links"]["sections"].as_array().unwrap().len(), 4);
    assert!(v["finished_at"].as_str().unwrap().ends_with('Z'));
    // events of a finished job: the snapshot, ending with done
    let mut sse = Sse::new(
        c.get(srv.url(&format!("/v1/jobs/{id}/events")))
            .send()
            .await
            .unwrap(),
    );
    let mut n_sections = 0;
    let last = loop {
        let (ev, _) = sse.next(Duration::from_secs(10)).await.expect("events");
        if ev == "section" {
            n_sections += 1;
        }
        if ev != "section" && ev != "progress" {
            break ev;
        }
    };
    assert_eq!((last.as_str(), n_sections), ("done", 4));
    assert!(
        sse.next(Duration::from_secs(10)).await.is_none(),
        "stream ends after done"
    );
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stack_stream_delivers_first_section_before_the_last_is_rendered() {
    let _heavy = HEAVY.lock().await;
    let srv = TestServer::start("stack", |_| {}).await;
    let c = client();
    let text = slow_job("stack", 5);
    let id = submit(&c, &srv.base, &text).await;
    let resp = c
        .get(srv.url(&format!("/v1/jobs/{id}/stack")))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    assert_eq!(resp.headers()["content-type"], "application/x-tar");
    let mut stream = resp.bytes_stream();
    let mut buf: Vec<u8> = Vec::new();
    let mut status_at_first_section = None;
    use futures_util::StreamExt;
    let deadline = Instant::now() + Duration::from_secs(120);
    while let Some(chunk) = stream.next().await {
        buf.extend_from_slice(&chunk.unwrap());
        assert!(Instant::now() < deadline, "stack stream too slow");
        if status_at_first_section.is_none() {
            // walk the members received so far
            let mut off = 0;
            while let Some((name, size)) = tar_member(&buf[off..]) {
                let end = off + 512 + size.div_ceil(512) * 512;
                if name.ends_with("section-0000.exr") && buf.len() >= off + 512 + size {
                    let v = get_json(&c, &srv.url(&format!("/v1/jobs/{id}"))).await;
                    status_at_first_section = Some(v);
                    break;
                }
                if buf.len() < end {
                    break;
                }
                off = end;
            }
        }
    }
    let v = status_at_first_section.expect("section 0 arrived in the stream");
    assert_ne!(
        v["status"], "done",
        "section 0 arrived only after the whole stack: {v}"
    );
    assert!(v["progress"]["sections_done"].as_u64().unwrap() < 5, "{v}");
    let members = untar(&buf);
    let names: Vec<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
    let want = |f: &str| format!("{id}/{f}");
    assert_eq!(names.first(), Some(&want("job.json").as_str()), "{names:?}");
    for k in 0..5 {
        assert!(
            names.contains(&want(&format!("section-{k:04}.exr")).as_str()),
            "{names:?}"
        );
        assert!(
            names.contains(&want(&format!("section-{k:04}.png")).as_str()),
            "{names:?}"
        );
    }
    assert!(names.contains(&want("spectra.json").as_str()));
    assert!(names.contains(&want("summary.json").as_str()));
    // the tar holds the bytes the section route serves
    let sec2 = c
        .get(srv.url(&format!("/v1/jobs/{id}/sections/2")))
        .send()
        .await
        .unwrap()
        .bytes()
        .await
        .unwrap();
    let (_, in_tar) = members
        .iter()
        .find(|(n, _)| n.ends_with("section-0002.exr"))
        .unwrap();
    assert_eq!(&sec2[..], &in_tar[..]);
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_stops_a_running_render_within_a_second_and_keeps_finished_sections() {
    let _heavy = HEAVY.lock().await;
    let srv = TestServer::start("cancel", |_| {}).await;
    let c = client();
    let id = submit(&c, &srv.base, &slow_job("cancel", 40)).await;
    let mut sse = Sse::new(
        c.get(srv.url(&format!("/v1/jobs/{id}/events")))
            .send()
            .await
            .unwrap(),
    );
    // wait for the first finished section
    loop {
        let (ev, data) = sse.next(Duration::from_secs(60)).await.expect("events");
        assert!(ev == "progress" || ev == "section", "{ev}: {data}");
        if ev == "section" {
            break;
        }
    }
    // a section that is not rendered yet: 409
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/sections/39")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 409);
    let t0 = Instant::now();
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{id}")))
        .send()
        .await
        .unwrap();
    let took = t0.elapsed();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled", "{v}");
    assert!(took < Duration::from_secs(1), "cancel took {took:?}");
    // the event stream says so too
    loop {
        let (ev, _) = sse
            .next(Duration::from_secs(5))
            .await
            .expect("cancelled event");
        if ev == "cancelled" {
            break;
        }
        assert!(ev == "progress" || ev == "section", "{ev}");
    }
    let done = v["progress"]["sections_done"].as_u64().unwrap() as usize;
    assert!((1..40).contains(&done), "{v}");
    // finished sections are still served, the rest are not (and never will be)
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/sections/0")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.headers()["content-type"], "image/x-exr");
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/sections/39")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    let r = c
        .get(srv.url(&format!("/v1/jobs/{id}/spectra")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let sp: Value = r.json().await.unwrap();
    assert_eq!(sp["sections_done"].as_u64().unwrap() as usize, done);
    // DELETE of a finished job (cancelled here, done below) deletes it with its files
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["deleted"], true, "{v}");
    assert_eq!(v["status"], "cancelled");
    assert!(!srv.data.join("jobs").join(&id).exists());
    let tiny = submit(&c, &srv.base, &tiny_job("then-done")).await;
    wait_job(&c, &srv.base, &tiny, Duration::from_secs(60), |v| {
        v["status"] == "done"
    })
    .await;
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{tiny}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    for gone in [&id, &tiny] {
        let r = c
            .get(srv.url(&format!("/v1/jobs/{gone}")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 404);
    }
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queued_job_cancelled_before_it_starts_never_renders() {
    let _heavy = HEAVY.lock().await;
    let srv = TestServer::start("cancel-queued", |_| {}).await;
    let c = client();
    let first = submit(&c, &srv.base, &slow_job("busy", 40)).await;
    let second = submit(&c, &srv.base, &tiny_job("waiting")).await;
    let v = get_json(&c, &srv.url(&format!("/v1/jobs/{second}"))).await;
    assert_eq!(v["status"], "queued");
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{second}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled");
    assert_eq!(v["attempts"], 0);
    let r = c
        .get(srv.url(&format!("/v1/jobs/{second}/spectra")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{first}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panicking_render_fails_its_job_and_the_server_keeps_serving() {
    let srv = TestServer::start("panic", |c| {
        c.test_hooks.panic_on_job_named = Some("boom".into());
    })
    .await;
    let c = client();
    let bad = submit(&c, &srv.base, &tiny_job("boom")).await;
    let v = wait_job(&c, &srv.base, &bad, Duration::from_secs(30), |v| {
        v["status"] == "failed"
    })
    .await;
    assert!(v["error"].as_str().unwrap().contains("panicked"), "{v}");
    let good = submit(&c, &srv.base, &tiny_job("fine")).await;
    wait_job(&c, &srv.base, &good, Duration::from_secs(60), |v| {
        v["status"] == "done"
    })
    .await;
    let m = get_text(&c, &srv.url("/metrics")).await;
    assert!(m.contains("lsfm_job_panics_total 1"), "{m}");
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn list_filters_by_status_newest_first_and_metrics_count_jobs() {
    let srv = TestServer::start("list", |_| {}).await;
    let c = client();
    let a = submit(&c, &srv.base, &tiny_job("a")).await;
    let b = submit(&c, &srv.base, &tiny_job("b")).await;
    wait_job(&c, &srv.base, &b, Duration::from_secs(60), |v| {
        v["status"] == "done"
    })
    .await;
    let v = get_json(&c, &srv.url("/v1/jobs")).await;
    let ids: Vec<&str> = v["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, vec![b.as_str(), a.as_str()]);
    let v = get_json(&c, &srv.url("/v1/jobs?status=done&limit=1")).await;
    assert_eq!(v["jobs"].as_array().unwrap().len(), 1);
    assert_eq!(v["jobs"][0]["id"], b.as_str());
    let v = get_json(&c, &srv.url("/v1/jobs?status=failed")).await;
    assert!(v["jobs"].as_array().unwrap().is_empty());

    let m = c.get(srv.url("/metrics")).send().await.unwrap();
    assert!(m.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/plain"));
    let m = m.text().await.unwrap();
    for needle in [
        "lsfm_queue_depth 0",
        "lsfm_jobs{status=\"done\"} 2",
        "lsfm_sections_rendered_total 8",
        "lsfm_render_seconds_total ",
        "lsfm_samples_per_second ",
    ] {
        assert!(m.contains(needle), "metrics lack {needle}: {m}");
    }
    let d = get_json(&c, &srv.url("/v1/dyes")).await;
    assert!(
        d["dyes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|x| x["name"] == "EGFP"),
        "{d}"
    );
    let h = c.get(srv.url("/healthz")).send().await.unwrap();
    assert_eq!(h.status(), 200);
    srv.stop().await;
}

/// Linux's `SCHED_IDLE` policy number.
#[cfg(target_os = "linux")]
const SCHED_IDLE: u32 = 5;

/// The scheduling policy (field 41 of /proc/PID/task/TID/stat) of each of this process's
/// threads named `lsfm-render-*`.
#[cfg(target_os = "linux")]
fn render_thread_policies() -> Vec<u32> {
    let mut out = Vec::new();
    for t in std::fs::read_dir("/proc/self/task").unwrap().flatten() {
        let comm = std::fs::read_to_string(t.path().join("comm")).unwrap_or_default();
        if !comm.starts_with("lsfm-render-") {
            continue;
        }
        let stat = std::fs::read_to_string(t.path().join("stat")).unwrap();
        // the fields after the parenthesised name start at field 3
        let rest = stat.rsplit(')').next().unwrap();
        let policy = rest.split_whitespace().nth(41 - 3).unwrap();
        out.push(policy.parse().unwrap());
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn fifty_concurrent_submissions_are_all_answered_none_lost_none_duplicated() {
    let _heavy = HEAVY.lock().await;
    let srv = TestServer::start("fifty", |c| c.max_queued = 20).await;
    let c = client();
    // keep the one worker busy, so the queue fills deterministically
    let busy = submit(&c, &srv.base, &slow_job("busy", 200)).await;
    wait_job(&c, &srv.base, &busy, Duration::from_secs(30), |v| {
        v["status"] == "running"
    })
    .await;
    // the render threads yield to those that answer: Linux's idle scheduling class
    #[cfg(target_os = "linux")]
    {
        let policies = render_thread_policies();
        assert!(!policies.is_empty(), "no lsfm-render thread found");
        assert!(
            policies.iter().all(|&p| p == SCHED_IDLE),
            "scheduling policies of the render threads: {policies:?}"
        );
    }
    let text = tiny_job("many");
    let mut tasks = Vec::new();
    for _ in 0..50 {
        let (c, url, text) = (c.clone(), srv.url("/v1/jobs"), text.clone());
        tasks.push(tokio::spawn(async move {
            let r = c
                .post(url)
                .header("content-type", "application/json")
                .body(text)
                .send()
                .await
                .unwrap();
            let status = r.status().as_u16();
            let retry = r
                .headers()
                .get("retry-after")
                .map(|v| v.to_str().unwrap().to_string());
            let v: Value = r.json().await.unwrap();
            (status, retry, v)
        }));
    }
    let mut accepted = Vec::new();
    let mut refused = 0;
    for t in tasks {
        let (status, retry, v) = t.await.unwrap();
        match status {
            202 => accepted.push(v["id"].as_str().unwrap().to_string()),
            429 => {
                refused += 1;
                assert!(retry.unwrap().parse::<u64>().unwrap() >= 1);
                assert!(v["error"].as_str().unwrap().contains("max-queued"), "{v}");
            }
            s => panic!("unexpected {s}: {v}"),
        }
    }
    assert_eq!(accepted.len() + refused, 50);
    assert_eq!(accepted.len(), 20, "a queue of 20 while the worker is busy");
    let mut unique = accepted.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), accepted.len(), "duplicate ids");
    // every accepted job is listed exactly once, queued, and completes
    let v = get_json(&c, &srv.url("/v1/jobs?status=queued")).await;
    let mut listed: Vec<String> = v["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_str().unwrap().to_string())
        .collect();
    listed.sort();
    assert_eq!(listed, unique);
    let m = get_text(&c, &srv.url("/metrics")).await;
    assert!(m.contains("lsfm_queue_depth 20"), "{m}");
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{busy}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    for id in &accepted {
        wait_job(&c, &srv.base, id, Duration::from_secs(120), |v| {
            v["status"] == "done"
        })
        .await;
    }
    let m = get_text(&c, &srv.url("/metrics")).await;
    assert!(
        m.contains(&format!("lsfm_jobs_submitted_total {}", accepted.len() + 1)),
        "{m}"
    );
    assert!(
        m.contains(&format!(
            "lsfm_jobs_rejected_total{{reason=\"queue_full\"}} {refused}"
        )),
        "{m}"
    );
    srv.stop().await;
}
