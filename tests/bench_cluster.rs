//! `lsfm bench-cluster` keeps its contract on a real PostgreSQL: its JSON report has every
//! figure, every trivial section was committed exactly once (read back from the database by
//! this test, independently of the command's own check) and the stacks rendered by one and
//! by two workers are identical (to `lsfm render`'s); with `--pg-bin` its throwaway cluster is gone afterwards.
//! The timings themselves are not asserted (they are the benchmark's output, not its
//! contract). Without `LSFM_PG_BIN` the database tests are listed as ignored (build.rs);
//! the flag checks need no database.

use crate::pg_common::Postgres;
use crate::service_common::HEAVY;
use serde_json::Value;
use std::process::Command;

const SECTIONS: usize = 300;

fn bench(args: &[&str]) -> (std::process::Output, u32) {
    let child = Command::new(env!("CARGO_BIN_EXE_lsfm"))
        .arg("bench-cluster")
        .args(args)
        .args(["--sections", &SECTIONS.to_string(), "--claimers", "4"])
        .args(["--stack-sections", "4", "--workers", "1,2", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    (child.wait_with_output().unwrap(), pid)
}

fn num(v: &Value, path: &str) -> f64 {
    v.pointer(path)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("{path} is not a number in {v:#}"))
}

/// The report's contract: the figures exist, the verification's account, identical stacks.
fn assert_report(v: &Value) {
    for p in [
        "/machine/cores",
        "/throughput/wall_seconds",
        "/throughput/sections_per_second",
        "/throughput/claim_latency/p50_ms",
        "/throughput/claim_latency/p99_ms",
        "/throughput/claim_latency/max_ms",
        "/throughput/commit_latency/p50_ms",
        "/throughput/commit_latency/p99_ms",
        "/scaling/speedup",
        "/scaling/max_overhead_ms_per_section",
        "/scaling/render_baseline/wall_seconds",
    ] {
        assert!(num(v, p) > 0.0, "{p}: {v:#}");
    }
    assert_eq!(v["throughput"]["sections"], SECTIONS);
    assert_eq!(v["throughput"]["claimers"], 4);
    // a claim per section and one for the assembly
    assert_eq!(
        v["throughput"]["claim_latency"]["count"],
        SECTIONS + 1,
        "{v:#}"
    );
    assert_eq!(v["throughput"]["verified"]["sections_committed"], SECTIONS);
    assert_eq!(v["throughput"]["verified"]["each_exactly_once"], true);
    let runs = v["scaling"]["runs"].as_array().unwrap();
    assert_eq!(
        runs.iter()
            .map(|r| r["workers"].clone())
            .collect::<Vec<_>>(),
        [1, 2]
    );
    for r in runs {
        assert_eq!(r["sections"], 4);
        assert_eq!(r["threads_per_worker"], 1);
        assert!(r["wall_seconds"].as_f64().unwrap() > 0.0);
        // each section's own render seconds, as its worker recorded them
        assert!(r["render_seconds"].as_f64().unwrap() > 0.0);
        assert!(r["overhead_ms_per_section"].is_f64());
        assert!(r["overhead_vs_render_ms_per_section"].is_f64());
        // the breakdown: a timings line from each committed task (4 sections, the
        // assembly), every phase a duration, and the render's the one the queue recorded
        let b = &r["breakdown"];
        assert_eq!(b["tasks_timed"], 5, "{b:#}");
        for phase in [
            "idle",
            "claim",
            "prepare",
            "setup",
            "render",
            "write",
            "work_other",
            "publish",
            "commit",
            "cleanup",
            "assembly",
        ] {
            let ms = num(b, &format!("/ms_per_section/{phase}_ms"));
            assert!(ms.is_finite() && ms >= 0.0, "{phase}: {b:#}");
        }
        assert!(num(b, "/ms_per_section/unaccounted_ms").is_finite());
        let render_s = 4.0 * num(b, "/ms_per_section/render_ms") / 1e3;
        let recorded = r["render_seconds"].as_f64().unwrap();
        assert!(
            (render_s - recorded).abs() <= 1e-9 * recorded,
            "{render_s} s timed, {recorded} s recorded"
        );
        assert!(num(b, "/assembly_ms/publish_ms") > 0.0, "{b:#}");
    }
    // each run's files are those of `lsfm render` of the same job
    assert_eq!(v["scaling"]["identical_outputs"], true);
    // four sections' EXR + PNG + record, the job's files and stacks
    assert!(
        v["scaling"]["files_compared"].as_u64().unwrap() > 12,
        "{v:#}"
    );
}

#[test]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
fn on_a_given_queue_every_section_is_committed_once_and_the_stacks_are_identical() {
    let _heavy = HEAVY.blocking_lock();
    let pg = Postgres::start();
    let (o, _) = bench(&["--queue", &pg.url]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_report(&v);
    // the database's own account, read here: each trivial section done once, by its
    // first attempt, and the assembly; the stack jobs done with their four sections
    let rt = tokio::runtime::Runtime::new().unwrap();
    let (sections, finished, stacks) = rt.block_on(async {
        let db = sqlx::PgPool::connect(&pg.url).await.unwrap();
        let job = v["throughput"]["job"].as_str().unwrap();
        let sections: i64 = sqlx::query_scalar(
            "SELECT count(*) FROM lsfm_tasks
             WHERE job_id = $1 AND idx >= 0 AND state = 'done' AND attempts = 1",
        )
        .bind(job)
        .fetch_one(&db)
        .await
        .unwrap();
        let finished: String = sqlx::query_scalar("SELECT state FROM lsfm_jobs WHERE id = $1")
            .bind(job)
            .fetch_one(&db)
            .await
            .unwrap();
        let mut stacks = Vec::new();
        for r in v["scaling"]["runs"].as_array().unwrap() {
            let row: (String, i32) =
                sqlx::query_as("SELECT state, sections_done FROM lsfm_jobs WHERE id = $1")
                    .bind(r["job"].as_str().unwrap())
                    .fetch_one(&db)
                    .await
                    .unwrap();
            stacks.push(row);
        }
        (sections, finished, stacks)
    });
    assert_eq!(sections, SECTIONS as i64);
    assert_eq!(finished, "done");
    assert_eq!(stacks, [("done".to_string(), 4), ("done".to_string(), 4)]);
}

#[test]
#[cfg_attr(
    not(lsfm_postgres),
    ignore = "needs LSFM_PG_BIN: PostgreSQL's server binaries (initdb, pg_ctl; .ci/run finds or installs them)"
)]
fn with_pg_bin_it_runs_on_a_throwaway_cluster_that_is_removed_at_the_end() {
    let _heavy = HEAVY.blocking_lock();
    let bin = option_env!("LSFM_PG_BIN").unwrap_or_default();
    let (o, pid) = bench(&["--pg-bin", bin]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_report(&v);
    assert_eq!(v["database"]["url"], "throwaway cluster (--pg-bin)");
    let left: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.starts_with(&format!("lsfm-bc-{pid}-"))
                || n.starts_with(&format!("bench-cluster-{pid}-"))
        })
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn a_bad_flag_exits_2_naming_the_flag_its_range_and_the_value() {
    for (args, want) in [
        (
            &["--queue", "postgres://db/q", "--sections", "0"][..],
            "--sections: must be within 1–1000000, got 0",
        ),
        (
            &["--queue", "postgres://db/q", "--claimers", "100"][..],
            "--claimers: must be within 1–64, got 100",
        ),
        (
            &["--queue", "postgres://db/q", "--workers", "1,0"][..],
            "--workers",
        ),
        (&["--queue", "mysql://db/q"][..], "--queue"),
        (
            &["--pg-bin", "/nonexistent"][..],
            "--pg-bin: /nonexistent holds no initdb and pg_ctl",
        ),
        (&[][..], "--queue"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_lsfm"))
            .arg("bench-cluster")
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
