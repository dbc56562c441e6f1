//! A second-order low-pass filter H(s) = 1/(a s² + b s + 1) for a fixed step, discretised
//! exactly under a zero-order hold (ZOH).
//!
//! # Why ZOH and not Tustin
//!
//! The filters of a follower see a signal that is sampled once per control step and held
//! over it (the follower is called once per step and its command is held by the
//! simulation), which is exactly what ZOH assumes: at the sampling instants the discrete
//! filter then equals the continuous one, whatever the step. Tustin (bilinear) would warp
//! the frequencies and, for the thesis' output filter with a pole at −67 rad/s
//! (0.67 rad per step at dt = 0.01 s), shift it noticeably; it also adds a direct
//! feed-through of half the input step. ZOH keeps the DC gain at exactly 1 by construction
//! (below) and is stable for any step, since its poles are e^{pT}.
//!
//! # Derivation
//!
//! With the state x = (y, ẏ), a ÿ + b ẏ + y = u reads ẋ = A x + B u with
//!
//! A = [[0, 1], [−1/a, −b/a]],  B = (0, 1/a).
//!
//! Holding u over a step T, x_{k+1} = Φ x_k + Γ u_k with Φ = e^{AT} and
//! Γ = ∫₀ᵀ e^{Aτ} dτ B = A⁻¹(Φ − I) B. Here A⁻¹ = [[−b, −a], [1, 0]], so A⁻¹B = (−1, 0) = −e₁,
//! and, as A⁻¹ commutes with Φ, Γ = (I − Φ) e₁. The update is therefore
//!
//! x_{k+1} = e₁ u_k + Φ (x_k − e₁ u_k):
//!
//! the state relaxes towards its equilibrium (u, 0) through Φ; with x_k = (u, 0) it stays
//! there, so the DC gain is exactly 1. Φ is computed once (nalgebra's Padé matrix
//! exponential, accurate to rounding).

use nalgebra::{Matrix2, Vector2};

/// H(s) = 1/(a s² + b s + 1), exact under a zero-order hold (see the module doc).
///
/// ```
/// use usv_dynamics::control::filter::SecondOrderLowPass;
/// // the thesis' filter on the steering error, at 100 Hz
/// let mut f = SecondOrderLowPass::new(0.05, 0.35, 0.01).unwrap();
/// let mut y = 0.0;
/// for _ in 0..1000 {
///     y = f.update(1.0);
/// }
/// assert!((y - 1.0).abs() < 1e-9); // DC gain 1
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderLowPass {
    /// a (s²).
    a_s2: f64,
    /// b (s).
    b_s: f64,
    /// The step T (s).
    dt_s: f64,
    /// Φ = e^{AT}.
    phi: Matrix2<f64>,
    /// (y, ẏ).
    x: Vector2<f64>,
}

impl SecondOrderLowPass {
    /// The filter 1/(`a_s2` s² + `b_s` s + 1) stepped every `dt_s`, at rest at 0; `None`
    /// unless a > 0, b > 0 (stable) and dt > 0, all finite.
    pub fn new(a_s2: f64, b_s: f64, dt_s: f64) -> Option<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(a_s2) && ok(b_s) && ok(dt_s)) {
            return None;
        }
        let a = Matrix2::new(0.0, 1.0, -1.0 / a_s2, -b_s / a_s2);
        Some(Self {
            a_s2,
            b_s,
            dt_s,
            phi: (a * dt_s).exp(),
            x: Vector2::zeros(),
        })
    }

    /// a (s²).
    pub fn a_s2(&self) -> f64 {
        self.a_s2
    }

    /// b (s).
    pub fn b_s(&self) -> f64 {
        self.b_s
    }

    /// The step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// One step with the input `u` held over it; returns the output at the step's end.
    pub fn update(&mut self, u: f64) -> f64 {
        let equilibrium = Vector2::new(u, 0.0);
        self.x = equilibrium + self.phi * (self.x - equilibrium);
        self.x[0]
    }

    /// The output y now.
    pub fn output(&self) -> f64 {
        self.x[0]
    }

    /// Its rate ẏ now (the filter's own state: no differencing).
    pub fn rate(&self) -> f64 {
        self.x[1]
    }

    /// Restarts at rest at `value` (as if the input had been `value` for ever).
    pub fn reset(&mut self, value: f64) {
        self.x = Vector2::new(value, 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The continuous step response of 1/(a s² + b s + 1) at time t.
    fn analytic_step(a: f64, b: f64, t: f64) -> f64 {
        let wn = 1.0 / a.sqrt();
        let zeta = b / (2.0 * a.sqrt());
        if zeta < 1.0 {
            let wd = wn * (1.0 - zeta * zeta).sqrt();
            1.0 - (-zeta * wn * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
        } else {
            // real poles p1, p2 (distinct for the filters tested)
            let d = (b * b - 4.0 * a).sqrt();
            let (p1, p2) = ((-b + d) / (2.0 * a), (-b - d) / (2.0 * a));
            1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2)
        }
    }

    #[test]
    fn the_step_response_is_the_continuous_one_at_the_samples() {
        // the thesis' two filters: underdamped (ζ = 0.78) and overdamped (ζ = 2.47, a pole
        // at −67 rad/s), at the follower's step and at a coarse one
        for (a, b) in [(0.05, 0.35), (0.005, 0.35)] {
            for dt in [0.01, 0.1] {
                let mut f = SecondOrderLowPass::new(a, b, dt).unwrap();
                let mut worst: f64 = 0.0;
                for k in 1..=(10.0 / dt) as usize {
                    let y = f.update(1.0);
                    worst = worst.max((y - analytic_step(a, b, k as f64 * dt)).abs());
                }
                assert!(worst < 1e-12, "a {a} b {b} dt {dt}: {worst:e}");
                assert!((f.output() - 1.0).abs() < 1e-12 && f.rate().abs() < 1e-9);
            }
        }
    }

    #[test]
    fn dc_gain_is_one_and_reset_holds() {
        let mut f = SecondOrderLowPass::new(0.05, 0.35, 0.01).unwrap();
        f.reset(-0.3);
        for _ in 0..10 {
            assert_eq!(f.update(-0.3), -0.3);
        }
        for _ in 0..5000 {
            f.update(2.0);
        }
        assert!((f.output() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_unstable_or_degenerate_settings() {
        assert!(SecondOrderLowPass::new(0.0, 0.35, 0.01).is_none());
        assert!(SecondOrderLowPass::new(0.05, -0.1, 0.01).is_none());
        assert!(SecondOrderLowPass::new(0.05, 0.35, 0.0).is_none());
        assert!(SecondOrderLowPass::new(f64::NAN, 0.35, 0.01).is_none());
    }
}
