//! Line-of-sight guidance for path following with drift compensation (Fossen 2021, §12.4;
//! Fossen 2023, "An adaptive line-of-sight (ALOS) guidance law for path following of
//! aircraft and marine craft", IEEE TCST 31(6)).
//!
//! With y_e the cross-track error (positive to starboard), π_h the path's direction and
//! Δ the look-ahead distance:
//! - **ALOS** (adaptive, the default): ψ_d = π_h − β̂ − atan(y_e/Δ), with the crab-angle
//!   estimate β̂' = γ Δ/√(Δ² + y_e²) · y_e (clamped to ±β_max). β̂ learns the angle that
//!   wind and current push the vessel off its heading.
//! - **ILOS** (integral): ψ_d = π_h − atan((y_e + κ y_int)/Δ), with
//!   y_int' = Δ y_e / (Δ² + (y_e + κ y_int)²).
//!
//! Δ grows with speed and is never shorter than a hull length: Δ = max(Δ_min, T_Δ · U).

/// How the guidance learns the drift that wind and current cause.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriftCompensation {
    /// ALOS: an adaptive crab-angle estimate with gain γ (1/(m·s)).
    Adaptive {
        /// γ.
        gain: f64,
    },
    /// ILOS: an integral of the cross-track error with gain κ (the integral's weight).
    Integral {
        /// κ.
        gain: f64,
    },
}

/// Line-of-sight guidance and its drift estimate.
///
/// ```
/// use usv_dynamics::guidance::los::{DriftCompensation, LineOfSight};
/// let mut los = LineOfSight::new(40.0, 8.0, DriftCompensation::Adaptive { gain: 5e-4 });
/// // 5 m to starboard of a path heading north: steer to port, towards it
/// let psi_d = los.desired_heading(0.0, 5.0, 3.0, 0.01);
/// assert!(psi_d < 0.0 && psi_d > -0.2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineOfSight {
    /// Shortest look-ahead distance Δ_min (m).
    pub lookahead_min_m: f64,
    /// Look-ahead time T_Δ (s): Δ = max(Δ_min, T_Δ U).
    pub lookahead_time_s: f64,
    /// ALOS or ILOS.
    pub drift: DriftCompensation,
    /// Largest crab angle the estimate may take (rad).
    pub max_crab_rad: f64,
    /// β̂ (rad) under ALOS, y_int (m) under ILOS.
    pub estimate: f64,
}

impl LineOfSight {
    /// Guidance with no drift learnt yet; the crab angle is bounded at 30°.
    pub fn new(lookahead_min_m: f64, lookahead_time_s: f64, drift: DriftCompensation) -> Self {
        Self {
            lookahead_min_m,
            lookahead_time_s,
            drift,
            max_crab_rad: 30f64.to_radians(),
            estimate: 0.0,
        }
    }

    /// Δ at speed `speed_m_s` (m).
    pub fn lookahead_m(&self, speed_m_s: f64) -> f64 {
        self.lookahead_min_m
            .max(self.lookahead_time_s * speed_m_s.abs())
    }

    /// The crab angle the guidance holds now (rad): β̂, or its ILOS equivalent.
    pub fn crab_angle_rad(&self, speed_m_s: f64) -> f64 {
        match self.drift {
            DriftCompensation::Adaptive { .. } => self.estimate,
            DriftCompensation::Integral { gain } => {
                (gain * self.estimate / self.lookahead_m(speed_m_s)).atan()
            }
        }
    }

    /// The desired heading (rad) on a path in direction `path_rad` with cross-track error
    /// `cross_track_m`, at speed `speed_m_s`; updates the drift estimate over `dt_s`.
    pub fn desired_heading(
        &mut self,
        path_rad: f64,
        cross_track_m: f64,
        speed_m_s: f64,
        dt_s: f64,
    ) -> f64 {
        self.desired_heading_and_angle(path_rad, cross_track_m, speed_m_s, dt_s)
            .0
    }

    /// [`Self::desired_heading`] and the line-of-sight angle atan(y_e/Δ) (rad), which a
    /// follower reports: under ALOS the desired heading is made of it, so it is worked out
    /// once.
    ///
    /// ```
    /// use usv_dynamics::guidance::los::{DriftCompensation, LineOfSight};
    /// let mut los = LineOfSight::new(40.0, 8.0, DriftCompensation::Adaptive { gain: 5e-4 });
    /// let (psi_d, angle) = los.desired_heading_and_angle(0.0, 5.0, 3.0, 0.01);
    /// assert_eq!(angle, (5.0_f64 / 40.0).atan());
    /// assert_eq!(psi_d, -los.estimate - angle);
    /// ```
    pub fn desired_heading_and_angle(
        &mut self,
        path_rad: f64,
        cross_track_m: f64,
        speed_m_s: f64,
        dt_s: f64,
    ) -> (f64, f64) {
        let d = self.lookahead_m(speed_m_s);
        let y = cross_track_m;
        match self.drift {
            DriftCompensation::Adaptive { gain } => {
                let rate = gain * d / (d * d + y * y).sqrt() * y;
                self.estimate =
                    (self.estimate + rate * dt_s).clamp(-self.max_crab_rad, self.max_crab_rad);
                let angle = (y / d).atan();
                (path_rad - self.estimate - angle, angle)
            }
            DriftCompensation::Integral { gain } => {
                let e = y + gain * self.estimate;
                self.estimate += dt_s * d * y / (d * d + e * e);
                let e = y + gain * self.estimate;
                (path_rad - (e / d).atan(), (y / d).atan())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A kinematic vessel that sails exactly the desired heading, pushed sideways by a
    /// constant drift: both drift laws must bring the cross-track error to zero.
    #[test]
    fn both_laws_cancel_a_steady_drift() {
        for drift in [
            DriftCompensation::Adaptive { gain: 5e-4 },
            DriftCompensation::Integral { gain: 0.5 },
        ] {
            let mut los = LineOfSight::new(40.0, 8.0, drift);
            let (u, drift_m_s) = (3.0, 0.6); // pushed to starboard at 0.6 m/s
            let mut y = 0.0_f64;
            let mut peak: f64 = 0.0;
            for _ in 0..200_000 {
                let psi = los.desired_heading(0.0, y, u, 0.01);
                y += (u * psi.sin() + drift_m_s) * 0.01;
                peak = peak.max(y.abs());
            }
            assert!(y.abs() < 0.01, "{drift:?}: y {y}");
            // the vessel heads asin(0.2) to port of the path to make good along it: the crab
            // angle (course minus heading, ψ_d = π_h − β̂) is +asin(0.2)
            let crab = los.crab_angle_rad(u);
            assert!(
                (crab - (drift_m_s / u).asin()).abs() < 0.01,
                "{drift:?}: crab {crab}"
            );
            assert!(peak < 40.0, "{drift:?}: peak {peak}");
        }
    }
}
