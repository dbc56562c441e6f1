//! `usv.Planner` and `usv.Path`.

use std::path::PathBuf;
use std::sync::Arc;
use usv_engine::cost::{cell_cost_shape, nav2_options};
use usv_engine::lattice::search::CellCostRule;

use numpy::PyArray2;
use pyo3::prelude::*;
use rayon::prelude::*;

use usv_engine::encounters::{AmongTraffic, Case, SuiteOptions, sail_among};
use usv_engine::follow::{self, FollowOptions};
use usv_engine::lattice::lattice::spec::FootprintSpec;
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::lattice::primitive::Pose;
use usv_engine::lattice::search::HeuristicCache;
use usv_engine::options::validate_pose;
use usv_engine::output::{PlanOutputs, PlanReport, TrafficLayer, write_plan_outputs_among};
use usv_engine::traffic::{Traffic, check_plan_options};
use usv_engine::{Field, MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions, TrafficPath};

use crate::args::count;
use crate::arrays::rows_to_array;
use crate::errors::{engine_error, invalid, to_py};
use crate::follow::{PyFollowRun, RunSettings, VesselArg, replan_options};
use crate::map::PyMap;
use crate::primitives::{PyPrimitiveSet, check_overwrite};
use crate::run::interruptible;
use crate::traffic::{PyTraffic, PyTrafficSummary};

/// A planned path in the map frame.
#[pyclass(name = "Path", module = "usv._usv", frozen)]
pub struct PyPath {
    report: PlanReport,
    /// The (inflated) map it was planned on and the footprint, for the pictures and logs.
    map: Arc<OccupancyMap>,
    footprint: FootprintSpec,
    /// The targets of a plan among traffic, for the pictures, the logs and sailing it.
    traffic: Option<Arc<TrafficLayer>>,
}

impl PyPath {
    fn new(
        path: &PlannedPath,
        start: MapPose,
        goal: MapPose,
        map: Arc<OccupancyMap>,
        footprint: FootprintSpec,
    ) -> Self {
        Self {
            report: PlanReport::new(&Ok(path.clone()), start, goal),
            map,
            footprint,
            traffic: None,
        }
    }

    /// The path as the engine's plan (for sailing it).
    pub(crate) fn planned(&self) -> PlannedPath {
        let r = &self.report;
        PlannedPath {
            poses: r.poses.iter().copied().map(Pose::from_array).collect(),
            steps: r.steps.clone(),
            cost: r.cost.unwrap_or(f64::NAN),
            duration_s: r.duration_s.unwrap_or(f64::NAN),
            length_m: r.length_m.unwrap_or(f64::NAN),
            expansions: r.expansions.unwrap_or(0),
            planning_time_s: r.planning_time_s.unwrap_or(f64::NAN),
            states_stored: r.states_stored.unwrap_or(0),
            search_memory_bytes: r.search_memory_bytes.unwrap_or(0),
            epsilon_bound: r.epsilon_bound.unwrap_or(f64::NAN),
            start_snap_m: r.start_snap_m.unwrap_or([0.0, 0.0]),
            goal_snap_m: r.goal_snap_m.unwrap_or([0.0, 0.0]),
        }
    }

    /// The start the path was planned from (as requested).
    pub(crate) fn start(&self) -> MapPose {
        self.report.start
    }

    /// The goal the path was planned to (as requested).
    pub(crate) fn goal(&self) -> MapPose {
        self.report.goal
    }

    /// The footprint it was planned with.
    pub(crate) fn footprint(&self) -> &FootprintSpec {
        &self.footprint
    }

    /// The targets it was planned among and the start's time on their clock, if any.
    pub(crate) fn traffic_planned_among(&self) -> Option<(Traffic, f64)> {
        self.traffic
            .as_ref()
            .map(|l| (l.truth.clone(), l.start_time_s))
    }

