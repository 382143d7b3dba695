//! Integration tests of the study engine: case counts, sampling, determinism
//! across threads, shards and resume, estimators against analytic values, and
//! the errors of bad input.

use overturn_study::{
    check_coverage, finish_passes, merge_chunks, normal_cdf, rows_in_case_order, run, summarize, BaseFiles,
    CaseDocument, CaseFailure, CaseInputs, ChunkId, ChunkSink, InputValue, MemorySink, NoProgress, Pass, Row,
    ShardSpec, Status, Study, StudyError, StudyFile,
};
use serde_json::{json, Value};

const TRACTOR: &str = r#"
schema = "overturn.tractor.v1"
name = "test"
kind = "wheeled"
[mass]
total_kg = 3000.0
cog_m = [1.0, 0.0, 0.9]
[envelope]
length_m = 4.0
width_m = 2.0
height_m = 2.5
[wheels]
wheelbase_m = 2.4
front_track_m = 1.6
rear_track_m = 1.7
front_tyre = { radius_m = 0.5, width_m = 0.3 }
rear_tyre = { radius_m = 0.8, width_m = 0.45 }
"#;

const HEAD: &str = r#"
schema = "overturn.study.v1"
name = "test"
tractor = "t.toml"
analysis = "static"
"#;

fn study_with(body: &str, tractor: &str) -> Result<Study, StudyError> {
    let f = StudyFile::from_toml_str(&format!("{HEAD}{body}"))?;
    Study::new(
        f,
        BaseFiles {
            tractor: tractor.to_string(),
            ..Default::default()
        },
    )
}

fn study(body: &str) -> Study {
    study_with(body, TRACTOR).unwrap_or_else(|e| panic!("{e}"))
}

fn problem(body: &str) -> overturn_study::Problem {
    match study_with(body, TRACTOR) {
        Ok(_) => panic!("accepted: {body}"),
        Err(e) => {
            assert_eq!(e.problems().len(), 1, "{e}");
            e.problems()[0].clone()
        }
    }
}

fn f(v: &toml::Value) -> f64 {
    v.as_float()
        .or_else(|| v.as_integer().map(|i| i as f64))
        .expect("a number")
}

/// The rigid-body falling angle atan((t/2)/h), in a document shaped like the static analysis's.
fn lever(c: CaseInputs) -> Result<Value, CaseFailure> {
    let h = f(&c.tractor()["mass"]["cog_m"][2]);
    let t = f(&c.tractor()["wheels"]["rear_track_m"]);
    if h <= 0.0 {
        return Err(CaseFailure::invalid("mass.cog_m[2] must be positive"));
    }
    let a = (0.5 * t / h).atan().to_degrees();
    Ok(json!({ "sides": { "right": { "general": { "overturn_deg": a } } }, "h": h, "t": t, "nothing": null }))
}

/// y = Σ aⱼ xⱼ over the options x1, x2, …
fn linear(a: &'static [f64]) -> impl Fn(CaseInputs) -> Result<Value, CaseFailure> + Sync {
    move |c: CaseInputs| {
        let y: f64 = a
            .iter()
            .enumerate()
            .map(|(j, aj)| aj * f(&c.options[&format!("x{}", j + 1)]))
            .sum();
        Ok(json!({ "y": y }))
    }
}

fn ishigami(c: CaseInputs) -> Result<Value, CaseFailure> {
    let x: Vec<f64> = (1..=3).map(|j| f(&c.options[&format!("x{j}")])).collect();
    let y = x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin();
    Ok(json!({ "y": y }))
}

fn run_all<F, D>(s: &Study, analysis: F) -> (Vec<Row>, Value)
where
    F: Fn(CaseInputs) -> Result<D, CaseFailure> + Sync,
    D: Into<CaseDocument>,
{
    let mut sink = MemorySink::default();
    run(s, ShardSpec::ALL, analysis, &mut sink, &NoProgress).unwrap();
    let rows = merge_chunks(s, &sink.chunks).unwrap();
    let summary = summarize(s, &rows).unwrap();
    (rows, summary)
}

fn column(rows: &[Row], j: usize) -> Vec<f64> {
    rows.iter().map(|r| r.inputs[j].as_f64().unwrap()).collect()
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

const OUT: &str = "[[output]]\nname = \"angle\"\npath = \"sides.right.general.overturn_deg\"\n";

// ------------------------------------------------------------------ grids

#[test]
fn factorial_grid_counts_and_order() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8, 0.9, 1.0]\n\
         [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.5, 1.6, 1.7, 1.8]\n{OUT}"
    ));
    assert_eq!(s.case_count(), 12);
    assert_eq!(s.grid_points(), 12);
    // The first grid varies slowest.
    assert_eq!(s.case(0).values, vec![InputValue::Number(0.8), InputValue::Number(1.5)]);
    assert_eq!(s.case(1).values, vec![InputValue::Number(0.8), InputValue::Number(1.6)]);
    assert_eq!(s.case(4).values, vec![InputValue::Number(0.9), InputValue::Number(1.5)]);
    assert_eq!(
        s.case(11).values,
        vec![InputValue::Number(1.0), InputValue::Number(1.8)]
    );
    // Row by row the lever rule, exactly as computed directly.
    let (rows, _) = run_all(&s, lever);
    for r in &rows {
        let (h, t) = (r.inputs[0].as_f64().unwrap(), r.inputs[1].as_f64().unwrap());
        assert_eq!(r.outputs[0], Some((0.5 * t / h).atan().to_degrees()));
    }
}

#[test]
fn zip_grid_counts_and_length_mismatch() {
    let s = study(&format!(
        "combine = \"zip\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8, 0.9, 1.0]\n\
         [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nlinspace = [1.5, 1.7, 3]\n{OUT}"
    ));
    assert_eq!(s.case_count(), 3);
    assert_eq!(s.case(2).values, vec![InputValue::Number(1.0), InputValue::Number(1.7)]);
    let p = problem(&format!(
        "combine = \"zip\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.8, 0.9]\n\
         [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.5, 1.6, 1.7]\n{OUT}"
    ));
    assert_eq!(p.key, "combine");
    assert!(
        p.constraint.contains("equal length") && p.constraint.contains("3 values"),
        "{p}"
    );
}

#[test]
fn linspace_and_logspace_values() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.5, 1.5, 5]\n\
         [[vary]]\nkey = \"tractor:mass.total_kg\"\nlogspace = [1000, 100000, 3]\n{OUT}"
    ));
    assert_eq!(s.case_count(), 15);
    let h: Vec<f64> = (0..5).map(|g| s.case(g * 3).values[0].as_f64().unwrap()).collect();
    assert_eq!(h, vec![0.5, 0.75, 1.0, 1.25, 1.5]);
    let m: Vec<f64> = (0..3).map(|g| s.case(g).values[1].as_f64().unwrap()).collect();
    assert_eq!(m[0], 1000.0);
    assert!((m[1] - 10000.0).abs() < 1e-9);
    assert_eq!(m[2], 100000.0);
    // One value with both ends the same is a grid of one; with two ends it
    // would quietly drop the last.
    let one = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.9, 0.9, 1]\n{OUT}"
    ));
    assert_eq!(one.case_count(), 1);
    for what in ["linspace", "logspace"] {
        let p = problem(&format!(
            "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\n{what} = [0.9, 1.0, 1]\n{OUT}"
        ));
        assert_eq!(
            (p.key.as_str(), p.value.as_str()),
            (format!("vary[0].{what}").as_str(), "[0.9, 1, 1]")
        );
        assert!(p.constraint.contains("give n ≥ 2, or first = last"), "{p}");
    }
}

#[test]
fn relative_values_are_factors_on_the_file_value() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [0.9, 1.0, 1.1]\nrelative = true\n{OUT}"
    ));
    let t: Vec<f64> = (0..3).map(|i| s.case(i).values[0].as_f64().unwrap()).collect();
    assert_eq!(t, vec![1.7 * 0.9, 1.7, 1.7 * 1.1]);
    // Factors on a zero (the CoG's y) would leave every case at 0.
    let p = problem(&format!(
        "samples = 5\n[[vary]]\nkey = \"tractor:mass.cog_m[1]\"\nrelative = true\nnormal = {{ mean = 1.0, std = 0.1 }}\n{OUT}"
    ));
    assert_eq!((p.key.as_str(), p.value.as_str()), ("vary[0].relative", "true"));
    assert!(
        p.constraint
            .contains("needs a non-zero number in the file at `tractor:mass.cog_m[1]`; it is 0"),
        "{p}"
    );
}

// ------------------------------------------------------------------ determinism

const MIXED: &str = "samples = 1100\nseed = 42\n\
    [[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = { mean = 0.9, std = 0.02 }\n\
    [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.6, 1.8]\n\
    [[vary]]\nkey = \"tractor:mass.cog_m[1]\"\ntriangular = { min = -0.02, mode = 0.0, max = 0.03 }\n";

