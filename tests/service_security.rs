//! A hostile client against the service: files a job names stay inside `--files` (symbolic
//! links included), only regular files are read (a FIFO must not hang a submission), and no
//! error quotes a file's contents or the server's absolute paths.

use crate::service_common as common;

use common::*;
use serde_json::Value;
use std::time::{Duration, Instant};

/// The tiny job with its channel's filter read from `csv` (relative to `--files`).
fn job_with_filter_csv(csv: &str) -> String {
    let mut v: Value = serde_json::from_str(&tiny_job("files")).unwrap();
    v["channels"][0]["filter"] = serde_json::json!({ "csv": csv });
    v.to_string()
}

async fn submit(base: &str, body: String) -> (u16, String) {
    let r = reqwest::Client::new()
        .post(format!("{base}/v1/jobs"))
        .header("content-type", "application/json")
        .body(body)
        .timeout(Duration::from_secs(20))
        .send()
        .await
        .expect("the server answers");
    (r.status().as_u16(), r.text().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn job_files_stay_inside_files_and_errors_quote_nothing_of_them() {
    let files = temp_dir("files-root");
    let outside = temp_dir("files-outside");
    let secret = "lsfm-secret-7f3a1c";
    std::fs::write(outside.join("passwd"), format!("root:{secret}:0:0\n")).unwrap();
    std::os::unix::fs::symlink(&outside, files.join("rootdir")).unwrap();
    std::os::unix::fs::symlink(outside.join("passwd"), files.join("link.csv")).unwrap();
    std::fs::write(
        files.join("bad.csv"),
        format!("wavelength_nm,value\n500,{secret}\n"),
    )
    .unwrap();
    std::fs::create_dir(files.join("adir")).unwrap();
    let fifo = files.join("pipe.csv");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo only creates the node
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o644) }, 0, "mkfifo");
    // a symbolic link that stays inside is fine
    std::fs::write(files.join("good.csv"), "500,0\n520,1\n540,0\n").unwrap();
    std::os::unix::fs::symlink(files.join("good.csv"), files.join("alias.csv")).unwrap();

    let f = files.clone();
    let srv = TestServer::start("files-srv", move |c| c.files = Some(f)).await;
    let abs_files = files.canonicalize().unwrap();
    let abs_outside = outside.canonicalize().unwrap();
    for (csv, says) in [
        ("rootdir/passwd", "leads outside it through a symbolic link"),
        ("link.csv", "leads outside it through a symbolic link"),
        ("bad.csv", "line 2: column 2 is not a number"),
        ("adir", "is not a regular file (it is a directory)"),
        ("pipe.csv", "is not a regular file (it is a FIFO)"),
        ("missing.csv", "no such file or directory"),
    ] {
        let t0 = Instant::now();
        let (status, body) = submit(&srv.base, job_with_filter_csv(csv)).await;
        assert_eq!(status, 422, "{csv}: {body}");
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{csv} took {:?}",
            t0.elapsed()
        );
        assert!(body.contains("channels[0].filter.csv"), "{csv}: {body}");
        assert!(body.contains(says), "{csv}: {body}");
        assert!(!body.contains(secret), "{csv} leaks the file: {body}");
        for abs in [&abs_files, &abs_outside] {
            assert!(
                !body.contains(abs.to_str().unwrap()),
                "{csv} names a server path: {body}"
            );
        }
    }
    let (status, body) = submit(&srv.base, job_with_filter_csv("alias.csv")).await;
    assert_eq!(status, 202, "a link inside --files: {body}");
    // the FIFO's writer side was never opened: a reader would still be blocked in open()
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_empty_token_is_refused_at_start_not_taken_as_no_token() {
    for empty in ["", "  "] {
        let mut c =
            lsfm::service::Config::new("127.0.0.1:0".parse().unwrap(), temp_dir("empty-token"));
        c.token = Some(empty.into());
        let e = lsfm::service::start(c).await.err().expect("refused");
        assert!(e.to_string().contains("token"), "{e}");
    }
    // the command line: exit 2, whether the flag or the environment gives it
    for (args, env) in [(vec!["--token", ""], None), (vec![], Some(""))] {
        let data = temp_dir("empty-token-cli");
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"));
        cmd.args(["serve", "--addr", "127.0.0.1:0", "--data"])
            .arg(&data)
            .args(&args)
            .env_remove("LSFM_TOKEN");
        if let Some(v) = env {
            cmd.env("LSFM_TOKEN", v);
        }
        let o = cmd.output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?} {env:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(String::from_utf8_lossy(&o.stderr).contains("token"));
    }
}

