//! The lengths of a weighing file lie within a tractor's envelope
//! (docs/files.md, plausible ranges; docs/validation.md §12).

use overturn_model::WeighingRecord;

const REFERENCE: &str = include_str!("../../../examples/weighing_reference_4wd.toml");
const TRACKED: &str = include_str!("../../../examples/weighing_tracked_miniature.toml");

fn refusal(text: &str) -> String {
    match WeighingRecord::from_toml_str(text, "test") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

fn edit(text: &str, from: &str, to: &str) -> String {
    let out = text.replacen(from, to, 1);
    assert_ne!(out, text, "{from} not in the file");
    out
}

/// Lengths typed in millimetres were accepted and gave a CoG metres away with
/// "paste into the tractor file": on a 15 t tractor's weighing the support
/// spacing 3200 gave x = 1450 m and z = 296 m, the tracks 2200 a y of 50 m, the
/// radii 1000/900 a height of 956 m; the miniature's knife edges 265 apart x = 58 m.
#[test]
fn lengths_in_millimetres_are_refused_naming_the_key() {
    for (text, from, to, key) in [
        (
            REFERENCE,
            "support_spacing_m = 2.30",
            "support_spacing_m = 2300.0",
            "reference.support_spacing_m",
        ),
        (
            REFERENCE,
            "front_track_m = 1.85",
            "front_track_m = 1850.0",
            "reference.front_track_m",
        ),
        (
            REFERENCE,
            "rear_wheel_radius_m = 0.80",
            "rear_wheel_radius_m = 800.0",
            "reference.rear_wheel_radius_m",
        ),
        (
            TRACKED,
            "support_spacing_m = 0.265",
            "support_spacing_m = 265.0",
            "reference.support_spacing_m",
        ),
        (
            TRACKED,
            "lateral_spacing_m = 0.17",
            "lateral_spacing_m = 170.0",
            "reference.lateral_spacing_m",
        ),
        (
            TRACKED,
            "lift_point_m = [0.42, 0.20]",
            "lift_point_m = [420.0, 200.0]",
            "lifted[0].lift_point_m[0]",
        ),
        (
            TRACKED,
            "horizontal_distance_m = 0.305224",
            "horizontal_distance_m = 305.224",
            "lifted[1].horizontal_distance_m",
        ),
        (
            TRACKED,
            "rear_support_x_m = 0.0325",
            "rear_support_x_m = -32.5",
            "reference.rear_support_x_m",
        ),
    ] {
        let e = refusal(&edit(text, from, to));
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
        assert!(e.contains("25 m"), "{key}: {e}");
    }
}

/// Wheel radii that add up to the support spacing or more: the wheels would overlap.
#[test]
fn overlapping_wheels_are_refused() {
    let e = refusal(&edit(
        REFERENCE,
        "rear_wheel_radius_m = 0.80",
        "rear_wheel_radius_m = 1.80",
    ));
    assert!(e.contains("`reference.rear_wheel_radius_m` = 1.8"), "{e}");
    assert!(e.contains("overlap"), "{e}");
    // The examples stand.
    WeighingRecord::from_toml_str(REFERENCE, "test").unwrap();
    WeighingRecord::from_toml_str(TRACKED, "test").unwrap();
}
