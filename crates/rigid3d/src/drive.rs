//! The driving test on a plane: prescribed track speeds (skid steering) or a
//! wheel speed with a steer angle, for a duration; the path of the CoG and of
//! every track or wheel centre; the turning radius of the outer track's (or
//! outer front wheel's) centre, fitted by least squares after the start-up
//! transient (the minimum turning radius test of Yang et al. 2024).

use nalgebra::{Matrix3, Vector3};
use overturn_model::{Side, Tractor, TractorKind};

use super::contact::{self, ContactModel, ResolvedContacts};
use super::model::{Model, WheelDrive};
use super::sim::{ContactEvent, DefaultStep, Simulation, STEP_FACTOR_STIFFNESS};
use super::terrain::FixedPlane;
use super::Rigid3dError;

/// The drive channel of a side: 0 right, 1 left (the order of the track and
/// rear-wheel speeds).
fn side_channel(side: Side) -> usize {
    match side {
        Side::Right => 0,
        Side::Left => 1,
    }
}

/// Largest time step of a driving test, s (see [`DrivingTest::run`]).
pub const MAX_DRIVE_STEP_S: f64 = 2e-3;

/// The driving test's default step: the general one, at most
/// [`MAX_DRIVE_STEP_S`] to resolve the rolling slip dynamics too (the rim
/// speeds of the open differential and the tyre relaxation are split from
/// the force evaluation, an error of first order in the step).
pub const DRIVE_DEFAULT_STEP: DefaultStep = DefaultStep {
    factor: STEP_FACTOR_STIFFNESS,
    cap: MAX_DRIVE_STEP_S,
};

/// km/h to m/s.
pub const KMH: f64 = 1.0 / 3.6;

/// What the driver does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveCommand {
    /// Track (belt) speeds, m/s, positive forward.
    Tracks {
        /// Left track, m/s.
        left_m_s: f64,
        /// Right track, m/s.
        right_m_s: f64,
    },
    /// Rear-wheel drive through an open differential at a mean rim speed,
    /// front wheels steered with Ackermann geometry and rolling freely.
    Wheels {
        /// Mean rim speed of the rear wheels, m/s.
        speed_m_s: f64,
        /// Steer angle of the inner front wheel, rad; positive turns left.
        steer_rad: f64,
    },
}

impl DriveCommand {
    /// The minimum turning radius test of Yang et al. 2024 for a tracked tractor:
    /// left track backward and right track forward at 0.04 km/h.
    pub fn min_turning_radius_tracked() -> Self {
        DriveCommand::Tracks {
            left_m_s: -0.04 * KMH,
            right_m_s: 0.04 * KMH,
        }
    }

    /// The turning circle of a wheeled tractor at full steering lock to the
    /// left, at 2 km/h (the speed limit of the official test).
    pub fn full_lock_wheeled(t: &Tractor) -> Self {
        DriveCommand::Wheels {
            speed_m_s: 2.0 * KMH,
            steer_rad: t.wheels().map(|w| w.max_steer).unwrap_or(0.0),
        }
    }
}

/// Longest driving test accepted, s of simulated time (about 10 s of wall
/// time at the turning test's cost).
pub const MAX_DRIVE_DURATION_S: f64 = 3600.0;

/// Least arc of the fitted path, rad (10°), for a turning radius to be reported.
pub const MIN_TURNING_ARC: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Options of the driving test.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOptions {
    /// What the driver does.
    pub command: DriveCommand,
    /// Driving time after the start-up, s. Default 20.
    pub duration_s: f64,
    /// Settling time on the ground before driving, s. Default 0.5.
    pub settle_s: f64,
    /// Time to ramp the speeds up from zero, s. Default 1.
    pub ramp_s: f64,
    /// Start of the circle fit, s from the start of driving (`None`: the ramp
    /// time plus 20 % of the duration, which covers the start-up transient).
    pub fit_after_s: Option<f64>,
    /// Slope of the ground plane, rad. Default 0. Domain key `drive.slope`:
    /// in [0, 60°).
    pub slope: f64,
    /// Heading on the slope (docs/conventions.md: 0 = along the contour, ground
    /// falling to the right; π/2 = facing uphill), rad. Default 0. Domain key `drive.heading`.
    pub heading: f64,
    /// Time step, s (`None`: chosen from the contact stiffness, at most
    /// [`MAX_DRIVE_STEP_S`]).
    pub step_s: Option<f64>,
    /// Path sampling interval, s. Default 0.02.
    pub sample_s: f64,
}

