//! The shared queue with its results in an S3-compatible object store: a real PostgreSQL
//! (pg_common) and a real S3 server, moto's server mode from `LSFM_PYTHON`'s venv
//! (`moto[server]`, tests/python/requirements.txt), started here, its bucket made with
//! boto3. `lsfm worker --store s3://…` renders a stack with the bytes of `lsfm render`,
//! which `lsfm serve --queue --store s3://…` mirrors and serves back; two API nodes on one
//! queue and store answer for every job from its submission (also while it waits for a
//! `--workers` slot of the node it was submitted to), watchers of either see every event,
//! and a job deleted through either leaves no object in the bucket, no row on the queue and
//! no node that answers for it. Without
//! both `LSFM_PYTHON` and `LSFM_PG_BIN` these are listed as ignored, with the reason
//! (build.rs); the flag check at the end needs neither.

use crate::pg_common::{assert_same_files, files, Postgres, Proc};
use crate::service_common::{cli_render, job, temp_dir, untar, Sse, HEAVY};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const TOKEN: &str = "store-test-token";
const BUCKET: &str = "lsfm-results";

/// A moto S3 server on a free port of 127.0.0.1, killed when dropped, with one bucket.
struct Moto {
    _proc: Proc,
    endpoint: String,
}

fn python() -> String {
    option_env!("LSFM_PYTHON").unwrap_or("python3").to_string()
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Moto {
    async fn start() -> Self {
        let port = free_port();
        let mut c = Command::new(python());
        c.args([
            "-m",
            "moto.server",
            "-H",
            "127.0.0.1",
            "-p",
            &port.to_string(),
        ]);
        let proc = Proc::spawn(c);
        let t0 = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "moto's server did not listen on {port}"
            );
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        let endpoint = format!("http://127.0.0.1:{port}");
        let make = format!(
            "import boto3; boto3.client('s3', endpoint_url='{endpoint}', region_name='us-east-1', \
             aws_access_key_id='test', aws_secret_access_key='test').create_bucket(Bucket='{BUCKET}')"
        );
        let o = Command::new(python()).args(["-c", &make]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        Self {
            _proc: proc,
            endpoint,
        }
    }

    /// The standard AWS environment for a client of this server.
    fn env(&self, c: &mut Command) {
        c.env("AWS_ACCESS_KEY_ID", "test")
            .env("AWS_SECRET_ACCESS_KEY", "test")
            .env("AWS_REGION", "us-east-1")
            .env("AWS_ENDPOINT_URL", &self.endpoint)
            .env("AWS_ALLOW_HTTP", "true");
    }
}

fn lsfm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lsfm"))
}

/// `lsfm serve --queue … --store …` as a process of its own (the AWS environment is the
/// process's); returns it and its base URL.
async fn api(moto: &Moto, queue: &str, store: &str, data: &Path) -> (Proc, String) {
    let mut c = lsfm();
    c.args([
        "serve",
        "--addr",
        "127.0.0.1:0",
        "--queue",
        queue,
        "--store",
        store,
    ])
    .args(["--token", TOKEN])
    .arg("--data")
    .arg(data);
    moto.env(&mut c);
    let mut p = Proc::spawn(c);
    let line = p
        .wait_line(Duration::from_secs(30), |l| {
            l.starts_with("lsfm serve listening on ")
        })
        .await;
    let base = line
        .trim_start_matches("lsfm serve listening on ")
        .to_string();
    (p, base)
}

async fn worker(moto: &Moto, queue: &str, store: &str) -> Proc {
    let mut c = lsfm();
    c.args([
        "worker",
        "--queue",
        queue,
        "--store",
        store,
        "--threads",
        "1",
    ]);
    moto.env(&mut c);
    let mut p = Proc::spawn(c);
    p.wait_line(Duration::from_secs(30), |l| l.starts_with("lsfm worker "))
        .await;
    p
}

fn client() -> reqwest::Client {
    let mut h = reqwest::header::HeaderMap::new();
    let bearer = format!("Bearer {TOKEN}");
    h.insert(reqwest::header::AUTHORIZATION, bearer.parse().unwrap());
    reqwest::Client::builder()
        .default_headers(h)
        .timeout(Duration::from_secs(120))
        .build()
        .unwrap()
}

async fn submit(c: &reqwest::Client, base: &str, body: &str) -> String {
    let r = c
        .post(format!("{base}/v1/jobs"))
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let v: Value = r.json().await.unwrap();
    v["id"].as_str().unwrap().to_string()
}

