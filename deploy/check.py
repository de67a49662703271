"""Checks deploy/: every Kubernetes manifest parses as YAML (PyYAML), has the kinds and
names the README's recipe applies, references only the Secrets, keys and claim defined
here, and gives `lsfm serve` / `lsfm worker` only flags the binary knows (from its
--help); the Slurm script passes `bash -n` and its flags too. Run by .ci/run:

    python deploy/check.py target/debug/lsfm

This checks the files, not a cluster: nothing here was applied to one by this check."""

import pathlib
import re
import subprocess
import sys

import yaml

HERE = pathlib.Path(__file__).resolve().parent


def flags_of(lsfm, command):
    out = subprocess.run([lsfm, command, "--help"], capture_output=True, text=True, check=True)
    return set(re.findall(r"(--[a-z][a-z0-9-]*)", out.stdout))


def main():
    lsfm = sys.argv[1]
    known = {c: flags_of(lsfm, c) for c in ("serve", "worker")}
    docs = []
    for path in sorted((HERE / "kubernetes").glob("*.yaml")):
        with open(path) as f:
            for d in yaml.safe_load_all(f):
                assert isinstance(d, dict), f"{path.name}: a document that is not a mapping"
                for key in ("apiVersion", "kind", "metadata"):
                    assert key in d, f"{path.name}: no {key}"
                docs.append((path.name, d))
    by_kind = {}
    for name, d in docs:
        by_kind.setdefault(d["kind"], {})[d["metadata"]["name"]] = (name, d)
    want = {
        "Secret": {"lsfm-queue", "lsfm-token"},
        "PersistentVolumeClaim": {"lsfm-store"},
        "Deployment": {"lsfm-api", "lsfm-worker"},
        "Service": {"lsfm-api"},
        "Job": {"lsfm-workers"},
    }
    for kind, names in want.items():
        got = set(by_kind.get(kind, {}))
        assert names <= got, f"{kind}: want {sorted(names)}, got {sorted(got)}"
    secrets = {
        n: set(d.get("stringData", {})) | set(d.get("data", {}))
        for n, (_, d) in by_kind["Secret"].items()
    }
    job = by_kind["Job"]["lsfm-workers"][1]
    assert job["spec"]["completionMode"] == "Indexed", "the worker Job is not Indexed"
    pods = [(f, d["spec"]["template"]) for f, d in (*by_kind["Deployment"].values(), *by_kind["Job"].values())]
    for fname, pod in pods:
        spec = pod["spec"]
        claims = {v["persistentVolumeClaim"]["claimName"] for v in spec.get("volumes", []) if "persistentVolumeClaim" in v}
        assert claims <= set(by_kind["PersistentVolumeClaim"]), f"{fname}: claims {claims}"
        for c in spec["containers"]:
            args = [str(a) for a in c["args"]]
            command = args[0]
            assert command in known, f"{fname}: {command} is not serve or worker"
            for a in args[1:]:
                if a.startswith("--"):
                    assert a in known[command], f"{fname}: lsfm {command} has no {a}"
            env = {e["name"]: e for e in c.get("env", [])}
            assert "LSFM_QUEUE" in env, f"{fname}: {c['name']} gets no LSFM_QUEUE"
            for e in env.values():
                ref = e.get("valueFrom", {}).get("secretKeyRef")
                if ref:
                    assert ref["key"] in secrets.get(ref["name"], set()), f"{fname}: {ref}"
            ports = {p["name"] for p in c.get("ports", [])}
            for probe in ("readinessProbe", "livenessProbe"):
                if probe in c:
                    assert c[probe]["httpGet"]["port"] in ports, f"{fname}: {probe} port"
    svc = by_kind["Service"]["lsfm-api"][1]
    api = by_kind["Deployment"]["lsfm-api"][1]
    assert svc["spec"]["selector"] == api["spec"]["template"]["metadata"]["labels"]
    sbatch = HERE / "slurm" / "lsfm-workers.sbatch"
    subprocess.run(["bash", "-n", str(sbatch)], check=True)
    text = sbatch.read_text()
    worker_line = text[text.index('"$lsfm" worker'):].split("\n")[0]
    for a in re.findall(r"(--[a-z][a-z0-9-]*)", worker_line):
        assert a in known["worker"], f"{sbatch.name}: lsfm worker has no {a}"
    for a in re.findall(r"add (--[a-z][a-z0-9-]*)", text, flags=re.I):
        assert a in known["worker"], f"{sbatch.name}: lsfm worker has no {a}"
    print(f"deploy/: {len(docs)} manifests and the Slurm script check out")


if __name__ == "__main__":
    main()