    fn write(&self, outputs: PlanOutputs<'_>) -> PyResult<()> {
        write_plan_outputs_among(
            &self.report,
            &self.map,
            &self.footprint,
            self.traffic.as_deref(),
            outputs,
        )
        .map_err(to_py)
    }
}

#[pymethods]
impl PyPath {
    /// (N, 6) float64 [x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s].
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(py, self.report.poses.iter().copied())
    }

    /// The primitive index of each step (`u32::MAX`: the straight braking fallback of a
    /// plan among traffic, no primitive of the set).
    #[getter]
    fn primitives(&self) -> Vec<u32> {
        self.report.steps.iter().map(|s| s.primitive).collect()
    }

    /// The path's cost (seconds under the default cost model).
    #[getter]
    fn cost(&self) -> f64 {
        self.report.cost.unwrap_or(f64::NAN)
    }

    /// Time to sail it (s).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.report.duration_s.unwrap_or(f64::NAN)
    }

    /// Its length (m).
    #[getter]
    fn length_m(&self) -> f64 {
        self.report.length_m.unwrap_or(f64::NAN)
    }

    /// States the search expanded.
    #[getter]
    fn expansions(&self) -> u64 {
        self.report.expansions.unwrap_or(0)
    }

    /// Wall time of the search (s).
    #[getter]
    fn planning_time_s(&self) -> f64 {
        self.report.planning_time_s.unwrap_or(f64::NAN)
    }

    /// cost ≤ epsilon_bound × the optimal lattice cost.
    #[getter]
    fn epsilon_bound(&self) -> f64 {
        self.report.epsilon_bound.unwrap_or(f64::NAN)
    }

    /// States the search stored.
    #[getter]
    fn states_stored(&self) -> usize {
        self.report.states_stored.unwrap_or(0)
    }

    /// Snapped start − requested start (m).
    #[getter]
    fn start_snap_m(&self) -> (f64, f64) {
        let [x, y] = self.report.start_snap_m.unwrap_or([0.0, 0.0]);
        (x, y)
    }

    /// Reached goal − requested goal (m).
    #[getter]
    fn goal_snap_m(&self) -> (f64, f64) {
        let [x, y] = self.report.goal_snap_m.unwrap_or([0.0, 0.0]);
        (x, y)
    }

    /// A plan among traffic: the targets it saw (encounter, closest approach), its least
    /// separation and the time it waited; None for a static plan.
    #[getter]
    fn traffic(&self) -> Option<PyTrafficSummary> {
        self.report.traffic.as_ref().map(PyTrafficSummary::new)
    }

    /// The report `usv plan --json` writes; also written to `path` if given.
    #[pyo3(signature = (path = None, overwrite = false))]
    fn to_json(&self, path: Option<PathBuf>, overwrite: bool) -> PyResult<String> {
        let text = serde_json::to_string_pretty(&self.report).map_err(invalid)?;
        if let Some(path) = path {
            check_overwrite(&path, overwrite)?;
            self.write(PlanOutputs {
                json: Some(&path),
                ..PlanOutputs::default()
            })?;
        }
        Ok(text)
    }

    /// Writes a Foxglove MCAP (map grid, path poses, footprints).
    #[pyo3(signature = (path, overwrite = false))]
    fn to_mcap(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        check_overwrite(&path, overwrite)?;
        self.write(PlanOutputs {
            mcap: Some(&path),
            ..PlanOutputs::default()
        })
    }

    /// Writes an SVG picture of the map, path, footprints, start and goal.
    #[pyo3(signature = (path, overwrite = false))]
    fn to_svg(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        check_overwrite(&path, overwrite)?;
        self.write(PlanOutputs {
            svg: Some(&path),
            ..PlanOutputs::default()
        })
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.report == other.report && self.footprint == other.footprint && self.map == other.map
    }

    fn __repr__(&self) -> String {
        format!(
            "Path({:.1} s, {:.1} m, cost {:.3}, {} poses)",
            self.duration_s(),
            self.length_m(),
            self.cost(),
            self.report.poses.len()
        )
    }

    /// Rebuilds a path from `__reduce__`'s state (the targets, if it was planned among
    /// traffic: their file's JSON and the start's time on their clock).
    #[staticmethod]
    #[pyo3(signature = (report_json, map, footprint_json, traffic_json = None, traffic_start_time_s = 0.0))]
    fn _from_state(
        report_json: &str,
        map: PyRef<'_, PyMap>,
        footprint_json: &str,
        traffic_json: Option<&str>,
        traffic_start_time_s: f64,
    ) -> PyResult<Self> {
        let traffic = traffic_json
            .map(|text| Traffic::parse(text, std::path::Path::new("<pickle>")).map_err(to_py))
            .transpose()?
            .map(|t| Arc::new(TrafficLayer::planned(&t, traffic_start_time_s)));
        Ok(Self {
            report: serde_json::from_str(report_json).map_err(invalid)?,
            map: map.map.clone(),
            footprint: serde_json::from_str(footprint_json).map_err(invalid)?,
            traffic,
        })
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (String, PyMap, String, Option<String>, f64),
    )> {
        let this = slf.get();
        let among = this.traffic_planned_among();
        Ok((
            slf.get_type().getattr("_from_state")?,
            (
                serde_json::to_string(&this.report).map_err(invalid)?,
                PyMap {
                    map: this.map.clone(),
                },
                serde_json::to_string(&this.footprint).map_err(invalid)?,
                among.as_ref().map(|(t, _)| t.to_json()),
                among.map_or(0.0, |(_, t0)| t0),
            ),
        ))
    }
}