fn mixed_body() -> String {
    format!(
        "{MIXED}{OUT}[[output]]\nname = \"nothing\"\npath = \"nothing\"\nthresholds = {{ below = 1.0 }}\n\
         [[output]]\nname = \"h\"\npath = \"h\"\nthresholds = {{ above = 0.92 }}\n"
    )
}

fn mixed_study() -> Study {
    study(&mixed_body())
}

/// Fails some cases, so that failure rows take part in every comparison.
fn lever_with_failures(c: CaseInputs) -> Result<Value, CaseFailure> {
    if c.case.index % 97 == 5 {
        return Err(CaseFailure::failed(format!("case {} fails on purpose", c.case.index)));
    }
    lever(c)
}

#[test]
fn rows_and_summary_are_identical_for_1_2_4_threads() {
    let s = mixed_study();
    assert_eq!(s.case_count(), 2200);
    let mut results = Vec::new();
    for threads in [1, 2, 4] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        results.push(pool.install(|| run_all(&s, lever_with_failures)));
    }
    for r in &results[1..] {
        assert_eq!(r.0, results[0].0);
        assert_eq!(r.1.to_string(), results[0].1.to_string());
    }
    let sum = &results[0].1;
    assert_eq!(sum["cases"]["failed"], json!(23));
    assert_eq!(sum["outputs"]["angle"]["failed"], json!(23));
    assert_eq!(sum["outputs"]["nothing"]["missing"], json!(2200 - 23));
    assert_eq!(sum["grid_points"].as_array().unwrap().len(), 2);
}

/// A grid × Monte Carlo design pools cases that share their draws (both rear
/// tracks take the same 1100 CoG heights): no pooled standard error (each
/// grid point has its own), and the pooled exceedance interval counts the
/// 1100 draws, not the 2200 cases: the Wilson interval of the pooled
/// fraction over n/2 trials, computed here by hand. Each grid point keeps
/// its own standard error and interval over its own draws.
#[test]
fn a_grid_of_shared_draws_pools_no_standard_error_and_counts_draws() {
    let (_, sum) = run_all(&mixed_study(), lever);
    let h = &sum["outputs"]["h"];
    assert!(h.get("standard_error_of_mean").is_none(), "{h}");
    let e = &h["exceedance"][0];
    let (k, n) = (e["count"].as_f64().unwrap(), h["count"].as_f64().unwrap());
    assert_eq!(n, 2200.0);
    let (p, draws, z) = (k / n, n / 2.0, 1.959963984540054f64);
    let denom = 1.0 + z * z / draws;
    let centre = (p + z * z / (2.0 * draws)) / denom;
    let half = z / denom * (p * (1.0 - p) / draws + z * z / (4.0 * draws * draws)).sqrt();
    for (got, want) in e["ci95"].as_array().unwrap().iter().zip([centre - half, centre + half]) {
        assert!((got.as_f64().unwrap() - want).abs() < 1e-12, "{got} against {want}");
    }
    for point in sum["grid_points"].as_array().unwrap() {
        let o = &point["outputs"]["h"];
        assert_eq!(o["count"], json!(1100));
        assert!(o["standard_error_of_mean"].as_f64().unwrap() > 0.0, "{o}");
    }
}

#[test]
fn shards_merged_and_resumed_runs_equal_one_run() {
    let s = mixed_study();
    let (rows, summary) = run_all(&s, lever_with_failures);

    // Three shards into one store, in an odd order.
    let mut sink = MemorySink::default();
    for i in [2, 0, 1] {
        let shard = ShardSpec::parse(&format!("{i}/3")).unwrap();
        run(&s, shard, lever_with_failures, &mut sink, &NoProgress).unwrap();
    }
    let merged = merge_chunks(&s, &sink.chunks).unwrap();
    assert_eq!(merged, rows);
    assert_eq!(summarize(&s, &merged).unwrap().to_string(), summary.to_string());

    // Streamed in case order, each chunk loaded once: the same rows, the same
    // summary (its first pass read as the rows come, the others from a
    // replay), and a Parquet file written group by group byte-identical to the whole.
    let ids: Vec<ChunkId> = sink.chunks.iter().map(ChunkId::of).collect();
    let mut loads = 0;
    let (mut streamed, mut summarizer) = (Vec::new(), overturn_study::Summarizer::new(&s));
    let mut table = overturn_study::table::ParquetTable::new(&s).unwrap();
    let mut bytes = Vec::new();
    rows_in_case_order(
        &s,
        &ids,
        |id| {
            loads += 1;
            Ok(sink.chunks.iter().find(|c| ChunkId::of(c) == id).unwrap().clone())
        },
        |row| {
            summarizer.row(&row);
            streamed.push(row.clone());
            table.push(row)?;
            bytes.extend(table.take_bytes());
            Ok(())
        },
    )
    .unwrap();
    bytes.extend(table.finish().unwrap());
    assert_eq!(loads, sink.chunks.len());
    assert_eq!(streamed, rows);
    summarizer.end_pass();
    finish_passes(&mut streamed.as_slice(), &mut [&mut summarizer]).unwrap();
    assert_eq!(summarizer.finish().unwrap().to_string(), summary.to_string());
    assert_eq!(bytes, overturn_study::table::parquet(&s, &rows).unwrap());

    // A missing shard is named, from the ids alone as from the rows.
    let partial: Vec<_> = sink.chunks.iter().filter(|c| c.shard.index != 1).cloned().collect();
    let e = merge_chunks(&s, &partial).unwrap_err().to_string();
    assert_eq!(
        e,
        "shard 1/3 (cases 1, 4, 7, …) is missing (733 of 2200 cases): run it (`--shard 1/3`) and merge it with the others"
    );
    let partial_ids: Vec<ChunkId> = partial.iter().map(ChunkId::of).collect();
    assert_eq!(check_coverage(&s, &partial_ids).unwrap_err().to_string(), e);
    // A shard given twice is refused.
    let mut twice = sink.chunks.clone();
    twice.push(sink.chunks[0].clone());
    let e = merge_chunks(&s, &twice).unwrap_err().to_string();
    assert!(e.contains("more than once"), "{e}");
    let twice_ids: Vec<ChunkId> = twice.iter().map(ChunkId::of).collect();
    assert_eq!(check_coverage(&s, &twice_ids).unwrap_err().to_string(), e);
    // A chunk that holds other cases than its name says is refused when it is read.
    let e = rows_in_case_order(
        &s,
        &ids,
        |id| {
            let mut c = sink.chunks.iter().find(|c| ChunkId::of(c) == id).unwrap().clone();
            c.rows.pop();
            Ok(c)
        },
        |_| Ok(()),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("does not hold the cases its name says"), "{e}");

    // Resume after losing chunks: only they are computed.
    let mut sink = MemorySink::default();
    run(&s, ShardSpec::ALL, lever_with_failures, &mut sink, &NoProgress).unwrap();
    assert_eq!(sink.chunks.len(), 3);
    sink.chunks.remove(1);
    let report = run(&s, ShardSpec::ALL, lever_with_failures, &mut sink, &NoProgress).unwrap();
    assert_eq!(report.computed, 1024);
    assert_eq!(report.resumed, 2200 - 1024);
    let resumed = merge_chunks(&s, &sink.chunks).unwrap();
    assert_eq!(resumed, rows);
    assert_eq!(summarize(&s, &resumed).unwrap().to_string(), summary.to_string());
    let table = overturn_study::table::parquet(&s, &rows).unwrap();
    assert_eq!(overturn_study::table::parquet(&s, &merged).unwrap(), table);
    assert_eq!(overturn_study::table::parquet(&s, &resumed).unwrap(), table);
    // Nothing left to do.
    let report = run(&s, ShardSpec::ALL, lever_with_failures, &mut sink, &NoProgress).unwrap();
    assert_eq!(report.computed, 0);
}

