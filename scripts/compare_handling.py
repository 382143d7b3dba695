#!/usr/bin/env python3
"""Compare the outputs of `overturn handling` between two builds.

    scripts/compare_handling.py dump OVERTURN_BINARY DIR   # write DIR/<tractor>.<scenario>.{json,csv}
    scripts/compare_handling.py diff DIR_BEFORE DIR_AFTER  # largest differences
    scripts/compare_handling.py reference OVERTURN_BINARY DIR      # the runs at fixed 0.25 ms steps
    scripts/compare_handling.py accuracy DIR_REF DIR_OLD DIR_NEW   # NEW at least as close to REF as OLD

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

`reference` dumps every run without a `--step-ms` of its own at
`--step-ms 0.25 --step-control fixed`; `accuracy` compares every number of the documents (the step
counts left out) and the time series of two dumps with such a reference, and
fails where the new one is further from it than the old by more than 1e-9 of
the number's size or unit (`distance`) and a millionth of the old's own
difference, or where the new one's events, ends or messages differ from the
reference's and the old one's do not (docs/validation.md §9, Step control).
"""

import csv
import json
import pathlib
import subprocess
import sys

from compare_common import ROOT, example_files, main

REL_TOL = 1e-9
# The fine fixed step of the accuracy comparison's reference, ms.
REFERENCE_STEP_MS = 0.25
# How much further from the reference than the old build the new one may be,
# as a fraction of the number's size or unit (`distance`: 1 nm, 1 nm/s, 1 ns,
# 1e-9 g, 1e-9 of a static load, a margin's 1e-9).
ACCURACY_SLACK = 1e-9
# ... and as a fraction of the old build's own difference (a number neither
# build converges, such as a wheel spinning at its grip: both 1e-3 away).
UNCONVERGED_SLACK = 1e-6
PRESETS = ["straight-acceleration", "braking", "step-steer", "j-turn", "steady-circle"]


def runs():
    scenarios = list(example_files(["overturn.handling-scenario.v1"]))
    for t in example_files():
        for p in PRESETS:
            yield f"{t.stem}.{p}", [str(t), "--scenario", p]
        for s in scenarios:
            yield f"{t.stem}.{s.stem}", [str(t), "--scenario", str(s)]
            yield f"{t.stem}.{s.stem}.5ms", [str(t), "--scenario", str(s), "--step-ms", "5"]


def dump(binary, out, step_ms=None):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for name, args in runs():
        if step_ms is not None:
            if "--step-ms" in args:
                continue
            # Fixed steps: the adaptive control on this grid would take up to
            # 5 ms where the run is smooth, a reference weaker than its name.
            args = [*args, "--step-ms", str(step_ms), "--step-control", "fixed"]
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


# Step diagnostics, not results: left out of the accuracy comparison.
DIAGNOSTICS = {
    "step_s",
    "steps",
    "rejected_steps",
    "shortened_steps",
    "approximate_load_evaluations",
    "max_load_residual_fraction",
    "step_control",
    "largest_step_s",
}


