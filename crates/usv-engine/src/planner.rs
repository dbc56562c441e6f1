//! Planning on a map with a primitive set, in map coordinates: the one place where the CLI
//! and the Python module turn a map, a primitive set and two poses into a path.
//!
//! The lattice frame of the search has its origin at the centre of the map's cell (0, 0)
//! and its axes along the map's grid; this module converts poses both ways, so callers
//! see map-frame metres and radians only.

use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::primitive::swath::swath;
use usv_lattice::primitive::{Pose, PrimitiveSet};
use usv_lattice::search::{
    CostModel, FreeSpaceTable, GoalQuery, HeuristicCache, LatticeGraph, MapObstacles, Plan,
    PoseQuery, Query, SearchConfig, SearchError, SearchMode,
};

use crate::cost::cost_model;
use crate::error::{Error, Field, Result};
use crate::options::{PlanOptions, PlannerOptions, validate_pose};
pub use crate::pose::MapPose;

mod braking;
mod in_traffic;
pub use braking::BRAKING_STEP;
pub use in_traffic::{TargetSeen, TrafficPath, TrafficSummary};

/// The goal position tolerance both faces default to: half a lattice cell diagonal, so
/// that any goal point has a lattice point within reach.
pub fn default_goal_tolerance_m(set: &PrimitiveSet) -> f64 {
    set.spec.resolution_m * std::f64::consts::FRAC_1_SQRT_2
}

/// One primitive of a path: where it starts (map frame) and which primitive it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathStep {
    /// Index of the primitive in its set.
    pub primitive: u32,
    /// Where the primitive starts (map frame).
    pub start: MapPose,
    /// When it starts along the path (s).
    pub start_t_s: f64,
    /// How long it takes (s).
    pub duration_s: f64,
    /// Its length (m).
    pub length_m: f64,
}

/// A planned path in the map frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedPath {
    /// Dense samples (map frame).
    pub poses: Vec<Pose>,
    /// The primitives in order.
    pub steps: Vec<PathStep>,
    /// Search cost (seconds under time costs).
    pub cost: f64,
    /// Time to sail it (s).
    pub duration_s: f64,
    /// Its length (m).
    pub length_m: f64,
    /// States the search expanded.
    pub expansions: u64,
    /// Wall time of the search (s).
    pub planning_time_s: f64,
    /// States the search stored.
    pub states_stored: usize,
    /// The memory the search's structures held (bytes).
    pub search_memory_bytes: usize,
    /// `cost ≤ epsilon_bound × optimal`.
    pub epsilon_bound: f64,
    /// Snapped start − requested start (map frame, metres).
    pub start_snap_m: [f64; 2],
    /// Snapped goal − requested goal (map frame, metres).
    pub goal_snap_m: [f64; 2],
}

/// A map and a primitive set, ready to plan on (and to replan: the goal heuristics are
/// cached).
///
/// ```
/// use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};
/// use usv_engine::bundled;
/// let scenario = bundled::crossing().unwrap();
/// let planner = Planner::new(scenario.map, scenario.primitives, &PlannerOptions::default()).unwrap();
/// let path = planner.plan(&scenario.start, &scenario.goal, &PlanOptions::default()).unwrap();
/// assert!(path.duration_s > 0.0 && path.poses.len() > 2);
/// ```
pub struct Planner {
    set: PrimitiveSet,
    lattice: LatticeGraph,
    obstacles: MapObstacles,
    cache: Mutex<HeuristicCache>,
    /// The set's free-space table, if it belongs to this lattice and cost model.
    free_space: Option<Arc<FreeSpaceTable>>,
}

impl Planner {
    /// Prepares planning with `set` on `map`, inflated by the options' safety margin (on top
    /// of the footprint's own margin), edges priced as the options say.
    pub fn new(map: OccupancyMap, set: PrimitiveSet, options: &PlannerOptions) -> Result<Self> {
        Self::new_cancellable(map, set, options, None)
    }

    /// As [`Self::new`], stopping with [`Error::Cancelled`] once `cancel` is raised (by
    /// another thread: Ctrl-C, `KeyboardInterrupt`). The lattice index polls it once per
    /// primitive, the inflation and the distance field once per row.
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_engine::{bundled, ErrorKind, Planner, PlannerOptions};
    /// let scenario = bundled::crossing().unwrap();
    /// let raised = AtomicBool::new(true);
    /// let e = Planner::new_cancellable(scenario.map, scenario.primitives,
    ///     &PlannerOptions::default(), Some(&raised)).err().unwrap();
    /// assert_eq!(e.kind(), ErrorKind::Cancelled);
    /// ```
    pub fn new_cancellable(
        map: OccupancyMap,
        set: PrimitiveSet,
        options: &PlannerOptions,
        cancel: Option<&AtomicBool>,
    ) -> Result<Self> {
        // `cost_model` checks the turn time and `with_cost_model` the margin, as
        // `PlannerOptions::validate` does for a face that checks before loading files.
        let costs = match &options.nav2 {
            Some(n) => {
                options.check_one_rule()?;
                crate::cost::nav2_cost_model(&set, n, options.cell_cost)?
            }
            None => cost_model(&set, options.sbpl_time_to_turn_45_deg_s, options.cell_cost)?,
        };
        Self::with_cost_model_cancellable(map, set, options.safety_margin_m, &costs, cancel)
    }

