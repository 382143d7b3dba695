//! The real binary on every example file and on broken files (issue: statics).

mod common;
use common::*;

use std::path::PathBuf;

fn tractor_examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(examples())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| std::fs::read_to_string(p).unwrap().contains("overturn.tractor.v1"))
        .collect();
    v.sort();
    assert!(v.len() >= 7, "expected the example tractors, found {v:?}");
    v
}

#[test]
fn every_example_passes_every_static_analysis() {
    for p in tractor_examples() {
        let f = p.to_str().unwrap();
        let c = json(&["check", f]);
        assert_eq!(c["schema"], "overturn.check.v1");
        assert!(c["mass_kg"].as_f64().unwrap() > 0.0);
        assert_eq!(c["cog_m"].as_array().unwrap().len(), 3);
        assert!(c["front_axle_load_fraction"].is_number());
        // The two miniatures say they are scale models (`[scale_model]`), the rest full size.
        let scale = match p.file_name().unwrap().to_str().unwrap() {
            "tracked_miniature_1to11.toml" => Some(11.0),
            "daeho_rt135_1to20.toml" => Some(20.0),
            _ => None,
        };
        assert_eq!(c["model_scale"].as_f64(), scale, "{f}");

        let s = json(&["static", f]);
        assert_eq!(s["schema"], "overturn.static.v1");
        for side in ["right", "left"] {
            let g = &s["sides"][side]["general"];
            assert!(g["overturn_deg"].as_f64().unwrap() > 0.0, "{f} {side}");
            assert!(
                g["rear_lift_deg"].as_f64().unwrap() > 0.0,
                "{f} {side}: {}",
                g["rear_lift_deg"]
            );
        }
        let pivot = c["rear_body"].is_object();
        if pivot {
            for side in ["right", "left"] {
                assert!(s["sides"][side]["classical"]["rear_lift_deg"].is_number(), "{f}");
                assert!(s["sides"][side]["classical"]["front_lift_deg"].is_number(), "{f}");
            }
        }
        let h = s["by_heading"].as_array().unwrap();
        assert_eq!(h.len(), 360);
        assert!(h[90]["heading_deg"].as_f64().unwrap() == 90.0 && h[90]["critical_slope_deg"].is_number());
        assert!(s["longitudinal"]["facing_uphill_deg"].is_number());
        assert!(s["longitudinal"]["facing_downhill_deg"].is_number());

        let t = json(&["turn", f, "--radius", "5"]);
        assert_eq!(t["schema"], "overturn.turn.v1");
        for d in ["left", "right"] {
            assert!(t["directions"][d]["critical_lateral_accel_m_s2"].as_f64().unwrap() > 0.0);
            assert!(t["directions"][d]["critical_speed_m_s"].as_f64().unwrap() > 0.0);
        }
        let b = json(&["backward", f, "--slope", "10", "--pitch", "5"]);
        assert_eq!(b["schema"], "overturn.backward.v1");
        assert!(b["critical_pitch_rate_rad_s"].as_f64().unwrap() >= 0.0);
        let sc = json(&["scale", f, "--scale", "10"]);
        assert_eq!(sc["schema"], "overturn.scale.v1");
    }
}

#[test]
fn cog_from_example_weighings() {
    let d = json(&[
        "cog",
        examples().join("weighing_tracked_miniature.toml").to_str().unwrap(),
    ]);
    assert_eq!(d["schema"], "overturn.cog.v1");
    let c = d["cog_m"].as_array().unwrap();
    // 0.05 mm: the readings are given to 0.1 mN and 1 µm.
    assert!((c[0].as_f64().unwrap() - 0.1904).abs() < 5e-5);
    assert!((c[2].as_f64().unwrap() - 0.102).abs() < 5e-5);
    assert!(d["cog_uncertainty_m"]
        .as_array()
        .unwrap()
        .iter()
        .all(|u| u.as_f64().unwrap() > 0.0));
}

