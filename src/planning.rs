//! Planning on a map with a primitive set, in map coordinates: the one place where the CLI
//! and the Python module turn a map, a primitive set and two poses into a path.
//!
//! The lattice frame of the search has its origin at the centre of the map's cell (0, 0)
//! and its axes along the map's grid; this module converts poses both ways, so callers
//! see map-frame metres and radians only.

use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::primitive::swath::swath;
use usv_lattice::primitive::{Pose, PrimitiveSet};
use usv_lattice::search::{
    CostModel, FreeSpaceTable, GoalQuery, HeuristicCache, Lattice, MapObstacles, Plan, PoseQuery,
    Query, SearchConfig, SearchError, SearchMode,
};

/// Why planning could not start or did not find a path.
#[derive(Debug, Error)]
pub enum PlanningError {
    /// The map, the set or a setting cannot be used together.
    #[error("{0}")]
    Setup(String),
    /// The search itself failed (no path, budget, collision at start or goal, ...).
    #[error(transparent)]
    Search(#[from] SearchError),
}

/// A pose in the map frame (x east, y north, metres; heading counter-clockwise from east).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapPose {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    pub speed_m_s: f64,
}

/// SBPL's cost rule for `set` (SBPL's xytheta environment: `ceil(1000 · max(length /
/// nominal speed, Δθ · t45 / (π/4))) · additionalactioncostmult`): the nominal speed is the
/// set's first moving speed level, and each primitive's multiplier its `cost_multiplier`.
pub fn sbpl_costs(set: &PrimitiveSet, time_to_turn_45_deg_s: f64) -> CostModel {
    let nominal = set
        .spec
        .speeds
        .iter()
        .map(|s| s.speed_m_s.abs())
        .find(|&v| v > 0.0)
        .unwrap_or(1.0);
    let mut costs = CostModel::sbpl(nominal, time_to_turn_45_deg_s);
    if let Some(sbpl) = costs.sbpl.as_mut() {
        sbpl.multipliers = set.primitives.iter().map(|p| p.cost_multiplier).collect();
    }
    costs
}

/// The cost model both faces plan with: time (the set's own costs), or SBPL's rule when a
/// time to turn 45° on the spot is given (see [`sbpl_costs`]).
pub fn cost_model(
    set: &PrimitiveSet,
    sbpl_time_to_turn_45_deg_s: Option<f64>,
) -> Result<CostModel, PlanningError> {
    match sbpl_time_to_turn_45_deg_s {
        None => Ok(CostModel::default()),
        Some(t45) if t45.is_finite() && t45 >= 0.0 => Ok(sbpl_costs(set, t45)),
        Some(t45) => Err(PlanningError::Setup(format!(
            "SBPL cost: time to turn 45° on the spot = {t45} s: must be finite and ≥ 0"
        ))),
    }
}

/// The goal position tolerance both faces default to: half a lattice cell diagonal, so
/// that any goal point has a lattice point within reach.
pub fn default_goal_tolerance_m(set: &PrimitiveSet) -> f64 {
    set.spec.resolution_m * std::f64::consts::FRAC_1_SQRT_2
}

/// How to search.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Heuristic inflation: 1 is optimal, ε > 1 returns a path within ε × optimal.
    pub epsilon: f64,
    /// Run anytime (ARA*): start at `epsilon`, improve towards 1 until the budget ends.
    pub anytime: bool,
    pub time_limit_s: Option<f64>,
    pub max_expansions: Option<u64>,
    /// A goal cell within this distance of the goal point counts (0: the snapped cell).
    pub goal_tolerance_m: f64,
    /// A goal heading within this of the goal heading counts (0: the nearest heading).
    pub goal_heading_tolerance_rad: f64,
    /// Raised by another thread (Ctrl-C, KeyboardInterrupt) to stop the search.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            epsilon: 1.0,
            anytime: false,
            time_limit_s: None,
            max_expansions: None,
            goal_tolerance_m: 0.0,
            goal_heading_tolerance_rad: 0.0,
            cancel: None,
        }
    }
}

/// One primitive of a path: where it starts (map frame) and which primitive it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathStep {
    pub primitive: u32,
    pub start: MapPose,
    pub start_t_s: f64,
    pub duration_s: f64,
    pub length_m: f64,
}

/// A planned path in the map frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedPath {
    /// Dense samples (map frame).
    pub poses: Vec<Pose>,
    pub steps: Vec<PathStep>,
    pub cost: f64,
    pub duration_s: f64,
    pub length_m: f64,
    pub expansions: u64,
    pub planning_time_s: f64,
    /// States the search stored, and the memory its structures held.
    pub states_stored: usize,
    pub search_memory_bytes: usize,
    /// `cost ≤ epsilon_bound × optimal`.
    pub epsilon_bound: f64,
    /// Snapped start − requested start (map frame): metres, radians.
    pub start_snap_m: [f64; 2],
    pub goal_snap_m: [f64; 2],
}

