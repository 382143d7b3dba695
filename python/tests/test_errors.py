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


@pytest.mark.parametrize(
    "value, shown",
    [
        (object(), None),
        (1j, "1j"),
        (10**30, "1e30"),  # too large for TOML's 64-bit integers; written short
        ({1, 2}, "{1, 2}"),
    ],
)
def test_a_value_of_no_toml_type_names_its_key(t, value, shown):
    with pytest.raises(overturn.InputError) as e:
        t.static(heading_step_deg=value)
    assert e.value.key == "heading_step_deg"
    assert e.value.value == (shown or repr(value))
    assert e.value.constraint.startswith("must be")


def test_a_none_in_a_list_and_a_key_that_is_no_str_name_their_place(t):
    with pytest.raises(overturn.InputError) as e:
        t.turn(radii_m=[None, 10.0])
    assert (e.value.key, e.value.value) == ("radii_m[0]", "None")
    d = t.to_dict()
    d["mass"][1] = 2.0
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_dict(d)
    assert (e.value.key, e.value.value) == ("mass.(key)", "1")


@pytest.mark.parametrize(
    "call, key",
    [
        (lambda: overturn.Tractor.from_file(5), "path"),
        (lambda: overturn.cog(None), "weighings"),
        (lambda: overturn.study(5, progress=False), "study"),
    ],
)
def test_an_argument_that_is_no_path_names_itself(call, key):
    with pytest.raises(overturn.InputError) as e:
        call()
    assert e.value.key == key and e.value.constraint.startswith("must be")


def test_a_scenario_of_the_wrong_type_and_a_misspelt_preset(t):
    with pytest.raises(overturn.InputError) as e:
        t.handling(None)
    assert e.value.key == "scenario" and "preset" in e.value.constraint
    with pytest.raises(overturn.InputError) as e:
        t.handling("j-trun")
    assert e.value.key == "scenario" and 'did you mean "j-turn"' in e.value.constraint
    with pytest.raises(overturn.InputError) as e:
        t.impact("bnak")
    assert 'did you mean "bank"' in e.value.constraint


@pytest.mark.parametrize(
    "wrong, meant",
    [("heading_stpe_deg", "heading_step_deg"), ("heading_step", "heading_step_deg"), ("max_slope", "max_slope_deg")],
)
def test_a_misspelt_option_suggests_the_nearest(t, wrong, meant):
    with pytest.raises(overturn.InputError) as e:
        t.static(**{wrong: 5.0})
    assert e.value.key == wrong
    assert f"did you mean `{meant}`?" in e.value.constraint


def test_a_far_off_option_suggests_nothing(t):
    with pytest.raises(overturn.InputError) as e:
        t.static(colour=5.0)
    assert "did you mean" not in e.value.constraint


def test_positions_must_be_a_list():
    path = EXAMPLES / "reference_4wd_front_loader.toml"
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_file(path, positions="raised")
    assert e.value.key == "positions" and e.value.value == "'raised'"
    assert '["raised"]' in e.value.constraint
    assert overturn.Tractor.from_file(path, positions=("raised",)).positions == ["raised"]


def test_compare_impulse_takes_a_bool_as_the_options_do(t):
    with pytest.raises(overturn.InputError) as e:
        t.impact(compare_impulse=1)
    assert (e.value.key, e.value.value) == ("compare_impulse", "1")


@pytest.mark.parametrize("threads", [-1, 2.0, True, "2"])
def test_threads_of_the_wrong_kind_are_refused(threads):
    study = EXAMPLES / "studies" / "rear_ballast_sweep.toml"
    with pytest.raises(overturn.InputError) as e:
        overturn.study(study, threads=threads, progress=False)
    assert e.value.key == "threads" and e.value.value == repr(threads)


@pytest.mark.parametrize(
    "analysis, kwargs",
    [("tilt", {"increment_deg": 0.5, "track_points": 1}), ("drive", {"speed_kmh": 5.0, "steer_deg": 5.0, "track_points": 1})],
)
def test_track_points_is_named_as_the_option(t, analysis, kwargs):
    with pytest.raises(overturn.InputError) as e:
        getattr(t, analysis)(**kwargs)
    assert (e.value.key, e.value.value) == ("track_points", "1")


def test_a_wheel_speed_on_a_tracked_tractor_names_the_options():
    tracked = overturn.Tractor.from_file(EXAMPLES / "tracked_miniature_1to11.toml")
    with pytest.raises(overturn.InputError) as e:
        tracked.drive(speed_kmh=2.0, steer_deg=10.0, duration_s=2.0)
    assert e.value.key == "speed_kmh, steer_deg"


@pytest.mark.parametrize(
    "kwargs, key, value",
    [
        ({"speed_m_s": 1e6}, "speed_m_s", "1000000"),
        ({"step_ms": 1e6}, "step_ms", "1000000"),
        ({"friction": 100.0}, "friction", "100"),
    ],
)
def test_a_handling_option_the_scenario_refuses_is_named_as_given(t, kwargs, key, value):
    with pytest.raises(overturn.InputError) as e:
        t.handling("braking", **kwargs)
    assert (e.value.key, e.value.value) == (key, value)
    assert "command-line" not in str(e.value)
    if key == "step_ms":
        assert "5 ms" in e.value.constraint  # the bound in the option's unit


def test_a_missing_key_is_the_key_named(t):
    d = t.to_dict()
    del d["mass"]
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_dict(d)
    assert e.value.key == "mass" and e.value.constraint == "is required"
    with pytest.raises(overturn.InputError) as e:
        t.handling({})
    assert e.value.key == "schema"
    with pytest.raises(overturn.InputError) as e:
        overturn.cog({})
    assert e.value.key == "schema"


def test_a_huge_number_in_a_message_is_short(t):
    with pytest.raises(overturn.InputError) as e:
        t.tilt(ramp_deg_s=1e-300)
    assert len(str(e.value)) < 300


def test_a_tractor_the_handling_model_cannot_take_is_an_input_error():
    tracked = overturn.Tractor.from_file(EXAMPLES / "tracked_miniature_1to11.toml")
    with pytest.raises(overturn.InputError) as e:
        tracked.handling("braking")
    assert (e.value.key, e.value.value) == ("kind", '"tracked"') and "wheeled" in e.value.constraint


def test_a_dict_or_list_that_holds_itself_is_refused_not_a_crash(t):
    d = {"schema": "overturn.tractor.v1"}
    d["mass"] = d
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_dict(d)
    assert e.value.key.startswith("mass.mass") and "deeper than" in e.value.constraint
    loop = []
    loop.append(loop)
    with pytest.raises(overturn.InputError):
        t.turn(radii_m=loop)


def test_a_configuration_given_as_a_tractor_text_is_told_as_such():
    text = (EXAMPLES / "reference_4wd_front_loader.toml").read_text()
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_toml(text)
    assert (e.value.key, e.value.value) == ("schema", '"overturn.configuration.v1"')
    assert "configuration file" in e.value.constraint
    with pytest.raises(overturn.InputError) as e:
        overturn.Tractor.from_file(EXAMPLES / "studies" / "rear_ballast_sweep.toml")
    assert e.value.key == "schema" and "overturn.tractor.v1" in e.value.constraint


@pytest.mark.parametrize("progress", ["yes", 1, None])
def test_progress_of_the_wrong_kind_is_refused(progress):
    study = EXAMPLES / "studies" / "rear_ballast_sweep.toml"
    with pytest.raises(overturn.InputError) as e:
        overturn.study(study, progress=progress)
    assert e.value.key == "progress" and e.value.value == repr(progress)
