//! The real binary on tractors unlike the examples: regressions found by
//! running every subcommand on many generated tractor files.

mod common;
use common::*;
use overturn_testkit::example_text;

/// Writes `text` as a tractor file in a fresh directory and returns its path.
fn tractor_file(name: &str, text: &str) -> String {
    let p = temp_dir(name).join("tractor.toml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// A preset's own steer angle must respect a small steering lock: the
/// j-turn's 25° used to be refused as beyond a 20° lock although the user
/// gave no angle at all.
#[test]
fn handling_presets_run_within_a_small_steering_lock() {
    let text = example_text("reference_4wd.toml").replace("max_steer_angle_deg = 50.0", "max_steer_angle_deg = 20.0");
    assert!(text.contains("max_steer_angle_deg = 20.0"));
    let t = tractor_file("lock", &text);
    for preset in ["step-steer", "j-turn", "steady-circle"] {
        let d = json(&["handling", &t, "--scenario", preset, "--duration", "2"]);
        assert_eq!(d["schema"], "overturn.handling.v1", "{preset}");
        assert!(d["end_time_s"].as_f64().unwrap() > 0.0, "{preset}");
    }
    // An angle the user gives is still checked against the lock.
    let out = run(&["handling", &t, "--scenario", "j-turn", "--steer", "25"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("steering lock"));
}

/// A 5.6 kg model rolling down the slope preset comes to rest on two points
/// with motion left; the impulse model zeroed that kinetic energy without
/// charging it to any contact, and reported an energy balance error of 50 %.
#[test]
fn impulse_model_charges_the_final_stop_to_the_supports() {
    let t = tractor_file(
        "impulse-rest",
        r#"
schema = "overturn.tractor.v1"
name = "small wheeled model"
kind = "wheeled"
[mass]
total_kg = 5.6158
cog_m = [0.0988, 0.0057, 0.0342]
[envelope]
length_m = 0.3590
width_m = 0.3134
height_m = 0.1112
[wheels]
wheelbase_m = 0.1954
front_track_m = 0.2082
rear_track_m = 0.2514
front_tyre = { radius_m = 0.0572, width_m = 0.0247 }
rear_tyre = { radius_m = 0.0855, width_m = 0.0599 }
[[parts]]
name = "p01"
shape = "box"
size_m = [0.0718, 0.0626, 0.0068]
centre_m = [0.1183, 0.0282, 0.0212]
mass_kg = 0.8225
[[parts]]
name = "p0-1"
shape = "box"
size_m = [0.0718, 0.0626, 0.0068]
centre_m = [0.0794, -0.0168, 0.0473]
density_kg_m3 = 26635.6382
[[parts]]
name = "ballast"
shape = "point"
ballast = true
"#,
    );
    let d = json(&["impact", &t, "--scenario", "slope", "--compare-impulse"]);
    let i = &d["impulse_model"];
    assert_eq!(i["end"], "rest", "{i}");
    // 1e-4: the impacts are exact; what is left is the RK4 error of the free
    // motion between them (about 2e-8 here). It was 0.50 with the final stop uncounted.
    let e = i["energy_balance_error_fraction"].as_f64().unwrap();
    assert!(e < 1e-4, "impulse energy balance error {e}");
    let points: f64 = i["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["energy_j"].as_f64().unwrap())
        .sum();
    assert!(points > 0.0);
}

/// A 0.28 kg tracked model off the default 3 m bank: with Chisholm's fixed
/// 1 ms / 0.5 ms steps its stiff contacts fed energy into the run (balance
/// error 570 %); the default steps are now halved until the balance closes.
#[test]
fn impact_default_steps_resolve_a_light_tractor() {
    let t = tractor_file(
        "impact-light",
        r#"
schema = "overturn.tractor.v1"
name = "0.28 kg tracked model"
kind = "tracked"
[mass]
total_kg = 0.28
cog_m = [0.0400, 0.0, 0.0374]
inertia_kg_m2 = [8.9e-6, 3.7e-6, 1.22e-5]
[envelope]
length_m = 0.0746
width_m = 0.1272
height_m = 0.0423
[tracks]
gauge_m = 0.0838
contact_length_m = 0.0611
shoe_width_m = 0.0361
sprocket_height_m = 0.0133
idler_height_m = 0.0096
"#,
    );
    let d = json(&["impact", &t, "--scenario", "bank"]);
    let e = d["energy_balance_error_fraction"].as_f64().unwrap();
    // 1 %: the refinement's own stopping tolerance.
    assert!(e <= 0.01, "energy balance error {e}");
    assert!(
        d["step_after_impact_s"].as_f64().unwrap() < 5e-4,
        "the steps were refined"
    );
    assert!(
        d["defaults"]
            .as_array()
            .unwrap()
            .iter()
            .any(|x| x.as_str().unwrap().contains("steps refined")),
        "the refinement is said"
    );
    // Steps the user gives are kept as given.
    let d = json(&[
        "impact",
        &t,
        "--scenario",
        "bank",
        "--step-before",
        "0.001",
        "--step-after",
        "0.0005",
    ]);
    assert_eq!(d["step_after_impact_s"].as_f64(), Some(5e-4));
}

/// An output directory that cannot be created is exit code 1 (the README's),
/// not 2: the marker added as context was not found in the error chain.
#[test]
fn unwritable_output_is_exit_code_one() {
    let dir = temp_dir("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let tractor = example("reference_4wd.toml");
    let out = run(&["static", &tractor, "--out", file.join("sub").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot write the output"), "{err}");
}

/// Negative numbers are values, not flags: a heading of −90°, a nose-down
/// pitch and a negative (invalid) radius used to stop in the argument parser
/// ("unexpected argument '-9'") instead of being analysed or named.
#[test]
fn negative_numbers_reach_the_analysis() {
    let tractor = example("reference_4wd.toml");
    let t = tractor.as_str();
    let d = json(&["turn", t, "--slope", "10", "--heading", "-90"]);
    assert_eq!(d["schema"], "overturn.turn.v1");
    let d = json(&["backward", t, "--pitch", "-5"]);
    assert_eq!(d["schema"], "overturn.backward.v1");
    let out = run(&["turn", t, "--radius", "-1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--radius") && err.contains("positive"), "{err}");
    let out = run(&["tilt", t, "--max-angle", "-5"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("`--max-angle` = -5"), "{err}");
    // A library option's domain key reaches the user as the flag, in the flag's unit.
    let out = run(&["tilt", t, "--increment", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`--increment` = 0") && !err.contains("tilt.increment"),
        "{err}"
    );
    let out = run(&["drive", t, "--test", "min-turning-radius", "--slope", "70"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`--slope` = 70"), "{err}");
}

/// A full disk on standard output is an output error (exit 1), not a silent
/// success; `/dev/full` fails every write with "no space left on device".
#[test]
fn a_failed_write_to_standard_output_exits_1() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full (Linux)");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_overturn"))
        .args(["static", &example("reference_4wd.toml"), "--format", "json"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("standard output"), "{err}");
}

/// `--out` writes its files as a set: when one of them cannot be placed, none
/// of the others is left behind, and temporaries of killed runs are cleared.
#[test]
fn out_writes_the_whole_set_or_nothing() {
    let dir = temp_dir("out-set");
    std::fs::create_dir_all(dir.join("static.json")).unwrap();
    let stale_staging = dir.join(".overturn-staging.999999999");
    std::fs::create_dir_all(&stale_staging).unwrap();
    std::fs::write(stale_staging.join("x.csv"), "half").unwrap();
    let stale_file = dir.join(".static.json.999999999.tmp");
    std::fs::write(&stale_file, "half").unwrap();
    let d = dir.to_str().unwrap();
    let out = run(&["static", &example("reference_4wd.toml"), "--out", d]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["static.json"], "only the folder in the way is left");
    // With the way clear, the whole set is written.
    std::fs::remove_dir(dir.join("static.json")).unwrap();
    let out = run(&["static", &example("reference_4wd.toml"), "--out", d]);
    assert_eq!(out.status.code(), Some(0));
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.contains(&"static.json".to_string()) && names.len() > 1,
        "{names:?}"
    );
    assert!(
        names.iter().all(|n| !n.starts_with('.')),
        "no temporaries left: {names:?}"
    );
}

/// Every command family: a bad flag's message names the flag the user typed,
/// with the value and the constraint in the flag's unit, and never the
/// library's domain key.
#[test]
fn a_bad_flag_is_named_in_every_command_family() {
    let wheeled = example("reference_4wd.toml");
    let rops = example("reference_4wd_rops.toml");
    let fiat = example("fiat_666dt.toml");
    let w = wheeled.as_str();
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["tilt", w, "--coarse", "20"],
            &["`--coarse` = 20", "--increment = 0.01°", "10°"],
        ),
        (
            vec!["drive", w, "--test", "min-turning-radius", "--slope", "70"],
            &["`--slope` = 70", "60°"],
        ),
        (
            vec!["static", w, "--heading-step", "0"],
            &["`--heading-step` = 0", "[0.01°, 180°]"],
        ),
        (
            vec!["static", w, "--max-slope", "95"],
            &["`--max-slope` = 95", "(0°, 90°)"],
        ),
        (
            vec!["turn", w, "--slope", "95", "--heading", "0"],
            &["`--slope` = 95", "[0°, 90°)"],
        ),
        (vec!["scale", w, "--scale", "1e9"], &["`--scale` = 1000000000"]),
        (
            vec!["backward", w, "--slope", "10", "--pitch", "5", "--drawbar-height", "-1"],
            &["`--drawbar-height` = -1"],
        ),
        (
            vec!["handling", &fiat, "--scenario", "j-turn", "--step-ms", "100"],
            &["`--step-ms` = 100", "5 ms"],
        ),
        (
            vec!["handling", &fiat, "--scenario", "j-turn", "--duration", "700"],
            &["`--duration` = 700"],
        ),
        (
            vec!["impact", &rops, "--scenario", "bank", "--step-before", "0"],
            &["`--step-before` = 0"],
        ),
        (
            vec!["impact", &rops, "--scenario", "bank", "--step-after", "1"],
            &["`--step-after` = 1"],
        ),
        (
            vec![
                "impact",
                &rops,
                "--scenario",
                "bank",
                "--compare-impulse",
                "--restitution",
                "2",
            ],
            &["`--restitution` = 2"],
        ),
    ];
    for (args, expected) in cases {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        for e in expected {
            assert!(err.contains(e), "{args:?}: expected {e:?} in {err}");
        }
        for key in [
            "tilt.",
            "drive.",
            "static.",
            "general.",
            "turn.",
            "scale.",
            "backward.",
            "impact.",
            " rad",
        ] {
            assert!(!err.contains(key), "{args:?}: a domain key or radians in {err}");
        }
    }
}
