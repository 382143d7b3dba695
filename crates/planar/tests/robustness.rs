//! Robustness of the handling model on tractors it has never met: random but
//! valid wheeled tractors (rigid and pivoting front axles) through every
//! preset, with and without the statics' tip-over criterion. Every run must
//! end as a result (completed, stopped or tipped over), never as an error:
//! the load-transfer problem near a wheel lift or with tyres at their
//! friction limit once ended runs with "did not converge" (review B1).

use overturn_model::Tractor;
use overturn_planar::{
    simulate, simulate_with_criterion, Axles, Differential, DriveInput, PiecewiseLinear, Preset, PresetOptions,
    Scenario, LOAD_FALLBACK_TOLERANCE,
};
use overturn_stability::tip_over::{critical_limit, StaticsTipOver};

const G: f64 = 9.80665;

/// Deterministic xorshift in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % 1_000_000) as f64 / 1e6
    }
}

fn tractor(r: &mut Rng, pivot: bool) -> Tractor {
    let l = 1.8 + 1.0 * r.next();
    let (m, cx, cz) = (
        1500.0 + 6000.0 * r.next(),
        l * (0.25 + 0.3 * r.next()),
        0.6 + 0.7 * r.next(),
    );
    let (tf, tr, hp) = (1.0 + 0.9 * r.next(), 1.0 + 0.9 * r.next(), 0.4 + 0.4 * r.next());
    let mut s = format!(
        r#"schema = "overturn.tractor.v1"
name = "random"
kind = "wheeled"
[mass]
total_kg = {m}
cog_m = [{cx}, 0.0, {cz}]
[envelope]
length_m = {len}
width_m = {w}
height_m = 2.5
[wheels]
wheelbase_m = {l}
front_track_m = {tf}
rear_track_m = {tr}
front_tyre = {{ radius_m = 0.45, width_m = 0.3 }}
rear_tyre = {{ radius_m = 0.75, width_m = 0.45 }}
max_steer_angle_deg = 55.0
"#,
        len = l + 1.6,
        w = tf.max(tr) + 0.5
    );
    if pivot {
        s += &format!(
            "[front_axle]\npivot_height_m = {hp}\noscillation_limit_deg = 11.0\nmass_kg = {}\ncog_m = [{l}, 0.0, {}]\n",
            0.12 * m,
            0.8 * hp
        );
    }
    Tractor::from_toml_str(&s, "random.toml").expect("the generator makes valid tractors")
}

#[test]
fn random_tractors_and_manoeuvres_end_in_a_result_never_an_error() {
    let mut r = Rng(1);
    let mut ends = std::collections::BTreeMap::new();
    let mut worst_residual = 0.0f64;
    // Braking runs that stopped, and the largest mean deceleration over μ_max·g.
    let (mut stopped, mut worst_braking) = (0, 0.0f64);
    // 66 tractors × 4 presets × 2 tip-over rules, about 15 s in the test
    // profile; tractors 53, 61 and 64 of this sequence have tyres at their
    // friction limit where the load iteration stalls (the last resort).
    for k in 0..66 {
        let t = tractor(&mut r, k % 3 != 0);
        let limit = critical_limit(&t, G).unwrap();
        let statics = StaticsTipOver::new(&t, G).unwrap();
        for p in [Preset::JTurn, Preset::StepSteer, Preset::SteadyCircle, Preset::Braking] {
            let speed = 4.0 + 10.0 * r.next();
            let steer = (15.0 + 20.0 * r.next()) * if r.next() > 0.5 { 1.0 } else { -1.0 };
            let mut s = Scenario::preset(
                p,
                &t,
                &PresetOptions {
                    speed: Some(speed),
                    steer: (p != Preset::Braking).then(|| f64::to_radians(steer)),
                    ..Default::default()
                },
            );
            s.soil.friction = Some(0.6 + 0.8 * r.next());
            if r.next() > 0.5 {
                s.drive.differential = Differential::Locked;
            }
            if p == Preset::JTurn && r.next() > 0.6 {
                s.braking.force = PiecewiseLinear::new(vec![(1.5, 0.0), (2.0, t.mass * G * r.next())]);
                s.braking.axles = if r.next() > 0.5 { Axles::All } else { Axles::Rear };
            }
            if r.next() > 0.7 {
                s.drive.axles = Axles::All;
            }
            if r.next() > 0.8 {
                s.step = 5e-3;
                s.output_interval = 1e-2;
            }
            if !matches!(s.drive.input, DriveInput::WheelSpeed(_)) {
                s.drive.differential = Differential::Open;
            }
            for with_criterion in [false, true] {
                let run = if with_criterion {
                    simulate_with_criterion(&t, &s, &limit, &statics)
                } else {
                    simulate(&t, &s, &limit)
                };
                let run = run.unwrap_or_else(|e| {
                    panic!("tractor {k}, {p:?} at {speed:.2} m/s, steer {steer:.1}°, criterion {with_criterion}: {e}")
                });
                assert!(run.max_load_residual <= LOAD_FALLBACK_TOLERANCE);
                // Every tyre force, resistance and brake included, stays inside the
                // friction circle μN of its wheel, and the loads sum to the weight on
                // level ground: no stop can average more than μ_max·g (the mean
                // deceleration v₀/t bounds from below the mean of |dV/dt| over the stop).
                if let Some((a, t)) = run
                    .summary
                    .braking
                    .as_ref()
                    .and_then(|b| Some((b.mean_deceleration()?, b.time?)))
                {
                    let mu = run.friction.iter().copied().fold(0.0, f64::max);
                    // Tolerance: the stop is found within a step of the output, so t may be short by about a step.
                    assert!(
                        a <= mu * G * (1.0 + 2.0 * s.step / t),
                        "tractor {k}, {p:?}: mean deceleration {a:.3} m/s² over a stop of {t:.3} s exceeds μ_max·g = {:.3}",
                        mu * G
                    );
                    stopped += 1;
                    worst_braking = worst_braking.max(a / (mu * G));
                }
                worst_residual = worst_residual.max(run.max_load_residual);
                *ends.entry(format!("{:?}", run.end)).or_insert(0) += 1;
            }
        }
    }
    println!(
        "ends: {ends:?}; worst accepted load residual {worst_residual:.1e} of the weight; \
         {stopped} stops, the largest mean deceleration {worst_braking:.3} of μ_max·g"
    );
    // Enough stops for the friction bound to mean something.
    assert!(stopped > 20, "{stopped} stops");
    // The set must exercise tip-overs and completed runs both, or it tests little.
    assert!(ends.get("TipOver").copied().unwrap_or(0) > 10, "{ends:?}");
    assert!(ends.get("Completed").copied().unwrap_or(0) > 10, "{ends:?}");
}

