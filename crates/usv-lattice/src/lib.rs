//! State-lattice planning for surface vessels.
//!
//! - [`lattice`]: the lattice a planner searches: grid resolution, heading set, speed and
//!   curvature levels, and the TOML spec that states them.
//! - [`primitive`]: motion primitives (optimised offline), their swaths, and the control-set
//!   generation that builds a [`primitive::PrimitiveSet`] from a spec.
//! - [`format`]: primitive files: our `.usvp`, SBPL `.mprim`, Nav2 Smac lattice JSON.
//! - [`map`]: occupancy maps (ROS map_server YAML + PGM/PNG), inflation, distance fields.

pub mod format;
pub mod lattice;
pub mod map;
pub mod primitive;
pub mod search;