/// A map and a primitive set, ready to plan on (goal heuristics are cached for replanning).
#[pyclass(name = "Planner", module = "usv._usv", frozen)]
pub struct PyPlanner {
    planner: Arc<Planner>,
    set: Py<PyPrimitiveSet>,
    /// The map as given (not inflated): runs are measured on it.
    original_map: Arc<OccupancyMap>,
    options: PlannerOptions,
}

fn map_pose(values: &[f64], field: Field, what: &str) -> PyResult<MapPose> {
    if !(3..=4).contains(&values.len()) {
        return Err(invalid(format!(
            "{what}: expected 3 or 4 numbers (x_m, y_m, heading_rad[, speed_m_s]), got {values:?}"
        )));
    }
    let pose = MapPose {
        x_m: values[0],
        y_m: values[1],
        heading_rad: values[2],
        speed_m_s: values.get(3).copied().unwrap_or(0.0),
    };
    validate_pose(field, &pose).map_err(|e| invalid(format!("{what}: {e}")))?;
    Ok(pose)
}

/// The search settings both `plan` and `plan_many` take.
struct Settings {
    epsilon: f64,
    anytime: bool,
    time_limit: Option<f64>,
    max_expansions: Option<i128>,
    max_states: Option<i128>,
    max_memory_mib: Option<i128>,
    goal_tolerance_m: Option<f64>,
    goal_heading_tolerance_rad: f64,
}

impl PyPlanner {
    fn options(&self, s: &Settings) -> PyResult<PlanOptions> {
        let options = PlanOptions {
            epsilon: s.epsilon,
            anytime: s.anytime,
            time_limit_s: s.time_limit,
            max_expansions: count(Field::MaxExpansions, s.max_expansions)?,
            max_states: count(Field::MaxStates, s.max_states)?,
            max_memory_mib: count(Field::MaxMemory, s.max_memory_mib)?,
            goal_tolerance_m: s.goal_tolerance_m,
            goal_heading_tolerance_rad: s.goal_heading_tolerance_rad,
            cancel: None,
        };
        // The engine checks again in each plan; checking here raises before a batch starts.
        options.validate().map_err(to_py)?;
        Ok(options)
    }

