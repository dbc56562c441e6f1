//! A plan in the map frame as the path a follower sees in NED, and the vessel's simulated
//! pose back in the map frame.
//!
//! The map frame is x east, y north, heading counter-clockwise from east; the dynamics are
//! NED: north = y, east = x, ψ = π/2 − heading, and a curve to port in the map (κ > 0) is
//! κ < 0 in NED.

use std::f64::consts::FRAC_PI_2;

use usv_dynamics::frames::wrap_angle;
use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::Pose;

use crate::error::{Error, Result};
use crate::pose::MapPose;

/// Consecutive plan poses further apart than this (m) are not one path (the planner samples
/// about every metre).
pub const MAX_POSE_GAP_M: f64 = 10.0;

/// A pose in NED from one in the map frame.
pub fn to_ned(x_m: f64, y_m: f64, heading_rad: f64) -> (f64, f64, f64) {
    (y_m, x_m, wrap_angle(FRAC_PI_2 - heading_rad))
}

/// A pose in the map frame from one in NED.
pub fn to_map(north_m: f64, east_m: f64, psi_rad: f64) -> MapPose {
    MapPose {
        x_m: east_m,
        y_m: north_m,
        heading_rad: wrap_angle(FRAC_PI_2 - psi_rad),
        speed_m_s: 0.0,
    }
}

/// The path of `poses` (map frame) in NED, refusing a plan that leaves `map` or whose poses
/// are far apart.
pub fn reference_path(poses: &[Pose], map: &OccupancyMap) -> Result<ReferencePath> {
    for (index, p) in poses.iter().enumerate() {
        if p.x_m.is_finite() && p.y_m.is_finite() && !map.contains_point(p.x_m, p.y_m) {
            return Err(Error::PlanOffMap {
                index,
                x_m: p.x_m,
                y_m: p.y_m,
            });
        }
    }
    let points = poses
        .iter()
        .map(|p| {
            let (north_m, east_m, heading_rad) = to_ned(p.x_m, p.y_m, p.heading_rad);
            PathPoint {
                north_m,
                east_m,
                heading_rad,
                curvature_1_m: -p.curvature_1_m,
                speed_m_s: p.speed_m_s,
                t_s: p.t_s,
            }
        })
        .collect();
    Ok(ReferencePath::new(points, MAX_POSE_GAP_M)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip() {
        for h in [0.0, 1.0, -2.5, 3.0] {
            let (n, e, psi) = to_ned(3.0, 4.0, h);
            assert_eq!((n, e), (4.0, 3.0));
            let back = to_map(n, e, psi);
            assert!(wrap_angle(back.heading_rad - h).abs() < 1e-12);
        }
        // heading east in the map is ψ = 90° in NED
        assert!((to_ned(0.0, 0.0, 0.0).2 - FRAC_PI_2).abs() < 1e-12);
    }
}
