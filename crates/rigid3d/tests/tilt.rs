//! The dynamic tilt-table test against the quasi-static general method and
//! the analytic rigid-box value (docs/methods.md §8 checks).
//!
//! The runs use 1° coarse increments with 0.01° refinement wherever a contact
//! changes state, which gives the same answers as 0.01° everywhere (checked
//! in `coarse_refinement_matches_fine_increments`); the full 0.01° runs are
//! the criterion bench.

use overturn_model::{Side, Tractor};
use overturn_rigid3d::{tilt, ContactEvent, ContactModel, ContactPreset, TiltMode, TiltOptions, TiltResult};
use overturn_stability::general::{self, GeneralOptions};

use overturn_testkit::example_tractor as load;

fn options(sides: &[Side]) -> TiltOptions {
    TiltOptions {
        coarse_increment: Some(1f64.to_radians()),
        sides: sides.to_vec(),
        ..TiltOptions::default()
    }
}

fn stiff_tilt(t: &Tractor, sides: &[Side]) -> TiltResult {
    tilt::tilt_table_test(t, &ContactModel::no_sideslip(), &options(sides)).unwrap()
}

/// 0.05°: the issue's tolerance. The no-sideslip compliance lowers the lift-off
/// by about 0.002° and the overturn is found at the first 0.01° increment
/// past the static limit, so both sit well inside it.
const STATICS_TOL_DEG: f64 = 0.05;

fn compare_with_statics(name: &str) {
    let t = load(name);
    let r = stiff_tilt(&t, &Side::BOTH);
    // 1 %: the issue's limit for every run's energy balance.
    assert!(
        r.energy_error_fraction < 0.01,
        "{name}: energy error {}",
        r.energy_error_fraction
    );
    for s in &r.sides {
        let g = general::lateral(&t, s.side, &GeneralOptions::default()).unwrap();
        let first = g.first_lift.as_ref().map(|l| l.angle.to_degrees()).unwrap();
        let lift = deg(s.lift_off).unwrap();
        assert!(
            (lift - first).abs() < STATICS_TOL_DEG,
            "{name} {:?}: dynamic lift-off {lift}° vs general method {first}°",
            s.side
        );
        // The first group to lift is on the upslope side (the rigid box lifts
        // both upslope wheels at once, so the label is not compared).
        let upslope = if s.side == Side::Right { "left" } else { "right" };
        assert!(
            s.lift_off_group.as_deref().unwrap().contains(upslope),
            "{:?}",
            s.lift_off_group
        );
        let over = g.overturn.unwrap().to_degrees();
        let dyn_over = deg(s.overturn).unwrap();
        assert!(
            (dyn_over - over).abs() < STATICS_TOL_DEG,
            "{name} {:?}: dynamic overturn {dyn_over}° vs general method {over}°",
            s.side
        );
        // Each angle is either found by both methods or by neither (a rigid
        // tractor has no axle stop); one lost by either side fails.
        for (what, statics, dynamic) in [
            ("stop contact", g.stop_contact, deg(s.stop_contact)),
            ("rear lift", g.rear_lift, deg(s.rear_lift)),
            ("front lift", g.front_lift, deg(s.front_lift)),
        ] {
            match (statics, dynamic) {
                (Some(a), Some(b)) => assert!(
                    (a.to_degrees() - b).abs() < STATICS_TOL_DEG,
                    "{name} {:?}: dynamic {what} {b}° vs general method {}°",
                    s.side,
                    a.to_degrees()
                ),
                (None, None) => {}
                (a, b) => panic!(
                    "{name} {:?}: {what} {b:?}° in the dynamic run, {a:?} rad in the general method",
                    s.side
                ),
            }
        }
        assert!(deg(s.sliding).is_none(), "{name}: no sideslip on the table");
    }
}

/// A result angle (rad) in degrees, the unit of the references below.
/// The compliant statics' overturn to `side` (the file's tyres), rad.
fn compliant_overturn(t: &Tractor, side: Side) -> Option<f64> {
    let options = GeneralOptions {
        compliance: true,
        ..GeneralOptions::default()
    };
    general::GeneralModel::new(t, options).unwrap().compliant_overturn(side)
}

fn deg(v: Option<f64>) -> Option<f64> {
    v.map(f64::to_degrees)
}

