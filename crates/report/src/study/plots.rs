//! The study's plots, from passes over its rows (`overturn_study::Pass`):
//! what they hold does not grow with the number of cases, except the columns
//! of a study made only of grids, whose line plots and heat map draw every case.

use overturn_study::{order::RankSelect, InputValue, Pass, Row, Status, Study};
use serde_json::Value;

/// One column of a study's cases for the plots of a grid, in case order.
#[derive(Debug, Clone, PartialEq, Default)]
struct PlotColumn {
    /// Column name (the input's or output's name).
    name: String,
    /// Unit, if the key or path says one.
    unit: Option<String>,
    /// Values; NaN where there is none (an output of a case that is not ok).
    /// For a column of strings or booleans: the index into `categories`.
    values: Vec<f64>,
    /// The distinct texts of a column of strings or booleans (empty for numbers).
    categories: Vec<String>,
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
/// The cumulative fraction is drawn at the ends of this many equal bins.
pub const CDF_BINS: usize = 1000;

/// The histogram of one output: its finite values' extremes, the quartiles
/// that set its bins, the bins' counts and the cumulative counts at the
/// ends of [`CDF_BINS`] finer bins.
#[derive(Debug, Clone)]
struct Distribution {
    cases: u64,
    n: u64,
    lo: f64,
    hi: f64,
    quartiles: Option<RankSelect>,
    /// The Freedman–Diaconis bins' counts, once the quartiles are known.
    counts: Vec<u64>,
    counted: bool,
    cdf: Vec<u64>,
}

impl Distribution {
    fn new() -> Distribution {
        Distribution {
            cases: 0,
            n: 0,
            lo: f64::NAN,
            hi: f64::NAN,
            quartiles: None,
            counts: Vec::new(),
            counted: false,
            cdf: Vec::new(),
        }
    }

    fn spread(&self) -> bool {
        self.n >= 2 && self.hi > self.lo
    }

    /// The rank of the quartile-like order statistic at `p` (nearest rank).
    fn rank(&self, p: f64) -> u64 {
        ((p * (self.n.max(1) - 1) as f64).round() as u64).min(self.n.saturating_sub(1))
    }

    /// Bins by the Freedman–Diaconis rule (5 to 60 of them).
    fn bins(&self) -> usize {
        if !self.spread() {
            return 1;
        }
        let q = self.quartiles.as_ref().expect("known once spread");
        let iqr = q.value(self.rank(0.75)) - q.value(self.rank(0.25));
        let width = 2.0 * iqr / (self.n as f64).cbrt();
        if width > 0.0 {
            (((self.hi - self.lo) / width).ceil() as usize).clamp(5, 60)
        } else {
            ((self.n as f64).sqrt().ceil() as usize).clamp(5, 60)
        }
    }

    fn bin(&self, x: f64, bins: usize) -> usize {
        let k = if self.hi > self.lo {
            ((x - self.lo) / ((self.hi - self.lo) / bins as f64)).floor() as usize
        } else {
            0
        };
        k.min(bins - 1)
    }

    fn first(&mut self, x: f64) {
        self.cases += 1;
        if x.is_finite() {
            self.n += 1;
            if self.n == 1 || x.total_cmp(&self.lo).is_lt() {
                self.lo = x;
            }
            if self.n == 1 || x.total_cmp(&self.hi).is_gt() {
                self.hi = x;
            }
        }
    }

    fn end_first(&mut self) {
        if self.spread() {
            let ranks = [self.rank(0.25), self.rank(0.75)];
            self.quartiles = Some(RankSelect::new(self.n, self.lo, self.hi, &ranks));
            self.cdf = vec![0; CDF_BINS];
        } else {
            self.counts = vec![self.n];
            self.counted = true;
        }
    }

    fn quartiles_known(&self) -> bool {
        self.quartiles.as_ref().is_none_or(RankSelect::done)
    }

