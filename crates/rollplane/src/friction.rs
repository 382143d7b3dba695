//! Friction at the contact points: the limited cubic of Chisholm 1979, eq 22a–23
//! for tyre side force against slip angle, and the same curve against sliding
//! velocity for every other point (Chisholm 1979, Appendix A(c): an effective "slip
//! angle" with a very large initial slope, so that the force does not jump
//! from +μ_max·F to −μ_max·F when the sliding velocity changes sign).

/// The limited cubic `μ/μ_max = ψn − 4ψn³/27` for `|ψn| ≤ 3/2`, else `±1`
/// (Chisholm 1979, eq 22a). Its slope is 1 at the origin and 0 at `ψn = ±3/2`,
/// where it reaches ±1.
pub fn limited_cubic(psi_n: f64) -> f64 {
    if psi_n.abs() <= 1.5 {
        psi_n - 4.0 * psi_n.powi(3) / 27.0
    } else {
        psi_n.signum()
    }
}

/// The slope of [`limited_cubic`], `1 − 4ψn²/9` for `|ψn| ≤ 3/2`, else 0.
pub fn limited_cubic_slope(psi_n: f64) -> f64 {
    if psi_n.abs() <= 1.5 {
        1.0 - 4.0 * psi_n * psi_n / 9.0
    } else {
        0.0
    }
}

/// The Radt–Milliken form `ψn − ψn|ψn|/3 + ψn³/27` for `|ψn| ≤ 3`, else `±1`
/// (Chisholm 1979, eq 24), offered for comparison.
pub fn radt_milliken(psi_n: f64) -> f64 {
    if psi_n.abs() <= 3.0 {
        psi_n - psi_n * psi_n.abs() / 3.0 + psi_n.powi(3) / 27.0
    } else {
        psi_n.signum()
    }
}

/// Friction law of a contact point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrictionLaw {
    /// Sliding friction of a structure or tyre side on the ground:
    /// `μ = μ_max · cubic(1.5 v / v_full)`, full friction from `v_full`.
    Sliding {
        /// Sliding velocity at which μ reaches μ_max, m/s.
        full_slip_velocity: f64,
    },
    /// Rolling tyre: side force from the slip angle `ψ = atan(v / V)` with
    /// `ψn = (dμ/dψ)₀ ψ / μ_max` (Chisholm 1979, eq 23), developed over a relaxation
    /// (rolling) distance.
    TyreSlip {
        /// Cornering stiffness `(dμ/dψ)₀`, lateral force per unit load per radian.
        cornering_stiffness: f64,
        /// Relaxation length, m.
        relaxation_length: f64,
        /// Nominal forward speed of the tractor, m/s.
        forward_speed: f64,
        /// Sliding velocity that rounds the slip angle when the forward speed is small, m/s.
        smoothing_velocity: f64,
    },
}

impl FrictionLaw {
    /// Steady-state friction coefficient (signed: opposing `v`) for sliding
    /// velocity `v` m/s along the surface and limit `mu_max`.
    pub fn steady(&self, v: f64, mu_max: f64) -> f64 {
        match *self {
            FrictionLaw::Sliding { full_slip_velocity } => -mu_max * limited_cubic(1.5 * v / full_slip_velocity),
            FrictionLaw::TyreSlip {
                cornering_stiffness,
                forward_speed,
                smoothing_velocity,
                ..
            } => {
                let psi = (v / (forward_speed.abs() + smoothing_velocity)).atan();
                -mu_max * limited_cubic(cornering_stiffness * psi / mu_max)
            }
        }
    }

    /// The steady value with its slope `|dμ/dv|` at `v`, s/m: the same
    /// value as [`FrictionLaw::steady`], bit for bit.
    pub fn steady_with_slope(&self, v: f64, mu_max: f64) -> (f64, f64) {
        match *self {
            FrictionLaw::Sliding { full_slip_velocity } => {
                let psi = 1.5 * v / full_slip_velocity;
                (
                    -mu_max * limited_cubic(psi),
                    1.5 * mu_max / full_slip_velocity * limited_cubic_slope(psi),
                )
            }
            FrictionLaw::TyreSlip {
                cornering_stiffness,
                forward_speed,
                smoothing_velocity,
                ..
            } => {
                let vs = forward_speed.abs() + smoothing_velocity;
                let x = v / vs;
                let psi_n = cornering_stiffness * x.atan() / mu_max;
                (
                    -mu_max * limited_cubic(psi_n),
                    cornering_stiffness * limited_cubic_slope(psi_n) / (vs * (1.0 + x * x)),
                )
            }
        }
    }

    /// Largest slope `|dμ/dv|` of the steady law, s/m (at zero sliding): the
    /// friction acts on the body at most like a damper of `F_n` times this.
    pub fn max_slope(&self, mu_max: f64) -> f64 {
        match *self {
            FrictionLaw::Sliding { full_slip_velocity } => 1.5 * mu_max / full_slip_velocity,
            FrictionLaw::TyreSlip {
                cornering_stiffness,
                forward_speed,
                smoothing_velocity,
                ..
            } => cornering_stiffness / (forward_speed.abs() + smoothing_velocity),
        }
    }

