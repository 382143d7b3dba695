//! The real binary on tractors unlike the examples: regressions found by
//! running every subcommand on many generated tractor files.

mod common;
use common::*;
use overturn_testkit::example_text;

/// Writes `text` as a tractor file in a fresh directory and returns the
/// directory's guard (keep it while the file is used) and the file's path.
fn tractor_file(name: &str, text: &str) -> (TempDir, String) {
    let dir = temp_dir(name);
    let p = dir.join("tractor.toml");
    std::fs::write(&p, text).unwrap();
    (dir, p.to_str().unwrap().to_string())
}

/// A preset's own steer angle must respect a small steering lock: the
/// j-turn's 25° used to be refused as beyond a 20° lock although the user
/// gave no angle at all.
#[test]
fn handling_presets_run_within_a_small_steering_lock() {
    let text = example_text("reference_4wd.toml").replace("max_steer_angle_deg = 50.0", "max_steer_angle_deg = 20.0");
    assert!(text.contains("max_steer_angle_deg = 20.0"));
    let (_dir, t) = tractor_file("lock", &text);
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
    let (_dir, t) = tractor_file(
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
    let (_dir, t) = tractor_file(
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
        "0.0001",
        "--step-after",
        "0.00005",
    ]);
    assert_eq!(d["step_after_impact_s"].as_f64(), Some(5e-5));
    // Chisholm's steps given by hand are too long for this model: the run
    // diverges (73 J of kinetic energy from 8 J available) and says so.
    refused(
        &[
            "impact",
            &t,
            "--scenario",
            "bank",
            "--step-before",
            "0.001",
            "--step-after",
            "0.0005",
        ],
        &["numerical failure", "the state diverges"],
    );
}

/// The 6 kg tracked 1:11 miniature off a bank whose top falls 45° to the
/// edge: its friction, a damper of `F_n·dμ/dv` far stiffer than the step on
/// so light a body, made the explicit step diverge (energy balance error
/// 99.97 %, 230 kJ of ROPS energy, at every refinement of the steps); with
/// the friction implicit in the step (docs/methods.md §10) it closes. The
/// file without its `[scale_model]`, so that it meets the full-size bank.
#[test]
fn impact_of_the_tracked_miniature_off_a_steep_bank_top_closes_its_balance() {
    let dir = temp_dir("miniature-full-size-bank");
    let text = example_text("tracked_miniature_1to11.toml");
    let (head, rest) = text.split_once("[scale_model]").expect("the example is a scale model");
    let file = dir.join("miniature.toml");
    std::fs::write(&file, format!("{head}{}", &rest[rest.find("[mass]").unwrap()..])).unwrap();
    let d = json(&[
        "impact",
        file.to_str().unwrap(),
        "--scenario",
        "bank",
        "--top-slope=-45",
    ]);
    assert!(d["scale_model"].is_null());
    let e = d["energy_balance_error_fraction"].as_f64().unwrap();
    // 1 %: docs/methods.md §10's warning threshold.
    assert!(e < 0.01, "energy balance error {e}");
    // The model's whole fall releases some 200 J: a ROPS energy of kJ is a divergence.
    let rops = d["rops_energy_j"].as_f64().unwrap();
    assert!(rops < 300.0, "ROPS energy {rops} J");
    // It tumbles away from the edge, down the top: its half-rolls are those
    // of a negative roll, counted as a positive one's are.
    let last = d["final_roll_deg"].as_f64().unwrap();
    let half_rolls = d["half_rolls"].as_u64().unwrap();
    assert!(
        half_rolls as f64 >= (last.abs() / 180.0).floor() && half_rolls > 0,
        "{half_rolls} half-rolls, ending at {last}°"
    );
    // The largest roll is the one of largest magnitude, negative here (it read 0°).
    let max = d["max_roll_deg"].as_f64().unwrap();
    assert!(
        max < 0.0 && max.abs() >= last.abs(),
        "largest roll {max}°, ending at {last}°"
    );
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
            vec!["scale", w, "--scale", "0.0909"],
            &["`--scale` = 0.0909", "a 1:11 model is n = 11"],
        ),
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

/// A reference-4WD file with `from` replaced by `to`.
fn reference_with(name: &str, from: &str, to: &str) -> (TempDir, String) {
    let text = example_text("reference_4wd.toml");
    assert!(text.contains(from), "{from}");
    tractor_file(name, &text.replacen(from, to, 1))
}

