//! The study summary (`overturn.study-summary.v1`): statistics per output,
//! exceedance probabilities with Wilson intervals, and sensitivities.
//!
//! Every sum runs over the rows in case order, so the summary is bit-identical
//! for any thread count, shard split or resume; it is built in passes over the
//! rows ([`Summarizer`]), so that a study of any size is summarised in memory
//! that does not grow with its number of cases.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use rand_core::RngCore;
use serde_json::{json, Map, Value};

use crate::design::{InputInfo, InputValue, Study, STREAM_BOOTSTRAP};
use crate::error::StudyError;
use crate::file::Sampling;
use crate::order::{quantile_ranks, RankSelect};
use crate::passes::{finish_passes, Pass};
use crate::run::{Row, Status};

/// Schema tag of the summary document.
pub const SUMMARY_SCHEMA: &str = "overturn.study-summary.v1";

/// The quantile levels of every output, in percent.
pub const QUANTILE_LEVELS: [f64; 7] = [1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0];

/// Bootstrap resamples for the Sobol indices' intervals.
pub const BOOTSTRAP_RESAMPLES: usize = 1000;

/// z for a two-sided 95 % interval: Φ⁻¹(0.975).
const Z95: f64 = 1.959963984540054;

fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// Quantile of sorted data by linear interpolation between order statistics
/// (Hyndman & Fan 1996, type 7, the default of R and NumPy): h = (n−1)p,
/// q = x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = (n - 1) as f64 * p;
            let lo = (h.floor() as usize).min(n - 1);
            let hi = (lo + 1).min(n - 1);
            sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
        }
    }
}

/// Wilson score interval (Wilson 1927) for `k` successes in `n` trials at 95 %.
pub fn wilson_interval(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    wilson_at(k as f64 / n as f64, n as f64)
}