/// Ends the server process however the test ends.
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A free port on the loopback (bound, read, released).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// GET /healthz on a fresh connection; its time, from connect to the body.
async fn healthz(base: &str) -> Duration {
    let t0 = Instant::now();
    let r = reqwest::Client::new()
        .get(format!("{base}/healthz"))
        .timeout(Duration::from_secs(5))
        .send()
        .await
        .expect("healthz answers");
    assert_eq!(r.status().as_u16(), 200);
    r.text().await.unwrap();
    t0.elapsed()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idle_sockets_beyond_the_descriptor_limit_do_not_starve_healthz() {
    // `lsfm serve` with 256 descriptors; 600 clients connect and send nothing. The server
    // closes the longest-idle connection to make room for each new one, so a health check
    // still gets its answer at once, and idle sockets that send no headers are closed
    // after --header-timeout-s.
    let port = free_port();
    let base = format!("http://127.0.0.1:{port}");
    let data = temp_dir("idle-sockets");
    let child = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -n 256 && exec \"$0\" serve --addr 127.0.0.1:{port} --data \"$1\" --header-timeout-s 2"
        ))
        .arg(env!("CARGO_BIN_EXE_lsfm"))
        .arg(&data)
        .env_remove("LSFM_TOKEN")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let _server = KillOnDrop(child);
    let t0 = Instant::now();
    while reqwest::get(format!("{base}/healthz")).await.is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "server did not start"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let mut idle = Vec::new();
    for _ in 0..600 {
        idle.push(
            tokio::net::TcpStream::connect(("127.0.0.1", port))
                .await
                .unwrap(),
        );
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let mut worst = Duration::ZERO;
    for _ in 0..5 {
        worst = worst.max(healthz(&base).await);
    }
    // idle sockets are closed once the header timeout passes: a read sees the end
    let mut first = idle.swap_remove(idle.len() - 1);
    let mut buf = [0u8; 16];
    let closed = tokio::time::timeout(
        Duration::from_secs(6),
        tokio::io::AsyncReadExt::read(&mut first, &mut buf),
    )
    .await;
    drop(idle);
    assert!(worst < Duration::from_millis(100), "healthz took {worst:?}");
    assert!(
        matches!(closed, Ok(Ok(0)) | Ok(Err(_))),
        "an idle socket stayed open: {closed:?}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_second_server_on_the_same_data_directory_refuses_to_start() {
    let data = temp_dir("two-servers");
    let first = TestServer::start_on(data.clone(), |_| {}).await;
    let c = lsfm::service::Config::new("127.0.0.1:0".parse().unwrap(), &data);
    let e = lsfm::service::start(c)
        .await
        .err()
        .expect("the second is refused");
    let msg = e.to_string();
    assert!(msg.contains("in use by another lsfm serve"), "{msg}");
    assert!(
        msg.contains(&std::process::id().to_string()),
        "names the holder: {msg}"
    );
    first.stop().await;
    // once the first has stopped, the directory is free again, at once
    let again = TestServer::start_on(data.clone(), |_| {}).await;
    again.stop().await;
    // and another process is refused as well (the lock is a record lock on DATA/lsfm.lock)
    let holder = TestServer::start_on(data.clone(), |_| {}).await;
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(["serve", "--addr", "127.0.0.1:0", "--data"])
        .arg(&data)
        .env_remove("LSFM_TOKEN")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("in use by another lsfm serve"),
        "{stderr}"
    );
    holder.stop().await;
}

/// The number in a /metrics line `name value`.
async fn metric(base: &str, name: &str) -> u64 {
    let text = reqwest::get(format!("{base}/metrics"))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    text.lines()
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in /metrics:\n{text}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clients_that_disconnect_do_not_multiply_builds() {
    // Six submissions naming a mesh of 600 000 faces, which takes a few tenths of a second to
    // read and parse (the check reads every file a job names), each client giving up after
    // 100 ms: the checks go on, but never more at once than there are cores.
    let files = temp_dir("disconnect-files");
    let mut obj = String::with_capacity(40 << 20);
    for i in 0..600_000u32 {
        let (x, y, z) = (i as f64 * 1e-4, (i % 7) as f64 * 0.1, (i % 3) as f64 * 0.2);
        obj.push_str(&format!("v {x} {y} {z}\n"));
    }
    for i in 1..599_999u32 {
        obj.push_str(&format!("f {} {} {}\n", i, i + 1, i + 2));
    }
    std::fs::write(files.join("big.obj"), obj).unwrap();
    let mut v: Value = serde_json::from_str(&tiny_job("heavy")).unwrap();
    v["specimen"]["objects"] = serde_json::json!([{ "type": "mesh", "file": "big.obj",
        "dye": "EGFP", "concentration_uM": 10 }]);
    let body = v.to_string();
    let srv = TestServer::start("disconnect", move |c| {
        c.workers = 0;
        c.files = Some(files);
    })
    .await;
    let client = reqwest::Client::new();
    for _ in 0..6 {
        let r = client
            .post(format!("{}/v1/jobs", srv.base))
            .header("content-type", "application/json")
            .body(body.clone())
            .timeout(Duration::from_millis(100))
            .send()
            .await;
        assert!(r.is_err(), "the check should outlast the client's 100 ms");
    }
    let t0 = Instant::now();
    while metric(&srv.base, "lsfm_builds_running").await > 0 {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "builds never ended"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get()) as u64;
    let most = metric(&srv.base, "lsfm_builds_running_max").await;
    assert!(
        most >= 1 && most <= cores,
        "{most} builds at once on {cores} cores"
    );
    srv.stop().await;
}