/// Mass properties that are no tractor's, each of which made a simulation
/// run for hours or eat memory without bound, are refused by `check` (and so
/// by every command) with the key, the value and the plausible range.
#[test]
fn implausible_mass_properties_are_refused_at_validation() {
    let inertia = "inertia_kg_m2 = [2400.0, 6900.0, 6300.0]";
    for (name, from, to, needles) in [
        (
            "inertia-tiny",
            inertia,
            "inertia_kg_m2 = [1e-9, 1e-9, 1e-9]",
            &["mass.inertia_kg_m2 (Ixx)", "radius of gyration"][..],
        ),
        (
            "inertia-huge",
            inertia,
            "inertia_kg_m2 = [1e12, 1e12, 1e12]",
            &["mass.inertia_kg_m2 (Izz)", "outside the envelope"][..],
        ),
        (
            "mass-tiny",
            "total_kg = 4720.0",
            "total_kg = 1e-12",
            &["mass.total_kg", "between 0.005 and 60000 kg"][..],
        ),
        (
            "mass-huge",
            "total_kg = 4720.0",
            "total_kg = 1e15",
            &["mass.total_kg", "between 0.005 and 60000 kg"][..],
        ),
        (
            "axle-light",
            "mass_kg = 620.0",
            "mass_kg = 1e-300",
            &["front_axle.mass_kg", "between 0.5 and 50 %"][..],
        ),
        (
            "axle-behind",
            "cog_m = [2.30, 0.0, 0.60]",
            "cog_m = [-0.5, 0.0, 0.60]",
            &["front_axle.cog_m", "wheelbase's midpoint"][..],
        ),
        (
            "axle-ground",
            "cog_m = [2.30, 0.0, 0.60]",
            "cog_m = [2.30, 0.0, 0.0]",
            &["front_axle.cog_m", "above the ground"][..],
        ),
        (
            "tyre-tiny",
            "rear_tyre = { radius_m = 0.82",
            "rear_tyre = { radius_m = 5e-324",
            &["wheels.rear_tyre.radius_m", "largest dimension"][..],
        ),
        (
            "tyre-micro",
            "front_tyre = { radius_m = 0.60, width_m = 0.42",
            "front_tyre = { radius_m = 0.60, width_m = 1e-6",
            &["wheels.front_tyre.width_m"][..],
        ),
        (
            "tyre-wide",
            "front_tyre = { radius_m = 0.60, width_m = 0.42",
            "front_tyre = { radius_m = 0.60, width_m = 2.2",
            &["wheels.front_tyre.width_m", "would overlap"][..],
        ),
        (
            "tyres-outside",
            "rear_track_m = 1.90",
            "rear_track_m = 2.30",
            &["wheels.rear_tyre.width_m", "beyond envelope.width_m"][..],
        ),
        (
            "six-inertia",
            inertia,
            "inertia_kg_m2 = [2400, 6900, 6300, 1500, 900, 0]",
            &["mass.inertia_kg_m2", "invalid length 6", "inertia_products_kg_m2"][..],
        ),
        (
            "cog-extra",
            "cog_m = [0.98, 0.0, 0.95]",
            "cog_m = [0.98, 0.0, 0.95, 12345.0]",
            &["mass.cog_m", "invalid length 4"][..],
        ),
    ] {
        let (_dir, t) = reference_with(name, from, to);
        refused(&["check", &t], needles);
    }
    let miniature = example_text("tracked_miniature_1to11.toml");
    let (_thin_dir, thin) = tractor_file(
        "shoe-thin",
        &miniature.replacen("shoe_width_m = 0.05", "shoe_width_m = 1e-300", 1),
    );
    refused(&["check", &thin], &["tracks.shoe_width_m", "largest dimension"]);
    // A thousandth of the model's mass: lighter than air over its envelope.
    let (_tiny_dir, tiny) = tractor_file(
        "tiny-tractor",
        &miniature.replace("total_kg = 6.0", "total_kg = 6.0e-3"),
    );
    refused(&["check", &tiny], &["mass.total_kg"]);
}

