//! Fitting an effective friction to measured braking tests (Nigeria thesis, §5.2:
//! braking distance and time of a FIAT 666DT on tarmac and on an unpaved road).
//!
//! Each run was made from an unrecorded approach speed, so a run gives one
//! distance–time pair. Under a constant deceleration `a` from any speed to
//! rest, `d = a t²/2`; the fit is the least-squares `a` over the runs of a
//! surface, the effective friction `μ_eff = a/g`, and the residuals in
//! distance. A second fit `d = a t²/2 + c` allows a distance offset (time
//! lost before the brakes bite, `c < 0`, or distance counted before the clock
//! started, `c > 0`). The fitted deceleration is then turned into the
//! tyre–ground friction that the handling model needs to brake that hard on
//! the braked wheels alone (locked wheels, rolling resistance of the soil),
//! and every run is re-simulated with it.

use overturn_model::{OverturnLimit, Tractor};

use super::lateral::LateralForceModel;
use super::model::Vehicle;
use super::scenario::{Axles, Braking, Differential, DriveInput, Driveline, Scenario, Steering, StepControl};
use super::simulate::simulate;
use super::table::PiecewiseLinear;
use super::terramechanics::TractionSoil;
use super::PlanarError;

/// The schema tag of a braking-test file.
pub const BRAKING_TESTS_SCHEMA: &str = "overturn.braking-tests.v1";

/// Measured braking tests on one or more surfaces.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakingTests {
    /// Name of the test series.
    pub name: String,
    /// Where the numbers come from.
    pub source: Option<String>,
    /// The surfaces.
    pub surfaces: Vec<BrakingSurface>,
}

/// The runs on one surface.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakingSurface {
    /// Name, e.g. `tarmac`.
    pub name: String,
    /// The ground (its cone index sets the rolling resistance in the re-simulation).
    pub soil: TractionSoil,
    /// The braked wheels. Default rear.
    pub braked: Axles,
    /// `(distance m, time s)` of each run.
    pub runs: Vec<(f64, f64)>,
}

/// One run against the fits.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResidual {
    /// Measured braking distance, m.
    pub distance: f64,
    /// Measured braking time, s.
    pub time: f64,
    /// This run's own constant deceleration `2d/t²`, m/s².
    pub deceleration: f64,
    /// Distance of the constant-deceleration fit at this time, `a t²/2`, m.
    pub fitted_distance: f64,
    /// Measured minus fitted distance, m.
    pub residual: f64,
    /// Distance of the offset fit, m.
    pub offset_fit_distance: f64,
    /// Initial speed that stops in the measured time at the fitted deceleration, m/s.
    pub initial_speed: f64,
    /// Stopping distance of the handling model from that speed with the
    /// fitted tyre friction, m (`None` when no friction reproduces the fit).
    pub simulated_distance: Option<f64>,
    /// Stopping time of the handling model, s.
    pub simulated_time: Option<f64>,
    /// The run implies more than 1 g, which rubber on a road cannot give.
    pub implausible: bool,
}

/// The fit of one surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// Surface name.
    pub name: String,
    /// The soil used in the re-simulation.
    pub soil: TractionSoil,
    /// Braked axles.
    pub braked: Axles,
    /// Fitted constant deceleration, m/s² (`d = a t²/2`).
    pub deceleration: f64,
    /// Effective friction `a/g`.
    pub effective_friction: f64,
    /// Root-mean-square distance residual of that fit, m.
    pub rms_residual: f64,
    /// Coefficient of determination of that fit (1 − SS_res/SS_tot).
    pub r_squared: f64,
    /// Offset fit `d = a t²/2 + c`: deceleration, m/s².
    pub offset_fit_deceleration: f64,
    /// Offset fit: distance offset `c`, m.
    pub offset_fit_offset: f64,
    /// Offset fit: root-mean-square residual, m.
    pub offset_fit_rms: f64,
    /// Tyre–ground friction of the braked wheels (locked) that gives the
    /// fitted deceleration in the handling model (`None` if none in (0, 3] does).
    pub tyre_friction: Option<f64>,
    /// Every run.
    pub runs: Vec<RunResidual>,
}

/// The fit of every surface of a test series.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakingFit {
    /// Name of the test series.
    pub name: String,
    /// Where the numbers come from.
    pub source: Option<String>,
    /// Gravity used, m/s².
    pub gravity: f64,
    /// Per surface.
    pub surfaces: Vec<SurfaceFit>,
}

