//! The real binary: `overturn tilt` and `overturn drive` on example files,
//! their JSON schemas, `--out` files and errors.

mod common;
use common::*;

#[test]
fn tilt_json_has_both_sides_the_step_and_the_energy_error() {
    let f = example("rigid_box.toml");
    let v = json(&["tilt", &f, "--coarse", "1", "--contact", "no-sideslip"]);
    assert_eq!(v["schema"], "overturn.tilt.v1");
    for side in ["right", "left"] {
        let s = &v["sides"][side];
        // 0.05°: the analytic 45° of the rigid box.
        assert!((s["lift_off_deg"].as_f64().unwrap() - 45.0).abs() < 0.05, "{s}");
        assert!((s["overturn_deg"].as_f64().unwrap() - 45.0).abs() < 0.05, "{s}");
    }
    assert!(v["step_s"].as_f64().unwrap() > 0.0);
    assert!(v["energy_error_fraction"].as_f64().unwrap() < 0.01);
    // Every value used says where it came from.
    let tyre = &v["contact_model"]["rear_tyre"];
    assert_eq!(tyre["normal_stiffness_n_per_m"]["source"], "preset");
    assert_eq!(v["contact_model"]["preset"], "no-sideslip");
    assert!(v["inertia_estimated"].as_bool().unwrap());
}

#[test]
fn tilt_uses_the_tractor_files_tyres_by_default() {
    let f = example("rigid_box.toml");
    let v = json(&["tilt", &f, "--coarse", "1", "--side", "right"]);
    let tyre = &v["contact_model"]["rear_tyre"];
    assert_eq!(tyre["normal_stiffness_n_per_m"]["source"], "tractor-file");
    assert_eq!(tyre["normal_stiffness_n_per_m"]["value"], 200000.0);
    // The table surface, not the tyre's field friction.
    assert_eq!(tyre["friction"]["value"], 2.0);
    let over = v["sides"]["right"]["overturn_deg"].as_f64().unwrap();
    assert!(over < 44.5, "tyre deflection lowers the angle: {over}");
    assert!(v["sides"]["left"].is_null());
}

/// `overturn tilt` on no-sideslip contacts, 1° coarse increments, one side, `--out dir`.
fn stiff_tilt_out(file: &str, side: &str, dir: &std::path::Path) -> std::process::Output {
    run(&[
        "tilt",
        file,
        "--coarse",
        "1",
        "--side",
        side,
        "--contact",
        "no-sideslip",
        "--out",
        dir.to_str().unwrap(),
    ])
}

