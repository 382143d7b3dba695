//! Validation of the roll-plane impact model against closed-form results
//! (docs/methods.md §10 checks): a rigid body tipping about a fixed edge, a point mass
//! dropped on an elastic–plastic contact, the plastic impulse against the
//! momentum formula, and the energy balance and step convergence of the
//! example scenarios.

use nalgebra::Vector2;
use overturn_model::rollplane::{ForceDeflectionSpec, PointKind};
use overturn_model::{Side, STANDARD_GRAVITY};
use overturn_rollplane::impulse::impulse_at;
use overturn_rollplane::{
    point_velocity, simulate, Characteristic, ContactPointModel, DeformableSoil, ImpactScenario, InitialState,
    RollPlaneModel, SimulationSettings, StepControl, TerrainProfile, TyreSideForce,
};

use overturn_testkit::example_tractor as tractor;

fn scenario(file: &str) -> ImpactScenario {
    let name = format!("impact_{file}.toml");
    ImpactScenario::from_toml_str(&overturn_testkit::example_text(&name), &name).expect("example scenario is valid")
}

fn point(
    name: &str,
    kind: PointKind,
    base: Vector2<f64>,
    lateral: &ForceDeflectionSpec,
    vertical: &ForceDeflectionSpec,
) -> ContactPointModel {
    let sign = |c: f64| if c > 0.0 { -1.0 } else { 1.0 };
    ContactPointModel {
        name: name.into(),
        kind,
        base,
        lateral: Characteristic::new(lateral),
        lateral_sign: sign(base.x),
        vertical: Characteristic::new(vertical),
        vertical_sign: sign(base.y),
    }
}

fn body(mass: f64, inertia: f64, points: Vec<ContactPointModel>) -> RollPlaneModel {
    RollPlaneModel {
        name: "test body".into(),
        mass,
        roll_inertia: inertia,
        inertia_estimated: false,
        inertia_source: "given".into(),
        cog_height: 1.0,
        side: Side::Right,
        points,
        tyre: TyreSideForce {
            cornering_stiffness: 5.0,
            relaxation_length: 0.5,
        },
        defaults: Vec::new(),
    }
}

fn level(soil: DeformableSoil) -> TerrainProfile {
    TerrainProfile::profile(
        "level",
        vec![Vector2::new(-20.0, 0.0), Vector2::new(20.0, 0.0)],
        vec![soil],
        &[0],
    )
    .expect("valid profile")
}

/// A rigid body tipping about a fixed edge follows
/// `ω² = ω₀² + 2 m g r (cos φ₀ − cos φ) / (I_G + m r²)`, φ the angle of the
/// pivot–CoG line from the vertical.
#[test]
fn rigid_tipping_about_a_fixed_edge_matches_the_closed_form() {
    let (m, i_g) = (1000.0, 400.0);
    // Pivot 0.6 m to the rolling side and 0.8 m below the CoG: r = 1 m.
    let pivot = Vector2::new(0.6, -0.8);
    let r = pivot.norm();
    let model = body(
        m,
        i_g,
        vec![point(
            "edge",
            PointKind::Structure,
            pivot,
            &ForceDeflectionSpec::rigid(),
            &ForceDeflectionSpec::rigid(),
        )],
    );
    // A stiff elastic ground (1e9 N/m: 10 µm under the weight) and friction
    // up to 3 that reaches its limit at 5 mm/s (the pivot creeps under 0.3 mm).
    let soil = DeformableSoil {
        name: "stiff".into(),
        normal: ForceDeflectionSpec::elastic(1e9, 0.0),
        friction: 3.0,
        tyre_friction: 3.0,
        full_slip_velocity: 0.005,
    };
    // Friction as a damper: 1.5·3·F_n/0.005 m/s, about 9 MN·s/m at the start,
    // times the 10 µs step is a third of the 285 kg effective mass: stable.
    let terrain = level(soil);
    let phi0 = 2f64.to_radians();
    let omega0 = 0.5;
    // CoG vertically above the pivot rotated by φ0 towards +X.
    let theta0 = pivot.x.atan2(-pivot.y) + phi0;
    let (ea, eb) = overturn_rollplane::body_axes(theta0);
    // The pivot sunk by the static deflection under the weight.
    let p0 = Vector2::new(0.0, -m * STANDARD_GRAVITY / 1e9);
    let cog = p0 - ea * pivot.x - eb * pivot.y;
    let rg = cog - p0;
    let initial = InitialState {
        position: cog,
        roll: theta0,
        velocity: Vector2::new(omega0 * rg.y, -omega0 * rg.x),
        roll_rate: omega0,
        forward_speed: 0.0,
    };
    let settings = SimulationSettings {
        step_before_impact: 1e-5,
        step_after_impact: 1e-5,
        duration: 0.8,
        output_interval: Some(0.01),
        ..SimulationSettings::seed()
    };
    let run = simulate(&model, &terrain, &initial, &settings).expect("run");
    let i_p = i_g + m * r * r;
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for s in &run.samples {
        let g = Vector2::new(s.position[0], s.position[1]);
        let d = g - p0;
        let phi = d.x.atan2(d.y);
        // Up to 55°, where the pivot still carries load and needs less friction than 3.
        if !(phi0..55f64.to_radians()).contains(&phi) {
            continue;
        }
        let omega = (omega0 * omega0 + 2.0 * m * STANDARD_GRAVITY * r * (phi0.cos() - phi.cos()) / i_p).sqrt();
        let e = (s.roll_rate - omega).abs() / omega;
        worst = worst.max(e);
        checked += 1;
    }
    assert!(checked > 30, "only {checked} samples in range");
    // 0.1 %: the pivot deflects 10 µm and creeps under 0.3 mm in 1 m of arm.
    assert!(worst < 1e-3, "worst relative error of the roll rate {worst:.2e}");
}