#[test]
fn rigid_box_matches_analytic_45_degrees_and_the_general_method() {
    let t = load("rigid_box.toml");
    let r = stiff_tilt(&t, &Side::BOTH);
    for s in &r.sides {
        // atan((1.6/2)/0.8) = 45°.
        assert!(
            (deg(s.overturn).unwrap() - 45.0).abs() < STATICS_TOL_DEG,
            "{:?}",
            deg(s.overturn)
        );
        assert!(
            (deg(s.lift_off).unwrap() - 45.0).abs() < STATICS_TOL_DEG,
            "{:?}",
            deg(s.lift_off)
        );
    }
    compare_with_statics("rigid_box.toml");
}

#[test]
fn pivoting_axle_reference_4wd_matches_the_general_method() {
    compare_with_statics("reference_4wd.toml");
}

#[test]
fn tracked_miniature_matches_the_general_method() {
    compare_with_statics("tracked_miniature_1to11.toml");
}

#[test]
fn halving_the_step_moves_the_answer_less_than_a_hundredth_of_a_degree() {
    for name in ["rigid_box.toml", "reference_4wd.toml"] {
        let t = load(name);
        let a = stiff_tilt(&t, &[Side::Right]);
        let mut o = options(&[Side::Right]);
        o.step_s = Some(0.5 * a.step_s);
        let b = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o).unwrap();
        let (sa, sb) = (&a.sides[0], &b.sides[0]);
        // Both tractors lift and overturn; only the reference 4WD has an axle stop.
        let has_stop = name == "reference_4wd.toml";
        for (what, x, y, expected) in [
            ("lift-off", deg(sa.lift_off), deg(sb.lift_off), true),
            ("overturn", deg(sa.overturn), deg(sb.overturn), true),
            ("stop contact", deg(sa.stop_contact), deg(sb.stop_contact), has_stop),
        ] {
            match (x, y) {
                // 0.01°: the issue's criterion.
                (Some(x), Some(y)) if expected => {
                    assert!((x - y).abs() < 0.01, "{name}: {what} {x}° at h, {y}° at h/2")
                }
                (None, None) if !expected => {}
                _ => panic!("{name}: {what} {x:?}° at h, {y:?}° at h/2 (expected: {expected})"),
            }
        }
    }
}

#[test]
fn tyre_compliance_lowers_the_angle() {
    for name in ["rigid_box.toml", "reference_4wd.toml"] {
        let t = load(name);
        let stiff = stiff_tilt(&t, &[Side::Right]);
        let cm = ContactModel::from_file_or(ContactPreset::NoSideslip)
            .with_test_surface_friction()
            .with_settling_damping();
        let soft = tilt::tilt_table_test(&t, &cm, &options(&[Side::Right])).unwrap();
        let (a, b) = (
            deg(stiff.sides[0].overturn).unwrap(),
            deg(soft.sides[0].overturn).unwrap(),
        );
        // Tyre deflection lowers the angle (measurements sit 2-4 % below rigid
        // predictions); the file's tyres give 1-2° here.
        assert!(b < a - 0.5 && b > a - 4.0, "{name}: stiff {a}°, tyres {b}°");
        assert!(soft.energy_error_fraction < 0.01, "{name}: {:?}", soft.sides[0].energy);
    }
}

