//! The shared section queue on a real PostgreSQL (a throwaway cluster per test, see
//! pg_common): `lsfm serve --queue` and `lsfm worker` processes give the bytes of `lsfm
//! render` with every section committed exactly once, a worker killed mid-section is
//! replaced once its lease lapses on the database's clock, one stopped by SIGTERM gives its
//! section back at once, a job cancelled through the API stops its worker within a second,
//! a stack completes when the database restarts mid-stack, a stale claim cannot commit, a
//! task out of attempts fails its job, and a job waits on the queue until started and, once
//! deleted, is never put back. Without `LSFM_PG_BIN` these are listed as ignored,
//! with the reason (build.rs); the flag checks at the end need no database.

use crate::pg_common::{assert_same_files, files, Postgres, Proc};
use crate::service_common::{cli_render, client, job, submit, wait_job, TestServer, HEAVY};
use lsfm::job::SectionDone;
use lsfm::queue::pg::{Deletion, NewJob, Start};
use lsfm::queue::{Commit, JobState, PgQueue, Renewal, Task};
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

/// The same files, byte for byte: the EXRs, PNGs, spectra, OME-TIFF stack and every key of
/// the OME-Zarr store; summary.json and the section records equal but for their timings.
fn assert_same_outputs(reference: &Path, got: &Path) {
    let (r, g) = (files(reference), files(got));
    assert_eq!(
        r.keys().collect::<Vec<_>>(),
        g.keys().collect::<Vec<_>>(),
        "the same files"
    );
    assert_same_files(&r, &g);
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

/// A task's (state, attempts).
async fn task_row(pool: &sqlx::PgPool, id: &str, idx: i32) -> (String, i32) {
    sqlx::query_as("SELECT state, attempts FROM lsfm_tasks WHERE job_id = $1 AND idx = $2")
        .bind(id)
        .bind(idx)
        .fetch_one(pool)
        .await
        .unwrap()
}

/// Waits for the job's first claim: (idx, attempts) of the task being rendered.
async fn first_claim(db: &sqlx::PgPool, id: &str) -> (i32, i32) {
    let t0 = Instant::now();
    loop {
        if let Some(t) = running_task(db, id).await {
            return t;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no claim");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_job_cancelled_through_the_api_stops_its_worker_within_a_second() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-cancel", |c| c.queue = Some(pg.url.clone())).await;
    let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
    // a lease far longer than the test (renewed every 200 s): only the stop channel can
    // tell the worker in time
    let mut a = worker(&pg.url, &srv.data, 600.0);
    ready(&mut a).await;
    // sections of several seconds each on one thread, so the cancel lands while the first
    // is claimed (its scene being built or its render running): the worker hears it
    // whenever it lands (its stop subscription predates the claim) and gives the claim
    // back. Many short tiles (16 × 16 px × 256 samples; the render looks for a stop
    // between tiles) rather than few long ones: the stop's latency is a tile's, not the
    // section's
    let text = job("cancelled", 128, 256, 2);
    let c = client();
    let id = submit(&c, &srv.base, &text).await;
    let (idx, attempt) = first_claim(&db, &id).await;
    assert_eq!(attempt, 1);
    let t0 = Instant::now();
    let r = c
        .delete(format!("{}/v1/jobs/{id}", srv.base))
        .send()
        .await
        .unwrap();
    assert!(r.status().is_success(), "{}", r.status());
    // the render stopped (a finished one would have tried to commit, and said nothing)
    // and the claim was given back, its attempt not counted
    let line = format!("stopped {id} section {idx} attempt 1: the job ended");
    let stopped_after = loop {
        let (state, attempts) = task_row(&db, &id, idx).await;
        if a.lines().contains(&line) && (state.as_str(), attempts) == ("queued", 0) {
            break t0.elapsed();
        }
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "the worker did not stop: {state} {attempts} {:?}",
            a.lines()
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    };
    eprintln!(
        "cancel to the worker's stop: {:.3} s",
        stopped_after.as_secs_f64()
    );
    assert!(
        stopped_after < Duration::from_secs(1),
        "stopped {stopped_after:?} after the cancel"
    );
    assert!(commits(&[&a], &id).is_empty(), "{:?}", a.lines());
    let p = queue(&pg.url, Duration::from_secs(5))
        .await
        .progress(&id)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(p.state, JobState::Cancelled);
    assert!(p.done.is_empty());
    // the worker goes on serving the queue
    assert!(a.child.try_wait().unwrap().is_none(), "the worker exited");
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(10), |v| {
        v["status"] != "running"
    })
    .await;
    assert_eq!(v["status"], "cancelled", "{v}");
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_stack_completes_when_the_database_restarts_mid_stack() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-restart", |c| c.queue = Some(pg.url.clone())).await;
    let (mut a, mut b) = (
        worker(&pg.url, &srv.data, 5.0),
        worker(&pg.url, &srv.data, 5.0),
    );
    ready(&mut a).await;
    ready(&mut b).await;
    let sections = 6;
    let text = job("restarted", 64, 128, sections);
    let c = client();
    let id = submit(&c, &srv.base, &text).await;
    // mid-stack: once the first section is committed
    let t0 = Instant::now();
    while commits(&[&a, &b], &id).is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(120), "no commit");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    pg.stop();
    let before = commits(&[&a, &b], &id).len();
    assert!(before < sections as usize, "the stack ended first");
    // the database away for a while (every connection of the workers and the API lost)
    tokio::time::sleep(Duration::from_millis(1500)).await;
    pg.start_again();
    let v = wait_job(&c, &srv.base, &id, Duration::from_secs(180), |v| {
        v["status"] == "done" || v["status"] == "failed"
    })
    .await;
    assert_eq!(v["status"], "done", "{v}");
    // every section committed exactly once (whichever attempt), the assembly once
    let lines = commits(&[&a, &b], &id);
    for k in 0..sections {
        let prefix = format!("committed {id} section {k} attempt ");
        let n = lines.iter().filter(|l| l.starts_with(&prefix)).count();
        assert_eq!(n, 1, "section {k}: {lines:?}");
    }
    let assembly = format!("committed {id} assembly attempt ");
    assert_eq!(lines.iter().filter(|l| l.starts_with(&assembly)).count(), 1);
    assert_eq!(lines.len(), sections as usize + 1, "{lines:?}");
    let p = queue(&pg.url, Duration::from_secs(5))
        .await
        .progress(&id)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((p.state, p.done.len()), (JobState::Done, sections as usize));
    assert_eq!(v["progress"]["sections_done"], sections, "{v}");
    let reference = cli_render(&text, "queue-restart-ref");
    assert_same_outputs(&reference, &store_out(&srv, &id));
    // the workers lived through it
    assert!(a.child.try_wait().unwrap().is_none() && b.child.try_wait().unwrap().is_none());
    srv.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_worker_serves_its_health_and_metrics_on_its_own_port_and_exits_once_idle() {
    let _heavy = HEAVY.lock().await;
    let pg = Postgres::start();
    let srv = TestServer::start("queue-metrics", |c| c.queue = Some(pg.url.clone())).await;
    let mut c = Command::new(env!("CARGO_BIN_EXE_lsfm"));
    c.arg("worker")
        .args(["--queue", &pg.url, "--threads", "1", "--lease-s", "5"])
        .arg("--store")
        .arg(&srv.data)
        .args(["--metrics-addr", "127.0.0.1:0", "--exit-idle-s", "5"]);
    let mut w = Proc::spawn(c);
    let line = w
        .wait_line(Duration::from_secs(30), |l| l.starts_with("metrics on "))
        .await;
    let base = line.trim_start_matches("metrics on ").to_string();
    ready(&mut w).await;
    let http = client();
    let get = |path: &str| {
        let (http, url) = (http.clone(), format!("{base}{path}"));
        async move {
            let r = http.get(url).send().await.unwrap();
            (r.status().as_u16(), r.text().await.unwrap())
        }
    };
    let (status, _) = get("/healthz").await;
    assert_eq!(status, 200);
    let (_, before) = get("/metrics").await;
    assert!(
        before.contains("lsfm_worker_sections_done_total 0\n"),
        "{before}"
    );
    let sections = 2;
    let id = submit(&http, &srv.base, &job("scraped", 32, 16, sections)).await;
    let done = format!("committed {id} assembly attempt 1");
    w.wait_line(Duration::from_secs(120), |l| l == done).await;
    let (status, text) = get("/metrics").await;
    assert_eq!(status, 200);
    for want in [
        "lsfm_worker_sections_done_total 2\n",
        "lsfm_worker_assemblies_done_total 1\n",
        "lsfm_worker_tasks_failed_total 0\n",
        "lsfm_worker_tasks_released_total 0\n",
        "lsfm_worker_section_seconds_count 2\n",
        "lsfm_worker_section_seconds_bucket{le=\"+Inf\"} 2\n",
        "# TYPE lsfm_worker_section_seconds histogram\n",
        "lsfm_worker_queue_up 1\n",
    ] {
        assert!(text.contains(want), "no {want:?} in\n{text}");
    }
    // the sum is the sections' render seconds, as the queue recorded them
    let sum: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("lsfm_worker_section_seconds_sum "))
        .and_then(|v| v.parse().ok())
        .unwrap();
    let p = queue(&pg.url, Duration::from_secs(5))
        .await
        .progress(&id)
        .await
        .unwrap()
        .unwrap();
    let recorded: f64 = p.done.iter().map(|s| s.seconds).sum();
    assert!(
        sum > 0.0 && (sum - recorded).abs() < 1e-6,
        "{sum} vs {recorded}"
    );
    // the queue drained: the worker exits by itself, successfully
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = w.child.try_wait().unwrap() {
            break st;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "still running when idle"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    assert!(status.success(), "{status}");
    assert!(
        w.lines().iter().any(|l| l.starts_with("idle for ")),
        "{:?}",
        w.lines()
    );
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
        .enqueue(
            &NewJob {
                id: "stale",
                name: "stale",
                request: "{}",
                out_key: "jobs/stale/out",
                sections: 1,
                max_attempts: 3,
            },
            Start::Fresh,
        )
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
        ..SectionDone::default()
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
    q.enqueue(&job, Start::Fresh).await.unwrap();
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
    q.enqueue(&job, Start::Retry).await.unwrap();
    let retry = q.claim("w").await.unwrap().unwrap();
    assert_eq!((retry.task, retry.attempt), (Task::Section(0), 1));
    assert_eq!(q.progress("lapses").await.unwrap().unwrap().done.len(), 1);
}

#[tokio::test]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
async fn a_job_waits_until_started_and_once_deleted_is_never_put_back() {
    let pg = Postgres::start();
    let q = queue(&pg.url, Duration::from_secs(30)).await;
    let job = NewJob {
        id: "waits",
        name: "waits",
        request: "{}",
        out_key: "jobs/waits/out",
        sections: 2,
        max_attempts: 3,
    };
    // submitted: on the queue, waiting, nothing of it claimable
    q.submit(&job).await.unwrap();
    q.submit(&job).await.unwrap();
    assert_eq!(q.state("waits").await.unwrap(), Some(JobState::Waiting));
    assert!(q.claim("w").await.unwrap().is_none());
    // a waiting (or running) job is not deleted, and what it left is not touched
    let touched = AtomicBool::new(false);
    let t = &touched;
    let d = q
        .delete("waits", || async move {
            t.store(true, Ordering::Relaxed);
            Ok(())
        })
        .await
        .unwrap();
    assert_eq!(d, Deletion::NotFinished(JobState::Waiting));
    assert!(!touched.load(Ordering::Relaxed));
    // started: its sections claimable; a second start changes nothing
    assert_eq!(
        q.enqueue(&job, Start::Fresh).await.unwrap(),
        Some(JobState::Running)
    );
    let c = q.claim("w").await.unwrap().unwrap();
    assert_eq!((c.task, c.attempt), (Task::Section(0), 1));
    assert_eq!(
        q.enqueue(&job, Start::Fresh).await.unwrap(),
        Some(JobState::Running)
    );
    q.cancel("waits").await.unwrap();
    // a plain start does not revive a cancelled job; only a retry would
    assert_eq!(
        q.enqueue(&job, Start::Fresh).await.unwrap(),
        Some(JobState::Cancelled)
    );
    // deleted: its store's objects removed first, its rows gone, its id kept
    let d = q
        .delete("waits", || async move {
            t.store(true, Ordering::Relaxed);
            Ok(())
        })
        .await
        .unwrap();
    assert_eq!(d, Deletion::Deleted);
    assert!(touched.load(Ordering::Relaxed));
    assert!(q.progress("waits").await.unwrap().is_none());
    let ids = ["waits".to_string(), "never".to_string()];
    assert_eq!(q.states(&ids).await.unwrap(), [("waits".to_string(), None)]);
    // neither a retry nor a fresh start puts it back
    for start in [Start::Retry, Start::Fresh] {
        assert_eq!(q.enqueue(&job, start).await.unwrap(), None);
    }
    assert!(q.state("waits").await.unwrap().is_none());
    let d = q.delete("never", || async { Ok(()) }).await.unwrap();
    assert_eq!(d, Deletion::Absent);
    // a waiting job cancelled is cancelled, and then deletable
    let other = NewJob {
        id: "other",
        out_key: "jobs/other/out",
        ..job.clone()
    };
    q.submit(&other).await.unwrap();
    q.cancel("other").await.unwrap();
    assert_eq!(q.state("other").await.unwrap(), Some(JobState::Cancelled));
    let d = q.delete("other", || async { Ok(()) }).await.unwrap();
    assert_eq!(d, Deletion::Deleted);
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
    let store = store.to_string_lossy().into_owned();
    let worker = |extra: &[&str], url: &str| {
        let mut a = vec!["worker", "--queue", url, "--store", store.as_str()];
        a.extend_from_slice(extra);
        a.into_iter().map(str::to_string).collect::<Vec<_>>()
    };
    let serve = ["serve", "--queue", "s3://bucket", "--data", store.as_str()].map(str::to_string);
    for (args, flag) in [
        (worker(&[], "mysql://db/q"), "--queue"),
        (worker(&["--lease-s", "0"], "postgres://db/q"), "--lease-s"),
        (
            worker(&["--metrics-addr", "localhost"], "postgres://db/q"),
            "--metrics-addr",
        ),
        (
            worker(&["--exit-idle-s", "0"], "postgres://db/q"),
            "--exit-idle-s",
        ),
        (serve.to_vec(), "--queue"),
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = lsfm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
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
