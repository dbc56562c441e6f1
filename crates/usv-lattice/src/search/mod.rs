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
//! - [`LatticeGraph`]: a [`crate::primitive::PrimitiveSet`] pre-indexed by local
//!   (heading, curvature, speed) state ([`crate::primitive::MotionState`]), with edge costs
//!   under a [`CostModel`], swath reaches and probe groups ([`SwathGroup`]) and start/goal
//!   footprints; its states are [`LatticeState`]s, packed in [`StateKey`]s.
//! - [`FreeSpaceTable`]: the free-space lattice cost-to-go within a window. Its data and byte
//!   codec live with the primitive set ([`crate::primitive::free_space`]); computing it on a
//!   [`LatticeGraph`] and checking it against one are here.
//! - [`HeuristicCache`]: the obstacle-aware 2D heuristic per goal, reused across replans.
//! - [`LatticeSearch::plan`]: runs a [`Query`] under a [`SearchConfig`] and returns a
//!   [`Plan`].
//!
//! # Files
//!
//! `state` (states and keys), `cost` (the cost model), `swath_check` (swath reaches, boxes
//! and probe groups), `relaxation` (what the 2D heuristic relaxes the lattice to), `local_states`
//! (the dense index of (heading, curvature, speed) states), `graph` ([`LatticeGraph`]), `heuristic_2d` (the on-demand 2D Dijkstra) and `radix_queue` (its
//! queue once aimed), `heuristic_cache`,
//! `free_space` (computing and checking the table), `query` (what a search is asked),
//! `goal` (snapping, the goal region and its seeds), `transition_bound` (the cost of speed
//! and heading changes the position heuristics forget), `plan` (what it returns), `run` (the
//! search loop), `lattice_search` ([`LatticeSearch`]: set-up and the anytime iterations),
//! `index`, `open` and `heap` (the state index and open list the loop runs on), `obstacles`
//! and `map_obstacles` (what the search needs of a map), `nav2_cost` (Nav2's
//! Smac lattice rule, its incoming-turn classes and the edges it prices) and, with the `test-support`
//! feature, `synthetic` (small synthetic primitive sets for tests and benches).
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
//!   lower bound for paths that leave the window), the least over the goal region's lattice
//!   points; used when the region holds at most 16 of them.
//! - `h_euclid`: the Euclidean distance (less the goal tolerance) times the smallest cost per
//!   metre of displacement of any primitive (1 / top speed for time costs).
//! - `h_2d` and `h_euclid` each plus what they forget: the least cost, beyond their own
//!   pricing of moves, of the changes of speed and heading from the state's local state to
//!   a goal one (`transition_bound`: accelerating from rest to cruise and back costs minutes
//!   on a ferry, which a 2D heuristic alone never sees).
//!
//! The 2D Dijkstra is aimed at the start (a reverse resumable A*): it settles a band around
//! the route rather than a disc around the goal, and a state's 2D value is settled only as
//! far as the search front needs (a lower bound beyond it, looked at again when the state is
//! popped).
//!
//! Because `h_table` is not consistent at its window edge, A* re-opens closed states whose
//! cost improves (so it is optimal with an admissible heuristic); weighted A* and the
//! anytime mode defer such states to INCONS as ARA* does (weighted A* as SBPL's first ARA*
//! iteration: far fewer expansions, its bound computed from OPEN and INCONS), and the
//! anytime mode's final ε = 1 iteration re-opens, so it ends optimal.
//!
//! On a graded map an edge costs its base cost times a multiplier ≥ 1 that is 1 on free
//! cells ([`CostModel`]): the heuristics, built from the base costs, stay admissible.

#![warn(missing_docs)]

mod cost;
mod endpoint;
mod error;
mod fast_hash;
mod free_space;
mod goal;
mod graph;
mod heap;
mod heuristic_2d;
mod heuristic_cache;
mod index;
mod lattice_search;
mod local_states;
mod map_obstacles;
mod nav2_cost;
mod obstacles;
mod open;
mod plan;
mod query;
mod radix_queue;
mod relaxation;
mod run;
mod sbpl_rule;
mod sipp;
mod state;
mod swath_check;
#[cfg(any(test, feature = "test-support"))]
pub mod synthetic;
mod time_obstacles;
mod transition_bound;

/// The free-space heuristic table and its errors (defined with the primitive set; see
/// [`crate::primitive::free_space`]).
pub use crate::primitive::free_space::{FreeSpaceTable, TableError};
pub use cost::{CellCostRule, CellCostShape, CostModel, SbplCost};
pub use endpoint::{Endpoint, check_free, check_on_map};
pub use error::{Budget, SearchError};
pub use graph::{Edge, LatticeGraph};
pub use heuristic_cache::HeuristicCache;
pub use lattice_search::LatticeSearch;
pub use map_obstacles::{CLEARANCE_CELLS_MAX, MapObstacles};
pub use nav2_cost::{
    Nav2CellRule, Nav2Class, Nav2Cost, Nav2Motion, Nav2MotionKind, ROTATION_LENGTH_M, nav2_motion,
};
pub use obstacles::{BLOCKED, GridObstacles, Obstacles};
pub use plan::{PathSample, Plan, PlanEdge};
pub use query::{GoalQuery, PoseQuery, Query, SearchConfig, SearchMode, SnapOffset};
pub use relaxation::Relaxation;
pub use sbpl_rule::SbplCollision;
pub use sipp::{SippConfig, SippSearch, TimedPlan};
pub use state::{LatticeState, StateKey};
pub use swath_check::SwathGroup;
pub use time_obstacles::TimeObstacles;