impl DriveOptions {
    /// Options for a command with the defaults.
    pub fn new(command: DriveCommand) -> Self {
        DriveOptions {
            command,
            duration_s: 20.0,
            settle_s: 0.5,
            ramp_s: 1.0,
            fit_after_s: None,
            slope: 0.0,
            heading: 0.0,
            step_s: None,
            sample_s: 0.02,
        }
    }
}

/// One sample of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSample {
    /// Time since the start of driving, s.
    pub time_s: f64,
    /// System CoG, world axes, m.
    pub cog_m: [f64; 3],
    /// Heading (yaw) of the chassis, unwrapped, rad.
    pub yaw_rad: f64,
    /// Centre of every contact group (wheel centre, or the centre of a
    /// track's ground run), world axes, m.
    pub group_centre_m: Vec<[f64; 3]>,
    /// Normal force of every group, N.
    pub group_normal_force_n: Vec<f64>,
    /// Tangential force of every group in the ground plane, world axes, N.
    pub group_tangential_force_n: Vec<[f64; 2]>,
    /// Share of the group's points that slide.
    pub group_sliding_fraction: Vec<f64>,
}

/// A circle fitted to a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleFit {
    /// Radius, m.
    pub radius_m: f64,
    /// Centre (world x, y), m.
    pub centre_m: [f64; 2],
    /// Root-mean-square distance of the points from the circle, m.
    pub rms_residual_m: f64,
    /// Angle of arc covered by the fitted points, rad.
    pub arc: f64,
    /// Number of points.
    pub points: usize,
}

/// Result of the driving test.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveResult {
    /// Tractor kind.
    pub kind: TractorKind,
    /// The command.
    pub options: DriveOptions,
    /// Turning radius of the outer track's centre (tracked) or the outer front
    /// wheel's centre (wheeled), m; `None` when the arc covered after the
    /// transient is under 10° (not turning).
    pub turning_radius_m: Option<f64>,
    /// The group whose path was fitted.
    pub fitted_group: String,
    /// Side of the fitted (outer) group.
    pub outer_side: Side,
    /// The fit.
    pub fit: Option<CircleFit>,
    /// Circle fitted to the CoG path.
    pub cog_fit: Option<CircleFit>,
    /// Mean yaw rate over the fit window, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Kinematic (no-slip) turning radius of the fitted point, m, when the
    /// geometry gives one: half the gauge for equal counter-rotating tracks,
    /// L/sin δ_outer for Ackermann steering.
    pub kinematic_radius_m: Option<f64>,
    /// Samples (the path).
    pub samples: Vec<DriveSample>,
    /// Labels of the groups.
    pub group_labels: Vec<String>,
    /// Time step, s.
    pub step_s: f64,
    /// Energy balance.
    pub energy: super::EnergyAudit,
    /// `energy.error_fraction()`.
    pub energy_error_fraction: f64,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (settling included), s.
    pub simulated_s: f64,
    /// Did the tractor overturn?
    pub overturned: bool,
    /// Events.
    pub events: Vec<ContactEvent>,
    /// The contact properties used.
    pub contacts: ResolvedContacts,
    /// Modelling assumptions.
    pub assumptions: Vec<String>,
    /// Steer angles used (front-right, front-left), rad.
    pub steer_rad: [f64; 2],
}

/// Least-squares circle through points: the algebraic (Kåsa) fit, refined by
/// Gauss–Newton on the geometric distances.
pub fn fit_circle(points: &[[f64; 2]]) -> Option<CircleFit> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    // Centre the data for conditioning.
    let (mx, my) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p[0], a.1 + p[1]));
    let (mx, my) = (mx / n as f64, my / n as f64);
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for p in points {
        let (x, y) = (p[0] - mx, p[1] - my);
        let row = Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * (-(x * x + y * y));
    }
    let sol = ata.lu().solve(&atb)?;
    let (mut cx, mut cy) = (-0.5 * sol.x, -0.5 * sol.y);
    let mut r = (cx * cx + cy * cy - sol.z).max(0.0).sqrt();
    if !r.is_finite() || r <= 0.0 {
        return None;
    }
    for _ in 0..20 {
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for p in points {
            let (dx, dy) = (p[0] - mx - cx, p[1] - my - cy);
            let d = (dx * dx + dy * dy).sqrt().max(1e-300);
            let res = d - r;
            let j = Vector3::new(-dx / d, -dy / d, -1.0);
            jtj += j * j.transpose();
            jtr += j * res;
        }
        let Some(step) = jtj.lu().solve(&(-jtr)) else {
            break;
        };
        cx += step.x;
        cy += step.y;
        r += step.z;
        if step.norm() < 1e-14 * (1.0 + r.abs()) {
            break;
        }
    }
    let r = r.abs();
    let mut ss = 0.0;
    let mut angles = Vec::with_capacity(n);
    for p in points {
        let (dx, dy) = (p[0] - mx - cx, p[1] - my - cy);
        ss += ((dx * dx + dy * dy).sqrt() - r).powi(2);
        angles.push(dy.atan2(dx));
    }
    // Arc covered: the sum of the unwrapped angle changes along the path.
    let mut arc = 0.0;
    for w in angles.windows(2) {
        let mut d = w[1] - w[0];
        while d > std::f64::consts::PI {
            d -= 2.0 * std::f64::consts::PI;
        }
        while d < -std::f64::consts::PI {
            d += 2.0 * std::f64::consts::PI;
        }
        arc += d;
    }
    Some(CircleFit {
        radius_m: r,
        centre_m: [cx + mx, cy + my],
        rms_residual_m: (ss / n as f64).sqrt(),
        arc: arc.abs(),
        points: n,
    })
}

