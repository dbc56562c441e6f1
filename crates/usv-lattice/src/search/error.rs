//! Why a search failed.

use thiserror::Error;

use crate::primitive::MotionState;

/// The budget of a search that ran out (see [`super::SearchConfig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Budget {
    /// The wall-time budget (`time_budget`), in the 2D heuristic's set-up or in the search.
    Time,
    /// The expansion budget (`max_expansions`).
    Expansions,
    /// The stored-state budget (`max_states`), which bounds the search's memory.
    States,
    /// The memory budget (`max_memory_bytes`): the search stopped before it could hold more
    /// than `limit_bytes`; it held `held_bytes` (its states, index, OPEN and the 2D
    /// heuristic's distances).
    Memory {
        /// The budget, bytes.
        limit_bytes: usize,
        /// What the search held when it stopped, bytes.
        held_bytes: usize,
    },
}

impl std::fmt::Display for Budget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Time => "time",
            Self::Expansions => "expansion",
            Self::States => "stored-state",
            Self::Memory { .. } => "memory",
        })
    }
}

/// The message of a budget error: the wall time only for the time budget, so that a search
/// stopped by a count says the same words (and writes the same bytes) on every run.
fn budget_message(budget: Budget, expansions: u64, states_stored: usize, elapsed_s: f64) -> String {
    let spent = format!("{expansions} expansions and {states_stored} states stored");
    match budget {
        Budget::Time => {
            format!("time budget exhausted after {elapsed_s:.3} s ({spent}), no solution yet")
        }
        Budget::Memory {
            limit_bytes,
            held_bytes,
        } => format!(
            "memory budget exhausted after {spent} ({held_bytes} bytes held, limit \
             {limit_bytes}: the next growth could pass it), no solution yet"
        ),
        _ => format!("{budget} budget exhausted after {spent}, no solution yet"),
    }
}

/// Why a search failed. Each variant carries the facts needed to act on it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SearchError {
    /// The start state's footprint touches an occupied cell.
    #[error("start state is in collision at cell ({}, {})", cell[0], cell[1])]
    StartInCollision {
        /// The first occupied cell of the start footprint.
        cell: [i32; 2],
    },
    /// The goal state's footprint touches an occupied cell.
    #[error("goal state is in collision at cell ({}, {})", cell[0], cell[1])]
    GoalInCollision {
        /// An occupied cell of the goal footprint (or the goal cell).
        cell: [i32; 2],
    },
    /// The start snaps to a cell outside the map.
    #[error("start cell ({}, {}) is outside the {width}×{height} map", cell[0], cell[1])]
    StartOffMap {
        /// The cell the start snaps to.
        cell: [i64; 2],
        /// Map columns.
        width: i32,
        /// Map rows.
        height: i32,
    },
    /// The goal snaps to a cell outside the map.
    #[error("goal cell ({}, {}) is outside the {width}×{height} map", cell[0], cell[1])]
    GoalOffMap {
        /// The cell the goal snaps to.
        cell: [i64; 2],
        /// Map columns.
        width: i32,
        /// Map rows.
        height: i32,
    },
    /// The search space reachable from the start holds no goal state.
    #[error("no path: the search ran out of states after {expansions} expansions")]
    NoPath {
        /// States expanded.
        expansions: u64,
    },
    /// A budget (time, expansions, stored states or memory) ran out before any solution was found.
    #[error("{}", budget_message(*budget, *expansions, *states_stored, *elapsed_s))]
    BudgetExhausted {
        /// Which budget ran out.
        budget: Budget,
        /// States expanded.
        expansions: u64,
        /// States stored when the search stopped.
        states_stored: usize,
        /// Wall time spent (seconds).
        elapsed_s: f64,
    },
    /// The cancellation flag was raised.
    #[error("search cancelled after {expansions} expansions")]
    Cancelled {
        /// States expanded.
        expansions: u64,
    },
    /// The map's cell size differs from the primitive set's swath resolution.
    #[error("primitive set (swath) resolution {lattice_m} m differs from map resolution {map_m} m")]
    ResolutionMismatch {
        /// The lattice's map (swath) cell size.
        lattice_m: f64,
        /// The map's cell size.
        map_m: f64,
    },
    /// No primitive starts at the (snapped) start state.
    #[error(
        "no primitive starts at heading {}, curvature {}, speed {}",
        state.heading, state.curvature, state.speed
    )]
    NoPrimitivesFor {
        /// The snapped start's motion state.
        state: MotionState,
    },
    /// No primitive ends at the (snapped) goal heading and speed.
    #[error("no primitive ends at heading {heading}, speed {speed}")]
    NoPrimitivesInto {
        /// The goal heading index.
        heading: u16,
        /// The goal speed level.
        speed: u8,
    },
    /// The primitive set cannot be searched (the message names the offending primitive).
    #[error("primitive set cannot be searched: {0}")]
    InvalidSet(String),
    /// A query or configuration value is out of range.
    #[error("invalid search input `{field}` = {value}: {reason}")]
    InvalidInput {
        /// The field.
        field: &'static str,
        /// Its value, as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
}
