//! The study summary (`overturn.study-summary.v1`): statistics per output,
//! exceedance probabilities with Wilson intervals, and sensitivities.
//!
//! Every sum runs over the rows in case order, so the summary is bit-identical
//! for any thread count, shard split or resume.

use nalgebra::{DMatrix, DVector};
use rand_core::RngCore;
use serde_json::{json, Map, Value};

use crate::design::{Study, STREAM_BOOTSTRAP};
use crate::error::StudyError;
use crate::file::Sampling;
use crate::results::Results;
use crate::run::Status;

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
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let std = if n > 1 {
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    (mean, std)
}

/// Which cases a statistic runs over, in case order.
#[derive(Debug, Clone, Copy)]
enum Cases {
    /// The cases `start..end`.
    Range(usize, usize),
    /// Of a Sobol design with `w` cases per base sample, the A and B rows.
    SobolBase { w: usize, len: usize },
}

impl Cases {
    fn iter(self) -> impl Iterator<Item = usize> {
        let (range, w) = match self {
            Cases::Range(a, b) => (a..b, usize::MAX),
            Cases::SobolBase { w, len } => (0..len, w),
        };
        range.filter(move |i| w == usize::MAX || i % w < 2)
    }
}

/// Statistics of one output over some cases.
fn output_stats(study: &Study, o: usize, res: &Results, cases: Cases, with_sem: bool) -> Value {
    let out = &study.outputs[o];
    let failed = cases.iter().filter(|&i| res.status(i) != Status::Ok).count();
    let missing = cases
        .iter()
        .filter(|&i| res.status(i) == Status::Ok && res.output(o, i).is_none())
        .count();
    let x: Vec<f64> = cases.iter().filter_map(|i| res.output(o, i)).collect();
    let n = x.len();
    let (mean, std) = mean_std(&x);
    // Sorted in place: the counts below do not depend on the order.
    let mut sorted = x;
    sorted.sort_by(f64::total_cmp);
    let mut q = Map::new();
    for p in QUANTILE_LEVELS {
        q.insert(format!("p{:02}", p as u32), num(quantile_sorted(&sorted, p / 100.0)));
    }
    let mut exceed = Vec::new();
    for (side, t) in [("below", out.below), ("above", out.above)] {
        if let Some(t) = t {
            let k = sorted
                .iter()
                .filter(|&&v| if side == "below" { v < t } else { v > t })
                .count() as u64;
            let (lo, hi) = wilson_interval(k, n as u64);
            exceed.push(json!({
                side: t,
                "count": k,
                "probability": if n > 0 { num(k as f64 / n as f64) } else { Value::Null },
                "ci95": [num(lo), num(hi)],
            }));
        }
    }
    let mut m = Map::new();
    m.insert("path".into(), json!(out.path_text));
    m.insert("count".into(), json!(n));
    m.insert("missing".into(), json!(missing));
    m.insert("failed".into(), json!(failed));
    m.insert("mean".into(), num(mean));
    m.insert("std".into(), num(std));
    m.insert("min".into(), num(sorted.first().copied().unwrap_or(f64::NAN)));
    m.insert("max".into(), num(sorted.last().copied().unwrap_or(f64::NAN)));
    m.insert("quantiles".into(), Value::Object(q));
    if with_sem {
        m.insert("standard_error_of_mean".into(), num(std / (n as f64).sqrt()));
    }
    m.insert("exceedance".into(), Value::Array(exceed));
    Value::Object(m)
}

