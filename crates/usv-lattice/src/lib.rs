//! State-lattice planning for surface vessels.
//!
//! - [`lattice`]: the lattice a planner searches: grid resolution, heading set, speed and
//!   curvature levels, and the TOML spec that states them.
//! - [`primitive`]: motion primitives (optimised offline), their swaths, and a primitive set
//!   with its free-space heuristic table ([`primitive::PrimitiveSet`]).
//! - [`search`]: search over the state lattice (A*, weighted A*, ARA*) on a map.
//! - [`generate`]: control-set generation, which builds a [`primitive::PrimitiveSet`] (and
//!   its heuristic table, with the search) from a spec.
//! - [`format`]: primitive files: our `.usvp`, SBPL `.mprim`, Nav2 Smac lattice JSON.
//! - [`map`]: occupancy maps (ROS map_server YAML + PGM/PNG), inflation, distance fields.

pub mod format;
pub mod generate;
pub mod lattice;
pub mod map;
pub mod primitive;
pub mod search;
