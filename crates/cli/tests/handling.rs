//! The real binary: `overturn handling` on the example tractors, presets,
//! scenario files and braking tests, and on broken input.

mod common;
use common::*;

/// Fails with exit code 2 and a message containing every `needle`.
fn fails(args: &[&str], needles: &[&str]) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in {err}");
    }
}

fn wheeled_tractors() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(examples())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            let t = std::fs::read_to_string(p).unwrap();
            t.contains("overturn.tractor.v1") && t.contains("kind = \"wheeled\"")
        })
        .map(|p| p.to_str().unwrap().to_string())
        .collect();
    v.sort();
    assert!(v.len() >= 4, "expected the wheeled example tractors, found {v:?}");
    v
}

#[test]
fn every_preset_runs_on_every_wheeled_example() {
    for t in wheeled_tractors() {
        for preset in [
            "straight-acceleration",
            "braking",
            "step-steer",
            "j-turn",
            "steady-circle",
        ] {
            let d = json(&["handling", &t, "--scenario", preset, "--step-ms", "2"]);
            assert_eq!(d["schema"], "overturn.handling.v1");
            for key in ["max_lateral_accel_m_s2", "min_overturn_margin"] {
                assert!(d[key].is_number(), "{t} {preset}: {key} = {}", d[key]);
            }
            // Not every run lifts an inner wheel: the key is there, null
            // exactly when no wheel is named.
            let lift = d.get("inner_wheel_lift_time_s").expect("inner_wheel_lift_time_s");
            let wheel = d.get("inner_wheel_lift_wheel").expect("inner_wheel_lift_wheel");
            assert!(
                lift.is_number() && wheel.is_string() || lift.is_null() && wheel.is_null(),
                "{t} {preset}: inner wheel lift {lift} of {wheel}"
            );
            assert!(d["critical_lateral_accel_left_turn_m_s2"].as_f64().unwrap() > 0.0);
            if preset == "braking" {
                assert!(d["braking_distance_m"].as_f64().unwrap() > 0.0, "{t}");
                assert!(d["braking_time_s"].as_f64().unwrap() > 0.0, "{t}");
                assert_eq!(d["end"], "stopped");
            } else {
                assert!(d["braking_distance_m"].is_null(), "{t} {preset}");
                assert!(d["braking_time_s"].is_null(), "{t} {preset}");
            }
        }
    }
}

#[test]
fn j_turn_example_lifts_the_inner_wheel_past_the_critical_value_of_turn() {
    let tractor = example("reference_4wd.toml");
    let turn = json(&["turn", &tractor]);
    let crit = turn["directions"]["left"]["critical_lateral_accel_m_s2"]
        .as_f64()
        .unwrap();
    let d = json(&["handling", &tractor, "--scenario", &example("handling_j_turn.toml")]);
    assert!((d["critical_lateral_accel_left_turn_m_s2"].as_f64().unwrap() - crit).abs() < 1e-12);
    assert!(d["max_lateral_accel_m_s2"].as_f64().unwrap() > crit);
    assert!(d["min_overturn_margin"].as_f64().unwrap() < 0.0);
    assert!(d["inner_wheel_lift_time_s"].as_f64().unwrap() > 1.0);
    assert_eq!(d["inner_wheel_lift_wheel"], "rear-left");
    // The same manoeuvre on soil (friction 0.8): the tyres slide before the tractor tips.
    let d = json(&[
        "handling",
        &tractor,
        "--scenario",
        &example("handling_j_turn.toml"),
        "--soil",
        "firm_soil",
    ]);
    assert!(d["inner_wheel_lift_time_s"].is_null());
    assert!(d["max_lateral_accel_m_s2"].as_f64().unwrap() < crit);
}

