//! Output of `overturn study`: the summary (`overturn.study-summary.v1`) as a
//! text table, and the plots ([`Plotter`], in passes over the rows like the
//! summary itself, which `overturn-study` builds).

use serde_json::Value;

mod plots;
pub use plots::{Plotter, CDF_BINS, GRID_LINES, SCATTER_POINTS};

fn num(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map(|x| crate::text::f(x, digits))
        .unwrap_or_else(|| "—".into())
}

/// How the cases were made, e.g. "13 grid points", "10000 Latin hypercube
/// samples", "4 grid points × 500 Monte Carlo samples", "a Sobol design of
/// 1000 base samples"; `None` for a single case.
fn design_in_words(d: &Value) -> Option<String> {
    let count = |key: &str| d[key].as_u64().unwrap_or(0);
    let sampling = match d["sampling"].as_str() {
        Some("lhs") => "Latin hypercube",
        _ => "Monte Carlo",
    };
    let (grid, samples) = (count("grid_points"), count("samples"));
    if d["sobol"].as_bool() == Some(true) {
        return Some(format!(
            "a Sobol design of {} ({sampling})",
            plural(samples, "base sample", "base samples")
        ));
    }
    let drawn = plural(samples, &format!("{sampling} sample"), &format!("{sampling} samples"));
    match (grid, samples) {
        (1, 1) => None,
        (_, 1) => Some(plural(grid, "grid point", "grid points")),
        (1, _) => Some(drawn),
        _ => Some(format!("{} × {drawn}", plural(grid, "grid point", "grid points"))),
    }
}

