//! `overturn study` through the real binary, and the analysis interface it
//! shares with the subcommands.

mod common;
use common::*;
use overturn_analysis::{Analysis, ScenarioText};
use std::path::{Path, PathBuf};

/// The JSON that `overturn_analysis::document` gives, printed as the commands print it,
/// or its error message.
fn library_result(a: Analysis, tractor: &str, scenario: Option<&str>, options: &str) -> Result<String, String> {
    let path = overturn_testkit::example_path(tractor);
    let t =
        overturn_model::Tractor::from_toml_str(&overturn_testkit::example_text(tractor), &path.display().to_string())
            .unwrap();
    let text = scenario.map(overturn_testkit::example_text);
    let name = scenario.map(example).unwrap_or_default();
    let s = text.as_deref().map(|text| ScenarioText { text, name: &name });
    let options: toml::Table = toml::from_str(options).unwrap();
    overturn_analysis::document(a, &t, s, &options)
        .map(|v| serde_json::to_string_pretty(&v).unwrap() + "\n")
        .map_err(|e| format!("{e:#}"))
}

fn library_json(a: Analysis, tractor: &str, scenario: Option<&str>, options: &str) -> String {
    library_result(a, tractor, scenario, options).unwrap_or_else(|e| panic!("{tractor}: {e}"))
}

fn command_json(args: &[&str]) -> String {
    command_result(args).unwrap_or_else(|e| panic!("{args:?}: {e}"))
}

/// The command's JSON, or its error message (exit 2).
fn command_result(args: &[&str]) -> Result<String, String> {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    let out = run(&a);
    if out.status.success() {
        Ok(String::from_utf8(out.stdout).unwrap())
    } else {
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

const TRACTORS: [&str; 8] = [
    "rigid_box.toml",
    "reference_4wd.toml",
    "reference_4wd_rops.toml",
    "narrow_track_4wd.toml",
    "daeho_rt135.toml",
    "daeho_rt135_1to20.toml",
    "fiat_666dt.toml",
    "tracked_miniature_1to11.toml",
];

/// Every analysis's library document is the command's JSON, byte for byte:
/// the quasi-static ones on every example tractor, the simulations on a
/// wheeled and a tracked one (tilt and drive with coarse settings), and
/// handling and impact on every scenario example.
#[test]
fn library_documents_are_the_commands_json() {
    for t in TRACTORS {
        let f = example(t);
        let cases: [(Analysis, &str, Vec<&str>); 5] = [
            (Analysis::Static, "", vec!["static", &f]),
            (
                Analysis::Static,
                "compliance = true",
                vec!["static", &f, "--compliance"],
            ),
            (Analysis::Turn, "radius_m = 5.0", vec!["turn", &f, "--radius", "5"]),
            (
                Analysis::Backward,
                "slope_deg = 10.0\npitch_deg = 5.0",
                vec!["backward", &f, "--slope", "10", "--pitch", "5"],
            ),
            (Analysis::Scale, "scale = 10.0", vec!["scale", &f, "--scale", "10"]),
        ];
        for (a, options, args) in cases {
            // A tractor the analysis refuses (compliance without stiffness) fails alike.
            match (library_result(a, t, None, options), command_result(&args)) {
                (Ok(lib), Ok(cmd)) => assert_eq!(lib, cmd, "{args:?}"),
                (Err(lib), Err(cmd)) => assert!(cmd.contains(&lib), "{args:?}: {lib} / {cmd}"),
                (lib, cmd) => panic!("{args:?}: library {lib:?}, command {cmd:?}"),
            }
        }
    }
    for t in ["reference_4wd.toml", "tracked_miniature_1to11.toml"] {
        let f = example(t);
        assert_eq!(
            library_json(Analysis::Tilt, t, None, "increment_deg = 0.5\ncoarse_deg = 2.0"),
            command_json(&["tilt", &f, "--increment", "0.5", "--coarse", "2"]),
            "tilt {t}"
        );
        assert_eq!(
            library_json(
                Analysis::Drive,
                t,
                None,
                "test = \"min-turning-radius\"\nduration_s = 3.0"
            ),
            command_json(&["drive", &f, "--test", "min-turning-radius", "--duration", "3"]),
            "drive {t}"
        );
    }
    let t = "reference_4wd.toml";
    for s in [
        "handling_j_turn.toml",
        "handling_braking_in_turn.toml",
        "handling_lane_change.toml",
        "handling_seed002_steering.toml",
    ] {
        assert_eq!(
            library_json(Analysis::Handling, t, Some(s), ""),
            command_json(&["handling", &example(t), "--scenario", &example(s)]),
            "{s}"
        );
    }
    assert_eq!(
        library_json(Analysis::Handling, t, None, "scenario = \"j-turn\""),
        command_json(&["handling", &example(t), "--scenario", "j-turn"]),
    );
    let t = "reference_4wd_rops.toml";
    for s in [
        "impact_bank_3m.toml",
        "impact_bank_2m_vertical.toml",
        "impact_hillside_rolls.toml",
    ] {
        assert_eq!(
            library_json(Analysis::Impact, t, Some(s), "compare_impulse = true"),
            command_json(&["impact", &example(t), "--scenario", &example(s), "--compare-impulse"]),
            "{s}"
        );
    }
    assert_eq!(
        library_json(Analysis::Impact, t, None, "bank_height_m = 2.0\nsoil = \"soft\""),
        command_json(&["impact", &example(t), "--bank-height", "2", "--soil", "soft"]),
    );
}

#[test]
fn unknown_options_are_refused_with_the_valid_keys() {
    let t = overturn_testkit::example_tractor("rigid_box.toml");
    let options: toml::Table = toml::from_str("sid = \"right\"").unwrap();
    let e = overturn_analysis::document(Analysis::Tilt, &t, None, &options).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("sid") && m.contains("side") && m.contains("increment_deg"),
        "{m}"
    );
    let options: toml::Table = toml::from_str("radius_m = -1.0").unwrap();
    let m = overturn_analysis::document(Analysis::Turn, &t, None, &options)
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("radius_m") && m.contains("-1") && m.contains("positive"),
        "{m}"
    );
    // A mistyped value names its key and value (serde's message names neither).
    let options: toml::Table = toml::from_str("max_slope_deg = 80.0\nheading_step_deg = \"ten\"").unwrap();
    let m = overturn_analysis::document(Analysis::Static, &t, None, &options)
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("`heading_step_deg` = \"ten\"") && m.contains("expected f64"),
        "{m}"
    );
}