/// A brake pulse in a turn (high grip, every wheel braked for 0.1 s after
/// 2 s of turning, the drive off): a grid step whose stage lands where the
/// load transfer has no solution is taken in parts, so the run ends in a
/// result. Each of these runs ended with "the load-transfer iteration did
/// not converge" before (at 2.0074 s, 2.0365 s and 2.1601 s), and now ends
/// as with fixed steps of 0.5 ms. Not every step size rescues such a run:
/// the FIAT 666DT's pulse at 0.1 ms still fails at 2.160114 s, where the
/// load transfer has no quasi-static solution at all and the longer parts
/// carry the run over that instant (docs/validation.md §9, "Limits").
#[test]
fn a_brake_pulse_whose_stage_finds_no_loads_is_taken_in_parts() {
    let pulse = |speed: f64, steer: f64, force: f64, step: f64| {
        let mut s = Scenario::from_toml_str(
            &format!(
                "schema = \"overturn.handling-scenario.v1\"\nname = \"brake pulse in a turn\"\n\
                 duration_s = 4.0\ninitial_speed_m_s = {speed}\nstep_control = \"fixed\"\n\
                 [soil]\npreset = \"high_grip\"\n\
                 [steering]\nangle_deg = [[0.0, 0.0], [0.5, 0.0], [1.0, {steer}]]\n\
                 [drive]\nwheel_speed_m_s = [[0.0, {speed}], [2.0, {speed}], [2.0, 0.0]]\n\
                 [braking]\nforce_n = [[0.0, 0.0], [2.0, 0.0], [2.05, {force}], [2.15, {force}], [2.2, 0.0]]\n\
                 axles = \"all\"\n"
            ),
            "pulse.toml",
        )
        .unwrap();
        s.step = step;
        s
    };
    for (name, speed, steer, force, step) in [
        ("rigid_box.toml", 6.0, 10.0, 50_000.0, 2.5e-4),
        ("reference_4wd.toml", 5.0, 30.0, 50_000.0, 1e-3),
        ("fiat_666dt.toml", 6.0, 20.0, 50_000.0, 2.5e-4),
    ] {
        let t = overturn_testkit::example_tractor(name);
        let limit = critical_limit(&t, G).unwrap();
        let statics = StaticsTipOver::new(&t, G).unwrap();
        let s = pulse(speed, steer, force, step);
        let run = simulate_with_criterion(&t, &s, &limit, &statics)
            .unwrap_or_else(|e| panic!("{name}, {speed} m/s into {steer}°, {force} N at {step} s: {e}"));
        assert!(run.split_steps >= 1, "{name}: no step was split");
        // The same end as with fixed steps of 0.5 ms.
        let other = simulate_with_criterion(&t, &pulse(speed, steer, force, 5e-4), &limit, &statics).unwrap();
        assert_eq!(run.end, other.end, "{name}");
    }
}