    fn wants_pass(&self) -> bool {
        !self.counted
    }

    /// A later pass: the quartiles while they are not known, the fine
    /// cumulative counts with the first of them, then the bins' counts.
    fn later(&mut self, x: f64, first_later: bool) {
        if !x.is_finite() {
            return;
        }
        if first_later && !self.cdf.is_empty() {
            let k = self.bin(x, CDF_BINS);
            self.cdf[k] += 1;
        }
        if !self.quartiles_known() {
            self.quartiles.as_mut().expect("not known").push(x);
        } else if !self.counts.is_empty() {
            let k = self.bin(x, self.counts.len());
            self.counts[k] += 1;
        }
    }

    fn end_later(&mut self) {
        if !self.counts.is_empty() {
            self.counted = true;
        } else if let Some(q) = self.quartiles.as_mut().filter(|q| !q.done()) {
            q.end_pass();
        }
        if self.quartiles_known() && !self.counted && self.counts.is_empty() {
            self.counts = vec![0; self.bins()];
        }
    }

    fn histogram(&self, title: String, x_label: String, thresholds: Vec<(f64, String)>) -> crate::svg::Histogram {
        let mut acc = 0;
        let cdf = if self.cdf.is_empty() {
            // Every value equal (or none): a step at the one value.
            if self.n > 0 {
                vec![(self.lo, 1.0)]
            } else {
                Vec::new()
            }
        } else {
            let w = (self.hi - self.lo) / CDF_BINS as f64;
            self.cdf
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    acc += c;
                    let x = if k + 1 == CDF_BINS {
                        self.hi
                    } else {
                        self.lo + (k + 1) as f64 * w
                    };
                    (x, acc as f64 / self.n as f64)
                })
                .collect()
        };
        crate::svg::Histogram {
            title,
            x_label,
            n: self.n,
            range: (self.lo, self.hi),
            counts: self.counts.clone(),
            cdf,
            thresholds,
        }
    }
}

/// Every `step`-th case (in case order) with both values finite, for a scatter plot.
#[derive(Debug, Clone, Default)]
struct Scatter {
    qualifying: u64,
    step: u64,
    seen: u64,
    points: Vec<(f64, f64)>,
}

/// One input: whether every value is a number, and the finite ones' range.
#[derive(Debug, Clone)]
struct InputRange {
    numbers: bool,
    range: (f64, f64),
}

/// The plots of a study, read in passes over its rows ([`Pass`]), drawn by
/// [`Plotter::artifacts`] from them and the study's summary.
#[derive(Debug, Clone)]
pub struct Plotter {
    pass: u32,
    names: Vec<(String, Option<String>)>,
    n_inputs: usize,
    inputs: Vec<InputRange>,
    outputs: Vec<Distribution>,
    /// Per output, per input.
    scatter: Vec<Vec<Scatter>>,
    /// A grid study's inputs' values and outputs, every case.
    grid: Option<GridCases>,
}

/// Every case of a grid study: per input its values, per output its values (NaN: none).
#[derive(Debug, Clone)]
struct GridCases(Vec<Vec<InputValue>>, Vec<Vec<f64>>);

fn output_value(row: &Row, o: usize) -> f64 {
    match (row.status, row.outputs[o]) {
        (Status::Ok, Some(x)) => x,
        _ => f64::NAN,
    }
}

fn input_number(v: &InputValue) -> f64 {
    match v {
        InputValue::Number(x) => *x,
        _ => f64::NAN,
    }
}

