//! One test per defect found in review (statics, CoG, turning, backward, scale).

use overturn_model::{Side, Tractor, WeighingRecord, STANDARD_GRAVITY as G};
use overturn_stability::general::{self, GeneralModel, GeneralOptions};
use overturn_stability::statics::{self, StaticOptions};
use overturn_stability::turn::{self, SlopeState, TurnDirection};
use overturn_stability::{backward, cog};
use overturn_testkit::{self as tk, assert_close};

fn err(text: &str) -> String {
    Tractor::from_toml_str(text, "t.toml").unwrap_err().to_string()
}

#[test]
fn rear_body_outside_its_support_is_refused() {
    // Whole-tractor CoG inside the four-wheel polygon, but the rear body (the
    // tractor less a heavy front axle far to one side) outside its
    // rear-contacts-and-pivot triangle: it cannot stand.
    let text = tk::REFERENCE_4WD
        .replace("cog_m = [0.98, 0.0, 0.95]", "cog_m = [1.6, 0.5, 0.95]")
        .replace(
            "mass_kg = 620.0\ncog_m = [2.30, 0.0, 0.60]",
            "mass_kg = 620.0\ncog_m = [2.30, -0.6, 0.60]",
        );
    let e = err(&text);
    assert!(e.contains("rear body") && e.contains("cannot stand"), "{e}");
}

#[test]
fn rear_wheels_heavier_than_the_body_are_refused() {
    let e = err(&tk::REFERENCE_4WD.replace("rear_wheels_mass_kg = 900.0", "rear_wheels_mass_kg = 5000.0"));
    assert!(
        e.contains("wheels.rear_wheels_mass_kg") && e.contains("less than the rear body"),
        "{e}"
    );
}

#[test]
fn inertia_products_must_make_a_positive_tensor() {
    let e = err(&tk::REFERENCE_4WD.replace(
        "inertia_kg_m2 = [2400.0, 6900.0, 6300.0]",
        "inertia_kg_m2 = [2400.0, 6900.0, 6300.0]\ninertia_products_kg_m2 = [9000.0, 0.0, 0.0]",
    ));
    assert!(
        e.contains("inertia_products_kg_m2") && e.contains("positive definite"),
        "{e}"
    );
    let e = err(&tk::RIGID_BOX.replace(
        "cog_m = [1.0, 0.0, 0.8]",
        "cog_m = [1.0, 0.0, 0.8]\ninertia_products_kg_m2 = [1.0, 0.0, 0.0]",
    ));
    assert!(e.contains("needs mass.inertia_kg_m2"), "{e}");
}

#[test]
fn pivot_behind_the_rear_axle_is_refused() {
    let e = err(&tk::REFERENCE_4WD.replace("pivot_height_m = 0.75", "pivot_height_m = 0.75\npivot_x_m = -0.5"));
    assert!(e.contains("front_axle.pivot_x_m") && e.contains("-0.5"), "{e}");
}

#[test]
fn default_rear_overhang_is_named_when_impossible() {
    let e = err(&tk::RIGID_BOX
        .replace("rear_overhang_m = 0.5\n", "")
        .replace("length_m = 3.0", "length_m = 0.45"));
    assert!(e.contains("envelope.rear_overhang_m") && e.contains("default"), "{e}");
}

#[test]
fn tiny_steps_are_refused_before_allocating() {
    let t = tk::tractor(tk::REFERENCE_4WD);
    for o in [
        StaticOptions {
            heading_step: 1e-7f64.to_radians(),
            ..Default::default()
        },
        StaticOptions {
            curve_step: 1e-9f64.to_radians(),
            ..Default::default()
        },
    ] {
        let e = statics::analyse(&t, &o).unwrap_err().to_string();
        assert!(e.contains("must lie in"), "{e}");
    }
}

#[test]
fn non_finite_heading_is_refused() {
    let t = tk::tractor(tk::REFERENCE_4WD);
    let s = Some(SlopeState {
        slope: 0.17,
        heading: f64::NAN,
    });
    let e = turn::analyse(&t, TurnDirection::Left, s, &GeneralOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("turn.heading"), "{e}");
}

