//! A given contact stiffness must carry its static load within what the
//! contact can deflect (docs/files.md, plausible ranges; docs/validation.md §12).

use overturn_model::Tractor;

const REFERENCE_4WD: &str = include_str!("../../../examples/reference_4wd.toml");
const TRACKED_MINIATURE: &str = include_str!("../../../examples/tracked_miniature_1to11.toml");

fn refusal(text: &str) -> String {
    match Tractor::from_toml_str(text, "test") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

/// The reference 4WD's rear tyres at 3000 N/m (550 kN/m mistyped): the heavier
/// rear wheel's 13.3 kN would deflect them by 4.4 m, and the deflected geometry
/// of the compliant statics lies metres below the ground (a 3 t tractor on such
/// tyres got its rigid falling angle back as the compliant one; on 1000 N/m
/// lateral stiffness a critical slope of 0.00°; the tilt test stopped unsettled).
#[test]
fn a_tyre_softer_than_its_static_load_allows_is_refused() {
    let soft = REFERENCE_4WD.replacen(
        "vertical_stiffness_n_per_m = 550000.0",
        "vertical_stiffness_n_per_m = 3000.0",
        1,
    );
    assert_ne!(soft, REFERENCE_4WD);
    let e = refusal(&soft);
    assert!(
        e.contains("`wheels.rear_tyre.vertical_stiffness_n_per_m` = 3000"),
        "{e}"
    );
    assert!(e.contains("must be at least") && e.contains("section height"), "{e}");
    let lateral = REFERENCE_4WD.replacen(
        "lateral_stiffness_n_per_m = 250000.0",
        "lateral_stiffness_n_per_m = 1000.0",
        1,
    );
    assert_ne!(lateral, REFERENCE_4WD);
    let e = refusal(&lateral);
    assert!(
        e.contains("`wheels.front_tyre.lateral_stiffness_n_per_m` = 1000"),
        "{e}"
    );
    assert!(e.contains("a side force equal to the static load"), "{e}");
    // A tenth of the file's stiffness (55 kN/m: 0.2 m of the 0.41 m section height) stands.
    let tenth = REFERENCE_4WD.replacen(
        "vertical_stiffness_n_per_m = 550000.0",
        "vertical_stiffness_n_per_m = 55000.0",
        1,
    );
    Tractor::from_toml_str(&tenth, "test").expect("a soft but possible tyre is accepted");
}

/// A track's stiffness per unit length is read along its ground contact, the
/// room to its lower axle.
#[test]
fn a_track_softer_than_its_static_load_allows_is_refused() {
    let text = TRACKED_MINIATURE.replacen(
        "idler_height_m = 0.05",
        "idler_height_m = 0.05\nstiffness_n_per_m2 = 100.0",
        1,
    );
    let e = refusal(&text);
    assert!(e.contains("`tracks.stiffness_n_per_m2` = 100"), "{e}");
    assert!(e.contains("lower axle height"), "{e}");
    let stiff = TRACKED_MINIATURE.replacen(
        "idler_height_m = 0.05",
        "idler_height_m = 0.05\nstiffness_n_per_m2 = 100000.0",
        1,
    );
    Tractor::from_toml_str(&stiff, "test").expect("a possible track stiffness is accepted");
}

/// The loads join the bare tractor's checks: a 300 t load on the reference
/// 4WD (was accepted: a 305 t tractor, which the tilt test could not settle)
/// is beyond the 60 t of `mass.total_kg`, and 50 t over its rear axle deflects
/// the rear tyres beyond their section height.
#[test]
fn loads_are_held_to_the_mass_range_and_the_tyres_section_height() {
    let load = |mass: f64, x: f64| {
        format!(
            "{REFERENCE_4WD}\n[[load]]\nname = \"weight\"\nkind = \"payload\"\nmass_kg = {mass:.1}\ncarried_by = \"rear_body\"\ncog_m = [{x}, 0.0, 1.0]\n"
        )
    };
    let e = refusal(&load(300_000.0, 0.98));
    assert!(
        e.contains("`load` = weight (the loaded tractor's mass 304720 kg)"),
        "{e}"
    );
    assert!(e.contains("must lie between 0.005 and 60000 kg"), "{e}");
    let e = refusal(&load(50_000.0, 0.0));
    assert!(
        e.contains("`wheels.rear_tyre.vertical_stiffness_n_per_m` = 550000"),
        "{e}"
    );
    // A heavy but possible load stands.
    Tractor::from_toml_str(&load(1500.0, 0.0), "test").expect("a 1.5 t rear load is accepted");
}