    /// `plan(..., traffic=...)`: among the targets, the GIL released.
    fn plan_among(
        &self,
        py: Python<'_>,
        (start, goal): (MapPose, MapPose),
        options: PlanOptions,
        traffic: Arc<Traffic>,
        start_time_s: f64,
    ) -> PyResult<PyPath> {
        check_plan_options(&options).map_err(|e| engine_error(py, &e))?;
        let planner = self.planner.clone();
        let among = traffic.clone();
        let result = interruptible(py, move |cancel| {
            planner.plan_in_traffic(
                &start,
                &goal,
                &among,
                start_time_s,
                &PlanOptions {
                    cancel: Some(cancel),
                    ..options
                },
            )
        })?;
        match result {
            Ok(found) => Ok(self.path_among(found, (start, goal), &traffic, start_time_s)),
            Err(e) => Err(engine_error(py, &e)),
        }
    }

    /// The `Path` of a plan found among `traffic`, keeping its targets.
    fn path_among(
        &self,
        found: TrafficPath,
        (start, goal): (MapPose, MapPose),
        traffic: &Traffic,
        start_time_s: f64,
    ) -> PyPath {
        let mut path = self.path(&found.path, start, goal);
        path.report = PlanReport::in_traffic(&Ok(found), start, goal, &traffic.options);
        path.traffic = Some(Arc::new(TrafficLayer::planned(traffic, start_time_s)));
        path
    }

    fn path(&self, path: &PlannedPath, start: MapPose, goal: MapPose) -> PyPath {
        PyPath::new(
            path,
            start,
            goal,
            self.planner.shared_map(),
            self.planner.primitive_set().spec.footprint.clone(),
        )
    }
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (map, primitives, *, safety_margin_m = 0.0, sbpl_cost_t45_s = None, cost_weight = 2.0, cost_shape = "linear", nav2_cost = false, non_straight_penalty = None, change_penalty = None, reverse_penalty = None, rotation_penalty = None, retrospective_penalty = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        map: PyRef<'_, PyMap>,
        primitives: Bound<'_, PyPrimitiveSet>,
        safety_margin_m: f64,
        sbpl_cost_t45_s: Option<f64>,
        cost_weight: f64,
        cost_shape: &str,
        nav2_cost: bool,
        non_straight_penalty: Option<f64>,
        change_penalty: Option<f64>,
        reverse_penalty: Option<f64>,
        rotation_penalty: Option<f64>,
        retrospective_penalty: Option<f64>,
    ) -> PyResult<Self> {
        let options = PlannerOptions {
            safety_margin_m,
            sbpl_time_to_turn_45_deg_s: sbpl_cost_t45_s,
            cell_cost: CellCostRule {
                weight: cost_weight,
                shape: cell_cost_shape(cost_shape).map_err(to_py)?,
            },
            nav2: nav2_options(
                nav2_cost,
                [
                    non_straight_penalty,
                    change_penalty,
                    reverse_penalty,
                    rotation_penalty,
                    retrospective_penalty,
                ],
            )
            .map_err(to_py)?,
        };
        options.validate().map_err(to_py)?;
        let set = primitives.get().set.clone();
        let occupancy = map.map.clone();
        // Ctrl-C stops the preparation (distance field, lattice index) as it stops a plan.
        let planner = interruptible(py, |cancel| {
            Planner::new_cancellable(
                (*occupancy).clone(),
                (*set).clone(),
                &options,
                Some(&cancel),
            )
        })?
        .map_err(|e| engine_error(py, &e))?;
        Ok(Self {
            planner: Arc::new(planner),
            set: primitives.unbind(),
            original_map: occupancy,
            options,
        })
    }

    /// The (inflated) map planned on.
    #[getter]
    fn map(&self) -> PyMap {
        PyMap {
            map: self.planner.shared_map(),
        }
    }

    /// The primitive set.
    #[getter]
    fn primitives(&self, py: Python<'_>) -> Py<PyPrimitiveSet> {
        self.set.clone_ref(py)
    }

