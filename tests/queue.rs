//! The shared section queue on a real PostgreSQL (a throwaway cluster per test, see
//! pg_common): `lsfm serve --queue` and `lsfm worker` processes give the bytes of `lsfm
//! render` with every section committed exactly once, a worker killed mid-section is
//! replaced once its lease lapses on the database's clock, one stopped by SIGTERM gives its
//! section back at once, a stale claim cannot commit, and a task out of attempts fails its
//! job. Without `LSFM_PG_BIN` these are listed as
//! ignored, with the reason (build.rs); the flag checks at the end need no database.

use crate::pg_common::{Postgres, Proc};
use crate::service_common::{cli_render, client, job, submit, wait_job, TestServer, HEAVY};
use lsfm::job::SectionDone;
use lsfm::queue::pg::NewJob;
use lsfm::queue::{Commit, JobState, PgQueue, Renewal, Task};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `lsfm worker` on the queue and store, one render thread, a lease of `lease_s`.
fn worker(url: &str, store: &Path, lease_s: f64) -> Proc {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lsfm"));
    c.arg("worker")
        .args(["--queue", url, "--threads", "1"])
        .arg("--store")
        .arg(store)
        .args(["--lease-s", &lease_s.to_string()]);
    Proc::spawn(c)
}

async fn ready(w: &mut Proc) {
    w.wait_line(Duration::from_secs(30), |l| l.starts_with("lsfm worker "))
        .await;
}

/// Every file under `dir`, by its path relative to it.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A JSON document without its timings (the only values that differ between two runs).
fn untimed(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| k != "seconds" && k != "samples_per_second")
                .map(|(k, v)| (k, untimed(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(untimed).collect()),
        other => other,
    }
}

/// The same files, byte for byte: the EXRs, PNGs, spectra, OME-TIFF stack and every key of
/// the OME-Zarr store; summary.json and the section records equal but for their timings.
fn assert_same_outputs(reference: &Path, got: &Path) {
    let (r, g) = (files(reference), files(got));
    assert_eq!(
        r.keys().collect::<Vec<_>>(),
        g.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (name, bytes) in &r {
        let timed = name == "summary.json" || name.starts_with(".section-");
        if timed {
            let parse = |b: &[u8]| untimed(serde_json::from_slice::<Value>(b).unwrap());
            assert_eq!(parse(bytes), parse(&g[name]), "{name}");
        } else {
            assert!(bytes == &g[name], "{name} differs from lsfm render's");
        }
    }
    assert!(r.contains_key("stack.ome.tif") && r.contains_key("spectra.json"));
}

/// The `committed <job> <task> attempt <n>` lines of the workers, for one job.
fn commits(workers: &[&Proc], id: &str) -> Vec<String> {
    workers
        .iter()
        .flat_map(|w| w.lines())
        .filter(|l| l.starts_with(&format!("committed {id} ")))
        .collect()
}

async fn queue(url: &str, lease: Duration) -> PgQueue {
    PgQueue::connect(url, lease).await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn two_workers_render_each_section_once_with_the_bytes_of_lsfm_render() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-two", |c| c.queue = Some(pg.url.clone())).await;
    let (mut a, mut b) = (
        worker(&pg.url, &srv.data, 5.0),
        worker(&pg.url, &srv.data, 5.0),
    );
    ready(&mut a).await;
    ready(&mut b).await;
    let sections = 6;
    let text = job("queued", 32, 16, sections);
    let c = client();
    let id = submit(&c, &srv.base, &text).await;
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done" || v["status"] == "failed"
    })
    .await;
    assert_eq!(v["status"], "done", "{v}");
    let reference = cli_render(&text, "queue-two-ref");
    assert_same_outputs(&reference, &store_out(&srv, &id));
    // every section committed once, on its first claim, and the assembly once
    let lines = commits(&[&a, &b], &id);
    for k in 0..sections {
        let line = format!("committed {id} section {k} attempt 1");
        assert_eq!(lines.iter().filter(|l| **l == line).count(), 1, "{lines:?}");
    }
    let assembly = format!("committed {id} assembly attempt 1");
    assert_eq!(lines.iter().filter(|l| **l == assembly).count(), 1);
    assert_eq!(lines.len(), sections as usize + 1, "{lines:?}");
    let p = queue(&pg.url, Duration::from_secs(5))
        .await
        .progress(&id)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(p.state, JobState::Done);
    assert_eq!(p.done.len(), sections as usize);
    assert!(p.done.iter().all(|s| s.attempt == 1), "{:?}", p.done);
    // the API counted each section once
    assert_eq!(v["progress"]["sections_done"], sections, "{v}");
    srv.stop().await;
}

