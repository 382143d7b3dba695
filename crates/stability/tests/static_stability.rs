//! Checks of docs/methods.md §3–4: the classical and general methods against each other,
//! against analytic limits, and their invariants (monotonicity, mirror
//! symmetry, scale invariance).

use overturn_model::{Side, Tractor};
use overturn_stability::classical::{self, ClassicalInputs};
use overturn_stability::general::{self, GeneralModel, GeneralOptions, TiltPath};
use overturn_stability::statics::{self, StaticOptions};
use overturn_testkit::{self as tk, assert_close};
use proptest::prelude::*;

fn deg(v: f64) -> f64 {
    v.to_degrees()
}

/// A pivoting-axle tractor whose front body CoG and pivot are above the front
/// axle (x = L): the classical formulas' assumptions hold exactly.
fn classical_case(front_cog_y: f64, cog_y: f64) -> Tractor {
    let text = tk::REFERENCE_4WD
        .replace("cog_m = [0.98, 0.0, 0.95]", &format!("cog_m = [0.98, {cog_y}, 0.95]"))
        .replace(
            "cog_m = [2.30, 0.0, 0.60]",
            &format!("cog_m = [2.30, {front_cog_y}, 0.60]"),
        );
    tk::tractor(&text)
}

#[test]
fn rigid_box_falls_at_atan_half_track_over_height() {
    let t = tk::tractor(tk::RIGID_BOX);
    let expected = (0.8f64 / 0.8).atan();
    for side in Side::BOTH {
        let r = general::lateral(&t, side, &GeneralOptions::default()).unwrap();
        // 1e-9 deg: closed-form ray–polygon exit, round-off only.
        assert_close(deg(r.overturn.unwrap()), deg(expected), 1e-9, "rigid box overturn");
        // Symmetric box: both upslope wheels unload exactly at the overturn.
        assert_close(deg(r.rear_lift.unwrap()), deg(expected), 1e-9, "rigid box rear lift");
        assert_close(deg(r.front_lift.unwrap()), deg(expected), 1e-9, "rigid box front lift");
    }
    let a = statics::analyse(&t, &StaticOptions::default()).unwrap();
    // Longitudinal: atan(x/h) facing uphill, atan((L − x)/h) facing downhill (both 1.0/0.8).
    assert_close(
        deg(a.longitudinal.facing_uphill.unwrap()),
        deg((1.0f64 / 0.8).atan()),
        1e-9,
        "uphill",
    );
    assert_close(
        deg(a.longitudinal.facing_downhill.unwrap()),
        deg((1.0f64 / 0.8).atan()),
        1e-9,
        "downhill",
    );
    // Heading sweep: the critical slope at 0° and 180° is the lateral one.
    assert_close(deg(a.by_heading[0].critical_slope.unwrap()), 45.0, 1e-9, "heading 0");
    assert_close(
        deg(a.by_heading[180].critical_slope.unwrap()),
        45.0,
        1e-9,
        "heading 180",
    );
    assert_eq!(a.by_heading.len(), 360);
}

#[test]
fn rigid_box_diagonal_heading_matches_support_polygon() {
    // At heading β the projected CoG moves along −(sin β, cos β)·h·tan θ; for the
    // box (rectangle 2.0 × 1.6, CoG at its centre) the exit distance is
    // min(1.0/|sin β|, 0.8/|cos β|).
    let t = tk::tractor(tk::RIGID_BOX);
    let m = GeneralModel::new(&t, GeneralOptions::default()).unwrap();
    for beta_deg in [10.0f64, 30.0, 45.0, 60.0, 120.0, 200.0, 300.0] {
        let b = beta_deg.to_radians();
        let dist = (1.0 / b.sin().abs()).min(0.8 / b.cos().abs());
        let expected = (dist / 0.8).atan();
        // 1e-9 deg: analytic exit distance.
        assert_close(
            deg(m.critical_slope(b).unwrap()),
            deg(expected),
            1e-9,
            &format!("heading {beta_deg}"),
        );
    }
}

