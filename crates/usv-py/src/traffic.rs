//! `usv.Traffic` (other vessels, from a file, JSON text, plain objects or a numpy array)
//! and what a plan among them reports (`usv.TrafficSummary`, `usv.TargetSeen`).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

use usv_engine::output::TrafficReport;
use usv_engine::traffic::{Target, TargetMotion, Traffic, TrafficOptions, compass_deg_to_map_rad};

use crate::errors::{invalid, to_py};

/// Other vessels: each an id, a hull (`length_m` × `beam_m`) and a constant velocity or a
/// timed route (the traffic file's keys, docs/traffic-format.md).
#[pyclass(name = "Traffic", module = "usv._usv", frozen)]
pub struct PyTraffic {
    pub(crate) traffic: Arc<Traffic>,
}

/// The number of columns of a constant-velocity target array.
const ARRAY_COLUMNS: [&str; 6] = [
    "x_m",
    "y_m",
    "course_deg",
    "speed_m_s",
    "length_m",
    "beam_m",
];

/// A Python value as JSON, non-finite floats as the engine's `"NaN"`, `"inf"`, `"-inf"`
/// (see `Traffic::from_api_value`); `where_` names it in errors.
fn to_json(value: &Bound<'_, PyAny>, where_: &str, depth: usize) -> PyResult<Value> {
    if depth > 16 {
        return Err(invalid(format!("traffic: {where_} is nested too deeply")));
    }
    if value.is_none() {
        return Ok(Value::Null);
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(Value::String(value.extract()?));
    }
    if value.is_instance_of::<PyDict>() {
        let dict = value.cast::<PyDict>()?;
        let mut object = serde_json::Map::new();
        for (k, v) in dict.iter() {
            let key: String = k.extract().map_err(|_| {
                invalid(format!("traffic: {where_} has a key that is not a string"))
            })?;
            let inner = to_json(&v, &format!("{where_}.{key}"), depth + 1)?;
            object.insert(key, inner);
        }
        return Ok(Value::Object(object));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        return value
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_json(&v?, &format!("{where_}[{i}]"), depth + 1))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if value.is_instance_of::<PyInt>()
        && let Ok(i) = value.extract::<i64>()
    {
        return Ok(Value::from(i));
    }
    // floats, numpy scalars and anything else with __float__
    if value.is_instance_of::<PyFloat>() || value.hasattr("__float__")? {
        let x: f64 = value.extract()?;
        return Ok(match serde_json::Number::from_f64(x) {
            Some(n) => Value::Number(n),
            None if x.is_nan() => Value::String("NaN".into()),
            None if x > 0.0 => Value::String("inf".into()),
            None => Value::String("-inf".into()),
        });
    }
    // anything else is handed on as its text: the parser names it as a wrong type
    Ok(Value::String(value.str()?.to_string()))
}

impl PyTraffic {
    /// The traffic of a `traffic=` argument: a `Traffic`, a dict with `targets`, a list of
    /// target dicts, or a numpy array of constant-velocity targets.
    pub(crate) fn of(value: &Bound<'_, PyAny>) -> PyResult<Arc<Traffic>> {
        if let Ok(t) = value.cast::<PyTraffic>() {
            return Ok(t.get().traffic.clone());
        }
        if let Ok(array) = value.extract::<PyReadonlyArray2<'_, f64>>() {
            return Ok(Arc::new(from_array(&array, None)?));
        }
        Ok(Arc::new(from_objects(value)?))
    }
}

fn from_objects(value: &Bound<'_, PyAny>) -> PyResult<Traffic> {
    let json = to_json(value, "traffic", 0)?;
    let json = match json {
        Value::Array(targets) => serde_json::json!({ "targets": targets }),
        other => other,
    };
    Traffic::from_api_value(&json).map_err(to_py)
}

fn from_array(array: &PyReadonlyArray2<'_, f64>, ids: Option<Vec<String>>) -> PyResult<Traffic> {
    let a = array.as_array();
    if a.ncols() != ARRAY_COLUMNS.len() {
        return Err(invalid(format!(
            "traffic array: {} columns, expected 6 ({})",
            a.ncols(),
            ARRAY_COLUMNS.join(", ")
        )));
    }
    if let Some(ids) = &ids
        && ids.len() != a.nrows()
    {
        return Err(invalid(format!(
            "traffic array: {} ids for {} rows",
            ids.len(),
            a.nrows()
        )));
    }
    let targets = a
        .rows()
        .into_iter()
        .enumerate()
        .map(|(i, r)| Target {
            id: ids
                .as_ref()
                .map_or_else(|| format!("T{}", i + 1), |ids| ids[i].clone()),
            length_m: r[4],
            beam_m: r[5],
            motion: TargetMotion::ConstantVelocity {
                x_m: r[0],
                y_m: r[1],
                course_rad: compass_deg_to_map_rad(r[2]),
                speed_m_s: r[3],
            },
        })
        .collect();
    Traffic::new(targets).map_err(to_py)
}