/// Ackermann steer angles (front-right, front-left) for an inner-wheel angle
/// `steer` (positive: left turn), rad.
pub fn ackermann(steer: f64, wheelbase: f64, front_track: f64) -> [f64; 2] {
    if steer.abs() < 1e-12 {
        return [0.0, 0.0];
    }
    let inner = steer.abs();
    let outer = (1.0 / (1.0 / inner.tan() + front_track / wheelbase)).atan();
    if steer > 0.0 {
        [outer, inner] // left turn: the left wheel is inner
    } else {
        [-inner, -outer]
    }
}

/// The driving test of one tractor, ready to run.
#[derive(Debug, Clone)]
pub struct DrivingTest {
    model: Model,
    contacts: ResolvedContacts,
    options: DriveOptions,
    kind: TractorKind,
    steer: [f64; 2],
    kinematic_radius: Option<f64>,
}

impl DrivingTest {
    /// Prepare the test.
    pub fn new(t: &Tractor, contacts: &ContactModel, opts: &DriveOptions) -> Result<Self, Rigid3dError> {
        let o = opts;
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Rigid3dError::invalid(k, v, "must be a positive number"))
            }
        };
        pos("drive.duration_s", o.duration_s)?;
        if o.duration_s > MAX_DRIVE_DURATION_S {
            return Err(Rigid3dError::invalid(
                "drive.duration_s",
                o.duration_s,
                format!("must not exceed {MAX_DRIVE_DURATION_S} s (a driving test settles in tens of seconds)"),
            ));
        }
        pos("drive.sample_s", o.sample_s)?;
        if !(o.settle_s.is_finite() && o.settle_s >= 0.0) {
            return Err(Rigid3dError::invalid(
                "drive.settle_s",
                o.settle_s,
                "must not be negative",
            ));
        }
        if !(o.ramp_s.is_finite() && o.ramp_s >= 0.0) {
            return Err(Rigid3dError::invalid("drive.ramp_s", o.ramp_s, "must not be negative"));
        }
        if !(o.slope.is_finite() && (0.0..60f64.to_radians()).contains(&o.slope)) {
            return Err(Rigid3dError::invalid(
                "drive.slope",
                o.slope,
                format!("must be at least 0 rad and below {} rad", 60f64.to_radians()),
            ));
        }
        if !o.heading.is_finite() {
            return Err(Rigid3dError::invalid("drive.heading", o.heading, "must be finite"));
        }
        if let Some(h) = o.step_s {
            pos("drive.step_s", h)?;
        }
        if let Some(f) = o.fit_after_s {
            if !(f.is_finite() && f >= 0.0 && f < o.duration_s) {
                return Err(Rigid3dError::invalid(
                    "drive.fit_after_s",
                    f,
                    format!("must lie in [0, drive.duration_s = {})", o.duration_s),
                ));
            }
        }
        let resolved = contact::resolve(t, contacts)?;
        let mut model = Model::new(t, &resolved)?;
        let mut steer = [0.0, 0.0];
        let mut kinematic = None;
        match (o.command, t.kind()) {
            (DriveCommand::Tracks { left_m_s, right_m_s }, TractorKind::Tracked) => {
                for (k, v) in [("drive.left_track", left_m_s), ("drive.right_track", right_m_s)] {
                    if !(v.is_finite() && v.abs() <= 20.0) {
                        return Err(Rigid3dError::invalid(k, v, "must be a finite speed of at most 20 m/s"));
                    }
                }
                for c in &mut model.contacts {
                    c.drive = WheelDrive::Channel(side_channel(c.side));
                }
                if (left_m_s + right_m_s).abs() < 1e-12 * (left_m_s.abs() + 1e-300) && left_m_s != 0.0 {
                    kinematic = Some(0.5 * model.width);
                }
            }
            (DriveCommand::Wheels { speed_m_s, steer_rad }, TractorKind::Wheeled) => {
                if !(speed_m_s.is_finite() && speed_m_s.abs() <= 20.0) {
                    return Err(Rigid3dError::invalid(
                        "drive.speed",
                        speed_m_s,
                        "must be a finite speed of at most 20 m/s",
                    ));
                }
                let w = t
                    .wheels()
                    .ok_or_else(|| Rigid3dError::invalid("wheels", "(missing)", "needed"))?;
                if !(steer_rad.is_finite() && steer_rad.abs() <= w.max_steer + 1e-9) {
                    return Err(Rigid3dError::invalid(
                        "drive.steer",
                        steer_rad,
                        format!(
                            "must not exceed the steering lock (wheels.max_steer_angle_deg) of {} rad",
                            w.max_steer
                        ),
                    ));
                }
                steer = ackermann(steer_rad, w.wheelbase, w.front_track);
                for c in &mut model.contacts {
                    c.drive = match c.end {
                        overturn_model::End::Rear => WheelDrive::Channel(side_channel(c.side)),
                        overturn_model::End::Front => WheelDrive::FreeRolling,
                    };
                }
                if steer_rad.abs() > 1e-9 {
                    let outer = if steer_rad > 0.0 { steer[0] } else { steer[1] };
                    kinematic = Some(w.wheelbase / outer.abs().sin());
                }
            }
            (DriveCommand::Tracks { .. }, TractorKind::Wheeled) => {
                return Err(Rigid3dError::invalid(
                    "drive.left_track/right_track",
                    "(given)",
                    "track speeds need a tracked tractor; give a wheel speed and a steer angle",
                ))
            }
            (DriveCommand::Wheels { .. }, TractorKind::Tracked) => {
                return Err(Rigid3dError::invalid(
                    "drive.speed/steer",
                    "(given)",
                    "a wheel speed and steer angle need a wheeled tractor; give track speeds",
                ))
            }
        }
        Ok(DrivingTest {
            model,
            contacts: resolved,
            options: opts.clone(),
            kind: t.kind(),
            steer,
            kinematic_radius: kinematic,
        })
    }

    fn target_speeds(&self) -> [f64; 2] {
        match self.options.command {
            DriveCommand::Tracks { left_m_s, right_m_s } => [right_m_s, left_m_s],
            DriveCommand::Wheels { speed_m_s, .. } => [speed_m_s, speed_m_s],
        }
    }

    /// The tractor placed on the plane and settled, at rest, inputs set
    /// except the speeds.
    fn settled(&self) -> Result<Simulation<FixedPlane>, Rigid3dError> {
        let o = &self.options;
        let slope = o.slope;
        let beta = o.heading;
        // The tractor heads along world +x; in vehicle axes the ground falls toward (−sin β, −cos β).
        let fall = (-beta.cos()).atan2(-beta.sin());
        let plane = FixedPlane::inclined(slope, fall);
        let mut sim =
            Simulation::with_default_step(self.model.clone(), plane, 0.0, 0.0, 0.0, o.step_s, DRIVE_DEFAULT_STEP)?;
        sim.inputs.steer = self.steer;
        sim.inputs.open_differential = self.kind == TractorKind::Wheeled;
        sim.inputs.channel_speed = [0.0, 0.0];
        sim.run_for(o.settle_s)?;
        Ok(sim)
    }

    fn set_speeds(&self, sim: &mut Simulation<FixedPlane>, fraction: f64) {
        let target = self.target_speeds();
        if sim.inputs.open_differential {
            // Keep the split the differential chose, at the new mean.
            let d = 0.5 * (sim.inputs.channel_speed[0] - sim.inputs.channel_speed[1]);
            let want = target[0] * fraction;
            sim.inputs.channel_speed = [want + d, want - d];
        } else {
            sim.inputs.channel_speed = [target[0] * fraction, target[1] * fraction];
        }
    }

    /// The simulation after settling, the speed ramp and `seconds` of
    /// driving at the commanded speeds (for benches and studies of the
    /// steady state).
    pub fn warmed_up(&self, seconds: f64) -> Result<Simulation<FixedPlane>, Rigid3dError> {
        let mut sim = self.settled()?;
        let t0 = sim.time;
        let ramp = self.options.ramp_s;
        while sim.time - t0 < ramp + seconds {
            let t = sim.time - t0;
            let s = if ramp > 0.0 { (t / ramp).clamp(0.0, 1.0) } else { 1.0 };
            self.set_speeds(&mut sim, s * s * (3.0 - 2.0 * s));
            sim.advance()?;
        }
        self.set_speeds(&mut sim, 1.0);
        Ok(sim)
    }

    /// Run the test.
    pub fn run(&self) -> Result<DriveResult, Rigid3dError> {
        let o = &self.options;
        let mut sim = self.settled()?;
        let t0 = sim.time;
        let total = o.ramp_s + o.duration_s;
        let n = (total / sim.step).ceil() as u64;
        let sample_every = ((o.sample_s / sim.step).round() as u64).max(1);
        let mut samples = Vec::new();
        let mut yaw_prev = 0.0;
        let mut yaw_unwrapped = 0.0;
        for i in 0..=n {
            let t = sim.time - t0;
            let s = if o.ramp_s > 0.0 {
                (t / o.ramp_s).clamp(0.0, 1.0)
            } else {
                1.0
            };
            self.set_speeds(&mut sim, s * s * (3.0 - 2.0 * s));
            if i % sample_every == 0 {
                let p = sim.pose();
                let x = p.rotation * Vector3::x();
                let yaw = x.y.atan2(x.x);
                let mut d = yaw - yaw_prev;
                while d > std::f64::consts::PI {
                    d -= 2.0 * std::f64::consts::PI;
                }
                while d < -std::f64::consts::PI {
                    d += 2.0 * std::f64::consts::PI;
                }
                yaw_unwrapped += d;
                yaw_prev = yaw;
                samples.push(self.sample(&sim, t, yaw_unwrapped));
            }
            if i < n {
                sim.advance()?;
            }
            if sim.overturned() {
                samples.push(self.sample(&sim, sim.time - t0, yaw_unwrapped));
                break;
            }
        }
        let fit_start = o.fit_after_s.unwrap_or(o.ramp_s + 0.2 * o.duration_s);
        let window: Vec<&DriveSample> = samples.iter().filter(|s| s.time_s >= fit_start).collect();
        let yaw_rate = match (window.first(), window.last()) {
            (Some(a), Some(b)) if b.time_s > a.time_s => (b.yaw_rad - a.yaw_rad) / (b.time_s - a.time_s),
            _ => 0.0,
        };
        // A left (counter-clockwise) turn has its outer side on the right.
        let outer_side = if yaw_rate >= 0.0 { Side::Right } else { Side::Left };
        let outer_group = self
            .model
            .groups
            .iter()
            .position(|g| {
                g.side == outer_side
                    && match self.kind {
                        TractorKind::Tracked => true,
                        TractorKind::Wheeled => g.end == Some(overturn_model::End::Front),
                    }
            })
            .unwrap_or(0);
        let pts: Vec<[f64; 2]> = window
            .iter()
            .map(|s| [s.group_centre_m[outer_group][0], s.group_centre_m[outer_group][1]])
            .collect();
        let fit = fit_circle(&pts);
        let cog_pts: Vec<[f64; 2]> = window.iter().map(|s| [s.cog_m[0], s.cog_m[1]]).collect();
        let cog_fit = fit_circle(&cog_pts);
        let turning_radius = fit.filter(|f| f.arc >= MIN_TURNING_ARC).map(|f| f.radius_m);
        let audit = *sim.audit();
        Ok(DriveResult {
            kind: self.kind,
            options: o.clone(),
            turning_radius_m: turning_radius,
            fitted_group: self.model.groups[outer_group].label.clone(),
            outer_side,
            fit,
            cog_fit,
            yaw_rate_rad_s: yaw_rate,
            kinematic_radius_m: self.kinematic_radius,
            samples,
            group_labels: self.model.groups.iter().map(|g| g.label.clone()).collect(),
            step_s: sim.step,
            energy: audit,
            energy_error_fraction: audit.error_fraction(),
            steps: sim.steps(),
            simulated_s: sim.time,
            overturned: sim.overturned(),
            events: sim.events().to_vec(),
            contacts: self.contacts.clone(),
            assumptions: self.model.assumptions.clone(),
            steer_rad: self.steer,
        })
    }

    fn sample(&self, sim: &Simulation<FixedPlane>, t: f64, yaw: f64) -> DriveSample {
        let ng = self.model.groups.len();
        let mut fnorm = vec![0.0; ng];
        let mut ft = vec![[0.0, 0.0]; ng];
        let mut sliding = vec![0.0; ng];
        let mut count = vec![0usize; ng];
        for (c, p) in sim.contacts().iter().zip(&sim.model.contacts) {
            fnorm[p.group] += c.normal_force;
            ft[p.group][0] += c.tangential_force.x;
            ft[p.group][1] += c.tangential_force.y;
            count[p.group] += 1;
            if c.sliding {
                sliding[p.group] += 1.0;
            }
        }
        for (s, n) in sliding.iter_mut().zip(&count) {
            *s /= (*n).max(1) as f64;
        }
        DriveSample {
            time_s: t,
            cog_m: sim.system_cog().into(),
            yaw_rad: yaw,
            group_centre_m: (0..ng).map(|g| sim.group_centre(g).into()).collect(),
            group_normal_force_n: fnorm,
            group_tangential_force_n: ft,
            group_sliding_fraction: sliding,
        }
    }
}

