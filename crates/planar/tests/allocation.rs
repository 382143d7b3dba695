//! No allocation per step in the handling model's integration, counted with
//! a counting global allocator (`overturn_testkit::alloc_count`).

use overturn_planar::{simulate, OverturnLimit, Preset, PresetOptions, Scenario};
use overturn_testkit::alloc_count::{allocations_in, CountingAlloc};
use overturn_testkit::example_tractor;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn the_handling_model_allocates_nothing_per_step() {
    let t = example_tractor("reference_4wd.toml");
    let mut s = Scenario::preset(Preset::SteadyCircle, &t, &PresetOptions::default());
    // One time-series sample (the start): the series is the output, not the loop.
    s.output_interval = 1e3;
    let limit = OverturnLimit::support_axis(&t, s.gravity).unwrap();
    s.duration = 5.0;
    let (n5, r5) = allocations_in(|| simulate(&t, &s, &limit).unwrap());
    s.duration = 10.0;
    let (n10, r10) = allocations_in(|| simulate(&t, &s, &limit).unwrap());
    assert_eq!((r5.end_time, r10.end_time), (5.0, 10.0));
    // Exact: five more simulated seconds (5 000 more 1-ms steps), the same allocations.
    assert_eq!(n5, n10, "{n5} allocations in 5 s, {n10} in 10 s");
}
