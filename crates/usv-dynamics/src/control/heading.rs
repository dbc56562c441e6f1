//! Heading control: a reference model that turns a desired heading into a smooth heading,
//! yaw rate and yaw acceleration to track, and an autopilot that tracks them with a PID on
//! the heading error, yaw-rate feedback and feed-forward from the yaw dynamics
//! (Fossen 2021, §12.1 and §15.3).
//!
//! Reference model (second order, with the path's turn rate r_ff fed forward, so that a
//! heading that turns steadily along a curve is tracked without lag):
//! ṙ_ref = ω² wrap(ψ_d − ψ_ref) + 2ζω (r_ff − r_ref),  |r_ref| ≤ r_max, |ṙ_ref| ≤ ṙ_max.
//!
//! Autopilot, from the linearised yaw equation m ṙ + d r = N:
//! N = m ṙ_ref + d r_ref − K_p e − K_d (r − r_ref) − K_i ∫e,  e = wrap(ψ − ψ_ref),
//! with gains from pole placement at the bandwidth ω_b: K_p = m ω_b², K_d = 2ζ ω_b m − d
//! (not below 0), K_i = K_p ω_b / 10; the integral is clamped (anti-windup).

use crate::frames::wrap_angle;

/// The reference model's state and parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReference {
    /// Natural frequency ω (rad/s).
    pub natural_frequency_rad_s: f64,
    /// Relative damping ζ.
    pub damping_ratio: f64,
    /// Largest yaw rate of the reference (rad/s).
    pub max_rate_rad_s: f64,
    /// Largest yaw acceleration of the reference (rad/s²).
    pub max_acceleration_rad_s2: f64,
    /// ψ_ref (rad, clockwise from north).
    pub heading_rad: f64,
    /// r_ref (rad/s).
    pub rate_rad_s: f64,
    /// ṙ_ref of the last update (rad/s²).
    pub acceleration_rad_s2: f64,
}

impl HeadingReference {
    /// Restarts the reference at the vessel's heading and yaw rate.
    pub fn reset(&mut self, heading_rad: f64, rate_rad_s: f64) {
        self.heading_rad = heading_rad;
        self.rate_rad_s = rate_rad_s.clamp(-self.max_rate_rad_s, self.max_rate_rad_s);
        self.acceleration_rad_s2 = 0.0;
    }

    /// One step of `dt_s` towards `desired_rad`, the path turning at `feed_forward_rad_s`.
    pub fn update(&mut self, desired_rad: f64, feed_forward_rad_s: f64, dt_s: f64) {
        let w = self.natural_frequency_rad_s;
        let a = w * w * wrap_angle(desired_rad - self.heading_rad)
            + 2.0 * self.damping_ratio * w * (feed_forward_rad_s - self.rate_rad_s);
        let a = a.clamp(-self.max_acceleration_rad_s2, self.max_acceleration_rad_s2);
        // semi-implicit Euler: the rate first, then the heading with the new rate
        let r = (self.rate_rad_s + a * dt_s).clamp(-self.max_rate_rad_s, self.max_rate_rad_s);
        self.acceleration_rad_s2 = (r - self.rate_rad_s) / dt_s;
        self.rate_rad_s = r;
        self.heading_rad = wrap_angle(self.heading_rad + r * dt_s);
    }
}

/// A heading autopilot for the yaw dynamics m ṙ + d r (+ d₂ r|r|) = N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingAutopilot {
    /// Yaw inertia with added mass, m = I_z − N_ṙ (kg·m²).
    pub inertia_kg_m2: f64,
    /// Linear yaw damping d (N·m·s).
    pub damping_n_m_s: f64,
    /// Quadratic yaw damping d₂ (N·m·s²).
    pub quadratic_damping_n_m_s2: f64,
    /// K_p (N·m/rad).
    pub kp: f64,
    /// K_d (N·m·s/rad).
    pub kd: f64,
    /// K_i (N·m/(rad·s)).
    pub ki: f64,
    /// |∫e| ≤ this (rad·s).
    pub integral_limit: f64,
    /// ∫e (rad·s).
    pub integral: f64,
}