/// The options of a run whose work has no bound are refused before it starts,
/// naming the flag and the bound (each of these ran for minutes or hours).
#[test]
fn runs_without_a_bound_on_their_work_are_refused_before_they_start() {
    let reference = example("reference_4wd.toml");
    let rops = example("reference_4wd_rops.toml");
    let t = reference.as_str();
    refused(
        &["tilt", t, "--increment", "1e-9", "--side", "right"],
        // The settling time in seconds, not the library's option name.
        &[
            "--increment",
            "increments per side",
            "settles for up to 3 s of simulated time",
        ],
    );
    refused(&["tilt", t, "--ramp", "1e-9"], &["--ramp", "3600 s"]);
    refused(&["tilt", t, "--ramp", "100"], &["--ramp", "static falling angle"]);
    refused(
        &["tilt", t, "--step", "1e-12"],
        &["`--step` = 1e-12", "times below the default"],
    );
    refused(
        &[
            "drive",
            &example("tracked_miniature_1to11.toml"),
            "--left-track",
            "-0.04",
            "--right-track",
            "0.04",
            "--step",
            "1e-12",
        ],
        &["--step", "times below the default"],
    );
    refused(
        &["impact", &rops, "--step-before", "1e-12"],
        &["--step-before", "between 0.000001 and 0.01 s"],
    );
    refused(
        &["impact", &rops, "--bank-height", "1e9"],
        &["--bank-height", "between 0.05 and 50 m"],
    );
    refused(&["impact", &rops, "--bank-height", "-2"], &["--bank-height"]);
}

/// A file of another format given in a tractor's (or a weighing's, a
/// scenario's) place is refused by its `schema`, not by the first key the
/// expected format lacks ("unknown key `duration_s`").
#[test]
fn a_file_of_another_format_is_refused_by_its_schema() {
    let tractor = example("reference_4wd.toml");
    let j_turn = example("handling_j_turn.toml");
    let bank = example("impact_bank_3m.toml");
    for (args, found, expected) in [
        (
            vec!["static", j_turn.as_str()],
            "overturn.handling-scenario.v1",
            "overturn.tractor.v1",
        ),
        (
            vec!["cog", tractor.as_str()],
            "overturn.tractor.v1",
            "overturn.weighing.v1",
        ),
        (
            vec!["handling", tractor.as_str(), "--scenario", bank.as_str()],
            "overturn.impact-scenario.v1",
            "overturn.handling-scenario.v1",
        ),
        (
            vec!["impact", tractor.as_str(), "--scenario", j_turn.as_str()],
            "overturn.handling-scenario.v1",
            "overturn.impact-scenario.v1",
        ),
    ] {
        let err = refused(
            &args,
            &[&format!("`schema` = \"{found}\""), &format!("must be \"{expected}\"")],
        );
        assert!(!err.contains("unknown key"), "{args:?}: {err}");
    }
}

