//! Closed-loop runs: `Planner.follow`, `usv.sail` and `usv.FollowRun`.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use usv_engine::dynamics::follower::FollowerMode;
use usv_engine::dynamics::model::Model;
use usv_engine::dynamics::vessel::Vessel;
use usv_engine::encounters::{ClosedLoopResult, SailedAmong};
use usv_engine::follow::{FollowOptions, FollowRun, MapChange, ReplanOptions};
use usv_engine::follow::{FollowerChoice, environment_from_compass};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::lattice::primitive::Pose;
use usv_engine::output::{FollowOutputs, TrafficLayer, write_follow_outputs_among};
use usv_engine::traffic::Traffic;

use crate::arrays::rows_to_array;
use crate::errors::{invalid, to_py};
use crate::map::PyMap;
use crate::planner::PyPath;
use crate::vessel::PyVessel;

/// A vessel: a `Vessel`, or the name of a preset.
#[derive(FromPyObject)]
pub enum VesselArg<'py> {
    Vessel(PyRef<'py, PyVessel>),
    Preset(String),
}

impl VesselArg<'_> {
    fn vessel(&self) -> PyResult<Vessel> {
        match self {
            Self::Vessel(v) => Ok(v.vessel.clone()),
            Self::Preset(name) => Vessel::preset(name).map_err(|e| invalid(format!("vessel: {e}"))),
        }
    }
}

/// `(speed_m_s, direction_deg)` → (speed, radians); the engine validates the values.
fn speed_direction(value: Option<Vec<f64>>, what: &str) -> PyResult<Option<(f64, f64)>> {
    match value.as_deref() {
        None => Ok(None),
        Some(&[speed, direction_deg]) => Ok(Some((speed, direction_deg))),
        Some(v) => Err(invalid(format!(
            "{what}: expected (speed_m_s, direction_deg), got {} values",
            v.len()
        ))),
    }
}

fn non_negative(value: f64, what: &str) -> PyResult<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(format!("{what} = {value}: must be finite and ≥ 0")))
    }
}

/// The settings `Planner.follow` and `usv.sail` share.
pub struct RunSettings<'py, 'a> {
    pub vessel: VesselArg<'py>,
    pub controller: &'a str,
    pub wind: Option<Vec<f64>>,
    pub current: Option<Vec<f64>>,
    pub dt_s: f64,
    pub record_interval_s: f64,
    pub arrival_radius_m: f64,
    pub time_limit_factor: f64,
    pub clearance_range_m: f64,
}

impl RunSettings<'_, '_> {
    /// The model and the run's options (validated by the engine).
    pub fn build(&self) -> PyResult<(Model, FollowOptions)> {
        let vessel = self.vessel()?;
        let follower = FollowerChoice::from_name(self.controller)
            .map_err(to_py)?
            .config(&vessel);
        let wind = speed_direction(self.wind.clone(), "wind")?;
        let current = speed_direction(self.current.clone(), "current")?;
        let options = FollowOptions {
            follower,
            environment: environment_from_compass(wind, current),
            dt_s: self.dt_s,
            record_interval_s: self.record_interval_s,
            arrival_radius_m: self.arrival_radius_m,
            time_limit_factor: self.time_limit_factor,
            clearance_range_m: self.clearance_range_m,
            ..FollowOptions::default()
        };
        options.validate().map_err(to_py)?;
        let model = Model::new(vessel).map_err(to_py)?;
        Ok((model, options))
    }

    fn vessel(&self) -> PyResult<Vessel> {
        self.vessel.vessel()
    }
}