/// Energy error fraction above which a run at the default step is repeated
/// at half the step (see [`driving_test`]).
pub const DRIVE_ENERGY_TOLERANCE: f64 = 0.01;

/// Most halvings of the default step (see [`driving_test`]).
pub const MAX_DRIVE_STEP_HALVINGS: u32 = 4;

/// Run the driving test.
///
/// With the default step (`opts.step_s` `None`), a run whose energy audit
/// closes above [`DRIVE_ENERGY_TOLERANCE`] is repeated at half the step, at
/// most [`MAX_DRIVE_STEP_HALVINGS`] times, and the run with the smallest
/// error is returned, its assumptions saying so. Light scale models driven
/// fast (their tyres scrubbing and stick–slipping at full lock, lightly
/// loaded driven wheels hopping) converge only at first order in the step —
/// the friction and damper forces act with the half-step velocity — and the
/// step chosen from the contact stiffness alone can leave a few percent.
pub fn driving_test(t: &Tractor, contacts: &ContactModel, opts: &DriveOptions) -> Result<DriveResult, Rigid3dError> {
    let best = DrivingTest::new(t, contacts, opts)?.run()?;
    if opts.step_s.is_some() || best.energy_error_fraction <= DRIVE_ENERGY_TOLERANCE {
        return Ok(best);
    }
    let (h0, e0) = (best.step_s, best.energy_error_fraction);
    let mut start = opts.clone();
    start.step_s = Some(h0);
    let (mut best, _) = overturn_numerics::halve_until_balanced(
        best,
        &start,
        MAX_DRIVE_STEP_HALVINGS,
        DRIVE_ENERGY_TOLERANCE,
        |o: &DriveOptions| DriveOptions {
            step_s: o.step_s.map(|h| 0.5 * h),
            ..o.clone()
        },
        |o| DrivingTest::new(t, contacts, o)?.run(),
        |r: &DriveResult| r.energy_error_fraction,
    );
    if best.step_s < h0 {
        best.assumptions.push(format!(
            "time step refined from {h0:.3e} s to {:.3e} s: at the step chosen from the contact stiffness the energy audit closed to {:.2} % only",
            best.step_s,
            100.0 * e0
        ));
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_fit_recovers_an_arc() {
        let pts: Vec<[f64; 2]> = (0..50)
            .map(|i| {
                let a = 0.02 * i as f64;
                [3.0 + 2.0 * a.cos(), -1.0 + 2.0 * a.sin()]
            })
            .collect();
        let f = fit_circle(&pts).unwrap();
        // 1e-9: round-off of the normal equations on a 56° arc.
        assert!((f.radius_m - 2.0).abs() < 1e-9, "{f:?}");
        assert!((f.centre_m[0] - 3.0).abs() < 1e-9 && (f.centre_m[1] + 1.0).abs() < 1e-9);
        assert!((f.arc.to_degrees() - 0.98f64.to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn ackermann_outer_wheel_turns_less() {
        let [r, l] = ackermann(0.6, 2.3, 1.85);
        assert!((l - 0.6).abs() < 1e-15 && r < l && r > 0.0);
        // Both wheel axes meet on the rear axle line: L/tan(δ) differ by the track.
        assert!((2.3 / r.tan() - 2.3 / l.tan() - 1.85).abs() < 1e-12);
    }
}
