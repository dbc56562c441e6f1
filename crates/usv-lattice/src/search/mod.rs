//! Search over the state lattice: an implicit graph (states are made when reached, never
//! enumerated), A*, weighted A* and an anytime (ARA*-style) mode, swath collision checks with a
//! clearance early-out, and admissible heuristics.
//!
//! # Frames and units
//!
//! Search coordinates are the map's cell indices `(col, row)`: cell `(i, j)` is centred on
//! `(i·r, j·r)` metres, `r` the map resolution, which must equal the primitive set's swath
//! resolution (`footprint.swath_resolution_m`, by default the lattice `resolution_m`;
//! [`SearchError::ResolutionMismatch`] otherwise). When the lattice is `m` times coarser than
//! its swaths, lattice points are the cells whose indices are multiples of `m`. Continuous
//! poses ([`PoseQuery`]) are in metres in that frame (the map adapter adds the map origin).
//!
//! # Pieces
//!
//! - [`Obstacles`]: what the search needs of a map (occupancy, clearance); [`GridObstacles`]
//!   is a plain implementation (a `Vec<bool>` and an exact Euclidean distance transform).
//! - [`Lattice`]: a [`crate::primitive::PrimitiveSet`] pre-indexed by start state, with
//!   edge costs under a [`CostModel`], swath reaches and start/goal footprints.
//! - [`FreeSpaceTable`]: the free-space lattice cost-to-go within a window (serialisable).
//! - [`HeuristicCache`]: the obstacle-aware 2D heuristic per goal, reused across replans.
//! - [`Planner::plan`]: runs a [`Query`] under a [`SearchConfig`] and returns a [`Plan`].
//!
//! # Heuristic
//!
//! `h(s) = max(h_2d(cell), h_table(s), h_euclid(s))`, each admissible:
//!
//! - `h_2d`: a backward Dijkstra from the goal cells over a *relaxation* of the lattice that
//!   forgets heading, curvature and speed ([`Relaxation`]). By default: from any cell, any
//!   displacement `(dx, dy)` that some primitive makes, at the cheapest cost of such a
//!   primitive, allowed when the cells common to the swaths of all primitives with that
//!   displacement are free. Every lattice path maps to a relaxed path of no greater cost, so
//!   `h_2d` is admissible and consistent, and it sees obstacles (a cell it cannot reach cannot
//!   be reached by the lattice either: such states are pruned). A plain 8-connected grid
//!   distance would not be admissible: the octile distance of a (2, 1) move (2.414) exceeds
//!   its Euclidean length (2.236); [`Relaxation::Grid16`] is a scaled 16-connected grid that
//!   is. The Dijkstra runs on demand (a bucket queue; cells are settled when first asked
//!   for) and is cached per goal in the [`HeuristicCache`].
//! - `h_table`: the exact free-space lattice cost within a window (capped so that it stays a
//!   lower bound for paths that leave the window); used only when the goal tolerance is zero.
//! - `h_euclid`: the Euclidean distance (less the goal tolerance) times the smallest cost per
//!   metre of displacement of any primitive (1 / top speed for time costs).
//!
//! Because `h_table` is not consistent at its window edge, A* and weighted A* re-open closed
//! states whose cost improves (so A* is optimal and weighted A* within ε with an admissible
//! heuristic); the anytime mode defers such states to INCONS as ARA* does, and its final
//! ε = 1 iteration re-opens, so it ends optimal too.

mod engine;
mod heap;
mod heuristic;
mod index;
mod lattice;
mod map_obstacles;
mod obstacles;
mod open;
pub mod synthetic;

pub use engine::{
    GoalQuery, PathSample, Plan, PlanEdge, Planner, PoseQuery, Query, SearchConfig, SearchMode,
    SnapOffset,
};
pub use heuristic::{FreeSpaceTable, HeuristicCache, TableError};
pub use lattice::{
    CostModel, Edge, Lattice, LatticeState, Relaxation, SbplCost, StateKey, SwathGroup,
};
pub use map_obstacles::MapObstacles;
pub use obstacles::{GridObstacles, Obstacles};

use thiserror::Error;

use crate::primitive::StartState;

/// Why a search failed. Each variant carries the facts needed to act on it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SearchError {
    /// The start state's footprint touches an occupied cell.
    #[error("start state is in collision at cell ({}, {})", cell[0], cell[1])]
    StartInCollision { cell: [i32; 2] },
    /// The goal state's footprint touches an occupied cell.
    #[error("goal state is in collision at cell ({}, {})", cell[0], cell[1])]
    GoalInCollision { cell: [i32; 2] },
    /// The start snaps to a cell outside the map.
    #[error("start cell ({}, {}) is outside the {width}×{height} map", cell[0], cell[1])]
    StartOffMap {
        cell: [i64; 2],
        width: i32,
        height: i32,
    },
    /// The goal snaps to a cell outside the map.
    #[error("goal cell ({}, {}) is outside the {width}×{height} map", cell[0], cell[1])]
    GoalOffMap {
        cell: [i64; 2],
        width: i32,
        height: i32,
    },
    /// The search space reachable from the start holds no goal state.
    #[error("no path: the search ran out of states after {expansions} expansions")]
    NoPath { expansions: u64 },
    /// The time or expansion budget ran out before any solution was found.
    #[error("budget exhausted after {expansions} expansions and {elapsed_s:.3} s, no solution yet")]
    BudgetExhausted { expansions: u64, elapsed_s: f64 },
    /// The cancellation flag was raised.
    #[error("search cancelled after {expansions} expansions")]
    Cancelled { expansions: u64 },
    /// The map's cell size differs from the primitive set's swath resolution.
    #[error("primitive set (swath) resolution {lattice_m} m differs from map resolution {map_m} m")]
    ResolutionMismatch { lattice_m: f64, map_m: f64 },
    /// No primitive starts at the (snapped) start state.
    #[error(
        "no primitive starts at heading {}, curvature {}, speed {}",
        state.heading, state.curvature, state.speed
    )]
    NoPrimitivesFor { state: StartState },
    /// No primitive ends at the (snapped) goal heading and speed.
    #[error("no primitive ends at heading {heading}, speed {speed}")]
    NoPrimitivesInto { heading: u16, speed: u8 },
    /// The primitive set cannot be searched (the message names the offending primitive).
    #[error("primitive set cannot be searched: {0}")]
    InvalidSet(String),
    /// A query or configuration value is out of range.
    #[error("invalid search input `{field}` = {value}: {reason}")]
    InvalidInput {
        field: &'static str,
        value: String,
        reason: &'static str,
    },
}