#[test]
fn out_dir_gets_csv_and_svg() {
    let dir = temp_dir("static");
    let f = examples().join("reference_4wd.toml");
    let out = run(&["static", f.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    for name in [
        "contact_forces_right.csv",
        "contact_forces_left.svg",
        "critical_slope_by_heading.csv",
        "critical_slope_polar.svg",
    ] {
        let p = dir.join("static").join(name);
        let text = std::fs::read_to_string(&p).unwrap_or_else(|_| panic!("{} missing", p.display()));
        assert!(!text.is_empty());
    }
    let csv = std::fs::read_to_string(dir.join("static/contact_forces_right.csv")).unwrap();
    assert!(csv.starts_with("slope_deg,rear_right_normal_n,"), "{}", &csv[..60]);
    let out = run(&["turn", f.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(dir.join("turn/critical_speed.svg").exists());
    let out = run(&["backward", f.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(dir.join("backward/critical_pitch_rate.csv").exists());
    // No temporary files are left behind.
    for e in std::fs::read_dir(dir.join("static")).unwrap() {
        assert!(!e.unwrap().file_name().to_string_lossy().ends_with(".tmp"));
    }
}

#[test]
fn json_keys_for_other_tools() {
    let f = examples().join("reference_4wd.toml");
    let f = f.to_str().unwrap();
    let s = json(&["static", f]);
    let r = &s["sides"]["right"];
    // Classical rear lift = general rear lift where their assumptions coincide (front CoG at the pivot x).
    assert!(
        (r["classical"]["rear_lift_deg"].as_f64().unwrap() - r["general"]["rear_lift_deg"].as_f64().unwrap()).abs()
            < 1e-6
    );
    let b = json(&["backward", f, "--slope", "5", "--pitch", "0"]);
    assert!(b["critical_pitch_rate_rad_s"].as_f64().unwrap() > 0.0);
}

/// Past the balance slope the critical pitch rate is 0 because the body is
/// already over the rear axle: the text says so instead of leaving a bare 0.
#[test]
fn backward_past_the_balance_slope_says_it_is_already_over() {
    let f = example("reference_4wd.toml");
    let balance = json(&["backward", &f])["balance_slope_deg"].as_f64().unwrap();
    let text = |slope: f64| {
        let out = run(&["backward", &f, "--slope", &format!("{slope}")]);
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let past = text((balance + 1.0).round());
    assert!(
        past.contains("0.0000 rad/s") && past.contains("rolls over backwards without any pitch rate"),
        "{past}"
    );
    let before = text((balance - 1.0).round());
    assert!(!before.contains("without any pitch rate"), "{before}");
}

/// A broken tractor file: the text, and fragments its error must contain.
fn broken_cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let base = std::fs::read_to_string(examples().join("reference_4wd.toml")).unwrap();
    vec![
        (
            "unknown key",
            base.replace("total_kg = 4720.0", "total_kg = 4720.0\ntotal_lb = 10400.0"),
            vec!["mass.total_lb", "unknown key"],
        ),
        (
            "wrong unit",
            base.replace("wheelbase_m = 2.30", "wheelbase_mm = 2300.0"),
            vec!["wheels.wheelbase_mm", "unknown key"],
        ),
        (
            "negative mass",
            base.replace("total_kg = 4720.0", "total_kg = -4720.0"),
            vec!["mass.total_kg", "-4720", "greater than zero"],
        ),
        (
            "zero length",
            base.replace("length_m = 4.08", "length_m = 0.0"),
            vec!["envelope.length_m", "greater than zero"],
        ),
        (
            "nan",
            base.replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [nan, 0.0, 0.95]"),
            vec!["mass.cog_m[0]", "finite"],
        ),
        (
            "inf",
            base.replace("pivot_height_m = 0.75", "pivot_height_m = inf"),
            vec!["front_axle.pivot_height_m", "finite"],
        ),
        (
            "cog outside envelope",
            base.replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [0.98, 0.0, 3.5]"),
            vec!["mass.cog_m", "inside the envelope"],
        ),
        (
            "cog outside support",
            base.replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [0.98, 1.0, 0.95]"),
            vec!["mass.cog_m", "support polygon"],
        ),
        (
            "heavy front axle",
            base.replace("mass_kg = 620.0", "mass_kg = 5000.0"),
            vec!["front_axle.mass_kg", "between 0.5 and 50 % of mass.total_kg"],
        ),
        (
            "missing block",
            base.replace("[envelope]", "[envelope_x]"),
            vec!["envelope"],
        ),
        (
            "missing wheels",
            base.split("[wheels]").next().unwrap().to_string() + "\n[measured]\n",
            vec!["`wheels`", "requires a [wheels] block"],
        ),
        (
            "wrong kind",
            base.replace("kind = \"wheeled\"", "kind = \"wheel\""),
            vec!["kind", "wheeled"],
        ),
        (
            "wrong schema",
            base.replace("overturn.tractor.v1", "overturn.tractor.v0"),
            vec!["schema", "overturn.tractor.v1"],
        ),
        (
            "wrong type",
            base.replace("total_kg = 4720.0", "total_kg = \"heavy\""),
            vec!["mass.total_kg"],
        ),
        (
            "bad stop",
            base.replace("oscillation_limit_deg = 10.0", "oscillation_limit_deg = 75.0"),
            vec!["front_axle.oscillation_limit_deg", "75", "between 0 and 45"],
        ),
        (
            "bad inertia",
            base.replace("[2400.0, 6900.0, 6300.0]", "[100.0, 6900.0, 6300.0]"),
            vec!["mass.inertia_kg_m2", "triangle inequality"],
        ),
        ("not toml", "this is not = = toml".to_string(), vec!["line 1"]),
    ]
}

#[test]
fn broken_files_give_a_message_and_exit_code_2() {
    let dir = temp_dir("broken");
    for (name, text, fragments) in broken_cases() {
        let p = dir.join(format!("{}.toml", name.replace(' ', "_")));
        std::fs::write(&p, text).unwrap();
        for cmd in ["check", "static"] {
            let out = run(&[cmd, p.to_str().unwrap()]);
            assert_eq!(out.status.code(), Some(2), "{name}: exit code");
            let err = String::from_utf8_lossy(&out.stderr);
            for frag in &fragments {
                assert!(err.contains(frag), "{name}: `{frag}` not in\n{err}");
            }
            assert!(!err.contains("panicked"), "{name}: panic\n{err}");
            assert!(out.stdout.is_empty(), "{name}: nothing on stdout");
        }
    }
    // Missing file, bad options.
    let out = run(&["static", dir.join("nope.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let ex = examples().join("reference_4wd.toml");
    for args in [
        vec!["static", ex.to_str().unwrap(), "--heading-step", "0"],
        vec!["turn", ex.to_str().unwrap(), "--radius", "-3"],
        vec!["scale", ex.to_str().unwrap(), "--scale", "0"],
        vec!["scale", ex.to_str().unwrap(), "--scale", "10", "--material", "cheese"],
        vec![
            "static",
            "--compliance",
            examples().join("fiat_666dt.toml").to_str().unwrap(),
        ],
        vec!["static", ex.to_str().unwrap(), "--heading-step", "1e-7"],
        vec!["static", ex.to_str().unwrap(), "--curve-step", "1e-9"],
        vec!["turn", ex.to_str().unwrap(), "--slope", "10", "--heading", "nan"],
        vec!["turn", ex.to_str().unwrap(), "--radii", "1", "inf"],
        vec!["scale", ex.to_str().unwrap(), "--scale", "1e-120"],
        vec!["scale", ex.to_str().unwrap(), "--scale", "10", "--model-mass-kg", "5"],
        vec![
            "scale",
            ex.to_str().unwrap(),
            "--scale",
            "10",
            "--measured",
            ex.to_str().unwrap(),
        ],
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

/// A tractor that its own tyres tip over on level ground (the rigid box with
/// its CoG 1 cm inside its left wheels, 1.8 m high): with compliance its
/// falling angle to the left is 0 and the text says why, in both the
/// compliant run and the rigid run's compliant line (it gave the rigid
/// 0.32° under "with tyre compliance").
#[test]
fn a_tractor_its_tyres_tip_over_is_told_so() {
    let dir = temp_dir("static-tips-on-level");
    let path = tipping_box(&dir);
    let p = path.to_str().unwrap();
    let doc = json(&["static", p, "--compliance"]);
    assert_eq!(doc["sides"]["left"]["general"]["overturn_deg"], 0.0);
    for args in [vec!["static", p, "--compliance"], vec!["static", p]] {
        let out = run(&args);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("warning: on its compliant contacts the tractor does not stand on level ground")
                && text.contains("tips over to the left"),
            "{args:?}: {text}"
        );
    }
}
