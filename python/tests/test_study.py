"""`overturn.study` gives the rows and the summary of `overturn study`
(docs/validation.md, "Python package")."""

import json
import shutil

import pandas as pd
import pytest

import overturn
from conftest import EXAMPLES, REPO, run_cli

STUDIES = EXAMPLES / "studies"


def cli_study(study, out):
    code, _, err = run_cli("study", study, "--out", out, "--quiet", "--format", "json")
    assert code == 0, err
    return json.loads((out / "summary.json").read_text()), (out / "cases.parquet").read_bytes()


@pytest.mark.parametrize(
    "name", ["rear_ballast_sweep.toml", "cog_height_uncertainty.toml", "front_loader_payload.toml"]
)
def test_study_equals_the_command(name, tmp_path):
    summary, parquet = cli_study(STUDIES / name, tmp_path / "cli")
    r = overturn.study(STUDIES / name, progress=False)
    assert r.complete
    assert r.summary == summary
    assert r.to_parquet_bytes() == parquet
    pd.testing.assert_frame_equal(r.cases, pd.read_parquet(tmp_path / "cli" / "cases.parquet"))
    assert r.to_arrow().num_rows == len(r.cases)


def test_threads_do_not_change_the_result():
    path = STUDIES / "rear_ballast_sweep.toml"
    a = overturn.study(path, threads=1, progress=False)
    b = overturn.study(path, threads=2, progress=False)
    assert a.summary == b.summary and a.to_parquet_bytes() == b.to_parquet_bytes()


@pytest.mark.parametrize("threads", [0, 100_000])
def test_impossible_thread_counts_are_refused(threads):
    with pytest.raises(overturn.InputError) as e:
        overturn.study(STUDIES / "rear_ballast_sweep.toml", threads=threads, progress=False)
    assert e.value.key == "threads" and e.value.value == str(threads)


def test_a_study_as_a_dict(tmp_path):
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    path = STUDIES / "rear_ballast_sweep.toml"
    d = tomllib.loads(path.read_text())
    r = overturn.study(d, base_dir=STUDIES, progress=False)
    summary, _ = cli_study(path, tmp_path / "cli")
    # The study's outputs are the same; only the text of the study file differs.
    assert r.summary["outputs"] == summary["outputs"]


def test_progress_callback():
    seen = []
    overturn.study(STUDIES / "rear_ballast_sweep.toml", progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1][0] == seen[-1][1] == 13


def test_shards_merge_to_the_whole_study():
    from overturn import _native

    bundle = overturn.study_bundle(STUDIES / "cog_height_uncertainty.toml")
    whole = overturn.study(STUDIES / "cog_height_uncertainty.toml", progress=False)
    parts = [_native.run_shard(bundle, i, 3, 1) for i in range(3)]
    parquet, summary, missing = _native.merge_shards(bundle, parts)
    assert missing == [] and summary == whole.summary and parquet == whole.to_parquet_bytes()
    parquet, summary, missing = _native.merge_shards(bundle, parts[:2])
    assert summary is None and missing == _native.shard_cases(bundle, 2, 3)


def small_study(**changes):
    study = {
        "schema": "overturn.study.v1",
        "name": "small",
        "tractor": str(EXAMPLES / "reference_4wd.toml"),
        "analysis": "static",
        "vary": [{"name": "z", "key": "tractor:mass.cog_m[2]", "values": [0.9, 1.1]}],
        "output": [{"name": "a", "path": "sides.right.general.overturn_deg"}],
    }
    study.update(changes)
    return study


def test_a_misspelt_option_of_a_study_is_named_with_the_nearest():
    with pytest.raises(overturn.InputError) as e:
        overturn.study(small_study(options={"heading_step": 5.0}), progress=False)
    assert (e.value.key, e.value.value) == ("options.heading_step", "5.0")
    assert "did you mean `heading_step_deg`?" in e.value.constraint


@pytest.mark.parametrize("changes, key", [({"analysis": "statc"}, "analysis"), ({"samples": -1}, "samples")])
def test_a_study_file_that_does_not_parse_names_its_key(changes, key):
    with pytest.raises(overturn.InputError) as e:
        overturn.study(small_study(**changes), progress=False)
    assert e.value.key == key and e.value.constraint


def test_the_progress_bar_is_closed_when_the_run_fails(monkeypatch):
    tqdm = pytest.importorskip("tqdm.auto")
    closed = []

    class Bar(tqdm.tqdm):
        def close(self):
            closed.append(self.n)
            super().close()

    monkeypatch.setattr(overturn, "_interactive", lambda: True)
    monkeypatch.setattr(tqdm, "tqdm", Bar)
    # `e` keeps the failed run's frames, and so the bar, alive: only the run closes it.
    with pytest.raises(overturn.InputError) as e:
        overturn.study(small_study(options={"heading_step": 5.0}))
    assert closed == [0] and e.value.key == "options.heading_step"
