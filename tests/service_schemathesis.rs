//! An independent fuzzer against the API as api/openapi.yaml describes it: schemathesis
//! (tests/python/requirements.txt, in the venv `LSFM_PYTHON` names) runs every check
//! (`--checks all`) in every phase against a live server and must find no failure; its
//! stateful phase, following the document's links from `POST /v1/jobs`, must reach the
//! job routes with a job it submitted. The one check configured is in
//! tests/python/schemathesis.toml, with the reason.
//!
//! Jobs it submits render: the server runs one worker with small limits (a job over them
//! is a 422, which the configuration allows for `POST /v1/jobs`) and a queue of two, so the
//! run stays short (about 20 s).

use crate::service_common::TestServer;
use lsfm::spec::Limits;
use serde_json::Value;
use std::time::{Duration, Instant};

/// Test cases per operation and phase: enough to reach every route, short on 2 cores.
const MAX_EXAMPLES: &str = "25";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[cfg_attr(
    not(lsfm_python),
    ignore = "needs LSFM_PYTHON: a Python with schemathesis (tests/python/requirements.txt; .ci/run makes the venv)"
)]
async fn schemathesis_finds_no_failure_and_its_stateful_phase_reaches_the_job_routes() {
    let srv = TestServer::start("schemathesis", |c| {
        c.workers = 1;
        // a full queue answers 429 (which schemathesis accepts): the streams it opens on a
        // job then wait for at most two jobs before it
        c.max_queued = 2;
        c.limits = Limits {
            max_voxels: 100_000,
            max_samples: 20_000,
            max_pixels_per_axis: 64,
            max_sections: 4,
            max_memory_bytes: 256 << 20,
        };
    })
    .await;
    let root = env!("CARGO_MANIFEST_DIR");
    let reports = srv.data.join("schemathesis");
    let args: Vec<std::ffi::OsString> = vec![
        srv.base.clone().into(),
        format!("{root}/api/openapi.yaml").into(),
        format!("{root}/tests/python/schemathesis.toml").into(),
        reports.into_os_string(),
        MAX_EXAMPLES.into(),
    ];
    let t0 = Instant::now();
    let v: Value = tokio::task::spawn_blocking(move || {
        let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        crate::common::run_python("schemathesis_api.py", &refs)
    })
    .await
    .unwrap();
    let took = t0.elapsed();
    let report = &v["report"];
    let summary = format!(
        "schemathesis {} in {took:.0?}: exit {}, operations {}, test cases {}, phases {}\n\
         stateful links covered: {}; responses: {}\n{}\n{}",
        report["schemathesis_version"],
        v["exit_code"],
        report["operations"],
        report["test_cases"],
        report["phases"],
        v["stateful_links_covered"],
        v["responses"],
        v["stdout_tail"].as_str().unwrap_or(""),
        v["stderr_tail"].as_str().unwrap_or(""),
    );
    eprintln!("{summary}");
    assert_eq!(v["exit_code"], 0, "schemathesis failed:\n{summary}");
    assert_eq!(report["complete"], true, "{summary}");
    assert_eq!(
        report["operations"]["errored"], 0,
        "an operation errored:\n{summary}"
    );
    for phase in ["examples", "coverage", "fuzzing", "stateful"] {
        assert_eq!(
            report["phases"][phase]["status"], "success",
            "phase {phase}:\n{summary}"
        );
    }
    // every operation of the document was tested
    assert_eq!(
        report["operations"]["tested"],
        lsfm::service::routes::ROUTES.len(),
        "{summary}"
    );
    // the stateful phase followed links from POST /v1/jobs, and the job routes answered
    // for a job the run had submitted
    assert!(
        v["stateful_links_covered"].as_u64().unwrap_or(0) > 0,
        "the stateful phase followed no link:\n{summary}"
    );
    let ok = |route: &str, status: &str| v["responses"][route][status].as_u64().unwrap_or(0) > 0;
    assert!(ok("POST /v1/jobs", "202"), "no job accepted:\n{summary}");
    for route in [
        "GET /v1/jobs/{id}",
        "GET /v1/jobs/{id}/events",
        "GET /v1/jobs/{id}/stack",
        "DELETE /v1/jobs/{id}",
    ] {
        assert!(ok(route, "200"), "{route} never answered 200:\n{summary}");
    }
    assert!(
        took < Duration::from_secs(240),
        "the run took {took:?}: keep it short (MAX_EXAMPLES, the server's limits)"
    );
    srv.stop().await;
}
