//! Helpers shared by the command-line tests: the example files and the real binary.
#![allow(dead_code)] // each test file uses its own subset

use std::path::PathBuf;
use std::process::{Command, Output};

/// The repository's `examples/` folder.
pub fn examples() -> PathBuf {
    overturn_testkit::examples_dir()
}

/// Path of an example file, as an argument.
pub fn example(name: &str) -> String {
    overturn_testkit::example_path(name).to_str().unwrap().to_string()
}

/// Exit code 2 and a message that contains every one of `needles`; the message.
pub fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: no {n:?} in {err}");
    }
    err
}

/// Run the `overturn` binary.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_overturn"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Run with `--format json`; the run must succeed and print JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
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

pub use overturn_testkit::TempDir;

/// The rigid box that its own tyres tip over on level ground
/// (`overturn_testkit::TIPPING_BOX_COG`), written into `dir`.
pub fn tipping_box(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("tipping_box.toml");
    std::fs::write(
        &path,
        overturn_testkit::rigid_box_with_cog(overturn_testkit::TIPPING_BOX_COG),
    )
    .unwrap();
    path
}

/// A fresh temporary folder for one test, removed when the returned guard is
/// dropped (see [`TempDir`]).
pub fn temp_dir(name: &str) -> TempDir {
    TempDir::new(name)
}

/// A 3 t rubber-tracked crawler with its CoG on its turning centre: it turns
/// on the spot, slowly at the miniature test's track speeds.
pub const CRAWLER: &str = "schema = \"overturn.tractor.v1\"\nname = \"crawler\"\nkind = \"tracked\"\n\
     [mass]\ntotal_kg = 3000.0\ncog_m = [1.0, 0.0, 0.7]\n\
     [envelope]\nlength_m = 3.0\nwidth_m = 1.8\nheight_m = 2.2\n\
     [tracks]\ngauge_m = 1.4\ncontact_length_m = 2.0\nshoe_width_m = 0.35\nsprocket_height_m = 0.4\nidler_height_m = 0.4\n";
