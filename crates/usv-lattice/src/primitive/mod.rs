//! Motion primitives: short trajectories between lattice states, optimised offline.
//!
//! A primitive starts at the origin of a cell (its reference point on the cell's lattice
//! point) with a given heading, curvature and speed level, and ends exactly on another
//! lattice point, `end.dx_cells, end.dy_cells` away, at a heading, curvature and speed
//! level. Its poses are relative to the start lattice point, in metres, map frame.

pub mod footprint;
pub mod free_space;
pub mod optimise;
pub mod speed_profile;
pub mod swath;
pub mod symmetry;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::lattice::LatticeSpec;
use crate::search::SbplCollision;
use free_space::FreeSpaceTable;

/// A local motion state: indices into the lattice's heading set, into the curvature levels
/// of its speed level, and into the speed levels. Where a primitive starts (and, with its
/// end cell, where one ends), and the non-positional part of every lattice state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct MotionState {
    /// Index into the lattice's heading set.
    pub heading: u16,
    /// Index into the curvature levels (`curvatures_1_m`) of speed level `speed`.
    pub curvature: u8,
    /// Index into the spec's speed levels.
    pub speed: u8,
}

/// Where a primitive ends, relative to its start cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct EndState {
    /// End lattice point minus start lattice point along x, in lattice cells.
    pub dx_cells: i32,
    /// End lattice point minus start lattice point along y, in lattice cells.
    pub dy_cells: i32,
    /// Index into the lattice's heading set.
    pub heading: u16,
    /// Index into the curvature levels of speed level `speed`.
    pub curvature: u8,
    /// Index into the spec's speed levels.
    pub speed: u8,
}

/// One sampled pose along a primitive or a path (map frame, metres, radians, seconds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x (east), metres.
    pub x_m: f64,
    /// y (north), metres.
    pub y_m: f64,
    /// Heading, counter-clockwise from east (continuous along a primitive, not wrapped).
    pub heading_rad: f64,
    /// Path curvature, 1/m (positive turning left).
    pub curvature_1_m: f64,
    /// Speed along the path, m/s (negative when reversing, 0 turning on the spot).
    pub speed_m_s: f64,
    /// Time since the start of the primitive or path, seconds.
    pub t_s: f64,
}

impl Pose {
    /// `[x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s]`, the order every file and
    /// face of the project uses.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.x_m,
            self.y_m,
            self.heading_rad,
            self.curvature_1_m,
            self.speed_m_s,
            self.t_s,
        ]
    }

    /// The inverse of [`Pose::to_array`].
    pub fn from_array([x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s]: [f64; 6]) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
            curvature_1_m,
            speed_m_s,
            t_s,
        }
    }
}

/// A motion primitive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Primitive {
    /// The state it starts at (on the origin of its start cell).
    pub start: MotionState,
    /// The state it ends at, relative to its start cell.
    pub end: EndState,
    /// Curvature at equally spaced knots along the arc length (linear between knots);
    /// empty for a turn on the spot or a primitive read from a file without controls.
    pub curvature_knots_1_m: Vec<f64>,
    /// Path length (0 for a turn on the spot).
    pub length_m: f64,
    /// Time to sail it under the speed profile.
    pub duration_s: f64,
    /// Search cost under the default cost model: the time in seconds plus the spec's
    /// weighted terms (see [`crate::lattice::spec::CostSpec`]) for a generated primitive;
    /// `cost_multiplier × duration_s` for one imported from SBPL (so that planning on time
    /// keeps SBPL's weighting of the primitive).
    pub cost: f64,
    /// SBPL's `additionalactioncostmult` (≥ 1): the factor SBPL's cost rule
    /// ([`crate::search::SbplCost`]) multiplies this primitive's cost by. 1 for generated
    /// and Nav2 primitives; an `.mprim` file's value for its primitives, written back
    /// unchanged. Stated here rather than recovered from `cost / duration_s`, which would
    /// invent multipliers for weighted sets.
    #[serde(default = "one")]
    pub cost_multiplier: u32,
    /// Dense samples from start to end, spacing ≤ resolution / 4; the first pose is the
    /// start state at the origin, the last one the end state.
    pub poses: Vec<Pose>,
    /// Cells (relative to the start cell) that the footprint touches along the primitive,
    /// sorted, without duplicates.
    /// Lattice points are cell centres: cell `(i, j)` spans `i·r ± r/2`, `j·r ± r/2`, `r` the
    /// spec's swath cell size (see the [`swath`] module).
    pub swath: Vec<[i32; 2]>,
}

/// The multiplier of a primitive that states none (serde default).
fn one() -> u32 {
    1
}

/// A lattice spec and its primitives, ordered by start state, then end state, and the
/// free-space heuristic table computed for them (if any).
#[derive(Debug, Clone, PartialEq)]
pub struct PrimitiveSet {
    /// The lattice the primitives connect (their state indices refer to its sets).
    pub spec: LatticeSpec,
    /// The primitives, by start state, then end state for generated sets.
    pub primitives: Vec<Primitive>,
    /// The free-space cost-to-go table of the set's lattice under the default cost model
    /// (edges priced by `Primitive::cost`, swaths at the spec's swath resolution), as
    /// [`generate`](crate::generate::generate) computes it and the `.usvp` `HEUR` section stores
    /// it. Planners use it only where [`FreeSpaceTable::check`] accepts it for their lattice
    /// (so never under another cost model or after the primitives change); shared, since
    /// it can hold megabytes.
    pub free_space: Option<Arc<FreeSpaceTable>>,
    /// SBPL's test of a polygon robot, for a set read with an SBPL environment and a polygon
    /// footprint ([`crate::format::apply_sbpl_rule`]): a search under SBPL's cost rule tests
    /// and prices its edges by it (see [`crate::search::SbplCollision`]); under any other
    /// cost model the swaths, which hold every cell SBPL may check, are used. Not written to
    /// files.
    pub sbpl_collision: Option<Arc<SbplCollision>>,
}

impl PrimitiveSet {
    /// A set without a heuristic table.
    pub fn new(spec: LatticeSpec, primitives: Vec<Primitive>) -> Self {
        Self {
            spec,
            primitives,
            free_space: None,
            sbpl_collision: None,
        }
    }
}