/// The Parquet table read back with parquet's own reader: the CSV's columns,
/// the types of docs/studies.md and, row by row, the CSV's values.
#[test]
fn parquet_table_reads_back_as_the_csv() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let body = format!(
        "{}[[vary]]\nkey = \"option:side\"\nvalues = [\"left\", \"right\"]\n\
         [[vary]]\nkey = \"option:compliance\"\nvalues = [true, false]\n",
        mixed_body()
    );
    let s = study(&body);
    let (rows, _) = run_all(&s, lever_with_failures);
    let bytes = overturn_study::table::parquet(&s, &rows).unwrap();
    let csv = overturn_study::table::csv(&s, &rows);
    let path = std::env::temp_dir().join(format!("overturn-study-{}.parquet", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    std::fs::remove_file(&path).unwrap();
    let meta = reader.metadata().file_metadata();
    assert_eq!(meta.num_rows(), rows.len() as i64);
    let kv = meta.key_value_metadata().unwrap();
    assert!(kv
        .iter()
        .any(|k| k.key == "overturn.study_hash" && k.value.as_deref() == Some(s.hash())));
    let mut lines = csv.lines();
    let header: Vec<String> = meta
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(header.join(","), lines.next().unwrap());
    assert_eq!(
        header,
        [
            "case",
            "tractor:mass.cog_m[2] (m)",
            "tractor:wheels.rear_track_m (m)",
            "tractor:mass.cog_m[1] (m)",
            "option:side",
            "option:compliance",
            "angle (deg)",
            "nothing",
            "h",
            "status",
            "message"
        ]
    );
    let mut n = 0;
    for (row, line) in reader.get_row_iter(None).unwrap().zip(lines) {
        let row = row.unwrap();
        let fields: Vec<String> = row
            .get_column_iter()
            .enumerate()
            .map(|(j, (_, f))| match (j, f) {
                (0, Field::Long(i)) => i.to_string(),
                (1..=3 | 6..=8, Field::Double(x)) => x.to_string(),
                (6..=8, Field::Null) => String::new(),
                (4 | 9 | 10, Field::Str(t)) => t.clone(),
                (5, Field::Bool(b)) => b.to_string(),
                (j, f) => panic!("column {j}: unexpected {f:?}"),
            })
            .collect();
        assert_eq!(fields.join(","), line);
        n += 1;
    }
    assert_eq!(n, rows.len());
    assert!(csv.contains(",failed,case 5 fails on purpose\n") && csv.contains(",,"));
    // The same rows give the same bytes.
    assert_eq!(overturn_study::table::parquet(&s, &rows).unwrap(), bytes);
}

#[test]
fn a_store_of_another_study_is_refused() {
    let s = mixed_study();
    let mut sink = MemorySink::default();
    run(&s, ShardSpec::ALL, lever, &mut sink, &NoProgress).unwrap();
    let other = study(&mixed_body().replace("seed = 42", "seed = 43"));
    assert_ne!(other.hash(), s.hash());
    let e = run(&other, ShardSpec::ALL, lever, &mut sink, &NoProgress).unwrap_err();
    assert!(e.to_string().contains("another study"), "{e}");
    assert!(merge_chunks(&other, &sink.chunks).is_err());
    // The same study written differently is the same study.
    let same = study(&format!(
        "# a comment\n{}",
        mixed_body().replace("seed = 42", "seed=42")
    ));
    assert_eq!(same.hash(), s.hash());
    assert_eq!(sink.stored(same.hash(), ShardSpec::ALL).unwrap().len(), 3);
    // ... but not with another tractor file.
    let t2 = study_with(&mixed_body(), &TRACTOR.replace("3000.0", "3001.0")).unwrap();
    assert_ne!(t2.hash(), s.hash());
}

#[test]
fn failures_and_panics_are_rows() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9, -0.1, 1.0, 2.0]\n{OUT}"
    ));
    let (rows, summary) = run_all(&s, |c: CaseInputs| {
        if f(&c.tractor()["mass"]["cog_m"][2]) == 2.0 {
            panic!("boom");
        }
        lever(c)
    });
    assert_eq!(rows[0].status, Status::Ok);
    assert_eq!(rows[1].status, Status::Invalid);
    assert_eq!(rows[1].message, "mass.cog_m[2] must be positive");
    assert_eq!(rows[3].status, Status::Failed);
    assert!(rows[3].message.contains("panicked: boom"), "{}", rows[3].message);
    assert_eq!(
        summary["cases"],
        json!({"total": 4, "ok": 2, "invalid": 1, "failed": 1, "warned": 0})
    );
    assert_eq!(summary["outputs"]["angle"]["count"], json!(2));
}

/// An analysis's warning that a case's results are unreliable (an energy
/// audit closing above 1 %) is the ok row's message, its outputs kept, and
/// the summary counts such cases.
#[test]
fn warnings_are_the_messages_of_ok_rows_and_counted() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9, 1.0, 2.0]\n{OUT}"
    ));
    let (rows, summary) = run_all(&s, |c: CaseInputs| {
        let value = lever(c)?;
        let high = value["h"].as_f64().unwrap() > 1.5;
        Ok(CaseDocument {
            value,
            warnings: if high {
                vec![
                    "the energy audit closes above 1 %".into(),
                    "results are unreliable".into(),
                ]
            } else {
                Vec::new()
            },
        })
    });
    assert_eq!(rows.iter().map(|r| r.status).collect::<Vec<_>>(), [Status::Ok; 3]);
    assert_eq!(rows[0].message, "");
    assert_eq!(
        rows[2].message,
        "the energy audit closes above 1 %; results are unreliable"
    );
    assert!(rows[2].outputs[0].is_some());
    assert_eq!(
        summary["cases"],
        json!({"total": 3, "ok": 3, "invalid": 0, "failed": 0, "warned": 1})
    );
    assert_eq!(summary["outputs"]["angle"]["count"], json!(3));
}

// ------------------------------------------------------------------ sampling

#[test]
fn monte_carlo_mean_and_std_of_a_normal_input() {
    // n = 20000 draws: the mean within 4 standard errors σ/√n, the standard
    // deviation within 4 of its standard errors σ/√(2(n−1)).
    let s = study(&format!(
        "samples = 20000\nseed = 3\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.95, std = 0.003 }}\n{OUT}"
    ));
    let x: Vec<f64> = (0..s.case_count())
        .map(|i| s.case(i).values[0].as_f64().unwrap())
        .collect();
    let (m, sd) = mean_std(&x);
    let n = x.len() as f64;
    assert!((m - 0.95).abs() < 4.0 * 0.003 / n.sqrt(), "mean {m}");
    assert!((sd - 0.003).abs() < 4.0 * 0.003 / (2.0 * (n - 1.0)).sqrt(), "std {sd}");
}

#[test]
fn latin_hypercube_hits_every_stratum_once() {
    let n = 1000u64;
    let s = study(&format!(
        "samples = {n}\nseed = 11\nsampling = \"lhs\"\n\
         [[vary]]\nkey = \"option:x1\"\nuniform = {{ min = 0.0, max = 1.0 }}\n\
         [[vary]]\nkey = \"option:x2\"\nnormal = {{ mean = 2.0, std = 0.5 }}\n\
         [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.6, 1.8]\n\
         [[output]]\npath = \"y\"\n"
    ));
    assert_eq!(s.case_count(), 2 * n);
    for g in 0..2 {
        let cases: Vec<_> = (0..n).map(|i| s.case(g * n + i)).collect();
        for (j, to_unit) in [
            (0usize, Box::new(|x: f64| x) as Box<dyn Fn(f64) -> f64>),
            (1, Box::new(|x: f64| normal_cdf((x - 2.0) / 0.5))),
        ] {
            let mut hit = vec![0u32; n as usize];
            for c in &cases {
                let u = to_unit(c.values[j].as_f64().unwrap());
                hit[((u * n as f64).floor() as usize).min(n as usize - 1)] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "input {j}: strata hit {:?}", &hit[..10]);
        }
    }
    // The strata of the two inputs are paired differently (independent permutations).
    let strata = |j: usize| -> Vec<usize> {
        (0..20)
            .map(|i| (s.case(i).values[j].as_f64().unwrap() * 1000.0) as usize)
            .collect()
    };
    assert_ne!(
        strata(0),
        (0..20)
            .map(|i| (normal_cdf((s.case(i).values[1].as_f64().unwrap() - 2.0) / 0.5) * 1000.0) as usize)
            .collect::<Vec<_>>()
    );
    assert_ne!(strata(0), (0..20).collect::<Vec<_>>());
}

#[test]
fn truncated_and_lognormal_draws() {
    let s = study(&format!(
        "samples = 5000\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.1 }}\ntruncate = [0.85, 1.2]\n\
         [[vary]]\nkey = \"tractor:mass.total_kg\"\nlognormal = {{ mean = 3000.0, std = 300.0 }}\n{OUT}"
    ));
    let c: Vec<_> = (0..s.case_count()).map(|i| s.case(i)).collect();
    assert!(c.iter().all(|c| (0.85..=1.2).contains(&c.values[0].as_f64().unwrap())));
    let m: Vec<f64> = c.iter().map(|c| c.values[1].as_f64().unwrap()).collect();
    let (mean, sd) = mean_std(&m);
    // The file gives the variable's own mean and std: within 4 standard errors.
    assert!((mean - 3000.0).abs() < 4.0 * 300.0 / 5000f64.sqrt(), "{mean}");
    assert!((sd - 300.0).abs() < 0.05 * 300.0, "{sd}");
}