/// A point mass dropped on an elastic–plastic contact: at the deepest point
/// the loading curve has taken the kinetic energy plus the work of gravity;
/// after rebound the absorbed energy is the loading work less the elastic
/// energy returned along the recovery line.
#[test]
fn point_mass_drop_on_an_elastic_plastic_contact() {
    let m = 500.0;
    // Elastic 200 kN/m to 10 kN, then plastic 20 kN/m; recovery 400 kN/m; no damping.
    let mut spec = ForceDeflectionSpec::elastic_plastic(0.05, 10_000.0, 0.55, 20_000.0, 0.0);
    spec.recovery_stiffness = 400_000.0;
    let model = body(
        m,
        50.0,
        vec![point(
            "mass",
            PointKind::Structure,
            Vector2::new(0.0, -1e-9),
            &ForceDeflectionSpec::rigid(),
            &spec,
        )],
    );
    let soil = DeformableSoil {
        name: "rigid".into(),
        normal: ForceDeflectionSpec::rigid(),
        friction: 0.5,
        tyre_friction: 0.5,
        full_slip_velocity: 0.2,
    };
    let terrain = level(soil);
    let v0 = 6.0;
    let initial = InitialState {
        position: Vector2::new(0.0, 0.3),
        roll: 0.0,
        velocity: Vector2::new(0.0, -v0),
        roll_rate: 0.0,
        forward_speed: 0.0,
    };
    let settings = SimulationSettings {
        step_before_impact: 1e-5,
        step_after_impact: 1e-5,
        duration: 0.5,
        ..SimulationSettings::seed()
    };
    let run = simulate(&model, &terrain, &initial, &settings).expect("run");
    let g = STANDARD_GRAVITY;
    // Kinetic energy at contact after falling 0.3 m.
    let ek = 0.5 * m * v0 * v0 + m * g * 0.3;
    // Deepest compression d: E_load(d) = ek + m g d, solved by bisection.
    let (mut lo, mut hi) = (0.0, 2.0);
    for _ in 0..200 {
        let d = 0.5 * (lo + hi);
        if spec.loading_energy(d) < ek + m * g * d {
            lo = d;
        } else {
            hi = d;
        }
    }
    let d_max = 0.5 * (lo + hi);
    let p_max = spec.loading_force(d_max);
    let absorbed = spec.loading_energy(d_max) - p_max * p_max / (2.0 * spec.recovery_stiffness);
    let pr = &run.points[0];
    // 1e-6 relative: AB2 is exact in free flight (constant acceleration) and
    // O(h²) on the straight lines at 10 µs steps; the work quadrature is
    // trapezoidal on lines that are linear in the deflection.
    assert!(
        (pr.peak_vertical_deflection - d_max).abs() < 1e-6 * d_max,
        "peak deflection {} against {d_max}",
        pr.peak_vertical_deflection
    );
    assert!(
        (pr.permanent_set[1] - (d_max - p_max / spec.recovery_stiffness)).abs() < 1e-6 * d_max,
        "permanent set {}",
        pr.permanent_set[1]
    );
    // The mass has left the ground by 0.5 s (it rebounds and flies): the work is final.
    assert!(run.samples.last().is_some_and(|s| s.point_force[0][1] == 0.0));
    assert!(
        (pr.energy_vertical - absorbed).abs() < 1e-6 * absorbed,
        "absorbed {} against {absorbed}",
        pr.energy_vertical
    );
    assert!(
        run.outcome.energy.error_fraction.is_some_and(|e| e < 1e-6),
        "{:?}",
        run.outcome.energy
    );
}

