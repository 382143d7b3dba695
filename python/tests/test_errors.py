"""Errors carry the key, the value and the constraint; nothing panics across
the boundary."""

import pytest

import overturn
from conftest import EXAMPLES, run_cli


@pytest.fixture(scope="module")
def t():
    return overturn.Tractor.from_file(EXAMPLES / "reference_4wd.toml")


def test_input_error_is_a_value_error():
    assert issubclass(overturn.InputError, ValueError)
    assert issubclass(overturn.InternalError, overturn.OverturnError)


def test_an_option_out_of_range(t):
    with pytest.raises(overturn.InputError) as e:
        t.tilt(increment_deg=10.0)
    assert e.value.key == "increment_deg"
    assert e.value.value == "10"
    assert e.value.constraint
    assert str(e.value).startswith("`increment_deg` = 10: ")


def test_a_library_check_names_the_option_in_its_unit(t):
    with pytest.raises(overturn.InputError) as e:
        t.static(heading_step_deg=-1.0)
    assert e.value.key == "heading_step_deg"
    assert e.value.value == "-1"
    # The command line says the same of its flag.
    code, _, err = run_cli("static", EXAMPLES / "reference_4wd.toml", "--heading-step", "-1")
    assert code == 2 and "--heading-step" in err


def test_an_unknown_option(t):
    with pytest.raises(overturn.InputError) as e:
        t.static(heading_stp_deg=5.0)
    assert e.value.key == "heading_stp_deg"
    assert e.value.value == "5.0"
    assert "heading_step_deg" in e.value.constraint


def test_a_wrong_type(t):
    with pytest.raises(overturn.InputError) as e:
        t.tilt(side="up")
    assert e.value.key == "side"
    assert e.value.value == '"up"'
    assert "both" in e.value.constraint


def test_an_invalid_tractor_file_names_its_key():
    text = (EXAMPLES / "reference_4wd.toml").read_text()
    d = overturn.Tractor.from_toml(text).to_dict()
    d["mass"]["total_kg"] = -5.0
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_dict(d)
    assert e.value.key == "mass.total_kg"
    assert e.value.value == "-5"
    assert e.value.constraint
    # A key the file format does not have: its name, the value as written.
    d["mass"]["total_kg"] = 4720.0
    d["mass"]["mass_kg"] = 5.0
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_dict(d)
    assert e.value.key == "mass.mass_kg"
    assert e.value.value == "5.0"
    assert "unknown key" in e.value.constraint


def test_the_message_of_an_invalid_file_is_the_command_lines(tmp_path):
    text = (EXAMPLES / "reference_4wd.toml").read_text().replace("total_kg = ", "total_kg = -", 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, _, err = run_cli("check", path)
    assert code == 2
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_file(path)
    assert str(e.value) == err.strip().removeprefix("error: ")


def test_a_missing_file():
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_file("no/such/tractor.toml")
    assert e.value.key == "path"
    assert "cannot read" in str(e.value)


def test_an_unknown_scenario(t):
    with pytest.raises(overturn.InputError) as e:
        t.handling("no-such-manoeuvre")
    assert e.value.key == "scenario"
    assert "preset" in e.value.constraint


def test_a_bad_study_names_its_key():
    study = {
        "schema": "overturn.study.v1",
        "name": "bad",
        "tractor": str(EXAMPLES / "reference_4wd.toml"),
        "analysis": "static",
        "vary": [{"key": "tractor:mass.cog_m[2]", "values": [0.9]}],
        "output": [{"name": "x", "path": "sides.right.general.overturn_deg"}],
        "samples": 0,
    }
    with pytest.raises(overturn.InputError) as e:
        overturn.study(study, progress=False)
    assert e.value.key is not None


def test_a_panic_is_an_internal_error():
    from overturn import _native

    with pytest.raises(overturn.InternalError) as e:
        _native._panic("a bug")
    assert "a bug" in str(e.value)
    # The interpreter goes on.
    assert overturn.Tractor.from_file(EXAMPLES / "rigid_box.toml").check()["schema"] == "overturn.check.v1"


def test_an_option_of_the_wrong_type_names_it(t):
    with pytest.raises(overturn.InputError) as e:
        t.static(heading_step_deg="5")
    assert e.value.key == "heading_step_deg"
    assert str(e.value).startswith('`heading_step_deg` = "5": ')