    /// Plans from `start` to `goal` (map frame; headings in radians, speeds in m/s).
    /// `time_limit` (s) stops the search, the goal heuristic's set-up included, within a
    /// few milliseconds; `max_expansions` and `max_states` (stored states, which bound its
    /// memory) stop it deterministically, as `max_memory_mib` does before the search could
    /// hold more than that many MiB (states, index, OPEN and the 2D heuristic). ARA*
    /// (`anytime=True`) returns its best path so far when a budget runs out; otherwise
    /// `BudgetExhaustedError`.
    ///
    /// `traffic` (a `Traffic`, a list of target dicts, a dict with `targets`, or an (N, 6)
    /// array, see `Traffic.from_array`): plan among these vessels in space and time, the
    /// start at `traffic_start_time_s` on their clock, as `usv plan --traffic` does (no
    /// time limit, ε = 1, no anytime there); the path's `traffic` says what it saw.
    #[pyo3(signature = (start, goal, *, epsilon = 1.0, anytime = false, time_limit = None,
        max_expansions = None, max_states = None, max_memory_mib = None,
        goal_tolerance_m = None, goal_heading_tolerance_rad = 0.0, traffic = None,
        traffic_start_time_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        start: Vec<f64>,
        goal: Vec<f64>,
        epsilon: f64,
        anytime: bool,
        time_limit: Option<f64>,
        max_expansions: Option<i128>,
        max_states: Option<i128>,
        max_memory_mib: Option<i128>,
        goal_tolerance_m: Option<f64>,
        goal_heading_tolerance_rad: f64,
        traffic: Option<&Bound<'_, PyAny>>,
        traffic_start_time_s: f64,
    ) -> PyResult<PyPath> {
        let (start, goal) = (
            map_pose(&start, Field::Start, "start")?,
            map_pose(&goal, Field::Goal, "goal")?,
        );
        let options = self.options(&Settings {
            epsilon,
            anytime,
            time_limit,
            max_expansions,
            max_states,
            max_memory_mib,
            goal_tolerance_m,
            goal_heading_tolerance_rad,
        })?;
        if let Some(traffic) = traffic {
            let traffic = PyTraffic::of(traffic)?;
            return self.plan_among(py, (start, goal), options, traffic, traffic_start_time_s);
        }
        let planner = self.planner.clone();
        let result = interruptible(py, move |cancel| {
            planner.plan(
                &start,
                &goal,
                &PlanOptions {
                    cancel: Some(cancel),
                    ..options
                },
            )
        })?;
        match result {
            Ok(path) => Ok(self.path(&path, start, goal)),
            Err(e) => Err(engine_error(py, &e)),
        }
    }

    /// Plans every (start, goal) pair in parallel; results in order, a failure as its exception.
    /// With `traffic` (as for `plan`), every pair is planned among the same targets, its
    /// start at `traffic_start_time_s` on their clock.
    #[pyo3(signature = (queries, *, epsilon = 1.0, anytime = false, time_limit = None,
        max_expansions = None, max_states = None, max_memory_mib = None,
        goal_tolerance_m = None, goal_heading_tolerance_rad = 0.0, traffic = None,
        traffic_start_time_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn plan_many(
        &self,
        py: Python<'_>,
        queries: Vec<(Vec<f64>, Vec<f64>)>,
        epsilon: f64,
        anytime: bool,
        time_limit: Option<f64>,
        max_expansions: Option<i128>,
        max_states: Option<i128>,
        max_memory_mib: Option<i128>,
        goal_tolerance_m: Option<f64>,
        goal_heading_tolerance_rad: f64,
        traffic: Option<&Bound<'_, PyAny>>,
        traffic_start_time_s: f64,
    ) -> PyResult<Vec<Py<PyAny>>> {
        let pairs = queries
            .iter()
            .enumerate()
            .map(|(i, (s, g))| {
                Ok((
                    map_pose(s, Field::Start, &format!("queries[{i}] start"))?,
                    map_pose(g, Field::Goal, &format!("queries[{i}] goal"))?,
                ))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let options = self.options(&Settings {
            epsilon,
            anytime,
            time_limit,
            max_expansions,
            max_states,
            max_memory_mib,
            goal_tolerance_m,
            goal_heading_tolerance_rad,
        })?;
        let planner = self.planner.clone();
        let jobs = pairs.clone();
        if let Some(traffic) = traffic {
            let traffic = PyTraffic::of(traffic)?;
            check_plan_options(&options).map_err(|e| engine_error(py, &e))?;
            let among = traffic.clone();
            let results: Vec<usv_engine::Result<TrafficPath>> = interruptible(py, move |cancel| {
                let options = PlanOptions {
                    cancel: Some(cancel),
                    ..options
                };
                jobs.par_iter()
                    .map(|(start, goal)| {
                        planner.plan_in_traffic(start, goal, &among, traffic_start_time_s, &options)
                    })
                    .collect()
            })?;
            return results
                .into_iter()
                .zip(&pairs)
                .map(|(result, &poses)| match result {
                    Ok(found) => Ok(Py::new(
                        py,
                        self.path_among(found, poses, &traffic, traffic_start_time_s),
                    )?
                    .into_any()),
                    Err(e) => Ok(engine_error(py, &e).into_value(py).into_any()),
                })
                .collect();
        }
        let results: Vec<usv_engine::Result<PlannedPath>> = interruptible(py, move |cancel| {
            let options = PlanOptions {
                cancel: Some(cancel),
                ..options
            };
            jobs.par_iter()
                .map_init(
                    || HeuristicCache::new(4),
                    |cache, (start, goal)| planner.plan_with_cache(start, goal, &options, cache),
                )
                .collect()
        })?;
        results
            .iter()
            .zip(&pairs)
            .map(|(result, &(start, goal))| match result {
                Ok(path) => Ok(Py::new(py, self.path(path, start, goal))?.into_any()),
                Err(e) => Ok(engine_error(py, e).into_value(py).into_any()),
            })
            .collect()
    }

    /// Sails `path` (planned by this planner) on the planner's map as given (not
    /// inflated), with the footprint as the hull and the footprint's plus the safety margin
    /// as the corridor; replans with this planner when asked.
    ///
    /// `vessel`: a `Vessel` or a preset name. `controller`: "alos" (line of sight with
    /// the adaptive drift estimate), "ilos" (integral LOS), "alos-current" (the drift
    /// learnt as a current in NED), "trolley-pid" (the thesis' follower scaled to
    /// the hull) or "trolley-pid-thesis" (its own gains). `wind`, `current`:
    /// (speed_m_s, direction_deg), compass degrees; the wind blows from, the current
    /// towards its direction. Replanning (from where the vessel will be 5 s ahead) when
    /// |cross-track error| exceeds `replan_cross_track_m`, and at each `(t_s, map)` of
    /// `map_changes` (the map from then on, not inflated; clearances are measured on it);
    /// each replan's search is limited to `replan_time_limit` seconds.
    /// The run steps every `dt_s`, records every `record_interval_s`, has arrived within
    /// `arrival_radius_m` of the path's end, and stops after `time_limit_factor` × the
    /// planned duration + 60 s. The GIL is released while it runs.
    ///
    /// `replan_period_s`: replan every this many seconds too (stitched onto the plan in
    /// force while the vessel tracks it). Among traffic — `traffic` (as for `plan`, with
    /// `traffic_start_time_s`), or by default the targets the path was planned among — the
    /// targets move as given, every replan (each `replan_period_s`, default 5 s) plans among
    /// their prediction from their state then, and the run's `encounter` holds the
    /// measures against them (contacts, closest approaches), as `usv plan --traffic
    /// --follow` does.
    #[pyo3(signature = (path, *, vessel = VesselArg::Preset("gunnerus".into()), controller = "alos",
        wind = None, current = None, replan_cross_track_m = None, map_changes = None,
        replan_time_limit = None, dt_s = 0.01, record_interval_s = 0.1, arrival_radius_m = 3.0,
        time_limit_factor = 2.0, clearance_range_m = 50.0, replan_period_s = None,
        traffic = None, traffic_start_time_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn follow<'py>(
        &self,
        py: Python<'py>,
        path: PyRef<'py, PyPath>,
        vessel: VesselArg<'py>,
        controller: &str,
        wind: Option<Vec<f64>>,
        current: Option<Vec<f64>>,
        replan_cross_track_m: Option<f64>,
        map_changes: Option<Vec<(f64, PyRef<'py, PyMap>)>>,
        replan_time_limit: Option<f64>,
        dt_s: f64,
        record_interval_s: f64,
        arrival_radius_m: f64,
        time_limit_factor: f64,
        clearance_range_m: f64,
        replan_period_s: Option<f64>,
        traffic: Option<&Bound<'py, PyAny>>,
        traffic_start_time_s: Option<f64>,
    ) -> PyResult<PyFollowRun> {
        let among = match (traffic, traffic_start_time_s) {
            (Some(t), t0) => Some(((*PyTraffic::of(t)?).clone(), t0.unwrap_or(0.0))),
            (None, Some(_)) => {
                return Err(invalid("traffic_start_time_s: needs traffic="));
            }
            (None, None) => path.traffic_planned_among(),
        };
        let settings = RunSettings {
            vessel,
            controller,
            wind,
            current,
            dt_s,
            record_interval_s,
            arrival_radius_m,
            time_limit_factor,
            clearance_range_m,
        };
        let (model, mut options) = settings.build()?;
        options.replan = replan_options(replan_cross_track_m, map_changes, replan_period_s)?;
        let plan_options = PlanOptions {
            time_limit_s: replan_time_limit,
            ..PlanOptions::default()
        };
        plan_options
            .validate()
            .map_err(|e| invalid(format!("replan_time_limit: {e}")))?;
        let (plan, start, goal) = (path.planned(), path.start(), path.goal());
        drop(path);
        let planner = self.planner.clone();
        let map = self.original_map.clone();
        let planner_options = self.options.clone();
        let Some((traffic, t0)) = among else {
            let run = interruptible(py, move |cancel| {
                let options = FollowOptions {
                    cancel: Some(cancel),
                    ..options
                };
                follow::sail_planned(
                    &model,
                    &planner,
                    &planner_options,
                    &plan_options,
                    &plan,
                    goal,
                    &map,
                    &options,
                )
            })?
            .map_err(|e| engine_error(py, &e))?;
            return Ok(PyFollowRun::new(run));
        };
        check_plan_options(&plan_options).map_err(|e| engine_error(py, &e))?;
        let case = Case {
            name: "path".into(),
            map_path: Default::default(),
            start,
            goal,
            truth: traffic.from_clock(t0).map_err(to_py)?,
        };
        let suite = SuiteOptions {
            closed_loop: true,
            replan_period_s: replan_period_s.unwrap_or(SuiteOptions::default().replan_period_s),
            follow: options,
            plan_options: plan_options.clone(),
            planner_options: planner_options.clone(),
            ..SuiteOptions::default()
        };
        suite.validate().map_err(to_py)?;
        let case_planner = AmongTraffic {
            options: plan_options,
        };
        let sailed = interruptible(py, move |cancel| {
            let (mut suite, mut case_planner) = (suite, case_planner);
            suite.follow.cancel = Some(cancel.clone());
            case_planner.options.cancel = Some(cancel);
            sail_among(&case, &planner, &case_planner, &model, &map, &suite, &plan)
                .map(|s| (s, case))
        })?
        .map_err(|e| engine_error(py, &e))?;
        let (sailed, case) = sailed;
        Ok(PyFollowRun::among(sailed, &case.truth))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let set = self.set.get();
        let _ = py;
        format!(
            "Planner({}×{} map, {:?} with {} primitives)",
            self.planner.map().width(),
            self.planner.map().height(),
            set.set.spec.name,
            set.set.primitives.len()
        )
    }
}