/// `cog_covariance_m2` is symmetric and its diagonal is the squared uncertainty.
#[test]
fn cog_covariance_matches_the_uncertainty() {
    for w in ["weighing_reference_4wd.toml", "weighing_tracked_miniature.toml"] {
        let d = json(&["cog", &example(w)]);
        let u: Vec<f64> = d["cog_uncertainty_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let c = &d["cog_covariance_m2"];
        for i in 0..3 {
            let cii = c[i][i].as_f64().unwrap();
            assert!(
                (cii - u[i] * u[i]).abs() <= 1e-12 * cii.max(1e-30),
                "{w}: {cii} vs {}",
                u[i] * u[i]
            );
            for j in 0..3 {
                assert_eq!(c[i][j], c[j][i], "{w}: symmetric");
            }
        }
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn study_text(body: &str) -> String {
    let tractor = example("rigid_box.toml");
    format!("schema = \"overturn.study.v1\"\nname = \"test\"\ntractor = {tractor:?}\nanalysis = \"static\"\n{body}")
}

fn run_ok(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines.map(|l| l.split(',').map(String::from).collect()).collect(),
    )
}

/// A grid over the CoG height of the rigid box: each row's falling angle is
/// atan((t/2)/h) with t = 1.6 m.
#[test]
fn cog_height_grid_gives_the_rigid_formula_row_by_row() {
    let dir = temp_dir("study-grid");
    let s = write(
        &dir,
        "grid.toml",
        &study_text(
            "options = { heading_step_deg = 30.0 }\n[[vary]]\nname = \"h_m\"\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.5, 1.4, 10]\n[[output]]\nname = \"right_deg\"\npath = \"sides.right.general.overturn_deg\"\n[[output]]\nname = \"left_deg\"\npath = \"sides.left.general.overturn_deg\"\n",
        ),
    );
    let out = dir.join("out");
    run_ok(&["study", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (header, rows) = read_csv(&out.join("cases.csv"));
    assert_eq!(
        header,
        [
            "case",
            "h_m (m)",
            "right_deg (deg)",
            "left_deg (deg)",
            "status",
            "message"
        ]
    );
    assert_eq!(rows.len(), 10);
    for r in &rows {
        let h: f64 = r[1].parse().unwrap();
        let expected = (0.8 / h).atan().to_degrees();
        for c in [2, 3] {
            let got: f64 = r[c].parse().unwrap();
            assert!((got - expected).abs() < 1e-9, "h = {h}: {got} vs {expected}");
        }
        assert_eq!(r[4], "ok");
    }
    for plot in ["right_deg-histogram.svg", "right_deg-vs-h_m.svg", "left_deg-vs-h_m.svg"] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(svg.starts_with("<?xml") && svg.ends_with("</svg>\n"), "{plot}");
        assert!(
            (plot.contains("-histogram") || svg.contains("h_m (m)")) && svg.contains("(deg)"),
            "{plot}: axes with units"
        );
    }
}

/// A two-parameter grid gets a heat map and lines per value of the other
/// input; a Monte Carlo study gets points and a tornado.
#[test]
fn plots_of_grids_and_samples() {
    let dir = temp_dir("study-plots");
    let s = write(
        &dir,
        "grid2.toml",
        &study_text(
            "options = { heading_step_deg = 30.0 }\n[[vary]]\nname = \"h_m\"\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.6, 1.2, 4]\n[[vary]]\nname = \"t_m\"\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.4, 1.6, 1.8]\n[[output]]\nname = \"right_deg\"\npath = \"sides.right.general.overturn_deg\"\nthresholds = { below = 45.0 }\n",
        ),
    );
    let out = dir.join("grid2");
    run_ok(&["study", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let heat = std::fs::read_to_string(out.join("right_deg-heatmap.svg")).unwrap();
    assert_eq!(heat.matches("<rect x=").count() - 50 - 2, 12, "one cell per grid point");
    let lines = std::fs::read_to_string(out.join("right_deg-vs-h_m.svg")).unwrap();
    assert_eq!(
        lines.matches("<path d=").count(),
        3 + 1,
        "one line per track, one threshold"
    );
    assert!(lines.contains("t_m = 1.4") && lines.contains("t_m = 1.8"));
    let hist = std::fs::read_to_string(out.join("right_deg-histogram.svg")).unwrap();
    assert!(hist.contains("P(&lt; 45) = "), "threshold in the legend");
    let mc = mc_study(&dir);
    let out = dir.join("mc");
    run_ok(&["study", mc.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let points = std::fs::read_to_string(out.join("right_deg-vs-h_m.svg")).unwrap();
    assert_eq!(
        points.matches("<circle").count(),
        2500 + 1,
        "a point per case and the legend's"
    );
    let tornado = std::fs::read_to_string(out.join("right_deg-sensitivity.svg")).unwrap();
    assert!(tornado.contains("SRC β (R² "), "{tornado}");
    // The rows' spill file of the later passes is gone, as is every temporary.
    let hidden: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
}

fn mc_study(dir: &Path) -> PathBuf {
    write(
        dir,
        "mc.toml",
        &study_text(
            "samples = 2500\nseed = 11\noptions = { heading_step_deg = 45.0 }\n[[vary]]\nname = \"h_m\"\nkey = \"tractor:mass.cog_m[2]\"\nnormal = { mean = 0.8, std = 0.02 }\n[[output]]\nname = \"right_deg\"\npath = \"sides.right.general.overturn_deg\"\nthresholds = { below = 44.0 }\n",
        ),
    )
}

const OUTPUTS: [&str; 6] = [
    "cases.csv",
    "cases.parquet",
    "summary.json",
    "right_deg-histogram.svg",
    "right_deg-vs-h_m.svg",
    "right_deg-sensitivity.svg",
];

fn same_outputs(a: &Path, b: &Path) {
    for f in OUTPUTS {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f}: {} and {} differ", a.display(), b.display());
    }
}

/// 1 and 2 threads, shards 0/2 + 1/2 merged, and a resume after losing a
/// chunk: the same bytes.
#[test]
fn threads_shards_and_resume_give_the_same_bytes() {
    let dir = temp_dir("study-same");
    let s = mc_study(&dir);
    let s = s.to_str().unwrap();
    let d = |n: &str| dir.join(n).to_str().unwrap().to_string();
    run_ok(&["study", s, "--out", &d("t1"), "--threads", "1", "--quiet"]);
    run_ok(&["study", s, "--out", &d("t2"), "--threads", "2", "--quiet"]);
    same_outputs(&dir.join("t1"), &dir.join("t2"));
    run_ok(&["study", s, "--out", &d("s0"), "--shard", "0/2", "--quiet"]);
    run_ok(&["study", s, "--out", &d("s1"), "--shard", "1/2", "--quiet"]);
    assert!(!dir.join("s0/cases.csv").exists(), "a shard alone writes no tables");
    assert!(!dir.join("s0/cases.parquet").exists(), "a shard alone writes no tables");
    run_ok(&["study", "merge", &d("s0"), &d("s1"), "--out", &d("merged")]);
    same_outputs(&dir.join("t1"), &dir.join("merged"));
    // A merge with a shard missing names the missing cases.
    let out = run(&["study", "merge", &d("s0"), "--out", &d("half")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
    // Kill + resume: a run that lost its middle chunk recomputes only that one.
    std::fs::remove_file(dir.join("t2/chunks/shard-0-of-1-chunk-00000001.bin")).unwrap();
    std::fs::remove_file(dir.join("t2/cases.csv")).unwrap();
    std::fs::remove_file(dir.join("t2/cases.parquet")).unwrap();
    let text = run_ok(&["study", s, "--out", &d("t2"), "--resume", "--quiet"]);
    assert!(text.contains("computed 1024 cases"), "{text}");
    same_outputs(&dir.join("t1"), &dir.join("t2"));
}

/// [`refused`], and never with a message that repeats itself.
fn refused_once(args: &[&str], needles: &[&str]) {
    let err = refused(args, needles);
    assert!(!err.contains("not a study chunk: not a study chunk"), "{err}");
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("chunks")).unwrap();
    std::fs::copy(from.join("study.json"), to.join("study.json")).unwrap();
    for e in std::fs::read_dir(from.join("chunks")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join("chunks").join(p.file_name().unwrap())).unwrap();
    }
}

/// A directory of two shard splits is refused at `--resume` and at the merge,
/// naming the splits; a directory given twice, a missing shard and a damaged
/// chunk are named, with what to do (each message was a bare case list or
/// "not a study chunk: not a study chunk"). Following the damaged chunk's
/// advice gives the unsharded run's bytes.
#[test]
fn merge_and_resume_name_splits_shards_and_damaged_chunks() {
    let dir = temp_dir("study-merge-messages");
    let s = mc_study(&dir);
    let s = s.to_str().unwrap();
    let d = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let chunk = |n: &str, shard: &str, o: u32| dir.join(n).join(format!("chunks/shard-{shard}-chunk-{o:08}.bin"));
    run_ok(&["study", s, "--out", &d("whole"), "--quiet"]);
    // An unsharded run killed after its first chunk, resumed as two shards.
    run_ok(&["study", s, "--out", &d("killed"), "--quiet"]);
    std::fs::remove_file(chunk("killed", "0-of-1", 1)).unwrap();
    for shard in ["0/2", "1/2"] {
        refused_once(
            &[
                "study",
                s,
                "--out",
                &d("killed"),
                "--shard",
                shard,
                "--resume",
                "--quiet",
            ],
            &[
                &format!(
                    "--out {}: holds chunks of the unsharded run, not of shard {shard}",
                    d("killed")
                ),
                "resume that run without `--shard`",
            ],
        );
    }
    assert!(!chunk("killed", "0-of-2", 0).exists(), "nothing ran");
    run_ok(&["study", s, "--out", &d("s0"), "--shard", "0/2", "--quiet"]);
    run_ok(&["study", s, "--out", &d("s1"), "--shard", "1/2", "--quiet"]);
    refused_once(
        &["study", s, "--out", &d("s0"), "--resume", "--quiet"],
        &[
            "holds chunks of shard 0/2, not of the unsharded run",
            "`--shard I/2 --resume`",
        ],
    );
    // Chunks of two splits in one directory.
    copy_dir(&dir.join("killed"), &dir.join("mixed"));
    copy_dir(&dir.join("s0"), &dir.join("mixed"));
    refused_once(
        &["study", "merge", &d("mixed"), "--out", &d("m")],
        &[&format!(
            "{}: holds chunks of shard 0/2 and of the unsharded run: a study directory must hold the chunks of one split",
            d("mixed")
        )],
    );
    // The same directory twice, as spelled and otherwise.
    refused_once(
        &["study", "merge", &d("s0"), &d("s1"), &d("s0"), "--out", &d("m")],
        &[&format!(
            "{}: given twice: give each study directory to the merge once",
            d("s0")
        )],
    );
    let s1_again = format!("{}/./", d("s1"));
    refused_once(
        &["study", "merge", &d("s0"), &d("s1"), &s1_again, "--out", &d("m")],
        &[&format!("{s1_again}: given twice (also as {})", d("s1"))],
    );
    // A missing shard, and a shard's copy.
    refused_once(
        &["study", "merge", &d("s0"), "--out", &d("m")],
        &["shard 1/2 (cases 1, 3, 5, …) is missing (1250 of 2500 cases): run it (`--shard 1/2`)"],
    );
    copy_dir(&dir.join("s1"), &dir.join("s1-copy"));
    refused_once(
        &["study", "merge", &d("s0"), &d("s1"), &d("s1-copy"), "--out", &d("m")],
        &["the chunks of shard 1/2 are given more than once"],
    );
    // A damaged chunk (no header, then another chunk's bytes under its name):
    // named, to be deleted and computed again with --resume.
    let damaged = chunk("s1-copy", "1-of-2", 0);
    std::fs::write(&damaged, "not a chunk").unwrap();
    refused_once(
        &["study", "merge", &d("s0"), &d("s1-copy"), "--out", &d("m")],
        &[&format!(
            "{}: a damaged chunk file (no OVTCHUNK header at its start): delete it, and a run with `--shard 1/2 --resume` computes its cases again",
            damaged.display()
        )],
    );
    std::fs::copy(chunk("s1-copy", "1-of-2", 1), &damaged).unwrap();
    refused_once(
        &["study", "merge", &d("s0"), &d("s1-copy"), "--out", &d("m")],
        &[
            &format!("{}: ", damaged.display()),
            "does not hold the cases its name says (a damaged or renamed chunk file); delete it, and a run with `--shard 1/2 --resume`",
        ],
    );
    std::fs::remove_file(&damaged).unwrap();
    run_ok(&[
        "study",
        s,
        "--out",
        &d("s1-copy"),
        "--shard",
        "1/2",
        "--resume",
        "--quiet",
    ]);
    run_ok(&["study", "merge", &d("s0"), &d("s1-copy"), "--out", &d("m")]);
    same_outputs(&dir.join("whole"), &dir.join("m"));
}

/// The Monte Carlo mean and spread of the rigid box's falling angle agree with
/// the delta method: θ(h) = atan(0.8/h), mean ≈ θ(h₀) + ½θ''σ², std ≈ |θ'|σ,
/// within 4 standard errors.
#[test]
fn monte_carlo_agrees_with_the_delta_method() {
    let dir = temp_dir("study-delta");
    let s = mc_study(&dir);
    let out = dir.join("out");
    run_ok(&["study", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let o = &summary["outputs"]["right_deg"];
    let (mean, std, n) = (
        o["mean"].as_f64().unwrap(),
        o["std"].as_f64().unwrap(),
        o["count"].as_f64().unwrap(),
    );
    let (h, sigma, a) = (0.8f64, 0.02f64, 0.8f64);
    let d1 = -a / (h * h + a * a);
    let d2 = 2.0 * a * h / (h * h + a * a).powi(2);
    let theta = (a / h).atan();
    let mean_delta = (theta + 0.5 * d2 * sigma * sigma).to_degrees();
    let std_delta = (d1.abs() * sigma).to_degrees();
    let se_mean = std / n.sqrt();
    let se_std = std / (2.0 * (n - 1.0)).sqrt();
    assert!(
        (mean - mean_delta).abs() < 4.0 * se_mean,
        "{mean} vs {mean_delta} ± {se_mean}"
    );
    // The delta method's std neglects O(σ³) terms: 1 % of it besides the sampling error.
    assert!(
        (std - std_delta).abs() < 4.0 * se_std + 0.01 * std_delta,
        "{std} vs {std_delta} ± {se_std}"
    );
    assert!((o["standard_error_of_mean"].as_f64().unwrap() - se_mean).abs() < 1e-12);
}

#[test]
fn bad_studies_exit_2_before_any_case_and_unwritable_out_exits_1() {
    let dir = temp_dir("study-bad");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let bad_output = write(
        &dir,
        "bad_output.toml",
        &study_text("[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8]\n[[output]]\npath = \"sides.right.general.overturn_dg\"\n"),
    );
    let bad_option = write(
        &dir,
        "bad_option.toml",
        &study_text("options = { heading_stp_deg = 5.0 }\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"),
    );
    let bad_key = write(
        &dir,
        "bad_key.toml",
        &study_text("[[vary]]\nkey = \"tractor:mass.cog[2]\"\nvalues = [0.8]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"),
    );
    let bad_varied_option = write(
        &dir,
        "bad_varied_option.toml",
        &study_text("[[vary]]\nkey = \"option:heading_stp_deg\"\nvalues = [5.0, 10.0]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"),
    );
    let mistyped_option = write(
        &dir,
        "mistyped_option.toml",
        &study_text("options = { heading_step_deg = \"ten\" }\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"),
    );
    for (f, expect) in [
        (&bad_output, "overturn_deg"),
        (&bad_option, "heading_step_deg"),
        (&mistyped_option, "`heading_step_deg` = \"ten\""),
        (&bad_key, "cog_m"),
        (&bad_varied_option, "heading_step_deg"),
    ] {
        let r = run(&["study", f.to_str().unwrap(), "--out", o, "--quiet"]);
        assert_eq!(r.status.code(), Some(2), "{}", f.display());
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(expect), "{}: {err}", f.display());
        assert!(!out.join("chunks").exists(), "nothing ran");
    }
    let good = mc_study(&dir);
    let r = run(&["study", good.to_str().unwrap(), "--out", o, "--shard", "3/2"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--shard"));
    // A thread count no machine has is refused before any thread starts.
    let r = run(&["study", good.to_str().unwrap(), "--out", o, "--threads", "100000"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("at most 1024"));
    // A directory of another study is refused.
    let grid = write(
        &dir,
        "other.toml",
        &study_text("[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8, 0.9]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"),
    );
    run_ok(&["study", grid.to_str().unwrap(), "--out", o, "--quiet"]);
    let r = run(&["study", good.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("not this one"));
    // An --out below a file cannot be created: exit 1.
    let file = write(&dir, "plain_file", "x");
    let below = file.join("out");
    let r = run(&[
        "study",
        grid.to_str().unwrap(),
        "--out",
        below.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", String::from_utf8_lossy(&r.stderr));
}

/// An option that the study varies and `options` leaves out is in the base
/// run at its first case's value: handling has no default scenario, and a
/// turn's document has critical speeds only with a radius (both studies
/// were refused before any case ran).
#[test]
fn an_option_only_varied_is_in_the_base_run_at_its_first_value() {
    let dir = temp_dir("study-varied-only");
    let handling = write(
        &dir,
        "varied_preset.toml",
        &study_text("[[vary]]\nkey = \"option:scenario\"\nvalues = [\"j-turn\", \"braking\"]\n[[output]]\npath = \"min_overturn_margin\"\n")
            .replace("analysis = \"static\"", "analysis = \"handling\""),
    );
    let turn = write(
        &dir,
        "varied_radius.toml",
        &study_text("[[vary]]\nkey = \"option:radius_m\"\nvalues = [5.0, 10.0]\n[[output]]\nname = \"v_kmh\"\npath = \"directions.right.critical_speed_km_h\"\n")
            .replace("analysis = \"static\"", "analysis = \"turn\""),
    );
    for f in [&handling, &turn] {
        let out = dir.join(f.file_stem().unwrap());
        run_ok(&["study", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        let (header, rows) = read_csv(&out.join("cases.csv"));
        let status = header.iter().position(|h| h == "status").unwrap();
        assert_eq!(rows.len(), 2, "{}", f.display());
        assert!(rows.iter().all(|r| r[status] == "ok"), "{}: {rows:?}", f.display());
    }
    // v = √(a r): the speeds of the two radii in the ratio √2.
    let (header, rows) = read_csv(&dir.join("varied_radius").join("cases.csv"));
    let v = header.iter().position(|h| h.starts_with("v_kmh")).unwrap();
    let (v5, v10): (f64, f64) = (rows[0][v].parse().unwrap(), rows[1][v].parse().unwrap());
    // Same critical acceleration at both radii (no slope): the ratio to round-off.
    assert!((v10 / v5 - 2f64.sqrt()).abs() < 1e-12, "{v5} {v10}");
}

/// The example studies parse and pass their checks (the quick ones also run).
#[test]
fn example_studies_run() {
    let dir = temp_dir("study-examples");
    for s in [
        "rear_ballast_sweep.toml",
        "tracked_gauge_tilt.toml",
        "front_loader_payload.toml",
    ] {
        let p = overturn_testkit::examples_dir().join("studies").join(s);
        let out = dir.join(s);
        let text = run_ok(&["study", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(text.contains("0 invalid, 0 failed"), "{s}: {text}");
    }
}

/// Options that go together may come from the varied ones: scale's
/// `material` beside the `infill` of `options`, in the base run's check and
/// in every case.
#[test]
fn a_varied_option_completes_the_options_it_goes_with() {
    let dir = temp_dir("study-scale-material");
    let f = write(
        &dir,
        "material.toml",
        &study_text(
            "options = { scale = 20.0, infill = 0.1 }\n[[vary]]\nkey = \"option:material\"\nvalues = [\"pla\", \"petg\"]\n\
             [[output]]\nname = \"printed_kg\"\npath = \"printed.printed_mass_kg\"\n",
        )
        .replace("analysis = \"static\"", "analysis = \"scale\"")
        .replace(&example("rigid_box.toml"), &example("daeho_rt135.toml")),
    );
    let out = dir.join("out");
    run_ok(&["study", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (header, rows) = read_csv(&out.join("cases.csv"));
    let status = header.iter().position(|h| h == "status").unwrap();
    assert!(rows.iter().all(|r| r[status] == "ok" && !r[2].is_empty()), "{rows:?}");
    assert_ne!(rows[0][2], rows[1][2], "PLA and PETG weigh differently");
}

/// A case whose tilt test's energy audit closes above 1 % (the command's
/// text: "results are unreliable") is ok with that warning as its message,
/// and the summary counts it.
#[test]
fn an_unreliable_case_is_ok_with_the_analysis_warning() {
    let dir = temp_dir("study-tilt-warning");
    let t = example("tracked_miniature_1to11.toml");
    let f = write(
        &dir,
        "tilt.toml",
        &format!(
            "schema = \"overturn.study.v1\"\nname = \"test\"\ntractor = {t:?}\nanalysis = \"tilt\"\n\
             options = {{ side = \"right\", increment_deg = 0.5, coarse_deg = 2.0 }}\n\
             [[vary]]\nkey = \"option:friction\"\nvalues = [0.3, 2.0]\n\
             [[output]]\npath = \"sides.right.sliding_deg\"\n[[output]]\npath = \"energy_error_fraction\"\n"
        ),
    );
    let out = dir.join("out");
    let text = run_ok(&["study", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(text.contains("2 ok (1 of them warned unreliable"), "{text}");
    let (header, rows) = read_csv(&out.join("cases.csv"));
    let (status, message) = (header.len() - 2, header.len() - 1);
    assert_eq!((rows[0][status].as_str(), rows[1][status].as_str()), ("ok", "ok"));
    assert!(rows[0][2].parse::<f64>().unwrap() > 0.0 && rows[0][3].parse::<f64>().unwrap() > 0.01);
    assert!(rows[0][message].ends_with("results are unreliable"), "{rows:?}");
    assert_eq!(rows[1][message], "");
    let tilt = run_ok(&[
        "tilt",
        &t,
        "--side",
        "right",
        "--increment",
        "0.5",
        "--coarse",
        "2",
        "--friction",
        "0.3",
    ]);
    assert!(tilt.contains(&format!("WARNING: {}", rows[0][message])), "{tilt}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cases"]["warned"], 1, "{summary}");
}

/// A configuration file as the study's `tractor`: `configuration:` keys edit
/// its loads, `tractor:` keys the tractor file it names, and each case's
/// falling angles are those of `overturn static` on the configuration with
/// the case's values written into copies of both files (bit for bit: the
/// same parse, validation and analysis).
#[test]
fn a_configuration_is_studied_with_its_loads() {
    let dir = temp_dir("study-configuration");
    let conf = example("reference_4wd_front_loader.toml");
    let s = write(
        &dir,
        "loader.toml",
        &format!(
            "schema = \"overturn.study.v1\"\nname = \"loader\"\ntractor = {conf:?}\nanalysis = \"static\"\n\
             options = {{ heading_step_deg = 30.0 }}\n\
             [[vary]]\nname = \"loader_kg\"\nkey = \"configuration:load[0].mass_kg\"\nvalues = [600.0, 1400.0]\n\
             [[vary]]\nname = \"h_m\"\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9, 1.0]\n\
             [[output]]\nname = \"right_deg\"\npath = \"sides.right.general.overturn_deg\"\n\
             [[output]]\nname = \"left_deg\"\npath = \"sides.left.general.overturn_deg\"\n"
        ),
    );
    let out = dir.join("out");
    run_ok(&["study", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (header, rows) = read_csv(&out.join("cases.csv"));
    assert_eq!(header[1..3], ["loader_kg (kg)", "h_m (m)"]);
    assert_eq!(rows.len(), 4);
    let tractor_text = std::fs::read_to_string(examples().join("reference_4wd.toml")).unwrap();
    let conf_text = std::fs::read_to_string(&conf).unwrap();
    for r in &rows {
        assert_eq!(r[5], "ok", "{r:?}");
        let t = write(
            &dir,
            &format!("t{}.toml", r[0]),
            &tractor_text.replace("cog_m = [0.98, 0.0, 0.95]", &format!("cog_m = [0.98, 0.0, {}]", r[2])),
        );
        let c = write(
            &dir,
            &format!("c{}.toml", r[0]),
            &conf_text
                .replace(
                    "tractor = \"reference_4wd.toml\"",
                    &format!("tractor = {:?}", t.file_name().unwrap()),
                )
                .replace("mass_kg = 1000.0", &format!("mass_kg = {}.0", r[1])),
        );
        let doc = json(&["static", c.to_str().unwrap(), "--heading-step", "30"]);
        for (col, side) in [(3, "right"), (4, "left")] {
            let expected = doc["sides"][side]["general"]["overturn_deg"].as_f64().unwrap();
            assert_eq!(r[col].parse::<f64>().unwrap(), expected, "case {} {side}", r[0]);
        }
    }
    // The heavier loader on the nose: a different answer, not the bare tractor's.
    assert_ne!(rows[0][3], rows[2][3]);

    // A load's position, which the file leaves out (the load at its `cog_m`),
    // by a grid of its names: those of `--position`.
    let s = write(
        &dir,
        "positions.toml",
        &format!(
            "schema = \"overturn.study.v1\"\nname = \"loader\"\ntractor = {conf:?}\nanalysis = \"static\"\n\
             options = {{ heading_step_deg = 30.0 }}\n\
             [[vary]]\nname = \"bucket\"\nkey = \"configuration:load[0].position\"\nvalues = [\"raised\", \"lowered\"]\n\
             [[output]]\nname = \"right_deg\"\npath = \"sides.right.general.overturn_deg\"\n"
        ),
    );
    let out = dir.join("positions");
    // A name the load lacks is refused before any case, with the names it has.
    let up = write(
        &dir,
        "up.toml",
        &std::fs::read_to_string(&s)
            .unwrap()
            .replace("\"lowered\"]", "\"lowered\", \"up\"]"),
    );
    refused(
        &["study", up.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &[
            "vary[0].values[2]",
            "\"up\"",
            "must be one of the positions of `configuration:load[0]`: lowered, raised",
        ],
    );
    assert!(!out.exists(), "nothing written before the cases");
    run_ok(&["study", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (_, rows) = read_csv(&out.join("cases.csv"));
    for (r, position) in rows.iter().zip(["raised", "lowered"]) {
        let doc = json(&["static", &conf, "--heading-step", "30", "--position", position]);
        let expected = doc["sides"]["right"]["general"]["overturn_deg"].as_f64().unwrap();
        assert_eq!(
            (r[2].parse::<f64>().unwrap(), r[3].as_str()),
            (expected, "ok"),
            "{position}"
        );
    }
    assert_eq!(rows.len(), 2);
}

/// The keys of a configuration study: `configuration:` needs one, its
/// `tractor` is read once, and a `tractor:load` path that the tractor file
/// lacks says where the configuration's loads are.
#[test]
fn configuration_keys_are_checked_before_any_case() {
    let dir = temp_dir("study-configuration-keys");
    let conf = example("reference_4wd_front_loader.toml");
    let body = |tractor: &str, key: &str| {
        format!(
            "schema = \"overturn.study.v1\"\nname = \"k\"\ntractor = {tractor:?}\nanalysis = \"static\"\n\
             [[vary]]\nkey = \"{key}\"\nvalues = [1.0]\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"
        )
    };
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let not_a_configuration = write(
        &dir,
        "a.toml",
        &body(&example("reference_4wd.toml"), "configuration:load[0].mass_kg"),
    );
    refused(
        &["study", not_a_configuration.to_str().unwrap(), "--out", o],
        &[
            "vary[0].key",
            "is a tractor file, not a configuration file",
            "`tractor:load[N]",
        ],
    );
    let in_the_tractor = write(&dir, "b.toml", &body(&conf, "tractor:load[0].mass_kg"));
    refused(
        &["study", in_the_tractor.to_str().unwrap(), "--out", o],
        &["tractor:load[0].mass_kg", "`configuration:load[0].mass_kg`"],
    );
    let its_tractor = write(&dir, "c.toml", &body(&conf, "configuration:tractor"));
    refused(
        &["study", its_tractor.to_str().unwrap(), "--out", o],
        &["configuration:tractor", "cannot be varied"],
    );
    assert!(!out.exists(), "nothing written before the cases");
}