#[test]
fn classical_and_general_agree_where_assumptions_coincide() {
    // Front CoG and pivot above the front axle, contour heading: the general
    // method's all-wheels-down lift angles are the classical θ_R and θ_F.
    for (fy, gy) in [(0.0, 0.0), (0.05, 0.03), (-0.04, -0.02)] {
        let t = classical_case(fy, gy);
        for side in Side::BOTH {
            let g = general::lateral(&t, side, &GeneralOptions::default()).unwrap();
            let c = classical::lateral(&t, side).unwrap().unwrap();
            // 1e-6 deg (required): both are exact; the general one comes from a 4×4 solve and quadratic roots.
            assert_close(deg(g.all_down_rear_lift.unwrap()), deg(c.rear_lift), 1e-6, "rear lift");
            assert_close(
                deg(g.all_down_front_lift.unwrap()),
                deg(c.front_lift),
                1e-6,
                "front lift",
            );
            assert_close(
                deg(g.rear_lift.unwrap()),
                deg(c.rear_lift),
                1e-6,
                "first lift is the rear one",
            );
        }
    }
}

#[test]
fn general_contact_forces_match_classical_equations() {
    // Yang et al. 2024, eqs 1–2 against the general method's 4×4 statics, at several slopes.
    let t = classical_case(0.03, 0.01);
    let g0 = overturn_model::STANDARD_GRAVITY;
    let m = GeneralModel::new(&t, GeneralOptions::default()).unwrap();
    for side in Side::BOTH {
        let c = ClassicalInputs::of(&t, side).unwrap();
        let beta = if side == Side::Right { 0.0 } else { std::f64::consts::PI };
        let path = TiltPath::slope(beta, 1.5);
        let ev = m.events(&path);
        let labels = m.group_labels();
        let up = if side == Side::Right { "left" } else { "right" };
        let ir = labels.iter().position(|l| *l == format!("rear-{up}")).unwrap();
        let iff = labels.iter().position(|l| *l == format!("front-{up}")).unwrap();
        for theta_deg in [0.0f64, 10.0, 20.0, 30.0, 38.0] {
            let th = theta_deg.to_radians();
            let loads = m.group_loads(&path, &ev, th.tan());
            let w = t.mass * g0;
            let fr = loads[ir] * w * th.cos();
            let ff = loads[iff] * w * th.cos();
            // 1e-8 relative: round-off of the 4×4 solve.
            assert_close(fr, c.rear_force(th, g0), 1e-8 * w, &format!("F_R at {theta_deg}"));
            assert_close(ff, c.front_force(th, g0), 1e-8 * w, &format!("F_F at {theta_deg}"));
        }
    }
}

#[test]
fn pivoting_axle_phases_are_ordered() {
    for text in [tk::REFERENCE_4WD, tk::NARROW_TRACK_4WD] {
        let t = tk::tractor(text);
        for side in Side::BOTH {
            let r = general::lateral(&t, side, &GeneralOptions::default()).unwrap();
            let first = r.first_lift.as_ref().unwrap().angle;
            let stop = r.stop_contact.unwrap();
            let over = r.overturn.unwrap();
            assert!(
                first <= stop + 1e-12 && stop <= over + 1e-12,
                "{side:?}: {first} {stop} {over}"
            );
            // The pivoting axle cannot make the tractor stand beyond its all-down front lift.
            assert!(over <= r.all_down_front_lift.unwrap() + 1e-12);
        }
    }
}

#[test]
fn pivot_with_vanishing_limit_tends_to_rigid() {
    // A stop of 0.001° makes the axle practically rigid: the overturn must approach
    // the rigid support-polygon value (ray exit of the four-wheel trapezoid).
    let t = tk::tractor(&tk::REFERENCE_4WD.replace("oscillation_limit_deg = 10.0", "oscillation_limit_deg = 0.001"));
    let mut rigid = t.clone();
    rigid.front_axle = None;
    for side in Side::BOTH {
        let a = general::lateral(&t, side, &GeneralOptions::default())
            .unwrap()
            .overturn
            .unwrap();
        let b = general::lateral(&rigid, side, &GeneralOptions::default())
            .unwrap()
            .overturn
            .unwrap();
        // 0.01 deg: the residual 0.001° of roll moves the CoG by about h·1.7e-5 rad.
        assert_close(deg(a), deg(b), 0.01, "vanishing stop");
    }
}

