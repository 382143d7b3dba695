//! # overturn-study
//!
//! Studies over any `overturn` analysis: parameter grids (full factorial or
//! zipped), Monte Carlo and Latin hypercube sampling of distributions,
//! correlated normal inputs, Sobol sensitivity by Saltelli's design; cases run
//! in parallel, in chunks that can be stored, resumed, sharded and merged, with
//! results that are bit-identical however they were computed.
//!
//! This crate runs no analysis (the study file names one by
//! [`overturn_model::Analysis`]) and does no I/O. The caller reads the files,
//! hands their text in ([`BaseFiles`]), and runs the cases with a closure that
//! turns a case's edited TOML trees into the analysis's JSON document; the
//! finished chunks go to a [`ChunkSink`]. The study file format, the
//! determinism rules and the estimators are described in `docs/studies.md`.
//!
//! Units: every input is in its key's file unit (the study edits the files as
//! written: `cog_m` in m, `rear_track_m` in m, angles in degrees where the file
//! has degrees); `add_mass` values are kg at a point in m.
//!
//! ```
//! use overturn_study::{merge_chunks, run, summarize, BaseFiles, CaseFailure, MemorySink, NoProgress,
//!                      ShardSpec, Study, StudyFile};
//!
//! let study = StudyFile::from_toml_str(r#"
//!     schema = "overturn.study.v1"
//!     name = "lever"
//!     tractor = "t.toml"
//!     analysis = "static"
//!     samples = 200
//!     seed = 7
//!     [[vary]]
//!     key = "tractor:mass.cog_m[2]"
//!     normal = { mean = 0.9, std = 0.01 }
//!     [[vary]]
//!     key = "tractor:wheels.rear_track_m"
//!     values = [1.6, 1.8]
//!     [[output]]
//!     name = "angle_deg"
//!     path = "angle_deg"
//!     thresholds = { below = 43.0 }
//! "#).unwrap();
//! let tractor = "[mass]\ncog_m = [1.0, 0.0, 0.9]\n[wheels]\nrear_track_m = 1.7\n".to_string();
//! let study = Study::new(study, BaseFiles { tractor, ..Default::default() }).unwrap();
//! assert_eq!(study.case_count(), 2 * 200);
//!
//! // The "analysis": the rigid-body falling angle atan((t/2)/h).
//! let analysis = |c: overturn_study::CaseInputs| {
//!     let h = c.tractor()["mass"]["cog_m"][2].as_float().ok_or_else(|| CaseFailure::invalid("no h"))?;
//!     let t = c.tractor()["wheels"]["rear_track_m"].as_float().ok_or_else(|| CaseFailure::invalid("no t"))?;
//!     Ok(serde_json::json!({ "angle_deg": (0.5 * t / h).atan().to_degrees() }))
//! };
//! let mut sink = MemorySink::default();
//! run(&study, ShardSpec::ALL, analysis, &mut sink, &NoProgress).unwrap();
//! let rows = merge_chunks(&study, &sink.chunks).unwrap();
//! let summary = summarize(&study, &rows).unwrap();
//! let mean = summary["outputs"]["angle_deg"]["mean"].as_f64().unwrap();
//! assert!((mean - 44.0).abs() < 1.0);
//! ```
//!
//! [`table`] turns the rows into the CSV (and Parquet) bytes; the command line
//! writes them to disk.

mod codec;
mod design;
mod dist;
mod error;
mod file;
mod hash;
mod merge;
pub mod order;
mod passes;
mod paths;
mod run;
mod summary;
pub mod table;
mod texts;

pub use codec::{chunks_from_bytes, chunks_to_bytes};
pub use design::{BaseFiles, Case, CaseTrees, FileEdits, InputInfo, InputValue, Study, MAX_CASES};
pub use dist::{normal_cdf, normal_quantile, Marginal};
pub use error::{Problem, StudyError};
pub use file::{
    AddMassBlock, Combine, CorrelatedBlock, CovarianceFrom, MeanStd, MinMax, MinModeMax, OutputBlock, Sampling,
    Sensitivity, StudyFile, Thresholds, VaryBlock, DEFAULT_COVARIANCE_PATH, STUDY_SCHEMA,
};
pub use merge::{check_coverage, describe_shards, merge_chunks, merge_owned_chunks, rows_in_case_order, ChunkId};
pub use passes::{finish_passes, Pass, Replay};
pub use paths::{edit_distance, json_at, json_reach, parse_path, Reached, Segment};
pub use run::{
    check_threads, run, run_analysis, run_case, CaseAnalysis, CaseDocument, CaseFailure, CaseInputs, Chunk, ChunkSink,
    MemorySink, NoProgress, Progress, Row, RunReport, ShardSpec, Status, CHUNK_CASES, MAX_THREADS,
};
pub use summary::{
    quantile_sorted, sobol_indices, standardized_regression, summarize, wilson_interval, Summarizer,
    BOOTSTRAP_RESAMPLES, QUANTILE_LEVELS, SUMMARY_SCHEMA,
};
pub use texts::{ReadError, StudyTexts, CONFIGURATION_TRACTOR_KEY};
