//! Helpers shared by the integration tests (each test binary uses some of them).
#![allow(dead_code)]

use std::path::PathBuf;

use usv_engine::MapPose;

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