fn plural(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The summary as text: the design, the case counts, one line per output
/// (count, mean, std, quantiles, range), the exceedance probabilities with
/// their 95 % intervals, and the sensitivities.
pub fn text(summary: &Value) -> String {
    let mut s = String::new();
    let name = summary["name"].as_str().unwrap_or("");
    let d = &summary["design"];
    s += &format!("Study: {name}\n");
    s += &format!(
        "analysis {}, {}{}\n",
        summary["analysis"].as_str().unwrap_or(""),
        plural(d["cases"].as_u64().unwrap_or(0), "case", "cases"),
        design_in_words(d).map(|w| format!(" ({w})")).unwrap_or_default()
    );
    let c = &summary["cases"];
    let warned = match c["warned"].as_u64() {
        Some(n) if n > 0 => format!(" ({n} of them warned unreliable: see their message)"),
        _ => String::new(),
    };
    s += &format!(
        "cases: {} ok{warned}, {} invalid, {} failed\n\n",
        c["ok"], c["invalid"], c["failed"]
    );
    let Some(outputs) = summary["outputs"].as_object() else {
        return s;
    };
    // Each output with the unit its path names (as the CSV's header).
    let labelled: Vec<(&String, String, &Value)> = outputs
        .iter()
        .map(|(name, o)| {
            let unit = o["path"].as_str().and_then(overturn_study::table::unit_of_path);
            (name, unit.map_or_else(|| name.clone(), |u| format!("{name} ({u})")), o)
        })
        .collect();
    let width = labelled.iter().map(|l| l.1.chars().count()).max().unwrap_or(6).max(6);
    s += &format!(
        "{:<width$} {:>7} {:>12} {:>11} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
        "output", "count", "mean", "std", "min", "p05", "p50", "p95", "max"
    );
    for (_, label, o) in &labelled {
        let q = &o["quantiles"];
        s += &format!(
            "{:<width$} {:>7} {:>12} {:>11} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
            label,
            o["count"].to_string(),
            num(&o["mean"], 4),
            num(&o["std"], 4),
            num(&o["min"], 4),
            num(&q["p05"], 4),
            num(&q["p50"], 4),
            num(&q["p95"], 4),
            num(&o["max"], 4),
        );
        // A value the analysis did not give (an event that did not happen)
        // apart from a case that gave none (invalid or failed).
        let (missing, failed) = (o["missing"].as_u64().unwrap_or(0), o["failed"].as_u64().unwrap_or(0));
        let mut without = Vec::new();
        if missing > 0 {
            without.push(format!("{} without this value", plural(missing, "case", "cases")));
        }
        if failed > 0 {
            without.push(format!("{} invalid or failed", plural(failed, "case", "cases")));
        }
        if !without.is_empty() {
            s += &format!("{:<width$}   ({})\n", "", without.join("; "));
        }
        if let Some(se) = o.get("standard_error_of_mean") {
            s += &format!("{:<width$}   standard error of the mean {}\n", "", num(se, 5));
        }
    }
    let mut exceed = String::new();
    for (name, o) in outputs {
        for e in o["exceedance"].as_array().into_iter().flatten() {
            let (side, t) = if let Some(t) = e.get("below") {
                ("<", t)
            } else {
                (">", &e["above"])
            };
            exceed += &format!(
                "  P({name} {side} {}) = {}  (95 % interval {} to {}; {} cases)\n",
                num(t, 4),
                num(&e["probability"], 4),
                num(&e["ci95"][0], 4),
                num(&e["ci95"][1], 4),
                e["count"]
            );
        }
    }
    if !exceed.is_empty() {
        s += "\nExceedance:\n";
        s += &exceed;
    }
    if let Some(src) = summary["sensitivity"]["src"].as_object() {
        s += "\nStandardized regression coefficients";
        if src.values().any(|m| m.get("eta_squared").is_some()) {
            s += " (η²: the share of the output's variance between the levels of an input that is no number)";
        }
        s += ":\n";
        for (name, m) in src {
            let eta = m["eta_squared"].as_object();
            let etas = || {
                eta.into_iter()
                    .flatten()
                    .map(|(input, e)| format!("  {input} η² {}", num(e, 3)))
                    .collect::<String>()
            };
            if let (true, Some(note)) = (m["r_squared"].is_null(), m["note"].as_str()) {
                s += &format!("  {name}: {note}{}\n", etas());
                continue;
            }
            s += &format!("  {name} (R² {}):", num(&m["r_squared"], 3));
            for (input, b) in m["coefficients"].as_object().into_iter().flatten() {
                match eta.and_then(|e| e.get(input)) {
                    Some(e) => s += &format!("  {input} η² {}", num(e, 3)),
                    None => s += &format!("  {input} {}", num(b, 3)),
                }
            }
            s += "\n";
        }
    }
    if let Some(sobol) = summary["sensitivity"]["sobol"].as_object() {
        s += "\nSobol indices (first order S, total S_T, each with its 95 % bootstrap interval):\n";
        for (name, m) in sobol {
            let used = match (m["base_samples_used"].as_u64(), m["base_samples"].as_u64()) {
                (Some(u), Some(n)) if u < n => format!(" ({u} of {n} base samples complete)"),
                _ => String::new(),
            };
            s += &format!("  {name}{used}:");
            match (m["indices"].as_object(), m["note"].as_str()) {
                (Some(indices), _) => {
                    s += "\n";
                    for (input, v) in indices {
                        let interval = |key: &str| format!("{} to {}", num(&v[key][0], 3), num(&v[key][1], 3));
                        s += &format!(
                            "    {input}: S {} ({}), S_T {} ({})\n",
                            num(&v["first_order"], 3),
                            interval("first_order_ci95"),
                            num(&v["total"], 3),
                            interval("total_ci95")
                        );
                    }
                }
                (None, Some(note)) => s += &format!(" {note}\n"),
                (None, None) => s += " no indices\n",
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table names each output's unit, tells values an analysis did not
    /// give from cases that gave none, and the Sobol indices come with their
    /// intervals, the base samples they rest on, or why there are none.
    #[test]
    fn the_text_says_units_missing_values_and_sobol_intervals() {
        let summary = serde_json::json!({
            "name": "s", "analysis": "static",
            "design": {"cases": 250, "grid_points": 1, "samples": 50, "sampling": "lhs", "sobol": true},
            "cases": {"ok": 246, "invalid": 4, "failed": 0},
            "outputs": {
                "right": {"path": "sides.right.general.overturn_deg", "count": 240, "missing": 6, "failed": 4,
                          "mean": 40.0, "std": 1.0, "min": 38.0, "max": 42.0,
                          "quantiles": {"p05": 38.5, "p50": 40.0, "p95": 41.5}},
                "lift": {"path": "sides.right.general.group_lifts[0].lift_deg", "count": 0, "missing": 246, "failed": 4,
                         "quantiles": {}}
            },
            "sensitivity": {"sobol": {
                "right": {"base_samples": 50, "base_samples_used": 27, "indices": {
                    "tractor:mass.cog_m[2]": {"first_order": 0.9, "first_order_ci95": [0.7, 1.1],
                                               "total": 0.95, "total_ci95": [0.8, 1.05]}}},
                "lift": {"base_samples": 50, "base_samples_used": 0, "note": "fewer than 2 complete base samples"}
            }}
        });
        let t = text(&summary);
        assert!(t.contains("right (deg)") && t.contains("lift (deg)"), "{t}");
        assert!(
            t.contains("(6 cases without this value; 4 cases invalid or failed)"),
            "{t}"
        );
        assert!(t.contains("right (27 of 50 base samples complete):"), "{t}");
        assert!(
            t.contains("tractor:mass.cog_m[2]: S 0.900 (0.700 to 1.100), S_T 0.950 (0.800 to 1.050)"),
            "{t}"
        );
        assert!(
            t.contains("lift (0 of 50 base samples complete): fewer than 2 complete base samples"),
            "{t}"
        );
    }

    /// The design line names what the study varied, in words.
    #[test]
    fn the_design_in_words() {
        let words = |grid: u64, samples: u64, sampling: &str, sobol: bool| {
            design_in_words(&serde_json::json!({
                "grid_points": grid, "samples": samples, "sampling": sampling, "sobol": sobol
            }))
        };
        assert_eq!(words(13, 1, "mc", false).as_deref(), Some("13 grid points"));
        assert_eq!(
            words(1, 500, "lhs", false).as_deref(),
            Some("500 Latin hypercube samples")
        );
        assert_eq!(
            words(4, 2, "mc", false).as_deref(),
            Some("4 grid points × 2 Monte Carlo samples")
        );
        assert_eq!(
            words(1, 1000, "mc", true).as_deref(),
            Some("a Sobol design of 1000 base samples (Monte Carlo)")
        );
        assert_eq!(words(1, 1, "mc", false), None);
    }
}
