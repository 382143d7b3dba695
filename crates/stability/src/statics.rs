//! The complete static analysis of `overturn static` (docs/methods.md §3–4):
//! both sides by both methods, the upslope contact forces against slope, the
//! critical slope for every heading, and longitudinal tipping.

use std::f64::consts::{FRAC_PI_2, PI};

use overturn_model::{Side, Tractor};

use crate::classical::{self, ClassicalInputs, ClassicalSide};
use nalgebra::Vector2;

use crate::general::{Extent, GeneralModel, GeneralOptions, LateralResult, Scratch, TiltPath};
use crate::StabilityError;

/// Options of the static analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticOptions {
    /// Options of the general method (compliance, maximum slope).
    pub general: GeneralOptions,
    /// Heading step of the critical-slope sweep, rad. Default 1°.
    /// Domain key `static.heading_step`.
    pub heading_step: f64,
    /// Slope step of the contact-force curves, rad. Default 0.25°.
    /// Domain key `static.curve_step`.
    pub curve_step: f64,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            general: GeneralOptions::default(),
            heading_step: 1f64.to_radians(),
            curve_step: 0.25f64.to_radians(),
        }
    }
}

impl StaticOptions {
    /// Check the options.
    pub fn validate(&self) -> Result<(), StabilityError> {
        let bad = StabilityError::option;
        let (min_heading_step, min_curve_step, max_curve_step) =
            (0.01f64.to_radians(), 0.001f64.to_radians(), 10f64.to_radians());
        if !(self.heading_step >= min_heading_step && self.heading_step <= PI) {
            return Err(bad(
                "static.heading_step",
                self.heading_step,
                format!("must lie in [{min_heading_step} rad, {PI} rad]"),
            ));
        }
        if !(self.curve_step >= min_curve_step && self.curve_step <= max_curve_step) {
            return Err(bad(
                "static.curve_step",
                self.curve_step,
                format!("must lie in [{min_curve_step} rad, {max_curve_step} rad]"),
            ));
        }
        if !(self.general.max_slope > 0.0 && self.general.max_slope < FRAC_PI_2) {
            return Err(bad(
                "general.max_slope",
                self.general.max_slope,
                format!("must lie in (0 rad, {FRAC_PI_2} rad)"),
            ));
        }
        crate::check_gravity(self.general.gravity)
    }
}

/// Normal force of every contact group against slope, for one side.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactCurves {
    /// Group labels (wheels or tracks).
    pub labels: Vec<String>,
    /// Slopes, rad.
    pub slope: Vec<f64>,
    /// Normal force of each group at each slope, N (`normal[group][k]`), with
    /// the contact compliance of the options.
    pub normal: Vec<Vec<f64>>,
    /// The classical upslope rear and front wheel forces (Yang et al. 2024, eqs 1–2), N.
    pub classical: Option<(Vec<f64>, Vec<f64>)>,
}

/// One side of the static analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct SideAnalysis {
    /// Side the slope falls to.
    pub side: Side,
    /// The general method.
    pub general: LateralResult,
    /// The classical closed forms (pivoting front axle only).
    pub classical: Option<ClassicalSide>,
    /// Contact forces against slope.
    pub curves: ContactCurves,
}

/// Critical slope at one heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingPoint {
    /// Heading β, rad (docs/conventions.md).
    pub heading: f64,
    /// Slope at which the tractor overturns, rad (`None`: stable to the maximum slope).
    pub critical_slope: Option<f64>,
    /// Slope at which the first contact group unloads, rad.
    pub first_lift: Option<f64>,
}

/// Longitudinal tipping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Longitudinal {
    /// Facing uphill (β = 90°): tipping backward, rad.
    pub facing_uphill: Option<f64>,
    /// Facing downhill (β = 270°): tipping forward, rad.
    pub facing_downhill: Option<f64>,
}

/// The whole static analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticAnalysis {
    /// Right, then left.
    pub sides: Vec<SideAnalysis>,
    /// Critical slope for every heading.
    pub by_heading: Vec<HeadingPoint>,
    /// Longitudinal tipping.
    pub longitudinal: Longitudinal,
    /// The options used.
    pub options: StaticOptions,
}

impl StaticAnalysis {
    /// The side analysis for `side`.
    pub fn side(&self, side: Side) -> &SideAnalysis {
        &self.sides[if side == Side::Right { 0 } else { 1 }]
    }

    /// The lower of the two overturn angles (the tractor's static sidelong falling angle).
    pub fn falling_angle(&self) -> Option<f64> {
        self.sides.iter().filter_map(|s| s.general.overturn).reduce(f64::min)
    }
}

