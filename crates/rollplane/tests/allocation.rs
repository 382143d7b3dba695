//! No allocation per step in the roll-plane integrations (the force–deflection
//! model and the plastic-impulse model), counted with a counting global
//! allocator (`overturn_testkit::alloc_count`). The impulse model allocated
//! three times per step (30 000 times in a 5-s bank fall) before.

use overturn_rollplane::{ImpactScenario, RollPlaneModel};
use overturn_testkit::alloc_count::{allocations_in, CountingAlloc};
use overturn_testkit::example_tractor;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

/// The 3 m bank fall of the bench, run for `duration` whatever happens.
fn bank(duration: f64) -> ImpactScenario {
    let mut s = ImpactScenario::bank(3.0, 20f64.to_radians());
    s.settings.duration = duration;
    s.settings.rest_time = 100.0;
    s.settings.output_interval = None;
    s.impulse.output_interval = None;
    s
}

#[test]
fn the_roll_plane_integrations_allocate_nothing_per_step() {
    let t = example_tractor("reference_4wd.toml");
    let (short, long) = (bank(5.0), bank(10.0));
    let model = RollPlaneModel::from_tractor(&t, short.side);
    let (f5, _) = allocations_in(|| short.run(&model).unwrap());
    let (f10, _) = allocations_in(|| long.run(&model).unwrap());
    let (i5, _) = allocations_in(|| short.run_impulse(&model).unwrap());
    let (i10, _) = allocations_in(|| long.run_impulse(&model).unwrap());
    // Five more seconds are about 10 000 more steps: what they may add is the
    // growth of the result's lists (impacts, events: a doubling each, a few
    // dozen at most), not an allocation per step.
    assert!(
        f10 - f5 <= 32,
        "force–deflection: {f5} allocations in 5 s, {f10} in 10 s"
    );
    assert!(i10 - i5 <= 32, "impulse model: {i5} allocations in 5 s, {i10} in 10 s");
}
