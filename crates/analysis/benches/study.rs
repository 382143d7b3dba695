//! Static cases per second, and the study machinery's overhead against the
//! bare analysis loop, side by side on the same cases (docs/validation.md,
//! "Studies"). Run with `cargo bench -p overturn-analysis --bench study`.
//!
//! - `bare`: the static analysis and the values at the study's output paths
//!   (`document_reading`) on tractors built beforehand: what the analysis
//!   itself costs;
//! - `study`: `overturn_study::run_analysis` with the command's case runner
//!   (`CaseRunner`): the case's draw, its edit (of the parsed base file, or
//!   of the TOML trees read again), the validation and the tractor's
//!   construction, the analysis, the output extraction and the chunk
//!   (encoded as the command stores it, on the thread that
//!   `overturn_study::run_analysis` stores chunks from);
//!
//! each with 1 and 2 rayon threads.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use overturn_analysis::{cases::CaseRunner, Analysis, Reads};
use overturn_study::{BaseFiles, Chunk, ChunkSink, NoProgress, ShardSpec, Study, StudyError, StudyFile};
use rayon::prelude::*;

const CASES: u64 = 2048;

fn study() -> Study {
    let file = StudyFile::from_toml_str(&format!(
        r#"
schema = "overturn.study.v1"
name = "bench"
tractor = "reference_4wd.toml"
analysis = "static"
samples = {CASES}
seed = 1
[[vary]]
key = "tractor:mass.cog_m[2]"
normal = {{ mean = 0.95, std = 0.01 }}
[[output]]
path = "sides.right.general.overturn_deg"
"#
    ))
    .unwrap();
    let tractor = overturn_testkit::example_text("reference_4wd.toml");
    Study::new(
        file,
        BaseFiles {
            tractor,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Encodes every chunk as the command's store does, keeps nothing.
struct BytesSink(usize);

impl ChunkSink for BytesSink {
    fn stored(&self, _: &str, _: ShardSpec) -> Result<std::collections::BTreeSet<u64>, StudyError> {
        Ok(Default::default())
    }
    fn store(&mut self, chunk: Chunk) -> Result<(), StudyError> {
        self.0 += chunk.to_bytes().len();
        Ok(())
    }
}

fn bench(c: &mut Criterion) {
    let s = study();
    // The bare loop's tractors: the same cases, built before the clock starts.
    let tractors: Vec<overturn_model::Tractor> = (0..CASES)
        .map(|i| {
            let t = s.case_trees(&s.case(i)).unwrap().tractor;
            let f: overturn_model::TractorFile = t.try_into().unwrap();
            overturn_model::Tractor::from_file(&f).unwrap()
        })
        .collect();
    let paths = overturn_analysis::ReadPaths::new(&s.output_paths());
    let options = s.base_options().clone();
    let runner = CaseRunner::new(&s, "").unwrap();
    let mut g = c.benchmark_group("static_cases");
    g.throughput(Throughput::Elements(CASES));
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_with_input(BenchmarkId::new("bare", threads), &threads, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    tractors
                        .par_iter()
                        .map(|t| {
                            overturn_analysis::document_reading(
                                Analysis::Static,
                                t,
                                None,
                                &options,
                                Reads::Paths(&paths),
                            )
                            .unwrap()
                        })
                        .filter(|v| v["sides"]["right"]["general"]["overturn_deg"].is_number())
                        .count()
                })
            })
        });
        g.bench_with_input(BenchmarkId::new("study", threads), &threads, |b, _| {
            b.iter(|| {
                pool.install(|| {
                    let mut sink = BytesSink(0);
                    overturn_study::run_analysis(&s, ShardSpec::ALL, &runner, &mut sink, &NoProgress).unwrap();
                    sink.0
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
