#!/usr/bin/env python3
"""Regenerates lsfm_client/generated from the OpenAPI document api/openapi.yaml with the
pinned openapi-python-client (and the ruff it formats with), so the generated part of the
client is a function of the document alone.

    python clients/python/generate.py           # rewrite lsfm_client/generated
    python clients/python/generate.py --check   # exit 1, with a diff, when the committed
                                                # code is not what a fresh generation makes

Run it with the interpreter of a venv that has tests/python/requirements.txt (which pins
both tools). The generator's warnings stop it (`--fail-on-warning`): a part of the
document it cannot digest would otherwise be left out of the client silently. The
committed document is not edited. The generator reads a copy with one JSON Schema 2020-12
form it does not parse taken out: `items: false` after `prefixItems` (a fixed-length
tuple such as `[nm, value]`, whose `maxItems` stays); and its configuration
(openapi-python-client.yaml beside this file) maps the binary media types it does not know
to application/octet-stream.
"""

import argparse
import difflib
import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

# the output depends on both: the check compares bytes, so both are pinned exactly
GENERATOR_VERSION = "0.29.1"
RUFF_VERSION = "0.17.7"

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DOCUMENT = REPO / "api" / "openapi.yaml"
CONFIG = HERE / "openapi-python-client.yaml"
TARGET = HERE / "lsfm_client" / "generated"


def check_versions() -> Path:
    """The pinned tool versions are the installed ones; returns the folder ruff is in."""
    got = importlib.metadata.version("openapi-python-client")
    if got != GENERATOR_VERSION:
        sys.exit(f"openapi-python-client {got} is installed; this script pins {GENERATOR_VERSION}")
    from ruff.__main__ import find_ruff_bin

    ruff = Path(find_ruff_bin())
    out = subprocess.run([ruff, "--version"], capture_output=True, text=True, check=True)
    if out.stdout.split()[-1] != RUFF_VERSION:
        sys.exit(f"{out.stdout.strip()} is installed; this script pins ruff {RUFF_VERSION}")
    return ruff.parent


def without_closed_tuples(node):
    """The document with every `items: false` beside `prefixItems` removed."""
    if isinstance(node, dict):
        return {
            k: without_closed_tuples(v)
            for k, v in node.items()
            if not (k == "items" and v is False and "prefixItems" in node)
        }
    if isinstance(node, list):
        return [without_closed_tuples(v) for v in node]
    return node


def generate(into: Path) -> None:
    """Generates the client package into `into` (which must not exist)."""
    document = into.parent / "openapi.json"
    with open(DOCUMENT, encoding="utf-8") as f:
        doc = without_closed_tuples(yaml.safe_load(f))
    document.write_text(json.dumps(doc), encoding="utf-8")
    env = dict(os.environ)
    env["PATH"] = f"{check_versions()}{os.pathsep}{env.get('PATH', '')}"
    cmd = [
        sys.executable,
        "-m",
        "openapi_python_client",
        "generate",
        "--path",
        str(document),
        "--config",
        str(CONFIG),
        "--meta",
        "none",
        "--output-path",
        str(into),
        "--fail-on-warning",
    ]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0 or not (into / "client.py").is_file():
        sys.exit(f"openapi-python-client failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")


def files(root: Path) -> dict[str, bytes]:
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and "__pycache__" not in p.parts
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare instead of rewriting")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp) / "generated"
        generate(fresh)
        if not args.check:
            if TARGET.exists():
                shutil.rmtree(TARGET)
            shutil.copytree(fresh, TARGET)
            print(f"generated {TARGET.relative_to(REPO)} from {DOCUMENT.relative_to(REPO)}")
            return 0
        want, have = files(fresh), files(TARGET) if TARGET.is_dir() else {}
        if want == have:
            print(f"{TARGET.relative_to(REPO)} is what {DOCUMENT.relative_to(REPO)} generates")
            return 0
        for name in sorted(set(want) | set(have)):
            a, b = have.get(name), want.get(name)
            if a == b:
                continue
            if a is None or b is None:
                print(f"{'missing' if a is None else 'not generated any more'}: {name}")
                continue
            sys.stdout.writelines(
                difflib.unified_diff(
                    a.decode().splitlines(keepends=True),
                    b.decode().splitlines(keepends=True),
                    f"committed/{name}",
                    f"fresh/{name}",
                )
            )
        print(
            f"\n{TARGET.relative_to(REPO)} differs from a fresh generation: "
            "run python clients/python/generate.py and commit the result"
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
