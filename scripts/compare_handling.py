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
every null must be the same; a number is compared relative to its size,
except an overturn margin (a fraction of the critical acceleration:
absolute), a wheel load (relative to that wheel's static load: a lifted
wheel's smallest load is zero to round-off) and the time of an extreme whose
value is the same in both within the tolerance (a plateau: the step where
the extreme is reached to the last digit may differ; counted as a tie). In
the time series a column is compared relative to its largest value (a force
passing through zero is compared with the forces of its column); a wheel's
slip and traction are skipped in a row where its load is within 1e-6 of its
column's largest of zero in either build (the instant of a lift or landing,
where the wheel's slip is undefined), and its slip where the traction is at
the Wismer–Luth limit 0.75 N to 1e-6 in either build (a wheel spinning at
its grip: the slip's rate with the traction grows as 1/(0.75 − T/N), so a
traction the same to 1e-12 leaves the slip free by up to its size); the
slips that differ there are counted. It prints the largest
difference of each run and fails above 1e-9 (docs/validation.md §9, Speed).
"""

import csv
import json
import pathlib
import subprocess
import sys

from compare_common import ROOT, example_files, main

REL_TOL = 1e-9
PRESETS = ["straight-acceleration", "braking", "step-steer", "j-turn", "steady-circle"]


def runs():
    scenarios = list(example_files(["overturn.handling-scenario.v1"]))
    for t in example_files():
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


# The time of an extreme and the extreme's key.
EXTREMES = {"max_lateral_accel_time_s": "max_lateral_accel_m_s2", "min_overturn_margin_time_s": "min_overturn_margin"}


def number(a, b, where, worst, scale=None):
    d = abs(a - b) / (scale if scale is not None else max(abs(a), abs(b), 1e-300))
    if d > worst["relative"][0]:
        worst["relative"] = (d, where, a, b)


def walk(a, b, where, worst):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            worst["structure"].append(f"{where}: keys {sorted(a)} vs {sorted(b)}")
            return
        for k in a:
            at = f"{where}.{k}"
            x, y = a[k], b[k]
            if not all(isinstance(v, float) for v in (x, y)):
                walk(x, y, at, worst)
            elif k in EXTREMES and x != y:
                v, w = a[EXTREMES[k]], b[EXTREMES[k]]
                if abs(v - w) <= REL_TOL * max(abs(v), abs(w), 1.0):
                    worst["ties"].append(f"{at}: {x!r} -> {y!r}")
                else:
                    number(x, y, at, worst)
            elif "margin" in k:
                number(x, y, at, worst, 1.0)
            elif k.endswith("_load_n") and "static_load_n" in a:
                number(x, y, at, worst, abs(a["static_load_n"]))
            else:
                number(x, y, at, worst)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            worst["structure"].append(f"{where}: {len(a)} vs {len(b)} entries")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{where}[{i}]", worst)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        number(a, b, where, worst)
    elif a != b:
        worst["structure"].append(f"{where}: {a!r} vs {b!r}")


def walk_csv(p, q, where, worst):
    a, b = list(csv.reader(p.open())), list(csv.reader(q.open()))
    if len(a) != len(b) or a[0] != b[0]:
        worst["structure"].append(f"{where}: header or length differs ({len(a)} vs {len(b)} rows)")
        return
    header = a[0]
    # Rows where a wheel's load is zero to round-off in either build (its slip
    # and traction skipped), and rows where its traction is at the limit in
    # either build (its slip skipped).
    lifting, at_limit = {}, {}
    for j, name in enumerate(header):
        if name.endswith("_normal_n"):
            wheel = name[: -len("_normal_n")]
            col = [abs(float(r[j])) for r in a[1:] + b[1:] if r[j] != ""]
            top = max(col + [1e-300])
            t = header.index(f"{wheel}_traction_n")
            pairs = list(enumerate(zip(a[1:], b[1:])))
            lifting[wheel] = {k for k, (r, s) in pairs if min(abs(float(r[j])), abs(float(s[j]))) <= 1e-6 * top}
            at_limit[wheel] = {
                k
                for k, (r, s) in pairs
                if any(abs(float(x[t])) >= 0.75 * (1.0 - 1e-6) * abs(float(x[j])) > 0.0 for x in (r, s))
            }
    for j, name in enumerate(header):
        if any(v == "" for v in (r[j] for r in a[1:] + b[1:])):
            if [r[j] == "" for r in a[1:]] != [r[j] == "" for r in b[1:]]:
                worst["structure"].append(f"{where}.{name}: empty cells differ")
                continue
        rows = [k for k, r in enumerate(a[1:]) if r[j] != ""]
        skip = set()
        for wheel, ks in lifting.items():
            if name == f"{wheel}_slip":
                skip = ks | at_limit[wheel]
            elif name == f"{wheel}_traction_n":
                skip = ks
        xs = [float(a[1 + k][j]) for k in rows]
        ys = [float(b[1 + k][j]) for k in rows]
        if name.endswith("_slip"):
            worst["lifting"] += sum(1 for k, (x, y) in zip(rows, zip(xs, ys)) if k in skip and x != y)
        scale = max([abs(v) for v in xs + ys] + [1e-300])
        for k, (x, y) in zip(rows, zip(xs, ys)):
            if k in skip:
                continue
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
    ties = 0
    lifting = 0
    for p in sorted(before.glob("*.json")):
        count += 1
        q = after / p.name
        if not q.exists():
            print(f"{p.name}: missing after")
            failed = True
            continue
        worst = {"relative": empty, "series": empty, "structure": [], "ties": [], "lifting": 0}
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
        for s in worst["ties"]:
            print(f"tie: {s}")
        ties += len(worst["ties"])
        lifting += worst["lifting"]
        print(
            f"{p.stem:60} document {worst['relative'][0]:.3e}  series {worst['series'][0]:.3e}"
            + ("  (same bytes)" if same else "")
        )
        for k in total:
            if worst[k][0] > total[k][0]:
                total[k] = worst[k]
    print(f"{identical} of {count} runs the same bytes; {ties} times of an extreme on a plateau; {lifting} slips that differ at a lift, a landing or the traction limit skipped")
    for k in total:
        d, where, a, b = total[k]
        print(f"largest {k} difference: {d:.3e} at {where} ({a!r} -> {b!r})")
        failed |= d > REL_TOL
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main(__doc__, dump, diff)