    /// The friction coefficient after a step `dt` at sliding velocity `v`,
    /// from the current one `mu` and the steady value `target_before` at the
    /// previous step: immediate for sliding friction (Chisholm 1979); for a tyre
    /// the lag `dμ/ds = (μ_ss − μ)/L` over the rolled distance, integrated
    /// exactly for a steady value varying linearly over the step.
    pub fn next(&self, mu: f64, target_before: f64, v: f64, mu_max: f64, dt: f64) -> f64 {
        self.next_towards(mu, target_before, self.steady(v, mu_max), v, dt)
    }

    /// [`FrictionLaw::next`] with the steady value at `v` already known
    /// (`target = self.steady(v, mu_max)`), so that a caller that needs it
    /// anyway does not evaluate the law twice.
    pub fn next_towards(&self, mu: f64, target_before: f64, target: f64, v: f64, dt: f64) -> f64 {
        self.next_with_weight(mu, target_before, target, v, dt).0
    }

    /// [`FrictionLaw::next_towards`] with `∂μ/∂target`, the share of a change
    /// of this step's steady value that the coefficient follows within the
    /// step: 1 for sliding friction, about half the rolled distance over the
    /// relaxation length for a tyre.
    pub fn next_with_weight(&self, mu: f64, target_before: f64, target: f64, v: f64, dt: f64) -> (f64, f64) {
        match *self {
            FrictionLaw::Sliding { .. } => (target, 1.0),
            FrictionLaw::TyreSlip {
                relaxation_length,
                forward_speed,
                ..
            } => {
                let a = (forward_speed * forward_speed + v * v).sqrt() * dt / relaxation_length;
                if a < 1e-12 {
                    return (mu, 0.0);
                }
                let e = (-a).exp();
                // μ(1) = μ₀ e^{-a} + T₁ (1 − e^{-a}) − (T₁ − T₀)(1 − (1 − e^{-a})/a).
                (
                    mu * e + target * (1.0 - e) - (target - target_before) * (1.0 - (1.0 - e) / a),
                    ((1.0 - e) / a - e).max(0.0),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_limits() {
        // 1e-15: round-off.
        assert!((limited_cubic(1.5) - 1.0).abs() < 1e-15);
        assert_eq!(limited_cubic(2.0), 1.0);
        assert_eq!(limited_cubic(-7.0), -1.0);
        let h = 1e-6;
        assert!(((limited_cubic(h) - limited_cubic(-h)) / (2.0 * h) - 1.0).abs() < 1e-9);
        assert!(((limited_cubic(1.5) - limited_cubic(1.5 - h)) / h).abs() < 1e-5);
        assert!((radt_milliken(3.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_slopes_are_the_laws_derivatives() {
        let tyre = FrictionLaw::TyreSlip {
            cornering_stiffness: 5.0,
            relaxation_length: 0.8,
            forward_speed: 1.5,
            smoothing_velocity: 0.5,
        };
        let sliding = FrictionLaw::Sliding {
            full_slip_velocity: 0.5,
        };
        let h = 1e-6;
        for law in [tyre, sliding] {
            for v in [-0.7, -0.2, 0.0, 0.05, 0.3, 2.0] {
                let (mu, slope) = law.steady_with_slope(v, 0.7);
                assert_eq!(mu, law.steady(v, 0.7));
                let d = (law.steady(v - h, 0.7) - law.steady(v + h, 0.7)) / (2.0 * h);
                // 1e-6: the central difference's error at a step of 1 µm/s.
                assert!((slope - d).abs() < 1e-6, "{law:?} at {v}: {slope} against {d}");
            }
        }
        // The lag's weight: the derivative of the next coefficient with respect to the target.
        let (mu, w) = tyre.next_with_weight(0.1, 0.2, 0.3, 0.1, 0.01);
        let up = tyre.next_towards(0.1, 0.2, 0.3 + h, 0.1, 0.01);
        assert!(((up - mu) / h - w).abs() < 1e-6, "{w}");
    }

    #[test]
    fn tyre_initial_slope_is_cornering_stiffness() {
        let law = FrictionLaw::TyreSlip {
            cornering_stiffness: 5.0,
            relaxation_length: 0.8,
            forward_speed: 2.0,
            smoothing_velocity: 0.0,
        };
        // Small slip angle: μ = −C ψ.
        let v = 1e-4;
        assert!((law.steady(v, 0.7) + 5.0 * (v / 2.0)).abs() < 1e-10);
        // Relaxation over one relaxation length of rolling: 1 − 1/e of the way.
        let target = law.steady(1e-9, 0.7);
        let mu = law.next(0.0, target, 1e-9, 0.7, 0.4);
        assert!((mu - (1.0 - (-1.0f64).exp()) * target).abs() < 1e-15);
    }
}
