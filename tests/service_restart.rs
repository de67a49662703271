//! Durability: after `kill -9` of the real binary and a restart on the same data directory,
//! finished sections are served unchanged and the job completes, rendering only the missing
//! sections, with the same bytes as `lsfm render`. A graceful shutdown checkpoints a running
//! job back to queued.

use crate::service_common as common;

use common::*;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Starts `lsfm serve` on port 0 and returns the child and its base URL (read from stdout).
fn spawn_server(data: &Path) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(["serve", "--addr", "127.0.0.1:0", "--data"])
        .arg(data)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let line = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("server announces its address");
    let base = line
        .trim()
        .strip_prefix("lsfm serve listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
        .to_string();
    (child, base)
}

async fn section_bytes(c: &reqwest::Client, base: &str, id: &str, k: usize) -> Vec<u8> {
    let r = c
        .get(format!("{base}/v1/jobs/{id}/sections/{k}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200, "section {k}");
    r.bytes().await.unwrap().to_vec()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kill_9_mid_job_then_restart_serves_finished_sections_and_completes() {
    let _heavy = HEAVY.lock().await;
    let data = temp_dir("kill9");
    let c = client();
    let n = 8;
    let text = slow_job("kill9", n as u32);
    let (mut child, base) = spawn_server(&data);
    let id = submit(&c, &base, &text).await;
    let mut sse = Sse::new(
        c.get(format!("{base}/v1/jobs/{id}/events"))
            .send()
            .await
            .unwrap(),
    );
    let mut seen = 0;
    while seen < 2 {
        let (ev, data) = sse.next(Duration::from_secs(60)).await.expect("events");
        assert!(ev == "progress" || ev == "section", "{ev}: {data}");
        if ev == "section" {
            seen += 1;
        }
    }
    let before = [
        section_bytes(&c, &base, &id, 0).await,
        section_bytes(&c, &base, &id, 1).await,
    ];
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    drop(sse);

    let (mut child, base) = spawn_server(&data);
    // finished sections are served at once, unchanged
    let v = wait_job(&c, &base, &id, Duration::from_secs(5), |_| true).await;
    assert_ne!(v["status"], "failed", "{v}");
    for (k, b) in before.iter().enumerate() {
        assert_eq!(
            &section_bytes(&c, &base, &id, k).await,
            b,
            "section {k} changed across the restart"
        );
    }
    let v = wait_job(&c, &base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done"
    })
    .await;
    let resumed = v["progress"]["resumed_sections"].as_u64().unwrap();
    assert!(resumed >= 2, "{v}");
    assert_eq!(v["attempts"], 2, "{v}");
    // only the missing sections were rendered by the new process
    let m = get_text(&c, &format!("{base}/metrics")).await;
    assert!(
        m.contains(&format!(
            "lsfm_sections_rendered_total {}",
            n as u64 - resumed
        )),
        "resumed {resumed}: {m}"
    );
    // and the whole stack is what lsfm render gives
    let cli = cli_render(&text, "kill9-cli");
    for k in 0..n {
        let file = std::fs::read(cli.join(format!("section-{k:04}.exr"))).unwrap();
        assert!(
            section_bytes(&c, &base, &id, k).await == file,
            "section {k} differs from lsfm render"
        );
    }
    let sp: Value = c
        .get(format!("{base}/v1/jobs/{id}/spectra"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(sp["sections_done"], n);
    // SIGTERM: a graceful exit
    let st = Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(st.success());
    let t0 = std::time::Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            assert!(st.success(), "exit status {st}");
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(15),
            "no exit after SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn graceful_shutdown_checkpoints_a_running_job_which_resumes_on_restart() {
    let _heavy = HEAVY.lock().await;
    let data = temp_dir("graceful");
    let c = client();
    let n = 6;
    let srv = TestServer::start_on(data.clone(), |_| {}).await;
    let id = submit(&c, &srv.base, &slow_job("graceful", n)).await;
    wait_job(&c, &srv.base, &id, Duration::from_secs(60), |v| {
        v["progress"]["sections_done"].as_u64() >= Some(1)
    })
    .await;
    srv.stop().await;
    let status: Value = serde_json::from_slice(
        &std::fs::read(data.join("jobs").join(&id).join("status.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        status["status"], "queued",
        "checkpointed as queued: {status}"
    );

    let srv = TestServer::start_on(data, |_| {}).await;
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done"
    })
    .await;
    assert!(
        v["progress"]["resumed_sections"].as_u64().unwrap() >= 1,
        "{v}"
    );
    assert_eq!(v["progress"]["sections_done"], n);
    srv.stop().await;
}