/// A narrow tractor with most of its weight on the front axle, on its file's
/// tyres: its upslope tyres slide as they unload and the fall moves them far
/// down the table, but the tyres that carry it hold (the table's friction
/// is 2). The test ends in an overturn at the compliant general method's
/// angle, not in a slide (it read "sliding at 31.75°, no overturn" while the
/// slide-off measure was the farthest loaded contact's, not the support's).
#[test]
fn a_front_heavy_tractor_on_soft_tyres_overturns_rather_than_slides() {
    let text = "schema = \"overturn.tractor.v1\"\nname = \"front-heavy orchard tractor\"\nkind = \"wheeled\"\n\
        [mass]\ntotal_kg = 1900.0\ncog_m = [1.5, 0.0, 0.62]\n\
        [envelope]\nlength_m = 3.3\nwidth_m = 1.25\nheight_m = 2.2\n\
        [wheels]\nwheelbase_m = 1.95\nfront_track_m = 0.98\nrear_track_m = 1.02\n\
        front_tyre = { radius_m = 0.42, width_m = 0.22, vertical_stiffness_n_per_m = 250000.0, lateral_stiffness_n_per_m = 150000.0 }\n\
        rear_tyre = { radius_m = 0.62, width_m = 0.28, vertical_stiffness_n_per_m = 350000.0, lateral_stiffness_n_per_m = 200000.0 }\n\
        [front_axle]\npivot_height_m = 0.5\noscillation_limit_deg = 8.0\nmass_kg = 220.0\ncog_m = [1.95, 0.0, 0.42]\n";
    let t = Tractor::from_toml_str(text, "front_heavy.toml").unwrap();
    let cm = ContactModel::from_file_or(ContactPreset::NoSideslip)
        .with_test_surface_friction()
        .with_settling_damping();
    let o = TiltOptions {
        increment: 0.05f64.to_radians(),
        ..options(&[Side::Right])
    };
    let r = tilt::tilt_table_test(&t, &cm, &o).unwrap();
    let s = &r.sides[0];
    assert!(s.sliding.is_none(), "slid at {:?}°", deg(s.sliding));
    let over = deg(s.overturn).expect("the tractor overturns");
    let compliant = compliant_overturn(&t, Side::Right).unwrap().to_degrees();
    // 0.15°: the increment plus the settling of the deflected tyres (as for
    // the reference 4WD, docs/validation.md §12); 32.06° against 32.04°.
    assert!(
        (over - compliant).abs() < 0.15,
        "tilt {over}° vs compliant statics {compliant}°"
    );
}

#[test]
fn a_mirrored_tractor_swaps_the_sides() {
    let t = load("tracked_miniature_1to11.toml");
    let a = stiff_tilt(&t, &[Side::Right]);
    let b = stiff_tilt(&t.mirrored(), &[Side::Left]);
    let (x, y) = (&a.sides[0], &b.sides[0]);
    // 1e-6°: the mirror image is the same arithmetic up to round-off.
    assert!((deg(x.lift_off).unwrap() - deg(y.lift_off).unwrap()).abs() < 1e-6);
    assert_eq!(deg(x.overturn), deg(y.overturn));
}

#[test]
fn coarse_refinement_matches_fine_increments() {
    let t = load("rigid_box.toml");
    let mut o = options(&[Side::Right]);
    o.coarse_increment = None;
    o.max_angle = 46f64.to_radians();
    let fine = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o).unwrap();
    let coarse = stiff_tilt(&t, &[Side::Right]);
    let (f, c) = (&fine.sides[0], &coarse.sides[0]);
    assert_eq!(f.samples.len(), 4501, "0.01° increments from 0° to 45.00°");
    assert_eq!(deg(f.overturn), deg(c.overturn));
    // 0.01°: both settle to 2e-5 g, a force error of 2e-5 W or about 0.004°
    // on the lift-off; the histories differ only in the settling.
    let (a, b) = (deg(f.lift_off).unwrap(), deg(c.lift_off).unwrap());
    assert!((a - b).abs() < 0.01, "fine {a}°, coarse {b}°");
}

#[test]
fn a_slow_ramp_finds_the_same_angles_on_a_rigid_tractor() {
    let t = load("rigid_box.toml");
    let mut o = options(&[Side::Right]);
    o.mode = TiltMode::Ramp;
    o.ramp_rate = 1f64.to_radians();
    o.increment = 0.05f64.to_radians();
    let r = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o).unwrap();
    let s = &r.sides[0];
    // 0.05°: at 1°/s the lag of the stiff contact modes is below 0.001°; the
    // centrifugal term ω²r of the turning table is 3e-4 g.
    assert!(
        (deg(s.overturn).unwrap() - 45.0).abs() < STATICS_TOL_DEG,
        "{:?}",
        deg(s.overturn)
    );
    assert!(
        (deg(s.lift_off).unwrap() - 45.0).abs() < STATICS_TOL_DEG,
        "{:?}",
        deg(s.lift_off)
    );
    assert!(r.energy_error_fraction < 0.01);
}