#[test]
fn every_handling_example_runs() {
    for (tractor, scenario) in [
        ("reference_4wd.toml", "handling_braking_in_turn.toml"),
        ("reference_4wd.toml", "handling_lane_change.toml"),
        ("fiat_666dt.toml", "handling_seed002_steering.toml"),
        ("narrow_track_4wd.toml", "handling_lane_change.toml"),
    ] {
        let d = json(&["handling", &example(tractor), "--scenario", &example(scenario)]);
        assert_eq!(d["schema"], "overturn.handling.v1", "{scenario}");
        if scenario == "handling_braking_in_turn.toml" {
            assert!((d["braking_start_s"].as_f64().unwrap() - 4.0).abs() < 1e-12);
            assert!(d["braking_distance_m"].as_f64().unwrap() > 0.0);
        }
    }
}

#[test]
fn options_override_the_preset() {
    let tractor = example("reference_4wd.toml");
    let d = json(&[
        "handling",
        &tractor,
        "--scenario",
        "braking",
        "--speed",
        "4",
        "--brake-force",
        "10000",
        "--soil",
        "tarmac",
    ]);
    // 4 m/s less 0.5 s of coasting against the rolling resistance alone:
    // v = 4 − 0.5·g·ρ with the Wismer–Luth ratio ρ = 0.04 + 1.2/Cn. On tarmac
    // (cone index 50 MPa) Cn = CI·b·d/N ≥ 50e6·0.42·1.2/25e3 ≈ 1000 for any
    // wheel load below 25 kN on these tyres, so 0.04 ≤ ρ ≤ 0.041.
    let v = d["braking_speed_m_s"].as_f64().unwrap();
    let g = 9.80665;
    assert!(v >= 4.0 - 0.5 * g * 0.041 && v <= 4.0 - 0.5 * g * 0.04, "{v}");
    assert_eq!(d["soil"]["name"], "tarmac");
    let d = json(&[
        "handling",
        &tractor,
        "--scenario",
        "steady-circle",
        "--steer",
        "-15",
        "--duration",
        "4",
    ]);
    assert!((d["end_time_s"].as_f64().unwrap() - 4.0).abs() < 1e-12);
    assert!(d["kinematic_radius_m"].as_f64().unwrap() > 8.0);
}

