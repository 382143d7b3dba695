"""Every example tractor through every analysis: the package's document is
the command's `--format json` document, bit for bit (docs/validation.md,
"Python package")."""

import json

import numpy as np
import pytest

import overturn
from conftest import CONFIGURATIONS, EXAMPLES, TRACTORS, assert_same, plain, run_cli

# (analysis, positional scenario or None, kwargs, the same as flags). Cheap
# settings where the defaults take long (a 0.01° tilt increment, a 20 s drive):
# the point is that both front ends give the same document for the same options.
CASES = [
    ("check", None, {}, []),
    ("static", None, {}, []),
    ("static", None, {"heading_step_deg": 5.0, "compliance": True}, ["--heading-step", "5", "--compliance"]),
    ("turn", None, {}, []),
    ("turn", None, {"radius_m": 8.0, "slope_deg": 5.0, "heading_deg": 30.0}, ["--radius", "8", "--slope", "5", "--heading", "30"]),
    ("backward", None, {}, []),
    ("scale", None, {"scale": 10.0, "material": "pla"}, ["--scale", "10", "--material", "pla"]),
    ("tilt", None, {"increment_deg": 0.5, "side": "right"}, ["--increment", "0.5", "--side", "right"]),
    ("drive", None, {"speed_kmh": 6.0, "steer_deg": 20.0, "duration_s": 3.0}, ["--speed", "6", "--steer", "20", "--duration", "3"]),
    ("handling", "braking", {}, []),
    ("handling", "step-steer", {"speed_m_s": 4.0}, ["--speed", "4"]),
    ("impact", None, {}, []),
    ("impact", "slope", {"slope_deg": 30.0}, ["--slope", "30"]),
]


def call(t, analysis, scenario, kwargs):
    method = getattr(t, analysis)
    if analysis == "handling":
        return method(scenario, **kwargs)
    if analysis == "impact":
        return method(scenario, **kwargs)
    return method(**kwargs)


def cli_args(analysis, scenario, flags):
    if analysis in ("handling", "impact") and scenario is not None:
        return ["--scenario", str(scenario), *flags]
    return flags


def compare(path, analysis, scenario, kwargs, flags, positions=()):
    pos = [a for p in positions for a in ("--position", p)]
    code, out, err = run_cli(analysis, path, *pos, *cli_args(analysis, scenario, flags), "--format", "json")
    t = overturn.Tractor.from_file(path, positions=list(positions))
    if code == 0:
        assert_same(plain(call(t, analysis, scenario, kwargs)), json.loads(out))
    else:
        # Where the command refuses, the package refuses with the same message
        # (the flags named as keyword options).
        assert code == 2, err
        with pytest.raises(overturn.OverturnError) as e:
            call(t, analysis, scenario, kwargs)
        if not flags:
            assert str(e.value) == err.strip().removeprefix("error: "), (str(e.value), err)


@pytest.mark.parametrize("tractor", TRACTORS)
@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1] or ''}-{len(c[2])}")
def test_every_example_through_every_analysis(tractor, case):
    compare(EXAMPLES / tractor, *case)


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
@pytest.mark.parametrize("analysis", ["check", "static", "turn", "backward"])
def test_configurations(configuration, analysis):
    compare(EXAMPLES / configuration, analysis, None, {}, [])


def test_configuration_positions():
    path = EXAMPLES / "reference_4wd_front_loader.toml"
    code, out, err = run_cli("check", path, "--format", "json")
    assert code == 0, err
    t = overturn.Tractor.from_file(path)
    assert_same(plain(t.check()), json.loads(out))


@pytest.mark.parametrize("scenario", sorted(p.name for p in EXAMPLES.glob("handling_*.toml")))
def test_handling_scenario_files(scenario):
    compare(EXAMPLES / "reference_4wd.toml", "handling", EXAMPLES / scenario, {}, [])


@pytest.mark.parametrize("scenario", sorted(p.name for p in EXAMPLES.glob("impact_*.toml")))
def test_impact_scenario_files(scenario):
    compare(EXAMPLES / "reference_4wd_rops.toml", "impact", EXAMPLES / scenario, {}, [])


def test_impact_compare_impulse():
    path = EXAMPLES / "reference_4wd_rops.toml"
    code, out, err = run_cli("impact", path, "--compare-impulse", "--format", "json")
    assert code == 0, err
    doc = overturn.Tractor.from_file(path).impact(compare_impulse=True)
    assert_same(plain(doc), json.loads(out))


@pytest.mark.parametrize("weighing", sorted(p.name for p in EXAMPLES.glob("weighing_*.toml")))
def test_cog(weighing):
    code, out, err = run_cli("cog", EXAMPLES / weighing, "--format", "json")
    assert code == 0, err
    assert_same(plain(overturn.cog(EXAMPLES / weighing)), json.loads(out))


def test_numeric_arrays_are_numpy():
    doc = overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml").check()
    polygon = doc["support_polygon_m"]
    assert isinstance(polygon, np.ndarray) and polygon.dtype == np.float64 and polygon.ndim == 2
    assert polygon.shape[1] == 2


def test_from_toml_from_dict_to_dict_and_pickle():
    import pickle

    path = EXAMPLES / "reference_4wd.toml"
    a = overturn.Tractor.from_file(path)
    b = overturn.Tractor.from_toml(path.read_text())
    c = overturn.Tractor.from_dict(a.to_dict())
    d = pickle.loads(pickle.dumps(a))
    want = plain(a.static(heading_step_deg=10.0))
    for t in (b, c, d):
        assert_same(plain(t.static(heading_step_deg=10.0)), want)
    assert a.to_dict()["schema"] == "overturn.tractor.v1"


def test_a_dict_edit_changes_the_result():
    t = overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml")
    d = t.to_dict()
    d["mass"]["cog_m"][2] += 0.2
    higher = overturn.Tractor.from_dict(d)
    assert higher.static()["sides"]["right"]["general"]["overturn_deg"] < t.static()["sides"]["right"]["general"]["overturn_deg"]


def test_option_names_match_the_stubs():
    """The stubs list every option of every analysis, and no other."""
    import ast
    from pathlib import Path

    tree = ast.parse((Path(overturn.__file__).parent / "_native.pyi").read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Tractor")
    stubbed = {
        f.name: {a.arg for a in f.args.kwonlyargs} | {a.arg for a in f.args.args[1:]}
        for f in cls.body
        if isinstance(f, ast.FunctionDef)
    }
    for analysis in ["static", "turn", "backward", "scale", "tilt", "drive", "handling", "impact"]:
        names = set(overturn.option_names(analysis))
        extra = {"scale": {"measured"}}.get(analysis, set())
        assert stubbed[analysis] == names | extra, analysis


def without_configuration(doc):
    """A document without what says that a configuration file built the tractor."""
    doc = dict(doc)
    doc.pop("configuration", None)
    doc["assumptions"] = [a for a in doc.get("assumptions", []) if not a.startswith("configuration ")]
    return doc


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_a_configurations_dict_keeps_its_loads(configuration):
    path = EXAMPLES / configuration
    positions = ["raised"] if configuration == "reference_4wd_front_loader.toml" else []
    t = overturn.Tractor.from_file(path, positions=positions)
    for u in (overturn.Tractor.from_dict(t.to_dict()), overturn.Tractor.from_toml(t.to_toml())):
        assert_same(without_configuration(plain(u.check())), without_configuration(plain(t.check())))
        assert_same(
            without_configuration(plain(u.static(heading_step_deg=30.0))),
            without_configuration(plain(t.static(heading_step_deg=30.0))),
        )
