"""Shared fixtures: the repository's examples and the `overturn` command."""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"


def overturn_bin() -> str:
    """The command-line program: $OVERTURN_BIN, else the workspace's build."""
    if os.environ.get("OVERTURN_BIN"):
        return os.environ["OVERTURN_BIN"]
    builds = [REPO / "target" / p / "overturn" for p in ("debug", "release")]
    builds = [b for b in builds if b.exists()]
    if not builds:
        pytest.skip("no overturn binary: run `cargo build -p overturn-cli` or set OVERTURN_BIN")
    return str(max(builds, key=lambda b: b.stat().st_mtime))


def run_cli(*args, cwd=None):
    """(exit code, stdout, stderr) of `overturn ARGS`."""
    p = subprocess.run([overturn_bin(), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def cli_json(*args, cwd=None):
    code, out, err = run_cli(*args, "--format", "json", cwd=cwd)
    assert code == 0, err
    return json.loads(out)


def plain(v):
    """A document with numpy arrays as lists (what `json.loads` gives)."""
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v


def assert_same(a, b, path="$"):
    """Equal item by item and bit for bit (keys in the same order, floats
    equal including the sign of zero, ints as ints)."""
    assert type(a) is type(b), f"{path}: {type(a).__name__} != {type(b).__name__} ({a!r} vs {b!r})"
    if isinstance(a, dict):
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert a == b and math.copysign(1, a) == math.copysign(1, b), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def schema_of(path: Path) -> str:
    for line in path.read_text().splitlines():
        if line.startswith("schema"):
            return line.split("=", 1)[1].strip().strip('"')
    return ""


TRACTORS = sorted(p.name for p in EXAMPLES.glob("*.toml") if schema_of(p) == "overturn.tractor.v1")
CONFIGURATIONS = sorted(p.name for p in EXAMPLES.glob("*.toml") if schema_of(p) == "overturn.configuration.v1")