/// `--step-control` overrides the scenario's: fixed takes every grid step
/// and rejects none; the two agree on the J-turn example's events (its
/// accuracy is validation §9's).
#[test]
fn step_control_flag() {
    let tractor = example("reference_4wd.toml");
    let scenario = example("handling_j_turn.toml");
    let run_with = |control: &str| json(&["handling", &tractor, "--scenario", &scenario, "--step-control", control]);
    let (fixed, adaptive) = (run_with("fixed"), run_with("adaptive"));
    assert_eq!(fixed["step_control"], "fixed");
    assert_eq!(adaptive["step_control"], "adaptive");
    assert_eq!(fixed["rejected_steps"], 0);
    assert!(adaptive["steps"].as_u64() < fixed["steps"].as_u64());
    let events = |d: &serde_json::Value| {
        d["events"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["event"].clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(events(&fixed), events(&adaptive));
    fails(
        &["handling", &tractor, "--scenario", "j-turn", "--step-control", "rk45"],
        &["--step-control", "rk45"],
    );
}

#[test]
fn text_and_out_directory() {
    let tractor = example("reference_4wd.toml");
    let dir = temp_dir("handling");
    let out = run(&[
        "handling",
        &tractor,
        "--scenario",
        &example("handling_j_turn.toml"),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("inner wheel lifts      rear-left"), "{text}");
    for f in [
        "time_series.csv",
        "path.svg",
        "velocity.svg",
        "lateral_acceleration.svg",
        "overturn_margin.svg",
        "wheel_loads.svg",
        "lateral_forces.svg",
    ] {
        let p = dir.join("handling").join(f);
        let s = std::fs::read_to_string(&p).unwrap_or_else(|_| panic!("{} missing", p.display()));
        assert!(s.len() > 100);
    }
    let csv = std::fs::read_to_string(dir.join("handling/time_series.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t_s,x_m,y_m,yaw_deg,u_m_s,v_m_s"));
    assert!(header.contains("rear_left_normal_n") && header.contains("front_right_lateral_n"));
    // This J-turn tips over (the statics' criterion, after the inner rear
    // wheel lifts): the series runs at the 10 ms output interval from 0 to
    // the tip-over, plus the event samples, and ends there.
    assert!(text.contains("ended: tip-over begins"), "{text}");
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let end = *times.last().unwrap();
    assert!(end > 1.0 && end < 6.0, "{end}");
    assert!(times.len() as f64 >= end / 0.01, "{} rows to {end} s", times.len());
    assert!(times.windows(2).all(|w| w[1] >= w[0]));
}

#[test]
fn braking_tests_fit() {
    let d = json(&[
        "handling",
        &example("fiat_666dt.toml"),
        "--fit-braking",
        &example("seed002_braking_tests.toml"),
    ]);
    assert_eq!(d["schema"], "overturn.braking-fit.v1");
    let s = d["surfaces"].as_array().unwrap();
    assert_eq!(s.len(), 2);
    // The closed-form least squares of the thesis's tables (see docs/validation.md §9).
    assert!((s[0]["deceleration_m_s2"].as_f64().unwrap() - 1.97006).abs() < 1e-4);
    assert!((s[1]["deceleration_m_s2"].as_f64().unwrap() - 3.09836).abs() < 1e-4);
    assert_eq!(s[0]["runs"].as_array().unwrap().len(), 8);
    assert_eq!(s[1]["runs"].as_array().unwrap().len(), 7);
}

#[test]
fn bad_input_is_named() {
    let tractor = example("reference_4wd.toml");
    fails(&["handling", &tractor, "--scenario", "u-turn"], &["u-turn", "j-turn"]);
    fails(
        &["handling", &tractor, "--scenario", "j-turn", "--steer", "80"],
        &["steering.angle_deg", "steering lock"],
    );
    fails(
        &["handling", &tractor, "--scenario", "j-turn", "--speed", "-1"],
        &["--speed"],
    );
    fails(
        &["handling", &tractor, "--scenario", "braking", "--steer", "5"],
        &["--steer"],
    );
    fails(
        &["handling", &tractor, "--scenario", "j-turn", "--soil", "mud"],
        &["--soil", "firm_soil"],
    );
    fails(
        &["handling", &tractor, "--scenario", "j-turn", "--step-ms", "20"],
        &["`--step-ms` = 20", "5 ms"],
    );
    // Fixed steps whose count is beyond the bound are refused before the
    // run, naming the step, the duration and the bound, not the tractor.
    fails(
        &[
            "handling",
            &tractor,
            "--scenario",
            "steady-circle",
            "--duration",
            "600",
            "--step-ms",
            "0.01",
            "--step-control",
            "fixed",
        ],
        &["`--step-ms` = 0.01", "--duration = 600", "60000000 steps", "10000000"],
    );
    fails(
        &[
            "handling",
            &tractor,
            "--scenario",
            &example("handling_j_turn.toml"),
            "--steer",
            "5",
        ],
        &["--steer", "[steering]"],
    );
    fails(
        &[
            "handling",
            &example("tracked_miniature_1to11.toml"),
            "--scenario",
            "j-turn",
        ],
        &["wheeled"],
    );
    // A scenario file with an unknown key and one with a bad value.
    let dir = temp_dir("handling-bad");
    let good = std::fs::read_to_string(examples().join("handling_j_turn.toml")).unwrap();
    let unknown = dir.join("unknown.toml");
    std::fs::write(&unknown, good.replace("initial_speed_m_s", "start_speed_m_s")).unwrap();
    fails(
        &["handling", &tractor, "--scenario", unknown.to_str().unwrap()],
        &["start_speed_m_s", "unknown key"],
    );
    let negative = dir.join("negative.toml");
    std::fs::write(&negative, good.replace("duration_s = 6.0", "duration_s = -6.0")).unwrap();
    fails(
        &["handling", &tractor, "--scenario", negative.to_str().unwrap()],
        &["duration_s", "-6", "greater than zero"],
    );
    // The scenario's validation names the flag that set a value, in the
    // flag's unit, and a file's own value by its key.
    fails(
        &["handling", &tractor, "--scenario", "braking", "--speed", "1000000"],
        &["`--speed` = 1000000"],
    );
    fails(
        &["handling", &tractor, "--scenario", "braking", "--friction", "100"],
        &["`--friction` = 100"],
    );
    let step = dir.join("step.toml");
    std::fs::write(&step, good.replace("[soil]", "step_s = 0.5\n\n[soil]")).unwrap();
    let out = run(&["handling", &tractor, "--scenario", step.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("`step_s` = 0.5") && !err.contains("--step-ms"), "{err}");
    // Neither or both of --scenario and --fit-braking.
    let out = run(&["handling", &tractor]);
    assert_eq!(out.status.code(), Some(2));
    let out = run(&[
        "handling",
        &tractor,
        "--scenario",
        "braking",
        "--fit-braking",
        &example("seed002_braking_tests.toml"),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn gravity_flows_into_the_critical_values_and_the_tip_over_test() {
    // One gravity per run: the critical values of the margin scale with it
    // and equal `overturn turn` under the same gravity.
    let tractor = example("reference_4wd.toml");
    let standard = json(&["handling", &tractor, "--scenario", "j-turn", "--step-ms", "2"]);
    let low = json(&[
        "handling",
        &tractor,
        "--scenario",
        "j-turn",
        "--step-ms",
        "2",
        "--gravity",
        "5",
    ]);
    let turn = json(&["turn", &tractor, "--gravity", "5"]);
    for (side, key) in [
        ("left", "critical_lateral_accel_left_turn_m_s2"),
        ("right", "critical_lateral_accel_right_turn_m_s2"),
    ] {
        let (a, b) = (standard[key].as_f64().unwrap(), low[key].as_f64().unwrap());
        // 1e-12: the round-off of one product.
        assert!((b / (a * 5.0 / 9.80665) - 1.0).abs() < 1e-12, "{key}: {b} against {a}");
        assert_eq!(
            turn["directions"][side]["critical_lateral_accel_m_s2"]
                .as_f64()
                .unwrap(),
            b
        );
    }
    // The tip-over test is the statics under the run's gravity: at the event,
    // the tilt vector τ = −(a_x, a_y)/g with the run's g is overturned by the
    // statics built for that g, and where the event falls after the first
    // lift (the criterion turning, not the lift, ends the run) it is on their
    // overturn boundary (1e-6: the event is located to 1e-10 s, the bound of
    // the planar model's own test). Under 5 m/s² the tractor tips at the lift
    // itself, under 11 m/s² later.
    let text = std::fs::read_to_string(&tractor).unwrap();
    let t = overturn_model::Tractor::from_toml_str(&text, &tractor).unwrap();
    for (g, flag, at_lift) in [(5.0, "5", true), (11.0, "11", false)] {
        let d = json(&[
            "handling",
            &tractor,
            "--scenario",
            &example("handling_j_turn.toml"),
            "--gravity",
            flag,
        ]);
        assert_eq!(d["end"], "tip_over", "--gravity {flag}");
        let (lift, tip) = (
            d["first_wheel_lift_time_s"].as_f64().unwrap(),
            d["tip_over_time_s"].as_f64().unwrap(),
        );
        assert_eq!(
            tip == lift,
            at_lift,
            "--gravity {flag}: lift {lift} s, tip-over {tip} s"
        );
        let statics = overturn_stability::tip_over::StaticsTipOver::new(&t, g).unwrap();
        let a_x = d["tip_over_longitudinal_accel_m_s2"].as_f64().unwrap();
        let a_y = d["tip_over_lateral_accel_m_s2"].as_f64().unwrap();
        let s_over = statics
            .overturn_along(-overturn_model::TiltVector::new(a_x, a_y) / g, 10.0)
            .unwrap();
        if at_lift {
            assert!(s_over <= 1.0, "--gravity {flag}: {s_over}");
        } else {
            assert!((s_over - 1.0).abs() < 1e-6, "--gravity {flag}: {s_over}");
        }
    }
}
