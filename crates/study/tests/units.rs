//! The unit of a column from its key's suffix (docs/studies.md): a rate's
//! unit is the whole suffix, not its last unit.

use overturn_study::table::unit_of_path;

/// `vertical_stiffness_n_per_m` was headed `(m)`, `stiffness_n_per_m2` `(m²)`,
/// `cornering_stiffness_per_rad` `(rad)`, `ramp_deg_per_s` `(s)`, and the
/// speeds in `_km_h` had none.
#[test]
fn rates_have_their_whole_unit() {
    for (path, unit) in [
        ("tractor:wheels.rear_tyre.vertical_stiffness_n_per_m", "N/m"),
        ("tractor:wheels.front_tyre.lateral_stiffness_n_per_m", "N/m"),
        ("tractor:wheels.rear_tyre.vertical_damping_n_s_per_m", "N·s/m"),
        ("tractor:tracks.stiffness_n_per_m2", "N/m²"),
        ("tractor:tracks.damping_n_s_per_m2", "N·s/m²"),
        ("tractor:wheels.rear_tyre.cornering_stiffness_per_rad", "1/rad"),
        ("tractor:wheels.rear_tyre.load_capacity_speed_km_h", "km/h"),
        ("option:ramp_deg_per_s", "deg/s"),
        ("contact_model.axle_stop.stiffness_n_m_per_rad", "N·m/rad"),
        ("contact_model.axle_stop.damping_n_m_s_per_rad", "N·m·s/rad"),
        ("directions.left.critical_speed_km_h", "km/h"),
        // The plain units as before.
        ("tractor:mass.cog_m[2]", "m"),
        ("critical_pitch_rate_rad_s", "rad/s"),
        ("sides.right.general.overturn_deg", "deg"),
    ] {
        assert_eq!(unit_of_path(path), Some(unit), "{path}");
    }
    assert_eq!(unit_of_path("option:track_points_per_row"), None);
}
