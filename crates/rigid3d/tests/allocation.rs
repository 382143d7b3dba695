//! No allocation in the 3D simulation's step (the driving test's steady
//! turn, the tilt-table test's increments), counted with a counting global
//! allocator (`overturn_testkit::alloc_count`).

use overturn_model::Side;
use overturn_rigid3d::drive::{self, DriveOptions};
use overturn_rigid3d::{ContactModel, ContactPreset, DriveCommand, TiltOptions, TiltTableTest};
use overturn_testkit::alloc_count::{allocations_in, CountingAlloc};
use overturn_testkit::example_tractor;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn the_driving_test_allocates_nothing_per_step() {
    for (name, tracked) in [("tracked_miniature_1to11.toml", true), ("reference_4wd.toml", false)] {
        let t = example_tractor(name);
        let command = if tracked {
            DriveCommand::min_turning_radius_tracked()
        } else {
            DriveCommand::full_lock_wheeled(&t)
        };
        let contacts = ContactModel::from_file_or(ContactPreset::Realistic);
        let test = drive::DrivingTest::new(&t, &contacts, &DriveOptions::new(command)).unwrap();
        // The steady turn of the bench, after the speed ramp.
        let mut sim = test.warmed_up(2.0).unwrap();
        let (n, _) = allocations_in(|| sim.run_for(1.0).unwrap());
        // Exact: a second of steps (about 600 to 1 200) without a single allocation.
        assert_eq!(n, 0, "{name}: {n} allocations in one simulated second");
    }
}

/// The tilt-table test's steps allocate nothing either: what it allocates per
/// increment is its record of the increment (the sample with its force lists,
/// the group loads it is built from, the samples' list growing). Counted as
/// the difference between two runs whose increments differ by a factor two,
/// per increment added; a step that allocated would add at least one
/// allocation per step, and every increment takes at least one step.
#[test]
fn the_tilt_test_allocates_only_its_records_per_increment() {
    for name in ["rigid_box.toml", "reference_4wd.toml", "tracked_miniature_1to11.toml"] {
        let t = example_tractor(name);
        let contacts = ContactModel::from_file_or(ContactPreset::NoSideslip);
        let run = |increment_deg: f64| {
            let opts = TiltOptions {
                increment: increment_deg.to_radians(),
                sides: vec![Side::Right],
                ..TiltOptions::default()
            };
            let test = TiltTableTest::new(&t, &contacts, &opts).unwrap();
            let (n, (side, _, _)) = allocations_in(|| test.run_side(Side::Right).unwrap());
            (n, side.samples.len())
        };
        let (coarse, fine) = (run(0.02), run(0.01));
        let per_increment = (fine.0 as f64 - coarse.0 as f64) / (fine.1 as f64 - coarse.1 as f64);
        // Two per increment: the sample's contact and group force lists. The
        // samples' and times' lists grow by doubling, a few dozen
        // reallocations in all: 0.02 per increment at most over the 1 900 to
        // 2 400 increments the finer run adds. Every increment takes a step
        // or more, so one allocation per step would make this 3 or more.
        assert!(
            (2.0..=2.02).contains(&per_increment),
            "{name}: {per_increment:.3} allocations per increment ({coarse:?} and {fine:?}: allocations, samples)"
        );
    }
}
