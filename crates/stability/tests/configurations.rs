//! Configurations: loads in the mass properties and what they do to the
//! statics, and the ballast rules (docs/methods.md §12, docs/validation.md §15).

use overturn_model::error::parse_toml;
use overturn_model::{Configuration, Positions, TractorFile};
use overturn_stability::ballast::{self, BallastOptions};
use overturn_testkit::{assert_close, example_text};

fn configuration(tractor: &str, config: Option<&str>) -> Configuration {
    let file: TractorFile = parse_toml(&example_text(tractor), tractor).unwrap();
    let c = Configuration::from_tractor_file(&file).unwrap();
    match config {
        Some(name) => c
            .with_file(&Configuration::parse(&example_text(name), name).unwrap())
            .unwrap(),
        None => c,
    }
}

fn with_loads(tractor: &str, loads: &str) -> Configuration {
    let text = format!("{}\n{loads}", example_text(tractor));
    let file: TractorFile = parse_toml(&text, tractor).unwrap();
    Configuration::from_tractor_file(&file).unwrap()
}

fn point(name: &str, mass: f64, at: [f64; 3]) -> String {
    format!(
        "[[load]]\nname = \"{name}\"\nkind = \"payload\"\nmass_kg = {mass:?}\ncarried_by = \"rear_body\"\ncog_m = [{:?}, {:?}, {:?}]\nsize_m = [1.0, 1.0, 1.0]\n",
        at[0], at[1], at[2]
    )
}

#[test]
fn adding_and_removing_a_load_gives_the_bare_numbers_back_exactly() {
    let g = overturn_model::STANDARD_GRAVITY;
    for name in ["reference_4wd.toml", "rigid_box.toml", "narrow_track_4wd.toml"] {
        let bare = overturn_testkit::example_tractor(name);
        let before = ballast::stability(&bare, g).unwrap();
        let loaded = with_loads(name, &point("box", 300.0, [0.5, 0.1, 1.0]));
        let on = loaded.tractor(&Positions::new()).unwrap();
        assert_ne!(
            ballast::stability(&on, g).unwrap(),
            before,
            "{name}: the load changes something"
        );
        // Removed: the configuration without it. Exact (bit for bit): no arithmetic is undone.
        let off = configuration(name, None).tractor(&Positions::new()).unwrap();
        assert_eq!(off, bare, "{name}");
        assert_eq!(ballast::stability(&off, g).unwrap(), before, "{name}");
        assert_eq!(loaded.bare, bare, "{name}: the configuration keeps the bare tractor");
    }
}

#[test]
fn a_load_at_the_combined_cog_changes_no_angle() {
    // One rigid body (rigid_box, rigid front axle): the angles depend on the
    // CoG alone. Tolerance 1e-12 rad: the CoG is recomputed as a weighted mean
    // (rounding of the last bits), the angles are closed-form roots.
    let g = overturn_model::STANDARD_GRAVITY;
    let bare = overturn_testkit::example_tractor("rigid_box.toml");
    let before = ballast::stability(&bare, g).unwrap();
    let t = with_loads("rigid_box.toml", &point("at cog", 400.0, [1.0, 0.0, 0.8]))
        .tractor(&Positions::new())
        .unwrap();
    let after = ballast::stability(&t, g).unwrap();
    for i in 0..2 {
        assert_close(
            after.falling_angle[i].unwrap(),
            before.falling_angle[i].unwrap(),
            1e-12,
            "falling angle",
        );
        assert_close(
            after.critical_lateral_acceleration[i].unwrap(),
            before.critical_lateral_acceleration[i].unwrap(),
            1e-9,
            "critical lateral acceleration (m/s²; 1e-9: a = g·tan θ of the same root)",
        );
    }
}

#[test]
fn a_raised_point_load_lowers_the_falling_angle_as_atan_predicts() {
    // rigid_box: track 1.6 m, CoG height 0.8 m, 1000 kg; 250 kg above the CoG
    // raised by Δh: h' = (1000·0.8 + 250·(0.8 + Δh))/1250, θ = atan(0.8/h').
    // Tolerance 1e-10 rad: the general method's rigid-body roots are linear
    // in closed form; only rounding separates them.
    let g = overturn_model::STANDARD_GRAVITY;
    for dh in [0.0, 0.2, 0.5, 1.0] {
        let t = with_loads("rigid_box.toml", &point("raised", 250.0, [1.0, 0.0, 0.8 + dh]))
            .tractor(&Positions::new())
            .unwrap();
        let h = (1000.0 * 0.8 + 250.0 * (0.8 + dh)) / 1250.0;
        let expected = (0.8f64 / h).atan();
        let s = ballast::stability(&t, g).unwrap();
        for side in 0..2 {
            assert_close(s.falling_angle[side].unwrap(), expected, 1e-10, &format!("Δh = {dh} m"));
        }
        println!(
            "Δh = {dh:.1} m: h' = {h:.4} m, atan((t/2)/h') = {:.4}°, general method {:.4}°",
            expected.to_degrees(),
            s.falling_angle[0].unwrap().to_degrees()
        );
    }
}

