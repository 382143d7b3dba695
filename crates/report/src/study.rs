//! Output of `overturn study`: the summary (`overturn.study-summary.v1`) as a
//! text table, and the plots. The summary itself is built by `overturn-study`;
//! this module reads it as JSON and the table as plain columns
//! ([`PlotColumn`]), so that it depends on no study code.

use serde_json::Value;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64()
        .map(|x| crate::text::f(x, digits))
        .unwrap_or_else(|| "—".into())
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
        "analysis {}, {} cases ({} grid points × {} samples, {}{})\n",
        summary["analysis"].as_str().unwrap_or(""),
        d["cases"],
        d["grid_points"],
        d["samples"],
        d["sampling"].as_str().unwrap_or(""),
        if d["sobol"].as_bool() == Some(true) {
            ", Sobol design"
        } else {
            ""
        }
    );
    let c = &summary["cases"];
    s += &format!(
        "cases: {} ok, {} invalid, {} failed\n\n",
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

/// One column of a study's cases for the plots, in case order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotColumn {
    /// Column name (the input's or output's name).
    pub name: String,
    /// Unit, if the key or path says one.
    pub unit: Option<String>,
    /// Values; NaN where there is none (an output of a case that is not ok).
    /// For a column of strings or booleans: the index into `categories`.
    pub values: Vec<f64>,
    /// The distinct texts of a column of strings or booleans (empty for numbers).
    pub categories: Vec<String>,
}

impl PlotColumn {
    fn label(&self) -> String {
        match &self.unit {
            Some(u) => format!("{} ({u})", self.name),
            None => self.name.clone(),
        }
    }

    fn numeric(&self) -> bool {
        self.categories.is_empty() && self.values.iter().any(|v| v.is_finite())
    }

    fn text(&self, v: f64) -> String {
        if self.categories.is_empty() {
            crate::text::f(v, 6)
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            self.categories.get(v as usize).cloned().unwrap_or_default()
        }
    }
}

/// A file name part from a column name: letters, digits, `.`, `-`, `_`.
fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// At most this many points in a scatter plot (every k-th case beyond it).
pub const SCATTER_POINTS: usize = 4000;
/// At most this many lines (colours, thresholds included) in a plot of a grid.
pub const GRID_LINES: usize = 6;