async fn status(c: &reqwest::Client, base: &str, id: &str) -> (u16, Value) {
    let r = c.get(format!("{base}/v1/jobs/{id}")).send().await.unwrap();
    let code = r.status().as_u16();
    (code, r.json().await.unwrap_or(Value::Null))
}

/// What `base` answers for job `id`, which it must know (200) at once: a job submitted to
/// another node is on the queue from its submission.
async fn known(c: &reqwest::Client, base: &str, id: &str) -> Value {
    let (code, v) = status(c, base, id).await;
    assert_eq!(code, 200, "{base} does not know {id}: {v}");
    v
}

/// Waits until `base` shows job `id` with status `want`.
async fn wait_status(c: &reqwest::Client, base: &str, id: &str, want: &str) -> Value {
    let t0 = Instant::now();
    loop {
        let (code, v) = status(c, base, id).await;
        assert_eq!(code, 200, "{v}");
        if v["status"] == want {
            return v;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "{base}: {id} is not {want}: {v}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Waits until `base` answers 404 for job `id`.
async fn wait_gone(c: &reqwest::Client, base: &str, id: &str) {
    let t0 = Instant::now();
    loop {
        let (code, v) = status(c, base, id).await;
        if code == 404 {
            return;
        }
        assert_eq!(code, 200, "{v}");
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{base} still has {id}: {v}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Waits until a node's folder of a job is gone (removed right after the job left its
/// table).
async fn wait_no_folder(dir: &Path) {
    let t0 = Instant::now();
    while dir.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{} is still there",
            dir.display()
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The objects under `prefix` in the moto bucket (boto3's listing, all pages).
fn objects_under(moto: &Moto, prefix: &str) -> Vec<String> {
    let list = format!(
        "import boto3\n\
         s3 = boto3.client('s3', endpoint_url='{}', region_name='us-east-1', \
           aws_access_key_id='test', aws_secret_access_key='test')\n\
         for page in s3.get_paginator('list_objects_v2').paginate(Bucket='{BUCKET}', Prefix='{prefix}'):\n\
         \x20   for o in page.get('Contents', []):\n\
         \x20       print(o['Key'])\n",
        moto.endpoint
    );
    let o = Command::new(python()).args(["-c", &list]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

async fn wait_done(c: &reqwest::Client, base: &str, id: &str) -> Value {
    let t0 = Instant::now();
    loop {
        let (code, v) = status(c, base, id).await;
        assert_eq!(code, 200, "{v}");
        if v["status"] == "done" || v["status"] == "failed" {
            return v;
        }
        assert!(t0.elapsed() < Duration::from_secs(180), "not done: {v}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The job's stack tar from `base`, by file name (without the job's folder).
async fn stack(c: &reqwest::Client, base: &str, id: &str) -> BTreeMap<String, Vec<u8>> {
    let r = c
        .get(format!("{base}/v1/jobs/{id}/stack"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let bytes = r.bytes().await.unwrap();
    untar(&bytes)
        .into_iter()
        .map(|(name, b)| (name.trim_start_matches(&format!("{id}/")).to_string(), b))
        .collect()
}

fn store_out(data: &Path, id: &str) -> PathBuf {
    data.join("jobs").join(id).join("out")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_postgres)),
    ignore = "needs LSFM_PYTHON (a venv with moto[server] and boto3: tests/python/requirements.txt) and LSFM_PG_BIN (PostgreSQL's server binaries)"
)]
async fn a_stack_rendered_into_s3_is_byte_identical_to_lsfm_render_and_served_back() {
    let _heavy = HEAVY.lock().await;
    let (pg, moto) = (Postgres::start(), Moto::start().await);
    let store = format!("s3://{BUCKET}/cluster-a");
    let data = temp_dir("s3-api");
    let (_api, base) = api(&moto, &pg.url, &store, &data).await;
    let (_a, _b) = (
        worker(&moto, &pg.url, &store).await,
        worker(&moto, &pg.url, &store).await,
    );
    let text = job("s3-stack", 32, 16, 4);
    let c = client();
    let id = submit(&c, &base, &text).await;
    let v = wait_done(&c, &base, &id).await;
    assert_eq!(v["status"], "done", "{v}");
    assert_eq!(v["progress"]["sections_done"], 4, "{v}");
    let reference = files(&cli_render(&text, "s3-ref"));
    // what the API mirrored from the bucket: every file of lsfm render, no other
    let mirrored = files(&store_out(&data, &id));
    assert_eq!(
        reference.keys().collect::<Vec<_>>(),
        mirrored.keys().collect::<Vec<_>>(),
        "the same files"
    );
    assert_same_files(&reference, &mirrored);
    assert!(mirrored.contains_key("stack.ome.tif"));
    // and what it serves: the stack tar, one section's EXR
    let served = stack(&c, &base, &id).await;
    assert!(
        served.contains_key("section-0003.exr"),
        "{:?}",
        served.keys()
    );
    assert_same_files(&reference, &served);
    let exr = c
        .get(format!("{base}/v1/jobs/{id}/sections/2"))
        .send()
        .await
        .unwrap();
    assert_eq!(exr.status(), 200);
    assert!(exr.bytes().await.unwrap()[..] == reference["section-0002.exr"][..]);
    // nothing went to the API's own data directory but its mirror: the workers had no
    // access to it (no staging folder there)
    assert!(!data.join("staging").exists());
}

/// Reads `sse` to its terminal event; returns the events' names.
async fn events_to_the_end(mut sse: Sse) -> Vec<(String, Value)> {
    let mut seen = Vec::new();
    while let Some((name, data)) = sse.next(Duration::from_secs(180)).await {
        let end = matches!(name.as_str(), "done" | "failed" | "cancelled");
        seen.push((name, data));
        if end {
            break;
        }
    }
    seen
}

async fn events(c: &reqwest::Client, base: &str, id: &str) -> Sse {
    let r = c
        .get(format!("{base}/v1/jobs/{id}/events"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200, "{base}: events of {id}");
    Sse::new(r)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_postgres)),
    ignore = "needs LSFM_PYTHON (a venv with moto[server] and boto3: tests/python/requirements.txt) and LSFM_PG_BIN (PostgreSQL's server binaries)"
)]
async fn two_api_nodes_on_one_queue_answer_for_every_job_and_both_see_its_events() {
    let _heavy = HEAVY.lock().await;
    let (pg, moto) = (Postgres::start(), Moto::start().await);
    let store = format!("s3://{BUCKET}/two-nodes");
    let (data_a, data_b) = (temp_dir("s3-node-a"), temp_dir("s3-node-b"));
    let (_node_a, a) = api(&moto, &pg.url, &store, &data_a).await;
    let (_node_b, b) = api(&moto, &pg.url, &store, &data_b).await;
    let c = client();
    // submitted to A before any worker runs: B has never been asked about it
    let sections = 3;
    let text = job("two-nodes", 32, 16, sections);
    let id = submit(&c, &a, &text).await;
    let v = known(&c, &b, &id).await;
    assert_eq!(v["id"], id.as_str());
    assert_eq!(v["name"], "two-nodes");
    let (sse_a, sse_b) = (events(&c, &a, &id).await, events(&c, &b, &id).await);
    let _w = worker(&moto, &pg.url, &store).await;
    let (ev_a, ev_b) = tokio::join!(events_to_the_end(sse_a), events_to_the_end(sse_b));
    for (node, ev) in [("A", &ev_a), ("B", &ev_b)] {
        let mut done: Vec<u64> = ev
            .iter()
            .filter(|(n, _)| n == "section")
            .map(|(_, d)| d["index"].as_u64().unwrap_or(u64::MAX))
            .collect();
        done.sort();
        assert_eq!(done, [0, 1, 2], "node {node}: every section once: {ev:?}");
        assert_eq!(
            ev.last().map(|(n, _)| n.as_str()),
            Some("done"),
            "node {node}: {ev:?}"
        );
    }
    let (va, vb) = (wait_done(&c, &a, &id).await, wait_done(&c, &b, &id).await);
    assert_eq!(
        (va["status"].clone(), vb["status"].clone()),
        ("done".into(), "done".into())
    );
    assert_eq!(vb["progress"]["sections_done"], sections);
    // the files, fetched from the node the job was not submitted to
    let reference = files(&cli_render(&text, "two-nodes-ref"));
    let from_b = stack(&c, &b, &id).await;
    assert!(
        from_b.contains_key("section-0002.exr"),
        "{:?}",
        from_b.keys()
    );
    assert_same_files(&reference, &from_b);
    assert_eq!(
        from_b,
        stack(&c, &a, &id).await,
        "both nodes serve the same files"
    );
    // a job id neither node nor the queue knows is still 404 on both
    for base in [&a, &b] {
        assert_eq!(status(&c, base, "0000000000000000").await.0, 404);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_postgres)),
    ignore = "needs LSFM_PYTHON (a venv with moto[server] and boto3: tests/python/requirements.txt) and LSFM_PG_BIN (PostgreSQL's server binaries)"
)]
async fn a_job_cancelled_on_one_node_is_cancelled_on_the_other() {
    let _heavy = HEAVY.lock().await;
    let (pg, moto) = (Postgres::start(), Moto::start().await);
    let store = format!("s3://{BUCKET}/cancel");
    let (data_a, data_b) = (temp_dir("s3-cancel-a"), temp_dir("s3-cancel-b"));
    let (_node_a, a) = api(&moto, &pg.url, &store, &data_a).await;
    let (_node_b, b) = api(&moto, &pg.url, &store, &data_b).await;
    let c = client();
    // no worker: the job stays running on the queue until cancelled
    let id = submit(&c, &a, &job("cancel-b", 32, 16, 2)).await;
    let sse_a = events(&c, &a, &id).await;
    known(&c, &b, &id).await;
    let r = c.delete(format!("{b}/v1/jobs/{id}")).send().await.unwrap();
    assert!(r.status().is_success(), "{}", r.status());
    let ev = events_to_the_end(sse_a).await;
    assert_eq!(
        ev.last().map(|(n, _)| n.as_str()),
        Some("cancelled"),
        "{ev:?}"
    );
    assert_eq!(status(&c, &a, &id).await.1["status"], "cancelled");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_postgres)),
    ignore = "needs LSFM_PYTHON (a venv with moto[server] and boto3: tests/python/requirements.txt) and LSFM_PG_BIN (PostgreSQL's server binaries)"
)]
async fn a_job_waiting_for_a_slot_is_shown_watched_and_cancelled_on_another_node() {
    let _heavy = HEAVY.lock().await;
    let (pg, moto) = (Postgres::start(), Moto::start().await);
    let store = format!("s3://{BUCKET}/waiting");
    let (data_a, data_b) = (temp_dir("s3-wait-a"), temp_dir("s3-wait-b"));
    // each node has one --workers slot (the default)
    let (_node_a, a) = api(&moto, &pg.url, &store, &data_a).await;
    let (_node_b, b) = api(&moto, &pg.url, &store, &data_b).await;
    let c = client();
    let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
    let state = |id: String| {
        let db = db.clone();
        async move {
            sqlx::query_scalar::<_, String>("SELECT state FROM lsfm_jobs WHERE id = $1")
                .bind(id)
                .fetch_optional(&db)
                .await
                .unwrap()
        }
    };
    // no worker: the first job holds A's slot, running on the queue; the second waits
    let first = submit(&c, &a, &job("holds-the-slot", 32, 16, 2)).await;
    wait_status(&c, &a, &first, "running").await;
    let second = submit(&c, &a, &job("waits", 32, 16, 2)).await;
    assert_eq!(state(second.clone()).await.as_deref(), Some("waiting"));
    // B knows it at once, queued, and can watch it
    let v = known(&c, &b, &second).await;
    assert_eq!(v["status"], "queued", "{v}");
    assert_eq!(v["name"], "waits");
    let mut sse_b = events(&c, &b, &second).await;
    let (name, data) = sse_b.next(Duration::from_secs(10)).await.unwrap();
    assert_eq!(
        (name.as_str(), &data["status"]),
        ("progress", &"queued".into())
    );
    let sse_a = events(&c, &a, &second).await;
    // still waiting: A's slot is taken; cancelled through B
    assert_eq!(state(second.clone()).await.as_deref(), Some("waiting"));
    let r = c
        .delete(format!("{b}/v1/jobs/{second}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled", "{v}");
    assert_eq!(state(second.clone()).await.as_deref(), Some("cancelled"));
    // the watchers of both nodes see it end, and A shows it cancelled without a slot
    let (ev_a, ev_b) = tokio::join!(events_to_the_end(sse_a), events_to_the_end(sse_b));
    for (node, ev) in [("A", &ev_a), ("B", &ev_b)] {
        assert_eq!(
            ev.last().map(|(n, _)| n.as_str()),
            Some("cancelled"),
            "node {node}: {ev:?}"
        );
        assert!(
            ev.iter().all(|(n, _)| n != "section"),
            "node {node}: {ev:?}"
        );
    }
    let v = wait_status(&c, &a, &second, "cancelled").await;
    assert!(v["started_at"].is_null(), "it never ran: {v}");
    // the first job still holds A's slot, untouched
    assert_eq!(state(first.clone()).await.as_deref(), Some("running"));
    assert_eq!(known(&c, &a, &first).await["status"], "running");
    // once A's slot is free the cancelled job is not started: a third one is
    let third = submit(&c, &a, &job("next", 32, 16, 1)).await;
    assert_eq!(known(&c, &b, &third).await["status"], "queued");
    let r = c
        .delete(format!("{a}/v1/jobs/{first}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    wait_status(&c, &b, &third, "running").await;
    assert_eq!(state(second.clone()).await.as_deref(), Some("cancelled"));
    assert_eq!(state(third.clone()).await.as_deref(), Some("running"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(all(lsfm_python, lsfm_postgres)),
    ignore = "needs LSFM_PYTHON (a venv with moto[server] and boto3: tests/python/requirements.txt) and LSFM_PG_BIN (PostgreSQL's server binaries)"
)]
async fn a_deleted_job_leaves_no_object_no_row_and_no_node_that_knows_it() {
    let _heavy = HEAVY.lock().await;
    let (pg, moto) = (Postgres::start(), Moto::start().await);
    let store = format!("s3://{BUCKET}/deleted");
    let (data_a, data_b) = (temp_dir("s3-del-a"), temp_dir("s3-del-b"));
    let (_node_a, a) = api(&moto, &pg.url, &store, &data_a).await;
    let (_node_b, b) = api(&moto, &pg.url, &store, &data_b).await;
    let c = client();
    let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
    let rows = |id: String| {
        let db = db.clone();
        async move {
            sqlx::query_scalar::<_, i64>(
                "SELECT (SELECT count(*) FROM lsfm_jobs WHERE id = $1)
                      + (SELECT count(*) FROM lsfm_tasks WHERE job_id = $1)",
            )
            .bind(id)
            .fetch_one(&db)
            .await
            .unwrap()
        }
    };
    let mut w = worker(&moto, &pg.url, &store).await;
    // a finished job, held by both nodes (B mirrored it), deleted through A
    let done = submit(&c, &a, &job("deleted-done", 32, 16, 2)).await;
    assert_eq!(wait_done(&c, &a, &done).await["status"], "done");
    assert_eq!(wait_done(&c, &b, &done).await["status"], "done");
    let prefix = format!("deleted/jobs/{done}/");
    let before = objects_under(&moto, &prefix);
    assert!(
        before.iter().any(|k| k.ends_with("/section-0001.exr")),
        "{before:?}"
    );
    assert!(rows(done.clone()).await > 0);
    assert!(store_out(&data_b, &done).exists());
    let r = c
        .delete(format!("{a}/v1/jobs/{done}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(
        (v["deleted"].clone(), v["status"].clone()),
        (true.into(), "done".into())
    );
    assert_eq!(objects_under(&moto, &prefix), Vec::<String>::new());
    assert_eq!(rows(done.clone()).await, 0, "its rows are off the queue");
    assert_eq!(status(&c, &a, &done).await.0, 404);
    wait_gone(&c, &b, &done).await;
    wait_no_folder(&data_b.join("jobs").join(&done)).await;
    assert!(!data_a.join("jobs").join(&done).exists());
    // a second DELETE, on either node, finds nothing
    for base in [&a, &b] {
        let r = c
            .delete(format!("{base}/v1/jobs/{done}"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 404);
    }
    // a running job: its DELETE cancels it (as the embedded service does), the next one
    // deletes it; both answered by the node it was not submitted to
    w.kill();
    let running = submit(&c, &a, &job("deleted-running", 32, 16, 2)).await;
    wait_status(&c, &a, &running, "running").await;
    let r = c
        .delete(format!("{b}/v1/jobs/{running}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled", "{v}");
    wait_status(&c, &a, &running, "cancelled").await;
    let r = c
        .delete(format!("{b}/v1/jobs/{running}"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["deleted"], true, "{v}");
    assert_eq!(rows(running.clone()).await, 0);
    assert_eq!(
        objects_under(&moto, &format!("deleted/jobs/{running}/")),
        Vec::<String>::new()
    );
    assert_eq!(status(&c, &b, &running).await.0, 404);
    wait_gone(&c, &a, &running).await;
    wait_no_folder(&data_a.join("jobs").join(&running)).await;
}

#[test]
fn a_store_of_an_unknown_scheme_exits_2_naming_the_flag() {
    let dir = temp_dir("store-flags");
    let dir = dir.to_string_lossy().into_owned();
    for args in [
        vec![
            "worker",
            "--queue",
            "postgres://db/q",
            "--store",
            "gs://bucket/x",
        ],
        vec![
            "worker",
            "--queue",
            "postgres://db/q",
            "--store",
            "file://relative",
        ],
        vec![
            "serve",
            "--queue",
            "postgres://db/q",
            "--store",
            "ftp://host/x",
            "--data",
            &dir,
        ],
        // a store without a queue has no workers to write it
        vec!["serve", "--store", "s3://bucket/x", "--data", &dir],
    ] {
        let o = lsfm().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--store"), "{args:?}: {err}");
    }
}
