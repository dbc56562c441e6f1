//! Guidance: where the vessel should head to follow a path.
//!
//! - [`path`]: planned poses as a continuous path (arc length, heading, curvature, speed,
//!   time), its legs (sail, pivot) and the projection of a position onto it;
//! - [`los`]: line-of-sight guidance with adaptive (ALOS) or integral (ILOS) drift
//!   compensation;
//! - [`trolley`]: the thesis' trolley steering, a handle from the vessel to the first path
//!   point in its range ahead, and the steering error β.

pub mod los;
pub mod path;
pub mod trolley;
