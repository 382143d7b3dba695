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
    let width = outputs.keys().map(|k| k.chars().count()).max().unwrap_or(6).max(6);
    s += &format!(
        "{:<width$} {:>7} {:>12} {:>11} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
        "output", "count", "mean", "std", "min", "p05", "p50", "p95", "max"
    );
    for (name, o) in outputs {
        let q = &o["quantiles"];
        s += &format!(
            "{:<width$} {:>7} {:>12} {:>11} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
            name,
            o["count"].to_string(),
            num(&o["mean"], 4),
            num(&o["std"], 4),
            num(&o["min"], 4),
            num(&q["p05"], 4),
            num(&q["p50"], 4),
            num(&q["p95"], 4),
            num(&o["max"], 4),
        );
        let missing = o["missing"].as_u64().unwrap_or(0) + o["failed"].as_u64().unwrap_or(0);
        if missing > 0 {
            s += &format!("{:<width$}   ({missing} cases without a value)\n", "");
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
        s += "\nStandardized regression coefficients:\n";
        for (name, m) in src {
            if let (true, Some(note)) = (m["r_squared"].is_null(), m["note"].as_str()) {
                s += &format!("  {name}: {note}\n");
                continue;
            }
            s += &format!("  {name} (R² {}):", num(&m["r_squared"], 3));
            for (input, b) in m["coefficients"].as_object().into_iter().flatten() {
                s += &format!("  {input} {}", num(b, 3));
            }
            s += "\n";
        }
    }
    if let Some(sobol) = summary["sensitivity"]["sobol"].as_object() {
        s += "\nSobol indices (first order, total):\n";
        for (name, m) in sobol {
            s += &format!("  {name}:");
            for (input, v) in m["indices"].as_object().into_iter().flatten() {
                s += &format!("  {input} {} / {}", num(&v["first_order"], 3), num(&v["total"], 3));
            }
            s += "\n";
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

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