#[test]
fn every_contact_force_curve_and_lift_is_reported() {
    let t = load("tracked_miniature_1to11.toml");
    let r = stiff_tilt(&t, &[Side::Left]);
    let s = &r.sides[0];
    // Two rows of two points on the upslope (right) track.
    assert_eq!(s.contacts.len(), 4);
    assert!(s.contacts.iter().all(|c| deg(c.angle).is_some()));
    assert_eq!(s.groups.len(), 1);
    assert_eq!(s.groups[0].label, "right-track");
    let sample = &s.samples[0];
    assert_eq!(sample.normal_force_n.len(), r.contact_labels.len());
    // Level table: the contacts carry the weight (1e-6: settled to 1e-5 g).
    let total: f64 = sample.normal_force_n.iter().sum();
    assert!((total / (t.mass * 9.80665) - 1.0).abs() < 1e-4, "{total}");
    assert!(s.at_lift_off.is_some() && s.at_overturn.is_some());
    // The tracks unload from the outer row first: each point lifts no later than the group.
    let g = deg(s.groups[0].angle).unwrap();
    assert!(s.contacts.iter().all(|c| deg(c.angle).unwrap() <= g + 1e-9));
}

#[test]
fn invalid_options_are_errors_naming_the_key() {
    let t = load("rigid_box.toml");
    let o = TiltOptions {
        increment: -1f64.to_radians(),
        ..TiltOptions::default()
    };
    let e = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("tilt.increment") && e.contains(&(-1f64.to_radians()).to_string()),
        "{e}"
    );
    let e = tilt::tilt_table_test(
        &t,
        &ContactModel::no_sideslip().with_friction(f64::NAN),
        &TiltOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("friction"), "{e}");
    for factor in [0.5, 65.0, f64::NAN] {
        let o = TiltOptions {
            long_step_factor: factor,
            ..TiltOptions::default()
        };
        let e = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tilt.long_step_factor") && e.contains("between 1 and 64"),
            "{e}"
        );
    }
}