/// The task of the job being rendered now: (idx, attempts), or None.
async fn running_task(pool: &sqlx::PgPool, id: &str) -> Option<(i32, i32)> {
    sqlx::query_as::<_, (i32, i32)>(
        "SELECT idx, attempts FROM lsfm_tasks WHERE job_id = $1 AND state = 'running'",
    )
    .bind(id)
    .fetch_optional(pool)
    .await
    .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_worker_killed_mid_section_is_replaced_when_its_lease_lapses() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-kill", |c| c.queue = Some(pg.url.clone())).await;
    let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
    let lease = 1.5;
    let mut a = worker(&pg.url, &srv.data, lease);
    ready(&mut a).await;
    // sections of about a second each on one thread
    let sections = 3;
    let text = job("killed", 64, 256, sections);
    let c = client();
    let id = submit(&c, &srv.base, &text).await;
    let t0 = Instant::now();
    let (idx, attempt) = loop {
        if let Some(t) = running_task(&db, &id).await {
            break t;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no claim");
        tokio::time::sleep(Duration::from_millis(5)).await;
    };
    a.kill();
    assert_eq!(attempt, 1);
    // killed mid-section: nothing committed, the claim still held (its lease not lapsed)
    assert!(commits(&[&a], &id).is_empty(), "{:?}", a.lines());
    assert_eq!(
        running_task(&db, &id).await,
        Some((idx, 1)),
        "killed too late"
    );
    let mut b = worker(&pg.url, &srv.data, lease);
    ready(&mut b).await;
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done" || v["status"] == "failed"
    })
    .await;
    assert_eq!(v["status"], "done", "{v}");
    // the killed section was claimed again (attempt 2) and committed once; the rest once
    let lines = commits(&[&a, &b], &id);
    for k in 0..sections as i32 {
        let n = if k == idx { 2 } else { 1 };
        let line = format!("committed {id} section {k} attempt {n}");
        assert_eq!(lines.iter().filter(|l| **l == line).count(), 1, "{lines:?}");
    }
    assert_eq!(lines.len(), sections as usize + 1, "{lines:?}");
    let reference = cli_render(&text, "queue-kill-ref");
    assert_same_outputs(&reference, &store_out(&srv, &id));
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn sigterm_gives_the_section_back_at_once() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-term", |c| c.queue = Some(pg.url.clone())).await;
    let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
    // a lease far longer than the test: only a release can free the section
    let lease = 600.0;
    let mut a = worker(&pg.url, &srv.data, lease);
    ready(&mut a).await;
    let text = job("stopped", 64, 256, 2);
    let c = client();
    let id = submit(&c, &srv.base, &text).await;
    let t0 = Instant::now();
    let (idx, _) = loop {
        if let Some(t) = running_task(&db, &id).await {
            break t;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no claim");
        tokio::time::sleep(Duration::from_millis(5)).await;
    };
    // SAFETY: kill only sends a signal to the child this test started and still owns.
    let sent = unsafe { libc::kill(a.child.id() as i32, libc::SIGTERM) };
    assert_eq!(sent, 0);
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = a.child.try_wait().unwrap() {
            break st;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "no exit after SIGTERM"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    };
    assert!(status.success(), "{status}");
    assert!(commits(&[&a], &id).is_empty(), "{:?}", a.lines());
    // given back, its attempt not counted: the next worker claims it as attempt 1
    let (state, attempts): (String, i32) =
        sqlx::query_as("SELECT state, attempts FROM lsfm_tasks WHERE job_id = $1 AND idx = $2")
            .bind(&id)
            .bind(idx)
            .fetch_one(&db)
            .await
            .unwrap();
    assert_eq!((state.as_str(), attempts), ("queued", 0));
    let mut b = worker(&pg.url, &srv.data, lease);
    ready(&mut b).await;
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(120), |v| {
        v["status"] == "done" || v["status"] == "failed"
    })
    .await;
    assert_eq!(v["status"], "done", "{v}");
    let line = format!("committed {id} section {idx} attempt 1");
    assert!(b.lines().contains(&line), "{:?}", b.lines());
    srv.stop().await;
}

