"""The notebook-style example runs and writes its plot where matplotlib is installed."""

import importlib.util
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "ballast_study.py"


def test_ballast_study_example(tmp_path):
    plot = tmp_path / "ballast.png"
    p = subprocess.run([sys.executable, str(EXAMPLE), str(plot)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "ballast_kg" in p.stdout and "falling angle to the right" in p.stdout
    if importlib.util.find_spec("matplotlib"):
        assert plot.stat().st_size > 1000
    else:
        assert "no plot" in p.stdout
