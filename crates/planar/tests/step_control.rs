//! The step control (docs/methods.md §9): the fixed steps reproduce the
//! former fixed-step integration bit for bit, and the adaptive default stays
//! as close to a fine fixed-step reference as the former default did.

use overturn_model::Tractor;
use overturn_planar::{simulate, HandlingRun, OverturnLimit, Preset, PresetOptions, Scenario, StepControl};
use overturn_testkit::{example_text, example_tractor};

fn file(name: &str) -> Scenario {
    Scenario::from_toml_str(&example_text(name), name).unwrap()
}

fn run(t: &Tractor, s: &Scenario) -> HandlingRun {
    let limit = OverturnLimit::support_axis(t, s.gravity).unwrap();
    simulate(t, s, &limit).unwrap()
}

/// FNV-1a of the run's outputs as `Debug` prints them (every `f64` in its
/// shortest round-trip form, so equal prints are equal bits).
fn fingerprint(r: &HandlingRun) -> u64 {
    let text = format!(
        "{:?}{:?}{:?}{:?}{:?}{}{}{}",
        r.samples, r.events, r.end, r.end_time, r.summary, r.steps, r.shortened_steps, r.evaluations
    );
    text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

fn cases() -> Vec<(&'static str, Tractor, Scenario)> {
    let reference = example_tractor("reference_4wd.toml");
    let fiat = example_tractor("fiat_666dt.toml");
    let preset = |p: Preset, t: &Tractor| Scenario::preset(p, t, &PresetOptions::default());
    vec![
        ("braking_fiat", fiat.clone(), preset(Preset::Braking, &fiat)),
        ("step_steer", reference.clone(), preset(Preset::StepSteer, &reference)),
        ("j_turn_file", reference.clone(), file("handling_j_turn.toml")),
        ("braking_in_turn_fiat", fiat, file("handling_braking_in_turn.toml")),
    ]
}

#[test]
fn fixed_steps_reproduce_the_former_integration_bit_for_bit() {
    // The outputs of the fixed-step integration before the adaptive control
    // came (the same runs at main 78eac6c): every sample, event and summary
    // number to the bit.
    let before = [
        ("braking_fiat", 0xacd1_2436_5ab3_21ea_u64),
        ("step_steer", 0xdb2f_1f21_ad19_1c0c),
        ("j_turn_file", 0x2277_647f_74cb_e002),
        ("braking_in_turn_fiat", 0x109b_c8ad_8d42_d8b7),
    ];
    for ((name, t, mut s), (name_before, print)) in cases().into_iter().zip(before) {
        assert_eq!(name, name_before);
        s.step_control = StepControl::Fixed;
        let r = run(&t, &s);
        assert_eq!(r.rejected_steps, 0);
        assert_eq!(fingerprint(&r), print, "{name}: {:#018x}", fingerprint(&r));
    }
}

/// The summary numbers of a run with their units (`what`, value, unit).
fn numbers(r: &HandlingRun) -> Vec<(String, f64, f64)> {
    let g = 9.80665;
    let m = &r.summary;
    let mut out = vec![
        ("max |a_y|".to_string(), m.max_lateral_acceleration, g),
        ("min margin".into(), m.min_overturn_margin, 1.0),
        ("max speed".into(), m.max_speed, 1.0),
        ("final speed".into(), m.final_speed, 1.0),
        ("distance".into(), m.distance, 1.0),
        ("max |r|".into(), m.max_yaw_rate, 1.0),
        ("max sideslip".into(), m.max_sideslip, 1.0),
        ("end time".into(), r.end_time, 1.0),
    ];
    if let Some(b) = &m.braking {
        out.push(("braking start".into(), b.start, 1.0));
        out.extend(b.distance.map(|d| ("braking distance".into(), d, 1.0)));
        out.extend(b.time.map(|d| ("braking time".into(), d, 1.0)));
    }
    for (i, e) in r.events.iter().enumerate() {
        out.push((format!("event {i} time"), e.time, 1.0));
        out.push((format!("event {i} a_y"), e.lateral_acceleration, g));
    }
    out
}

#[test]
fn adaptive_steps_are_as_close_to_a_fine_reference_as_one_millisecond_fixed_steps() {
    for (name, t, s) in cases() {
        let new = run(&t, &s);
        let mut fixed = s.clone();
        fixed.step_control = StepControl::Fixed;
        let old = run(&t, &fixed);
        fixed.step = 2.5e-4;
        let reference = run(&t, &fixed);
        let kinds = |r: &HandlingRun| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
        assert_eq!(kinds(&new), kinds(&reference), "{name}: events");
        assert_eq!(new.end, reference.end, "{name}");
        println!(
            "{name}: {} evaluations against {} at 1 ms",
            new.evaluations, old.evaluations
        );
        assert!(
            new.evaluations * 3 < old.evaluations * 2,
            "{name}: {} evaluations against {} at 1 ms",
            new.evaluations,
            old.evaluations
        );
        let (n, o, f) = (numbers(&new), numbers(&old), numbers(&reference));
        for ((what, x, unit), ((_, y, _), (_, z, _))) in n.iter().zip(o.iter().zip(&f)) {
            let (d_new, d_old) = ((x - z).abs(), (y - z).abs());
            // docs/validation.md §9's accuracy criterion: at least as close to
            // the 0.25 ms reference as 1 ms fixed steps, up to 1e-9 of the
            // number (or of its unit below one unit: round-off and the load
            // iteration's tolerance where both have converged).
            let slack = 1e-9 * z.abs().max(*unit);
            println!("{name} {what}: reference {z:.12}, 1 ms {d_old:.2e}, adaptive {d_new:.2e}");
            assert!(
                d_new <= d_old + slack,
                "{name} {what}: reference {z}, 1 ms {y} ({d_old:.2e}), adaptive {x} ({d_new:.2e})"
            );
        }
    }
}

/// A brake pulse in a turn at the edge of grip: the verdict (completed or
/// tipped over) hangs on the load solve near its limits, where the outcome
/// depends on where the solve starts. The adaptive steps take a step that
/// fails or gives way from extrapolated loads again from the loads the fixed
/// steps start from, so they end as a finer fixed-step run does.
#[test]
fn a_brake_pulse_in_a_turn_ends_as_the_fine_fixed_steps_do() {
    let pulse = |speed: f64, steer: f64, force: f64| {
        Scenario::from_toml_str(
            &format!(
                "schema = \"overturn.handling-scenario.v1\"\nname = \"brake pulse in a turn\"\n\
                 duration_s = 4.0\ninitial_speed_m_s = {speed}\n[soil]\npreset = \"high_grip\"\n\
                 [steering]\nangle_deg = [[0.0, 0.0], [0.5, 0.0], [1.0, {steer}]]\n\
                 [drive]\nwheel_speed_m_s = [[0.0, {speed}], [2.0, {speed}], [2.0, 0.0]]\n\
                 [braking]\nforce_n = [[0.0, 0.0], [2.0, 0.0], [2.05, {force}], [2.15, {force}], [2.2, 0.0]]\n\
                 axles = \"all\"\n"
            ),
            "pulse.toml",
        )
        .unwrap()
    };
    let with = |mut s: Scenario, step: f64, control: StepControl| {
        s.step = step;
        s.step_control = control;
        s
    };
    let adaptive = StepControl::adaptive();
    // Reference 4WD, 6 m/s into 25°, 40 kN: it completes the 4 s at 0.25 ms
    // with fixed steps; the adaptive steps at 0.25 ms tipped it over
    // (lost support at 2.049 s) before the retry.
    let reference = example_tractor("reference_4wd.toml");
    let fine = run(
        &reference,
        &with(pulse(6.0, 25.0, 40_000.0), 2.5e-4, StepControl::Fixed),
    );
    let r = run(&reference, &with(pulse(6.0, 25.0, 40_000.0), 2.5e-4, adaptive));
    assert_eq!(r.end, fine.end);
    // The FIAT 666DT, 8 m/s into 10°, 50 kN: at 0.1 ms fixed steps it
    // completes; the 1 ms fixed steps tip it over (lost support at 2.165 s);
    // the adaptive steps on the 1 ms grid end as the finer steps do.
    let fiat = example_tractor("fiat_666dt.toml");
    let fine = run(&fiat, &with(pulse(8.0, 10.0, 50_000.0), 1e-4, StepControl::Fixed));
    let r = run(&fiat, &with(pulse(8.0, 10.0, 50_000.0), 1e-3, adaptive));
    assert_eq!(r.end, fine.end);
}