/// Which parts of the static analysis to compute. The sides' results and the
/// longitudinal tipping are always computed; a part left out is empty in the
/// result (no heading points, no curve points), and everything else is the
/// same, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parts {
    /// The critical slope at every heading (`by_heading`).
    pub heading_sweep: bool,
    /// The contact forces against slope (`SideAnalysis::curves`).
    pub contact_curves: bool,
    /// Beside a rigid analysis, the falling angle with the file's tyre
    /// compliance at the two lateral headings (`compliant_falling_angle`; the
    /// caller computes it with the compliant general model).
    pub compliant_lateral: bool,
}

impl Parts {
    /// Everything (`overturn static`).
    pub const ALL: Parts = Parts {
        heading_sweep: true,
        contact_curves: true,
        compliant_lateral: true,
    };
}

impl Default for Parts {
    fn default() -> Self {
        Parts::ALL
    }
}

/// Run the complete static analysis.
pub fn analyse(t: &Tractor, options: &StaticOptions) -> Result<StaticAnalysis, StabilityError> {
    analyse_parts(t, options, Parts::ALL)
}

/// Run the static analysis, computing only `parts` besides the sides and the
/// longitudinal tipping (a study that reads neither the heading sweep nor the
/// curves skips them: most of the analysis's time).
pub fn analyse_parts(t: &Tractor, options: &StaticOptions, parts: Parts) -> Result<StaticAnalysis, StabilityError> {
    options.validate()?;
    let model = GeneralModel::new(t, options.general)?;
    // One set of buffers for both sides' curves and the sweep: what they
    // keep (the rigid inverses and load rates of each active set) serves all.
    let mut scratch = model.scratch();
    let mut sides = Vec::with_capacity(2);
    for side in Side::BOTH {
        let general = if options.general.compliance {
            crate::general::require_compliance_data(t)?;
            model.compliant_lateral(side)
        } else {
            model.lateral(side)
        };
        let classical = classical::lateral(t, side)?;
        let curves = if parts.contact_curves {
            contact_curves(t, &model, side, &general, options, &mut scratch)
        } else {
            ContactCurves {
                labels: model.group_labels().to_vec(),
                slope: Vec::new(),
                normal: vec![Vec::new(); model.group_labels().len()],
                classical: None,
            }
        };
        sides.push(SideAnalysis {
            side,
            general,
            classical,
            curves,
        });
    }
    let by_heading = if !parts.heading_sweep {
        Vec::new()
    } else if options.general.compliance {
        heading_angles(options.heading_step)
            .map(|beta| {
                let (critical_slope, first_lift) = model.compliant_heading(beta);
                HeadingPoint {
                    heading: beta,
                    critical_slope,
                    first_lift,
                }
            })
            .collect()
    } else {
        heading_sweep_in(&model, options.heading_step, options.general.max_slope, &mut scratch)
    };
    let critical = |beta: f64| {
        if options.general.compliance {
            model.compliant_heading(beta).0
        } else {
            model.critical_slope(beta)
        }
    };
    let longitudinal = Longitudinal {
        facing_uphill: critical(FRAC_PI_2),
        facing_downhill: critical(1.5 * PI),
    };
    Ok(StaticAnalysis {
        sides,
        by_heading,
        longitudinal,
        options: *options,
    })
}

/// Headings `0, step, 2·step, … < 360°`.
fn heading_angles(step: f64) -> impl Iterator<Item = f64> {
    let n = ((2.0 * PI) / step).round().max(1.0) as usize;
    (0..n).map(move |k| k as f64 * step)
}

/// Critical slope and first lift at headings `0, step, 2·step, … < 360°`.
pub fn heading_sweep(model: &GeneralModel, step: f64, max_slope: f64) -> Vec<HeadingPoint> {
    heading_sweep_in(model, step, max_slope, &mut model.scratch())
}

/// [`heading_sweep`] with the buffers `scratch` (`model`'s).
fn heading_sweep_in(model: &GeneralModel, step: f64, max_slope: f64, scratch: &mut Scratch) -> Vec<HeadingPoint> {
    // One set of buffers for every heading: the sweep allocates only its result.
    let s_max = max_slope.tan();
    let mut trig = SinCosSteps::new(step);
    heading_angles(step)
        .enumerate()
        .map(|(k, beta)| {
            let (sin, cos) = trig.at(k);
            let path = TiltPath {
                tau0: Vector2::zeros(),
                dir: -Vector2::new(sin, cos),
                s_max,
            };
            let ev = model.events_to(&path, scratch, Extent::Sweep);
            let critical_slope = ev.overturn.map(f64::atan);
            // The first lift is often the overturn itself: one arctangent.
            let first_lift = match (ev.first_lift, ev.overturn) {
                (Some((_, s)), Some(o)) if s == o => critical_slope,
                (f, _) => f.map(|(_, s)| s.atan()),
            };
            HeadingPoint {
                heading: beta,
                critical_slope,
                first_lift,
            }
        })
        .collect()
}