/// The plastic impulse about the struck point conserves the angular momentum
/// about it, and the body then rotates about it: checked on every sticking
/// impact of a bank fall, and for the restitution against the normal velocity.
#[test]
fn impulse_model_velocities_match_the_momentum_formula() {
    let t = tractor("reference_4wd.toml");
    let s = scenario("bank_3m");
    let model = RollPlaneModel::from_tractor(&t, s.side);
    let run = s.run_impulse(&model).expect("run");
    let (m, i) = (model.mass, model.roll_inertia);
    let mut checked = 0;
    for imp in run.impacts.iter().filter(|k| k.sticking && k.energy > 1.0) {
        let p = -Vector2::new(imp.offset[0], imp.offset[1]); // CoG relative to the struck point
        let v = Vector2::new(imp.before.0[0], imp.before.0[1]);
        let h = i * imp.before.1 + m * (p.y * v.x - p.x * v.y);
        let omega = h / (i + m * p.norm_squared());
        let v_after = Vector2::new(omega * p.y, -omega * p.x);
        // 1e-9 relative: round-off of the 2×2 solve.
        let scale = omega.abs().max(1e-3);
        assert!(
            (imp.after.1 - omega).abs() < 1e-9 * scale,
            "ω⁺ {} against {omega}",
            imp.after.1
        );
        let va = Vector2::new(imp.after.0[0], imp.after.0[1]);
        assert!(
            (va - v_after).norm() < 1e-9 * v_after.norm().max(1e-3),
            "v⁺ {va:?} against {v_after:?}"
        );
        checked += 1;
    }
    assert!(checked >= 2, "only {checked} sticking impacts");
    // Restitution: the normal velocity of the point reverses with factor e.
    let r = Vector2::new(0.7, -0.9);
    let (n, tg) = (Vector2::new(0.0, 1.0), Vector2::new(1.0, 0.0));
    let v = Vector2::new(0.8, -3.0);
    for e in [0.0, 0.3, 1.0] {
        let (v2, w2, _) = impulse_at(m, i, &v, 1.1, &r, &n, &tg, e, 10.0);
        let before = point_velocity(&v, 1.1, &r).dot(&n);
        let after = point_velocity(&v2, w2, &r).dot(&n);
        assert!(
            (after + e * before).abs() < 1e-12,
            "e = {e}: {after} against {}",
            -e * before
        );
    }
}

/// docs/methods.md §10: energy balance error below 1 % of the energy dissipated, in
/// every example scenario, for both models and both example tractors.
#[test]
fn energy_balance_of_the_example_scenarios() {
    for file in ["bank_3m", "bank_2m_vertical", "hillside_rolls"] {
        let s = scenario(file);
        for name in ["reference_4wd.toml", "narrow_track_4wd.toml"] {
            let model = RollPlaneModel::from_tractor(&tractor(name), s.side);
            let run = s.run(&model).expect("run");
            let e = run.outcome.energy.error_fraction.expect("energy absorbed");
            assert!(e < 0.01, "{file}, {name}: energy balance error {e:.2e}");
            let imp = s.run_impulse(&model).expect("impulse run");
            let e = imp.outcome.energy.error_fraction.expect("energy absorbed");
            // 1e-3, tighter than the 1 %: the impacts are exact, RK4
            // and the bisection of contact instants leave about 1e-4, and the
            // projection of the contact point back onto the ground is booked
            // as the ground's work (unbooked it left up to 1.3e-3 here and
            // 20 % on bodies settling by thousands of impacts).
            assert!(e < 1e-3, "{file}, {name}, impulse model: energy balance error {e:.2e}");
        }
    }
}

/// docs/methods.md §10: halving both steps changes the ROPS energy by less than 1 %.
#[test]
fn halving_the_steps_changes_the_rops_energy_by_less_than_one_percent() {
    for file in ["bank_3m", "bank_2m_vertical", "hillside_rolls"] {
        let mut s = scenario(file);
        let model = RollPlaneModel::from_tractor(&tractor("reference_4wd.toml"), s.side);
        let coarse = s.run(&model).expect("run");
        s.settings = s.settings.refined(2.0);
        let fine = s.run(&model).expect("run");
        assert!(coarse.rops_energy > 1000.0, "{file}: the ROPS must be loaded");
        let change = (fine.rops_energy - coarse.rops_energy).abs() / coarse.rops_energy;
        assert!(
            change < 0.01,
            "{file}: ROPS energy {} → {} ({:.2} %)",
            coarse.rops_energy,
            fine.rops_energy,
            100.0 * change
        );
        assert_eq!(coarse.outcome.half_rolls, fine.outcome.half_rolls, "{file}: half-rolls");
    }
}