#[test]
fn ballast_formulas_match_the_hand_worked_example() {
    // docs/methods.md §12, worked by hand to 0.01 kg: tolerance 0.005 kg.
    let conf = configuration("reference_4wd.toml", Some("reference_4wd_sprayer.toml"));
    let a = ballast::analyse(&conf, &BallastOptions::default()).unwrap();
    assert_eq!(a.combinations.len(), 1);
    let c = &a.combinations[0];
    let m = &c.manual;
    assert_close(m.unladen, 4720.0, 1e-9, "T_L");
    assert_close(m.unladen_front, 2011.13, 0.005, "T_V");
    assert_close(m.unladen_rear, 2708.87, 0.005, "T_H");
    assert_close(m.front_distance, 0.9, 1e-12, "a");
    assert_close(m.rear_distance, 1.5, 1e-12, "c + d");
    let r = &c.results;
    assert_close(r.front_ballast_min, 264.25, 0.005, "G_V,min");
    assert_close(r.rear_ballast_min, -211.89, 0.005, "G_H,min");
    assert_close(r.front_axle_load, 1411.13, 0.005, "T_V,act");
    assert_close(r.total, 7520.0, 1e-9, "G_act");
    assert_close(r.rear_axle_load, 6108.87, 0.005, "T_H,act");
    // The general moment balance of the summed mass properties gives the same
    // to rounding (1e-9 kg on thousands of kg).
    assert_close(c.front.load, r.front_axle_load, 1e-9, "front axle load, moment balance");
    assert_close(c.rear.load, r.rear_axle_load, 1e-9, "rear axle load, moment balance");
    assert_close(
        c.balance.front_ballast_min,
        r.front_ballast_min,
        1e-9,
        "G_V,min, moment balance",
    );
    assert_close(
        c.balance.rear_ballast_min,
        r.rear_ballast_min,
        1e-9,
        "G_H,min, moment balance",
    );
    // Above the permissible total and the rear tyres' capacity: flagged, not an error.
    assert_eq!(c.over_permissible_total(), Some(true));
    assert_eq!(c.rear.over_tyre_capacity(), Some(true));
    assert_eq!(c.front.over_permissible(), Some(false));
}

#[test]
fn front_loader_raised_against_lowered() {
    let conf = configuration("reference_4wd.toml", Some("reference_4wd_front_loader.toml"));
    let a = ballast::analyse(&conf, &BallastOptions::default()).unwrap();
    let by = |p: &str| {
        a.combinations
            .iter()
            .find(|c| c.positions.get("front loader").map(String::as_str) == Some(p))
            .unwrap()
            .stability
            .clone()
            .unwrap()
    };
    let (low, high) = (by("lowered"), by("raised"));
    let bare = a.bare;
    println!("                      bare      lowered   raised");
    for side in 0..2 {
        println!(
            "falling angle {}   {:8.3}  {:8.3}  {:8.3} deg",
            ["right", "left "][side],
            bare.falling_angle[side].unwrap().to_degrees(),
            low.falling_angle[side].unwrap().to_degrees(),
            high.falling_angle[side].unwrap().to_degrees()
        );
        println!(
            "a_crit {}         {:8.3}  {:8.3}  {:8.3} m/s²",
            ["left turn ", "right turn"][side],
            bare.critical_lateral_acceleration[side].unwrap(),
            low.critical_lateral_acceleration[side].unwrap(),
            high.critical_lateral_acceleration[side].unwrap()
        );
        // Raising 1000 kg by 2 m lifts the CoG by 0.35 m: both fall, by more
        // than a degree and 0.5 m/s² (the reported drops are 9.5° and 2.4 m/s²).
        let drop = (low.falling_angle[side].unwrap() - high.falling_angle[side].unwrap()).to_degrees();
        assert!(drop > 1.0, "falling angle drop {drop}°");
        let drop_a =
            low.critical_lateral_acceleration[side].unwrap() - high.critical_lateral_acceleration[side].unwrap();
        assert!(drop_a > 0.5, "critical lateral acceleration drop {drop_a}");
    }
}
