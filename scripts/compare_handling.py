#!/usr/bin/env python3
"""Compare the outputs of `overturn handling` between two builds.

    scripts/compare_handling.py dump OVERTURN_BINARY DIR   # write DIR/<tractor>.<scenario>.{json,csv}
    scripts/compare_handling.py diff DIR_BEFORE DIR_AFTER  # largest differences

`dump` runs every example tractor and configuration (examples/*.toml with a
tractor or configuration schema) with every preset and every example
handling scenario (examples/*.toml with the handling-scenario schema), at the
default 1 ms step and, for the scenario files, at 5 ms too (`--step-ms 5`),
and keeps the document (`--format json`) and the time series (`--out`:
time_series.csv). A run that fails keeps its exit status and message (a
tracked tractor, a steering lock) so that the failures are compared too.
`braking_fit.json` is the `--fit-braking` document of the FIAT 666DT.

`diff` walks both documents side by side: the structure, every string and
every null must be the same; a number is compared relative to its size. In
the time series a column is compared relative to its largest value (a force
passing through zero is compared with the forces of its column). It prints
the largest difference of each run and fails above 1e-9 relative
(docs/validation.md §9, Speed).
"""

import csv
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
REL_TOL = 1e-9
PRESETS = ["straight-acceleration", "braking", "step-steer", "j-turn", "steady-circle"]


def files(schemas):
    for p in sorted((ROOT / "examples").glob("*.toml")):
        text = p.read_text()
        if any(f'schema = "{s}"' in text for s in schemas):
            yield p


def runs():
    scenarios = list(files(["overturn.handling-scenario.v1"]))
    for t in files(["overturn.tractor.v1", "overturn.configuration.v1"]):
        for p in PRESETS:
            yield f"{t.stem}.{p}", [str(t), "--scenario", p]
        for s in scenarios:
            yield f"{t.stem}.{s.stem}", [str(t), "--scenario", str(s)]
            yield f"{t.stem}.{s.stem}.5ms", [str(t), "--scenario", str(s), "--step-ms", "5"]


def dump(binary, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for name, args in runs():
        series = out / name
        r = subprocess.run(
            [binary, "handling", *args, "--format", "json", "--out", str(series)],
            capture_output=True,
            text=True,
        )
        if r.returncode == 0:
            (out / f"{name}.json").write_text(r.stdout)
            csv_file = series / "handling" / "time_series.csv"
            (out / f"{name}.csv").write_text(csv_file.read_text())
        else:
            doc = {"exit": r.returncode, "stderr": r.stderr}
            (out / f"{name}.json").write_text(json.dumps(doc))
        subprocess.run(["rm", "-rf", str(series)], check=True)
    fiat = ROOT / "examples" / "fiat_666dt.toml"
    tests = ROOT / "examples" / "seed002_braking_tests.toml"
    r = subprocess.run(
        [binary, "handling", str(fiat), "--fit-braking", str(tests), "--format", "json"],
        capture_output=True,
        text=True,
        check=True,
    )
    (out / "braking_fit.json").write_text(r.stdout)


def walk(a, b, where, worst):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            worst["structure"].append(f"{where}: keys {sorted(a)} vs {sorted(b)}")
            return
        for k in a:
            walk(a[k], b[k], f"{where}.{k}", worst)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            worst["structure"].append(f"{where}: {len(a)} vs {len(b)} entries")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{where}[{i}]", worst)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        d = abs(a - b) / max(abs(a), abs(b), 1e-300)
        if d > worst["relative"][0]:
            worst["relative"] = (d, where, a, b)
    elif a != b:
        worst["structure"].append(f"{where}: {a!r} vs {b!r}")


def walk_csv(p, q, where, worst):
    a, b = list(csv.reader(p.open())), list(csv.reader(q.open()))
    if len(a) != len(b) or a[0] != b[0]:
        worst["structure"].append(f"{where}: header or length differs ({len(a)} vs {len(b)} rows)")
        return
    for j, name in enumerate(a[0]):
        xs = [float(r[j]) for r in a[1:] if r[j] != ""]
        ys = [float(r[j]) for r in b[1:] if r[j] != ""]
        if len(xs) != len(ys):
            worst["structure"].append(f"{where}.{name}: empty cells differ")
            continue
        scale = max([abs(v) for v in xs + ys] + [1e-300])
        for k, (x, y) in enumerate(zip(xs, ys)):
            d = abs(x - y) / scale
            if d > worst["series"][0]:
                worst["series"] = (d, f"{where}.{name}[{k}]", x, y)


def diff(before, after):
    before, after = pathlib.Path(before), pathlib.Path(after)
    failed = False
    empty = (0.0, None, None, None)
    total = {"relative": empty, "series": empty}
    identical = 0
    count = 0
    for p in sorted(before.glob("*.json")):
        count += 1
        q = after / p.name
        if not q.exists():
            print(f"{p.name}: missing after")
            failed = True
            continue
        worst = {"relative": empty, "series": empty, "structure": []}
        walk(json.loads(p.read_text()), json.loads(q.read_text()), p.stem, worst)
        c, d = before / f"{p.stem}.csv", after / f"{p.stem}.csv"
        if c.exists() != d.exists():
            worst["structure"].append(f"{p.stem}.csv: present in one build only")
        elif c.exists():
            walk_csv(c, d, p.stem, worst)
        same = p.read_bytes() == q.read_bytes() and (not c.exists() or c.read_bytes() == d.read_bytes())
        identical += same
        for s in worst["structure"]:
            print(f"differs: {s}")
            failed = True
        print(
            f"{p.stem:60} document {worst['relative'][0]:.3e}  series {worst['series'][0]:.3e}"
            + ("  (same bytes)" if same else "")
        )
        for k in total:
            if worst[k][0] > total[k][0]:
                total[k] = worst[k]
    print(f"{identical} of {count} runs the same bytes")
    for k in total:
        d, where, a, b = total[k]
        print(f"largest {k} difference: {d:.3e} at {where} ({a!r} -> {b!r})")
        failed |= d > REL_TOL
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "dump":
        dump(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "diff":
        diff(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