    /// As [`Self::new`], pricing the edges with any `costs` (e.g. with penalties).
    pub fn with_cost_model(
        map: OccupancyMap,
        set: PrimitiveSet,
        safety_margin_m: f64,
        costs: &CostModel,
    ) -> Result<Self> {
        Self::with_cost_model_cancellable(map, set, safety_margin_m, costs, None)
    }

    /// As [`Self::with_cost_model`], cancellable as [`Self::new_cancellable`] is.
    pub fn with_cost_model_cancellable(
        map: OccupancyMap,
        set: PrimitiveSet,
        safety_margin_m: f64,
        costs: &CostModel,
        cancel: Option<&AtomicBool>,
    ) -> Result<Self> {
        const DURING: &str = "preparing the planner";
        let cancel = Cancel::new(cancel);
        let cancelled = |_: Cancelled| Error::Cancelled { during: DURING };
        crate::options::non_negative(Field::SafetyMargin, safety_margin_m)?;
        cancel.check().map_err(cancelled)?;
        let swath_m = set.spec.swath_cell_size_m();
        if (map.resolution() - swath_m).abs() > 1e-9 * swath_m {
            return Err(Error::ResolutionMismatch {
                map_m: map.resolution(),
                swath_m,
                set: set.spec.name.clone(),
            });
        }
        // Start and goal are checked against the footprint itself at each heading (the
        // search's default, the cells every move from a state touches, is larger); under
        // SBPL's polygon test against their cell, as SBPL does (its footprint test of a
        // start or goal only warns; its actions test their end cells).
        let footprint = Footprint::new(&set.spec.footprint)?;
        let headings = set.spec.heading_set()?;
        let sbpl_cell_only = costs.sbpl.as_ref().is_some_and(|s| s.collision.is_some());
        let per_heading: Vec<Vec<[i32; 2]>> = (0..headings.len())
            .map(|h| {
                if sbpl_cell_only {
                    return vec![[0, 0]];
                }
                let at = Pose::from_array([0.0, 0.0, headings.angle_rad(h), 0.0, 0.0, 0.0]);
                swath(&[at], &footprint, swath_m)
            })
            .collect();
        let lattice = LatticeGraph::with_swath_resolution_cancellable(&set, costs, swath_m, cancel)
            .map_err(|e| match e {
                SearchError::Cancelled { .. } => Error::Cancelled { during: DURING },
                e => e.into(),
            })?
            .with_footprints(&per_heading)?;
        // The margin is a clearance: the footprint, in free cells only, keeps it from every
        // blocked cell's square (not only from cell centres).
        let map = if safety_margin_m > 0.0 {
            map.inflate_clearance_cancellable(safety_margin_m, cancel)
                .map_err(cancelled)?
        } else {
            map
        };
        // A byte of clearance a cell where the search needs no more (not for a proximity
        // penalty, which prices the exact clearance).
        let obstacles = if costs.proximity_weight > 0.0 {
            MapObstacles::new_cancellable(map, cancel)
        } else {
            MapObstacles::for_search_cancellable(map, lattice.max_clearance_compared(), cancel)
        }
        .map_err(cancelled)?;
        // The set's free-space table only where it was computed for exactly these edges and
        // costs (not under SBPL's cost rule or penalties): never a wrong heuristic.
        let free_space = set.free_space.clone().filter(|t| t.check(&lattice).is_ok());
        Ok(Self {
            set,
            lattice,
            obstacles,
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
    ) -> Result<PlannedPath> {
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
    ) -> Result<PlannedPath> {
        let time_budget = options.validate()?;
        validate_pose(Field::Start, start)?;
        validate_pose(Field::Goal, goal)?;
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
            max_states: options.max_states_usize()?,
            max_memory_bytes: options.max_memory_bytes()?,
            time_budget,
            cancel: options.cancel.clone(),
            ..SearchConfig::default()
        };
        let query = Query {
            start: self.to_lattice(start),
            goal: GoalQuery {
                pose: self.to_lattice(goal),
                position_tolerance_m: options
                    .goal_tolerance_m
                    .unwrap_or_else(|| default_goal_tolerance_m(&self.set)),
                heading_tolerance_rad: options.goal_heading_tolerance_rad,
            },
        };
        let mut planner = usv_lattice::search::LatticeSearch::new(&self.lattice, &self.obstacles)?;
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