#[test]
fn correlated_normals_reproduce_their_covariance() {
    // The matrix of an `overturn cog` document, read from the JSON directly.
    let cov = [[4.0e-6, 0.0, 1.2e-6], [0.0, 1.0e-6, 0.0], [1.2e-6, 0.0, 9.0e-6]];
    let doc = json!({ "cog_m": [1.0, 0.0, 0.9], "cog_covariance_m2": cov }).to_string();
    let body = format!(
        "samples = 20000\nseed = 5\n[[correlated]]\n\
         keys = [\"tractor:mass.cog_m[0]\", \"tractor:mass.cog_m[1]\", \"tractor:mass.cog_m[2]\"]\n\
         names = [\"x\", \"y\", \"z\"]\ncovariance_from = {{ document = \"cog.json\" }}\n{OUT}"
    );
    let f = StudyFile::from_toml_str(&format!("{HEAD}{body}")).unwrap();
    assert_eq!(f.documents(), vec!["cog.json"]);
    let s = Study::new(
        f,
        BaseFiles {
            tractor: TRACTOR.into(),
            documents: [("cog.json".to_string(), doc)].into(),
            ..Default::default()
        },
    )
    .unwrap();
    let c: Vec<_> = (0..s.case_count()).map(|i| s.case(i)).collect();
    let col = |j: usize| c.iter().map(|c| c.values[j].as_f64().unwrap()).collect::<Vec<_>>();
    let (x, z) = (col(0), col(2));
    let (mx, sx) = mean_std(&x);
    let (mz, sz) = mean_std(&z);
    // Means default to the file's CoG; within 4 standard errors.
    let n = c.len() as f64;
    assert!((mx - 1.0).abs() < 4.0 * 2e-3 / n.sqrt());
    assert!((mz - 0.9).abs() < 4.0 * 3e-3 / n.sqrt());
    let r = x.iter().zip(&z).map(|(a, b)| (a - mx) * (b - mz)).sum::<f64>() / (n - 1.0) / (sx * sz);
    // ρ = 1.2e-6/(2e-3·3e-3) = 0.2; the standard error of r is (1−ρ²)/√n ≈ 0.0068.
    assert!((r - 0.2).abs() < 4.0 * 0.0068, "{r}");
    // The applied tree carries the draw.
    let t = s.case_trees(&c[7]).unwrap().tractor;
    assert_eq!(t["mass"]["cog_m"][2].as_float().unwrap(), z[7]);
}

// ------------------------------------------------------------------ estimators

#[test]
fn src_of_a_linear_model() {
    // y = 1·x1 + 2·x2 with σ1 = 1, σ2 = 0.5: the analytic SRCs are aⱼσⱼ/σ_y = 1/√2 each.
    let s = study(
        "samples = 4000\nseed = 9\n\
         [[vary]]\nkey = \"option:x1\"\nnormal = { mean = 0.0, std = 1.0 }\n\
         [[vary]]\nkey = \"option:x2\"\nnormal = { mean = 1.0, std = 0.5 }\n\
         [[output]]\npath = \"y\"\n",
    );
    let (rows, summary) = run_all(&s, linear(&[1.0, 2.0]));
    let src = &summary["sensitivity"]["src"]["y"];
    assert!((src["r_squared"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // Exactly linear: βⱼ = aⱼ sⱼ / s_y with the sample standard deviations.
    let y: Vec<f64> = rows.iter().map(|r| r.outputs[0].unwrap()).collect();
    let sy = mean_std(&y).1;
    for (j, a) in [1.0, 2.0].iter().enumerate() {
        let b = src["coefficients"][format!("option:x{}", j + 1)].as_f64().unwrap();
        let sj = mean_std(&column(&rows, j)).1;
        assert!((b - a * sj / sy).abs() < 1e-10, "{b}");
        assert!((b - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.02, "{b}");
    }
}

/// A grid of strings (a soil, a load's position) gets no regression
/// coefficient but its correlation ratio η²: y = a(level) + x with x ~ N(0, 1)
/// and level means 0 and 3 in equal shares has η² = 2.25 / (2.25 + 1) in the
/// population; from the cases, exactly Σ nₗ (ȳₗ − ȳ)² / Σ (y − ȳ)².
#[test]
fn a_grid_of_strings_gets_its_correlation_ratio() {
    let s = study(
        "samples = 2000\nseed = 4\n\
         [[vary]]\nname = \"soil\"\nkey = \"option:soil\"\nvalues = [\"firm\", \"soft\"]\n\
         [[vary]]\nkey = \"option:x1\"\nnormal = { mean = 0.0, std = 1.0 }\n\
         [[output]]\npath = \"y\"\n",
    );
    let level = |c: &CaseInputs| {
        if c.options["soil"].as_str() == Some("soft") {
            3.0
        } else {
            0.0
        }
    };
    let (rows, summary) = run_all(&s, |c: CaseInputs| {
        Ok::<_, CaseFailure>(json!({ "y": level(&c) + f(&c.options["x1"]) }))
    });
    let src = &summary["sensitivity"]["src"]["y"];
    assert!(src["coefficients"]["soil"].is_null(), "{src}");
    let eta = src["eta_squared"]["soil"].as_f64().unwrap();
    let y: Vec<f64> = rows.iter().map(|r| r.outputs[0].unwrap()).collect();
    let m = y.iter().sum::<f64>() / y.len() as f64;
    let (firm, soft) = y.split_at(2000);
    let between: f64 = [firm, soft]
        .iter()
        .map(|g| g.len() as f64 * (g.iter().sum::<f64>() / g.len() as f64 - m).powi(2))
        .sum();
    let total: f64 = y.iter().map(|v| (v - m).powi(2)).sum();
    // Sums in another order: round-off only.
    assert!((eta - between / total).abs() < 1e-12, "{eta} vs {}", between / total);
    // Sampling error of η² at n = 4000: about 0.01.
    assert!((eta - 2.25 / 3.25).abs() < 0.03, "{eta}");
    let means = &src["level_means"]["soil"];
    assert!(
        (means["soft"].as_f64().unwrap() - means["firm"].as_f64().unwrap() - 3.0).abs() < 0.1,
        "{means}"
    );
}

/// Sobol indices within 4 bootstrap standard errors (half the 95 % interval / 1.96)
/// of the analytic values, and those errors small enough to mean something.
fn check_sobol(summary: &Value, names: &[&str], first: &[f64], total: &[f64]) {
    let idx = &summary["sensitivity"]["sobol"]["y"]["indices"];
    for (j, name) in names.iter().enumerate() {
        for (what, exact) in [("first_order", first[j]), ("total", total[j])] {
            let est = idx[name][what].as_f64().unwrap();
            let ci = idx[name][format!("{what}_ci95")].as_array().unwrap();
            let se = (ci[1].as_f64().unwrap() - ci[0].as_f64().unwrap()) / (2.0 * 1.96);
            assert!(se < 0.03, "{name} {what}: bootstrap se {se}");
            assert!(
                (est - exact).abs() < 4.0 * se + 1e-3,
                "{name} {what}: {est} vs {exact} (se {se})"
            );
        }
    }
}

#[test]
fn sobol_indices_of_a_linear_model() {
    // y = x1 + 2 x2 + 3 x3, xⱼ ~ N(0, 1): Sⱼ = STⱼ = aⱼ²/Σa² = 1/14, 4/14, 9/14.
    let s = study(
        "samples = 4096\nseed = 21\nsensitivity = \"sobol\"\n\
         [[vary]]\nkey = \"option:x1\"\nname = \"x1\"\nnormal = { mean = 0.0, std = 1.0 }\n\
         [[vary]]\nkey = \"option:x2\"\nname = \"x2\"\nnormal = { mean = 0.0, std = 1.0 }\n\
         [[vary]]\nkey = \"option:x3\"\nname = \"x3\"\nnormal = { mean = 0.0, std = 1.0 }\n\
         [[output]]\npath = \"y\"\n",
    );
    assert_eq!(s.case_count(), 4096 * 5);
    let (_, summary) = run_all(&s, linear(&[1.0, 2.0, 3.0]));
    let exact = [1.0 / 14.0, 4.0 / 14.0, 9.0 / 14.0];
    check_sobol(&summary, &["x1", "x2", "x3"], &exact, &exact);
    assert_eq!(summary["sensitivity"]["sobol"]["y"]["base_samples_used"], json!(4096));
}

#[test]
fn sobol_indices_of_the_ishigami_function() {
    // a = 7, b = 0.1, xⱼ ~ U(−π, π) (Ishigami & Homma 1990): V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2,
    // V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = 8b²π⁸/225.
    let pi = std::f64::consts::PI;
    let (a, b) = (7.0, 0.1);
    let v = a * a / 8.0 + b * pi.powi(4) / 5.0 + b * b * pi.powi(8) / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + b * pi.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * pi.powi(8) / 225.0;
    let first = [v1 / v, v2 / v, 0.0];
    let total = [(v1 + v13) / v, v2 / v, v13 / v];
    for sampling in ["mc", "lhs"] {
        let s = study(&format!(
            "samples = 8192\nseed = 2\nsensitivity = \"sobol\"\nsampling = \"{sampling}\"\n\
             [[vary]]\nkey = \"option:x1\"\nname = \"x1\"\nuniform = {{ min = {m}, max = {p} }}\n\
             [[vary]]\nkey = \"option:x2\"\nname = \"x2\"\nuniform = {{ min = {m}, max = {p} }}\n\
             [[vary]]\nkey = \"option:x3\"\nname = \"x3\"\nuniform = {{ min = {m}, max = {p} }}\n\
             [[output]]\npath = \"y\"\n",
            m = -pi,
            p = pi
        ));
        let (_, summary) = run_all(&s, ishigami);
        check_sobol(&summary, &["x1", "x2", "x3"], &first, &total);
    }
}

#[test]
fn exceedance_probability_and_quantiles() {
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.5, 1.5, 21]\n{OUT}"
    ));
    let mut body = OUT.to_string();
    body.push_str("thresholds = { below = 45.0, above = 50.0 }\n");
    let s2 = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nlinspace = [0.5, 1.5, 21]\n{body}"
    ));
    let (rows, summary) = run_all(&s2, lever);
    let angles: Vec<f64> = rows.iter().map(|r| r.outputs[0].unwrap()).collect();
    let below = angles.iter().filter(|&&a| a < 45.0).count() as u64;
    let e = &summary["outputs"]["angle"]["exceedance"][0];
    assert_eq!(e["count"], json!(below));
    assert_eq!(e["probability"].as_f64().unwrap(), below as f64 / 21.0);
    let (lo, hi) = overturn_study::wilson_interval(below, 21);
    assert_eq!(e["ci95"], json!([lo, hi]));
    let mut sorted = angles.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(
        summary["outputs"]["angle"]["quantiles"]["p50"].as_f64().unwrap(),
        sorted[10]
    );
    // A pure grid has no standard error of the mean.
    assert!(summary["outputs"]["angle"].get("standard_error_of_mean").is_none());
    assert_eq!(s.case_count(), 21);
}

