//! The real binary on tractors unlike the examples: regressions found by
//! running every subcommand on many generated tractor files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn example_text(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name)).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("overturn-robustness-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `text` as a tractor file in a fresh directory and returns its path.
fn tractor_file(name: &str, text: &str) -> String {
    let p = temp_dir(name).join("tractor.toml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let mut a: Vec<&str> = args.to_vec();
    a.extend(["--format", "json"]);
    let out = run(&a);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e})"))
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