/// Standardized regression coefficients: least squares of the standardized
/// output on the standardized numeric inputs, β = R_xx⁻¹ r_xy, with R².
/// For a linear model with independent inputs, βⱼ² is input j's share of the variance.
pub fn standardized_regression(x: &[Vec<f64>], y: &[f64]) -> Option<(Vec<f64>, f64)> {
    let n = y.len();
    let k = x.len();
    if k == 0 || n <= k + 1 {
        return None;
    }
    let (my, sy) = mean_std(y);
    if sy.is_nan() || sy <= 0.0 {
        return None;
    }
    // The standardized values, computed where they are used rather than
    // stored (a study's columns can hold millions of cases).
    let moments: Vec<(f64, f64)> = x.iter().map(|col| mean_std(col)).collect();
    let zs = |i: usize, r: usize| (x[i][r] - moments[i].0) / moments[i].1;
    let zy = |r: usize| (y[r] - my) / sy;
    if (0..k).any(|i| (0..n).any(|r| !zs(i, r).is_finite())) {
        return None;
    }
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
    let chol = a.clone().cholesky()?;
    // A condition check: nearly collinear inputs give no meaningful coefficients.
    let diag_min = (0..k).map(|i| chol.l()[(i, i)]).fold(f64::INFINITY, f64::min);
    if diag_min.is_nan() || diag_min <= 1e-6 * (n as f64).sqrt() {
        return None;
    }
    let beta = chol.solve(&b);
    let ss_res: f64 = (0..n)
        .map(|r| {
            let fit: f64 = (0..k).map(|j| beta[j] * zs(j, r)).sum();
            (zy(r) - fit).powi(2)
        })
        .sum();
    let ss_tot: f64 = (0..n).map(|r| zy(r) * zy(r)).sum();
    Some((beta.iter().copied().collect(), 1.0 - ss_res / ss_tot))
}

fn src_section(study: &Study, res: &Results, cases: Cases) -> Value {
    let inputs = study.inputs();
    let numeric: Vec<usize> = (0..inputs.len())
        .filter(|&j| matches!(res.input_column(j), crate::results::InputColumn::Numbers(_)))
        .collect();
    let mut per_output = Map::new();
    for (o, name) in study.output_names().iter().enumerate() {
        let used: Vec<usize> = cases.iter().filter(|&i| res.output(o, i).is_some()).collect();
        let number = |j: usize, i: usize| res.input_column(j).number(i).unwrap_or(f64::NAN);
        // Inputs that vary over the cases used.
        let varying: Vec<usize> = numeric
            .iter()
            .copied()
            .filter(|&j| {
                let first = used.first().map(|&i| number(j, i));
                used.iter().any(|&i| Some(number(j, i)) != first)
            })
            .collect();
        let x: Vec<Vec<f64>> = varying
            .iter()
            .map(|&j| used.iter().map(|&i| number(j, i)).collect())
            .collect();
        let y: Vec<f64> = used.iter().filter_map(|&i| res.output(o, i)).collect();
        let mut coef = Map::new();
        let fit = standardized_regression(&x, &y);
        for (j, info) in inputs.iter().enumerate() {
            let v = match (&fit, varying.iter().position(|&v| v == j)) {
                (Some((beta, _)), Some(p)) => num(beta[p]),
                _ => Value::Null,
            };
            coef.insert(info.name.clone(), v);
        }
        let mut m = Map::new();
        m.insert("count".into(), json!(y.len()));
        m.insert("r_squared".into(), fit.as_ref().map_or(Value::Null, |f| num(f.1)));
        m.insert("coefficients".into(), Value::Object(coef));
        if fit.is_none() {
            m.insert(
                "note".into(),
                json!("no fit: too few cases, a constant output, or inputs that do not vary independently"),
            );
        }
        per_output.insert(name.clone(), Value::Object(m));
    }
    Value::Object(per_output)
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
        .map(|f| (0..fa.len()).map(|i| (fb[i] - mean) * (f[i] - fa[i])).sum::<f64>() / n / var)
        .collect();
    let total = fab
        .iter()
        .map(|f| (0..fa.len()).map(|i| (fa[i] - f[i]).powi(2)).sum::<f64>() / (2.0 * n) / var)
        .collect();
    (first, total)
}