def leaves(doc, where=""):
    """Every leaf of a document by path, with the unit its differences are measured in:
    a margin absolutely, a wheel load against its static load, an acceleration against g,
    else against its own size or one unit (m, m/s, s, degree), whichever is larger."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k in DIAGNOSTICS:
                continue
            at = f"{where}.{k}"
            if isinstance(v, (dict, list)):
                yield from leaves(v, at)
            elif "margin" in k:
                yield at, v, 1.0
            elif k.endswith("_load_n") and "static_load_n" in doc:
                yield at, v, abs(doc["static_load_n"])
            elif k.endswith("_m_s2"):
                yield at, v, 9.80665
            else:
                yield at, v, None
    elif isinstance(doc, list):
        yield f"{where}.len", len(doc), "count"
        for i, v in enumerate(doc):
            yield from leaves(v, f"{where}[{i}]")
    else:
        yield where, doc, None


def distance(ref, x, unit):
    """The difference of a leaf from the reference's, as a fraction of the larger of the
    reference's size and the leaf's unit; 0 or inf for strings, counts and nulls."""
    if unit == "count" or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (ref, x)):
        return 0.0 if ref == x else float("inf")
    return abs(ref - x) / max(abs(ref), unit if unit is not None else 1.0)


def accuracy(ref_dir, old_dir, new_dir):
    """Every summary number of OLD and NEW against REF (finer steps): NEW must be at
    least as close as OLD, up to ACCURACY_SLACK of the number's size or unit (`distance`)."""
    ref_dir, old_dir, new_dir = map(pathlib.Path, (ref_dir, old_dir, new_dir))
    failed = False
    worst = {"old": (0.0, None), "new": (0.0, None)}
    worst_series = {"old": (0.0, None), "new": (0.0, None)}
    count = ties = 0
    for r in sorted(ref_dir.glob("*.json")):
        if r.name == "braking_fit.json":
            continue
        count += 1
        docs = [json.loads((d / r.name).read_text()) for d in (ref_dir, old_dir, new_dir)]
        flat = [dict((k, (v, sc)) for k, v, sc in leaves(d)) for d in docs]
        run_worst = {"old": 0.0, "new": 0.0}
        for key, (v_ref, sc) in flat[0].items():
            if key not in flat[1] or key not in flat[2]:
                print(f"{r.stem}: {key} missing in old or new")
                failed = True
                continue
            leaf = key.rsplit(".", 1)[-1]
            if leaf in EXTREMES:
                value_key = key[: -len(leaf)] + EXTREMES[leaf]
                v, w = flat[0][value_key][0], flat[2][value_key][0]
                if abs(v - w) <= REL_TOL * max(abs(v), abs(w), 1.0):
                    ties += flat[2][key][0] != v_ref
                    continue
            d_old = distance(v_ref, flat[1][key][0], sc)
            d_new = distance(v_ref, flat[2][key][0], sc)
            for name, d, x in (("old", d_old, flat[1][key][0]), ("new", d_new, flat[2][key][0])):
                run_worst[name] = max(run_worst[name], d)
                if d > worst[name][0]:
                    worst[name] = (d, f"{r.stem}{key} ({v_ref!r} -> {x!r})")
            if d_new > d_old * (1.0 + UNCONVERGED_SLACK) + ACCURACY_SLACK:
                print(f"further: {r.stem}{key}: reference {v_ref!r}, old {flat[1][key][0]!r} ({d_old:.2e}), new {flat[2][key][0]!r} ({d_new:.2e})")
                failed = True
        series = {}
        c = ref_dir / f"{r.stem}.csv"
        if c.exists():
            for name, d in (("old", old_dir), ("new", new_dir)):
                w = {"relative": (0.0, None, None, None), "series": (0.0, None, None, None), "structure": [], "ties": [], "lifting": 0}
                walk_csv(c, d / f"{r.stem}.csv", r.stem, w)
                # Rows differ where an event moves an output time across a grid point.
                series[name] = w["series"][0] if not w["structure"] else float("nan")
                if series[name] > worst_series[name][0]:
                    worst_series[name] = (series[name], w["series"][1])
            if series["new"] != series["new"] and series["old"] == series["old"]:
                print(f"further: {r.stem} time series: rows differ from the reference's (the old build's do not)")
                failed = True
            elif series["new"] > series["old"] * (1.0 + UNCONVERGED_SLACK) + ACCURACY_SLACK:
                print(f"further: {r.stem} time series: old {series['old']:.2e}, new {series['new']:.2e}")
                failed = True
        line = f"{r.stem:60} document old {run_worst['old']:.2e} new {run_worst['new']:.2e}"
        if series:
            line += f"  series old {series['old']:.2e} new {series['new']:.2e}"
        print(line)
    print(f"{count} runs; {ties} times of an extreme on a plateau not compared")
    for name in ("old", "new"):
        print(f"largest {name} difference from the reference: document {worst[name][0]:.3e} at {worst[name][1]}")
        print(f"largest {name} difference from the reference: series {worst_series[name][0]:.3e} at {worst_series[name][1]}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "reference":
        dump(sys.argv[2], sys.argv[3], REFERENCE_STEP_MS)
    elif len(sys.argv) == 5 and sys.argv[1] == "accuracy":
        accuracy(*sys.argv[2:])
    else:
        main(__doc__, dump, diff)