/// Fit the braking tests and re-simulate them with `tractor`.
pub fn fit_braking_tests(tractor: &Tractor, tests: &BrakingTests, g: f64) -> Result<BrakingFit, PlanarError> {
    let mut surfaces = Vec::new();
    for s in &tests.surfaces {
        let n = s.runs.len() as f64;
        // d = a t²/2 through the origin: a = 2 Σ d t² / Σ t⁴.
        let (sdt2, st4) = s
            .runs
            .iter()
            .fold((0.0, 0.0), |(a, b), (d, t)| (a + d * t * t, b + t.powi(4)));
        let a = 2.0 * sdt2 / st4;
        // d = a x + c with x = t²/2: ordinary least squares.
        let xs: Vec<f64> = s.runs.iter().map(|(_, t)| 0.5 * t * t).collect();
        let mx = xs.iter().sum::<f64>() / n;
        let md = s.runs.iter().map(|r| r.0).sum::<f64>() / n;
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        let sxd: f64 = xs.iter().zip(&s.runs).map(|(x, r)| (x - mx) * (r.0 - md)).sum();
        let (a2, c2) = if sxx > 0.0 {
            let a2 = sxd / sxx;
            (a2, md - a2 * mx)
        } else {
            (a, 0.0)
        };
        let mu = tyre_friction_for(tractor, s, a, g)?;
        let mut runs = Vec::new();
        let (mut ss_res, mut ss_off, mut ss_tot) = (0.0, 0.0, 0.0);
        for (&(d, t), x) in s.runs.iter().zip(&xs) {
            let fitted = a * x;
            let offset = a2 * x + c2;
            ss_res += (d - fitted).powi(2);
            ss_off += (d - offset).powi(2);
            ss_tot += (d - md).powi(2);
            let u0 = a * t;
            let (sim_d, sim_t) = match mu {
                Some(mu) => {
                    let run = simulate(tractor, &braking_scenario(s, mu, u0, t, tractor, g), &no_limit())?;
                    match &run.summary.braking {
                        Some(b) => (b.distance, b.time),
                        None => (None, None),
                    }
                }
                None => (None, None),
            };
            let dec = 2.0 * d / (t * t);
            runs.push(RunResidual {
                distance: d,
                time: t,
                deceleration: dec,
                fitted_distance: fitted,
                residual: d - fitted,
                offset_fit_distance: offset,
                initial_speed: u0,
                simulated_distance: sim_d,
                simulated_time: sim_t,
                implausible: dec > g,
            });
        }
        surfaces.push(SurfaceFit {
            name: s.name.clone(),
            soil: s.soil.clone(),
            braked: s.braked,
            deceleration: a,
            effective_friction: a / g,
            rms_residual: (ss_res / n).sqrt(),
            r_squared: if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 },
            offset_fit_deceleration: a2,
            offset_fit_offset: c2,
            offset_fit_rms: (ss_off / n).sqrt(),
            tyre_friction: mu,
            runs,
        });
    }
    Ok(BrakingFit {
        name: tests.name.clone(),
        source: tests.source.clone(),
        gravity: g,
        surfaces,
    })
}

/// A braking limit is not needed to fit braking; the margin is not reported.
fn no_limit() -> OverturnLimit {
    OverturnLimit {
        left_turn: f64::INFINITY,
        right_turn: f64::INFINITY,
        method: "not used".into(),
    }
}

/// Straight braking with the braked wheels locked (demand far above any
/// friction force) from `u0`, on the surface's soil with friction `mu`.
fn braking_scenario(s: &BrakingSurface, mu: f64, u0: f64, t_expected: f64, tractor: &Tractor, g: f64) -> Scenario {
    let mut soil = s.soil.clone();
    soil.friction = Some(mu);
    Scenario {
        name: format!("{} braking from {u0:.3} m/s", s.name),
        duration: (3.0 * t_expected + 1.0).min(600.0),
        initial_speed: u0,
        step: 1e-3,
        step_control: StepControl::adaptive(),
        output_interval: 0.05,
        gravity: g,
        soil,
        steering: Steering::Ackermann(PiecewiseLinear::constant(0.0)),
        braking: Braking {
            force: PiecewiseLinear::constant(10.0 * tractor.mass * g),
            axles: s.braked,
        },
        drive: Driveline {
            input: DriveInput::None,
            axles: Axles::Rear,
            differential: Differential::Open,
        },
        lateral: LateralForceModel::default(),
    }
}

/// The friction of the braked (locked) wheels at which the model's initial
/// deceleration equals `a`, by bisection (the deceleration grows with it).
fn tyre_friction_for(tractor: &Tractor, s: &BrakingSurface, a: f64, g: f64) -> Result<Option<f64>, PlanarError> {
    let decel = |mu: f64| -> Result<f64, PlanarError> {
        let sc = braking_scenario(s, mu, 1.0, 1.0, tractor, g);
        let veh = Vehicle::new(tractor, &sc)?;
        let p = veh.step_inputs(&sc, 0.0);
        let inp = veh.input_values(&p, 0.0);
        let mut guess = veh.static_loads;
        let e = veh.evaluate(0.0, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &inp, &mut guess)?;
        Ok(-e.a_x)
    };
    let (mut lo, mut hi) = (1e-6, 3.0);
    if decel(lo)? > a || decel(hi)? < a {
        return Ok(None);
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if decel(mid)? < a {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    Ok(Some(0.5 * (lo + hi)))
}