impl Plotter {
    /// Nothing read yet.
    pub fn new(study: &Study) -> Plotter {
        let cols = overturn_study::table::columns(study);
        let n_inputs = study.inputs().len();
        let n_outputs = study.output_names().len();
        let grid_only = study.inputs().iter().all(|i| i.kind == "grid");
        let pure_grid = !study.is_sobol() && n_inputs > 0 && grid_only;
        Plotter {
            pass: 0,
            names: cols[1..1 + n_inputs + n_outputs]
                .iter()
                .map(|c| (c.name.clone(), c.unit.map(str::to_string)))
                .collect(),
            n_inputs,
            inputs: vec![
                InputRange {
                    numbers: true,
                    range: (f64::INFINITY, f64::NEG_INFINITY),
                };
                n_inputs
            ],
            outputs: vec![Distribution::new(); n_outputs],
            scatter: vec![vec![Scatter::default(); n_inputs]; n_outputs],
            grid: pure_grid.then(|| GridCases(vec![Vec::new(); n_inputs], vec![Vec::new(); n_outputs])),
        }
    }

    fn first_pass(&mut self, row: &Row) {
        for (j, v) in row.inputs.iter().enumerate() {
            let r = &mut self.inputs[j];
            r.numbers &= matches!(v, InputValue::Number(_));
            let x = input_number(v);
            if x.is_finite() {
                r.range = (r.range.0.min(x), r.range.1.max(x));
            }
        }
        for (o, d) in self.outputs.iter_mut().enumerate() {
            let y = output_value(row, o);
            d.first(y);
            for (j, s) in self.scatter[o].iter_mut().enumerate() {
                s.qualifying += u64::from(y.is_finite() && input_number(&row.inputs[j]).is_finite());
            }
        }
        if let Some(GridCases(inputs, outputs)) = &mut self.grid {
            for (c, v) in inputs.iter_mut().zip(&row.inputs) {
                c.push(v.clone());
            }
            for (o, c) in outputs.iter_mut().enumerate() {
                c.push(output_value(row, o));
            }
        }
    }

    /// The SVG files (paths relative to the study directory), given the
    /// study's summary (`overturn.study-summary.v1`) once every pass is read:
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
    pub fn artifacts(self, summary: &Value) -> Vec<crate::Artifact> {
        use crate::svg::{LinePlot, Series};
        let mut out = Vec::new();
        let zip = summary["design"]["combine"].as_str() == Some("zip");
        let label = |(name, unit): &(String, Option<String>)| match unit {
            Some(u) => format!("{name} ({u})"),
            None => name.clone(),
        };
        let grid = self.grid.map(|GridCases(inputs, outputs)| {
            let inputs: Vec<PlotColumn> = inputs
                .into_iter()
                .zip(&self.names)
                .map(|(values, (name, unit))| category_column(name, unit, values))
                .collect();
            let outputs: Vec<PlotColumn> = outputs
                .into_iter()
                .zip(&self.names[self.n_inputs..])
                .map(|(values, (name, unit))| PlotColumn {
                    name: name.clone(),
                    unit: unit.clone(),
                    values,
                    categories: Vec::new(),
                })
                .collect();
            (inputs, outputs)
        });
        for (o, d) in self.outputs.iter().enumerate() {
            let names = &self.names[self.n_inputs + o];
            let name = &names.0;
            let stem = file_part(name);
            let thresholds = thresholds(&summary["outputs"][name]);
            out.push(crate::Artifact::new(
                format!("{stem}-histogram.svg"),
                d.histogram(
                    format!("{name}: distribution over {} of {} cases", d.n, d.cases),
                    label(names),
                    thresholds.clone(),
                )
                .to_svg(),
            ));
            for (j, x) in self.inputs.iter().enumerate() {
                // A numeric column: numbers only, and some of them finite.
                if !x.numbers || x.range.0 > x.range.1 {
                    continue;
                }
                let x_names = &self.names[j];
                let mut plot = match &grid {
                    Some((inputs, outputs)) => grid_lines(&outputs[o], &inputs[j], j, inputs, zip, thresholds.len()),
                    None => {
                        let s = &self.scatter[o][j];
                        let series = if s.step > 1 {
                            format!("every {} of {} cases", ordinal(s.step), s.qualifying)
                        } else {
                            format!("{} cases", s.qualifying)
                        };
                        LinePlot::new(format!("{name} against {}", x_names.0), label(x_names), label(names))
                            .with_series(Series::new(series, s.points.clone()).markers())
                    }
                };
                for (t, l) in &thresholds {
                    let pts = vec![(x.range.0, *t), (x.range.1, *t)];
                    plot = plot.with_series(Series::new(format!("threshold {l}"), pts).dashed());
                }
                plot.include_zero = false;
                out.push(crate::Artifact::new(
                    format!("{stem}-vs-{}.svg", file_part(&x_names.0)),
                    plot.to_svg(),
                ));
            }
            if let Some((inputs, outputs)) = &grid {
                if !zip && inputs.len() == 2 && inputs.iter().all(|i| i.numeric()) {
                    out.push(heat_map(&stem, &outputs[o], inputs));
                }
            }
            out.extend(sensitivity(summary, &stem, name));
        }
        number_repeated_paths(&mut out);
        out
    }
}

