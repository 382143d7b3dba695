"""What calling an analysis from Python costs over the same analysis in Rust.

The static analysis of the reference 4WD with the command's defaults, timed
n times from Python (`Tractor.static()`: keyword options to the options
table, the analysis without the GIL, the document to dicts and numpy arrays)
and n times in Rust alone in the same extension (`overturn_analysis::document`,
the document as a JSON value). Best of several rounds; prints the overhead.
Also the study throughput against `overturn study`.

    python python/bench/bench_static.py [--n N] [--rounds R]
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import overturn
from overturn import _native

REPO = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--bin", default=None, help="the overturn program, for the study throughput")
    a = ap.parse_args()
    t = overturn.Tractor.from_file(REPO / "examples" / "reference_4wd.toml")
    t.static()  # warm up
    py_times, rust_times = [], []
    for _ in range(a.rounds):
        start = time.perf_counter()
        for _ in range(a.n):
            t.static()
        py_times.append((time.perf_counter() - start) / a.n)
        rust_times.append(_native._time_rust(t, "static", a.n) / a.n)
    py, rust = min(py_times), min(rust_times)
    print(f"static, reference 4WD, defaults: Rust {rust * 1e3:.3f} ms, Python {py * 1e3:.3f} ms per call: "
          f"overhead {100 * (py / rust - 1):+.1f} % (best of {a.rounds} rounds of {a.n})")

    study = REPO / "examples" / "studies" / "cog_height_uncertainty.toml"
    start = time.perf_counter()
    r = overturn.study(study, progress=False)
    py_study = time.perf_counter() - start
    n = len(r.cases)
    line = f"study {study.name}: {n} cases, overturn.study {n / py_study:.0f} cases/s"
    if a.bin:
        with tempfile.TemporaryDirectory() as d:
            start = time.perf_counter()
            subprocess.run([a.bin, "study", str(study), "--out", d, "--quiet", "--format", "json"],
                           check=True, capture_output=True)
            cli = time.perf_counter() - start
        line += f", overturn study {n / cli:.0f} cases/s (whole command, files included)"
    print(line)


if __name__ == "__main__":
    main()