// ------------------------------------------------------------------ applying

fn point_inertia(points: &[(f64, [f64; 3])]) -> (f64, [f64; 3], [f64; 3], [f64; 3]) {
    let m: f64 = points.iter().map(|p| p.0).sum();
    let c: [f64; 3] = std::array::from_fn(|a| points.iter().map(|p| p.0 * p.1[a]).sum::<f64>() / m);
    let d = |p: &[f64; 3], a: usize| p[a] - c[a];
    let i = [
        points
            .iter()
            .map(|(w, p)| w * (d(p, 1).powi(2) + d(p, 2).powi(2)))
            .sum(),
        points
            .iter()
            .map(|(w, p)| w * (d(p, 0).powi(2) + d(p, 2).powi(2)))
            .sum(),
        points
            .iter()
            .map(|(w, p)| w * (d(p, 0).powi(2) + d(p, 1).powi(2)))
            .sum(),
    ];
    let prod = [
        points.iter().map(|(w, p)| w * d(p, 0) * d(p, 1)).sum(),
        points.iter().map(|(w, p)| w * d(p, 0) * d(p, 2)).sum(),
        points.iter().map(|(w, p)| w * d(p, 1) * d(p, 2)).sum(),
    ];
    (m, c, i, prod)
}

#[test]
fn add_mass_moves_cog_and_inertia_by_the_parallel_axis_theorem() {
    let body = [
        (1200.0, [0.2, 0.3, 0.8]),
        (900.0, [1.9, -0.2, 0.6]),
        (500.0, [0.9, 0.0, 1.6]),
        (400.0, [1.2, -0.4, 0.5]),
    ];
    let (m0, c0, i0, p0) = point_inertia(&body);
    let tractor = format!(
        "[mass]\ntotal_kg = {m0:?}\ncog_m = {c0:?}\ninertia_kg_m2 = {i0:?}\ninertia_products_kg_m2 = {p0:?}\n\
         [wheels]\nrear_track_m = 1.7\nrear_wheels_mass_kg = 600.0\n"
    );
    let s = study_with(
        &format!(
            "[[vary]]\nadd_mass = {{ at_m = [-0.6, 0.1, 0.7], rear_wheels = true }}\nvalues = [0.0, 350.0]\n{OUT}"
        ),
        &tractor,
    )
    .unwrap();
    assert_eq!(s.inputs()[0].name, "add_mass_kg");
    // Zero added mass leaves the file as it is.
    let t = s.case_trees(&s.case(0)).unwrap().tractor;
    assert_eq!(&t, s.base_tractor());
    let t = s.case_trees(&s.case(1)).unwrap().tractor;
    let mut all = body.to_vec();
    all.push((350.0, [-0.6, 0.1, 0.7]));
    let (m1, c1, i1, p1) = point_inertia(&all);
    let mass = &t["mass"];
    assert!((f(&mass["total_kg"]) - m1).abs() < 1e-9);
    for a in 0..3 {
        assert!((f(&mass["cog_m"][a]) - c1[a]).abs() < 1e-12, "cog {a}");
        assert!((f(&mass["inertia_kg_m2"][a]) - i1[a]).abs() < 1e-8, "inertia {a}");
        assert!(
            (f(&mass["inertia_products_kg_m2"][a]) - p1[a]).abs() < 1e-8,
            "product {a}"
        );
    }
    assert_eq!(f(&t["wheels"]["rear_wheels_mass_kg"]), 950.0);
    // A key edit and an added mass compose: the key first, then the mass.
    let s = study_with(
        &format!(
            "[[vary]]\nadd_mass = {{ at_m = [-0.6, 0.0, 0.7] }}\nname = \"ballast_kg\"\nvalues = [100.0]\n\
             [[vary]]\nkey = \"tractor:mass.total_kg\"\nvalues = [4000.0]\n{OUT}"
        ),
        &tractor,
    )
    .unwrap();
    let t = s.case_trees(&s.case(0)).unwrap().tractor;
    assert_eq!(f(&t["mass"]["total_kg"]), 4100.0);
}

/// `add_mass = { mass_kg = ... }` is the entry's `values` written in the
/// block: the same cases as the `values` grid, and refused beside another
/// source of values.
#[test]
fn add_mass_masses_in_the_block_are_its_values() {
    let with = |entry: &str| study(&format!("[[vary]]\n{entry}\n{OUT}"));
    let in_block = with("add_mass = { mass_kg = [0.0, 250, 500.0], at_m = [-0.6, 0.0, 0.7] }");
    let as_values = with("add_mass = { at_m = [-0.6, 0.0, 0.7] }\nvalues = [0.0, 250, 500.0]");
    assert_eq!(in_block.case_count(), 3);
    for i in 0..3 {
        assert_eq!(
            in_block.case_trees(&in_block.case(i)).unwrap(),
            as_values.case_trees(&as_values.case(i)).unwrap()
        );
    }
    let one = with("add_mass = { mass_kg = 400, at_m = [-0.6, 0.0, 0.7] }");
    assert_eq!(one.case_count(), 1);
    let t = one.case_trees(&one.case(0)).unwrap().tractor;
    assert_eq!(f(&t["mass"]["total_kg"]), 3400.0);
    let both = study_with(
        &format!("[[vary]]\nadd_mass = {{ mass_kg = 400, at_m = [0.0, 0.0, 0.5] }}\nvalues = [1.0]\n{OUT}"),
        TRACTOR,
    )
    .unwrap_err()
    .to_string();
    assert!(
        both.contains("vary[0].add_mass.mass_kg") && both.contains("`values`"),
        "{both}"
    );
    // A mass that is not one is named where it was written.
    for (masses, key) in [
        ("\"x\"", "vary[0].add_mass.mass_kg"),
        ("[100.0, true]", "vary[0].add_mass.mass_kg[1]"),
        ("[]", "vary[0].add_mass.mass_kg"),
    ] {
        let e = study_with(
            &format!("[[vary]]\nadd_mass = {{ mass_kg = {masses}, at_m = [0.0, 0.0, 0.5] }}\n{OUT}"),
            TRACTOR,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(&format!("`{key}`")), "{masses}: {e}");
    }
    // A mass in the ground would prop the tractor up (200 kg 2 m down raised
    // a falling angle from 35° to 54°): refused as a `[[load]]`'s CoG is.
    let p = problem(&format!(
        "[[vary]]\nadd_mass = {{ at_m = [0.8, 0.0, -2.0] }}\nvalues = [0.0, 200.0]\n{OUT}"
    ));
    assert_eq!(
        (p.key.as_str(), p.value.as_str()),
        ("vary[0].add_mass.at_m", "[0.8, 0.0, -2.0]")
    );
    assert!(p.constraint.contains("below the ground"), "{p}");
}

