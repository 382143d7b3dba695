#!/usr/bin/env python3
"""Compare the JSON of `overturn impact` between two builds.

    scripts/compare_impact.py dump OVERTURN_BINARY DIR   # write DIR/<example>.<scenario>[.imp].json
    scripts/compare_impact.py diff DIR_BEFORE DIR_AFTER  # the differences that matter

`dump` runs every example tractor and configuration (examples/*.toml with a
tractor or configuration schema) on the `bank` and `slope` presets and on
every example scenario file (examples/impact_*.toml), with and without
`--compare-impulse`.

`diff` reads both sets side by side and fails when
- a ROPS energy (the force–deflection model's `rops_energy_j`, and the
  impulse model's) differs by more than 0.5 % relative (the speed targets'
  tolerance, docs/validation.md §7);
- an energy balance error fraction is above 0.1 % after and above what it
  was before (a run already above 0.1 % may not get worse);
- an outcome differs: the half-rolls, whether the roll stops after the first
  ROPS impact, how the run ends, the points and events listed, their names
  and kinds, the strings of the document (except the step-control line of
  the defaults).
It prints, for information, the largest relative difference of every other
number by key (times of events, peaks, energies, end times, steps).
"""

import json
import pathlib
import subprocess
import sys

from compare_common import ROOT, example_files, main

ROPS_TOL = 5e-3
BALANCE_TOL = 1e-3


def scenarios():
    yield "bank", "bank"
    yield "slope", "slope"
    for p in sorted((ROOT / "examples").glob("impact_*.toml")):
        yield p.stem, str(p)


def dump(binary, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for p in example_files():
        for tag, sc in scenarios():
            for imp, extra in (("", []), (".imp", ["--compare-impulse"])):
                r = subprocess.run(
                    [binary, "impact", str(p), "--scenario", sc, "--format", "json", *extra],
                    capture_output=True,
                    text=True,
                )
                name = f"{p.stem}.{tag}{imp}.json"
                if r.returncode == 0:
                    (out / name).write_text(r.stdout)
                else:
                    (out / (name + ".err")).write_text(r.stderr)


# Keys whose values are expected to change with the step control (not outcomes).
NUMERIC_INFO = True
IGNORED_STRINGS = ("step",)


def walk(a, b, key, where, res):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            res["structure"].append(f"{where}: keys {sorted(set(a) ^ set(b))}")
        for k in a.keys() & b.keys():
            walk(a[k], b[k], k, f"{where}.{k}", res)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            if key == "defaults":
                sa = [x for x in a if not any(s in str(x) for s in IGNORED_STRINGS)]
                sb = [x for x in b if not any(s in str(x) for s in IGNORED_STRINGS)]
                if sa != sb:
                    res["structure"].append(f"{where}: {sa} vs {sb}")
                return
            res["structure"].append(f"{where}: lengths {len(a)} vs {len(b)}")
            if key in ("events",):
                return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, key, f"{where}[{i}]", res)
    elif isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or a is None or b is None:
        if a != b and not (isinstance(a, str) and any(s in a for s in IGNORED_STRINGS) and key == "defaults"):
            res["outcome"].append(f"{where}: {a!r} vs {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if key in ("half_rolls", "impacts") and isinstance(a, int) and a != b and key == "half_rolls":
            res["outcome"].append(f"{where}: {a} vs {b}")
        scale = max(abs(a), abs(b))
        d = abs(a - b) / scale if scale > 0 else 0.0
        cur = res["numbers"].get(key)
        if cur is None or d > cur[0]:
            res["numbers"][key] = (d, where, a, b)
    elif a != b:
        res["structure"].append(f"{where}: {a!r} vs {b!r}")


def diff(before, after):
    before, after = pathlib.Path(before), pathlib.Path(after)
    failures = []
    worst_rops = (0.0, "")
    worst_imp_rops = (0.0, "")
    balance = []
    numbers = {}
    names = sorted(p.name for p in before.glob("*.json"))
    for name in names:
        pa, pb = before / name, after / name
        if not pb.exists():
            failures.append(f"{name}: missing after")
            continue
        a, b = json.loads(pa.read_text()), json.loads(pb.read_text())
        res = {"structure": [], "outcome": [], "numbers": {}}
        walk(a, b, "", name, res)
        for s in res["structure"] + res["outcome"]:
            failures.append(s)
        for k, v in res["numbers"].items():
            if k not in numbers or v[0] > numbers[k][0]:
                numbers[k] = v
        ra, rb = a["rops_energy_j"], b["rops_energy_j"]
        d = abs(rb - ra) / max(abs(ra), 1e-300) if ra else abs(rb)
        if d > worst_rops[0]:
            worst_rops = (d, f"{name}: {ra:.6g} → {rb:.6g} J")
        if d > ROPS_TOL and max(ra, rb) > 1.0:
            failures.append(f"{name}: ROPS energy {ra} → {rb} ({100 * d:.3f} %)")
        ea, eb = a["energy_balance_error_fraction"], b["energy_balance_error_fraction"]
        balance.append((eb if eb is not None else 0.0, ea, name))
        if eb is not None and eb > BALANCE_TOL and (ea is None or eb > ea):
            failures.append(f"{name}: energy balance {ea} → {eb}")
        if a.get("impulse_model") and b.get("impulse_model"):
            ia, ib = a["impulse_model"]["rops_energy_j"], b["impulse_model"]["rops_energy_j"]
            d = abs(ib - ia) / max(abs(ia), 1e-300) if ia else abs(ib)
            if d > worst_imp_rops[0]:
                worst_imp_rops = (d, f"{name}: {ia:.6g} → {ib:.6g} J")
            if d > ROPS_TOL and max(ia, ib) > 1.0:
                failures.append(f"{name}: impulse ROPS energy {ia} → {ib} ({100 * d:.3f} %)")
            ea = a["impulse_model"]["energy_balance_error_fraction"]
            eb = b["impulse_model"]["energy_balance_error_fraction"]
            if eb is not None and eb > BALANCE_TOL and (ea is None or eb > ea):
                failures.append(f"{name}: impulse energy balance {ea} → {eb}")
    print(f"{len(names)} runs compared")
    print(f"largest ROPS energy change (force–deflection): {100 * worst_rops[0]:.4f} % ({worst_rops[1]})")
    print(f"largest ROPS energy change (impulse model): {100 * worst_imp_rops[0]:.4f} % ({worst_imp_rops[1]})")
    balance.sort(reverse=True)
    print("largest energy balance error fractions after (before):")
    for eb, ea, name in balance[:5]:
        print(f"  {eb:.3e} ({ea:.3e}) {name}")
    print("largest relative change by key (information):")
    for k, (d, where, x, y) in sorted(numbers.items(), key=lambda kv: -kv[1][0])[:25]:
        print(f"  {k}: {d:.3e} at {where} ({x} → {y})")
    if failures:
        print(f"{len(failures)} failures:")
        for f in failures[:60]:
            print("  " + f)
        sys.exit(1)


if __name__ == "__main__":
    main(__doc__, dump, diff)
