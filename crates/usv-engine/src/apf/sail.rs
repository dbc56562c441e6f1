//! A potential-field path as a plan the closed-loop follower can sail: the polyline's
//! points with headings, curvatures, and a speed profile from rest to rest.

use serde::{Deserialize, Serialize};

use usv_dynamics::frames::wrap_angle;
use usv_lattice::primitive::Pose;

use super::descend::ApfPath;
use crate::error::{Error, Field, Result};

/// How fast a potential-field path is sailed: a cruise speed reached and left with a
/// constant acceleration (the field has no speeds of its own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SailProfile {
    /// Cruise speed (m/s).
    pub speed_m_s: f64,
    /// Acceleration and deceleration (m/s²).
    pub acceleration_m_s2: f64,
    /// The curvature is the heading change over this many steps either side (the raw
    /// polyline turns in one-step kinks).
    pub curvature_window: usize,
}

impl Default for SailProfile {
    /// The shipped set's manoeuvring speed, 2 m/s, at 0.05 m/s².
    fn default() -> Self {
        Self {
            speed_m_s: 2.0,
            acceleration_m_s2: 0.05,
            curvature_window: 5,
        }
    }
}

/// The poses of `path` (map frame) to sail: heading along the polyline, curvature from the
/// heading change over the profile's window, speed `min(v, √(2as), √(2a(L − s)))`, and the
/// time it takes. Refuses a path of one point (nothing to sail) and a bad profile.
///
/// ```
/// use usv_engine::apf::{self, ApfOptions, SailProfile};
/// use usv_engine::{bundled, MapPose};
/// let map = bundled::crossing().unwrap().map;
/// let path = apf::plan_on_map(&map, &MapPose::at_rest(300.0, 150.0, 0.0),
///     &MapPose::at_rest(300.0, 250.0, 0.0), &ApfOptions::default()).unwrap();
/// let poses = apf::reference_poses(&path, &SailProfile::default()).unwrap();
/// assert_eq!(poses.len(), path.points.len());
/// assert!(poses[0].speed_m_s == 0.0 && poses.last().unwrap().speed_m_s == 0.0);
/// assert!(poses.windows(2).all(|w| w[1].t_s > w[0].t_s));
/// ```
pub fn reference_poses(path: &ApfPath, profile: &SailProfile) -> Result<Vec<Pose>> {
    for (field, v) in [
        (Field::SailSpeed, profile.speed_m_s),
        (Field::SailAcceleration, profile.acceleration_m_s2),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidValue {
                field,
                value: v.to_string(),
                reason: "must be finite and > 0",
            });
        }
    }
    let pts = &path.points;
    let n = pts.len();
    if n < 2 {
        return Err(usv_dynamics::guidance::path::PathError::TooShort { count: n }.into());
    }
    let seg: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]))
        .collect();
    let mut s = vec![0.0; n];
    for i in 1..n {
        s[i] = s[i - 1] + (pts[i][0] - pts[i - 1][0]).hypot(pts[i][1] - pts[i - 1][1]);
    }
    let total = s[n - 1];
    let heading = |i: usize| seg[i.min(n - 2)];
    let k = profile.curvature_window.max(1);
    let (v, a) = (profile.speed_m_s, profile.acceleration_m_s2);
    let mut poses = Vec::with_capacity(n);
    let mut t = 0.0;
    let mut prev_speed = 0.0;
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(k), (i + k).min(n - 1));
        let curvature = if s[hi] > s[lo] {
            // the heading change summed step by step (no wrap across ±π)
            let turn: f64 = (lo..hi.min(n - 1))
                .filter(|&j| j + 1 < n - 1)
                .map(|j| wrap_angle(seg[j + 1] - seg[j]))
                .sum();
            turn / (s[hi] - s[lo])
        } else {
            0.0
        };
        let speed = v
            .min((2.0 * a * s[i]).sqrt())
            .min((2.0 * a * (total - s[i]).max(0.0)).sqrt());
        if i > 0 {
            let ds = s[i] - s[i - 1];
            t += ds / ((speed + prev_speed) / 2.0).max(1e-9);
        }
        prev_speed = speed;
        poses.push(Pose {
            x_m: pts[i][0],
            y_m: pts[i][1],
            heading_rad: heading(i),
            curvature_1_m: curvature,
            speed_m_s: speed,
            t_s: t,
        });
    }
    Ok(poses)
}
