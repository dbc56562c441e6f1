//! Helpers shared by the integration tests (each test binary uses some of them).
#![allow(dead_code)]

use std::path::PathBuf;

use usv_engine::{MapPose, PlannedPath};

/// A path inside the repository.
pub fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A map-frame pose at rest, heading in degrees (as the CLI takes it).
pub fn pose(x: f64, y: f64, heading_deg: f64) -> MapPose {
    MapPose {
        x_m: x,
        y_m: y,
        heading_rad: heading_deg.to_radians(),
        speed_m_s: 0.0,
    }
}

/// Where a dense re-check places the footprint along a path: every sample and 8 linear
/// sub-steps between each pair, as (x_m, y_m, heading_rad).
pub fn placements(path: &PlannedPath) -> Vec<(f64, f64, f64)> {
    let mut placements = Vec::new();
    for w in path.poses.windows(2) {
        for k in 0..8 {
            let f = f64::from(k) / 8.0;
            placements.push((
                w[0].x_m + f * (w[1].x_m - w[0].x_m),
                w[0].y_m + f * (w[1].y_m - w[0].y_m),
                w[0].heading_rad + f * (w[1].heading_rad - w[0].heading_rad),
            ));
        }
    }
    if let Some(last) = path.poses.last() {
        placements.push((last.x_m, last.y_m, last.heading_rad));
    }
    placements
}
