//! Speed of the roll-plane impact model: a 5-s bank overturn under the
//! default adaptive step control and at Chisholm's fixed steps (1 ms before
//! the first impact, 0.5 ms after), no time series recorded, as a sweep would
//! run it; and the impulse model on the same case.
//!
//! `cargo bench -p overturn-rollplane --bench rollplane`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use overturn_model::Tractor;
use overturn_rollplane::{ImpactScenario, RollPlaneModel, StepControl};

fn reference() -> Tractor {
    overturn_testkit::example_tractor("reference_4wd.toml")
}

fn bank_5s() -> ImpactScenario {
    let mut s = ImpactScenario::bank(3.0, 20f64.to_radians());
    s.settings.duration = 5.0;
    // Run the full 5 s even if the tractor settles earlier.
    s.settings.rest_time = 10.0;
    s.settings.output_interval = None;
    s.impulse.output_interval = None;
    s
}

fn bench(c: &mut Criterion) {
    let tractor = reference();
    let scenario = bank_5s();
    let model = RollPlaneModel::from_tractor(&tractor, scenario.side);
    let mut g = c.benchmark_group("rollplane");
    g.sample_size(20);
    g.bench_function("bank_3m_5s", |b| {
        b.iter(|| black_box(scenario.run(black_box(&model)).expect("run")))
    });
    let mut fixed = scenario.clone();
    fixed.settings.step_control = StepControl::Fixed;
    g.bench_function("bank_3m_5s_seed_steps", |b| {
        b.iter(|| black_box(fixed.run(black_box(&model)).expect("run")))
    });
    g.bench_function("bank_3m_impulse_model", |b| {
        b.iter(|| black_box(scenario.run_impulse(black_box(&model)).expect("run")))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
