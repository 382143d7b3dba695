"""Rear-wheel ballast of the reference 4WD, as a researcher would run it in a
notebook: a study from a dict, its cases as a pandas DataFrame, and a plot of
the static falling angle against the ballast mass.

    python python/examples/ballast_study.py [PLOT.png]

Writes the plot (with matplotlib, where it is installed) and prints the table.
"""

import sys
from pathlib import Path

import overturn

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def main(plot_path: str = "ballast_study.png") -> None:
    # The study file's keys as a dict (docs/studies.md); its files are found
    # relative to base_dir.
    study = {
        "schema": "overturn.study.v1",
        "name": "Rear-wheel ballast of the reference 4WD",
        "tractor": "reference_4wd.toml",
        "analysis": "static",
        "options": {"heading_step_deg": 10.0},
        "vary": [
            {
                "name": "ballast_kg",
                "add_mass": {"at_m": [0.0, 0.0, 0.82], "rear_wheels": True},
                "linspace": [0.0, 1200.0, 13],
            }
        ],
        "output": [
            {"name": "falling_right_deg", "path": "sides.right.general.overturn_deg"},
            {"name": "falling_left_deg", "path": "sides.left.general.overturn_deg"},
        ],
    }
    result = overturn.study(study, base_dir=EXAMPLES)
    cases = result.cases
    print(cases.to_string(index=False))
    out = result.summary["outputs"]["falling_right_deg"]
    print(f"falling angle to the right: {out['min']:.2f}° to {out['max']:.2f}°")

    # One tractor, as a dict: the ballast moves the CoG down and the falling angle up.
    t = overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml")
    print("bare tractor:", t.static(heading_step_deg=10.0)["sides"]["right"]["general"]["overturn_deg"], "deg")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    x = cases.columns[1]
    fig, ax = plt.subplots(figsize=(6, 4))
    for col in cases.columns:
        if col.startswith("falling_"):
            ax.plot(cases[x], cases[col], marker="o", label=col)
    ax.set_xlabel(x)
    ax.set_ylabel("static falling angle, deg")
    ax.set_title(result.name)
    ax.legend()
    fig.tight_layout()
    fig.savefig(plot_path, dpi=100)
    print(f"wrote {plot_path}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
