//! Azimuth thrusters (thesis eq. 2.28–2.30): thruster i at r_i produces the force
//! F_i = f_i (cos α_i, sin α_i, 0) in BODY axes and the moment r_i × F_i, so
//! τ = Σ_i [F_i; r_i × F_i]. Thrust f and azimuth α follow their commands through a
//! first-order lag with magnitude and rate limits:
//!
//! f' = sat_ḟ((sat_f(f_c) − f) / T_f),  α' = sat_α̇((sat_α(α_c) − α) / T_α).
//!
//! α = 0 pushes the vessel ahead; α > 0 turns the thrust towards starboard (with the thruster
//! aft of CO that yaws the bow to port).

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// The parameters of one azimuth thruster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterParams {
    /// A label.
    pub name: String,
    /// Position in BODY axes relative to CO (m; x forward, y starboard, z down).
    pub position_m: [f64; 3],
    /// Largest forward thrust (N).
    pub max_thrust_n: f64,
    /// Largest reverse thrust (N, ≤ 0).
    pub min_thrust_n: f64,
    /// Thrust rate limit (N/s).
    pub thrust_rate_n_s: f64,
    /// Thrust time constant T_f (s).
    pub thrust_time_constant_s: f64,
    /// Azimuth range (rad).
    pub min_angle_rad: f64,
    /// Azimuth range (rad).
    pub max_angle_rad: f64,
    /// Azimuth rate limit (rad/s).
    pub angle_rate_rad_s: f64,
    /// Azimuth time constant T_α (s).
    pub angle_time_constant_s: f64,
}

/// The state (or a command) of one thruster.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ThrusterState {
    /// Thrust (N).
    pub thrust_n: f64,
    /// Azimuth angle (rad).
    pub angle_rad: f64,
}

impl ThrusterParams {
    /// The actuator dynamics (f', α') towards the command.
    ///
    /// ```
    /// use usv_dynamics::thruster::{ThrusterParams, ThrusterState};
    /// let p = ThrusterParams { name: "t".into(), position_m: [-15.0, 0.0, 2.0],
    ///     max_thrust_n: 1e4, min_thrust_n: -1e4, thrust_rate_n_s: 2e3, thrust_time_constant_s: 1.0,
    ///     min_angle_rad: -3.0, max_angle_rad: 3.0, angle_rate_rad_s: 0.2, angle_time_constant_s: 1.0 };
    /// let d = p.rates(&ThrusterState::default(), &ThrusterState { thrust_n: 5e4, angle_rad: 0.1 });
    /// assert_eq!(d.thrust_n, 2e3); // rate-limited
    /// assert!((d.angle_rad - 0.1).abs() < 1e-12); // first-order lag
    /// ```
    #[inline]
    pub fn rates(&self, state: &ThrusterState, command: &ThrusterState) -> ThrusterState {
        let fc = command.thrust_n.clamp(self.min_thrust_n, self.max_thrust_n);
        let ac = command
            .angle_rad
            .clamp(self.min_angle_rad, self.max_angle_rad);
        ThrusterState {
            thrust_n: ((fc - state.thrust_n) / self.thrust_time_constant_s)
                .clamp(-self.thrust_rate_n_s, self.thrust_rate_n_s),
            angle_rad: ((ac - state.angle_rad) / self.angle_time_constant_s)
                .clamp(-self.angle_rate_rad_s, self.angle_rate_rad_s),
        }
    }

    /// The generalised force [F; r × F] of this thruster in state `s`.
    #[inline]
    pub fn force(&self, s: &ThrusterState) -> Vector6<f64> {
        self.force_trig(s.thrust_n, s.angle_rad.sin_cos())
    }

    /// [`Self::force`] from the thrust and (sin α, cos α), for callers that share the sine
    /// and cosine between thrusters at the same azimuth.
    #[inline]
    pub fn force_trig(&self, thrust_n: f64, (sa, ca): (f64, f64)) -> Vector6<f64> {
        // r × F with F_z = 0, written out (the products with F_z are zeros)
        let (fx, fy) = (thrust_n * ca, thrust_n * sa);
        let [x, y, z] = self.position_m;
        Vector6::new(fx, fy, 0.0, -(z * fy), z * fx, x * fy - y * fx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> ThrusterParams {
        ThrusterParams {
            name: "port".into(),
            position_m: [-15.56, -2.7, 2.2],
            max_thrust_n: 3.7e4,
            min_thrust_n: -3.7e4,
            thrust_rate_n_s: 7.4e3,
            thrust_time_constant_s: 1.0,
            min_angle_rad: -std::f64::consts::PI,
            max_angle_rad: std::f64::consts::PI,
            angle_rate_rad_s: 10f64.to_radians(),
            angle_time_constant_s: 1.0,
        }
    }

    #[test]
    fn force_and_moment() {
        let p = p();
        let s = ThrusterState {
            thrust_n: 1000.0,
            angle_rad: std::f64::consts::FRAC_PI_2,
        };
        let t = p.force(&s);
        assert!(t[0].abs() < 1e-9 && (t[1] - 1000.0).abs() < 1e-9);
        // aft thruster pushing to starboard: bow to port (N < 0), roll to port (K < 0, below CO)
        assert!((t[5] - (-15.56 * 1000.0)).abs() < 1e-6);
        assert!((t[3] - (-2.2 * 1000.0)).abs() < 1e-6);
        // ahead: the port thruster (y < 0) yaws the bow to starboard
        let t = p.force(&ThrusterState {
            thrust_n: 1000.0,
            angle_rad: 0.0,
        });
        assert!((t[5] - 2.7 * 1000.0).abs() < 1e-6 && (t[4] - 2.2 * 1000.0).abs() < 1e-6);
    }

    #[test]
    fn limits() {
        let p = p();
        let s = ThrusterState {
            thrust_n: 3.7e4,
            angle_rad: 0.0,
        };
        let d = p.rates(
            &s,
            &ThrusterState {
                thrust_n: 1e9,
                angle_rad: 10.0,
            },
        );
        assert_eq!(d.thrust_n, 0.0); // already at the magnitude limit
        assert!((d.angle_rad - 10f64.to_radians()).abs() < 1e-12);
        let d = p.rates(
            &s,
            &ThrusterState {
                thrust_n: 3.6e4,
                angle_rad: 0.0,
            },
        );
        assert!((d.thrust_n + 1000.0).abs() < 1e-9); // lag: (3.6e4 − 3.7e4)/1 s
    }
}