/// Rolling to the left with the mirrored tractor is the same overturn: at
/// fixed steps to round-off; under the adaptive step control to the control's
/// tolerance.
#[test]
fn mirrored_tractor_rolling_left_is_the_same_overturn() {
    let t = tractor("narrow_track_4wd.toml");
    for control in [StepControl::Fixed, StepControl::adaptive()] {
        let mut s = scenario("bank_3m");
        s.settings.step_control = control;
        let right = s.run(&RollPlaneModel::from_tractor(&t, Side::Right)).expect("run");
        s.side = Side::Left;
        let left = s
            .run(&RollPlaneModel::from_tractor(&t.mirrored(), Side::Left))
            .expect("run");
        // 1e-9 relative: the points are summed in another order (round-off only).
        assert!((right.rops_energy - left.rops_energy).abs() < 1e-9 * right.rops_energy);
        assert_eq!(right.outcome.half_rolls, left.outcome.half_rolls);
        // Fixed steps: 1e-9 m, round-off. Adaptive: the round-off can put a
        // step on either side of one of the control's thresholds, after
        // which the two runs take other steps (5985 against 5975 here) and
        // differ by the local error the control allows; at rest the final
        // position moves by up to the rest speed times a step: 1 mm.
        let tol = if control == StepControl::Fixed { 1e-9 } else { 1e-3 };
        for k in 0..2 {
            let d = (right.final_position[k] - left.final_position[k]).abs();
            assert!(d < tol, "{control:?}: final position differs by {d:.2e} m");
        }
    }
}

/// The hillside example on a profile of 16,000 points (5 mm apart, a gentle
/// random walk of up to ±0.5 mm per point, within ±5 cm, on the example's
/// geometry) runs to its end with both models; the terrain lookup is a binary
/// search, so the run costs about what the four-point hillside costs (it took
/// over 40 s when every lookup scanned every piece; docs/validation.md §12).
#[test]
fn an_impact_on_a_terrain_of_16000_points_runs_to_its_end() {
    let points: Vec<Vector2<f64>> = overturn_testkit::long_hillside_points()
        .into_iter()
        .map(|[x, z]| Vector2::new(x, z))
        .collect();
    let n = points.len() - 1;
    let terrain = TerrainProfile::profile("long hillside", points, vec![DeformableSoil::firm()], &vec![0; n])
        .expect("valid profile");
    let mut s = scenario("hillside_rolls");
    let example = s
        .run(&RollPlaneModel::from_tractor(&tractor("reference_4wd.toml"), s.side))
        .expect("run");
    s.terrain = overturn_rollplane::TerrainSpec::Profile(terrain);
    let model = RollPlaneModel::from_tractor(&tractor("reference_4wd.toml"), s.side);
    let run = s.run(&model).expect("run on the long profile");
    assert!(run.outcome.end_time > 1.0, "ended at {} s", run.outcome.end_time);
    // The same hillside within ±5 cm: the same number of half-rolls.
    assert_eq!(run.outcome.half_rolls, example.outcome.half_rolls);
    let e = run.outcome.energy.error_fraction.expect("energy absorbed");
    // 1 %: the tolerance of the example scenarios' energy balance (above).
    assert!(e < 0.01, "energy balance error {e:.2e}");
    // The plastic-impulse model meets every 5 mm bump as an impact and stops
    // on the hillside; it too runs to its end.
    let imp = s.run_impulse(&model).expect("impulse run on the long profile");
    assert!(
        imp.outcome.end_time > 1.0,
        "impulse model ended at {} s",
        imp.outcome.end_time
    );
}

