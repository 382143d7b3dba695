//! Zero allocation in the static analysis's inner loops (the heading sweep,
//! the contact-force curves), counted with a counting global allocator.
//! Studies run the analysis millions of times; an allocation per heading or
//! per curve point was a fifth of its instructions.

use overturn_stability::general::{GeneralModel, GeneralOptions};
use overturn_stability::statics::{analyse, heading_sweep, StaticOptions};
use overturn_testkit::alloc_count::{allocations_in, CountingAlloc};
use overturn_testkit::example_tractor;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

const TRACTORS: [&str; 8] = [
    "reference_4wd.toml",
    "reference_4wd_rops.toml",
    "narrow_track_4wd.toml",
    "rigid_box.toml",
    "tracked_miniature_1to11.toml",
    "fiat_666dt.toml",
    "daeho_rt135.toml",
    "daeho_rt135_1to20.toml",
];

#[test]
fn the_heading_sweep_allocates_nothing_per_heading() {
    for name in TRACTORS {
        let model = GeneralModel::new(&example_tractor(name), GeneralOptions::default()).unwrap();
        let max = 89f64.to_radians();
        // The model builds each wheel's mechanism when a path first needs it: once, before counting.
        heading_sweep(&model, 1f64.to_radians(), max);
        let (a360, r360) = allocations_in(|| heading_sweep(&model, 1f64.to_radians(), max));
        let (a720, r720) = allocations_in(|| heading_sweep(&model, 0.5f64.to_radians(), max));
        assert_eq!((r360.len(), r720.len()), (360, 720));
        // Exact: twice the headings, the same allocations (the buffers and the
        // result), so that no heading allocates.
        assert_eq!(
            a360, a720,
            "{name}: {a360} allocations for 360 headings, {a720} for 720"
        );
    }
}

#[test]
fn the_complete_analysis_allocates_nothing_per_heading_or_curve_point() {
    for name in TRACTORS {
        let t = example_tractor(name);
        let coarse = StaticOptions::default();
        let fine = StaticOptions {
            heading_step: coarse.heading_step / 2.0,
            curve_step: coarse.curve_step / 2.0,
            ..coarse
        };
        let (a, ra) = allocations_in(|| analyse(&t, &coarse).unwrap());
        let (b, rb) = allocations_in(|| analyse(&t, &fine).unwrap());
        assert_eq!(rb.by_heading.len(), 2 * ra.by_heading.len());
        assert!(rb.sides[0].curves.slope.len() > ra.sides[0].curves.slope.len());
        // Exact: twice the headings and curve points, the same allocations
        // (the model, the buffers, the results), so that no point allocates.
        assert_eq!(
            a, b,
            "{name}: {a} allocations at the default steps, {b} at half of them"
        );
    }
}
