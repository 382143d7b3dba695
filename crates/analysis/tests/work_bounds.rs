//! Every simulation ends within the work its inputs declare: tractors drawn
//! across the plausible ranges (docs/files.md: 1:1 to 1:50, heavier and
//! lighter, higher and lower CoGs) through the tilt table, the roll-plane
//! impact and the handling model, each checked against the bound that follows
//! from its options. Work is counted in steps and memory in recorded samples
//! (a few hundred bytes each), so the bounds hold on any machine; none of
//! these runs can grow without limit or take hours.

use overturn_analysis::{handling, impact, tilt, Analysis};
use overturn_model::Tractor;
use proptest::prelude::*;

/// A reference-4WD or tracked-miniature file with its mass and CoG height
/// changed, built at scale 1:`n`.
fn tractor(tracked: bool, mass: f64, cog_height: f64, n: f64) -> Result<Tractor, overturn_model::ModelError> {
    let (name, from_mass, from_cog) = if tracked {
        ("tracked_miniature_1to11.toml", "total_kg = 6.0", None)
    } else {
        (
            "reference_4wd.toml",
            "total_kg = 4720.0",
            Some("cog_m = [0.98, 0.0, 0.95]"),
        )
    };
    let mut text = overturn_testkit::example_text(name);
    text = text.replacen(from_mass, &format!("total_kg = {mass}"), 1);
    if let Some(c) = from_cog {
        text = text.replacen(c, &format!("cog_m = [0.98, 0.0, {cog_height}]"), 1);
    }
    let t = Tractor::from_toml_str(&text, name)?;
    Ok(if n > 1.0 { t.scaled(n) } else { t })
}

fn table(text: &str) -> toml::Table {
    toml::from_str(text).unwrap()
}

/// The tilt table: at most `max_angle/increment + max_angle/coarse`
/// increments per side, each settling for at most `max_settle_s`; the steps
/// follow from the simulated time and the step, the samples from the increments.
fn tilt_within_bounds(t: &Tractor) {
    let options: tilt::Options = overturn_analysis::options_from_table(
        Analysis::Tilt,
        &table("side = \"right\"\ncoarse_deg = 2.0\nincrement_deg = 0.1"),
    )
    .unwrap();
    let run = tilt::run(t, &options).unwrap_or_else(|e| panic!("tilt of {}: {e}", t.name));
    let r = &run.result;
    let increments = 75.0 / 0.1 + 75.0 / 2.0;
    for side in &r.sides {
        // 1 %: the settling check's rounding of the last step of each increment.
        assert!(
            side.simulated_s <= increments * r.options.max_settle_s,
            "{} s",
            side.simulated_s
        );
        assert!(
            side.steps as f64 <= side.simulated_s / r.step_s * 1.01 + increments,
            "{} steps for {} s at {} s",
            side.steps,
            side.simulated_s,
            r.step_s
        );
        assert!(
            side.samples.len() as f64 <= increments + 2.0,
            "{} samples",
            side.samples.len()
        );
    }
}

/// The roll-plane impact: steps at most the duration over the shorter step,
/// samples at most the duration over the output interval.
fn impact_within_bounds(t: &Tractor) {
    let options: impact::Options =
        overturn_analysis::options_from_table(Analysis::Impact, &table("duration_s = 4.0")).unwrap();
    let run = impact::run(t, &options, None).unwrap_or_else(|e| panic!("impact of {}: {e}", t.name));
    let s = &run.scenario.settings;
    let step = s.step_before_impact.min(s.step_after_impact);
    assert!(
        run.run.steps as f64 <= s.duration / step + 2.0,
        "{} steps",
        run.run.steps
    );
    let interval = s.output_interval.unwrap_or(f64::INFINITY);
    assert!(
        run.run.samples.len() as f64 <= s.duration / interval + 3.0,
        "{} samples",
        run.run.samples.len()
    );
}

/// The handling model: nominal steps at most the duration over the step plus
/// one per input breakpoint and event, shortened steps within the model's
/// bound, samples at most one per output interval and event.
fn handling_within_bounds(t: &Tractor) {
    let options: handling::Options =
        overturn_analysis::options_from_table(Analysis::Handling, &table("scenario = \"j-turn\"\nduration_s = 3.0"))
            .unwrap();
    let run = handling::run(t, &options, None).unwrap_or_else(|e| panic!("handling of {}: {e}", t.name));
    let h = &run.run;
    let events = h.events.len() as f64;
    assert!(
        // A split step (a failed load solve, taken in parts) adds up to
        // seven: its six halvings and the rest of the grid step.
        (h.steps - h.shortened_steps).saturating_sub(7 * h.split_steps) as f64 <= 3.0 / h.step + 20.0 + 2.0 * events,
        "{} steps, {} shortened, {} split",
        h.steps,
        h.shortened_steps,
        h.split_steps
    );
    assert!(h.steps as f64 <= 1e7);
    assert!(
        h.samples.len() as f64 <= 3.0 / 0.01 + events + 3.0,
        "{} samples",
        h.samples.len()
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_simulation_ends_within_its_declared_work(
        tracked in any::<bool>(),
        mass_factor in 0.6f64..1.6,
        cog_factor in 0.8f64..1.2,
        log_scale in 0.0f64..3.9,
    ) {
        let (mass, cog) = if tracked { (6.0 * mass_factor, 0.0) } else { (4720.0 * mass_factor, 0.95 * cog_factor) };
        let t = tractor(tracked, mass, cog, log_scale.exp()).expect("a tractor inside the plausible ranges");
        tilt_within_bounds(&t);
        impact_within_bounds(&t);
        if !tracked {
            handling_within_bounds(&t);
        }
    }
}
