//! Wall time of the planar handling model per simulated second.
//!
//! Each benchmark runs one whole manoeuvre (the default adaptive RK4 steps on
//! the 1 ms grid, docs/methods.md §9; time series at 10 ms); the throughput is given in simulated milliseconds, so criterion's
//! `Melem/s` reads as "simulated seconds per wall millisecond" and the time per
//! iteration divided by the manoeuvre's duration is the wall time per simulated second.
//!
//! `cargo bench -p overturn-planar --bench planar`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use overturn_model::Tractor;
use overturn_planar::{simulate, Differential, OverturnLimit, Preset, PresetOptions, Scenario, TractionSoil};

use overturn_testkit::{example_text, example_tractor};

fn scenario(name: &str) -> Scenario {
    Scenario::from_toml_str(&example_text(name), name).unwrap()
}

fn cases() -> Vec<(&'static str, Tractor, Scenario)> {
    let reference = example_tractor("reference_4wd.toml");
    let fiat = example_tractor("fiat_666dt.toml");
    let preset = |p: Preset, t: &Tractor| Scenario::preset(p, t, &PresetOptions::default());
    let mut open_j_turn = preset(Preset::JTurn, &reference);
    open_j_turn.soil = TractionSoil::preset("firm_soil").unwrap();
    open_j_turn.drive.differential = Differential::Open;
    vec![
        ("braking_fiat", fiat.clone(), preset(Preset::Braking, &fiat)),
        (
            "steady_circle_reference",
            reference.clone(),
            preset(Preset::SteadyCircle, &reference),
        ),
        (
            "step_steer_reference",
            reference.clone(),
            preset(Preset::StepSteer, &reference),
        ),
        ("j_turn_preset_reference", reference.clone(), open_j_turn),
        (
            "j_turn_lift_reference",
            reference.clone(),
            scenario("handling_j_turn.toml"),
        ),
        ("j_turn_lift_reference_step_5ms", reference.clone(), {
            let mut s = scenario("handling_j_turn.toml");
            s.step = 5e-3;
            s
        }),
        (
            "lane_change_reference",
            reference.clone(),
            scenario("handling_lane_change.toml"),
        ),
        (
            "braking_in_turn_reference",
            reference,
            scenario("handling_braking_in_turn.toml"),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("planar");
    g.sample_size(10);
    for (name, tractor, scenario) in cases() {
        let limit = OverturnLimit::support_axis(&tractor, scenario.gravity).unwrap();
        // Simulated time actually covered (braking runs end at standstill).
        let simulated = simulate(&tractor, &scenario, &limit).unwrap().end_time;
        g.throughput(Throughput::Elements((simulated * 1e3).round() as u64));
        g.bench_with_input(BenchmarkId::new(name, format!("{simulated:.2}s")), &scenario, |b, s| {
            b.iter(|| simulate(&tractor, s, &limit).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