#[test]
fn add_mass_on_a_parts_tractor_adds_a_point_part() {
    let tractor = format!(
        "{TRACTOR}\n[[parts]]\nname = \"body\"\nshape = \"box\"\nsize_m = [2.0, 1.0, 1.0]\ncentre_m = [1.0, 0.0, 0.9]\nballast = true\n"
    );
    let s = study_with(
        &format!("[[vary]]\nname = \"implement_kg\"\nadd_mass = {{ at_m = [-0.5, 0.0, 0.6] }}\nvalues = [200.0, -100.0]\n{OUT}"),
        &tractor,
    )
    .unwrap();
    let t = s.case_trees(&s.case(0)).unwrap().tractor;
    let parts = t["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 2);
    assert_eq!(parts[1]["shape"].as_str(), Some("point"));
    assert_eq!(f(&parts[1]["mass_kg"]), 200.0);
    assert_eq!(f(&t["mass"]["total_kg"]), 3200.0);
    // No inertia in the file: none is invented (the model estimates it as before).
    assert!(t["mass"].get("inertia_kg_m2").is_none());
    // Removing mass would be a part of negative mass: the study's own refusal
    // names its added mass, not a `parts[1]` that the user's file lacks.
    let e = s.case_trees(&s.case(1)).unwrap_err();
    assert_eq!((e.key.as_str(), e.value.as_str()), ("implement_kg", "-100"));
    assert!(
        e.constraint
            .contains("is the study's added mass (`add_mass`), a point part `added mass (implement_kg)`"),
        "{e}"
    );
}

#[test]
fn the_edited_tractor_still_parses_as_a_tractor_file() {
    let s = study(
        "samples = 3\n[[vary]]\nadd_mass = { at_m = [-0.6, 0.0, 0.7] }\nuniform = { min = 0.0, max = 500.0 }\n\
         [[vary]]\nkey = \"tractor:wheels.rear_tyre.radius_m\"\nvalues = [0.75, 0.8]\n[[output]]\npath = \"y\"\n",
    );
    for i in 0..s.case_count() {
        let t = s.case_trees(&s.case(i)).unwrap().tractor;
        let text = toml::to_string(&t).unwrap();
        overturn_model::Tractor::from_toml_str(&text, "case").unwrap_or_else(|e| panic!("case {i}: {e}"));
    }
}

#[test]
fn options_integers_and_absent_option_keys() {
    let s = study(
        "options = { steps = 10 }\n[[vary]]\nkey = \"option:steps\"\nvalues = [20, 2.5]\n\
         [[vary]]\nkey = \"option:side\"\nvalues = [\"right\", \"left\"]\n[[output]]\npath = \"y\"\n",
    );
    let o = s.case_trees(&s.case(1)).unwrap().options;
    assert_eq!(o["steps"], toml::Value::Integer(20));
    assert_eq!(o["side"].as_str(), Some("left"));
    let e = s.case_trees(&s.case(2)).unwrap_err();
    assert_eq!(e.key, "option:steps");
    assert!(e.constraint.contains("whole number"), "{e}");
    // An option the base leaves out: whole numbers go in as integers (a count
    // such as `track_points` needs one), others as they are.
    let s = study("[[vary]]\nkey = \"option:track_points\"\nvalues = [3, 5.0, 2.5]\n[[output]]\npath = \"y\"\n");
    let written: Vec<toml::Value> = (0..3)
        .map(|i| s.case_trees(&s.case(i)).unwrap().options["track_points"].clone())
        .collect();
    assert_eq!(
        written,
        [
            toml::Value::Integer(3),
            toml::Value::Integer(5),
            toml::Value::Float(2.5)
        ]
    );
}

// ------------------------------------------------------------------ bad input

#[test]
fn unknown_key_suggests_the_nearest() {
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:wheels.rear_trak_m\"\nvalues = [1.5]\n{OUT}"
    ));
    assert_eq!(p.key, "tractor:wheels.rear_trak_m");
    assert_eq!(p.value, "\"wheels.rear_trak_m\"");
    assert!(p.constraint.contains("no such key in `wheels`"), "{p}");
    assert!(p.constraint.contains("nearest keys: `wheels.rear_track_m`"), "{p}");
}

#[test]
fn a_path_into_a_missing_block_says_so() {
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:front_axle.pivot_height_m\"\nvalues = [0.7]\n{OUT}"
    ));
    assert!(p.constraint.contains("has no block `front_axle`"), "{p}");
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[3]\"\nvalues = [0.7]\n{OUT}"
    ));
    assert!(
        p.constraint
            .contains("index 3 is out of range: `mass.cog_m` has 3 elements"),
        "{p}"
    );
    let p = problem(&format!(
        "[[vary]]\nkey = \"scenario:bank.height_m\"\nvalues = [0.7]\n{OUT}"
    ));
    assert!(p.constraint.contains("no scenario file"), "{p}");
    let p = problem(&format!("[[vary]]\nkey = \"mass.cog_m[2]\"\nvalues = [0.7]\n{OUT}"));
    assert!(p.constraint.contains("must start with `tractor:`"), "{p}");
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m\"\nnormal = {{ mean = 1.0, std = 0.1 }}\n{OUT}"
    ));
    assert!(p.constraint.contains("name one element"), "{p}");
}

#[test]
fn bad_distribution_parameters_are_named() {
    let p = problem(&format!(
        "samples = 10\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = -0.01 }}\n{OUT}"
    ));
    assert_eq!((p.key.as_str(), p.value.as_str()), ("vary[0].normal.std", "-0.01"));
    assert_eq!(p.constraint, "must be greater than zero");
    let p = problem(&format!(
        "samples = 10\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\ntriangular = {{ min = 0.8, mode = 1.2, max = 1.0 }}\n{OUT}"
    ));
    assert_eq!(p.key, "vary[0].triangular.mode");
    assert!(p.constraint.contains("between min = 0.8 and max = 1"), "{p}");
    let p = problem(&format!(
        "samples = 10\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.01 }}\ntruncate = [2.0, 3.0]\n{OUT}"
    ));
    assert_eq!(p.key, "vary[0].truncate");
    assert!(p.constraint.contains("keeps a probability"), "{p}");
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.01 }}\nvalues = [1.0]\n{OUT}"
    ));
    assert!(p.constraint.contains("exactly one of values"), "{p}");
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.01 }}\n{OUT}"
    ));
    assert_eq!((p.key.as_str(), p.value.as_str()), ("samples", "(missing)"));
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:name\"\nlinspace = [1.0, 2.0, 3]\n{OUT}"
    ));
    assert!(p.constraint.contains("the file's value there is a string"), "{p}");
    let p = problem(&format!(
        "samples = 1\n[[correlated]]\nkeys = [\"tractor:mass.cog_m[0]\", \"tractor:mass.cog_m[2]\"]\ncovariance = [[1.0, 2.0], [2.0, 1.0]]\n{OUT}"
    ));
    assert!(p.constraint.contains("positive semi-definite"), "{p}");
}

#[test]
fn sobol_needs_two_independent_inputs() {
    let p = problem(&format!(
        "samples = 100\nsensitivity = \"sobol\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.01 }}\n{OUT}"
    ));
    assert_eq!((p.key.as_str(), p.value.as_str()), ("sensitivity", "\"sobol\""));
    assert!(
        p.constraint.contains("at least 2 varied inputs; the study has 1"),
        "{p}"
    );
    let e = study_with(
        &format!(
            "samples = 100\nsensitivity = \"sobol\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = {{ mean = 0.9, std = 0.01 }}\n\
             [[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nvalues = [1.6, 1.7]\n{OUT}"
        ),
        TRACTOR,
    )
    .unwrap_err();
    assert!(e.to_string().contains("is a grid"), "{e}");
}

const CONFIGURATION: &str = "schema = \"overturn.configuration.v1\"\nname = \"loader\"\ntractor = \"t.toml\"\n\
    [[load]]\nname = \"bucket\"\nkind = \"front_implement\"\nmass_kg = 300.0\ncarried_by = \"rear_body\"\ncog_m = [3.0, 0.0, 0.8]\n";

/// A configuration file names its tractor in another file: given as the
/// tractor file's text it is refused with what to do, not with the tractor
/// parser's "unknown field `tractor`".
#[test]
fn a_configuration_file_given_as_the_tractor_text_is_refused() {
    let e = study_with(
        &format!("[[vary]]\nkey = \"configuration:load[0].mass_kg\"\nvalues = [500.0]\n{OUT}"),
        CONFIGURATION,
    )
    .unwrap_err();
    let p = &e.problems()[0];
    assert_eq!(p.key, "tractor", "{e}");
    assert!(
        p.constraint.contains("is a configuration file") && p.constraint.contains("StudyTexts::read"),
        "{p}"
    );
}