#[test]
fn larger_stop_never_raises_overturn_angle() {
    let mut last = f64::INFINITY;
    for lim in [2.0, 5.0, 8.0, 11.0, 14.0] {
        let t = tk::tractor(&tk::NARROW_TRACK_4WD.replace(
            "oscillation_limit_deg = 11.0",
            &format!("oscillation_limit_deg = {lim}"),
        ));
        let o = general::lateral(&t, Side::Right, &GeneralOptions::default())
            .unwrap()
            .overturn
            .unwrap();
        assert!(o <= last + 1e-12, "limit {lim}: {o} > {last}");
        last = o;
    }
}

#[test]
fn tracked_tips_about_outer_shoe_edge() {
    let t = tk::tractor(tk::TRACKED_MINIATURE);
    // Outer shoe edges at ±(0.085 + 0.025) m, CoG y = +1.4 mm, z = 102 mm.
    let right = ((0.11f64 + 0.0014) / 0.102).atan();
    let left = ((0.11f64 - 0.0014) / 0.102).atan();
    let r = general::lateral(&t, Side::Right, &GeneralOptions::default()).unwrap();
    let l = general::lateral(&t, Side::Left, &GeneralOptions::default()).unwrap();
    // 1e-9 deg: closed-form polygon exit.
    assert_close(deg(r.overturn.unwrap()), deg(right), 1e-9, "tracked right");
    assert_close(deg(l.overturn.unwrap()), deg(left), 1e-9, "tracked left");
    // The upslope track unloads before the overturn (the tractor stands on one track).
    assert!(r.first_lift.unwrap().angle < r.overturn.unwrap());
}

#[test]
fn compliance_lowers_the_angles() {
    // Measurements lie 2–4 % below rigid-body predictions (docs/methods.md §4); tyre
    // deflection must lower every angle, by a few percent for these tyres.
    for text in [tk::RIGID_BOX, tk::REFERENCE_4WD, tk::NARROW_TRACK_4WD] {
        let t = tk::tractor(text);
        let rigid = general::lateral(&t, Side::Right, &GeneralOptions::default())
            .unwrap()
            .overturn
            .unwrap();
        let soft = general::lateral(
            &t,
            Side::Right,
            &GeneralOptions {
                compliance: true,
                ..Default::default()
            },
        )
        .unwrap()
        .overturn
        .unwrap();
        let drop = (rigid - soft) / rigid;
        assert!(drop > 0.002 && drop < 0.08, "{}: relative drop {drop}", t.name);
    }
}