/// The study's plots as SVG files (paths relative to the study directory):
///
/// - `OUTPUT-histogram.svg`: histogram and cumulative fraction of each output,
///   its thresholds marked;
/// - `OUTPUT-vs-INPUT.svg`: the output against each numeric input: lines for a
///   grid (one per combination of the other grid inputs, at most
///   [`GRID_LINES`] with the thresholds), points for sampled inputs (at most
///   [`SCATTER_POINTS`]);
/// - `OUTPUT-heatmap.svg` for a factorial grid of exactly two numeric inputs;
/// - `OUTPUT-sensitivity.svg`: a tornado of the standardized regression
///   coefficients and, for a Sobol study, the first-order and total indices
///   with their 95 % intervals.
///
/// `summary` is the study's `overturn.study-summary.v1`; `inputs` and
/// `outputs` are the table's columns in its order.
pub fn plots(summary: &Value, inputs: &[PlotColumn], outputs: &[PlotColumn]) -> Vec<crate::Artifact> {
    use crate::svg::{Histogram, LinePlot, Series};
    let mut out = Vec::new();
    let info = summary["inputs"].as_array().cloned().unwrap_or_default();
    let is_grid = |j: usize| info.get(j).and_then(|i| i["kind"].as_str()) == Some("grid");
    let sobol = summary["design"]["sobol"].as_bool() == Some(true);
    let pure_grid = !sobol && !inputs.is_empty() && (0..inputs.len()).all(is_grid);
    // Zipped grids move together: one line, not one per value of the others.
    let zip = summary["design"]["combine"].as_str() == Some("zip");
    let n_cases = outputs.first().map(|o| o.values.len()).unwrap_or(0);
    for o in outputs {
        let stem = file_part(&o.name);
        let stats = &summary["outputs"][&o.name];
        let thresholds: Vec<(f64, String)> = stats["exceedance"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|e| {
                let (side, t) = match (e["below"].as_f64(), e["above"].as_f64()) {
                    (Some(t), _) => ("<", t),
                    (_, Some(t)) => (">", t),
                    _ => return None,
                };
                let p = e["probability"]
                    .as_f64()
                    .map(|p| crate::text::f(p, 4))
                    .unwrap_or("—".into());
                Some((t, format!("P({side} {t}) = {p}")))
            })
            .collect();
        let ok = o.values.iter().filter(|v| v.is_finite()).count();
        out.push(crate::Artifact::new(
            format!("{stem}-histogram.svg"),
            Histogram {
                title: format!("{}: distribution over {ok} of {n_cases} cases", o.name),
                x_label: o.label(),
                values: o.values.clone(),
                thresholds: thresholds.clone(),
            }
            .to_svg(),
        ));
        let threshold_series = |x0: f64, x1: f64| -> Vec<Series> {
            thresholds
                .iter()
                .map(|(t, label)| Series::new(format!("threshold {label}"), vec![(x0, *t), (x1, *t)]).dashed())
                .collect()
        };
        for (j, x) in inputs.iter().enumerate() {
            if !x.numeric() {
                continue;
            }
            let finite_x = x.values.iter().copied().filter(|v| v.is_finite());
            let (x0, x1) = finite_x.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            let mut plot = if pure_grid {
                grid_lines(o, x, j, inputs, zip, thresholds.len())
            } else {
                let idx: Vec<usize> = (0..n_cases)
                    .filter(|&c| x.values[c].is_finite() && o.values[c].is_finite())
                    .collect();
                let step = idx.len().div_ceil(SCATTER_POINTS).max(1);
                let pts: Vec<(f64, f64)> = idx.iter().step_by(step).map(|&c| (x.values[c], o.values[c])).collect();
                let name = if step > 1 {
                    format!("every {step}th of {} cases", idx.len())
                } else {
                    format!("{} cases", idx.len())
                };
                LinePlot::new(format!("{} against {}", o.name, x.name), x.label(), o.label())
                    .with_series(Series::new(name, pts).markers())
            };
            if x0.is_finite() {
                for s in threshold_series(x0, x1) {
                    plot = plot.with_series(s);
                }
            }
            plot.include_zero = false;
            out.push(crate::Artifact::new(
                format!("{stem}-vs-{}.svg", file_part(&x.name)),
                plot.to_svg(),
            ));
        }
        if pure_grid && !zip && inputs.len() == 2 && inputs.iter().all(|i| i.numeric()) {
            out.push(heat_map(&stem, o, inputs));
        }
        out.extend(sensitivity(summary, &stem, o));
    }
    out
}

/// One line per combination of the other grid inputs (`zip`: one line),
/// at most [`GRID_LINES`] less the thresholds' colours.
fn grid_lines(
    o: &PlotColumn,
    x: &PlotColumn,
    j: usize,
    inputs: &[PlotColumn],
    zip: bool,
    thresholds: usize,
) -> crate::svg::LinePlot {
    use crate::svg::{LinePlot, Series};
    // A line of a grid plot: the other inputs' values (bits) and its points.
    type Line = (Vec<u64>, Vec<(f64, f64)>);
    let n_cases = o.values.len();
    // One line per combination of the other grid inputs.
    let others: Vec<usize> = (0..inputs.len()).filter(|&k| k != j && !zip).collect();
    let mut groups: Vec<Line> = Vec::new();
    for c in 0..n_cases {
        let key: Vec<u64> = others.iter().map(|&k| inputs[k].values[c].to_bits()).collect();
        let p = (x.values[c], o.values[c]);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(p),
            None => groups.push((key, vec![p])),
        }
    }
    let total = groups.len();
    // The thresholds' colours count towards the six.
    let most = GRID_LINES.saturating_sub(thresholds).max(2);
    let shown: Vec<usize> = if total <= most {
        (0..total).collect()
    } else {
        (0..most).map(|i| i * (total - 1) / (most - 1)).collect()
    };
    let title = if total > most {
        format!("{} against {} ({most} of {total} lines)", o.name, x.name)
    } else {
        format!("{} against {}", o.name, x.name)
    };
    let mut plot = LinePlot::new(title, x.label(), o.label());
    for &g in &shown {
        let (key, pts) = &groups[g];
        let mut pts = pts.clone();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let name = if others.is_empty() {
            "cases".to_string()
        } else {
            others
                .iter()
                .zip(key)
                .map(|(&k, b)| format!("{} = {}", inputs[k].name, inputs[k].text(f64::from_bits(*b))))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let single = pts.len() == 1;
        let s = Series::new(name, pts);
        plot = plot.with_series(if single { s.markers() } else { s });
    }
    plot
}