/// The Wilson interval of a fraction `p` over `n` independent trials (`n`
/// need not be whole: the draws a pooled fraction rests on).
fn wilson_at(p: f64, n: f64) -> (f64, f64) {
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Σ in order, from −0.0 as `Iterator::sum` does.
fn sum(x: impl Iterator<Item = f64>) -> f64 {
    x.fold(-0.0, |a, v| a + v)
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = sum(x.iter().copied()) / n as f64;
    (mean, std_from(sum(x.iter().map(|v| (v - mean).powi(2))), n as u64))
}

/// The sample standard deviation from the sum of squared deviations.
fn std_from(ssd: f64, n: u64) -> f64 {
    if n > 1 {
        (ssd / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    }
}

/// How a case ended and its value of one output.
type CaseValue = (Status, Option<f64>);

/// The statistics of one output over some cases, in passes: the counts,
/// sum and extremes; the squared deviations; then the quantiles' order
/// statistics, exactly (`order`), in as many passes as they take.
#[derive(Debug, Clone)]
struct Stats {
    pass: u32,
    failed: u64,
    missing: u64,
    n: u64,
    sum: f64,
    min: f64,
    max: f64,
    below: Option<(f64, u64)>,
    above: Option<(f64, u64)>,
    mean: f64,
    ssd: f64,
    select: Option<RankSelect>,
}

impl Stats {
    fn new(below: Option<f64>, above: Option<f64>) -> Stats {
        Stats {
            pass: 0,
            failed: 0,
            missing: 0,
            n: 0,
            sum: -0.0,
            min: f64::NAN,
            max: f64::NAN,
            below: below.map(|t| (t, 0)),
            above: above.map(|t| (t, 0)),
            mean: f64::NAN,
            ssd: -0.0,
            select: None,
        }
    }

    fn wants_pass(&self) -> bool {
        match self.pass {
            0 => true,
            1 => self.n > 0,
            _ => self.select.as_ref().is_some_and(|s| !s.done()),
        }
    }

    fn row(&mut self, status: Status, value: Option<f64>) {
        if self.pass == 0 {
            match (status, value) {
                (Status::Ok, Some(x)) => {
                    self.n += 1;
                    self.sum += x;
                    if self.n == 1 || x.total_cmp(&self.min).is_lt() {
                        self.min = x;
                    }
                    if self.n == 1 || x.total_cmp(&self.max).is_gt() {
                        self.max = x;
                    }
                    if let Some((t, k)) = &mut self.below {
                        *k += u64::from(x < *t);
                    }
                    if let Some((t, k)) = &mut self.above {
                        *k += u64::from(x > *t);
                    }
                }
                (Status::Ok, None) => self.missing += 1,
                _ => self.failed += 1,
            }
        } else if let (Status::Ok, Some(x)) = (status, value) {
            if self.pass == 1 {
                self.ssd += (x - self.mean).powi(2);
            }
            if let Some(s) = self.select.as_mut().filter(|s| !s.done()) {
                s.push(x);
            }
        }
    }

    fn end_pass(&mut self) {
        if self.pass == 0 && self.n > 0 {
            self.mean = self.sum / self.n as f64;
            let ranks: Vec<u64> = QUANTILE_LEVELS
                .iter()
                .flat_map(|p| {
                    let (lo, hi, _) = quantile_ranks(self.n, p / 100.0);
                    [lo, hi]
                })
                .collect();
            self.select = Some(RankSelect::new(self.n, self.min, self.max, &ranks));
        } else if let Some(s) = self.select.as_mut().filter(|s| !s.done()) {
            s.end_pass();
        }
        self.pass += 1;
    }

    fn quantile(&self, p: f64) -> f64 {
        let Some(s) = &self.select else {
            return f64::NAN;
        };
        let (lo, hi, frac) = quantile_ranks(self.n, p);
        let (a, b) = (s.value(lo), s.value(hi));
        // As `quantile_sorted` computes it, bit for bit.
        match self.n {
            0 => f64::NAN,
            1 => a,
            _ => a + frac * (b - a),
        }
    }

    fn std(&self) -> f64 {
        std_from(self.ssd, self.n)
    }

    /// Every pass, over values held in memory (a grid point's draws).
    fn of(values: &[CaseValue], below: Option<f64>, above: Option<f64>) -> Stats {
        let mut s = Stats::new(below, above);
        while s.wants_pass() {
            values.iter().for_each(|&(st, v)| s.row(st, v));
            s.end_pass();
        }
        s
    }

    /// The statistics as JSON; `with_sem`: the standard error of the mean (a
    /// Monte Carlo sample). `sharing`: how many cases share each draw (the
    /// grid points of a grid × Monte Carlo design, which pools correlated
    /// cases): an exceedance interval counts the draws, `n / sharing`, not
    /// the cases. That is conservative: the fraction over the grid of one
    /// draw varies at most as much as one case's indicator.
    fn to_json(&self, path: &str, with_sem: bool, sharing: u64) -> Value {
        let n = self.n;
        let mut q = Map::new();
        for p in QUANTILE_LEVELS {
            q.insert(format!("p{:02}", p as u32), num(self.quantile(p / 100.0)));
        }
        let mut exceed = Vec::new();
        for (side, t) in [("below", self.below), ("above", self.above)] {
            if let Some((t, k)) = t {
                let (lo, hi) = match sharing {
                    1 => wilson_interval(k, n),
                    _ if n == 0 => (f64::NAN, f64::NAN),
                    g => wilson_at(k as f64 / n as f64, n as f64 / g as f64),
                };
                exceed.push(json!({
                    side: t,
                    "count": k,
                    "probability": if n > 0 { num(k as f64 / n as f64) } else { Value::Null },
                    "ci95": [num(lo), num(hi)],
                }));
            }
        }
        let mut m = Map::new();
        m.insert("path".into(), json!(path));
        m.insert("count".into(), json!(n));
        m.insert("missing".into(), json!(self.missing));
        m.insert("failed".into(), json!(self.failed));
        m.insert("mean".into(), num(self.mean));
        m.insert("std".into(), num(self.std()));
        m.insert("min".into(), num(self.min));
        m.insert("max".into(), num(self.max));
        m.insert("quantiles".into(), Value::Object(q));
        if with_sem {
            m.insert("standard_error_of_mean".into(), num(self.std() / (n as f64).sqrt()));
        }
        m.insert("exceedance".into(), Value::Array(exceed));
        Value::Object(m)
    }
}

/// Standardized regression coefficients: least squares of the standardized
/// output on the standardized numeric inputs, β = R_xx⁻¹ r_xy, with R².
/// For a linear model with independent inputs, βⱼ² is input j's share of the
/// variance. This is the estimator of the summary's `src` section for
/// columns held in memory; the summary computes the same sums in passes.
pub fn standardized_regression(x: &[Vec<f64>], y: &[f64]) -> Option<(Vec<f64>, f64)> {
    let mut r = Regression::new(x.len(), y.len() as u64);
    let rows = |r: &mut Regression| (0..y.len()).for_each(|i| r.row(|j| x[j][i], y[i]));
    rows(&mut r);
    r.end_pass(f64::NAN, f64::NAN);
    let (my, sy) = mean_std(y);
    while r.wants_pass() {
        rows(&mut r);
        r.end_pass(my, sy);
    }
    r.fit
}

/// The regression of one output on `k` inputs over `n` cases, in three
/// passes: the inputs' means, their deviations, then the normal equations;
/// a fourth for the residuals.
#[derive(Debug, Clone)]
struct Regression {
    pass: u32,
    k: usize,
    n: u64,
    sums: Vec<f64>,
    ssd: Vec<f64>,
    moments: Vec<(f64, f64)>,
    moments_y: (f64, f64),
    finite: bool,
    /// Row-major k×k, the lower triangle summed.
    a: Vec<f64>,
    b: Vec<f64>,
    beta: Vec<f64>,
    ss_res: f64,
    ss_tot: f64,
    /// Still possible: enough cases, a varying output, finite standardized values.
    possible: bool,
    fit: Option<(Vec<f64>, f64)>,
}

impl Regression {
    fn new(k: usize, n: u64) -> Regression {
        Regression {
            pass: 0,
            k,
            n,
            sums: vec![-0.0; k],
            ssd: vec![-0.0; k],
            moments: Vec::new(),
            moments_y: (f64::NAN, f64::NAN),
            finite: true,
            a: vec![-0.0; k * k],
            b: vec![-0.0; k],
            beta: Vec::new(),
            ss_res: -0.0,
            ss_tot: -0.0,
            possible: k > 0 && n > k as u64 + 1,
            fit: None,
        }
    }

    fn wants_pass(&self) -> bool {
        self.possible && self.pass < 4
    }

    /// One case: input `j`'s value `x(j)`, the output `y`.
    fn row(&mut self, x: impl Fn(usize) -> f64, y: f64) {
        let k = self.k;
        match self.pass {
            0 => (0..k).for_each(|j| self.sums[j] += x(j)),
            1 => (0..k).for_each(|j| self.ssd[j] += (x(j) - self.moments[j].0).powi(2)),
            _ => {
                let zs = |j: usize| (x(j) - self.moments[j].0) / self.moments[j].1;
                let zy = (y - self.moments_y.0) / self.moments_y.1;
                if self.pass == 2 {
                    for i in 0..k {
                        let zi = zs(i);
                        self.finite &= zi.is_finite();
                        for j in 0..=i {
                            self.a[i * k + j] += zi * zs(j);
                        }
                        self.b[i] += zi * zy;
                    }
                } else {
                    let fit = sum((0..k).map(|j| self.beta[j] * zs(j)));
                    self.ss_res += (zy - fit).powi(2);
                    self.ss_tot += zy * zy;
                }
            }
        }
    }

    /// The pass is over; `my`, `sy` are the output's mean and standard deviation.
    fn end_pass(&mut self, my: f64, sy: f64) {
        let (k, n) = (self.k, self.n);
        match self.pass {
            0 => self.moments = self.sums.iter().map(|s| (s / n as f64, f64::NAN)).collect(),
            1 => {
                for (m, ssd) in self.moments.iter_mut().zip(&self.ssd) {
                    m.1 = std_from(*ssd, n);
                }
                self.moments_y = (my, sy);
                self.possible &= !sy.is_nan() && sy > 0.0;
            }
            2 => {
                self.possible &= self.finite;
                let a = DMatrix::<f64>::from_fn(k, k, |i, j| self.a[i.max(j) * k + i.min(j)]);
                let chol = a.cholesky().filter(|c| {
                    // A condition check: nearly collinear inputs give no meaningful coefficients.
                    let diag_min = (0..k).map(|i| c.l()[(i, i)]).fold(f64::INFINITY, f64::min);
                    !diag_min.is_nan() && diag_min > 1e-6 * (n as f64).sqrt()
                });
                match chol.filter(|_| self.possible) {
                    Some(c) => self.beta = c.solve(&DVector::from_vec(self.b.clone())).iter().copied().collect(),
                    None => self.possible = false,
                }
            }
            _ => self.fit = Some((self.beta.clone(), 1.0 - self.ss_res / self.ss_tot)),
        }
        self.pass += 1;
    }
}

/// The `src` section's state for one output: which inputs vary over the
/// cases it has a value in, then their regression.
#[derive(Debug, Clone)]
struct Src {
    /// Per input, its first value over the cases used and whether another differs.
    first: Vec<Option<f64>>,
    varies: Vec<bool>,
    /// The inputs regressed on, once known.
    varying: Vec<usize>,
    regression: Option<Regression>,
    /// Per input, the count and sum of the output at each of its values
    /// that is no number (a position, a soil), in the first pass.
    levels: Vec<BTreeMap<String, (u64, f64)>>,
}

impl Src {
    fn new(inputs: usize) -> Src {
        Src {
            first: vec![None; inputs],
            varies: vec![false; inputs],
            varying: Vec::new(),
            regression: None,
            levels: vec![BTreeMap::new(); inputs],
        }
    }

    /// The correlation ratio η² of each input whose values are no numbers
    /// and take at least two levels: the share of the output's variance that
    /// the differences between its levels' means explain,
    /// Σ nₗ (ȳₗ − ȳ)² / Σ (y − ȳ)² (a first-order index of a discrete input;
    /// the regression cannot take it). Null where the output does not vary.
    fn categorical_json(&self, inputs: &[InputInfo], numeric: &[bool], stats: &Stats) -> Option<(Value, Value)> {
        let mut eta = Map::new();
        let mut means = Map::new();
        for (j, info) in inputs.iter().enumerate() {
            if numeric[j] || self.levels[j].len() < 2 {
                continue;
            }
            let between = sum(self.levels[j]
                .values()
                .map(|&(n, s)| n as f64 * (s / n as f64 - stats.mean).powi(2)));
            let share = between / stats.ssd;
            eta.insert(
                info.name.clone(),
                if share.is_finite() { num(share) } else { Value::Null },
            );
            let m = self.levels[j]
                .iter()
                .map(|(l, &(n, s))| (l.clone(), num(s / n as f64)))
                .collect();
            means.insert(info.name.clone(), Value::Object(m));
        }
        (!eta.is_empty()).then(|| (Value::Object(eta), Value::Object(means)))
    }

    fn to_json(&self, inputs: &[InputInfo], numeric: &[bool], stats: &Stats) -> Value {
        let used = stats.n;
        let fit = self.regression.as_ref().and_then(|r| r.fit.as_ref());
        let mut coef = Map::new();
        for (j, info) in inputs.iter().enumerate() {
            let v = match (fit, self.varying.iter().position(|&v| v == j)) {
                (Some((beta, _)), Some(p)) => num(beta[p]),
                _ => Value::Null,
            };
            coef.insert(info.name.clone(), v);
        }
        let mut m = Map::new();
        m.insert("count".into(), json!(used));
        m.insert("r_squared".into(), fit.map_or(Value::Null, |f| num(f.1)));
        m.insert("coefficients".into(), Value::Object(coef));
        if fit.is_none() {
            m.insert(
                "note".into(),
                json!("no fit: too few cases, a constant output, or inputs that do not vary independently"),
            );
        }
        if let Some((eta, means)) = self.categorical_json(inputs, numeric, stats) {
            m.insert("eta_squared".into(), eta);
            m.insert("level_means".into(), means);
        }
        Value::Object(m)
    }
}

/// Sobol indices from Saltelli's design: `fa`, `fb` the outputs at A and B, `fab[j]`
/// at A with column j from B. First order by Saltelli et al. (2010), Table 2 (b):
/// Vⱼ = (1/N) Σ (f(B) − f̄)(f(A_Bʲ) − f(A)), with f̄ the mean over A and B; total
/// by Jansen (1999), Table 2 (f): Eⱼ = (1/2N) Σ (f(A) − f(A_Bʲ))²; both divided
/// by the variance of f over A and B.
pub fn sobol_indices(fa: &[f64], fb: &[f64], fab: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let n = fa.len() as f64;
    let all: Vec<f64> = fa.iter().chain(fb).copied().collect();
    let (mean, sd) = mean_std(&all);
    let var = sd * sd;
    // f(B) centred on the mean: the same expectation (E[f(A_B) − f(A)] = 0), but
    // without the mean² term in its variance that swamps an output like an
    // angle of 40° ± 1°.
    let first = fab
        .iter()
        .map(|f| sum((0..fa.len()).map(|i| (fb[i] - mean) * (f[i] - fa[i]))) / n / var)
        .collect();
    let total = fab
        .iter()
        .map(|f| sum((0..fa.len()).map(|i| (fa[i] - f[i]).powi(2))) / (2.0 * n) / var)
        .collect();
    (first, total)
}

/// One output's base samples of a Sobol design: f(A), f(B) and f(A_Bʲ) of
/// every base sample whose cases all have a value. The bootstrap resamples
/// them, so these are held: 8 bytes per case of a Sobol study.
#[derive(Debug, Clone, Default)]
struct SobolSamples {
    group: Vec<Option<f64>>,
    fa: Vec<f64>,
    fb: Vec<f64>,
    fab: Vec<Vec<f64>>,
}

fn sobol_json(study: &Study, s: &SobolSamples, base: u64) -> Value {
    let inputs = study.inputs();
    let k = inputs.len();
    let (fa, fb, fab) = (&s.fa, &s.fb, &s.fab);
    let used = fa.len();
    let mut m = Map::new();
    m.insert("base_samples".into(), json!(base));
    m.insert("base_samples_used".into(), json!(used));
    if used < 2 {
        m.insert("note".into(), json!("fewer than 2 complete base samples"));
        return Value::Object(m);
    }
    let (s1, st) = sobol_indices(fa, fb, fab);
    // Bootstrap over base samples, same resamples for every output.
    let mut rng = study.seed_rng().clone();
    rng.set_stream(STREAM_BOOTSTRAP);
    let mut boot1 = vec![Vec::with_capacity(BOOTSTRAP_RESAMPLES); k];
    let mut boott = vec![Vec::with_capacity(BOOTSTRAP_RESAMPLES); k];
    let mut ra = vec![0.0; used];
    let mut rb = vec![0.0; used];
    let mut rab = vec![vec![0.0; used]; k];
    for _ in 0..BOOTSTRAP_RESAMPLES {
        for i in 0..used {
            let p = (rng.next_u64() % used as u64) as usize;
            ra[i] = fa[p];
            rb[i] = fb[p];
            for j in 0..k {
                rab[j][i] = fab[j][p];
            }
        }
        let (b1, bt) = sobol_indices(&ra, &rb, &rab);
        for j in 0..k {
            boot1[j].push(b1[j]);
            boott[j].push(bt[j]);
        }
    }
    let ci = |mut v: Vec<f64>| {
        v.retain(|x| x.is_finite());
        v.sort_by(f64::total_cmp);
        json!([num(quantile_sorted(&v, 0.025)), num(quantile_sorted(&v, 0.975))])
    };
    let mut per_input = Map::new();
    for j in 0..k {
        per_input.insert(
            inputs[j].name.clone(),
            json!({
                "first_order": num(s1[j]),
                "first_order_ci95": ci(std::mem::take(&mut boot1[j])),
                "total": num(st[j]),
                "total_ci95": ci(std::mem::take(&mut boott[j])),
            }),
        );
    }
    m.insert("indices".into(), Value::Object(per_input));
    Value::Object(m)
}

/// The summary of a study, built in passes over its rows in case order
/// ([`Pass`]): what it holds does not grow with the number of cases, except
/// a Sobol design's outputs (for the bootstrap) and one grid point's draws
/// at a time.
#[derive(Debug, Clone)]
pub struct Summarizer<'a> {
    study: &'a Study,
    pass: u32,
    /// The next case index expected, and whether every row came in order.
    next_case: u64,
    in_order: bool,
    statuses: [u64; 3],
    /// Ok cases whose analysis warns that their results are unreliable.
    warned: u64,
    /// Cases per base sample of a Sobol design (k + 2); `None` without one.
    sobol_width: Option<u64>,
    /// Per input, whether every value is a number.
    numeric: Vec<bool>,
    /// Per output, over the summary's cases (a Sobol design's A and B rows).
    stats: Vec<Stats>,
    src: Option<Vec<Src>>,
    sobol: Option<Vec<SobolSamples>>,
    /// Cases per grid point, the current point's values per output, and the points done.
    points: Option<(u64, Vec<Vec<CaseValue>>, Vec<Value>)>,
}

impl<'a> Summarizer<'a> {
    /// Nothing read yet.
    pub fn new(study: &'a Study) -> Summarizer<'a> {
        let outputs = &study.outputs;
        let k = study.inputs().len();
        let points = (!study.is_sobol() && study.grid_points() > 1 && study.samples() > 1)
            .then(|| (study.samples(), vec![Vec::new(); outputs.len()], Vec::new()));
        Summarizer {
            study,
            pass: 0,
            next_case: 0,
            in_order: true,
            statuses: [0; 3],
            warned: 0,
            sobol_width: study.is_sobol().then_some(k as u64 + 2),
            numeric: vec![true; k],
            stats: outputs.iter().map(|o| Stats::new(o.below, o.above)).collect(),
            src: (study.file().sensitivity != crate::file::Sensitivity::None)
                .then(|| outputs.iter().map(|_| Src::new(k)).collect()),
            sobol: study.is_sobol().then(|| {
                outputs
                    .iter()
                    .map(|_| SobolSamples {
                        fab: vec![Vec::new(); k],
                        ..Default::default()
                    })
                    .collect()
            }),
            points,
        }
    }

    /// Whether case `i` is one the statistics run over: a Sobol design's A and B rows, or any.
    fn counted(&self, i: u64) -> bool {
        self.sobol_width.is_none_or(|w| i % w < 2)
    }

    fn first_pass(&mut self, row: &Row) {
        self.in_order &= row.case == self.next_case;
        self.next_case += 1;
        self.statuses[row.status as usize] += 1;
        self.warned += u64::from(row.status == Status::Ok && !row.message.is_empty());
        for (j, v) in row.inputs.iter().enumerate() {
            self.numeric[j] &= matches!(v, InputValue::Number(_));
        }
        let value = |o: usize| match row.status {
            Status::Ok => row.outputs[o],
            _ => None,
        };
        if let (Some(sobol), Some(w)) = (&mut self.sobol, self.sobol_width) {
            for (o, s) in sobol.iter_mut().enumerate() {
                s.group.push(value(o));
                if s.group.len() as u64 == w {
                    if let Some(v) = std::mem::take(&mut s.group).into_iter().collect::<Option<Vec<f64>>>() {
                        s.fa.push(v[0]);
                        s.fb.push(v[1]);
                        for (j, f) in s.fab.iter_mut().enumerate() {
                            f.push(v[2 + j]);
                        }
                    }
                }
            }
        }
        if let Some((size, current, done)) = &mut self.points {
            for (o, c) in current.iter_mut().enumerate() {
                c.push((row.status, row.outputs[o]));
            }
            let end = row.case + 1;
            if end % *size == 0 || end == self.study.case_count() {
                let start = (end - 1) / *size * *size;
                done.push(point_json(self.study, start, current));
                current.iter_mut().for_each(Vec::clear);
            }
        }
    }

    /// The summary, once every pass is read: an error unless the rows were
    /// every case of the study once, in case order.
    pub fn finish(self) -> Result<Value, StudyError> {
        let study = self.study;
        if !self.in_order || self.next_case != study.case_count() {
            return Err(StudyError::invalid(
                "rows",
                format!("{} rows", self.next_case),
                format!(
                    "a summary needs every one of the {} cases once, in case order (merge the chunks first)",
                    study.case_count()
                ),
            ));
        }
        let f = study.file();
        // Over a grid × Monte Carlo design the cases of a draw are correlated
        // (every grid point takes the same draws): no pooled standard error
        // (each grid point's is in `grid_points`), and the exceedance
        // intervals count the draws.
        let mc = f.sampling == Sampling::Mc && study.samples() > 1 && study.grid_points() == 1;
        let sharing = if self.points.is_some() { study.grid_points() } else { 1 };
        let mut outputs = Map::new();
        for ((o, name), s) in study.outputs.iter().zip(study.output_names()).zip(&self.stats) {
            outputs.insert(name, s.to_json(&o.path_text, mc, sharing));
        }
        let mut doc = Map::new();
        doc.insert("schema".into(), json!(SUMMARY_SCHEMA));
        doc.insert("name".into(), json!(f.name));
        doc.insert("analysis".into(), json!(f.analysis.name()));
        doc.insert("study_hash".into(), json!(study.hash()));
        doc.insert(
            "design".into(),
            json!({
                "cases": study.case_count(),
                "grid_points": study.grid_points(),
                "samples": study.samples(),
                "sampling": if f.sampling == Sampling::Mc { "mc" } else { "lhs" },
                "combine": match f.combine { crate::file::Combine::Factorial => "factorial", crate::file::Combine::Zip => "zip" },
                "seed": f.seed.unwrap_or(0),
                "sobol": study.is_sobol(),
            }),
        );
        let inputs = study.inputs();
        doc.insert("inputs".into(), serde_json::to_value(&inputs).expect("serialisable"));
        doc.insert(
            "cases".into(),
            json!({
                "total": self.next_case,
                "ok": self.statuses[Status::Ok as usize],
                "invalid": self.statuses[Status::Invalid as usize],
                "failed": self.statuses[Status::Failed as usize],
                "warned": self.warned,
            }),
        );
        doc.insert("outputs".into(), Value::Object(outputs));
        let mut sens = Map::new();
        if let Some(src) = &self.src {
            let per_output = study
                .output_names()
                .into_iter()
                .zip(src.iter().zip(&self.stats))
                .map(|(name, (s, st))| (name, s.to_json(&inputs, &self.numeric, st)))
                .collect();
            sens.insert("src".into(), Value::Object(per_output));
        }
        if let Some(sobol) = &self.sobol {
            let base = study.case_count() / (inputs.len() as u64 + 2);
            let per_output = study
                .output_names()
                .into_iter()
                .zip(sobol)
                .map(|(name, s)| (name, sobol_json(study, s, base)))
                .collect();
            sens.insert("sobol".into(), Value::Object(per_output));
        }
        doc.insert("sensitivity".into(), Value::Object(sens));
        if let Some((_, _, points)) = self.points {
            doc.insert("grid_points".into(), Value::Array(points));
        }
        Ok(Value::Object(doc))
    }
}

/// The statistics of one grid point's draws, from its values held in memory.
fn point_json(study: &Study, start: u64, values: &[Vec<CaseValue>]) -> Value {
    let first = study.case(start);
    let mut inputs = Map::new();
    for (j, info) in study.inputs().into_iter().enumerate() {
        if study.grid_axis_of(j).is_some() {
            inputs.insert(info.name, serde_json::to_value(&first.values[j]).expect("serialisable"));
        }
    }
    let mc = study.file().sampling == Sampling::Mc && study.samples() > 1;
    let mut outs = Map::new();
    for ((o, name), v) in study.outputs.iter().zip(study.output_names()).zip(values) {
        outs.insert(name, Stats::of(v, o.below, o.above).to_json(&o.path_text, mc, 1));
    }
    json!({ "inputs": inputs, "outputs": outs })
}

impl Pass for Summarizer<'_> {
    fn wants_pass(&self) -> bool {
        self.pass == 0
            || self.stats.iter().any(Stats::wants_pass)
            || self
                .src
                .iter()
                .flatten()
                .any(|s| s.regression.as_ref().is_some_and(Regression::wants_pass))
    }

    fn row(&mut self, row: &Row) {
        if self.pass == 0 {
            self.first_pass(row);
        }
        if !self.counted(row.case) {
            return;
        }
        for (o, s) in self.stats.iter_mut().enumerate() {
            if s.wants_pass() {
                s.row(row.status, row.outputs[o]);
            }
        }
        let Some(src) = &mut self.src else { return };
        for (o, s) in src.iter_mut().enumerate() {
            let y = match (row.status, row.outputs[o]) {
                (Status::Ok, Some(y)) => y,
                _ => continue,
            };
            let x = |j: usize| match row.inputs[j] {
                InputValue::Number(x) => x,
                _ => f64::NAN,
            };
            if self.pass == 0 {
                for j in 0..s.first.len() {
                    match s.first[j] {
                        None => s.first[j] = Some(x(j)),
                        Some(f) => s.varies[j] |= x(j) != f,
                    }
                    let level = match &row.inputs[j] {
                        InputValue::Number(_) => continue,
                        InputValue::Text(t) => t.clone(),
                        InputValue::Bool(b) => b.to_string(),
                    };
                    let (n, sum) = s.levels[j].entry(level).or_insert((0, -0.0));
                    *n += 1;
                    *sum += y;
                }
            } else if let Some(r) = s.regression.as_mut().filter(|r| r.wants_pass()) {
                let varying = &s.varying;
                r.row(|p| x(varying[p]), y);
            }
        }
    }

    fn end_pass(&mut self) {
        let sums_needed = self.pass == 0;
        for s in self.stats.iter_mut().filter(|s| s.wants_pass()) {
            s.end_pass();
        }
        if let Some(src) = &mut self.src {
            for (o, s) in src.iter_mut().enumerate() {
                let (my, sy) = (self.stats[o].mean, self.stats[o].std());
                if sums_needed {
                    // The regression starts with the second pass: its inputs
                    // (numeric, varying) are known only after the first.
                    s.varying = (0..s.first.len()).filter(|&j| self.numeric[j] && s.varies[j]).collect();
                    s.regression = Some(Regression::new(s.varying.len(), self.stats[o].n));
                } else if let Some(r) = s.regression.as_mut().filter(|r| r.wants_pass()) {
                    r.end_pass(my, sy);
                }
            }
        }
        self.pass += 1;
    }
}

/// The summary of a complete study from its rows held in memory: every case
/// once, in case order (what [`crate::merge_chunks`] returns).
pub fn summarize(study: &Study, rows: &[Row]) -> Result<Value, StudyError> {
    let mut s = Summarizer::new(study);
    finish_passes(&mut { rows }, &mut [&mut s])?;
    s.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    #[test]
    fn quantile_type_7() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&x, 0.5), 2.5);
        assert_eq!(quantile_sorted(&x, 0.0), 1.0);
        assert_eq!(quantile_sorted(&x, 1.0), 4.0);
        assert!((quantile_sorted(&x, 0.25) - 1.75).abs() < 1e-15);
    }

    #[test]
    fn wilson_against_hand_computation() {
        // k = 8, n = 20, z = 1.959964: p = 0.4, z²/n = 0.192073, denom = 1.192073,
        // centre = (0.4 + 0.0960366)/1.192073 = 0.416113,
        // half = 1.959964/1.192073 · sqrt(0.012 + 0.00240183) = 0.197306,
        // so [0.218807, 0.613418].
        let (lo, hi) = wilson_interval(8, 20);
        assert!((lo - 0.218807).abs() < 2e-6, "{lo}");
        assert!((hi - 0.613418).abs() < 2e-6, "{hi}");
        // No successes: the interval starts at 0 and is not degenerate.
        let (lo, hi) = wilson_interval(0, 10);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.277533).abs() < 5e-6, "{hi}");
    }

    /// The summary's statistics as they were computed from a sorted copy in
    /// memory (before they were computed in passes): the reference.
    fn sorted_reference(x: &[f64]) -> (f64, f64, f64, f64, Vec<f64>) {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let mut sorted = x.to_vec();
        sorted.sort_by(f64::total_cmp);
        let q = QUANTILE_LEVELS
            .iter()
            .map(|p| quantile_sorted(&sorted, p / 100.0))
            .collect();
        (mean, std, sorted[0], sorted[n - 1], q)
    }

    fn values(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                // Ties and a long tail beside a smooth body.
                if i % 5 == 0 {
                    (i % 3) as f64
                } else {
                    40.0 + (u * 9.0).exp()
                }
            })
            .collect()
    }

    #[test]
    fn passes_give_the_sorted_copys_statistics_bit_for_bit() {
        for n in [2, 3, 10, 1000, 70_000, 200_000] {
            let x = values(n, n as u64);
            let rows: Vec<(Status, Option<f64>)> = x.iter().map(|&v| (Status::Ok, Some(v))).collect();
            let s = Stats::of(&rows, Some(41.0), None);
            let (mean, std, min, max, q) = sorted_reference(&x);
            assert_eq!(s.mean.to_bits(), mean.to_bits(), "mean, n = {n}");
            assert_eq!(s.std().to_bits(), std.to_bits(), "std, n = {n}");
            assert_eq!((s.min.to_bits(), s.max.to_bits()), (min.to_bits(), max.to_bits()));
            for (p, q) in QUANTILE_LEVELS.iter().zip(q) {
                assert_eq!(s.quantile(p / 100.0).to_bits(), q.to_bits(), "p{p}, n = {n}");
            }
            assert_eq!(s.below.unwrap().1, x.iter().filter(|&&v| v < 41.0).count() as u64);
        }
    }

    /// The regression as it was computed from columns in memory, with the
    /// standardized values formed where they are used: the reference.
    fn regression_reference(x: &[Vec<f64>], y: &[f64]) -> (Vec<f64>, f64) {
        let (n, k) = (y.len(), x.len());
        let (my, sy) = mean_std(y);
        let moments: Vec<(f64, f64)> = x.iter().map(|c| mean_std(c)).collect();
        let zs = |i: usize, r: usize| (x[i][r] - moments[i].0) / moments[i].1;
        let zy = |r: usize| (y[r] - my) / sy;
        let mut a = DMatrix::<f64>::zeros(k, k);
        let mut b = DVector::<f64>::zeros(k);
        for i in 0..k {
            for j in 0..=i {
                let s: f64 = (0..n).map(|r| zs(i, r) * zs(j, r)).sum();
                a[(i, j)] = s;
                a[(j, i)] = s;
            }
            b[i] = (0..n).map(|r| zs(i, r) * zy(r)).sum();
        }
        let beta = a.cholesky().unwrap().solve(&b);
        let ss_res: f64 = (0..n)
            .map(|r| (zy(r) - (0..k).map(|j| beta[j] * zs(j, r)).sum::<f64>()).powi(2))
            .sum();
        let ss_tot: f64 = (0..n).map(|r| zy(r) * zy(r)).sum();
        (beta.iter().copied().collect(), 1.0 - ss_res / ss_tot)
    }

    #[test]
    fn the_regression_in_passes_is_the_one_in_memory_bit_for_bit() {
        let x = vec![values(5000, 1), values(5000, 2), values(5000, 3)];
        let y: Vec<f64> = (0..5000)
            .map(|i| 2.0 * x[0][i] - 0.5 * x[2][i] + x[1][i].sqrt())
            .collect();
        let (beta, r2) = standardized_regression(&x, &y).unwrap();
        let (rb, rr2) = regression_reference(&x, &y);
        assert_eq!(
            beta.iter().map(|b| b.to_bits()).collect::<Vec<_>>(),
            rb.iter().map(|b| b.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(r2.to_bits(), rr2.to_bits());
        // Too few cases, or a constant output: no fit.
        let few: Vec<Vec<f64>> = x.iter().map(|c| c[..4].to_vec()).collect();
        assert!(standardized_regression(&few, &y[..4]).is_none(), "4 cases for 3 inputs");
        assert!(standardized_regression(&[vec![1.0, 2.0, 3.0, 4.0]], &[5.0; 4]).is_none());
    }
}
