//! `overturn report`: the document against the commands', skipped analyses,
//! bad scenario files, and the page rendered in headless Chromium as a person
//! would look at it (phone and desktop widths, A4 PDF).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{example, json, run, temp_dir, tipping_box, CRAWLER};

fn report(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = args
        .iter()
        .position(|a| *a == "--out")
        .map(|i| PathBuf::from(args[i + 1]))
        .unwrap();
    let text = std::fs::read_to_string(dir.join("report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn analysis<'a>(doc: &'a serde_json::Value, id: &str) -> &'a serde_json::Value {
    doc["analyses"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == id)
        .unwrap_or_else(|| panic!("no analysis {id}"))
}

#[test]
fn each_document_in_the_report_is_the_commands() {
    let dir = temp_dir("report-json");
    let t = example("reference_4wd_rops.toml");
    let out = dir.to_str().unwrap();
    let doc = report(&["report", &t, "--quick", "--out", out, "--format", "json"]);
    assert_eq!(doc["schema"], "overturn.report.v1");
    assert_eq!(doc["quick"], true);
    assert_eq!(analysis(&doc, "static")["document"], json(&["static", &t]));
    assert_eq!(analysis(&doc, "backward")["document"], json(&["backward", &t]));
    assert_eq!(
        analysis(&doc, "impact_bank_3m")["document"],
        json(&["impact", &t, "--scenario", "bank"])
    );
    let slope = format!("{}", (1.0f64 / 1.5).atan().to_degrees());
    assert_eq!(
        analysis(&doc, "impact_slope_1in1.5")["document"],
        json(&["impact", &t, "--scenario", "slope", "--slope", &slope])
    );
    // The turn runs at the kinematic full-lock radius when the drive test is left out.
    let turn = analysis(&doc, "turn");
    let r = turn["document"]["radius_m"].as_f64().unwrap();
    assert_eq!(turn["document"], json(&["turn", &t, "--radius", &r.to_string()]));
    // --quick lists what it left out, with the reason.
    for id in ["static_compliance", "tilt", "drive", "handling_j-turn"] {
        let e = analysis(&doc, id);
        assert_eq!(e["status"], "skipped", "{id}");
        assert!(e["reason"].as_str().unwrap().contains("--quick"), "{id}");
        assert!(e["document"].is_null());
    }
    // Headline numbers and the standards context.
    let h = &doc["headline"];
    assert!(h["falling_angle_rigid_deg"]["right"].as_f64().unwrap() > 30.0);
    assert!((h["oecd_side_load_energy_j"].as_f64().unwrap() - 1.75 * 4720.0).abs() < 1e-9);
    assert!(h["bank_3m"]["rops_energy_j"].as_f64().unwrap() > 0.0);
    // A turn's values by turn direction, which the turn document keys by
    // direction: a left turn overturns to the right.
    let directions = &turn["document"]["directions"];
    for (key, direction) in [("left_turn", "left"), ("right_turn", "right")] {
        assert_eq!(
            h["critical_lateral_accel_m_s2"][key],
            directions[direction]["critical_lateral_accel_m_s2"]
        );
        assert_eq!(
            h["critical_speed_at_min_turning_radius_km_h"][key],
            directions[direction]["critical_speed_km_h"]
        );
    }
    let standards = doc["standards"].as_array().unwrap();
    assert!(standards
        .iter()
        .any(|s| s["standard"].as_str().is_some_and(|s| s.contains("38°"))));
    assert!(standards
        .iter()
        .any(|s| s["standard"].as_str().is_some_and(|s| s.contains("1.75·M"))));
    // Each analysis's files, in its own folder.
    assert!(dir.join("static/critical_slope_polar.svg").is_file());
    assert!(dir.join("impact_bank_3m/contact_forces.svg").is_file());
    assert!(dir.join("turn/critical_speed.csv").is_file());
    assert!(!dir.join("report.html").exists(), "--format json writes no page");
}

/// The warnings of each analysis's text output (a classical falling angle
/// beyond the rigid-body bound, a ROPS point past its characteristic) are in
/// `report.json`, on the page in the analysis's section and named in the
/// summary, not only in the command's text that the printed page leaves out.
#[test]
fn the_warnings_of_each_analysis_are_on_the_page_and_in_the_document() {
    let dir = temp_dir("report-warnings");
    let t = example("reference_4wd_rops.toml");
    let out = run(&["report", &t, "--quick", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let mut warned = Vec::new();
    for e in doc["analyses"].as_array().unwrap() {
        let id = e["id"].as_str().unwrap();
        let warnings = e["warnings"].as_array().unwrap();
        if e["status"] != "done" {
            assert!(warnings.is_empty(), "{id}");
            continue;
        }
        let mut args: Vec<String> = e["command"]
            .as_str()
            .unwrap()
            .split(' ')
            .map(|a| if a == "TRACTOR" { t.clone() } else { a.to_string() })
            .collect();
        args.retain(|a| !a.is_empty());
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let text = String::from_utf8_lossy(&run(&a).stdout).to_string();
        let said = text.lines().filter(|l| l.to_lowercase().contains("warning")).count();
        assert_eq!(warnings.len(), said, "{id}: the text gives {said} warnings:\n{text}");
        let section = html
            .split(&format!("<section id=\"{}\"", id.replace('.', "_")))
            .nth(1)
            .and_then(|s| s.split("</section>").next())
            .unwrap_or_else(|| panic!("no section {id}"));
        let above = section.split("<details>").next().unwrap();
        for w in warnings {
            let w = w.as_str().unwrap();
            assert!(text.contains(w), "{id}: {w}");
            let shown = w
                .replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
                .replace('"', "&quot;");
            assert!(above.contains(&shown), "{id}: not on the page: {w}");
            assert!(
                stdout.contains(&format!("warning {id}: {w}")),
                "{id}: not on the terminal: {w}"
            );
        }
        if !warnings.is_empty() {
            warned.push(id.to_string());
        }
    }
    for id in ["static", "impact_bank_3m", "impact_slope_1in1.5"] {
        assert!(warned.iter().any(|w| w == id), "{id} has warnings: {warned:?}");
    }
    let summary = html.split("<section id=\"tractor\"").next().unwrap();
    for id in &warned {
        assert!(summary.contains(&format!(">{id}</a> (")), "the summary names {id}");
    }
}

/// A miniature's small masses, loads, inertias and energies keep their
/// significant digits on the page and in the summary: the 1:20 model's
/// 0.28 kg read "0 kg", its 1.75·M "0 J" beside a ROPS energy "3.74 ×" it.
#[test]
fn a_miniature_keeps_the_digits_of_its_small_numbers() {
    let dir = temp_dir("report-miniature");
    let t = example("daeho_rt135_1to20.toml");
    let out = run(&["report", &t, "--quick", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    // A 1:20 model: the full-size tractor's 1.75·M ÷ 20⁴ (docs/methods.md §7).
    assert!(html.contains("1.75·M of the full-size tractor, ÷ n⁴ at 1:20 = 0.0245 J"));
    // The bank's ROPS energy, about 2 J, with its decimals on the terminal.
    let bank = stdout.lines().find(|l| l.contains("3 m bank")).unwrap();
    let joules = bank.split(" J").next().unwrap().rsplit(' ').next().unwrap();
    assert!(joules.contains('.'), "{bank}");
    for row in [
        "mass</td><td data-label=\"value\">0.281</td>",
        "<td data-label=\"value\">1.26 (45.7 % of the weight)</td>",
    ] {
        assert!(html.contains(row), "{row}");
    }
    for wrong in ["1.75·M = 0 J", ">0, 0, 0<"] {
        assert!(!html.contains(wrong) && !stdout.contains(wrong), "{wrong}");
    }
}

/// A configuration reported at a chosen position shows commands with that
/// `--position`, and each such command prints its entry's document (the
/// commands left it out, and gave the loads at their file positions).
#[test]
fn the_commands_of_a_report_at_a_position_carry_it() {
    let dir = temp_dir("report-position");
    let t = example("reference_4wd_front_loader.toml");
    let out = dir.to_str().unwrap();
    let doc = report(&[
        "report",
        &t,
        "--position",
        "raised",
        "--quick",
        "--out",
        out,
        "--format",
        "json",
    ]);
    for id in ["static", "backward", "static_compliance"] {
        let command = analysis(&doc, id)["command"].as_str().unwrap().to_string();
        assert!(command.contains(" --position raised"), "{id}: {command}");
    }
    let command = analysis(&doc, "static")["command"].as_str().unwrap().to_string();
    let args: Vec<&str> = command.split(' ').collect();
    assert_eq!(analysis(&doc, "static")["document"], json(&args));
    assert_eq!(doc["tractor_file"], t.as_str(), "the file's name alone");
}

#[test]
fn a_tracked_tractor_gets_a_report_with_handling_skipped() {
    let dir = temp_dir("report-tracked");
    let t = example("tracked_miniature_1to11.toml");
    let doc = report(&["report", &t, "--quick", "--out", dir.to_str().unwrap()]);
    for p in [
        "straight-acceleration",
        "braking",
        "step-steer",
        "j-turn",
        "steady-circle",
    ] {
        let e = analysis(&doc, &format!("handling_{p}"));
        assert_eq!(e["status"], "skipped");
        assert!(e["reason"].as_str().unwrap().contains("wheeled"), "{e}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("Analyses not run") && html.contains("needs a wheeled tractor"));
    // No axles: the weight is split between the ends of the track contact.
    assert!(!html.contains("axle load"));
    assert!(html.contains("load at the front end of the track contact"));
}

/// What `--quick` leaves out is said to be left out by it, with the command
/// that runs it, in the summary rows of the text and of `report.json` (they
/// read "the analysis did not run", and the turn's radius "the drive test did
/// not run").
#[test]
fn analyses_left_out_by_quick_are_reported_as_skipped_by_it() {
    for (name, expected) in [
        (
            "reference_4wd.toml",
            vec![
                ("static_compliance", "`overturn static {t} --compliance`"),
                ("tilt", "`overturn tilt {t}`"),
                ("turn", "the drive test was skipped by --quick"),
            ],
        ),
        (
            "tracked_miniature_1to11.toml",
            vec![
                ("static_compliance", "`overturn static {t} --compliance`"),
                ("tilt", "`overturn tilt {t}`"),
                ("turn", "`overturn drive {t} --test min-turning-radius`"),
            ],
        ),
    ] {
        let dir = temp_dir(&format!("report-quick-{name}"));
        let t = example(name);
        let args = ["report", t.as_str(), "--quick", "--out", dir.to_str().unwrap()];
        let out = run(&args);
        assert!(out.status.success(), "{name}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(!text.contains("did not run"), "{name}: {text}");
        let doc = report(&args);
        let rows = doc["standards"].as_array().unwrap();
        for (source, needle) in expected {
            let needle = needle.replace("{t}", &t);
            let verdict = rows
                .iter()
                .filter(|r| r["source"] == source)
                .map(|r| r["verdict"].as_str().unwrap())
                .find(|v| v.contains("--quick"))
                .unwrap_or_else(|| panic!("{name}: no {source} row says --quick: {rows:?}"));
            assert!(verdict.contains("skipped by --quick"), "{name} {source}: {verdict}");
            assert!(verdict.contains(&needle), "{name} {source}: {verdict}");
            assert!(text.contains(verdict), "{name} {source}: {text}");
        }
        assert!(
            rows.iter()
                .all(|r| !r["verdict"].as_str().unwrap().contains("did not run")),
            "{name}: {rows:?}"
        );
    }
}

/// An analysis skipped for a reason of its own, not --quick, says that reason
/// in its summary row (text, `report.json` and the page): the FIAT file has
/// no tyre stiffness, and its compliant statics' row read "the analysis did
/// not run (see its entry)".
#[test]
fn an_analysis_skipped_for_a_missing_key_says_so_in_its_summary_row() {
    let dir = temp_dir("report-skipped-reason");
    let t = example("fiat_666dt.toml");
    let args = ["report", t.as_str(), "--out", dir.to_str().unwrap()];
    let out = run(&args);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("did not run"), "{text}");
    let doc = report(&args);
    assert_eq!(analysis(&doc, "static_compliance")["status"], "skipped");
    let rows = doc["standards"].as_array().unwrap();
    let row = rows.iter().find(|r| r["source"] == "static_compliance").unwrap();
    let verdict = row["verdict"].as_str().unwrap();
    assert!(
        verdict.starts_with("skipped: `wheels.front_tyre.vertical_stiffness_n_per_m` is missing"),
        "{row}"
    );
    assert!(text.contains(verdict), "{text}");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("skipped: <code>wheels.front_tyre.vertical_stiffness_n_per_m</code> is missing"),
        "{html}"
    );
    assert!(!html.contains("did not run"));
}

/// A tilt test that ends with the tractor sliding has no overturn angle: the
/// summary shows the sliding angle and does not read it against the 38° as
/// "stable up to the largest angle searched" (the reference 4WD with its CoG
/// 0.30 m high stands past atan 2 = 63.4°, where it slides on the table's
/// friction of 2).
#[test]
fn a_tilt_test_that_ends_sliding_is_not_reported_stable() {
    let dir = temp_dir("report-sliding");
    let text = overturn_testkit::example_text("reference_4wd.toml")
        .replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [0.98, 0.0, 0.30]");
    let t = dir.join("low_cog.toml");
    std::fs::write(&t, text).unwrap();
    let out = dir.join("report");
    let doc = report(&["report", t.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let tilt = &analysis(&doc, "tilt")["document"]["sides"]["right"];
    assert!(tilt["overturn_deg"].is_null(), "{tilt}");
    let slid = tilt["sliding_deg"].as_f64().expect("the test ends sliding");
    let end = &doc["headline"]["tilt_table_ended_without_overturn_deg"];
    assert_eq!(end["sliding"]["right"].as_f64(), Some(slid), "{end}");
    let row = doc["standards"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["source"] == "tilt")
        .unwrap();
    assert!(
        row["value"].as_str().unwrap().contains(&format!("slid at {slid:.1}°")),
        "{row}"
    );
    assert!(!row["verdict"].as_str().unwrap().contains("stable"), "{row}");
    assert!(row["within"].is_null(), "{row}");
}

/// A side that overturns below 38° fails the tilt row even where the other
/// side slid: the rigid box with its CoG 0.4 m high and 0.55 m to the left
/// slides to the right (past atan 2) and tips to the left near 30°; the row
/// had `within` null and only the other side's verdict.
#[test]
fn a_tilt_side_below_the_standard_fails_though_the_other_slid() {
    let dir = temp_dir("report-slid-and-tipped");
    let text =
        overturn_testkit::example_text("rigid_box.toml").replace("cog_m = [1.0, 0.0, 0.8]", "cog_m = [1.0, 0.55, 0.4]");
    let t = dir.join("offset_box.toml");
    std::fs::write(&t, text).unwrap();
    let out = dir.join("report");
    let doc = report(&["report", t.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let sides = &analysis(&doc, "tilt")["document"]["sides"];
    assert!(sides["right"]["sliding_deg"].is_number(), "{sides}");
    let left = sides["left"]["overturn_deg"].as_f64().expect("the left side tips");
    assert!(left < 38.0, "{left}");
    let row = doc["standards"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["source"] == "tilt")
        .unwrap();
    assert_eq!(row["within"], false, "{row}");
    let verdict = row["verdict"].as_str().unwrap();
    assert!(
        verdict.contains(&format!("{:.1}° below 38° to the left", 38.0 - left)),
        "{row}"
    );
    assert!(verdict.contains("slid on the table"), "{row}");
}

/// A tracked tractor whose CoG lies on its turning centre turns on the spot
/// in the drive test: no circle of the CoG, so no critical speed at it; the
/// summary says that the test ran and found none, not that it did not run.
#[test]
fn a_drive_test_without_a_circle_is_not_reported_as_not_run() {
    let dir = temp_dir("report-no-circle");
    let t = dir.join("crawler.toml");
    std::fs::write(&t, CRAWLER).unwrap();
    let out = dir.join("report");
    let doc = report(&["report", t.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(analysis(&doc, "drive")["status"], "done");
    assert!(analysis(&doc, "drive")["document"]["cog_fit"].is_null());
    let row = doc["standards"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["quantity"] == "critical speed at the minimum turning radius")
        .unwrap();
    let verdict = row["verdict"].as_str().unwrap();
    assert!(verdict.contains("the drive test ran but found no circle"), "{row}");
    assert!(!verdict.contains("did not run"), "{row}");
}

#[test]
fn a_bad_scenario_file_stops_the_report_before_anything_runs() {
    let dir = temp_dir("report-bad-scenario");
    let bad = dir.join("bad_turn.toml");
    let text = std::fs::read_to_string(example("handling_j_turn.toml"))
        .unwrap()
        .replace("duration_s = ", "duration_s = -");
    assert!(text.contains("duration_s = -"), "the example has a duration");
    std::fs::write(&bad, text).unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "report",
        &example("reference_4wd_rops.toml"),
        "--handling",
        bad.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad_turn.toml") && err.contains("duration_s"), "{err}");
    assert!(!out_dir.exists(), "nothing is written");
}

#[test]
fn scenario_dir_runs_the_scenario_files_of_a_folder() {
    let dir = temp_dir("report-scenario-dir");
    let scen = dir.join("scenarios");
    std::fs::create_dir_all(&scen).unwrap();
    for f in [
        "handling_lane_change.toml",
        "impact_bank_2m_vertical.toml",
        "reference_4wd.toml",
    ] {
        std::fs::copy(example(f), scen.join(f)).unwrap();
    }
    let out = dir.join("out");
    let doc = report(&[
        "report",
        &example("reference_4wd_rops.toml"),
        "--scenario-dir",
        scen.to_str().unwrap(),
        "--quick",
        "--out",
        out.to_str().unwrap(),
    ]);
    let ids: Vec<&str> = doc["analyses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert!(ids.contains(&"handling_lane_change"), "{ids:?}");
    assert!(ids.contains(&"impact_bank_2m_vertical"), "{ids:?}");
    assert!(
        !ids.contains(&"handling_j-turn"),
        "files replace the handling presets: {ids:?}"
    );
    assert_eq!(analysis(&doc, "impact_bank_2m_vertical")["status"], "done");
}

// ---- Rendering in headless Chromium ----

const CHROMIUM: &str = "/usr/bin/chromium";

/// Headless Chromium with a throw-away profile and nothing that reaches the network.
fn chromium(profile: &Path, args: &[&str]) -> std::process::Output {
    Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .output()
        .expect("chromium runs")
}

fn count(hay: &str, needle: &str) -> usize {
    hay.matches(needle).count()
}

/// A `data-NAME="VALUE"` attribute of the dumped `<html>` element.
fn data_attr(dom: &str, name: &str) -> Option<String> {
    let key = format!("data-{name}=\"");
    let i = dom.find(&key)? + key.len();
    let j = dom[i..].find('"')? + i;
    Some(dom[i..j].to_string())
}

/// Pages of a PDF: the `/Type /Page` objects (not `/Pages`).
fn pdf_pages(pdf: &[u8]) -> usize {
    let s = String::from_utf8_lossy(pdf);
    let mut n = 0;
    let mut rest: &str = &s;
    while let Some(i) = rest.find("/Type") {
        let after = rest[i + 5..].trim_start();
        if after.starts_with("/Page") && !after.starts_with("/Pages") {
            n += 1;
        }
        rest = &rest[i + 5..];
    }
    n
}

fn render_and_check(name: &str, extra: &[&str], expect_sections: &[&str]) {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("report-render")
        .join(name);
    let _ = std::fs::remove_dir_all(&root);
    let out = root.join("report");
    let mut args = vec!["report".to_string(), example(&format!("{name}.toml"))];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--out".to_string(), out.display().to_string()]);
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let doc = report(&a);
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        !html.contains("http://") || !html.contains("src=\"http"),
        "no network resources"
    );
    assert!(!html.contains("<link") && !html.contains(" src="), "self-contained");
    let url = format!("file://{}", page.display());
    let profile = root.join("profile");
    let done = doc["analyses"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["status"] == "done")
        .count();
    for (label, w, h) in [("phone", 390, 844), ("desktop", 1280, 900)] {
        let size = format!("--window-size={w},{h}");
        let dom = chromium(&profile, &[&size, "--dump-dom", &url]);
        let stderr = String::from_utf8_lossy(&dom.stderr);
        assert!(dom.status.success(), "{label}: {stderr}");
        assert!(!stderr.contains("Uncaught"), "{label}: console error: {stderr}");
        let dom = String::from_utf8_lossy(&dom.stdout).to_string();
        assert!(dom.contains("</html>"), "{label}: the page loads");
        for s in expect_sections {
            assert!(dom.contains(&format!("<section id=\"{s}\"")), "{label}: section {s}");
        }
        // Summary, tractor, assumptions, one per analysis that ran, measured, methods.
        let sections = count(&dom, "<section ");
        assert!(sections >= 5 + done, "{label}: {sections} sections for {done} analyses");
        let figures = count(&dom, "<figure");
        let plots: usize = data_attr(&dom, "plots").unwrap().parse().unwrap();
        assert_eq!(plots, figures, "{label}: one plot per figure");
        assert!(plots > done, "{label}: {plots} plots");
        assert_eq!(data_attr(&dom, "plots-empty").as_deref(), Some("0"), "{label}");
        assert_eq!(
            data_attr(&dom, "plots-overflowing").as_deref(),
            Some("0"),
            "{label}: a plot is wider than its box"
        );
        // Labels of 12 units at 7 px or more: a phone's plots are not squeezed
        // to its width but scroll sideways in their frames.
        let scale: f64 = data_attr(&dom, "plots-smallest-scale").unwrap().parse().unwrap();
        assert!(scale >= 0.6, "{label}: a plot drawn at {scale} of its size");
        assert_eq!(
            data_attr(&dom, "page-overflow").as_deref(),
            Some("no"),
            "{label}: the page scrolls sideways"
        );
        // Screenshots to look at: the first screen and a long strip of the page.
        for (suffix, hh) in [("top", h), ("long", 9000)] {
            let shot = root.join(format!("{label}_{suffix}.png"));
            let o = chromium(
                &profile,
                &[
                    &format!("--window-size={w},{hh}"),
                    &format!("--screenshot={}", shot.display()),
                    &url,
                ],
            );
            assert!(o.status.success(), "{label}: {}", String::from_utf8_lossy(&o.stderr));
            assert!(
                std::fs::metadata(&shot).unwrap().len() > 10_000,
                "{label}: empty screenshot"
            );
        }
    }
    let pdf = root.join("report.pdf");
    let o = chromium(
        &profile,
        &[
            "--no-pdf-header-footer",
            &format!("--print-to-pdf={}", pdf.display()),
            &url,
        ],
    );
    assert!(o.status.success(), "pdf: {}", String::from_utf8_lossy(&o.stderr));
    let pages = pdf_pages(&std::fs::read(&pdf).unwrap());
    let sections = count(&html, "<section ");
    let figures = count(&html, "<figure");
    // Each section starts a page; two plots to a row, at most a few rows a page.
    assert!(
        pages >= sections && pages <= sections + figures,
        "{pages} PDF pages for {sections} sections and {figures} plots"
    );
    println!(
        "{name}: {sections} sections, {figures} plots, {pages} A4 pages; screenshots in {}",
        root.display()
    );
}

#[test]
fn the_report_page_renders_on_a_phone_a_desktop_and_a4() {
    if !Path::new(CHROMIUM).exists() {
        println!("SKIPPED: {CHROMIUM} is not installed (apt-get install chromium); the report page was not rendered");
        return;
    }
    render_and_check(
        "reference_4wd_rops",
        &[],
        &[
            "summary",
            "tractor",
            "assumptions",
            "static",
            "static_compliance",
            "turn",
            "backward",
            "tilt",
            "drive",
            "handling_j-turn",
            "impact_bank_3m",
            "impact_slope_1in1_5",
            "measured",
            "methods",
        ],
    );
    render_and_check(
        "tracked_miniature_1to11",
        &["--quick"],
        &[
            "summary",
            "tractor",
            "static",
            "turn",
            "impact_bank_3m",
            "not-run",
            "measured",
            "methods",
        ],
    );
}

/// A tilt side that tipped over to the upslope side has no overturn angle
/// and is not read as stable: its row says so (the rigid box with its CoG
/// 1 cm inside its left wheels, 1.8 m high, does not stand on the level
/// table on its tyres).
#[test]
fn a_tilt_side_that_fell_uphill_is_not_reported_stable() {
    let dir = temp_dir("report-fell-uphill");
    let path = tipping_box(&dir);
    let out = dir.join("out");
    let o = run(&["report", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let end = &doc["headline"]["tilt_table_ended_without_overturn_deg"];
    assert_eq!(end["fell_upslope"]["right"], 0.0, "{end}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("fell uphill at 0.0°"));
    assert!(!html.contains("stable up to the largest angle searched"));
}
