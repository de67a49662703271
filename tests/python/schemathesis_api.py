"""schemathesis against a live `lsfm serve` (tests/service_schemathesis.rs starts it).

Usage: schemathesis_api.py BASE_URL OPENAPI_YAML CONFIG_TOML REPORT_DIR MAX_EXAMPLES

Runs `schemathesis run` with every check and every phase (examples, coverage, fuzzing,
stateful) and prints one JSON object: schemathesis's exit code, its JSON report (version,
operations, test cases, failures, phases) and, from the HAR of every request it made, the
responses per operation, so the Rust test can tell which job routes the run reached with
a real job.
"""

import json
import os
import re
import subprocess
import sys


def main() -> None:
    base, schema, config, report_dir, max_examples = sys.argv[1:6]
    schema, config, report_dir = (os.path.abspath(p) for p in (schema, config, report_dir))
    os.makedirs(report_dir, exist_ok=True)
    report = os.path.join(report_dir, "report.json")
    har = os.path.join(report_dir, "requests.har")
    cmd = [
        sys.executable, "-m", "schemathesis.cli",
        "--config-file", config,
        "run", schema,
        "--url", base,
        "--checks", "all",
        # --checks all would turn use_after_free back on: schemathesis.toml says why it is off
        "--exclude-checks", "use_after_free",
        "--phases", "examples,coverage,fuzzing,stateful",
        "--max-examples", max_examples,
        "--seed", "20261218",
        "--workers", "1",
        "--request-timeout", "30",
        "--report", "json,har",
        "--report-json-path", report,
        "--report-har-path", har,
        "--no-color",
    ]
    # in the report directory, where schemathesis keeps its cache (.schemathesis/)
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=report_dir)
    # the stateful phase's summary: "API Links:    16 covered / 71 selected / ..."
    links = re.search(r"API Links:\s+(\d+) covered", run.stdout)
    out = {"exit_code": run.returncode,
           "stateful_links_covered": int(links.group(1)) if links else None, "stdout_tail": run.stdout[-6000:], "stderr_tail": run.stderr[-3000:]}
    try:
        with open(report) as f:
            out["report"] = json.load(f)
    except (OSError, ValueError) as e:
        out["report_error"] = str(e)
    # responses per (method, path template) from the HAR: a job route answered 200 was
    # reached with a job the run had submitted
    seen = {}
    job = re.compile(r"^/v1/jobs/[0-9a-f]{16}(/.*)?$")
    try:
        with open(har) as f:
            entries = json.load(f)["log"]["entries"]
        for e in entries:
            url = e["request"]["url"]
            path = "/" + url.split("://", 1)[1].split("/", 1)[1].split("?", 1)[0] if "://" in url else url
            m = job.match(path)
            if m:
                rest = m.group(1) or ""
                rest = re.sub(r"^/sections/\d+", "/sections/{k}", rest)
                rest = re.sub(r"^/sections/\{k\}/pixels/[^/]+$", "/sections/{k}/pixels/{layer}", rest)
                rest = re.sub(r"^/zarr/.*$", "/zarr/{path}", rest)
                key = f'{e["request"]["method"]} /v1/jobs/{{id}}{rest}'
            else:
                key = f'{e["request"]["method"]} {path}'
            status = str(e["response"]["status"])
            seen.setdefault(key, {}).setdefault(status, 0)
            seen[key][status] += 1
    except (OSError, ValueError, KeyError) as e:
        out["har_error"] = str(e)
    out["responses"] = seen
    print(json.dumps(out))


if __name__ == "__main__":
    main()