/// Replanning from `replan_cross_track_m` and `map_changes`, if either asks for it.
pub fn replan_options(
    cross_track_m: Option<f64>,
    map_changes: Option<Vec<(f64, PyRef<'_, PyMap>)>>,
    period_s: Option<f64>,
) -> PyResult<Option<ReplanOptions>> {
    let changes = map_changes
        .unwrap_or_default()
        .into_iter()
        .enumerate()
        .map(|(i, (t_s, map))| {
            Ok(MapChange {
                t_s: non_negative(t_s, &format!("map_changes[{i}] t_s"))?,
                map: Arc::clone(&map.map),
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    if cross_track_m.is_none() && changes.is_empty() && period_s.is_none() {
        return Ok(None);
    }
    let options = ReplanOptions {
        cross_track_threshold_m: cross_track_m,
        map_changes: changes,
        period_s,
        ..ReplanOptions::default()
    };
    options.validate().map_err(to_py)?;
    Ok(Some(options))
}

/// Plan poses from a `Path` or an (N, 6) array.
#[derive(FromPyObject)]
pub enum PathArg<'py> {
    Path(PyRef<'py, PyPath>),
    Poses(Vec<Vec<f64>>),
}

/// Poses `[x, y, heading, curvature, speed, t]` from rows, checked for shape.
fn poses_of_rows(rows: &[Vec<f64>]) -> PyResult<Vec<Pose>> {
    if rows.len() < 2 {
        return Err(invalid(format!(
            "path: expected at least 2 poses, got {}",
            rows.len()
        )));
    }
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let a: [f64; 6] = r.as_slice().try_into().map_err(|_| {
                invalid(format!(
                    "path[{i}]: expected 6 numbers (x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s), got {}",
                    r.len()
                ))
            })?;
            Ok(Pose::from_array(a))
        })
        .collect()
}

/// Hull vertices `(x_m, y_m)`, checked for shape (the engine checks the outline).
fn hull_points(rows: &[Vec<f64>]) -> PyResult<Vec<[f64; 2]>> {
    rows.iter()
        .enumerate()
        .map(|(i, r)| match r[..] {
            [x, y] => Ok([x, y]),
            _ => Err(invalid(format!(
                "hull[{i}]: expected 2 numbers (x_m, y_m), got {}",
                r.len()
            ))),
        })
        .collect()
}

/// Sails `path` on `map` (as given: pass the map the clearances are measured on)
/// without a planner, so without replanning.
///
/// `path`: a `Path`, or (N, 6) poses [x_m, y_m, heading_rad, curvature_1_m, speed_m_s,
/// t_s]. `hull`: the outline in BODY axes (x forward, y to port; m), default a `Path`'s
/// footprint (needed for an array). `margin_m`: the corridor kept clear on each side,
/// default a `Path`'s footprint margin, else 2 m. The other settings as in
/// `Planner.follow`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (map, path, *, hull = None, margin_m = None, vessel = VesselArg::Preset("gunnerus".into()),
    controller = "alos", wind = None, current = None, dt_s = 0.01, record_interval_s = 0.1,
    arrival_radius_m = 3.0, time_limit_factor = 2.0, clearance_range_m = 50.0))]
#[allow(clippy::too_many_arguments)]
pub fn sail<'py>(
    py: Python<'py>,
    map: PyRef<'py, PyMap>,
    path: PathArg<'py>,
    hull: Option<Vec<Vec<f64>>>,
    margin_m: Option<f64>,
    vessel: VesselArg<'py>,
    controller: &str,
    wind: Option<Vec<f64>>,
    current: Option<Vec<f64>>,
    dt_s: f64,
    record_interval_s: f64,
    arrival_radius_m: f64,
    time_limit_factor: f64,
    clearance_range_m: f64,
) -> PyResult<PyFollowRun> {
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
    let (poses, footprint) = match &path {
        PathArg::Path(p) => (p.planned().poses, Some(p.footprint().clone())),
        PathArg::Poses(rows) => (poses_of_rows(rows)?, None),
    };
    let hull_m: Vec<[f64; 2]> = match (hull, &footprint) {
        (Some(h), _) => hull_points(&h)?,
        (None, Some(f)) => f.polygon_m.clone(),
        (None, None) => {
            return Err(invalid(
                "hull: needed to sail an array of poses (a Path brings its footprint)",
            ));
        }
    };
    let (model, mut options) = settings.build()?;
    options.margin_m = match (margin_m, &footprint) {
        (Some(m), _) => non_negative(m, "margin_m")?,
        (None, Some(f)) => f.margin_m,
        (None, None) => options.margin_m,
    };
    let map: Arc<OccupancyMap> = Arc::clone(&map.map);
    let run = crate::run::without_gil(py, || {
        usv_engine::follow::sail(&model, &poses, &map, &hull_m, &options)
    })?
    .map_err(to_py)?;
    Ok(PyFollowRun::new(run))
}

/// A closed-loop run: what the vessel sailed, against which plans, and its measures.
///
/// Arrays have one row per recorded sample (N = `len(run)`), every `record_interval_s`
/// plus the instant of arrival; positions and headings are in the map frame (x east,
/// y north, headings counter-clockwise from east). Equal runs compare equal; a run pickles.
#[pyclass(name = "FollowRun", module = "usv._usv", frozen)]
pub struct PyFollowRun {
    run: FollowRun,
    /// A run among traffic: the targets' motion and the measures against them.
    among: Option<Among>,
}