/// Claims on `q` until one is granted, or panics after `limit` (the lease lapses on the
/// database's clock).
async fn claim_within(q: &PgQueue, worker: &str, limit: Duration) -> lsfm::queue::Claim {
    let t0 = Instant::now();
    loop {
        if let Some(c) = q.claim(worker).await.unwrap() {
            return c;
        }
        assert!(t0.elapsed() < limit, "no claim within {limit:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_stale_claim_can_neither_renew_nor_commit() {
    let pg = Postgres::start();
    let lease = Duration::from_millis(400);
    let (stalled, current) = (queue(&pg.url, lease).await, queue(&pg.url, lease).await);
    stalled
        .enqueue(&NewJob {
            id: "stale",
            name: "stale",
            request: "{}",
            out_key: "jobs/stale/out",
            sections: 1,
            max_attempts: 3,
        })
        .await
        .unwrap();
    let first = stalled.claim("w1").await.unwrap().unwrap();
    assert_eq!((first.task, first.attempt), (Task::Section(0), 1));
    // held: no one else gets it while the lease runs
    assert!(current.claim("w2").await.unwrap().is_none());
    assert_eq!(stalled.renew(&first).await.unwrap(), Renewal::Held);
    // w1 stalls; its lease lapses and w2 takes the section over
    let second = claim_within(&current, "w2", Duration::from_secs(10)).await;
    assert_eq!((second.task, second.attempt), (Task::Section(0), 2));
    assert_eq!(stalled.renew(&first).await.unwrap(), Renewal::Lost);
    let published = Arc::new(AtomicBool::new(false));
    let flag = published.clone();
    let late = stalled
        .commit(&first, None, move || {
            flag.store(true, Ordering::SeqCst);
            Ok(())
        })
        .await
        .unwrap();
    assert_eq!(late, Commit::Refused);
    assert!(
        !published.load(Ordering::SeqCst),
        "a refused commit published"
    );
    let done = Some(SectionDone {
        seconds: 0.5,
        samples: 10,
    });
    assert_eq!(
        current.commit(&second, done, || Ok(())).await.unwrap(),
        Commit::Accepted
    );
    // done once: the same claim cannot commit twice
    assert_eq!(
        current.commit(&second, done, || Ok(())).await.unwrap(),
        Commit::Refused
    );
    let p = current.progress("stale").await.unwrap().unwrap();
    assert_eq!(p.done.len(), 1);
    assert_eq!(p.done[0].attempt, 2);
    // the last section queued the job's assembly
    let fin = current.claim("w2").await.unwrap().unwrap();
    assert_eq!(fin.task, Task::Finish);
    assert_eq!(
        current.commit(&fin, None, || Ok(())).await.unwrap(),
        Commit::Accepted
    );
    let p = current.progress("stale").await.unwrap().unwrap();
    assert_eq!(p.state, JobState::Done);
}

#[tokio::test]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_section_whose_lease_lapses_on_every_attempt_fails_its_job() {
    let pg = Postgres::start();
    let q = queue(&pg.url, Duration::from_millis(300)).await;
    let job = NewJob {
        id: "lapses",
        name: "lapses",
        request: "{}",
        out_key: "jobs/lapses/out",
        sections: 2,
        max_attempts: 2,
    };
    q.enqueue(&job).await.unwrap();
    let c1 = q.claim("w").await.unwrap().unwrap();
    let c2 = q.claim("w").await.unwrap().unwrap();
    assert_eq!((c1.task, c2.task), (Task::Section(0), Task::Section(1)));
    // section 1 is committed; section 0's worker vanishes twice
    assert_eq!(
        q.commit(&c2, None, || Ok(())).await.unwrap(),
        Commit::Accepted
    );
    let again = claim_within(&q, "w", Duration::from_secs(10)).await;
    assert_eq!((again.task, again.attempt), (Task::Section(0), 2));
    let t0 = Instant::now();
    let p = loop {
        // a claim is what finds the lapsed lease; there is nothing left to grant
        assert!(q.claim("w").await.unwrap().is_none());
        let p = q.progress("lapses").await.unwrap().unwrap();
        if p.state != JobState::Running {
            break p;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the job never failed"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert_eq!(p.state, JobState::Failed);
    let error = p.error.unwrap_or_default();
    assert!(error.starts_with("section 0: "), "{error}");
    // a retry queues the failed section afresh; the committed one stays done
    q.enqueue(&job).await.unwrap();
    let retry = q.claim("w").await.unwrap().unwrap();
    assert_eq!((retry.task, retry.attempt), (Task::Section(0), 1));
    assert_eq!(q.progress("lapses").await.unwrap().unwrap().done.len(), 1);
}

fn lsfm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_queue_url_that_is_not_postgres_exits_2_naming_the_flag() {
    let store = crate::service_common::temp_dir("queue-flags");
    let store = store.to_string_lossy();
    for args in [
        vec!["worker", "--queue", "mysql://db/q", "--store", &store],
        vec![
            "worker",
            "--queue",
            "postgres://db/q",
            "--store",
            &store,
            "--lease-s",
            "0",
        ],
        vec!["serve", "--queue", "s3://bucket", "--data", &store],
    ] {
        let o = lsfm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--queue") || err.contains("--lease-s"),
            "{err}"
        );
    }
}

#[test]
fn an_unreachable_queue_is_an_error_not_a_hang() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let store = crate::service_common::temp_dir("queue-unreachable");
    let url = format!("postgres://lsfm:secret@127.0.0.1:{port}/q");
    let t0 = Instant::now();
    let o = lsfm(&[
        "worker",
        "--queue",
        &url,
        "--store",
        &store.to_string_lossy(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot reach the queue's database"), "{err}");
    assert!(!err.contains("secret"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(30));
}

/// Where the server keeps a job's output files (in the store the workers write to).
fn store_out(srv: &TestServer, id: &str) -> PathBuf {
    srv.data.join("jobs").join(id).join("out")
}
