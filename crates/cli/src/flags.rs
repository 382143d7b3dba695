//! The command line's names for the libraries' domain keys: a library error
//! names the option it refuses (`tilt.increment`, value in rad); the user
//! gave a flag (`--increment`, in degrees). Each subcommand that sets library
//! options has one table here, and its errors pass through [`rename`].

use overturn_analysis::AnalysisError;
use overturn_model::Problem;
use overturn_rigid3d::drive::KMH;
use overturn_rigid3d::Rigid3dError;
use overturn_rollplane::RollPlaneError;
use overturn_stability::StabilityError;

/// A domain key, the flag that sets it and the conversion from the library's
/// unit to the flag's.
pub struct Flag {
    /// Domain key, e.g. `tilt.increment`.
    pub key: &'static str,
    /// Flag, e.g. `--increment`.
    pub flag: &'static str,
    /// Library unit to flag unit.
    pub to_flag_unit: fn(f64) -> f64,
    /// The library's unit as it follows a number in a constraint (`rad`)
    /// and the flag's unit that replaces it (`°`); `None` where they agree.
    pub units: Option<(&'static str, &'static str)>,
}

/// A flag in the library's unit.
const fn flag(key: &'static str, flag: &'static str) -> Flag {
    Flag {
        key,
        flag,
        to_flag_unit: same,
        units: None,
    }
}

/// An angle: rad in the library, degrees on the command line.
const fn angle(key: &'static str, flag: &'static str) -> Flag {
    Flag {
        key,
        flag,
        to_flag_unit: f64::to_degrees,
        units: Some(("rad", "°")),
    }
}

/// A speed: m/s in the library, km/h on the command line.
const fn speed(key: &'static str, flag: &'static str) -> Flag {
    Flag {
        key,
        flag,
        to_flag_unit: km_h,
        units: Some(("m/s", " km/h")),
    }
}

fn same(v: f64) -> f64 {
    v
}

fn km_h(v: f64) -> f64 {
    v / KMH
}

/// `overturn tilt`.
pub const TILT: &[Flag] = &[
    angle("tilt.increment", "--increment"),
    angle("tilt.coarse_increment", "--coarse"),
    Flag {
        key: "tilt.ramp_rate",
        flag: "--ramp",
        to_flag_unit: f64::to_degrees,
        units: Some(("rad/s", "°/s")),
    },
    angle("tilt.max_angle", "--max-angle"),
    flag("tilt.settle_tolerance", "--settle-tolerance"),
    flag("tilt.long_step_factor", "--long-steps"),
    flag("tilt.step_s", "--step"),
    flag("step_s", "--step"),
    flag("friction", "--friction"),
    flag("track_points_per_row", "--track-points"),
];

/// `overturn drive`.
pub const DRIVE: &[Flag] = &[
    angle("drive.slope", "--slope"),
    angle("drive.heading", "--heading"),
    angle("drive.steer", "--steer"),
    speed("drive.speed", "--speed"),
    speed("drive.left_track", "--left-track"),
    speed("drive.right_track", "--right-track"),
    flag("drive.duration_s", "--duration"),
    flag("drive.ramp_s", "--ramp"),
    flag("drive.fit_after_s", "--fit-after"),
    flag("drive.step_s", "--step"),
    flag("step_s", "--step"),
    flag("friction", "--friction"),
    flag("track_points_per_row", "--track-points"),
    flag("drive.left_track/right_track", "--left-track/--right-track"),
    flag("drive.speed/steer", "--speed/--steer"),
];

/// `overturn static`.
pub const STATIC: &[Flag] = &[
    angle("static.heading_step", "--heading-step"),
    angle("static.curve_step", "--curve-step"),
    angle("general.max_slope", "--max-slope"),
    flag("general.gravity", "--gravity"),
    flag("gravity_m_s2", "--gravity"),
];

/// `overturn turn`.
pub const TURN: &[Flag] = &[
    angle("turn.slope", "--slope"),
    angle("turn.heading", "--heading"),
    flag("general.gravity", "--gravity"),
    flag("gravity_m_s2", "--gravity"),
    flag("radius_m", "--radius"),
    flag("radii_m", "--radii"),
];

/// `overturn backward`.
pub const BACKWARD: &[Flag] = &[
    flag("backward.drawbar_height", "--drawbar-height"),
    flag("general.gravity", "--gravity"),
];

/// `overturn scale`.
pub const SCALE: &[Flag] = &[
    flag("scale.n", "--scale"),
    flag("scale.material", "--material"),
    flag("scale.density", "--density"),
    flag("scale.infill", "--infill"),
    flag("scale.model_mass", "--model-mass-kg"),
];

/// `overturn handling`: the options (the analysis names a scenario key that
/// an option set by the option, in its unit) and their flags.
pub const HANDLING: &[Flag] = &[
    flag("speed_m_s", "--speed"),
    flag("steer_deg", "--steer"),
    flag("brake_force_n", "--brake-force"),
    flag("duration_s", "--duration"),
    flag("step_ms", "--step-ms"),
    flag("gravity_m_s2", "--gravity"),
    flag("friction", "--friction"),
    flag("cone_index_kpa", "--cone-index"),
];