impl HeadingAutopilot {
    /// Gains by pole placement at bandwidth `bandwidth_rad_s` with damping ratio `zeta`.
    pub fn tuned(
        inertia_kg_m2: f64,
        damping_n_m_s: f64,
        quadratic_damping_n_m_s2: f64,
        bandwidth_rad_s: f64,
        zeta: f64,
    ) -> Self {
        let kp = inertia_kg_m2 * bandwidth_rad_s * bandwidth_rad_s;
        Self {
            inertia_kg_m2,
            damping_n_m_s,
            quadratic_damping_n_m_s2,
            kp,
            kd: (2.0 * zeta * bandwidth_rad_s * inertia_kg_m2 - damping_n_m_s).max(0.0),
            ki: kp * bandwidth_rad_s / 10.0,
            // the integral may hold a yaw moment of up to K_p · 0.3 rad
            integral_limit: 0.3 / (bandwidth_rad_s / 10.0),
            integral: 0.0,
        }
    }

    /// New gains for a yaw response m ṙ + d r = N (gain scheduling over speed), by the
    /// same pole placement as [`Self::tuned`]; the integral is kept.
    pub fn retune(
        &mut self,
        inertia_kg_m2: f64,
        damping_n_m_s: f64,
        bandwidth_rad_s: f64,
        zeta: f64,
    ) {
        let integral = self.integral;
        *self = Self {
            integral,
            ..Self::tuned(
                inertia_kg_m2,
                damping_n_m_s,
                self.quadratic_damping_n_m_s2,
                bandwidth_rad_s,
                zeta,
            )
        };
    }

    /// The yaw moment (N·m) for heading `heading_rad` and yaw rate `rate_rad_s` to track
    /// `reference`; integrates over `dt_s`.
    pub fn moment(
        &mut self,
        heading_rad: f64,
        rate_rad_s: f64,
        reference: &HeadingReference,
        dt_s: f64,
    ) -> f64 {
        let e = wrap_angle(heading_rad - reference.heading_rad);
        self.integral = (self.integral + e * dt_s).clamp(-self.integral_limit, self.integral_limit);
        let r_ref = reference.rate_rad_s;
        self.inertia_kg_m2 * reference.acceleration_rad_s2
            + self.damping_n_m_s * r_ref
            + self.quadratic_damping_n_m_s2 * r_ref * r_ref.abs()
            - self.kp * e
            - self.kd * (rate_rad_s - r_ref)
            - self.ki * self.integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_tracks_a_steady_turn_without_lag() {
        let mut r = HeadingReference {
            natural_frequency_rad_s: 0.5,
            damping_ratio: 1.0,
            max_rate_rad_s: 0.1,
            max_acceleration_rad_s2: 0.05,
            heading_rad: 0.0,
            rate_rad_s: 0.0,
            acceleration_rad_s2: 0.0,
        };
        let rate = 0.03;
        for k in 0..6000 {
            let t = k as f64 * 0.01;
            r.update(wrap_angle(rate * t), rate, 0.01);
        }
        assert!((r.rate_rad_s - rate).abs() < 1e-6);
        assert!(wrap_angle(r.heading_rad - wrap_angle(rate * 60.0)).abs() < 1e-3);
    }

    #[test]
    fn the_autopilot_settles_a_yaw_model_without_overshoot() {
        // m ṙ + d r = N, the Gunnerus' yaw figures
        let (m, d) = (3.9e7, 1.03e7);
        let mut ap = HeadingAutopilot::tuned(m, d, 0.0, 0.2, 1.0);
        let mut reference = HeadingReference {
            natural_frequency_rad_s: 0.3,
            damping_ratio: 1.0,
            max_rate_rad_s: 0.05,
            max_acceleration_rad_s2: 0.01,
            heading_rad: 0.0,
            rate_rad_s: 0.0,
            acceleration_rad_s2: 0.0,
        };
        let (mut psi, mut r) = (0.0_f64, 0.0_f64);
        let mut peak: f64 = 0.0;
        for _ in 0..20_000 {
            reference.update(0.5, 0.0, 0.01);
            let n = ap.moment(psi, r, &reference, 0.01);
            r += (n - d * r) / m * 0.01;
            psi += r * 0.01;
            peak = peak.max(psi);
        }
        assert!((psi - 0.5).abs() < 1e-3, "{psi}");
        assert!(peak < 0.5 * 1.02, "overshoot: {peak}");
    }
}