#[pymethods]
impl PyTraffic {
    /// Traffic from plain objects: a list of target dicts, or a dict with `targets` (the
    /// traffic file's keys; NaN and infinities are refused naming the target and field).
    #[new]
    fn new(targets: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self {
            traffic: Arc::new(from_objects(targets)?),
        })
    }

    /// Reads a traffic file (JSON, docs/traffic-format.md).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            traffic: Arc::new(Traffic::load(&path).map_err(to_py)?),
        })
    }

    /// Parses a traffic file's text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            traffic: Arc::new(Traffic::parse(text, std::path::Path::new("<json>")).map_err(to_py)?),
        })
    }

    /// Constant-velocity targets from an (N, 6) float array, one row a target:
    /// `[x_m, y_m, course_deg, speed_m_s, length_m, beam_m]` (course in compass degrees,
    /// the direction it moves towards); `ids` names them (default `T1`, `T2`, ...).
    #[staticmethod]
    #[pyo3(signature = (array, ids = None))]
    fn from_array(array: PyReadonlyArray2<'_, f64>, ids: Option<Vec<String>>) -> PyResult<Self> {
        Ok(Self {
            traffic: Arc::new(from_array(&array, ids)?),
        })
    }

    /// The same targets treated with `options` (a dict of the traffic file's `options`
    /// keys: passing distance, uncertainty, ship domain, COLREGs weights; the keys not given
    /// take their defaults, not this traffic's).
    fn with_options(&self, options: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = to_json(options, "options", 0)?;
        let options = TrafficOptions::from_api_value(&value).map_err(to_py)?;
        let traffic = Traffic::clone(&self.traffic)
            .with_options(options)
            .map_err(to_py)?;
        Ok(Self {
            traffic: Arc::new(traffic),
        })
    }

    /// How the planner treats these targets: every field of the traffic file's `options`
    /// (the defaults where the input gave none), as a dict.
    #[getter]
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::spec::from_json_text(py, &self.traffic.options.to_json_value().to_string())
    }

    /// The targets' ids, in order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.traffic.targets.iter().map(|t| t.id.clone()).collect()
    }

    /// Each target's `(x_m, y_m, course_rad, speed_m_s)` at `t_s` on the traffic clock
    /// (map frame, course counter-clockwise from east).
    fn states_at(&self, t_s: f64) -> Vec<(f64, f64, f64, f64)> {
        self.traffic
            .targets
            .iter()
            .map(|t| {
                let s = t.state_at(t_s);
                (s.x_m, s.y_m, s.course_rad, s.speed_m_s)
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.traffic.targets.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Traffic({} targets: {})",
            self.traffic.targets.len(),
            self.ids().join(", ")
        )
    }
}

/// One target as a plan among traffic saw it.
#[pyclass(name = "TargetSeen", module = "usv._usv", frozen, get_all)]
#[derive(Clone)]
pub struct PyTargetSeen {
    /// Its id.
    id: String,
    /// Its encounter with us at the start (`head_on`, `crossing_give_way`, ...).
    encounter: String,
    /// The least hull-to-hull distance along the plan's poses, as predicted (m).
    min_separation_m: f64,
    /// When (s from the start).
    min_separation_t_s: f64,
}

#[pymethods]
impl PyTargetSeen {
    fn __repr__(&self) -> String {
        format!(
            "TargetSeen({:?}, {}, closest {:.1} m at {:.1} s)",
            self.id, self.encounter, self.min_separation_m, self.min_separation_t_s
        )
    }
}

/// What a plan among traffic considered (`Path.traffic`).
#[pyclass(name = "TrafficSummary", module = "usv._usv", frozen, get_all)]
pub struct PyTrafficSummary {
    /// The traffic clock at the plan's start (s).
    start_time_s: f64,
    /// The hard minimum passing distance the plan kept (m).
    min_passing_distance_m: f64,
    /// The least of the targets' separations (m; None without targets).
    min_separation_m: Option<f64>,
    /// Time spent waiting at rest (s).
    waited_s: f64,
    /// How long the plan first brakes straight ahead (the fallback when the search found no
    /// path; None for a plan the search found).
    braking_s: Option<f64>,
    /// Each target.
    targets: Vec<PyTargetSeen>,
}

impl PyTrafficSummary {
    pub(crate) fn new(r: &TrafficReport) -> Self {
        Self {
            start_time_s: r.start_time_s,
            min_passing_distance_m: r.min_passing_distance_m,
            min_separation_m: r.min_separation_m,
            waited_s: r.waited_s,
            braking_s: r.braking_s,
            targets: r
                .targets
                .iter()
                .map(|t| PyTargetSeen {
                    id: t.id.clone(),
                    encounter: t.encounter.clone(),
                    min_separation_m: t.min_separation_m,
                    min_separation_t_s: t.min_separation_t_s,
                })
                .collect(),
        }
    }
}

#[pymethods]
impl PyTrafficSummary {
    fn __repr__(&self) -> String {
        format!(
            "TrafficSummary({} targets, min separation {:?} m, waited {:.1} s)",
            self.targets.len(),
            self.min_separation_m,
            self.waited_s
        )
    }
}