/// `overturn impact`: the library's domain keys and the analysis's option keys.
pub const IMPACT: &[Flag] = &[
    flag("impact.step_before", "--step-before"),
    flag("impact.step_after", "--step-after"),
    flag("impact.duration", "--duration"),
    flag("impact.restitution", "--restitution"),
    flag("bank_height_m", "--bank-height"),
    flag("face_angle_deg", "--face-angle"),
    flag("top_slope_deg", "--top-slope"),
    flag("lower_slope_deg", "--lower-slope"),
    flag("slope_deg", "--slope"),
    flag("roll_rate_deg_s", "--roll-rate"),
    flag("forward_speed_m_s", "--forward-speed"),
    flag("duration_s", "--duration"),
    flag("step_before_s", "--step-before"),
    flag("step_after_s", "--step-after"),
    flag("restitution", "--restitution"),
    flag("compare_impulse", "--compare-impulse"),
    flag("soil", "--soil"),
    flag("scenario", "--scenario"),
];

/// The constraint in the flags' words: the domain keys it names become their
/// flags, and a number followed by the library's unit is converted to the
/// flag's (`0.0873 rad` → `5°`).
fn rename_constraint(text: &str, own: &Flag, table: &[Flag]) -> String {
    let mut text = text.to_string();
    for f in table {
        text = text.replace(f.key, f.flag);
    }
    let Some((lib_unit, flag_unit)) = own.units else {
        return text;
    };
    overturn_analysis::convert_units(&text, (lib_unit, flag_unit), own.to_flag_unit)
}

/// The problem as the command line's user sees it: the flag for the domain
/// key, and the value and the constraint in the flag's unit. Keys without a
/// flag are kept.
pub fn rename_problem(p: Problem, table: &[Flag]) -> Problem {
    let Some(f) = table.iter().find(|f| f.key == p.key) else {
        return p;
    };
    let value = match p.value.parse::<f64>() {
        Ok(v) => overturn_analysis::short_number((f.to_flag_unit)(v)),
        Err(_) => p.value,
    };
    Problem {
        key: f.flag.into(),
        value,
        constraint: rename_constraint(&p.constraint, f, table),
    }
}

/// A rigid3d error with its key renamed by `table`.
pub fn rename(e: Rigid3dError, table: &[Flag]) -> Rigid3dError {
    match e {
        Rigid3dError::Invalid(p) => Rigid3dError::Invalid(rename_problem(p, table)),
        other => other,
    }
}

/// An analysis error whose library error (rigid3d, stability, roll-plane) or
/// validation problems have their keys renamed by `table`.
pub fn rename_analysis(e: AnalysisError, table: &[Flag]) -> anyhow::Error {
    match e {
        AnalysisError::Failed(b) => {
            let b = match b.downcast::<Rigid3dError>() {
                Ok(r) => return rename(*r, table).into(),
                Err(b) => b,
            };
            let b = match b.downcast::<StabilityError>() {
                Ok(s) => {
                    return match *s {
                        StabilityError::InvalidOption {
                            option,
                            value,
                            constraint,
                        } => {
                            let p = rename_problem(Problem::new(option, value, constraint), table);
                            StabilityError::InvalidOption {
                                option: p.key,
                                value: p.value,
                                constraint: p.constraint,
                            }
                            .into()
                        }
                        other => other.into(),
                    }
                }
                Err(b) => b,
            };
            match b.downcast::<RollPlaneError>() {
                Ok(r) => match *r {
                    RollPlaneError::Invalid { key, value, constraint } => {
                        let p = rename_problem(Problem::new(key, value, constraint), table);
                        RollPlaneError::Invalid {
                            key: p.key,
                            value: p.value,
                            constraint: p.constraint,
                        }
                        .into()
                    }
                    other => other.into(),
                },
                Err(b) => anyhow::Error::from(AnalysisError::Failed(b)),
            }
        }
        AnalysisError::Option(p) => AnalysisError::Option(rename_problem(p, table)).into(),
        AnalysisError::Problems { context, problems } => AnalysisError::Problems {
            context,
            problems: problems.into_iter().map(|p| rename_problem(p, table)).collect(),
        }
        .into(),
        e => e.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_domain_key_becomes_its_flag_in_the_flags_unit() {
        let p = Problem::new("tilt.max_angle", 90f64.to_radians(), "must be below 89°");
        let q = rename_problem(p, TILT);
        assert_eq!(q.key, "--max-angle");
        assert_eq!(q.value, "90");
        let p = Problem::new("tilt.sides", "[]", "name at least one side");
        assert_eq!(rename_problem(p.clone(), TILT), p);
    }

    #[test]
    fn a_constraint_in_rad_reads_in_degrees_and_names_the_flags() {
        let c = format!(
            "must lie between tilt.increment = {} rad and {} rad",
            0.01f64.to_radians(),
            10f64.to_radians()
        );
        let q = rename_problem(Problem::new("tilt.coarse_increment", 20f64.to_radians(), c), TILT);
        assert_eq!(q.key, "--coarse");
        assert_eq!(q.value, "20");
        assert_eq!(q.constraint, "must lie between --increment = 0.01° and 10°");
        let c = format!("must lie in [0 rad, {} rad)", std::f64::consts::FRAC_PI_2);
        let q = rename_problem(Problem::new("turn.slope", 1.7, c), TURN);
        assert_eq!(q.constraint, "must lie in [0°, 90°)");
        // A speed: m/s to km/h, and a unit that only starts like the library's is kept.
        let q = rename_problem(
            Problem::new("drive.speed", 30.0, "must be at most 20 m/s (not 3 m/s²)"),
            DRIVE,
        );
        assert_eq!(
            (q.value.as_str(), q.constraint.as_str()),
            ("108", "must be at most 72 km/h (not 3 m/s²)")
        );
    }
}
