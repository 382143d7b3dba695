#!/usr/bin/env python3
"""Compare the JSON of `overturn static` (and `--compliance`) between two builds.

    scripts/compare_static.py dump OVERTURN_BINARY DIR   # write DIR/<example>.{static,comp}.json
    scripts/compare_static.py diff DIR_BEFORE DIR_AFTER  # largest differences

`dump` runs every example tractor and configuration (examples/*.toml with a
tractor or configuration schema), with and without `--compliance` (a file
without stiffness keys is skipped there), the document and the curves
(`--out`: the contact forces against slope, the critical slope by heading).
`diff` walks both documents side by side: the structure, every string and
every null must be the same; a number whose key ends in `_deg` is compared in
degrees (absolute), any other number relative to its size. In the curves'
CSV files a `_deg` column is compared in degrees, any other column relative to
its largest value (a force passing through zero is compared to the forces of
its curve). It prints the largest of each and fails when an angle differs by
more than 1e-9° or another number by more than 1e-9 relative
(docs/validation.md §7).
"""

import csv
import json
import pathlib
import subprocess
import sys

from compare_common import example_files, main

ANGLE_TOL = 1e-9
REL_TOL = 1e-9


def dump(binary, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for p in example_files():
        for tag, extra in (("static", []), ("comp", ["--compliance"])):
            curves = out / f"{p.stem}.{tag}"
            r = subprocess.run(
                [binary, "static", str(p), "--format", "json", "--out", str(curves), *extra],
                capture_output=True,
                text=True,
            )
            if r.returncode == 0:
                (out / f"{p.stem}.{tag}.json").write_text(r.stdout)
            elif tag == "static":
                sys.exit(f"{p.name}: {r.stderr}")


def walk(a, b, key, where, worst):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            worst["structure"].append(f"{where}: keys {sorted(a)} vs {sorted(b)}")
            return
        for k in a:
            walk(a[k], b[k], k, f"{where}.{k}", worst)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            worst["structure"].append(f"{where}: {len(a)} vs {len(b)} entries")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, key, f"{where}[{i}]", worst)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if key.endswith("_deg"):
            d, which = abs(a - b), "angle"
        else:
            d, which = abs(a - b) / max(abs(a), abs(b), 1e-300), "relative"
        if d > worst[which][0]:
            worst[which] = (d, where, a, b)
    elif a != b:
        worst["structure"].append(f"{where}: {a!r} vs {b!r}")


def walk_csv(p, q, where, worst):
    a, b = list(csv.reader(p.open())), list(csv.reader(q.open()))
    if len(a) != len(b) or a[0] != b[0]:
        worst["structure"].append(f"{where}: header or length differs")
        return
    for j, name in enumerate(a[0]):
        xs = [float(r[j]) for r in a[1:] if r[j] != ""]
        ys = [float(r[j]) for r in b[1:] if r[j] != ""]
        if len(xs) != len(ys):
            worst["structure"].append(f"{where}.{name}: empty cells differ")
            continue
        scale = max([abs(v) for v in xs + ys] + [1e-300])
        for k, (x, y) in enumerate(zip(xs, ys)):
            if name.endswith("_deg"):
                d, which = abs(x - y), "angle"
            else:
                d, which = abs(x - y) / scale, "relative"
            if d > worst[which][0]:
                worst[which] = (d, f"{where}.{name}[{k}]", x, y)


def diff(before, after):
    before, after = pathlib.Path(before), pathlib.Path(after)
    failed = False
    total = {"angle": (0.0, None, None, None), "relative": (0.0, None, None, None)}
    for p in sorted(before.glob("*.json")):
        q = after / p.name
        if not q.exists():
            print(f"{p.name}: missing after")
            failed = True
            continue
        worst = {"angle": (0.0, None, None, None), "relative": (0.0, None, None, None), "structure": []}
        walk(json.loads(p.read_text()), json.loads(q.read_text()), "", p.stem, worst)
        for c in sorted((before / p.stem).rglob("*.csv")):
            d = after / p.stem / c.relative_to(before / p.stem)
            if d.exists():
                walk_csv(c, d, f"{p.stem}/{c.name}", worst)
            else:
                worst["structure"].append(f"{d}: missing")
        for s in worst["structure"]:
            print(f"differs: {s}")
            failed = True
        print(f"{p.name:45} angle {worst['angle'][0]:.3e} deg  relative {worst['relative'][0]:.3e}")
        for k in ("angle", "relative"):
            if worst[k][0] > total[k][0]:
                total[k] = worst[k]
    for k, tol in (("angle", ANGLE_TOL), ("relative", REL_TOL)):
        d, where, a, b = total[k]
        print(f"largest {k} difference: {d:.3e} at {where} ({a!r} -> {b!r})")
        failed |= d > tol
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main(__doc__, dump, diff)