/// What a run among traffic keeps: the targets (clock 0 at the run's start) and the
/// measures against them.
struct Among {
    truth: Traffic,
    encounter: ClosedLoopResult,
}

impl Among {
    /// The targets for the pictures and logs.
    fn layer(&self, run: &FollowRun) -> TrafficLayer {
        TrafficLayer::sailed(&self.truth, run)
    }
}

impl PyFollowRun {
    pub fn new(run: FollowRun) -> Self {
        Self { run, among: None }
    }

    /// A run among `truth`'s targets (clock 0 at the run's start).
    pub fn among(sailed: SailedAmong, truth: &Traffic) -> Self {
        Self {
            run: sailed.run,
            among: Some(Among {
                truth: truth.clone(),
                encounter: sailed.result,
            }),
        }
    }

    fn column<'py, F: Fn(&usv_engine::follow::FollowSample) -> T, T: numpy::Element>(
        &self,
        py: Python<'py>,
        f: F,
    ) -> Bound<'py, PyArray1<T>> {
        self.run
            .samples
            .iter()
            .map(f)
            .collect::<Array1<T>>()
            .into_pyarray(py)
    }
}

fn mode_name(mode: FollowerMode) -> &'static str {
    match mode {
        FollowerMode::Sailing => "sailing",
        FollowerMode::Pivoting => "pivoting",
        FollowerMode::Holding => "holding",
    }
}

#[pymethods]
impl PyFollowRun {
    /// The vessel reached the path's end (within the arrival radius).
    #[getter]
    fn arrived(&self) -> bool {
        self.run.metrics.arrived
    }

    /// When it arrived (s from the start), or None.
    #[getter]
    fn arrival_time_s(&self) -> Option<f64> {
        self.run.metrics.arrival_time_s
    }

    /// When the plan said it would arrive (s): the last plan's start plus its duration.
    #[getter]
    fn planned_arrival_s(&self) -> f64 {
        self.run.metrics.planned_arrival_s
    }

    /// (arrival − planned) / planned, or None if it did not arrive.
    #[getter]
    fn arrival_error(&self) -> Option<f64> {
        self.run.metrics.arrival_error
    }

    /// Root mean square of the cross-track error (m).
    #[getter]
    fn cross_track_rms_m(&self) -> f64 {
        self.run.metrics.cross_track_rms_m
    }

    /// Largest |cross-track error| (m).
    #[getter]
    fn cross_track_max_m(&self) -> f64 {
        self.run.metrics.cross_track_max_m
    }

    /// Root mean square of heading − path direction while sailing (rad).
    #[getter]
    fn heading_error_rms_rad(&self) -> f64 {
        self.run.metrics.heading_error_rms_rad
    }

    /// Largest |heading − path direction| while sailing (rad).
    #[getter]
    fn heading_error_max_rad(&self) -> f64 {
        self.run.metrics.heading_error_max_rad
    }

    /// Smallest distance between the hull and an obstacle (m; capped at the clearance range).
    #[getter]
    fn min_clearance_m(&self) -> f64 {
        self.run.metrics.min_clearance_m
    }

    /// How many times the hull touched an obstacle (contacts, not samples).
    #[getter]
    fn collisions(&self) -> usize {
        self.run.metrics.collisions
    }

    /// The corridor the plan kept clear on each side of the path (m).
    #[getter]
    fn margin_m(&self) -> f64 {
        self.run.metrics.margin_m
    }

    /// The largest cross-track error exceeded the margin.
    #[getter]
    fn left_margin(&self) -> bool {
        self.run.metrics.left_margin
    }

    /// Fraction of control steps with a thruster at a limit.
    #[getter]
    fn saturation_fraction(&self) -> f64 {
        self.run.metrics.saturation_fraction
    }

    /// Distance sailed over ground (m).
    #[getter]
    fn sailed_length_m(&self) -> f64 {
        self.run.metrics.sailed_length_m
    }

    /// Replans done.
    #[getter]
    fn replans(&self) -> usize {
        self.run.metrics.replans
    }

    /// Simulated time (s).
    #[getter]
    fn simulated_s(&self) -> f64 {
        self.run.metrics.simulated_s
    }

    /// Wall time of the run (s).
    #[getter]
    fn wall_time_s(&self) -> f64 {
        self.run.metrics.wall_time_s
    }

