//! What a search is asked: start and goal poses with tolerances ([`Query`]), which search
//! to run and its budget ([`SearchConfig`]), and how far the snapped states lie from the
//! poses asked for ([`SnapOffset`]).

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// A continuous pose in the lattice frame: metres, with cell `(i, j)` centred on
/// `(i·r, j·r)`; heading counter-clockwise from +x (east).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseQuery {
    /// Position along x (metres, lattice frame).
    pub x_m: f64,
    /// Position along y (metres, lattice frame).
    pub y_m: f64,
    /// Heading (radians, counter-clockwise from +x).
    pub heading_rad: f64,
    /// Speed (m/s, negative when reversing).
    pub speed_m_s: f64,
    /// Path curvature (1/m, positive turning left).
    pub curvature_1_m: f64,
}

impl PoseQuery {
    /// A pose with zero curvature.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64, speed_m_s: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
            speed_m_s,
            curvature_1_m: 0.0,
        }
    }
}

/// The goal: a pose and tolerances. A state is a goal if its speed level is the one nearest
/// the goal speed (any curvature level), its heading is the nearest to the goal heading or
/// within `heading_tolerance_rad` of it, and its cell is the nearest to the goal point or has
/// its centre within `position_tolerance_m` of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalQuery {
    /// The goal pose (its curvature is ignored: any curvature level is a goal).
    pub pose: PoseQuery,
    /// Largest distance (metres) of a goal cell's centre from the goal point (0: the
    /// snapped cell only).
    pub position_tolerance_m: f64,
    /// Largest difference (radians) of a goal heading from the goal heading (0: the
    /// nearest heading only).
    pub heading_tolerance_rad: f64,
}

impl GoalQuery {
    /// A goal without tolerance (the snapped lattice state, any curvature level).
    pub fn exact(pose: PoseQuery) -> Self {
        Self {
            pose,
            position_tolerance_m: 0.0,
            heading_tolerance_rad: 0.0,
        }
    }
}

/// A planning query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Where the search starts (snapped to the nearest lattice state).
    pub start: PoseQuery,
    /// The goal region.
    pub goal: GoalQuery,
}

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SearchMode {
    /// A*: optimal (with re-opening, so an admissible heuristic suffices).
    AStar,
    /// Weighted A* (`f = g + ε·h`, ε ≥ 1) without re-opening closed states, as the first
    /// iteration of SBPL's ARA*: the plan's `epsilon_bound` is computed from OPEN and the
    /// states whose cost improved after they were closed (≤ ε with a consistent heuristic).
    Weighted {
        /// The heuristic's weight ε (≥ 1).
        epsilon: f64,
    },
    /// ARA*: weighted A* from `initial_epsilon`, lowering ε by `decrement` after each
    /// solution down to 1, reusing the search (INCONS); the best solution so far is returned
    /// when the budget runs out.
    Anytime {
        /// ε of the first iteration (≥ 1).
        initial_epsilon: f64,
        /// How much ε drops after each solution (> 0).
        decrement: f64,
    },
}

/// Search configuration.
#[derive(Debug, Clone)]
pub struct SearchConfig {
    /// Which search to run.
    pub mode: SearchMode,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// Stop before storing more than this many states (the search's memory grows with
    /// them: about 50-70 bytes each, see `Plan::memory_bytes`).
    pub max_states: Option<usize>,
    /// Stop before the search could hold more than this many bytes: its states, index and
    /// OPEN (`Plan::memory_bytes`) plus the 2D heuristic's distances. Checked with the
    /// clock; it stops when what it holds plus as much again (the next growth of its arrays
    /// at most doubles each) plus what one check interval can add would pass the limit, so
    /// it never holds more, and may stop at half of it.
    pub max_memory_bytes: Option<usize>,
    /// Stop after this much wall time, counted from the call (checked every
    /// `check_interval` expansions, and every few hundred cells the 2D heuristic settles).
    pub time_budget: Option<Duration>,
    /// Raised by another thread to stop the search (checked every `check_interval`).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Use the search's free-space table (if it has one and the goal region holds at most 16
    /// lattice points, so that a look-up from each stays cheap).
    pub use_table: bool,
    /// Expansions between checks of the clock and the cancellation flag (rounded up to a
    /// power of two).
    pub check_interval: u32,
}

/// A* without budgets, with the table, checking every 64 expansions (a clock read costs
/// about 25 ns, an expansion 0.3-3 µs: the checks cost well under 1 %, and a deadline is
/// noticed within a fraction of a millisecond).
impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            mode: SearchMode::AStar,
            max_expansions: None,
            max_states: None,
            max_memory_bytes: None,
            time_budget: None,
            cancel: None,
            use_table: true,
            check_interval: 64,
        }
    }
}

/// How far the snapped lattice state is from the requested pose (lattice − requested).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SnapOffset {
    /// Along x (metres).
    pub dx_m: f64,
    /// Along y (metres).
    pub dy_m: f64,
    /// Heading (radians, wrapped to ±π).
    pub dheading_rad: f64,
    /// Speed (m/s).
    pub dspeed_m_s: f64,
}