/// With the configuration's text beside its tractor file's, a case edits
/// both trees: `configuration:` keys the configuration, `tractor:` keys and
/// `add_mass` the tractor file; the hash depends on both files.
#[test]
fn a_configuration_study_edits_both_files() {
    let f = StudyFile::from_toml_str(&format!(
        "{HEAD}[[vary]]\nkey = \"configuration:load[0].mass_kg\"\nvalues = [100.0, 500.0]\n\
         [[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.95]\n{OUT}"
    ))
    .unwrap();
    let base = |configuration: &str| BaseFiles {
        tractor: TRACTOR.to_string(),
        configuration: Some(configuration.to_string()),
        ..Default::default()
    };
    let s = Study::new(f.clone(), base(CONFIGURATION)).unwrap_or_else(|e| panic!("{e}"));
    let t = s.case_trees(&s.case(1)).unwrap();
    assert_eq!(t.configuration.unwrap()["load"][0]["mass_kg"].as_float(), Some(500.0));
    assert_eq!(t.tractor["mass"]["cog_m"][2].as_float(), Some(0.95));
    let entries = s.case_entries(&s.case(1)).unwrap();
    assert_eq!(entries.configuration, s.case_trees(&s.case(1)).unwrap().configuration);
    let other = Study::new(f, base(&CONFIGURATION.replace("300.0", "301.0"))).unwrap();
    assert_ne!(s.hash(), other.hash(), "the configuration is in the hash");
}

/// A scenario file is read by handling and impact only: named for another
/// analysis it is refused, not passed over.
#[test]
fn a_scenario_for_an_analysis_that_reads_none_is_refused() {
    let p = problem(&format!(
        "scenario = \"brake.toml\"\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n{OUT}"
    ));
    assert_eq!((p.key.as_str(), p.value.as_str()), ("scenario", "\"brake.toml\""));
    assert!(
        p.constraint
            .contains("only the handling and impact analyses read a scenario file"),
        "{p}"
    );
}

/// A path to a string or an object is no output in any case: refused on the
/// base document (before any case runs), not a failed row of every case; a
/// null stays a missing output.
#[test]
fn an_output_path_to_a_string_or_an_object_is_refused_before_the_run() {
    let s = study(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n\
         [[output]]\nname = \"contact\"\npath = \"sides.right.general.first_lift_contact\"\n\
         [[output]]\nname = \"side\"\npath = \"sides.right\"\n\
         [[output]]\nname = \"nothing\"\npath = \"nothing\"\n",
    );
    let doc = json!({ "sides": { "right": { "general": { "first_lift_contact": "rear-left" } } }, "nothing": null });
    let e = s.check_outputs(&doc).unwrap_err();
    let p = e.problems();
    assert_eq!(p.len(), 2, "{e}");
    assert_eq!(
        (p[0].key.as_str(), p[0].value.as_str()),
        ("output[0].path", "\"sides.right.general.first_lift_contact\"")
    );
    assert!(
        p[0].constraint
            .contains("is a string in the analysis document, not a number"),
        "{}",
        p[0]
    );
    assert_eq!(p[1].key, "output[1].path");
    assert!(p[1].constraint.contains("is an object"), "{}", p[1]);
}

#[test]
fn an_output_path_not_in_the_document_lists_the_nearest() {
    let s = study(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n\
         [[output]]\nname = \"typo\"\npath = \"sides.right.general.overtrun_deg\"\n",
    );
    let doc = lever(CaseInputs {
        case: &s.case(0),
        tractor_entries: toml::Table::new(),
        base_tractor: s.base_tractor(),
        configuration: None,
        scenario: None,
        options: toml::Table::new(),
    })
    .unwrap();
    let e = s.check_outputs(&doc).unwrap_err();
    let p = &e.problems()[0];
    assert_eq!(p.key, "output[0].path");
    assert_eq!(p.value, "\"sides.right.general.overtrun_deg\"");
    assert!(
        p.constraint
            .contains("the nearest of its 3 numeric paths: `sides.right.general.overturn_deg`"),
        "{p}"
    );
    // During a run the same problem is the case's message.
    let (rows, _) = run_all(&s, lever);
    assert_eq!(rows[0].status, Status::Failed);
    assert!(rows[0].message.contains("overturn_deg"), "{}", rows[0].message);
}

/// The lever with a left side and a second event only when the CoG is
/// above 1 m (null and a one-event array below), as a tilt document of one
/// side or a handling run with fewer events has them.
fn lever_with_optional_parts(c: CaseInputs) -> Result<Value, CaseFailure> {
    let mut d = lever(c)?;
    let high = d["h"].as_f64().unwrap() > 1.0;
    d["sides"]["left"] = if high {
        json!({ "overturn_deg": 1.0 })
    } else {
        Value::Null
    };
    d["events"] = if high {
        json!([{ "time_s": 0.5 }, { "time_s": 1.5 }])
    } else {
        json!([{ "time_s": 0.5 }])
    };
    Ok(d)
}

/// A path through a null or past an array's end is a missing output of
/// that case, not a failed case (the other outputs stay), and the check on
/// the base document accepts it: another case's document may have the value.
/// A key that an object lacks and a step into a number are still refused,
/// and the nearest paths offered are numbers and booleans only.
#[test]
fn an_output_path_through_a_null_or_past_an_array_end_is_missing() {
    let outputs = "[[output]]\nname = \"angle\"\npath = \"sides.right.general.overturn_deg\"\n\
                   [[output]]\nname = \"left\"\npath = \"sides.left.overturn_deg\"\n\
                   [[output]]\nname = \"second\"\npath = \"events[1].time_s\"\n";
    let s = study(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9, 1.1]\n{outputs}"
    ));
    let base = lever_with_optional_parts(CaseInputs {
        case: &s.case(0),
        tractor_entries: toml::Table::new(),
        base_tractor: s.base_tractor(),
        configuration: None,
        scenario: None,
        options: toml::Table::new(),
    })
    .unwrap();
    s.check_outputs(&base).unwrap_or_else(|e| panic!("{e}"));
    let (rows, summary) = run_all(&s, lever_with_optional_parts);
    assert_eq!(
        rows.iter().map(|r| (r.status, r.message.as_str())).collect::<Vec<_>>(),
        [(Status::Ok, ""), (Status::Ok, "")]
    );
    assert_eq!(rows[0].outputs[1..], [None, None]);
    assert!(rows[0].outputs[0].is_some());
    assert_eq!(rows[1].outputs[1..], [Some(1.0), Some(1.5)]);
    assert_eq!(summary["outputs"]["left"]["missing"], 1, "{summary}");

    let typos = study(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n\
         [[output]]\nname = \"typo\"\npath = \"sides.rigth.general.overturn_deg\"\n\
         [[output]]\nname = \"into\"\npath = \"h.more\"\n",
    );
    let e = typos.check_outputs(&base).unwrap_err();
    let p = e.problems();
    assert_eq!(p.len(), 2, "{e}");
    assert_eq!(p[0].value, "\"sides.rigth.general.overturn_deg\"");
    assert!(
        p[0].constraint
            .contains("the nearest of its 4 numeric paths: `sides.right.general.overturn_deg`")
            && !p[0].constraint.contains("`sides.left`")
            && !p[0].constraint.contains("`nothing`"),
        "{}",
        p[0]
    );
    assert_eq!(p[1].value, "\"h.more\"");
}

#[test]
fn shard_spec_out_of_range() {
    let p = ShardSpec::parse("3/2").unwrap_err();
    assert_eq!((p.key.as_str(), p.value.as_str()), ("--shard", "\"3/2\""));
    assert!(p.constraint.contains("I must be less than N"), "{p}");
}

#[test]
fn duplicate_names_and_keys() {
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [1.0]\n{OUT}"
    ));
    assert!(p.constraint.contains("varied twice"), "{p}");
    let p = problem(&format!(
        "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nname = \"angle\"\nvalues = [0.9]\n{OUT}"
    ));
    assert!(p.constraint.contains("its own name"), "{p}");
    let p = problem("[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nvalues = [0.9]\n");
    assert_eq!(p.key, "output");
    // A name heads a column and names plot files: a line break would split
    // the CSV header's line in a reader that does not follow its quotes.
    for bad in ["\"a\\nb\"", "\"  \"", "\"a\\tb\""] {
        let p = problem(&format!(
            "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nname = {bad}\nvalues = [0.9]\n{OUT}"
        ));
        assert_eq!(p.key, "name", "{bad}: {p}");
        assert!(p.constraint.contains("without line breaks or tabs"), "{bad}: {p}");
    }
}