    /// The worst that applies: "collided", "left_margin", "not_arrived" or "sound".
    #[getter]
    fn verdict(&self) -> PyResult<String> {
        let value = serde_json::to_value(self.run.metrics.verdict()).map_err(invalid)?;
        Ok(value.as_str().unwrap_or_default().to_string())
    }

    /// Every measure as a dict (the attributes above, without the verdict).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.run.metrics).map_err(invalid)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The thrusters' names, in the order of `commands`' second axis.
    #[getter]
    fn thrusters(&self) -> Vec<String> {
        self.run.thrusters.clone()
    }

    /// (M, 2) the hull outline in BODY axes (x forward, y to port; m).
    #[getter]
    fn hull<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(py, self.run.hull_m.iter().copied())
    }

    /// (N,) sample times (s), every `record_interval_s` (plus the instant of arrival).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.t_s)
    }

    /// (N, 6) float64 [t_s, x_m, y_m, heading_rad, speed_m_s, yaw_rate_rad_s] (map frame:
    /// heading and yaw rate counter-clockwise from east; speed over ground).
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(
            py,
            self.run.samples.iter().map(|s| {
                [
                    s.t_s,
                    s.x_m,
                    s.y_m,
                    s.heading_rad,
                    s.speed_m_s,
                    s.yaw_rate_rad_s,
                ]
            }),
        )
    }

    /// (N, 5) float64 [t_s, cross_track_m, along_track_m, heading_error_rad,
    /// guidance_error_rad]: cross-track positive to starboard of the path, along-track
    /// scheduled − actual (> 0: late), heading − path direction, the follower's own error
    /// (LOS angle or the trolley's β).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(
            py,
            self.run.samples.iter().map(|s| {
                [
                    s.t_s,
                    s.cross_track_m,
                    s.along_track_m,
                    s.heading_error_rad,
                    s.guidance_error_rad,
                ]
            }),
        )
    }

    /// (N, 4) float64 [t_s, desired_heading_rad, desired_speed_m_s, crab_angle_rad]: what
    /// the follower asked (heading in the map frame) and the drift it compensated
    /// (positive to port).
    #[getter]
    fn setpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(
            py,
            self.run.samples.iter().map(|s| {
                [
                    s.t_s,
                    s.desired_heading_rad,
                    s.desired_speed_m_s,
                    s.crab_angle_rad,
                ]
            }),
        )
    }

    /// (N, n_thrusters, 4) float64 [thrust_commanded_n, angle_commanded_rad, thrust_n,
    /// angle_rad] per sample and thruster (`thrusters` names them): commanded and actual
    /// thrust and azimuth (BODY axes, positive to starboard).
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let n = self.run.thrusters.len();
        let samples = &self.run.samples;
        let mut flat = Vec::with_capacity(samples.len() * n * 4);
        for s in samples {
            for i in 0..n {
                flat.extend([
                    s.thrust_commanded_n[i],
                    s.angle_commanded_rad[i],
                    s.thrust_n[i],
                    s.angle_rad[i],
                ]);
            }
        }
        let array = Array3::from_shape_vec((samples.len(), n, 4), flat)
            .expect("4 values per thruster and sample");
        array.into_pyarray(py)
    }

    /// (N,) float64 distance between the hull outline and the nearest obstacle (m; capped
    /// at the clearance range).
    #[getter]
    fn clearance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |s| s.clearance_m)
    }

    /// (N,) bool: the hull touches an obstacle.
    #[getter]
    fn collision<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |s| s.collision)
    }

    /// (N,) bool: the follower asked more than a thruster could give.
    #[getter]
    fn saturated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.column(py, |s| s.saturated)
    }

    /// The follower's mode at each sample: "sailing", "pivoting" or "holding".
    #[getter]
    fn modes(&self) -> Vec<&'static str> {
        self.run.samples.iter().map(|s| mode_name(s.mode)).collect()
    }

    /// The first plan and every replan, in order: (M, 6) float64 [x_m, y_m, heading_rad,
    /// curvature_1_m, speed_m_s, t_s], `t_s` from the plan's own start (`plan_starts_s`).
    #[getter]
    fn plans<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.run
            .plans
            .iter()
            .map(|p| rows_to_array(py, p.poses.iter().copied()))
            .collect()
    }

    /// When the vessel started following each plan (s from the run's start).
    #[getter]
    fn plan_starts_s(&self) -> Vec<f64> {
        self.run.plans.iter().map(|p| p.from_t_s).collect()
    }

    /// Every replanning attempt: dicts with `t_s`, `reason` ("cross_track",
    /// "map_changed" or "periodic"), `start` (x_m, y_m, heading_rad, speed_m_s; before snapping),
    /// `found`, `planned_duration_s` (None if not found) and `error` (None if found).
    #[getter]
    fn replan_events<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.run
            .replan_events
            .iter()
            .map(|e| {
                let d = PyDict::new(py);
                d.set_item("t_s", e.t_s)?;
                let reason = serde_json::to_value(e.reason).map_err(invalid)?;
                d.set_item("reason", reason.as_str().unwrap_or_default())?;
                let s = &e.start;
                d.set_item("start", (s.x_m, s.y_m, s.heading_rad, s.speed_m_s))?;
                d.set_item("found", e.found)?;
                d.set_item("planned_duration_s", e.planned_duration_s)?;
                d.set_item("error", e.error.as_deref())?;
                Ok(d)
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.run.samples.len()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.run == other.run
    }

    fn __repr__(&self) -> PyResult<String> {
        let m = &self.run.metrics;
        let arrival = match m.arrival_time_s {
            Some(t) => format!("arrived in {t:.1} s"),
            None => format!("not arrived after {:.1} s", m.simulated_s),
        };
        Ok(format!(
            "FollowRun({}, {arrival}, cross-track max {:.2} m, {} collisions, {} replans, {} samples)",
            self.verdict()?,
            m.cross_track_max_m,
            m.collisions,
            m.replans,
            self.run.samples.len()
        ))
    }

    /// Writes the run's outputs, each optional: the report as JSON (what `usv follow --json`
    /// writes), the samples as CSV, an SVG of `map` with the plans, the sailed track and the
    /// cross-track error, and a Foxglove MCAP. Existing files are refused unless
    /// `overwrite`.
    #[pyo3(signature = (map, *, json = None, csv = None, svg = None, mcap = None, overwrite = false))]
    #[allow(clippy::too_many_arguments)]
    fn write(
        &self,
        py: Python<'_>,
        map: PyRef<'_, PyMap>,
        json: Option<PathBuf>,
        csv: Option<PathBuf>,
        svg: Option<PathBuf>,
        mcap: Option<PathBuf>,
        overwrite: bool,
    ) -> PyResult<()> {
        let outputs = FollowOutputs {
            json: json.as_deref(),
            csv: csv.as_deref(),
            svg: svg.as_deref(),
            mcap: mcap.as_deref(),
        };
        outputs.refuse_existing(overwrite).map_err(to_py)?;
        let map = Arc::clone(&map.map);
        let run = &self.run;
        let layer = self.among.as_ref().map(|a| a.layer(run));
        crate::run::without_gil(py, || {
            write_follow_outputs_among(run, &map, layer.as_ref(), outputs)
        })?
        .map_err(to_py)
    }

    /// A run among traffic: the measures against the targets' true motion, as a dict
    /// (`collisions` with targets, `min_cpa_m`, `compliance_score`, `replans`, and per
    /// target in `metrics.targets` the closest approach, the hull distance and any
    /// contact); `None` for a run without traffic.
    #[getter]
    fn encounter<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(among) = &self.among else {
            return Ok(None);
        };
        let text = serde_json::to_string(&among.encounter).map_err(invalid)?;
        Ok(Some(py.import("json")?.call_method1("loads", (text,))?))
    }

    /// Rebuilds a run from `__reduce__`'s state (among traffic: the targets' file JSON and
    /// the measures against them).
    #[staticmethod]
    #[pyo3(signature = (state, traffic_json = None, encounter_json = None))]
    fn _from_state(
        state: &str,
        traffic_json: Option<&str>,
        encounter_json: Option<&str>,
    ) -> PyResult<Self> {
        let run = serde_json::from_str(state).map_err(invalid)?;
        let among = match (traffic_json, encounter_json) {
            (Some(t), Some(e)) => Some(Among {
                truth: Traffic::parse(t, std::path::Path::new("<pickle>")).map_err(to_py)?,
                encounter: serde_json::from_str(e).map_err(invalid)?,
            }),
            _ => None,
        };
        Ok(Self { run, among })
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, Option<String>, Option<String>))> {
        let this = slf.get();
        let state = serde_json::to_string(&this.run).map_err(invalid)?;
        let (traffic, encounter) = match &this.among {
            Some(a) => (
                Some(a.truth.to_json()),
                Some(serde_json::to_string(&a.encounter).map_err(invalid)?),
            ),
            None => (None, None),
        };
        Ok((
            slf.get_type().getattr("_from_state")?,
            (state, traffic, encounter),
        ))
    }
}