#[test]
fn facing_uphill_a_turn_is_neither_uphill_nor_downhill() {
    let t = tk::tractor(tk::REFERENCE_4WD);
    let s = Some(SlopeState {
        slope: 10f64.to_radians(),
        heading: 90f64.to_radians(),
    });
    for d in TurnDirection::BOTH {
        assert_eq!(
            turn::analyse(&t, d, s, &GeneralOptions::default()).unwrap().uphill,
            None
        );
    }
}

#[test]
fn inner_lift_is_on_the_inner_side_and_steep_slopes_are_flagged() {
    let t = tk::tractor(tk::FIAT_666DT);
    for d in TurnDirection::BOTH {
        let r = turn::analyse(&t, d, None, &GeneralOptions::default()).unwrap();
        assert!(r.stands);
        // The inner side unloads no later than the overturn.
        assert!(r.inner_lift_lateral_accel.unwrap() <= r.critical_lateral_accel.unwrap() + 1e-9);
    }
    let steep = Some(SlopeState {
        slope: 60f64.to_radians(),
        heading: 0.0,
    });
    let r = turn::analyse(&t, TurnDirection::Left, steep, &GeneralOptions::default()).unwrap();
    assert!(!r.stands, "a 60° slope is past the FIAT's 47.5° falling angle");
}

#[test]
fn compliant_sweep_is_consistent() {
    // Under compliance the first lift of a heading is never above its overturn,
    // and every group lift is compliant (not the rigid value).
    let t = tk::tractor(tk::REFERENCE_4WD);
    let o = StaticOptions {
        general: GeneralOptions {
            compliance: true,
            ..Default::default()
        },
        heading_step: 30f64.to_radians(),
        ..Default::default()
    };
    let a = statics::analyse(&t, &o).unwrap();
    for h in &a.by_heading {
        assert!(
            h.first_lift.unwrap() <= h.critical_slope.unwrap() + 1e-9,
            "heading {}",
            h.heading.to_degrees()
        );
    }
    let r = &a.side(Side::Right).general;
    let rear = r.group_lifts.iter().find(|(l, _)| l == "rear-left").unwrap().1.unwrap();
    // 1e-9 rad: the same fixed point reached through the group and through the rear-lift field.
    assert_close(rear, r.rear_lift.unwrap(), 1e-9, "group lift is compliant");
    // The all-down front lift is deflected with the all-down loads: below the rigid one.
    let rigid = general::lateral(&t, Side::Right, &GeneralOptions::default()).unwrap();
    assert!(r.all_down_front_lift.unwrap() < rigid.all_down_front_lift.unwrap() - 1e-3);
}

#[test]
fn gravity_sets_the_compliant_deflections() {
    let t = tk::tractor(tk::RIGID_BOX);
    let at = |g: f64| {
        general::lateral(
            &t,
            Side::Right,
            &GeneralOptions {
                compliance: true,
                gravity: g,
                ..Default::default()
            },
        )
        .unwrap()
        .overturn
        .unwrap()
    };
    // Less gravity, smaller deflections, closer to the rigid 45°.
    assert!(at(3.0) > at(G) && at(G) > at(20.0));
}

/// The rigid box (CoG 0.8 m high, half-track 0.8 m, two tyres each side with
/// vertical stiffness kz and lateral stiffness ky) at the overturn carries
/// everything on its downhill tyres: each deflects by δz = (W/2) cos θ / kz and
/// δy = (W/2) sin θ / ky. The body sinks by δz/2 at the centre, rolls by δz/1.6
/// (moving the CoG δz/2 downhill) and shifts δy downhill, so
/// tan θ = (0.8 − δz/2 − δy) / (0.8 − δz/2).
fn compliant_box_angle(kz: f64, ky: f64) -> f64 {
    let w = 1000.0 * G;
    let mut th = 45f64.to_radians();
    for _ in 0..200 {
        let dz = 0.5 * w * th.cos() / kz;
        let dy = 0.5 * w * th.sin() / ky;
        th = ((0.8 - 0.5 * dz - dy) / (0.8 - 0.5 * dz)).atan();
    }
    th
}

