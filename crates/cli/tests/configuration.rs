//! Configurations on the command line: every command takes one in place of a
//! tractor file, `--position`, `overturn ballast`, and the bad inputs (exit 2).

mod common;
use common::*;

fn stderr(args: &[&str]) -> (i32, String) {
    let out = run(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_configuration_runs_where_a_tractor_does() {
    let conf = example("reference_4wd_mower.toml");
    let c = json(&["check", &conf, "--position", "mower=transport"]);
    assert_eq!(c["mass_kg"], 5320.0);
    let a: Vec<String> = serde_json::from_value(c["assumptions"].clone()).unwrap();
    assert!(a
        .iter()
        .any(|s| s.contains("configuration \"Reference 4WD with a 600 kg mower\"")));
    assert!(a
        .iter()
        .any(|s| s.contains("load \"mower\"") && s.contains("position transport")));
    for args in [
        vec![
            "static",
            conf.as_str(),
            "--position",
            "transport",
            "--heading-step",
            "30",
        ],
        vec!["turn", conf.as_str(), "--radius", "5"],
        vec!["backward", conf.as_str(), "--position", "work"],
    ] {
        let d = json(&args);
        let a = d["assumptions"].as_array().map(|v| v.len()).unwrap_or(0);
        assert!(a > 0 || d.to_string().contains("mower"), "{args:?}");
    }
}

#[test]
fn ballast_reports_every_combination() {
    let d = json(&["ballast", &example("reference_4wd_front_loader.toml")]);
    assert_eq!(d["schema"], "overturn.ballast.v1");
    let c = d["combinations"].as_array().unwrap();
    assert_eq!(c.len(), 2);
    assert_eq!(c[0]["positions"]["front loader"], "lowered");
    assert_eq!(c[1]["positions"]["front loader"], "raised");
    assert!(
        c[1]["stability"]["falling_angle_right_deg"].as_f64() < c[0]["stability"]["falling_angle_right_deg"].as_f64()
    );
    // The worked example of docs/methods.md §12 (hand arithmetic there; 0.05 kg: the
    // hand values are rounded to 0.01 kg).
    let d = json(&["ballast", &example("reference_4wd_sprayer.toml")]);
    let c = &d["combinations"][0];
    let close = |v: &serde_json::Value, x: f64| (v.as_f64().unwrap() - x).abs() < 0.05;
    assert!(
        close(&c["rules"]["front_ballast_min_manual_kg"], 264.25),
        "{}",
        c["rules"]
    );
    assert!(
        close(&c["rules"]["rear_ballast_min_manual_kg"], -211.89),
        "{}",
        c["rules"]
    );
    assert!(close(&c["front_axle"]["load_kg"], 1411.13), "{}", c["front_axle"]);
    assert!(close(&c["rear_axle"]["load_kg"], 6108.87), "{}", c["rear_axle"]);
    assert_eq!(c["over_permissible_total"], true);
    assert_eq!(c["rear_axle"]["over_tyre_capacity"], true);
}

/// A configuration file on the reference 4WD with `loads` (TOML `[[load]]` entries).
fn reference_configuration(dir: &std::path::Path, name: &str, loads: &str) -> String {
    let tractor = example("reference_4wd.toml").replace('\\', "/");
    let text = format!("schema = \"overturn.configuration.v1\"\nname = \"{name}\"\ntractor = \"{tractor}\"\n{loads}");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn load(name: &str, kind: &str, mass: f64, x: f64) -> String {
    format!(
        "[[load]]\nname = \"{name}\"\nkind = \"{kind}\"\nmass_kg = {mass:?}\ncarried_by = \"rear_body\"\ncog_m = [{x:?}, 0.0, 0.8]\n"
    )
}

/// `overturn ballast CONF`'s text, which must hold every one of `texts`.
fn ballast_text(conf: &str, texts: &[&str]) -> String {
    let out = run(&["ballast", conf]);
    assert!(out.status.success(), "{conf}");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    for t in texts {
        assert!(text.contains(t), "no {t:?} in {text}");
    }
    text
}

/// A minimum ballast of zero or below is no ballast, and a tractor that tips
/// over an axle standing is told so with what the other end's rule asks for.
/// A 6 t implement 2.5 m behind the rear axle tipped the 4WD backwards and
/// printed "minimum rear ballast -280.2 kg"; a front weight hung 0.5 m
/// behind the rear axle, under a 3 t implement, printed "NOT MET; minimum
/// front ballast -4091.2 kg ..., add 0.0 kg" (no mass there loads the front axle).
#[test]
fn ballast_prints_no_negative_mass_and_says_why_a_tractor_cannot_stand() {
    let dir = temp_dir("ballast-cannot-stand");
    let heavy = reference_configuration(&dir, "heavy", &load("plough", "rear_implement", 6000.0, -2.5));
    let misplaced = reference_configuration(
        &dir,
        "misplaced",
        &(load("plough", "rear_implement", 3000.0, -1.5) + &load("weight", "front_ballast", 200.0, -0.5)),
    );
    for (conf, tips, front, rear, texts) in [
        (
            &heavy,
            "backwards",
            "needed",
            "none_needed",
            vec![
                "no rear ballast needed",
                "it tips over backwards: the CoG lies 0.968 m behind the rear axle",
                "the front rule asks for 3848.3 kg more front ballast at a = 0.960 m",
            ],
        ),
        (
            &misplaced,
            "backwards",
            "impossible",
            "none_needed",
            vec![
                "NOT MET; no front ballast at a = -2.800 m can meet the rule: that position lies at or behind the rear axle",
                "it tips over backwards: the rear body's CoG",
                "no front ballast at a = -2.800 m can put load back on the front axle",
            ],
        ),
    ] {
        let text = ballast_text(conf, &texts);
        assert!(!text.contains("ballast -"), "{text}");
        let d = json(&["ballast", conf]);
        let c = &d["combinations"][0];
        assert_eq!(c["tips_over"], tips, "{c}");
        assert_eq!(c["rules"]["front_ballast_need"], front, "{c}");
        assert_eq!(c["rules"]["rear_ballast_need"], rear, "{c}");
        assert!(c["stability"].is_null());
        let why = c["not_standing"].as_str().unwrap();
        assert!(why.starts_with(&format!("it tips over {tips}")), "{why}");
    }
    // The worked example stands: nothing tips, and its needs are the formulas'.
    let d = json(&["ballast", &example("reference_4wd_sprayer.toml")]);
    let c = &d["combinations"][0];
    assert!(c["tips_over"].is_null(), "{c}");
    assert_eq!(c["rules"]["front_ballast_need"], "needed");
    assert_eq!(c["rules"]["rear_ballast_need"], "none_needed");
}

/// An axle that a combination lifts is not "ok": a 6 t implement 2.5 m
/// behind the 4WD printed "front axle -4510.6 kg (-95.6 % of T_L);
/// permissible 3500 kg: ok; tyres 3400 kg: ok", a 10 t loader ahead of the
/// front axle "rear axle -1856.3 kg ...: ok". A load beside the wheels is
/// told which way the CoG lies and what to change (the message named the
/// tractor file's `front_axle.mass_kg` and `cog_m`, which the user did not set).
#[test]
fn ballast_says_a_lifted_axle_is_lifted_and_what_moves_a_side_load_back() {
    let dir = temp_dir("ballast-lifted");
    let heavy = reference_configuration(&dir, "heavy", &load("plough", "rear_implement", 6000.0, -2.5));
    let loader = reference_configuration(&dir, "loader", &load("loader", "front_implement", 10000.0, 3.35));
    // The whole CoG ahead of the rear axle, the rear body's behind it: the
    // rear body tips on its pivot and lifts the front axle's 11.1 kg.
    let misplaced = reference_configuration(
        &dir,
        "misplaced",
        &(load("plough", "rear_implement", 3000.0, -1.5) + &load("weight", "front_ballast", 200.0, -0.5)),
    );
    let side = reference_configuration(
        &dir,
        "side",
        &load("mower", "rear_implement", 8000.0, 1.0).replace("[1.0, 0.0, 0.8]", "[1.0, 1.15, 0.8]"),
    );
    for (conf, texts) in [
        (
            &heavy,
            vec![
                "front axle -4510.6 kg (-95.6 % of T_L): LIFTED, it tips over backwards (permissible 3500 kg, tyres 3400 kg)\n",
                "rear  axle 15230.6 kg (322.7 % of T_L); permissible 5500 kg: EXCEEDED",
            ],
        ),
        (
            &misplaced,
            vec!["front axle 11.1 kg (0.2 % of T_L): LIFTED, it tips over backwards (permissible 3500 kg, tyres 3400 kg)\n"],
        ),
        (
            &loader,
            vec![
                "front axle 16576.3 kg (351.2 % of T_L); permissible 3500 kg: EXCEEDED",
                "rear  axle -1856.3 kg (-39.3 % of T_L): LIFTED, it tips over forwards (permissible 5500 kg, tyres 5600 kg)\n",
                "the loads put the rear body's CoG 0.1156 m ahead of the triangle",
                "move a load back (a smaller cog_m x)",
            ],
        ),
        (
            &side,
            vec![
                "front axle 5489.4 kg (116.3 % of T_L); permissible 3500 kg: EXCEEDED",
                "cannot stand on level ground: `load` = mower",
                "the loads put the rear body's CoG 0.1780 m to the left of the triangle of the rear contacts and the front axle's pivot",
                "move a load nearer the centreline (its cog_m's y nearer 0), or lighten it (mass_kg)",
            ],
        ),
    ] {
        let text = ballast_text(conf, &texts);
        assert!(!text.contains("front_axle.mass_kg"), "{text}");
    }
}

#[test]
fn bad_configurations_exit_2_naming_the_key() {
    let dir = temp_dir("configuration");
    let missing = dir.join("missing.toml");
    std::fs::write(
        &missing,
        "schema = \"overturn.configuration.v1\"\nname = \"x\"\ntractor = \"no_such_tractor.toml\"\n",
    )
    .unwrap();
    let (code, e) = stderr(&["static", missing.to_str().unwrap()]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("`tractor`") && e.contains("no_such_tractor.toml") && e.contains("does not exist"),
        "{e}"
    );

    let conf = example("reference_4wd_mower.toml");
    let (code, e) = stderr(&["static", &conf, "--position", "mower=flying"]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("`--position`") && e.contains("mower=flying") && e.contains("transport, work"),
        "{e}"
    );

    let negative = dir.join("negative.toml");
    let text = std::fs::read_to_string(&conf)
        .unwrap()
        .replace("mass_kg = 600.0", "mass_kg = -600.0")
        .replace("reference_4wd.toml", &example("reference_4wd.toml").replace('\\', "/"));
    std::fs::write(&negative, text).unwrap();
    let (code, e) = stderr(&["ballast", negative.to_str().unwrap()]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("load[0].mass_kg") && e.contains("-600") && e.contains("negative"),
        "{e}"
    );

    let heavy = dir.join("heavy.toml");
    let text = std::fs::read_to_string(&conf)
        .unwrap()
        .replace("mass_kg = 600.0", "mass_kg = 600.0\nsize_m = [1.0, 2.0, 1.0]")
        .replace("cog_m = [-1.1, 0.0, 0.6]", "cog_m = [-3.5, 0.0, 0.6]")
        .replace("reference_4wd.toml", &example("reference_4wd.toml").replace('\\', "/"));
    std::fs::write(&heavy, text).unwrap();
    let (code, e) = stderr(&["check", heavy.to_str().unwrap()]);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("load[0].cog_m") && e.contains("own size"), "{e}");
}

#[test]
fn a_study_varies_a_loads_mass_and_position_like_any_key() {
    let dir = temp_dir("configuration-study");
    let loader = "\n[[load]]\nname = \"front loader\"\nkind = \"front_implement\"\nmass_kg = 1000.0\ncarried_by = \"rear_body\"\ncog_m = [3.1, 0.0, 0.8]\npositions = { lowered = [3.1, 0.0, 0.8], raised = [2.9, 0.0, 2.8] }\nsize_m = [1.6, 2.2, 1.2]\nposition = \"lowered\"\n";
    let tractor = dir.join("loader.toml");
    std::fs::write(
        &tractor,
        format!("{}{loader}", overturn_testkit::example_text("reference_4wd.toml")),
    )
    .unwrap();
    let study = dir.join("loader_study.toml");
    std::fs::write(
        &study,
        "schema = \"overturn.study.v1\"\nname = \"loader\"\ntractor = \"loader.toml\"\nanalysis = \"static\"\noptions = { heading_step_deg = 30.0 }\n\
         [[vary]]\nkey = \"tractor:load[0].position\"\nvalues = [\"lowered\", \"raised\"]\n\
         [[vary]]\nkey = \"tractor:load[0].mass_kg\"\nvalues = [500.0, 1000.0]\n\
         [[output]]\nname = \"falling_right_deg\"\npath = \"sides.right.general.overturn_deg\"\n",
    )
    .unwrap();
    let out = dir.join("out");
    let r = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(out.join("cases.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let angle = |pos: &str, mass: &str| -> f64 {
        let r = rows
            .iter()
            .find(|r| r[1] == pos && r[2] == mass)
            .unwrap_or_else(|| panic!("{csv}"));
        r[3].parse().unwrap()
    };
    // Each case equals the command on the same file with that position and mass.
    let direct = json(&[
        "static",
        tractor.to_str().unwrap(),
        "--position",
        "raised",
        "--heading-step",
        "30",
    ]);
    assert_eq!(
        angle("raised", "1000"),
        direct["sides"]["right"]["general"]["overturn_deg"].as_f64().unwrap()
    );
    assert!(angle("raised", "1000") < angle("raised", "500"));
    assert!(angle("raised", "500") < angle("lowered", "500"));
}