/// The fall's long steps against regular steps throughout. They begin only
/// once the tractor has gathered speed for half a period of its slowest
/// contact mode in the increment it overturns in, after the last settled
/// state: every angle read from the settled states, and the table angle of
/// the stop and the overturn, are the same numbers (compared to 1e-12°, the
/// printing's rounding). The fall takes a fraction of the steps (measured:
/// 0.45 of them on the miniature and 0.53 on the FIAT at 0.01°; here with 1°
/// coarse increments, so the fall is most of the run), and its energy error
/// stays within the suite's 1 %. No switch falls inside a long step: the
/// runs record the same events (lifts, landings) in the same order.
///
/// A tractor whose front axle pivots takes regular steps whatever the factor
/// (`TiltTableTest::long_step_factor`): the same result as regular steps,
/// step for step. Its swing onto the stop is path sensitive, and long steps
/// moved angles there (the stop test that once let them run through the
/// axle's impact gave the DaeHo a stop release and a wheel's lift and
/// landing that regular steps do not have; docs/validation.md §8).
#[test]
fn the_fall_takes_long_steps_and_keeps_every_angle() {
    // The right side with long steps of up to 16 regular ones, and regular steps throughout.
    let long_and_regular = |name: &str| {
        let t = load(name);
        let run = |factor: f64| {
            let o = TiltOptions {
                long_step_factor: factor,
                ..options(&[Side::Right])
            };
            tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o).unwrap()
        };
        (run(16.0), run(1.0))
    };
    for name in ["reference_4wd.toml", "daeho_rt135.toml"] {
        let (default, regular) = long_and_regular(name);
        assert_eq!(default.long_step_factor, None, "{name}");
        assert_eq!(
            default.sides, regular.sides,
            "{name}: a pivoting axle's fall in regular steps"
        );
    }
    for name in ["tracked_miniature_1to11.toml", "fiat_666dt.toml"] {
        let (long, regular) = long_and_regular(name);
        assert_eq!(
            (long.long_step_factor, regular.long_step_factor),
            (Some(16.0), None),
            "{name}"
        );
        let (a, b) = (&long.sides[0], &regular.sides[0]);
        assert!(b.overturn.is_some(), "{name}: no overturn");
        let angles = |s: &tilt::SideResult| {
            [
                s.lift_off,
                s.rear_lift,
                s.front_lift,
                s.stop_contact,
                s.overturn,
                s.sliding,
            ]
            .map(deg)
        };
        for (x, y) in angles(a).iter().zip(angles(b)) {
            match (x, y) {
                (Some(x), Some(y)) => assert!((x - y).abs() < 1e-12, "{name}: {x} against {y}"),
                _ => assert_eq!(*x, y, "{name}"),
            }
        }
        let kinds = |s: &tilt::SideResult| {
            s.events
                .iter()
                .map(|e| match e {
                    ContactEvent::GroupLift { group, .. } => (0, *group),
                    ContactEvent::GroupTouch { group, .. } => (1, *group),
                    ContactEvent::StopReached { .. } => (2, 0),
                    ContactEvent::Overturn { .. } => (3, 0),
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(kinds(a), kinds(b), "{name}: the events");
        let ratio = a.steps as f64 / b.steps as f64;
        assert!(
            ratio < 0.6,
            "{name}: {} long against {} regular steps",
            a.steps,
            b.steps
        );
        assert!(
            long.energy_error_fraction < 0.01,
            "{name}: {}",
            long.energy_error_fraction
        );
    }
}

#[test]
fn the_static_corrector_finds_the_equilibrium_the_integrator_settles_to() {
    use overturn_rigid3d::contact;
    use overturn_rigid3d::{FixedPlane, Model, Simulation};
    for name in ["reference_4wd.toml", "tracked_miniature_1to11.toml"] {
        let t = load(name);
        let rc = contact::resolve(&t, &ContactModel::no_sideslip()).unwrap();
        let model = Model::new(&t, &rc).unwrap();
        let plane = FixedPlane::inclined(20f64.to_radians(), -std::f64::consts::FRAC_PI_2);
        let start = Simulation::new(model, plane, 0.0, 0.0, 0.0, None).unwrap();
        // Dynamic settling from the start (sunk by the mean deflection).
        let mut settled = start.clone();
        settled.run_for(3.0).unwrap();
        // The corrector from the same start, without a step.
        let mut corrected = start.clone();
        let w = corrected.model.width;
        let r = corrected.correct_to_equilibrium(12, 1e-10, 0.05 * w);
        // 1e-10 of the weight: a few orders above the round-off of the forces.
        assert!(r < 1e-10, "{name}: residual {r:e} of the weight");
        // 1e-6 of the track width: the two reach the same equilibrium up to the
        // anchors' path (the stiff springs deflect 2e-5 of it under the weight).
        let d = (settled.system_cog() - corrected.system_cog()).norm();
        assert!(d < 1e-6 * w, "{name}: {d:e} m apart");
        // It is a rest state of the integrator: one step stays put.
        corrected.advance().unwrap();
        let g = corrected.model.gravity;
        assert!(corrected.max_contact_acceleration() < 1e-8 * g, "{name}");
        assert!(corrected.audit().error_fraction() < 1e-6, "{name}");
    }
}

#[test]
fn an_increment_starts_in_equilibrium() {
    // 0.01° increments from 0° into the miniature's one-track range (the
    // upslope track lifts at 41.85°), where a roll mode on the 50 mm shoe
    // with 11 % of critical damping needed 200-1 500 steps an increment to
    // ring down from the predictor's error, and every increment took at least
    // four steps: now most settle in their first step, and the rest start
    // from the corrector's equilibrium.
    let t = load("tracked_miniature_1to11.toml");
    let mut o = options(&[Side::Right]);
    o.coarse_increment = None;
    o.max_angle = 42.6f64.to_radians();
    let r = tilt::tilt_table_test(&t, &ContactModel::no_sideslip(), &o).unwrap();
    let s = &r.sides[0];
    assert!(deg(s.overturn).is_none() && s.unsettled_increments == 0);
    assert!(deg(s.lift_off).unwrap() < 42.0);
    let per_increment = s.steps as f64 / s.samples.len() as f64;
    assert!(per_increment < 1.5, "{per_increment} steps an increment");
}

#[test]
fn a_tractor_and_its_scale_model_tilt_alike() {
    // docs/methods.md §7: geometric similarity leaves every angle unchanged. The 1:20
    // reference 4WD (pivoting axle, lengths /20, masses /8000, stiffness /400)
    // on the same no-sideslip presets (which scale with the weight and the
    // track) must lift and overturn where the full-size tractor does.
    let t = load("reference_4wd.toml");
    let m = t.scaled(20.0);
    let (a, b) = (stiff_tilt(&t, &[Side::Right]), stiff_tilt(&m, &[Side::Right]));
    let (x, y) = (&a.sides[0], &b.sides[0]);
    println!(
        "full size: lift {:?}, overturn {:?}; 1:20: lift {:?}, overturn {:?}",
        deg(x.lift_off),
        deg(x.overturn),
        deg(y.lift_off),
        deg(y.overturn)
    );
    // 1e-6°: in dimensionless form the scaled problem is the same one (the
    // step and the settling tolerances scale with it), so only round-off
    // separates the two (3e-9° at the last run); the overturn is the same
    // 0.01° increment.
    assert!((deg(x.lift_off).unwrap() - deg(y.lift_off).unwrap()).abs() < 1e-6);
    assert_eq!(deg(x.overturn), deg(y.overturn));
    assert!(b.energy_error_fraction < 0.01);
}

/// A light model whose rear body, once its downhill rear wheel lifts (44.03°
/// in the statics), hangs from the pivot and its upslope rear wheel like a
/// pendulum below that axis: a swing that the contacts hardly damp.
const HANGING_REAR_BODY: &str = r#"
schema = "overturn.tractor.v1"
name = "hanging rear body"
kind = "wheeled"
[mass]
total_kg = 3.3194
cog_m = [0.10869, 0.0, 0.016349]
inertia_kg_m2 = [0.007614, 0.011613, 0.016227]
[envelope]
length_m = 0.2089
width_m = 0.1627
height_m = 0.0556
[wheels]
wheelbase_m = 0.12326
front_track_m = 0.13913
rear_track_m = 0.13822
front_tyre = { radius_m = 0.023878, width_m = 0.016562 }
rear_tyre = { radius_m = 0.042755, width_m = 0.02093 }
rear_wheels_mass_kg = 0.26177
[front_axle]
pivot_height_m = 0.030775
oscillation_limit_deg = 14.9
mass_kg = 0.93038
cog_m = [0.12326, 0.0013913, 0.023878]
pivot_x_m = 0.127706
"#;

#[test]
fn a_test_that_no_longer_settles_stops_and_says_where() {
    // Before the limit on unsettled increments this side ran 1460 increments
    // of 3 s each (over a minute of wall time) to 58.7°; now it stops after 20
    // in a row, just past the statics' first lift, and reports the angle.
    let t = Tractor::from_toml_str(HANGING_REAR_BODY, "hanging.toml").unwrap();
    let r = stiff_tilt(&t, &[Side::Right]);
    let s = &r.sides[0];
    let g = general::lateral(&t, Side::Right, &GeneralOptions::default()).unwrap();
    let first = g.first_lift.as_ref().map(|l| l.angle.to_degrees()).unwrap();
    let stop = deg(s.stopped_unsettled).expect("the test stops unsettled");
    println!(
        "statics first lift {first:.3}°, stopped unsettled at {stop:.2}°, {} unsettled increments",
        s.unsettled_increments
    );
    // The swing starts at the first lift: within a few 0.01° increments past it
    // (20 unsettled ones, plus the last settled states before).
    assert!(stop > first && stop < first + 1.0, "{stop} vs {first}");
    assert!(s.unsettled_increments >= overturn_rigid3d::tilt::MAX_CONSECUTIVE_UNSETTLED);
    assert!(deg(s.overturn).is_none());
}

/// A tractor that does not stand on its contacts on the level table: the
/// rigid box with its CoG 1 cm inside its left wheels, 1.8 m high, on its
/// 200 kN/m tyres (the left ones sink 24 mm more and move the CoG 27 mm,
/// past the margin). Falling to the left it overturns at 0; falling to the
/// right it tips over to the left, the upslope side, at 0, which is no
/// overturn down the slope (both read "overturn 0.01°", the right one
/// falling uphill). The compliant statics agree: 0 to the left.
#[test]
fn a_tractor_that_does_not_stand_on_the_level_table_is_told_apart() {
    let text = overturn_testkit::rigid_box_with_cog(overturn_testkit::TIPPING_BOX_COG);
    let t = Tractor::from_toml_str(&text, "edge.toml").unwrap();
    let cm = ContactModel::from_file_or(ContactPreset::NoSideslip)
        .with_test_surface_friction()
        .with_settling_damping();
    let r = tilt::tilt_table_test(&t, &cm, &options(&[Side::Right, Side::Left])).unwrap();
    let side = |s: Side| r.sides.iter().find(|x| x.side == s).unwrap();
    assert_eq!(
        (side(Side::Left).overturn, side(Side::Left).fell_upslope),
        (Some(0.0), None)
    );
    assert_eq!(
        (side(Side::Right).overturn, side(Side::Right).fell_upslope),
        (None, Some(0.0))
    );
    assert_eq!(compliant_overturn(&t, Side::Left), Some(0.0));
}
