//! Speed control: the surge force that follows a speed profile, feed-forward from the
//! model's resistance and the inertia of the acceleration asked, plus PI feedback
//! (Fossen 2021, §15.2):
//!
//! X = m u̇_ref + d u_ref + d₂ u_ref|u_ref| + X_air(u_ref) − K_p (u − u_ref) − K_i ∫(u − u_ref),
//!
//! with m = m − X_u̇ (mass with added mass), d, d₂ the surge damping, X_air the head-wind drag
//! in still air at that speed, and K_p = m ω_b, K_i = K_p ω_b / 5 for bandwidth ω_b.
//! The integral (clamped) takes up what the feed-forward misses: wind, current, the
//! resistance of a drift angle or a turn.

/// A surge speed controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedController {
    /// Surge mass with added mass (kg).
    pub mass_kg: f64,
    /// Linear surge damping (N·s/m).
    pub damping_n_s_m: f64,
    /// Quadratic surge damping (N·s²/m²).
    pub quadratic_damping_n_s2_m2: f64,
    /// Still-air drag coefficient: X_air = coefficient · u|u| (N·s²/m²).
    pub air_drag_n_s2_m2: f64,
    /// K_p (N·s/m).
    pub kp: f64,
    /// K_i (N/m).
    pub ki: f64,
    /// |∫e| ≤ this (m).
    pub integral_limit_m: f64,
    /// ∫(u − u_ref) (m).
    pub integral_m: f64,
}

impl SpeedController {
    /// Gains for bandwidth `bandwidth_rad_s`; the integral may hold up to `max_force_n`.
    pub fn tuned(
        mass_kg: f64,
        damping_n_s_m: f64,
        quadratic_damping_n_s2_m2: f64,
        air_drag_n_s2_m2: f64,
        bandwidth_rad_s: f64,
        max_force_n: f64,
    ) -> Self {
        let kp = mass_kg * bandwidth_rad_s;
        let ki = kp * bandwidth_rad_s / 5.0;
        Self {
            mass_kg,
            damping_n_s_m,
            quadratic_damping_n_s2_m2,
            air_drag_n_s2_m2,
            kp,
            ki,
            integral_limit_m: max_force_n / ki,
            integral_m: 0.0,
        }
    }

    /// The resistance (N) of sailing at `speed_m_s` in calm water and still air.
    pub fn resistance_n(&self, speed_m_s: f64) -> f64 {
        self.damping_n_s_m * speed_m_s
            + (self.quadratic_damping_n_s2_m2 + self.air_drag_n_s2_m2) * speed_m_s * speed_m_s.abs()
    }

    /// The surge force (N) to follow `reference_m_s` (accelerating at `acceleration_m_s2`)
    /// at speed `speed_m_s`; integrates over `dt_s`.
    pub fn force(
        &mut self,
        speed_m_s: f64,
        reference_m_s: f64,
        acceleration_m_s2: f64,
        dt_s: f64,
    ) -> f64 {
        let e = speed_m_s - reference_m_s;
        self.integral_m =
            (self.integral_m + e * dt_s).clamp(-self.integral_limit_m, self.integral_limit_m);
        self.mass_kg * acceleration_m_s2 + self.resistance_n(reference_m_s)
            - self.kp * e
            - self.ki * self.integral_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_the_speed_against_a_steady_extra_drag() {
        let (m, d, d2) = (5e5, 977.0, 1605.0);
        let mut c = SpeedController::tuned(m, d, d2, 0.0, 0.2, 7.5e4);
        let mut u = 0.0_f64;
        for _ in 0..60_000 {
            let x = c.force(u, 3.0, 0.0, 0.01).clamp(-7.5e4, 7.5e4);
            // the model has 5 kN more drag than the controller knows
            u += (x - d * u - d2 * u * u.abs() - 5e3) / m * 0.01;
        }
        assert!((u - 3.0).abs() < 1e-3, "{u}");
    }
}