/// An output's thresholds from its summary, with their probabilities as labels.
fn thresholds(stats: &Value) -> Vec<(f64, String)> {
    stats["exceedance"]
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
        .collect()
}

/// A grid input's column: numbers, or (any value not a number) each value's
/// text numbered in the order of first appearance.
fn category_column(name: &str, unit: &Option<String>, values: Vec<InputValue>) -> PlotColumn {
    let mut c = PlotColumn {
        name: name.to_string(),
        unit: unit.clone(),
        values: Vec::with_capacity(values.len()),
        categories: Vec::new(),
    };
    if values.iter().all(|v| matches!(v, InputValue::Number(_))) {
        c.values = values.iter().map(input_number).collect();
        return c;
    }
    for v in &values {
        let t = match v {
            InputValue::Number(x) => x.to_string(),
            InputValue::Text(s) => s.clone(),
            InputValue::Bool(b) => b.to_string(),
        };
        let k = c.categories.iter().position(|n| *n == t).unwrap_or_else(|| {
            c.categories.push(t);
            c.categories.len() - 1
        });
        c.values.push(k as f64);
    }
    c
}

impl Pass for Plotter {
    fn wants_pass(&self) -> bool {
        // The scatter plots take their points in the second pass, whatever the histograms need.
        let points = self.pass == 1 && self.grid.is_none() && self.scatter.iter().flatten().any(|s| s.qualifying > 0);
        self.pass == 0 || points || self.outputs.iter().any(Distribution::wants_pass)
    }

    fn row(&mut self, row: &Row) {
        if self.pass == 0 {
            self.first_pass(row);
            return;
        }
        let first_later = self.pass == 1;
        for (o, d) in self.outputs.iter_mut().enumerate() {
            let y = output_value(row, o);
            if d.wants_pass() {
                d.later(y, first_later);
            }
            if first_later && y.is_finite() {
                for (j, s) in self.scatter[o].iter_mut().enumerate() {
                    let x = input_number(&row.inputs[j]);
                    if x.is_finite() {
                        if s.seen % s.step == 0 {
                            s.points.push((x, y));
                        }
                        s.seen += 1;
                    }
                }
            }
        }
    }

