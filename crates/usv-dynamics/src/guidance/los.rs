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
//! - **Current** (adaptive, in NED): the drift is learnt as a velocity v̂_c fixed in NED,
//!   a current, rather than as an angle off the path:
//!   v̂_c' = γ_c Δ/√(Δ² + y_e²) · y_e · n(π_h), with n the path's normal to starboard,
//!   and ψ_d = π_h − asin(v̂_c·n / U) − atan(y_e/Δ). On a straight leg it is ALOS with
//!   γ = γ_c/U; after a turn the crab angle follows the new course at once, where ALOS'
//!   angle, learnt across the old course, is wrong and must be learnt again (Fossen and
//!   Lekkas, "Direct and indirect adaptive integral line-of-sight path-following
//!   controllers for marine craft exposed to ocean currents", 2017, estimate the current
//!   in NED for the same reason).
//!
//! Δ grows with speed and is never shorter than a hull length: Δ = max(Δ_min, T_Δ · U).

/// The fastest current the NED estimate learns (m/s; 5 kn): faster than any tidal stream
/// a coastal vessel plans in, so the bound only stops a wind-up while the vessel is slow.
const MAX_CURRENT_M_S: f64 = 2.5;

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
    /// An adaptive estimate of the current in NED with gain γ_c (1/s²).
    Current {
        /// γ_c.
        gain: f64,
    },
}

impl DriftCompensation {
    /// The law's gain (γ, κ or γ_c).
    pub fn gain(&self) -> f64 {
        match *self {
            Self::Adaptive { gain } | Self::Integral { gain } | Self::Current { gain } => gain,
        }
    }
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
    /// β̂ (rad) under ALOS, y_int (m) under ILOS, the last crab angle asin(v̂_c·n/U) (rad)
    /// under the current law.
    pub estimate: f64,
    /// v̂_c (north, east; m/s) under the current law, bounded at the speed whose crab
    /// angle is the largest one.
    pub current_ned_m_s: [f64; 2],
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
            current_ned_m_s: [0.0; 2],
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
            DriftCompensation::Adaptive { .. } | DriftCompensation::Current { .. } => self.estimate,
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
            DriftCompensation::Current { gain } => {
                let (s, c) = path_rad.sin_cos();
                // the path's normal to starboard in NED (x north, y east)
                let normal = [-s, c];
                let rate = gain * d / (d * d + y * y).sqrt() * y;
                let [n, e] = &mut self.current_ned_m_s;
                *n += rate * normal[0] * dt_s;
                *e += rate * normal[1] * dt_s;
                let norm = n.hypot(*e);
                if norm > MAX_CURRENT_M_S {
                    (*n, *e) = (*n * MAX_CURRENT_M_S / norm, *e * MAX_CURRENT_M_S / norm);
                }
                let across = *n * normal[0] + *e * normal[1];
                let sin_max = self.max_crab_rad.sin();
                // below 0.1 m/s the bound holds the crab angle where the current is
                let ratio = (across / speed_m_s.abs().max(0.1)).clamp(-sin_max, sin_max);
                self.estimate = ratio.asin();
                let angle = (y / d).atan();
                (path_rad - self.estimate - angle, angle)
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
    fn every_law_cancels_a_steady_drift() {
        for drift in [
            DriftCompensation::Adaptive { gain: 5e-4 },
            DriftCompensation::Integral { gain: 0.5 },
            DriftCompensation::Current { gain: 1.2e-3 },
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

    /// A kinematic vessel on a path north, then east, then north again, in a current from
    /// neither ahead nor abeam: each leg shows the law the current's component across it.
    /// On the third leg the NED estimate holds both components and the crab angle the leg
    /// needs; ALOS' angle, learnt across the east leg, must be learnt again, and the error
    /// it leaves is several times larger.
    #[test]
    fn the_current_law_keeps_its_estimate_through_turns() {
        let current = [0.3, 0.4]; // north, east (m/s)
        let u = 2.5;
        let leg_steps = 120_000; // 1 200 s
        let peak_on_third_leg = |drift| {
            let mut los = LineOfSight::new(60.0, 12.0, drift);
            let (mut n, mut e) = (0.0_f64, 0.0_f64);
            let (mut line_n, mut line_e) = (0.0, 0.0);
            let mut peak: f64 = 0.0;
            for k in 0..3 * leg_steps {
                // each leg starts where the vessel is
                if k % leg_steps == 0 {
                    (line_n, line_e) = (n, e);
                }
                let leg = k / leg_steps;
                let (path_rad, y) = if leg == 1 {
                    (std::f64::consts::FRAC_PI_2, -(n - line_n))
                } else {
                    (0.0, e - line_e)
                };
                let psi = los.desired_heading(path_rad, y, u, 0.01);
                n += (u * psi.cos() + current[0]) * 0.01;
                e += (u * psi.sin() + current[1]) * 0.01;
                if leg == 2 {
                    peak = peak.max(y.abs());
                }
            }
            peak
        };
        let alos = peak_on_third_leg(DriftCompensation::Adaptive { gain: 4e-4 });
        let ned = peak_on_third_leg(DriftCompensation::Current { gain: 1.2e-3 });
        assert!(ned < 0.35 * alos, "NED {ned:.2} m against ALOS {alos:.2} m");
    }
}