/// A map and a primitive set, ready to plan on (and to replan: the goal heuristics are
/// cached).
pub struct MapPlanner {
    set: PrimitiveSet,
    lattice: Lattice,
    obstacles: MapObstacles,
    cache: Mutex<HeuristicCache>,
    /// The set's free-space table, if it belongs to this lattice and cost model.
    free_space: Option<Arc<FreeSpaceTable>>,
}

impl MapPlanner {
    /// Prepares planning with `set` on `map`, inflated by `safety_margin_m` (on top of the
    /// footprint's own margin).
    pub fn new(
        map: OccupancyMap,
        set: PrimitiveSet,
        safety_margin_m: f64,
    ) -> Result<Self, PlanningError> {
        Self::with_costs(map, set, safety_margin_m, &CostModel::default())
    }

    /// As [`Self::new`], pricing the edges with `costs` (e.g. SBPL's cost rule).
    pub fn with_costs(
        map: OccupancyMap,
        set: PrimitiveSet,
        safety_margin_m: f64,
        costs: &CostModel,
    ) -> Result<Self, PlanningError> {
        let swath_m = set.spec.swath_cell_size_m();
        if (map.resolution() - swath_m).abs() > 1e-9 * swath_m {
            return Err(PlanningError::Setup(format!(
                "the map has {} m cells but the primitive set `{}` has swaths at {} m: use a map at {} m or a set made for {} m",
                map.resolution(),
                set.spec.name,
                swath_m,
                swath_m,
                map.resolution()
            )));
        }
        // Start and goal are checked against the footprint itself at each heading (the
        // search's default, the cells every move from a state touches, is larger).
        let footprint =
            Footprint::new(&set.spec.footprint).map_err(|e| PlanningError::Setup(e.to_string()))?;
        let headings = set
            .spec
            .heading_set()
            .map_err(|e| PlanningError::Setup(e.to_string()))?;
        let per_heading: Vec<Vec<[i32; 2]>> = (0..headings.len())
            .map(|h| {
                let at = Pose::from_array([0.0, 0.0, headings.angle_rad(h), 0.0, 0.0, 0.0]);
                swath(&[at], &footprint, swath_m)
            })
            .collect();
        let lattice =
            Lattice::with_swath_resolution(&set, costs, swath_m)?.with_footprints(&per_heading)?;
        let map = if safety_margin_m > 0.0 {
            map.inflate(safety_margin_m)
        } else {
            map
        };
        // The set's free-space table only where it was computed for exactly these edges and
        // costs (not under SBPL's cost rule or penalties): never a wrong heuristic.
        let free_space = set.free_space.clone().filter(|t| t.check(&lattice).is_ok());
        Ok(Self {
            set,
            lattice,
            obstacles: MapObstacles::new(map),
            cache: Mutex::new(HeuristicCache::new(8)),
            free_space,
        })
    }

    /// The free-space heuristic table the planner uses: the set's, if it belongs to the
    /// planner's lattice and cost model (see [`FreeSpaceTable::check`]).
    pub fn free_space_table(&self) -> Option<&FreeSpaceTable> {
        self.free_space.as_deref()
    }

    /// The primitive set.
    pub fn primitive_set(&self) -> &PrimitiveSet {
        &self.set
    }

    /// The (inflated) map planned on.
    pub fn map(&self) -> &OccupancyMap {
        self.obstacles.map()
    }

    /// The (inflated) map planned on, shared (a path keeps it for its pictures and logs).
    pub fn shared_map(&self) -> Arc<OccupancyMap> {
        self.obstacles.shared_map()
    }

    fn to_lattice(&self, p: &MapPose) -> PoseQuery {
        let map = self.obstacles.map();
        let r = map.resolution();
        let (gx, gy) = map.point_to_grid(p.x_m, p.y_m);
        PoseQuery::new(
            (gx - 0.5) * r,
            (gy - 0.5) * r,
            p.heading_rad - map.origin().yaw_rad,
            p.speed_m_s,
        )
    }

    fn to_map(&self, x_m: f64, y_m: f64, heading_rad: f64) -> (f64, f64, f64) {
        let map = self.obstacles.map();
        let r = map.resolution();
        let (x, y) = map.grid_to_point(x_m / r + 0.5, y_m / r + 0.5);
        (x, y, heading_rad + map.origin().yaw_rad)
    }

