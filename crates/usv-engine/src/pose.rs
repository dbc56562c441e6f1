//! Poses in the map frame, as both faces give them.

use serde::{Deserialize, Serialize};

/// A pose in the map frame (x east, y north, metres; heading counter-clockwise from east).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapPose {
    /// East (m).
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
    /// Counter-clockwise from east (rad).
    pub heading_rad: f64,
    /// Speed over ground (m/s; the lattice snaps it to its nearest speed level).
    pub speed_m_s: f64,
}

impl MapPose {
    /// A pose at rest.
    pub fn at_rest(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
            speed_m_s: 0.0,
        }
    }
}