#[test]
fn tilt_out_writes_curves_plots_and_pictures() {
    let dir = temp_dir("tilt");
    let f = example("tracked_miniature_1to11.toml");
    let out = stiff_tilt_out(&f, "left", &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Tilt-table test") && text.contains("overturn"), "{text}");
    let csv = std::fs::read_to_string(dir.join("tilt/contact_forces_left.csv")).unwrap();
    assert!(
        csv.starts_with("table_angle_deg,right_track_normal_n,left_track_normal_n,"),
        "{}",
        &csv[..80]
    );
    for f in [
        "tilt/contact_forces_left.svg",
        "tilt/contact_point_forces_left.svg",
        "tilt/picture_left.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"), "{f}");
    }
    let pic = std::fs::read_to_string(dir.join("tilt/picture_left.svg")).unwrap();
    assert!(pic.contains("first upslope lift-off") && pic.contains("overturn"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn wheeled_tilt_out_has_one_column_per_wheel_and_a_standing_lift_off_picture() {
    // The box lifts and tips in the same 0.01° increment: the lift-off
    // picture must show the last equilibrium (table below the overturn angle),
    // not the fall; a wheel's column appears once (a wheel is its own group).
    let dir = temp_dir("tilt-box");
    let f = example("rigid_box.toml");
    let out = stiff_tilt_out(&f, "right", &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("tilt/contact_forces_right.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let mut unique = header.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), header.len(), "{header:?}");
    let pic = std::fs::read_to_string(dir.join("tilt/picture_right.svg")).unwrap();
    let angle = |label: &str| -> f64 {
        let i = pic.find(label).unwrap_or_else(|| panic!("{label} missing"));
        let rest = &pic[i..];
        let j = rest.find("table at ").unwrap() + "table at ".len();
        rest[j..].split('°').next().unwrap().parse().unwrap()
    };
    let (lift, over) = (angle("first upslope lift-off"), angle("overturn: "));
    assert!(lift < over, "lift-off picture at {lift}°, overturn at {over}°");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A slide is a tractor moving down the table on both sides' contacts: one
/// standing on its downslope tyres alone is tipping, whatever those tyres
/// slip. The front loader on the realistic contacts (μ = 0.8, 0.85) lifts
/// its upslope wheels at 35.8° with its downslope tyres slipping; the test
/// read "sliding" there in mid-fall (both upslope loads zero); now it
/// integrates on until the tractor is back on its upslope wheels (then
/// slides) or overturns.
#[test]
fn a_tipping_tractor_is_not_called_sliding() {
    let dir = temp_dir("tilt-tipping-slip");
    let f = example("reference_4wd_front_loader.toml");
    for friction in ["0.8", "0.85"] {
        let out = dir.join(friction);
        let args = [
            "tilt",
            &f,
            "--contact",
            "realistic",
            "--side",
            "right",
            "--friction",
            friction,
            "--out",
            out.to_str().unwrap(),
        ];
        let v = json(&args);
        let s = &v["sides"]["right"];
        if s["overturn_deg"].is_number() {
            continue;
        }
        assert!(s["sliding_deg"].is_number(), "{friction}: {s}");
        let csv = std::fs::read_to_string(out.join("tilt").join("contact_forces_right.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let last: Vec<f64> = lines.last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
        let upslope_load: f64 = header
            .iter()
            .zip(&last)
            .filter(|(h, _)| h.ends_with("_left_normal_n"))
            .map(|(_, v)| v)
            .sum();
        assert!(
            upslope_load > 0.0,
            "{friction}: slid with every upslope contact off the table: {last:?}"
        );
    }
}

/// The sprayer configuration on its file's tyres overturns at 37.14° to
/// both sides; it read "sliding 36.58°" while the slide-off measure was the
/// farthest loaded contact's (docs/validation.md §12). Pinned to the 0.01°
/// increment: a change of the contact model or of the end criteria shows
/// here. (The compliant statics give 37.93°: the test reads below them on
/// every pivoting example, 0.16° on the reference 4WD, 0.30° on the mower,
/// most on this sprayer, whose CoG is the highest.)
#[test]
fn the_sprayer_overturns_on_its_file_tyres() {
    let f = example("reference_4wd_sprayer.toml");
    let v = json(&["tilt", &f]);
    for side in ["right", "left"] {
        let s = &v["sides"][side];
        assert!(s["sliding_deg"].is_null(), "{side}: {s}");
        let a = s["overturn_deg"].as_f64().unwrap_or_else(|| panic!("{side}: {s}"));
        assert!((a - 37.14).abs() < 0.005, "{side}: {a}");
    }
}

#[test]
fn drive_min_turning_radius_of_the_miniature() {
    let dir = temp_dir("drive");
    let f = example("tracked_miniature_1to11.toml");
    let v = json(&[
        "drive",
        &f,
        "--left-track",
        "-0.04",
        "--right-track",
        "0.04",
        "--duration",
        "4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["schema"], "overturn.drive.v1");
    let r = v["turning_radius_m"].as_f64().unwrap();
    // Counter-rotation spins the tractor about its centre line: the right
    // track's centre runs at gauge/2 = 85 mm plus the CoG's offset (< 4 %).
    assert!(r > 0.085 && r < 0.0884, "{r}");
    assert_eq!(v["fitted"], "right-track");
    assert!(v["energy_error_fraction"].as_f64().unwrap() < 0.01);
    assert!(v["path"].as_array().unwrap().len() > 100);
    assert_eq!(v["measured_comparison"][0]["measured"], 0.16314);
    for f in [
        "drive/path.csv",
        "drive/path.svg",
        "drive/normal_forces.svg",
        "drive/tangential_forces.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // The named preset is the same test.
    let p = json(&["drive", &f, "--test", "min-turning-radius", "--duration", "4"]);
    assert_eq!(p["turning_radius_m"], v["turning_radius_m"]);
    assert!(p.get("path").is_none(), "the path comes with --out");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text's line that says why a drive test gave no turning radius.
fn no_radius_note(out: std::process::Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .find(|l| l.contains("no turning radius"))
        .unwrap_or_else(|| panic!("{text}"))
        .to_string()
}

/// A full-size crawler counter-rotating its tracks at the miniature test's
/// 0.04 km/h turns through less than the 10° of arc a radius is reported
/// from in the default 20 s: the text says so and names a duration that
/// covers it, and that duration gives the radius.
#[test]
fn drive_says_why_a_slow_turn_has_no_turning_radius() {
    let dir = temp_dir("drive-short-arc");
    let t = dir.join("crawler.toml");
    std::fs::write(&t, CRAWLER).unwrap();
    let t = t.to_str().unwrap();
    let out = run(&["drive", t, "--test", "min-turning-radius"]);
    let note = no_radius_note(out);
    assert!(note.contains("less than the 10 deg"), "{note}");
    let secs: &str = note
        .split("a --duration of at least ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .unwrap_or_else(|| panic!("{note}"));
    let v = json(&["drive", t, "--test", "min-turning-radius", "--duration", secs]);
    assert!(v["turning_radius_m"].as_f64().is_some(), "{}: {}", secs, v["fit"]);
    // Straight ahead the yaw rate is round-off: no duration the command
    // accepts covers the arc (it named one of 3e23 s, which is refused).
    let f = example("reference_4wd.toml");
    let out = run(&["drive", &f, "--speed", "2", "--steer", "0", "--duration", "4"]);
    let note = no_radius_note(out);
    assert!(!note.contains("a --duration of at least"), "{note}");
    assert!(
        note.contains("not even the longest --duration, 3600 s") || note.contains("does not turn"),
        "{note}"
    );
}

#[test]
fn drive_wheeled_full_lock() {
    let f = example("reference_4wd.toml");
    let v = json(&["drive", &f, "--speed", "2", "--full-lock", "--duration", "4"]);
    let r = v["turning_radius_m"].as_f64().unwrap();
    let k = v["kinematic_radius_m"].as_f64().unwrap();
    // 0.5 %: the tyres' slip angles at 2 km/h.
    assert!((r / k - 1.0).abs() < 5e-3, "{r} vs {k}");
    assert_eq!(v["fitted"], "front-right");
    assert_eq!(v["command"]["steer_deg"], 50.0);
}

#[test]
fn bad_input_exits_with_code_2_and_names_the_problem() {
    let wheeled = example("reference_4wd.toml");
    let tracked = example("tracked_miniature_1to11.toml");
    for (args, needle) in [
        (vec!["tilt", wheeled.as_str(), "--increment", "0"], "`--increment` = 0"),
        (vec!["tilt", wheeled.as_str(), "--friction", "0"], "`--friction` = 0"),
        (
            vec!["tilt", tracked.as_str(), "--track-points", "1"],
            "`--track-points` = 1",
        ),
        (
            vec![
                "drive",
                tracked.as_str(),
                "--friction",
                "4",
                "--test",
                "min-turning-radius",
            ],
            "`--friction` = 4",
        ),
        (vec!["drive", tracked.as_str()], "nothing to drive"),
        (
            vec!["drive", wheeled.as_str(), "--left-track", "1", "--right-track", "1"],
            "`--left-track/--right-track` = (given): track speeds need a tracked tractor",
        ),
        (vec!["drive", tracked.as_str(), "--left-track", "1"], "--right-track"),
        (
            vec!["drive", wheeled.as_str(), "--speed", "2", "--steer", "80"],
            "max_steer_angle_deg",
        ),
        (
            vec![
                "drive",
                wheeled.as_str(),
                "--speed",
                "2",
                "--full-lock",
                "--duration",
                "0",
            ],
            "`--duration` = 0",
        ),
        (
            vec![
                "drive",
                wheeled.as_str(),
                "--test",
                "min-turning-radius",
                "--duration",
                "1e7",
            ],
            "must not exceed 3600",
        ),
        // A step beyond 1/ω_max (half the leapfrog's stability limit) is refused.
        (vec!["tilt", wheeled.as_str(), "--step", "0.01"], "must not exceed"),
        (
            vec![
                "drive",
                wheeled.as_str(),
                "--test",
                "min-turning-radius",
                "--step",
                "0.05",
            ],
            "must not exceed",
        ),
        (
            vec![
                "drive",
                wheeled.as_str(),
                "--test",
                "min-turning-radius",
                "--heading",
                "45",
            ],
            "needs a slope",
        ),
        (vec!["turn", wheeled.as_str(), "--heading", "45"], "needs a slope"),
        (vec!["turn", wheeled.as_str(), "--radius", "-1"], "--radius = -1"),
        (
            vec!["tilt", wheeled.as_str(), "--ramp", "1", "--coarse", "1"],
            "cannot be used",
        ),
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// The stderr of a refused run (exit 2).
fn refusal(args: &[&str]) -> String {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

/// A refused `--step` names the default step the command takes, and the
/// lower bound is a hundredth of it: the tilt test's 0.5/ω_max and the
/// drive's at most 2 ms (both named the general 0.3/ω_max: 2.695e-4 s for a
/// tilt step of 4.491e-4 s, 7.203e-3 s for a drive step of 2 ms).
#[test]
fn a_refused_step_names_the_default_the_command_takes() {
    let reference = example("reference_4wd.toml");
    let v = json(&["tilt", &reference, "--coarse", "1", "--side", "right"]);
    let h = v["step_s"].as_f64().unwrap();
    let err = refusal(&["tilt", &reference, "--step", "0.0009"]);
    assert!(err.contains("must not exceed"), "{err}");
    assert!(err.contains(&format!("the default is {h:.3e} s")), "{h:.3e}: {err}");
    let err = refusal(&["tilt", &reference, "--step", "2e-6"]);
    assert!(
        err.contains(&format!("must be at least {:.3e} s", h / 100.0)),
        "{:.3e}: {err}",
        h / 100.0
    );
    assert!(err.contains(&format!("below the default ({h:.3e} s)")), "{err}");
    // The box's soft tyres would allow 7.2 ms; the drive takes its 2 ms cap.
    let rigid_box = example("rigid_box.toml");
    let drive = ["drive", rigid_box.as_str(), "--test", "min-turning-radius", "--step"];
    let err = refusal(&[&drive[..], &["1"]].concat());
    assert!(err.contains("the default is 2.000e-3 s"), "{err}");
    let err = refusal(&[&drive[..], &["1e-5"]].concat());
    assert!(err.contains("must be at least 2.000e-5 s"), "{err}");
    assert!(err.contains("below the default (2.000e-3 s)"), "{err}");
}

/// `--long-steps 1` takes regular steps throughout: the same angles as the
/// default's long steps over the fall to 0.001°, the speed issue's tolerance
/// (at 0.01° everywhere they are the same numbers on the examples), in more
/// steps, and the document says which it took. A tractor whose front axle
/// pivots takes regular steps whatever the factor, and says so. A factor
/// outside 1–64 is refused naming the flag.
#[test]
fn long_steps_can_be_turned_off_and_change_no_angle() {
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec!["tilt", file, "--side", "right", "--coarse", "1"];
        args.extend_from_slice(extra);
        json(&args)
    };
    let pivoting = example("reference_4wd.toml");
    let (default, regular) = (run(&pivoting, &[]), run(&pivoting, &["--long-steps", "1"]));
    assert!(default["long_step_factor"].is_null());
    assert_eq!(default, regular, "a pivoting axle's fall in regular steps");
    let f = example("fiat_666dt.toml");
    let (long, regular) = (run(&f, &[]), run(&f, &["--long-steps", "1"]));
    assert_eq!(long["long_step_factor"], 16.0);
    assert!(regular["long_step_factor"].is_null());
    let (a, b) = (&long["sides"]["right"], &regular["sides"]["right"]);
    assert!(b["overturn_deg"].is_f64(), "{b}");
    for key in ["lift_off_deg", "rear_lift_deg", "front_lift_deg", "overturn_deg"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x - y).abs() < 1e-3, "{key}: {x} against {y}");
    }
    assert!(a["steps"].as_u64().unwrap() < b["steps"].as_u64().unwrap());
    let out = run_refused(&f);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--long-steps") && err.contains("0.5") && err.contains("between 1 and 64"),
        "{err}"
    );
}

fn run_refused(f: &str) -> std::process::Output {
    run(&["tilt", f, "--long-steps", "0.5"])
}