    fn end_pass(&mut self) {
        if self.pass == 0 {
            for d in &mut self.outputs {
                d.end_first();
            }
            for s in self.scatter.iter_mut().flatten() {
                s.step = s.qualifying.div_ceil(SCATTER_POINTS as u64).max(1);
            }
        } else {
            for d in self.outputs.iter_mut().filter(|d| d.wants_pass()) {
                d.end_later();
            }
        }
        self.pass += 1;
    }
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
/// Names that differ only in characters a file name cannot hold (`angle/right`
/// and `angle_right`) give the same file: the later ones are numbered
/// (`-2.svg`, `-3.svg`, in the outputs' order) so that none overwrites another.
fn number_repeated_paths(artifacts: &mut [crate::Artifact]) {
    let mut seen = std::collections::HashSet::new();
    for a in artifacts {
        let stem = a.path.strip_suffix(".svg").unwrap_or(&a.path).to_string();
        let mut k = 1;
        while !seen.insert(a.path.clone()) {
            k += 1;
            a.path = format!("{stem}-{k}.svg");
        }
    }
}

/// `2nd`, `3rd`, `11th`, `21st`.
fn ordinal(n: u64) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

fn sensitivity(summary: &Value, stem: &str, name: &str) -> Option<crate::Artifact> {
    use crate::svg::{BarChart, Bars};
    // No fit (zip grids, a constant output): no tornado.
    let src = summary["sensitivity"]["src"][name]["coefficients"]
        .as_object()
        .filter(|m| m.values().any(|v| v.is_number()));
    let sob = summary["sensitivity"]["sobol"][name]["indices"].as_object();
    // An input that is no number has no coefficient but a correlation ratio: its bar is
    // η = √η², which a linear input's |β| equals (both the root of its variance share).
    let eta: Option<Vec<(String, f64)>> = summary["sensitivity"]["src"][name]["eta_squared"]
        .as_object()
        .map(|m| {
            m.iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_f64()?.max(0.0).sqrt())))
                .collect::<Vec<_>>()
        })
        .filter(|e| !e.is_empty());
    let eta_of = |n: &str| eta.iter().flatten().find(|(k, _)| k == n).map(|&(_, v)| v);
    if src.is_none() && sob.is_none() && eta.is_none() {
        return None;
    }
    {
        let mut names: Vec<String> = match src.or(sob) {
            Some(m) => m.keys().cloned().collect(),
            None => summary["sensitivity"]["src"][name]["coefficients"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(k, _)| k.clone())
                .collect(),
        };
        let size = |n: &String| {
            src.and_then(|m| m[n].as_f64())
                .or_else(|| eta_of(n))
                .or_else(|| sob.and_then(|m| m[n]["total"].as_f64()))
                .unwrap_or(0.0)
                .abs()
        };
        names.sort_by(|a, b| size(b).total_cmp(&size(a)));
        let mut series = Vec::new();
        if let Some(m) = src {
            let r2 = summary["sensitivity"]["src"][name]["r_squared"].as_f64();
            series.push(Bars {
                name: format!(
                    "SRC β (R² {}{})",
                    r2.map(|r| crate::text::f(r, 3)).unwrap_or("—".into()),
                    if eta.is_some() { " of the numbers" } else { "" }
                ),
                values: names.iter().map(|n| m[n].as_f64().unwrap_or(f64::NAN)).collect(),
                intervals: None,
            });
        }
        if eta.is_some() {
            series.push(Bars {
                name: "η = √η² (input of no number)".into(),
                values: names.iter().map(|n| eta_of(n).unwrap_or(f64::NAN)).collect(),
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
                title: format!("Sensitivity of {}", name),
                x_label: if eta.is_some() {
                    "standardized coefficient, correlation ratio or index (–)".into()
                } else {
                    "standardized coefficient or index (–)".into()
                },
                categories: names,
                series,
            }
            .to_svg(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_study::{finish_passes, summarize, BaseFiles, StudyFile};

    fn artifacts(ys: impl Fn(u64) -> f64) -> Vec<crate::Artifact> {
        let file = StudyFile::from_toml_str(
            "schema = \"overturn.study.v1\"\nname = \"p\"\ntractor = \"t.toml\"\nanalysis = \"static\"\n\
             samples = 300\nseed = 3\n[[vary]]\nkey = \"tractor:a\"\nnormal = { mean = 1.0, std = 0.1 }\n\
             [[output]]\npath = \"y\"\n",
        )
        .unwrap();
        let base = BaseFiles {
            tractor: "a = 1.0\n".into(),
            ..Default::default()
        };
        let study = Study::new(file, base).unwrap();
        let rows: Vec<Row> = (0..study.case_count())
            .map(|i| {
                let case = study.case(i);
                Row {
                    case: i,
                    inputs: case.values.clone(),
                    outputs: vec![Some(ys(i))],
                    status: Status::Ok,
                    message: String::new(),
                }
            })
            .collect();
        let summary = summarize(&study, &rows).unwrap();
        let mut p = Plotter::new(&study);
        finish_passes(&mut rows.as_slice(), &mut [&mut p]).unwrap();
        p.artifacts(&summary)
    }

    #[test]
    fn ordinals_read_as_english() {
        let got: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101, 111].map(ordinal).to_vec();
        assert_eq!(
            got,
            ["1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st", "111th"]
        );
    }

    /// An input that is no number is in the tornado by its correlation ratio: the
    /// front-loader example's bucket position (η² 0.966) above the loader's mass
    /// (β −0.079), and a study of such inputs alone gets a tornado at all.
    #[test]
    fn inputs_of_no_number_are_in_the_tornado() {
        let summary = serde_json::json!({"sensitivity": {"src": {"y": {
            "r_squared": 0.006,
            "coefficients": {"loader_kg": -0.079, "bucket": null},
            "eta_squared": {"bucket": 0.966},
        }}}});
        let svg = sensitivity(&summary, "y", "y").unwrap().contents;
        assert!(svg.contains("η = √η² (input of no number)"), "{svg}");
        assert!(svg.contains("R² 0.006 of the numbers"), "{svg}");
        let (bucket, mass) = (svg.find(">bucket<").unwrap(), svg.find(">loader_kg<").unwrap());
        assert!(bucket < mass, "sorted by size: η 0.983 above |β| 0.079");
        let alone = serde_json::json!({"sensitivity": {"src": {"y": {
            "r_squared": null,
            "coefficients": {"soil": null},
            "eta_squared": {"soil": 0.5},
            "note": "no fit",
        }}}});
        let svg = sensitivity(&alone, "y", "y").unwrap().contents;
        assert!(svg.contains(">soil<") && !svg.contains("SRC β"), "{svg}");
        assert!(!svg.contains("no value"), "{svg}");
    }

    /// Two outputs whose names give the same file name keep a file each.
    #[test]
    fn repeated_plot_paths_are_numbered() {
        let mut a: Vec<crate::Artifact> = [
            "angle_right-histogram.svg",
            "x.svg",
            "angle_right-histogram.svg",
            "angle_right-histogram.svg",
        ]
        .map(|p| crate::Artifact::new(p, ""))
        .to_vec();
        number_repeated_paths(&mut a);
        let paths: Vec<&str> = a.iter().map(|a| a.path.as_str()).collect();
        assert_eq!(
            paths,
            [
                "angle_right-histogram.svg",
                "x.svg",
                "angle_right-histogram-2.svg",
                "angle_right-histogram-3.svg"
            ]
        );
    }

    fn svg<'a>(a: &'a [crate::Artifact], suffix: &str) -> &'a str {
        &a.iter().find(|a| a.path.ends_with(suffix)).unwrap().contents
    }

    /// Every case is a point of the scatter plot, whether the output varies
    /// (the histogram takes passes of its own) or not (it takes none).
    #[test]
    fn scatter_plots_have_every_point_whatever_the_histogram_needs() {
        for ys in [|i: u64| 40.0 + (i % 7) as f64, |_: u64| 40.0] {
            let a = artifacts(ys);
            let scatter = svg(&a, "-vs-tractor_a.svg");
            assert_eq!(
                scatter.matches("<circle").count(),
                300 + 1,
                "a point per case and the legend's"
            );
            let hist = svg(&a, "-histogram.svg");
            assert!(hist.contains("distribution over 300 of 300 cases"));
        }
    }
}