/// A case's edited entries over the base file are the whole edited tree
/// (`case_entries` against `case_trees`), for key edits, added masses on a
/// parts tractor with the rear wheels, options and a refused edit (whose
/// message is the whole tree's).
#[test]
fn edited_entries_over_the_base_file_are_the_whole_edited_tree() {
    let tractor = format!(
        "{TRACTOR}\n[[parts]]\nname = \"body\"\nshape = \"box\"\nsize_m = [2.0, 1.0, 1.0]\ncentre_m = [1.0, 0.0, 0.9]\nballast = true\n"
    );
    let s = study_with(
        &format!(
            "samples = 4\n[[vary]]\nadd_mass = {{ at_m = [-0.6, 0.0, 0.7], rear_wheels = true }}\n\
             uniform = {{ min = 0.0, max = 500.0 }}\n[[vary]]\nkey = \"tractor:wheels.rear_track_m\"\n\
             values = [1.6, 1.8]\n[[vary]]\nkey = \"option:heading_step_deg\"\nvalues = [5.0]\n{OUT}"
        ),
        &tractor,
    )
    .unwrap();
    for i in 0..s.case_count() {
        let case = s.case(i);
        let whole = s.case_trees(&case).unwrap();
        let entries = s.case_entries(&case).unwrap();
        let table = entries.tractor.as_table().unwrap().clone();
        let keys: Vec<&String> = table.keys().collect();
        assert_eq!(keys, ["mass", "parts", "wheels"], "only what the edits touch");
        let c = CaseInputs {
            case: &case,
            tractor_entries: table,
            base_tractor: s.base_tractor(),
            configuration: entries.configuration,
            scenario: entries.scenario,
            options: entries.options,
        };
        assert_eq!(c.tractor(), whole.tractor, "case {i}");
        assert_eq!(
            (c.configuration, c.scenario, c.options),
            (whole.configuration, whole.scenario, whole.options)
        );
    }
    // An edit that a case refuses (a negative total mass): the same refusal.
    let s = study("[[vary]]\nadd_mass = { at_m = [0.0, 0.0, 0.5] }\nvalues = [-1.0e7]\n[[output]]\npath = \"y\"\n");
    let case = s.case(0);
    assert_eq!(
        s.case_entries(&case).unwrap_err().to_string(),
        s.case_trees(&case).unwrap_err().to_string()
    );
}

/// A store that fails, or panics, at its `fail_at`-th chunk (counted from 1).
struct Failing {
    inner: MemorySink,
    stores: usize,
    fail_at: usize,
    panic: bool,
}

impl ChunkSink for Failing {
    fn stored(&self, hash: &str, shard: ShardSpec) -> Result<std::collections::BTreeSet<u64>, StudyError> {
        self.inner.stored(hash, shard)
    }
    fn store(&mut self, chunk: overturn_study::Chunk) -> Result<(), StudyError> {
        self.stores += 1;
        if self.stores == self.fail_at {
            if self.panic {
                panic!("the store panics on purpose");
            }
            return Err(StudyError::Sink("the disk is full".into()));
        }
        self.inner.store(chunk)
    }
}

/// A store that fails ends the run with its error; what was stored before
/// stays, and a resume into a working store completes the same rows as one
/// run. A store that panics ends the run with its panic, and nothing hangs.
#[test]
fn a_failing_store_ends_the_run_and_keeps_what_it_stored() {
    let s = mixed_study();
    let (rows, _) = run_all(&s, lever);
    let mut sink = Failing {
        inner: MemorySink::default(),
        stores: 0,
        fail_at: 2,
        panic: false,
    };
    let e = run(&s, ShardSpec::ALL, lever, &mut sink, &NoProgress).unwrap_err();
    assert!(e.to_string().contains("the disk is full"), "{e}");
    let kept: Vec<u64> = sink.inner.chunks.iter().map(|c| c.ordinal).collect();
    assert_eq!(kept, vec![0], "the first chunk is stored, the failed one is not");
    let mut store = sink.inner;
    let report = run(&s, ShardSpec::ALL, lever, &mut store, &NoProgress).unwrap();
    assert_eq!((report.resumed, report.chunks_stored), (1024, 2));
    assert_eq!(merge_chunks(&s, &store.chunks).unwrap(), rows);

    let mut panicking = Failing {
        inner: MemorySink::default(),
        stores: 0,
        fail_at: 1,
        panic: true,
    };
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(&s, ShardSpec::ALL, lever, &mut panicking, &NoProgress)
    }));
    assert!(outcome.is_err(), "the store's panic reaches the caller");
    assert!(panicking.inner.chunks.is_empty());
}

/// Missing cases that are whole shards are named as the shards, other missing
/// cases as the list; repeated cases say whether a shard's chunks came twice
/// or two splits overlap; the problem keeps the key, value and constraint.
#[test]
fn missing_and_repeated_cases_name_their_shards() {
    let s = mixed_study();
    let shard = |t: &str| ShardSpec::parse(t).unwrap();
    let chunks_of = |t: &str| {
        let mut sink = MemorySink::default();
        run(&s, shard(t), lever, &mut sink, &NoProgress).unwrap();
        sink.chunks
    };
    let (half0, half1) = (chunks_of("0/2"), chunks_of("1/2"));
    assert_eq!((half0.len(), half1.len()), (2, 2));
    let both = |e: StudyError, chunks: &[overturn_study::Chunk]| {
        let ids: Vec<ChunkId> = chunks.iter().map(ChunkId::of).collect();
        let from_ids = check_coverage(&s, &ids).unwrap_err().to_string();
        assert_eq!(e.to_string(), from_ids);
        assert_eq!(e.problems()[0].key, "cases");
        from_ids
    };
    let e = merge_chunks(&s, &half0).unwrap_err();
    assert_eq!(
        both(e, &half0),
        "shard 1/2 (cases 1, 3, 5, …) is missing (1100 of 2200 cases): run it (`--shard 1/2`) and merge it with the others"
    );
    // Its second chunk lost: not a whole shard, so the cases are listed.
    let partial: Vec<_> = half0.iter().chain(&half1[..1]).cloned().collect();
    let e = both(merge_chunks(&s, &partial).unwrap_err(), &partial);
    assert!(
        e.starts_with("`cases` = 2049, 2051, 2053,") && e.contains("76 of 2200 cases are missing"),
        "{e}"
    );
    let quarter = chunks_of("0/4");
    let e = both(merge_chunks(&s, &quarter).unwrap_err(), &quarter);
    assert!(
        e.starts_with("shards 1/4, 2/4 and 3/4 (cases 1, 2, 3, …) are missing (1650 of 2200 cases)"),
        "{e}"
    );
    // A shard's chunk twice, and two splits' chunks together.
    let twice: Vec<_> = half0.iter().chain(&half1).chain(&half1[1..]).cloned().collect();
    let e = both(merge_chunks(&s, &twice).unwrap_err(), &twice);
    assert!(
        e.starts_with("the chunks of shard 1/2 are given more than once: cases 2049, 2051"),
        "{e}"
    );
    let mixed: Vec<_> = half0.iter().chain(&chunks_of("0/1")).cloned().collect();
    let e = both(merge_chunks(&s, &mixed).unwrap_err(), &mixed);
    assert!(
        e.contains("present more than once: they come from chunks of shard 0/2 and of the unsharded run"),
        "{e}"
    );
    let shards: std::collections::BTreeSet<ShardSpec> = ["0/8", "1/8", "2/8", "5/8", "7/8", "1/3", "0/1"]
        .into_iter()
        .map(shard)
        .collect();
    assert_eq!(
        overturn_study::describe_shards(&shards),
        "of shard 1/3 and of shards 0/8, 1/8, 2/8, … (5 of 8) and of the unsharded run"
    );
}

/// A chunk whose rows do not have the study's inputs and outputs (a damaged
/// file) is refused by the merge and by the streamed reading, not indexed.
#[test]
fn a_chunk_with_rows_of_the_wrong_width_is_refused() {
    let s = mixed_study();
    let mut sink = MemorySink::default();
    run(&s, ShardSpec::ALL, lever, &mut sink, &NoProgress).unwrap();
    let mut chunks = sink.chunks.clone();
    chunks[1].rows[7].outputs.pop();
    let e = merge_chunks(&s, &chunks).unwrap_err();
    assert!(e.to_string().contains("damaged chunk"), "{e}");
    let ids: Vec<ChunkId> = chunks.iter().map(ChunkId::of).collect();
    let e = rows_in_case_order(&s, &ids, |id| Ok(chunks[id.ordinal as usize].clone()), |_| Ok(())).unwrap_err();
    assert!(e.to_string().contains("damaged chunk"), "{e}");
    chunks[1].rows[7].outputs.push(None);
    chunks[2].rows[0].inputs.push(InputValue::Bool(true));
    assert!(merge_chunks(&s, &chunks).unwrap_err().to_string().contains("inputs"));
}