/// `sin` and `cos` of `k·step` for `k = 0, 1, 2, …` in increasing order:
/// the library's at every 16th step, and between them by the angle-addition
/// formulas from the 16 first steps' (a few units in the last place; the
/// library's `sin_cos` was a fifth of a heading's cost).
struct SinCosSteps {
    small: [(f64, f64); 16],
    step: f64,
    /// `(j, sin, cos)` of `16·j·step`.
    block: (usize, f64, f64),
}

impl SinCosSteps {
    fn new(step: f64) -> SinCosSteps {
        SinCosSteps {
            small: std::array::from_fn(|i| (i as f64 * step).sin_cos()),
            step,
            block: (0, 0.0, 1.0),
        }
    }

    fn at(&mut self, k: usize) -> (f64, f64) {
        let (j, i) = (k / 16, k % 16);
        if self.block.0 != j {
            let (s, c) = ((16 * j) as f64 * self.step).sin_cos();
            self.block = (j, s, c);
        }
        if i == 0 {
            return (self.block.1, self.block.2);
        }
        let (_, sb, cb) = self.block;
        let (si, ci) = self.small[i];
        (sb * ci + cb * si, cb * ci - sb * si)
    }
}

fn contact_curves(
    t: &Tractor,
    model: &GeneralModel,
    side: Side,
    general: &LateralResult,
    options: &StaticOptions,
    scratch: &mut Scratch,
) -> ContactCurves {
    let beta = if side == Side::Right { 0.0 } else { PI };
    let path = TiltPath::slope(beta, options.general.max_slope);
    let ev = model.events(&path);
    let end = general.overturn.unwrap_or(options.general.max_slope);
    let n = (end / options.curve_step).ceil().max(1.0) as usize;
    let mut slopes: Vec<f64> = (0..n).map(|k| k as f64 * options.curve_step).collect();
    slopes.push(end);
    let w = t.mass * options.general.gravity;
    let labels = model.group_labels().to_vec();
    // Each group's curve with its capacity (a cloned empty Vec would grow in the loop).
    let mut normal: Vec<Vec<f64>> = labels.iter().map(|_| Vec::with_capacity(slopes.len())).collect();
    // The points follow the path: each rigid point's active set starts from
    // the last one's, the first from every contact down.
    scratch.follow_path();
    let mut rigid = vec![0.0; labels.len()];
    // Each compliant point's fixed point starts from those of the points before.
    let mut warm = crate::general::WarmStart::default();
    let mut steps = SinCosSteps::new(options.curve_step);
    let trig: Vec<(f64, f64)> = (0..slopes.len())
        .map(|k| if k < n { steps.at(k) } else { end.sin_cos() })
        .collect();
    for (&theta, &(sin, cos)) in slopes.iter().zip(&trig) {
        // Just below the end point the loads are those of the standing tractor.
        let s = if theta >= end {
            sin / cos * (1.0 - 1e-12)
        } else {
            sin / cos
        };
        let loads = if options.general.compliance {
            warm.loads(model, &path, s, &mut rigid);
            &rigid
        } else {
            model.group_loads_in(&path, &ev, s, scratch, &mut rigid);
            &rigid
        };
        for (g, l) in loads.iter().enumerate() {
            normal[g].push(l * w * cos);
        }
    }
    let g0 = options.general.gravity;
    let classical = ClassicalInputs::of(t, side).map(|c| {
        let r = trig.iter().map(|&(s, co)| c.rear_force_sin_cos(s, co, g0)).collect();
        let f = trig.iter().map(|&(s, co)| c.front_force_sin_cos(s, co, g0)).collect();
        (r, f)
    });
    ContactCurves {
        labels,
        slope: slopes,
        normal,
        classical,
    }
}

/// The general lateral analysis for both sides (right, left).
pub fn lateral_pair(t: &Tractor, options: &GeneralOptions) -> Result<[LateralResult; 2], StabilityError> {
    Ok([
        crate::general::lateral(t, Side::Right, options)?,
        crate::general::lateral(t, Side::Left, options)?,
    ])
}