/// A braking run that ends with the forward speed at zero while the tractor
/// still slides sideways and spins is a spin-out, not a standstill, and
/// reports no braking distance (it reported "at rest" with a mean
/// deceleration above μg).
#[test]
fn a_spin_out_under_braking_is_not_a_standstill() {
    // The braking-in-turn example at 8 m/s with 40 kN on the rear brakes.
    let spun = example_text("handling_braking_in_turn.toml")
        .replace("initial_speed_m_s = 5.0", "initial_speed_m_s = 8.0")
        .replace(
            "[[0.0, 5.0], [4.0, 5.0], [4.0, 0.0]]",
            "[[0.0, 8.0], [4.0, 8.0], [4.0, 0.0]]",
        )
        .replace("[4.2, 12000.0]", "[4.2, 40000.0]");
    assert!(spun.contains("40000.0") && spun.contains("[4.0, 8.0]"));
    let dir = temp_dir("spin-out");
    let path = dir.join("spin.toml");
    std::fs::write(&path, spun).unwrap();
    let d = json(&[
        "handling",
        &example("reference_4wd.toml"),
        "--scenario",
        path.to_str().unwrap(),
    ]);
    let events: Vec<&str> = d["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(d["end"], "spin_out", "{events:?}");
    assert!(
        !events.contains(&"stopped") && events.contains(&"spin_out"),
        "{events:?}"
    );
    assert!(d["braking_distance_m"].is_null());
}

/// The braking preset lasts until standstill whatever the brake force (with
/// 200 kN it used to end before the tractor stopped, with no braking distance).
#[test]
fn the_braking_preset_lasts_until_standstill() {
    let d = json(&[
        "handling",
        &example("reference_4wd.toml"),
        "--scenario",
        "braking",
        "--brake-force",
        "200000",
    ]);
    assert_eq!(d["end"], "stopped");
    assert!(d["braking_distance_m"].as_f64().unwrap() > 0.0);
}

/// Gravity and the turn's radii have ranges too (`--gravity 1e308` wrote
/// empty cells; `--radii 1e-300 1e308` passed).
#[test]
fn gravity_and_radii_have_ranges() {
    let t = example("reference_4wd.toml");
    refused(
        &["static", &t, "--gravity", "1e308"],
        &["--gravity", "between 0.1 and 30 m/s²"],
    );
    refused(&["turn", &t, "--radii", "1e-300", "1e308"], &["--radii", "100 km"]);
}

/// `static` and `tilt` label their angles with the contacts they assume, in
/// text and JSON (both said "static sidelong falling angle" for 39.98° on
/// rigid contacts and 38.12° on the file's tyres), and a rigid chassis says
/// how its four wheels share the load (the first lift depends on it).
#[test]
fn every_falling_angle_names_its_contacts() {
    let t = example("reference_4wd.toml");
    let d = json(&["static", &t]);
    assert_eq!(
        d["method"]["contact_assumption"],
        "rigid contacts (tyres and tracks do not deflect)"
    );
    let text = String::from_utf8(run(&["static", &t]).stdout).unwrap();
    assert!(text.contains("deg, on rigid contacts"), "{text}");
    let d = json(&["tilt", &t, "--side", "right", "--coarse", "1", "--increment", "0.05"]);
    assert_eq!(
        d["contact_assumption"],
        "compliant contacts (the tractor file's stiffness)"
    );
    // Each command prints the other's answer too (issue: "the two commands agree by
    // default or each prints both"): tilt the static rigid angle, static the
    // compliant lateral one where the file gives the stiffness.
    let rigid = &d["static_rigid_falling_angle"];
    assert_eq!(
        rigid["contact_assumption"],
        "static, rigid contacts (the general method; tyres and tracks do not deflect)"
    );
    let s = json(&["static", &t]);
    // Exact: the same general method on the same tractor and options.
    assert_eq!(
        rigid["static_sidelong_falling_angle_deg"],
        s["static_sidelong_falling_angle_deg"]
    );
    let compliant = &s["compliant_falling_angle"];
    assert!(
        compliant["contact_assumption"]
            .as_str()
            .unwrap()
            .starts_with("compliant contacts"),
        "{compliant}"
    );
    // The compliant static angle against the compliant tilt test: 0.15°, the
    // tilt test's increment of 0.05° plus the settling of the deflected
    // tyres that the static fixed point does not resolve (38.28° and 38.15°
    // at these increments; docs/validation.md §12).
    let (st, ti) = (
        compliant["static_sidelong_falling_angle_deg"].as_f64().unwrap(),
        d["sides"]["right"]["overturn_deg"].as_f64().unwrap(),
    );
    assert!((st - ti).abs() < 0.15, "static compliant {st} against tilt {ti}");
    let text = String::from_utf8(run(&["static", &t]).stdout).unwrap();
    assert!(text.contains("the same with tyre compliance: 38.28 deg"), "{text}");
    let text = String::from_utf8(run(&["tilt", &t, "--side", "right", "--coarse", "1", "--increment", "0.05"]).stdout)
        .unwrap();
    assert!(text.contains("the same from overturn static: 39.98 deg"), "{text}");
    // No stiffness in the file: no compliant angle (null, not a guess).
    assert!(json(&["static", &example("fiat_666dt.toml")])["compliant_falling_angle"].is_null());
    for (name, says) in [
        (
            "rigid_box.toml",
            "share the load as elastic supports of the tyres' vertical stiffness",
        ),
        ("fiat_666dt.toml", "share the load as equal elastic supports"),
    ] {
        let d = json(&["static", &example(name)]);
        let notes = d["assumptions"].as_array().unwrap();
        assert!(
            notes.iter().any(|a| a.as_str().unwrap().contains(says)),
            "{name}: {notes:?}"
        );
    }
}

/// A ramp whose rotation exceeds the settling tolerance is labelled dynamic
/// (at 100°/s the reference 4WD "fell" at 11.24°, labelled static; rates
/// above 5°/s are now refused), the default 0.5°/s stays static.
#[test]
fn a_fast_ramp_is_labelled_dynamic() {
    let t = example("reference_4wd.toml");
    let slow = json(&["tilt", &t, "--side", "right", "--ramp", "0.5", "--max-angle", "30"]);
    assert_eq!(slow["quasi_static"], true);
    let fast = json(&["tilt", &t, "--side", "right", "--ramp", "4", "--max-angle", "30"]);
    assert_eq!(fast["quasi_static"], false);
    let notes = fast["assumptions"].as_array().unwrap();
    assert!(
        notes.iter().any(|a| a.as_str().unwrap().contains("not quasi-static")),
        "{notes:?}"
    );
    let text =
        String::from_utf8(run(&["tilt", &t, "--side", "right", "--ramp", "4", "--max-angle", "30"]).stdout).unwrap();
    assert!(text.contains("falling angle on the ramp (dynamic"), "{text}");
}