#[test]
fn compliance_needs_stiffness() {
    let t = tk::tractor(tk::FIAT_666DT);
    let e = general::lateral(
        &t,
        Side::Right,
        &GeneralOptions {
            compliance: true,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("vertical_stiffness_n_per_m"), "{e}");
}

#[test]
fn mirrored_tractor_swaps_sides_exactly() {
    // Each tractor gets a lateral CoG offset so that the mirror image differs.
    for (text, from, to) in [
        (
            tk::REFERENCE_4WD,
            "cog_m = [0.98, 0.0, 0.95]",
            "cog_m = [0.98, 0.04, 0.95]",
        ),
        (
            tk::TRACKED_MINIATURE,
            "cog_m = [0.1904, 0.0014, 0.102]",
            "cog_m = [0.1904, 0.006, 0.102]",
        ),
        (
            tk::FIAT_666DT,
            "cog_m = [0.77, 0.0, 0.70]",
            "cog_m = [0.77, 0.03, 0.70]",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let t = tk::tractor(&text.replace(from, to));
        assert!(t.cog.y != 0.0);
        let m = t.mirrored();
        let a = statics::analyse(&t, &StaticOptions::default()).unwrap();
        let b = statics::analyse(&m, &StaticOptions::default()).unwrap();
        for (sa, sb) in [(Side::Right, Side::Left), (Side::Left, Side::Right)] {
            let (x, y) = (&a.side(sa).general, &b.side(sb).general);
            // 1e-9 deg: mirror images give the same arithmetic up to round-off.
            assert_close(
                deg(x.overturn.unwrap()),
                deg(y.overturn.unwrap()),
                1e-9,
                "overturn mirrored",
            );
            assert_close(
                deg(x.first_lift.as_ref().unwrap().angle),
                deg(y.first_lift.as_ref().unwrap().angle),
                1e-9,
                "lift mirrored",
            );
        }
        // Heading β mirrors to 180° − β.
        for k in [0usize, 20, 45, 90, 130] {
            let j = (540 - k) % 360;
            let (p, q) = (
                a.by_heading[k].critical_slope.unwrap(),
                b.by_heading[j].critical_slope.unwrap(),
            );
            assert_close(deg(p), deg(q), 1e-9, &format!("heading {k} mirrored"));
        }
    }
}

#[test]
fn scale_model_angles_agree_exactly() {
    // docs/methods.md §7: every static angle of a tractor and its 1/n model agree to 1e-9°.
    for text in [
        tk::REFERENCE_4WD,
        tk::NARROW_TRACK_4WD,
        tk::TRACKED_MINIATURE,
        tk::FIAT_666DT,
    ] {
        let t = tk::tractor(text);
        for n in [11.0, 20.0, 0.5] {
            let s = t.scaled(n);
            let a = statics::analyse(&t, &StaticOptions::default()).unwrap();
            let b = statics::analyse(&s, &StaticOptions::default()).unwrap();
            for side in Side::BOTH {
                let (x, y) = (&a.side(side).general, &b.side(side).general);
                for (p, q) in [
                    (x.overturn, y.overturn),
                    (x.rear_lift, y.rear_lift),
                    (x.front_lift, y.front_lift),
                    (x.stop_contact, y.stop_contact),
                ] {
                    match (p, q) {
                        (Some(p), Some(q)) => assert_close(deg(p), deg(q), 1e-9, &format!("{} 1:{n}", t.name)),
                        (None, None) => {}
                        _ => panic!("one scale has an event the other lacks"),
                    }
                }
            }
            for (p, q) in a.by_heading.iter().zip(&b.by_heading) {
                assert_close(
                    deg(p.critical_slope.unwrap()),
                    deg(q.critical_slope.unwrap()),
                    1e-9,
                    "heading sweep scaled",
                );
            }
        }
    }
}

fn box_with(h: f64, x: f64, y: f64) -> Tractor {
    tk::tractor(&tk::RIGID_BOX.replace("cog_m = [1.0, 0.0, 0.8]", &format!("cog_m = [{x}, {y}, {h}]")))
}

fn pivot_with(h: f64, y: f64) -> Tractor {
    tk::tractor(&tk::REFERENCE_4WD.replace("cog_m = [0.98, 0.0, 0.95]", &format!("cog_m = [0.98, {y}, {h}]")))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Raising the CoG never raises any angle (rigid and pivoting tractors, every heading).
    #[test]
    fn higher_cog_never_raises_angle(h in 0.4f64..1.4, dh in 0.001f64..0.3, x in 0.6f64..1.4, y in -0.2f64..0.2, beta in 0.0f64..std::f64::consts::TAU) {
        let (a, b) = (box_with(h, x, y), box_with(h + dh, x, y));
        let ma = GeneralModel::new(&a, GeneralOptions::default()).unwrap();
        let mb = GeneralModel::new(&b, GeneralOptions::default()).unwrap();
        prop_assert!(mb.critical_slope(beta).unwrap() <= ma.critical_slope(beta).unwrap() + 1e-12);
        let (p, q) = (pivot_with(h.max(0.8), y * 0.5), pivot_with(h.max(0.8) + dh, y * 0.5));
        for side in Side::BOTH {
            let rp = general::lateral(&p, side, &GeneralOptions::default()).unwrap();
            let rq = general::lateral(&q, side, &GeneralOptions::default()).unwrap();
            prop_assert!(rq.overturn.unwrap() <= rp.overturn.unwrap() + 1e-12);
            prop_assert!(rq.first_lift.unwrap().angle <= rp.first_lift.unwrap().angle + 1e-12);
        }
    }

    /// Mirror symmetry for random lateral offsets.
    #[test]
    fn mirror_symmetry(y in -0.3f64..0.3, beta in 0.0f64..std::f64::consts::TAU) {
        let t = pivot_with(0.95, y);
        let m = t.mirrored();
        let a = GeneralModel::new(&t, GeneralOptions::default()).unwrap().critical_slope(beta).unwrap();
        let b = GeneralModel::new(&m, GeneralOptions::default()).unwrap().critical_slope(std::f64::consts::PI - beta).unwrap();
        prop_assert!((a - b).abs() < 1e-10);
    }

    /// Scale invariance for random scales.
    #[test]
    fn scale_invariance(n in 0.05f64..50.0, beta in 0.0f64..std::f64::consts::TAU) {
        let t = pivot_with(0.95, 0.05);
        let a = GeneralModel::new(&t, GeneralOptions::default()).unwrap().critical_slope(beta).unwrap();
        let b = GeneralModel::new(&t.scaled(n), GeneralOptions::default()).unwrap().critical_slope(beta).unwrap();
        prop_assert!((a - b).abs() < 1e-10);
    }
}

/// The rigid-body bound: the CoG over the line through the outer edges of the
/// downhill tyres. On the rigid box (equal tracks and tyres) it is
/// atan((t/2 + w/2)/h) exactly; no general-method overturn of a wheeled
/// example lies beyond it (it is an upper bound: the general method stands the
/// tyres on their centre planes); the reference 4WD's classical falling angle
/// does, which the static report warns about.
#[test]
fn rigid_body_bound_caps_every_overturn() {
    let boxed = tk::tractor(tk::RIGID_BOX);
    let w = boxed.wheels().unwrap();
    let expected = ((0.5 * (w.rear_track + w.rear_tyre.width)) / boxed.cog.z).atan();
    for side in Side::BOTH {
        // 1e-12 rad: the same closed form, round-off only.
        assert_close(
            classical::rigid_body_bound(&boxed, side).unwrap(),
            expected,
            1e-12,
            "box bound",
        );
    }
    for text in [tk::RIGID_BOX, tk::REFERENCE_4WD, tk::NARROW_TRACK_4WD, tk::FIAT_666DT] {
        let t = tk::tractor(text);
        for side in Side::BOTH {
            let bound = classical::rigid_body_bound(&t, side).unwrap();
            let r = general::lateral(&t, side, &GeneralOptions::default()).unwrap();
            // No tolerance: a bound.
            assert!(
                r.overturn.unwrap() <= bound,
                "{} {side:?}: overturn beyond the bound",
                t.name
            );
        }
    }
    let t = tk::tractor(tk::REFERENCE_4WD);
    let c = classical::lateral(&t, Side::Right).unwrap().unwrap();
    // Reference 4WD: classical 52.74° beyond the bound (rear edge y = 1.21 m, front
    // 1.135 m: the edge line is 1.178 m from the centre line at x = 0.98 m, and
    // inclined by atan(0.075/2.3) to x, so 1.178·cos(…) from the CoG).
    let a = (1.21 - 0.075 * 0.98 / 2.3f64) * (0.075 / 2.3f64).atan().cos();
    assert_close(deg(c.rigid_body_bound), deg(a.atan2(0.95)), 1e-9, "4WD bound");
    assert!(c.falling_angle > c.rigid_body_bound);
}
