//! The job store under faults and over time (issue 17, items 12 and 21): a job that fails
//! on a full disk says why, stays failed across a restart and resumes only when retried;
//! a start-up removes what interrupted writes left; finished jobs are deleted on request
//! and by the retention policy, oldest first; /metrics reports the store's bytes.
//!
//! The full disk is real: a write's temporary file is a symbolic link to /dev/full, whose
//! writes fail with ENOSPC (so the test works as root, where permissions do not bind).

use crate::service_common as common;

use common::*;
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

fn status_on_disk(data: &Path, id: &str) -> Value {
    let p = data.join("jobs").join(id).join("status.json");
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// Every `*.tmp` file under `dir`.
fn temp_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if e.file_type().unwrap().is_dir() {
            out.extend(temp_files(&p));
        } else if p.to_string_lossy().ends_with(".tmp") {
            out.push(p.display().to_string());
        }
    }
    out
}

/// The lengths of every file under `dir`.
fn bytes_under(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| {
            let m = std::fs::symlink_metadata(e.path()).unwrap();
            if m.is_dir() {
                bytes_under(&e.path())
            } else {
                m.len()
            }
        })
        .sum()
}

/// The value of one line of /metrics (`name` with its labels, as written).
async fn metric(c: &reqwest::Client, base: &str, name: &str) -> f64 {
    let text = get_text(c, &format!("{base}/metrics")).await;
    text.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in /metrics:\n{text}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_fails_the_job_with_its_cause_durably_until_it_is_retried() {
    let _heavy = HEAVY.lock().await;
    let data = temp_dir("disk-full");
    let c = client();
    let srv = TestServer::start_on(data.clone(), |_| {}).await;
    let id = submit(&c, &srv.base, &slow_job("full", 6)).await;
    // section 3's EXR will be written to /dev/full: ENOSPC, as on a full disk
    let out = data.join("jobs").join(&id).join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("section-0003.exr.tmp")).unwrap();
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "failed"
    })
    .await;
    assert_eq!(v["failure"]["kind"], "disk_full", "{v}");
    let message = v["failure"]["message"].as_str().unwrap();
    assert!(message.contains("section-0003.exr"), "{message}");
    assert_eq!(v["error"], message);
    assert_eq!(v["progress"]["sections_done"], 3, "{v}");
    assert_eq!(v["links"]["retry"], format!("/v1/jobs/{id}/retry"));
    // the failure is on disk, the failed write left no temporary file (nor its space)
    let disk = status_on_disk(&data, &id);
    assert_eq!(disk["status"], "failed");
    assert_eq!(disk["failure"]["kind"], "disk_full");
    assert!(temp_files(&data).is_empty(), "{:?}", temp_files(&data));
    assert!(Path::new("/dev/full").exists());
    // what a crash would leave: a stray temporary file, a folder allocated but never
    // written (no 202 was sent for it)
    std::fs::write(out.join("summary.json.tmp"), b"half a file").unwrap();
    let orphan = data.join("jobs").join("00000000000a0000");
    std::fs::create_dir_all(&orphan).unwrap();
    std::fs::write(orphan.join("request.json.tmp"), b"{").unwrap();
    srv.stop().await;

    // a restart: the job is still failed (not re-queued), the leftovers are gone
    let srv = TestServer::start_on(data.clone(), |_| {}).await;
    assert!(!orphan.exists(), "the incomplete folder is removed");
    assert!(temp_files(&data).is_empty(), "{:?}", temp_files(&data));
    tokio::time::sleep(Duration::from_millis(300)).await;
    let v = get_json(&c, &srv.url(&format!("/v1/jobs/{id}"))).await;
    assert_eq!(v["status"], "failed", "{v}");
    assert_eq!(v["failure"]["kind"], "disk_full");
    assert_eq!(v["attempts"], 1);
    // retried explicitly, it resumes with the sections it had
    let r = c
        .post(srv.url(&format!("/v1/jobs/{id}/retry")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let v: Value = r.json().await.unwrap();
    assert!(v["failure"].is_null(), "{v}");
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done"
    })
    .await;
    assert_eq!(v["attempts"], 2);
    assert_eq!(v["progress"]["resumed_sections"], 3, "{v}");
    assert_eq!(v["progress"]["sections_done"], 6);
    assert!(v["links"]["retry"].is_null());
    assert_eq!(status_on_disk(&data, &id)["status"], "done");
    // a done job is not retried
    let r = c
        .post(srv.url(&format!("/v1/jobs/{id}/retry")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 409);
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_file_where_the_output_folder_should_be_fails_the_job_as_io() {
    let data = temp_dir("io-fault");
    let c = client();
    // accepted by a server that renders nothing, so the fault is in place before a render
    let srv = TestServer::start_on(data.clone(), |c| c.workers = 0).await;
    let id = submit(&c, &srv.base, &tiny_job("io")).await;
    srv.stop().await;
    std::fs::write(data.join("jobs").join(&id).join("out"), b"not a folder").unwrap();
    let srv = TestServer::start_on(data.clone(), |_| {}).await;
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(60), |v| {
        v["status"] == "failed"
    })
    .await;
    assert_eq!(v["failure"]["kind"], "io", "{v}");
    assert_eq!(status_on_disk(&data, &id)["failure"]["kind"], "io");
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn finished_jobs_are_deleted_on_request_and_by_retention_oldest_first() {
    let data = temp_dir("retention");
    let c = client();
    let srv = TestServer::start_on(data.clone(), |_| {}).await;
    let mut ids = Vec::new();
    for name in ["a", "b", "c", "d"] {
        let id = submit(&c, &srv.base, &tiny_job(name)).await;
        wait_job(&c, &srv.base, &id, Duration::from_secs(60), |v| {
            v["status"] == "done"
        })
        .await;
        ids.push(id);
    }
    let jobs = data.join("jobs");
    // /metrics: the store's bytes, as the files on disk add up (measured once a run ends)
    let t0 = std::time::Instant::now();
    while metric(&c, &srv.base, "lsfm_store_bytes").await != bytes_under(&jobs) as f64 {
        assert!(t0.elapsed() < Duration::from_secs(10), "lsfm_store_bytes");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert_eq!(
        metric(&c, &srv.base, "lsfm_jobs{status=\"done\"}").await,
        4.0
    );
    // DELETE of a finished job removes it and its files
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{}", ids[3])))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["deleted"], true, "{v}");
    assert_eq!(v["status"], "done");
    assert!(!jobs.join(&ids[3]).exists());
    let r = c
        .get(srv.url(&format!("/v1/jobs/{}", ids[3])))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    assert_eq!(
        metric(&c, &srv.base, "lsfm_jobs_deleted_total{reason=\"request\"}").await,
        1.0
    );
    assert_eq!(
        metric(&c, &srv.base, "lsfm_store_bytes").await,
        bytes_under(&jobs) as f64
    );
    srv.stop().await;

    // a size limit that holds the newer two: the oldest goes
    let keep = bytes_under(&jobs.join(&ids[1])) + bytes_under(&jobs.join(&ids[2]));
    let srv = TestServer::start_on(data.clone(), |c| {
        c.retention.max_bytes = Some(keep + 100);
    })
    .await;
    let t0 = std::time::Instant::now();
    let deleted = "lsfm_jobs_deleted_total{reason=\"retention\"}";
    while metric(&c, &srv.base, deleted).await < 1.0 {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the oldest is deleted"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(!jobs.join(&ids[0]).exists());
    for id in &ids[1..3] {
        let v = get_json(&c, &srv.url(&format!("/v1/jobs/{id}"))).await;
        assert_eq!(v["status"], "done", "{v}");
    }
    let r = c
        .get(srv.url(&format!("/v1/jobs/{}", ids[0])))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    assert_eq!(metric(&c, &srv.base, deleted).await, 1.0);
    assert_eq!(
        metric(&c, &srv.base, "lsfm_jobs{status=\"done\"}").await,
        2.0
    );
    assert_eq!(
        metric(&c, &srv.base, "lsfm_store_bytes").await,
        bytes_under(&jobs) as f64
    );
    srv.stop().await;

    // an age limit every finished job is past: all go, a queued one stays
    let srv = TestServer::start_on(data.clone(), |c| {
        c.retention.max_age = Some(Duration::from_millis(1));
        c.workers = 0;
    })
    .await;
    let queued = submit(&c, &srv.base, &tiny_job("waits")).await;
    let t0 = std::time::Instant::now();
    while ids[1..3].iter().any(|id| jobs.join(id).exists()) {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "old jobs are deleted"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let v = get_json(&c, &srv.url(&format!("/v1/jobs/{queued}"))).await;
    assert_eq!(v["status"], "queued", "{v}");
    // DELETE of a queued job still cancels it (and keeps it)
    let r = c
        .delete(srv.url(&format!("/v1/jobs/{queued}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled", "{v}");
    srv.stop().await;
}