fn sobol_section(study: &Study, res: &Results) -> Value {
    let inputs = study.inputs();
    let k = inputs.len();
    let w = k + 2;
    let base = res.len() / w;
    let mut per_output = Map::new();
    for (o, name) in study.output_names().iter().enumerate() {
        let mut fa = Vec::new();
        let mut fb = Vec::new();
        let mut fab = vec![Vec::new(); k];
        for n in 0..base {
            let vals: Option<Vec<f64>> = (n * w..(n + 1) * w).map(|i| res.output(o, i)).collect();
            if let Some(v) = vals {
                fa.push(v[0]);
                fb.push(v[1]);
                for j in 0..k {
                    fab[j].push(v[2 + j]);
                }
            }
        }
        let used = fa.len();
        let mut m = Map::new();
        m.insert("base_samples".into(), json!(base));
        m.insert("base_samples_used".into(), json!(used));
        if used < 2 {
            m.insert("note".into(), json!("fewer than 2 complete base samples"));
            per_output.insert(name.clone(), Value::Object(m));
            continue;
        }
        let (s1, st) = sobol_indices(&fa, &fb, &fab);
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
        per_output.insert(name.clone(), Value::Object(m));
    }
    Value::Object(per_output)
}

/// The summary of a complete study: the results of every case once, in case
/// order ([`Results::from_rows`] of what [`crate::merge_chunks`] returns, or
/// built row by row from [`crate::rows_in_case_order`]).
pub fn summarize(study: &Study, res: &Results) -> Result<Value, StudyError> {
    if res.len() as u64 != study.case_count() {
        return Err(StudyError::invalid(
            "rows",
            format!("{} rows", res.len()),
            format!(
                "a summary needs every one of the {} cases once, in case order (merge the chunks first)",
                study.case_count()
            ),
        ));
    }
    let f = study.file();
    let sobol = study.is_sobol();
    let mc = f.sampling == Sampling::Mc && study.samples() > 1;
    let count = |s: Status| (0..res.len()).filter(|&i| res.status(i) == s).count();
    // Sobol: the summary statistics come from the A and B rows (independent draws).
    let stat_cases = if sobol {
        Cases::SobolBase {
            w: study.inputs().len() + 2,
            len: res.len(),
        }
    } else {
        Cases::Range(0, res.len())
    };
    let mut outputs = Map::new();
    for (o, name) in study.output_names().iter().enumerate() {
        outputs.insert(name.clone(), output_stats(study, o, res, stat_cases, mc));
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
            "sobol": sobol,
        }),
    );
    doc.insert(
        "inputs".into(),
        serde_json::to_value(study.inputs()).expect("serialisable"),
    );
    doc.insert(
        "cases".into(),
        json!({
            "total": res.len(),
            "ok": count(Status::Ok),
            "invalid": count(Status::Invalid),
            "failed": count(Status::Failed),
        }),
    );
    doc.insert("outputs".into(), Value::Object(outputs));
    let mut sens = Map::new();
    if f.sensitivity != crate::file::Sensitivity::None {
        sens.insert("src".into(), src_section(study, res, stat_cases));
    }
    if sobol {
        sens.insert("sobol".into(), sobol_section(study, res));
    }
    doc.insert("sensitivity".into(), Value::Object(sens));
    // Grid points with draws: the statistics at each grid point.
    if !sobol && study.grid_points() > 1 && study.samples() > 1 {
        let s = study.samples() as usize;
        let grid_inputs: Vec<(usize, String)> = study
            .inputs()
            .into_iter()
            .enumerate()
            .filter(|(j, _)| study.grid_axis_of(*j).is_some())
            .map(|(j, i)| (j, i.name))
            .collect();
        let points: Vec<Value> = (0..res.len())
            .step_by(s)
            .map(|start| {
                let first = study.case(start as u64);
                let mut values = Map::new();
                for (j, name) in &grid_inputs {
                    values.insert(
                        name.clone(),
                        serde_json::to_value(&first.values[*j]).expect("serialisable"),
                    );
                }
                let block = Cases::Range(start, (start + s).min(res.len()));
                let mut outs = Map::new();
                for (o, name) in study.output_names().iter().enumerate() {
                    outs.insert(name.clone(), output_stats(study, o, res, block, mc));
                }
                json!({ "inputs": values, "outputs": outs })
            })
            .collect();
        doc.insert("grid_points".into(), Value::Array(points));
    }
    Ok(Value::Object(doc))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
