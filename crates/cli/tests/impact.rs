//! The `overturn impact` subcommand on the real binary and the example files.

use std::process::Command;

fn example(name: &str) -> String {
    overturn_testkit::example_path(name).display().to_string()
}

fn overturn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = overturn(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

#[test]
fn bank_preset_json_has_the_figures_and_the_impulse_model() {
    let t = example("reference_4wd.toml");
    let v = json(&[
        "impact",
        &t,
        "--scenario",
        "bank",
        "--compare-impulse",
        "--format",
        "json",
    ]);
    assert_eq!(v["schema"], "overturn.impact.v1");
    for k in [
        "rops_energy_j",
        "rops_peak_deflection_m",
        "half_rolls",
        "stops_after_first_rops_impact",
        "energy_balance_error_fraction",
    ] {
        assert!(!v[k].is_null(), "{k} is null");
    }
    // The impulse model has no ROPS deflection (checked below) and no answer
    // to "stops after the first ROPS impact" where the ROPS is never hit.
    let imp = &v["impulse_model"];
    for k in ["rops_energy_j", "energy_balance_error_fraction"] {
        assert!(imp[k].as_f64().unwrap() >= 0.0, "impulse_model.{k} = {}", imp[k]);
    }
    assert!(
        imp["half_rolls"].is_u64(),
        "impulse_model.half_rolls = {}",
        imp["half_rolls"]
    );
    let stops = imp
        .get("stops_after_first_rops_impact")
        .expect("impulse_model.stops_after_first_rops_impact");
    assert_eq!(
        stops.is_null(),
        imp["rops_energy_j"].as_f64() == Some(0.0),
        "impulse_model.stops_after_first_rops_impact = {stops} with rops_energy_j = {}",
        imp["rops_energy_j"]
    );
    assert!(stops.is_null() || stops.is_boolean(), "{stops}");
    // OECD Code 4 side-load energy of a 4720 kg tractor: 1.75 · 4720 J.
    assert!((v["oecd_side_load_energy_j"].as_f64().unwrap() - 8260.0).abs() < 1e-9);
    // docs/methods.md §10: energy balance error below 1 % of the energy absorbed.
    assert!(v["energy_balance_error_fraction"].as_f64().unwrap() < 0.01);
    assert!(v["impulse_model"]["rops_peak_deflection_m"].is_null());
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 12);
    assert!(points
        .iter()
        .any(|p| p["kind"] == "rops" && p["energy_total_j"].as_f64().unwrap() > 0.0));
    assert!(v["defaults"]
        .as_array()
        .unwrap()
        .iter()
        .any(|d| d.as_str().unwrap().contains("rops_height_m")));
}

#[test]
fn scenario_file_text_and_out_directory() {
    let dir = overturn_testkit::TempDir::new("impact");
    let out = overturn(&[
        "impact",
        &example("reference_4wd_rops.toml"),
        "--scenario",
        &example("impact_bank_2m_vertical.toml"),
        "--compare-impulse",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    for s in [
        "ROPS energy",
        "OECD/ISO test",
        "energy balance",
        "impulse model",
        "rops-top-right",
    ] {
        assert!(text.contains(s), "`{s}` missing from\n{text}");
    }
    // The tractor file gives the ROPS: its geometry is not reported as a default.
    assert!(!text.contains("rops_height_m not given"), "{text}");
    for f in [
        "time_series.csv",
        "points.csv",
        "roll.svg",
        "energy.svg",
        "contact_forces.svg",
        "rops_force_deflection.svg",
        "filmstrip.svg",
        "animation.html",
        "impulse_time_series.csv",
        "impulse_impacts.csv",
    ] {
        let p = dir.join("impact").join(f);
        let body = std::fs::read_to_string(&p).unwrap_or_else(|_| panic!("{} not written", p.display()));
        assert!(!body.is_empty(), "{f} is empty");
    }
    let csv = std::fs::read_to_string(dir.join("impact/time_series.csv")).unwrap();
    assert!(csv.starts_with("time_s,cog_x_m,cog_z_m,roll_deg,"));
}

#[test]
fn slope_preset_rolls_several_times() {
    let v = json(&[
        "impact",
        &example("reference_4wd.toml"),
        "--scenario",
        "slope",
        "--format",
        "json",
    ]);
    assert!(v["half_rolls"].as_u64().unwrap() >= 2, "{}", v["half_rolls"]);
    assert_eq!(v["stops_after_first_rops_impact"], false);
}

#[test]
fn bad_input_exits_with_2_and_names_the_key() {
    let t = example("reference_4wd.toml");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // The flag the user typed, with the scenario file's range for the key it sets.
        (
            vec!["impact", &t, "--bank-height", "-2"],
            "`--bank-height` = -2: must lie between 0.05 and 50 m",
        ),
        (
            vec!["impact", &t, "--face-angle", "95"],
            "`--face-angle` = 95: must lie between 0 and 80 deg",
        ),
        (
            vec!["impact", &t, "--scenario", "slope", "--bank-height", "3"],
            "apply to --scenario bank",
        ),
        (vec!["impact", &t, "--soil", "mud"], "--soil"),
        (vec!["impact", &t, "--step-after", "0.5"], "`--step-after` = 0.5"),
        (
            vec!["impact", &t, "--scenario", "no_such_file.toml"],
            "no_such_file.toml",
        ),
        // Restitution belongs to the impulse model: without it the option would do nothing.
        (vec!["impact", &t, "--restitution", "0.3"], "--compare-impulse"),
    ];
    for (args, needle) in cases {
        let out = overturn(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
    }
    // A scenario file with an unknown key.
    let dir = overturn_testkit::TempDir::new("impact-bad");
    let f = dir.join("bad.toml");
    std::fs::write(
        &f,
        "schema = \"overturn.impact-scenario.v1\"\n[terrain]\nkind = \"bank\"\nbank_hieght_m = 3.0\n",
    )
    .unwrap();
    let out = overturn(&["impact", &t, "--scenario", f.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bank_hieght_m") && err.contains("unknown key"), "{err}");
}