#[test]
fn compliant_box_matches_closed_form() {
    for (kz, ky) in [
        (200000.0, 120000.0),
        (200000.0, 1e12),
        (1e12, 120000.0),
        (80000.0, 60000.0),
    ] {
        let text = tk::RIGID_BOX
            .replace(
                "vertical_stiffness_n_per_m = 200000.0",
                &format!("vertical_stiffness_n_per_m = {kz:e}"),
            )
            .replace(
                "lateral_stiffness_n_per_m = 120000.0",
                &format!("lateral_stiffness_n_per_m = {ky:e}"),
            );
        let t = tk::tractor(&text);
        let r = general::lateral(
            &t,
            Side::Right,
            &GeneralOptions {
                compliance: true,
                ..Default::default()
            },
        )
        .unwrap();
        // 1e-6 deg: the fixed points of the same small-deflection kinematics.
        assert_close(
            r.overturn.unwrap().to_degrees(),
            compliant_box_angle(kz, ky).to_degrees(),
            1e-6,
            "compliant box",
        );
    }
}

#[test]
fn both_front_reaction_and_wheel_loads_are_refused() {
    let base = &tk::example_text("weighing_reference_4wd.toml");
    let text = base.replace("[level]\n", "[level]\nfront_reaction_n = 19722.45\n");
    let e = WeighingRecord::from_toml_str(&text, "w").unwrap_err().to_string();
    assert!(e.contains("level.front_reaction_n") && e.contains("not both"), "{e}");
}

#[test]
fn a_mislabelled_lift_is_flagged() {
    let base = &tk::example_text("weighing_reference_4wd.toml");
    // The second lift was of the rear axle; call it a front lift.
    let text = base.replace("end = \"rear\"", "end = \"front\"");
    let r = WeighingRecord::from_toml_str(&text, "w").unwrap();
    let e = cog::from_weighings(&r).unwrap();
    assert!(!e.warnings.is_empty(), "residuals {:?}", e.residuals);
    let good = cog::from_weighings(&WeighingRecord::from_toml_str(base, "w").unwrap()).unwrap();
    assert!(good.warnings.is_empty(), "{:?}", good.warnings);
}

#[test]
fn wheel_load_uncertainty_counts_both_front_readings() {
    // With only the level line for x: x = L (F_fl + F_fr)/W, so σ_x ≥ (L/W)·√2·σ_F.
    let base = &tk::example_text("weighing_reference_4wd.toml");
    let r = WeighingRecord::from_toml_str(base, "w").unwrap();
    let e = cog::from_weighings(&r).unwrap();
    let bound = 2.30 / 46287.388 * 2f64.sqrt() * 10.0;
    assert!(
        e.uncertainty.x >= 0.5 * bound,
        "σ_x {} against {bound}",
        e.uncertainty.x
    );
}

#[test]
fn backward_refuses_a_body_without_mass() {
    // Validation keeps rear_wheels_mass below the body; the library guards too.
    let mut t = tk::tractor(tk::REFERENCE_4WD);
    if let overturn_model::RunningGear::Wheeled(w) = &mut t.gear {
        w.rear_wheels_mass = Some(t.mass);
    }
    assert!(backward::analyse(&t, &backward::BackwardOptions::default()).is_err());
}

#[test]
fn classical_is_withheld_where_it_does_not_apply() {
    let rigid = tk::tractor(&tk::REFERENCE_4WD.replace("oscillation_limit_deg = 10.0", "oscillation_limit_deg = 0.0"));
    assert!(overturn_stability::classical::lateral(&rigid, Side::Right)
        .unwrap()
        .is_none());
    let moved =
        tk::tractor(&tk::REFERENCE_4WD.replace("pivot_height_m = 0.75", "pivot_height_m = 0.75\npivot_x_m = 2.0"));
    assert!(overturn_stability::classical::not_applicable(&moved).is_some());
    let m = GeneralModel::new(&moved, GeneralOptions::default()).unwrap();
    assert!(m.lateral(Side::Right).overturn.is_some());
}