    /// Plans from `start` to `goal` (map frame). Callable from several threads at once:
    /// the first uses the planner's goal cache, the others plan beside it.
    pub fn plan(
        &self,
        start: &MapPose,
        goal: &MapPose,
        options: &PlanOptions,
    ) -> Result<PlannedPath, PlanningError> {
        // Another thread planning on this planner holds the shared cache: plan beside it
        // with a cache of its own rather than wait for it.
        match self.cache.try_lock() {
            Ok(mut cache) => self.plan_with_cache(start, goal, options, &mut cache),
            Err(std::sync::TryLockError::Poisoned(poisoned)) => {
                self.plan_with_cache(start, goal, options, &mut poisoned.into_inner())
            }
            Err(std::sync::TryLockError::WouldBlock) => {
                self.plan_with_cache(start, goal, options, &mut HeuristicCache::new(1))
            }
        }
    }

    /// As [`Self::plan`], with a caller's heuristic cache (for planning in parallel).
    pub fn plan_with_cache(
        &self,
        start: &MapPose,
        goal: &MapPose,
        options: &PlanOptions,
        cache: &mut HeuristicCache,
    ) -> Result<PlannedPath, PlanningError> {
        if !(options.epsilon.is_finite() && options.epsilon >= 1.0) {
            return Err(PlanningError::Setup(format!(
                "epsilon = {}: must be finite and ≥ 1",
                options.epsilon
            )));
        }
        let mode = match (options.anytime, options.epsilon) {
            (true, e) if e > 1.0 => SearchMode::Anytime {
                initial_epsilon: e,
                decrement: ((e - 1.0) / 4.0).max(0.1),
            },
            (_, e) if e > 1.0 => SearchMode::Weighted { epsilon: e },
            _ => SearchMode::AStar,
        };
        let config = SearchConfig {
            mode,
            max_expansions: options.max_expansions,
            time_budget: options.time_limit_s.map(Duration::from_secs_f64),
            cancel: options.cancel.clone(),
            ..SearchConfig::default()
        };
        let query = Query {
            start: self.to_lattice(start),
            goal: GoalQuery {
                pose: self.to_lattice(goal),
                position_tolerance_m: options.goal_tolerance_m,
                heading_tolerance_rad: options.goal_heading_tolerance_rad,
            },
        };
        let mut planner = usv_lattice::search::Planner::new(&self.lattice, &self.obstacles)?;
        if let Some(table) = &self.free_space {
            planner = planner.with_table(table)?;
        }
        let plan = planner.plan(&query, &config, cache)?;
        Ok(self.path_of(&plan, start, goal))
    }

    fn path_of(&self, plan: &Plan, start: &MapPose, goal: &MapPose) -> PlannedPath {
        let poses: Vec<Pose> = plan
            .samples(&self.set)
            .iter()
            .map(|s| {
                let (x, y, heading) = self.to_map(s.x_m, s.y_m, s.heading_rad);
                Pose {
                    x_m: x,
                    y_m: y,
                    heading_rad: heading,
                    ..*s
                }
            })
            .collect();
        let r = self.obstacles.map().resolution();
        let mut t = 0.0;
        let mut length = 0.0;
        let steps = plan
            .edges
            .iter()
            .map(|e| {
                let p = &self.set.primitives[e.primitive as usize];
                let first = p.poses.first().copied().unwrap_or(Pose {
                    x_m: 0.0,
                    y_m: 0.0,
                    heading_rad: 0.0,
                    curvature_1_m: 0.0,
                    speed_m_s: 0.0,
                    t_s: 0.0,
                });
                let (x, y, heading) = self.to_map(
                    f64::from(e.state.col) * r,
                    f64::from(e.state.row) * r,
                    first.heading_rad,
                );
                let step = PathStep {
                    primitive: e.primitive,
                    start: MapPose {
                        x_m: x,
                        y_m: y,
                        heading_rad: heading,
                        speed_m_s: first.speed_m_s,
                    },
                    start_t_s: t,
                    duration_s: p.duration_s,
                    length_m: p.length_m,
                };
                t += p.duration_s;
                length += p.length_m;
                step
            })
            .collect();
        let first = poses.first().copied();
        let last = poses.last().copied();
        let snap =
            |p: Option<Pose>, q: &MapPose| p.map_or([0.0, 0.0], |p| [p.x_m - q.x_m, p.y_m - q.y_m]);
        PlannedPath {
            start_snap_m: snap(first, start),
            goal_snap_m: snap(last, goal),
            duration_s: last.map_or(0.0, |p| p.t_s),
            poses,
            steps,
            cost: plan.cost,
            length_m: length,
            expansions: plan.expansions,
            planning_time_s: plan.planning_time_s,
            states_stored: plan.states_stored,
            search_memory_bytes: plan.memory_bytes,
            epsilon_bound: plan.epsilon_bound,
        }
    }
}