/// docs/validation.md §10: the adaptive step control (the default) against
/// Chisholm's fixed steps on the example scenarios whose ROPS energy
/// converges at those steps (halving them moves it by less than 0.1 %): the
/// same outcome, the ROPS energy within 0.5 % (the speed targets' tolerance,
/// docs/validation.md §7), the energy balance below 0.1 % (where the fixed
/// steps have it), in fewer steps.
#[test]
fn adaptive_steps_keep_the_fixed_steps_answers() {
    for file in ["bank_3m", "bank_2m_vertical"] {
        for name in ["reference_4wd.toml", "narrow_track_4wd.toml"] {
            let s = scenario(file);
            assert_eq!(s.settings.step_control, StepControl::adaptive(), "the default");
            let model = RollPlaneModel::from_tractor(&tractor(name), s.side);
            let adaptive = s.run(&model).expect("run");
            let mut f = s.clone();
            f.settings.step_control = StepControl::Fixed;
            let fixed = f.run(&model).expect("run");
            let change = (adaptive.rops_energy - fixed.rops_energy).abs() / fixed.rops_energy;
            assert!(
                change < 5e-3,
                "{file}, {name}: ROPS energy {} (fixed) against {} ({:.3} %)",
                fixed.rops_energy,
                adaptive.rops_energy,
                100.0 * change
            );
            assert_eq!(adaptive.outcome.half_rolls, fixed.outcome.half_rolls, "{file}, {name}");
            assert_eq!(adaptive.outcome.end, fixed.outcome.end, "{file}, {name}");
            let e = adaptive.outcome.energy.error_fraction.expect("energy absorbed");
            assert!(e < 1e-3, "{file}, {name}: energy balance error {e:.2e}");
            // In about half the steps (46–56 % on these four; the tipping
            // start's friction holds the step near the fixed one).
            assert!(
                10 * adaptive.steps < 6 * fixed.steps,
                "{file}, {name}: {} steps against {}",
                adaptive.steps,
                fixed.steps
            );
        }
    }
}

/// A Froude-scaled tractor in the Froude-scaled scenario is the full-size
/// run in dimensionless form (docs/methods.md §7): every force, length and
/// time of the model and the scenario scaled, its ROPS energy is the
/// full-size energy ÷ n⁴.
#[test]
fn froude_scaled_bank_fall_is_the_full_size_fall() {
    for file in ["reference_4wd.toml", "fiat_666dt.toml", "narrow_track_4wd.toml"] {
        let t = tractor(file);
        for control in [StepControl::Fixed, StepControl::adaptive()] {
            let mut s = ImpactScenario::bank(3.0, 20f64.to_radians());
            s.settings.step_control = control;
            let model = RollPlaneModel::from_tractor(&t, Side::Right);
            let full = s.run(&model).expect("run");
            let full_impulse = s.run_impulse(&model).expect("run");
            for n in [11.0, 20.0] {
                let m = s.froude_scaled(n).expect("scaled");
                let mini_model = RollPlaneModel::from_tractor(&t.scaled(n), Side::Right);
                let mini = m.run(&mini_model).expect("run");
                let e = mini.rops_energy * n.powi(4);
                // Fixed steps: 1e-4. The runs are the same equations in other
                // units, but their round-off differs and the rest at the end
                // is found some steps apart (the step counts differ by up to
                // 2 %). Adaptive: 0.5 %, the control's own accuracy
                // (docs/validation.md §10), since its tolerances in metres
                // and its step lengths round differently.
                let tol = if control == StepControl::Fixed { 1e-4 } else { 5e-3 };
                let rel = (e - full.rops_energy).abs() / full.rops_energy;
                assert!(
                    rel < tol,
                    "{file} 1:{n} {control:?}: ROPS energy {e:.1} J at full size against {:.1} J ({rel:.2e})",
                    full.rops_energy
                );
                assert_eq!(mini.outcome.half_rolls, full.outcome.half_rolls, "{file} 1:{n}");
                // The CoG's resting place, at full size: within 5 mm.
                for k in 0..2 {
                    let d = (mini.final_position[k] * n - full.final_position[k]).abs();
                    assert!(
                        d < 5e-3,
                        "{file} 1:{n} {control:?}: final position {k} differs by {d:.2e} m"
                    );
                }
                if control == StepControl::Fixed {
                    // The impulse model: 1e-6, round-off (its impacts are
                    // located to 1 µm and 1 nm at either scale).
                    let imp = m.run_impulse(&mini_model).expect("run");
                    let ei = imp.rops_energy * n.powi(4);
                    let rel = (ei - full_impulse.rops_energy).abs() / full_impulse.rops_energy;
                    assert!(
                        rel < 1e-6,
                        "{file} 1:{n}: impulse model {ei:.1} J against {:.1} J",
                        full_impulse.rops_energy
                    );
                    assert_eq!(imp.outcome.half_rolls, full_impulse.outcome.half_rolls);
                }
            }
        }
    }
}
