//! No allocation in the 3D simulation's step (the driving test's steady
//! turn), counted with a counting global allocator
//! (`overturn_testkit::alloc_count`).

use overturn_rigid3d::drive::{self, DriveOptions};
use overturn_rigid3d::{ContactModel, ContactPreset, DriveCommand};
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
