//! A discrete PID controller with a clamped integrator (anti-windup) and a clamped output:
//!
//! u_k = sat_u(K_p e_k + I_k + K_d (e_k − e_{k−1})/T),  I_k = sat_I(I_{k−1} + K_i T e_k).
//!
//! - The integral is kept as the integral *term* I = K_i ∫e (in the output's unit), so its
//!   clamp is a bound on what the integrator may contribute to the output (the thesis'
//!   ±π/4 of azimuth), whatever K_i; it integrates by the rectangle rule at the step's end.
//! - The derivative is the backward difference of the error over one step. The first
//!   update after a reset has none (no derivative kick from an unknown previous error). Fed
//!   with the output of a [`SecondOrderLowPass`](super::filter::SecondOrderLowPass), the
//!   difference is the exact mean of the filtered signal's rate over the step, so it does
//!   not amplify noise the way differencing a raw signal would.

/// A PID controller (see the module doc).
///
/// ```
/// use usv_dynamics::control::pid::Pid;
/// let mut pid = Pid::new(2.5, 1.5, 8.5, std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_2);
/// let u = pid.update(0.1, 0.01); // first step: no derivative yet
/// assert!((u - (2.5 * 0.1 + 1.5 * 0.01 * 0.1)).abs() < 1e-12);
/// // a step in the error: the derivative kicks in, the output clamp holds it
/// assert_eq!(pid.update(0.5, 0.01), std::f64::consts::FRAC_PI_2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// Proportional gain K_p (output per error).
    pub kp: f64,
    /// Integral gain K_i (output per error·s).
    pub ki: f64,
    /// Derivative gain K_d (output·s per error).
    pub kd: f64,
    /// |I| ≤ this (output's unit).
    pub integral_limit: f64,
    /// |u| ≤ this (output's unit).
    pub output_limit: f64,
    /// The integral term I = K_i ∫e (output's unit).
    pub integral: f64,
    /// The previous error, once there is one.
    previous: Option<f64>,
}

impl Pid {
    /// A PID at rest.
    pub fn new(kp: f64, ki: f64, kd: f64, integral_limit: f64, output_limit: f64) -> Self {
        Self {
            kp,
            ki,
            kd,
            integral_limit,
            output_limit,
            integral: 0.0,
            previous: None,
        }
    }

    /// The output for error `error`, a step `dt_s` after the last update.
    pub fn update(&mut self, error: f64, dt_s: f64) -> f64 {
        self.integral = (self.integral + self.ki * dt_s * error)
            .clamp(-self.integral_limit, self.integral_limit);
        let derivative = self.previous.map_or(0.0, |p| (error - p) / dt_s);
        self.previous = Some(error);
        (self.kp * error + self.integral + self.kd * derivative)
            .clamp(-self.output_limit, self.output_limit)
    }

    /// Forgets the integral and the previous error.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.previous = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_integrator_is_clamped_and_unwinds_at_once() {
        let mut pid = Pid::new(1.0, 2.0, 0.0, 0.5, 10.0);
        for _ in 0..1000 {
            pid.update(1.0, 0.01);
        }
        assert_eq!(pid.integral, 0.5);
        // the sign of the error turns: the integral falls from its clamp, not from 20
        pid.update(-1.0, 0.01);
        assert!((pid.integral - 0.48).abs() < 1e-12);
    }

    #[test]
    fn the_derivative_is_the_backward_difference() {
        let mut pid = Pid::new(0.0, 0.0, 3.0, 1.0, 100.0);
        assert_eq!(pid.update(0.2, 0.1), 0.0);
        assert!((pid.update(0.5, 0.1) - 3.0 * 3.0).abs() < 1e-12);
        pid.reset();
        assert_eq!(pid.update(-4.0, 0.1), 0.0);
    }

    #[test]
    fn a_pi_loop_removes_a_steady_disturbance() {
        // ẏ = u + d: the integral must take up d
        let mut pid = Pid::new(2.0, 1.0, 0.1, 5.0, 5.0);
        let mut y = 0.0_f64;
        for _ in 0..5000 {
            let u = pid.update(1.0 - y, 0.01);
            y += (u - 0.7) * 0.01;
        }
        assert!(
            (y - 1.0).abs() < 1e-6 && (pid.integral - 0.7).abs() < 1e-4,
            "{y} {pid:?}"
        );
    }
}
