//! The lattice's kinematic model x' = v cos ψ, y' = v sin ψ, ψ' = v κ, and the limits on
//! speed, curvature, curvature rate and acceleration that the model analysis derives from the
//! dynamic model ([`crate::analysis`]).

use serde::{Deserialize, Serialize};

/// A planar pose (x, y, ψ) in the planning frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
}

/// The kinematic model's derivative (x', y', ψ') at speed v and curvature κ.
///
/// ```
/// use usv_dynamics::kinematic::{derivative, Pose2};
/// let d = derivative(&Pose2::default(), 2.0, 0.1);
/// assert_eq!(d, (2.0, 0.0, 0.2));
/// ```
pub fn derivative(p: &Pose2, speed_m_s: f64, curvature_1_m: f64) -> (f64, f64, f64) {
    let (s, c) = p.heading_rad.sin_cos();
    (speed_m_s * c, speed_m_s * s, speed_m_s * curvature_1_m)
}

/// Exact integration along an arc of constant curvature κ for arc length `s_m`.
///
/// ```
/// use usv_dynamics::kinematic::{arc, Pose2};
/// let p = arc(&Pose2::default(), 0.2, std::f64::consts::PI * 5.0); // half circle, r = 5 m
/// assert!((p.y_m - 10.0).abs() < 1e-9 && p.x_m.abs() < 1e-9);
/// ```
pub fn arc(p: &Pose2, curvature_1_m: f64, s_m: f64) -> Pose2 {
    let psi1 = p.heading_rad + curvature_1_m * s_m;
    if curvature_1_m.abs() < 1e-12 {
        let (s, c) = p.heading_rad.sin_cos();
        return Pose2 {
            x_m: p.x_m + s_m * c,
            y_m: p.y_m + s_m * s,
            heading_rad: psi1,
        };
    }
    Pose2 {
        x_m: p.x_m + (psi1.sin() - p.heading_rad.sin()) / curvature_1_m,
        y_m: p.y_m - (psi1.cos() - p.heading_rad.cos()) / curvature_1_m,
        heading_rad: psi1,
    }
}

/// The limits at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedLimits {
    /// Speed over ground v (m/s).
    pub speed_m_s: f64,
    /// Largest sustained turn rate r_max(v) (rad/s).
    pub max_turn_rate_rad_s: f64,
    /// κ_max(v) = r_max(v)/v (1/m); at v = 0 the limit of r/v for v → 0.
    pub max_curvature_1_m: f64,
    /// A bound on |dκ/ds| (1/m²) from the fastest yaw-rate build-up at this speed:
    /// ṙ_max / v². `None` at v = 0.
    pub max_curvature_rate_1_m2: Option<f64>,
    /// Largest forward acceleration at this speed, full thrust ahead (m/s²).
    pub max_accel_m_s2: f64,
    /// Largest deceleration at this speed, full thrust astern (m/s², positive).
    pub max_decel_m_s2: f64,
}

/// Everything the lattice needs to know about the vessel's manoeuvrability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeLimits {
    pub vessel: String,
    pub top_speed_m_s: f64,
    /// Ascending in speed, from 0 to the top speed.
    pub per_speed: Vec<SpeedLimits>,
    /// The steady yaw rate turning on the spot with differential thrust (rad/s; see
    /// [`crate::analysis::turn_on_the_spot`]); 0 if the vessel cannot.
    #[serde(default)]
    pub turn_on_the_spot_rad_s: f64,
}

impl LatticeLimits {
    /// κ_max at speed v, interpolated linearly between table speeds (0 above the top speed).
    ///
    /// ```
    /// use usv_dynamics::kinematic::{LatticeLimits, SpeedLimits};
    /// let row = |v: f64, k: f64| SpeedLimits { speed_m_s: v, max_turn_rate_rad_s: k * v,
    ///     max_curvature_1_m: k, max_curvature_rate_1_m2: None, max_accel_m_s2: 0.1, max_decel_m_s2: 0.1 };
    /// let l = LatticeLimits { vessel: "x".into(), top_speed_m_s: 2.0,
    ///     per_speed: vec![row(0.0, 0.2), row(2.0, 0.0)], turn_on_the_spot_rad_s: 0.0 };
    /// assert!((l.max_curvature_at(1.0) - 0.1).abs() < 1e-12);
    /// ```
    pub fn max_curvature_at(&self, speed_m_s: f64) -> f64 {
        self.interpolate(speed_m_s, |r| r.max_curvature_1_m)
    }