/// The output over the two inputs of a two-input grid.
fn heat_map(stem: &str, o: &PlotColumn, inputs: &[PlotColumn]) -> crate::Artifact {
    use crate::svg::HeatMap;
    let n_cases = o.values.len();
    let distinct = |c: &PlotColumn| {
        let mut v: Vec<f64> = c.values.clone();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (ys, xs) = (distinct(&inputs[0]), distinct(&inputs[1]));
    let mut z = vec![vec![f64::NAN; xs.len()]; ys.len()];
    for c in 0..n_cases {
        let ix = xs.iter().position(|&v| v == inputs[1].values[c]);
        let iy = ys.iter().position(|&v| v == inputs[0].values[c]);
        if let (Some(ix), Some(iy)) = (ix, iy) {
            z[iy][ix] = o.values[c];
        }
    }
    crate::Artifact::new(
        format!("{stem}-heatmap.svg"),
        HeatMap {
            title: format!("{} over {} and {}", o.name, inputs[1].name, inputs[0].name),
            x_label: inputs[1].label(),
            y_label: inputs[0].label(),
            value_label: o.label(),
            xs,
            ys,
            z,
        }
        .to_svg(),
    )
}

/// The sensitivity coefficients and indices of one output as bars; none
/// without a fit (zip grids, a constant output).
fn sensitivity(summary: &Value, stem: &str, o: &PlotColumn) -> Option<crate::Artifact> {
    use crate::svg::{BarChart, Bars};
    // No fit (zip grids, a constant output): no tornado.
    let src = summary["sensitivity"]["src"][&o.name]["coefficients"]
        .as_object()
        .filter(|m| m.values().any(|v| v.is_number()));
    let sob = summary["sensitivity"]["sobol"][&o.name]["indices"].as_object();
    if src.is_none() && sob.is_none() {
        return None;
    }
    {
        let mut names: Vec<String> = src.or(sob).into_iter().flatten().map(|(k, _)| k.clone()).collect();
        let size = |n: &String| {
            src.and_then(|m| m[n].as_f64())
                .or_else(|| sob.and_then(|m| m[n]["total"].as_f64()))
                .unwrap_or(0.0)
                .abs()
        };
        names.sort_by(|a, b| size(b).total_cmp(&size(a)));
        let mut series = Vec::new();
        if let Some(m) = src {
            let r2 = summary["sensitivity"]["src"][&o.name]["r_squared"].as_f64();
            series.push(Bars {
                name: format!("SRC β (R² {})", r2.map(|r| crate::text::f(r, 3)).unwrap_or("—".into())),
                values: names.iter().map(|n| m[n].as_f64().unwrap_or(f64::NAN)).collect(),
                intervals: None,
            });
        }
        if let Some(m) = sob {
            for (key, label) in [("first_order", "first-order S"), ("total", "total S_T")] {
                let ci = names
                    .iter()
                    .map(|n| {
                        let c = &m[n][format!("{key}_ci95")];
                        (c[0].as_f64().unwrap_or(f64::NAN), c[1].as_f64().unwrap_or(f64::NAN))
                    })
                    .collect();
                series.push(Bars {
                    name: format!("{label} (95 % interval)"),
                    values: names.iter().map(|n| m[n][key].as_f64().unwrap_or(f64::NAN)).collect(),
                    intervals: Some(ci),
                });
            }
        }
        Some(crate::Artifact::new(
            format!("{stem}-sensitivity.svg"),
            BarChart {
                title: format!("Sensitivity of {}", o.name),
                x_label: "standardized coefficient or index (–)".into(),
                categories: names,
                series,
            }
            .to_svg(),
        ))
    }
}
