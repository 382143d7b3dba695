//! Fourth-order convergence of the RK4 integration of the full model, by step halving.

use overturn_planar::{simulate, OverturnLimit, Preset, PresetOptions, Scenario, StepControl};

#[test]
fn rk4_converges_at_fourth_order() {
    let t = overturn_testkit::example_tractor("reference_4wd.toml");
    // A slow, tight step steer (fast lateral tyre dynamics, so that the step
    // error is well above round-off) with the drive holding speed: smooth inputs between
    // breakpoints (the integrator lands on them), no saturation, open differential.
    let base = Scenario::preset(
        Preset::StepSteer,
        &t,
        &PresetOptions {
            speed: Some(1.5),
            steer: Some(25f64.to_radians()),
            duration: Some(2.5),
            ..Default::default()
        },
    );
    let limit = OverturnLimit::support_axis(&t, base.gravity).unwrap();
    let end_state = |h: f64| {
        let mut s = base.clone();
        s.step = h;
        s.step_control = StepControl::Fixed;
        s.output_interval = h;
        let run = simulate(&t, &s, &limit).unwrap();
        let e = run.samples.last().unwrap();
        assert!((e.t - 2.5).abs() < 1e-12);
        [e.u, e.v, e.r, e.x, e.y, e.yaw]
    };
    let steps = [5e-3, 2.5e-3, 1.25e-3, 6.25e-4];
    let states: Vec<[f64; 6]> = steps.iter().map(|&h| end_state(h)).collect();
    // Differences between successive halvings, scaled per component.
    let scale = [5.0, 1.0, 1.0, 10.0, 10.0, 1.0];
    let diff = |a: &[f64; 6], b: &[f64; 6]| {
        a.iter()
            .zip(b)
            .zip(&scale)
            .fold(0.0f64, |m, ((x, y), s)| m.max((x - y).abs() / s))
    };
    let d: Vec<f64> = states.windows(2).map(|w| diff(&w[0], &w[1])).collect();
    for (k, w) in d.windows(2).enumerate() {
        let ratio = w[0] / w[1];
        let order = ratio.log2();
        println!(
            "h {:.4} → {:.4}: difference {:.3e} → {:.3e}, ratio {ratio:.2}, observed order {order:.2}",
            steps[k],
            steps[k + 1],
            w[0],
            w[1]
        );
        // Order 4 ± 0.3: the observed order of a fourth-order method on a
        // smooth problem, above round-off and the load-iteration tolerance (differences from 6e-10
        // down to 2.5e-12 here, against ~1e-14 noise).
        assert!((order - 4.0).abs() < 0.3, "observed order {order}");
        assert!(w[1] > 1e-12, "differences too close to round-off to show the order");
    }
}