    /// r_max at speed v, interpolated.
    pub fn max_turn_rate_at(&self, speed_m_s: f64) -> f64 {
        self.interpolate(speed_m_s, |r| r.max_turn_rate_rad_s)
    }

    /// The |dκ/ds| bound at speed v (1/m²), interpolated between the table speeds that have
    /// one. Below the lowest such speed (the table has none at v = 0, where ṙ/v² grows
    /// without bound) it is that speed's value, the smaller one; `None` above the top speed
    /// or if the table has none.
    pub fn max_curvature_rate_at(&self, speed_m_s: f64) -> Option<f64> {
        let rows: Vec<(f64, f64)> = self
            .per_speed
            .iter()
            .filter_map(|r| r.max_curvature_rate_1_m2.map(|k| (r.speed_m_s, k)))
            .collect();
        let last = rows.last()?;
        if speed_m_s > last.0 {
            return None;
        }
        let i = rows.partition_point(|r| r.0 < speed_m_s);
        if i == 0 {
            return Some(rows[0].1);
        }
        let (a, b) = (rows[i - 1], rows[i]);
        Some(a.1 + (speed_m_s - a.0) / (b.0 - a.0) * (b.1 - a.1))
    }

    /// The largest forward acceleration at speed v (m/s², interpolated; 0 above the top
    /// speed).
    pub fn max_accel_at(&self, speed_m_s: f64) -> f64 {
        self.interpolate(speed_m_s, |r| r.max_accel_m_s2)
    }

    /// The largest deceleration at speed v (m/s², positive, interpolated; 0 above the top
    /// speed).
    pub fn max_decel_at(&self, speed_m_s: f64) -> f64 {
        self.interpolate(speed_m_s, |r| r.max_decel_m_s2)
    }

    /// Whether a constant-curvature motion at speed v and curvature κ is within the limits.
    pub fn is_feasible(&self, speed_m_s: f64, curvature_1_m: f64) -> bool {
        speed_m_s.abs() <= self.top_speed_m_s + 1e-9
            && curvature_1_m.abs() <= self.max_curvature_at(speed_m_s.abs())
    }

    fn interpolate(&self, v: f64, f: impl Fn(&SpeedLimits) -> f64) -> f64 {
        let rows = &self.per_speed;
        match rows.len() {
            0 => 0.0,
            _ if v <= rows[0].speed_m_s => f(&rows[0]),
            _ if v > rows[rows.len() - 1].speed_m_s => 0.0,
            _ => {
                let i = rows.partition_point(|r| r.speed_m_s < v).max(1);
                let (a, b) = (&rows[i - 1], &rows[i]);
                let w = (v - a.speed_m_s) / (b.speed_m_s - a.speed_m_s);
                f(a) + w * (f(b) - f(a))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_matches_numerical_integration() {
        let p0 = Pose2 {
            x_m: 1.0,
            y_m: -2.0,
            heading_rad: 0.4,
        };
        let (v, k) = (3.0, -0.07);
        let mut p = p0;
        let dt = 1e-4;
        for _ in 0..100_000 {
            let d = derivative(&p, v, k);
            let mid = Pose2 {
                x_m: p.x_m + 0.5 * dt * d.0,
                y_m: p.y_m + 0.5 * dt * d.1,
                heading_rad: p.heading_rad + 0.5 * dt * d.2,
            };
            let d = derivative(&mid, v, k);
            p = Pose2 {
                x_m: p.x_m + dt * d.0,
                y_m: p.y_m + dt * d.1,
                heading_rad: p.heading_rad + dt * d.2,
            };
        }
        let e = arc(&p0, k, v * 10.0);
        assert!(
            (e.x_m - p.x_m).abs() < 1e-6
                && (e.y_m - p.y_m).abs() < 1e-6
                && (e.heading_rad - p.heading_rad).abs() < 1e-9
        );
    }
}
