//! The potential-field planner: `usv.apf` and `usv.ApfPath`.

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use usv_engine::apf as field;
use usv_engine::apf::{ApfOptions, ApfOutcome, ApfPath, PolygonScene, Steering};
use usv_engine::{Field, MapPose};

use crate::args::count_usize;
use crate::arrays::rows_to_array;
use crate::errors::{engine_error, invalid};
use crate::map::PyMap;
use crate::run::interruptible;
use usv_engine::lattice::cancel::Cancel;

/// A descent of the potential field: its points and how it ended.
#[pyclass(name = "ApfPath", module = "usv._usv", frozen)]
pub struct PyApfPath {
    path: ApfPath,
}

#[pymethods]
impl PyApfPath {
    /// `"reached"`, `"stuck"`, `"collided"` or `"out_of_steps"`.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.path.outcome.name()
    }

    /// Whether it reached the goal.
    #[getter]
    fn reached(&self) -> bool {
        self.path.reached()
    }

    /// Where it got stuck (the mean of the stuck window) or ran into something, `(x_m, y_m)`.
    #[getter]
    fn position(&self) -> Option<(f64, f64)> {
        match self.path.outcome {
            ApfOutcome::Stuck { x_m, y_m, .. } | ApfOutcome::Collided { x_m, y_m, .. } => {
                Some((x_m, y_m))
            }
            _ => None,
        }
    }

    /// A collision with the map's edge rather than an obstacle.
    #[getter]
    fn off_map(&self) -> bool {
        matches!(
            self.path.outcome,
            ApfOutcome::Collided { off_map: true, .. }
        )
    }

    /// (N, 2) float64 `[x_m, y_m]`, the start first.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(py, self.path.points.iter().copied())
    }

    /// (N,) float64 headings (rad).
    #[getter]
    fn headings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.path.headings_rad.clone().into_pyarray(py)
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> usize {
        self.path.steps()
    }

    /// Length (m): steps × step.
    #[getter]
    fn length_m(&self) -> f64 {
        self.path.length_m
    }

    /// Wall time of the descent (s).
    #[getter]
    fn planning_time_s(&self) -> f64 {
        self.path.planning_time_s
    }

    fn __len__(&self) -> usize {
        self.path.points.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "ApfPath(outcome={:?}, steps={}, length_m={:.1})",
            self.path.outcome.name(),
            self.path.steps(),
            self.path.length_m
        )
    }
}

fn pose(values: &[f64], what: &str) -> PyResult<MapPose> {
    if !(2..=4).contains(&values.len()) {
        return Err(invalid(format!(
            "{what}: expected 2 to 4 numbers (x_m, y_m[, heading_rad[, speed_m_s]]), got {values:?}"
        )));
    }
    Ok(MapPose {
        x_m: values[0],
        y_m: values[1],
        heading_rad: values.get(2).copied().unwrap_or(0.0),
        speed_m_s: values.get(3).copied().unwrap_or(0.0),
    })
}

/// Descends the thesis' potential field (defaults: its gain 0.4 and width 14.4 pixels) on `map` from `start` to `goal` (map frame,
/// headings in radians; the start heading matters with `kappa_max_rad_m`). With
/// `thesis_polygons=True` it repels from the thesis' seven polygons instead of the map's
/// cells. Bad input raises `InvalidInputError` as `Planner.plan` does. The GIL is released
/// and Ctrl-C stops the descent (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (map, start, goal, *, kappa_max_rad_m = None, step_m = 1.0, gain = 0.4,
    width_px = 14.4, metres_per_pixel = 1.0, goal_tolerance_m = 1.0, max_steps = 10_000,
    stuck_window = 200, stuck_progress_m = 1.0, thesis_polygons = false))]
#[allow(clippy::too_many_arguments)]
pub fn apf(
    py: Python<'_>,
    map: PyRef<'_, PyMap>,
    start: Vec<f64>,
    goal: Vec<f64>,
    kappa_max_rad_m: Option<f64>,
    step_m: f64,
    gain: f64,
    width_px: f64,
    metres_per_pixel: f64,
    goal_tolerance_m: f64,
    max_steps: i128,
    stuck_window: i128,
    stuck_progress_m: f64,
    thesis_polygons: bool,
) -> PyResult<PyApfPath> {
    let (start, goal) = (pose(&start, "start")?, pose(&goal, "goal")?);
    let max_steps = count_usize(Field::MaxSteps, max_steps)?;
    let stuck_window = count_usize(Field::StuckWindow, stuck_window)?;
    let options = ApfOptions {
        gain,
        width_px,
        metres_per_pixel,
        step_m,
        goal_tolerance_m,
        max_steps,
        stuck_window,
        stuck_progress_m,
        steering: match kappa_max_rad_m {
            Some(kappa_max_rad_m) => Steering::Kinematic { kappa_max_rad_m },
            None => Steering::Holonomic,
        },
    };
    let map = map.map.clone();
    let result = interruptible(py, move |flag| {
        let cancel = Cancel::new(Some(&flag));
        if thesis_polygons {
            let scene = PolygonScene::thesis();
            field::plan_on_polygons_cancellable(&scene, &start, &goal, &options, cancel)
        } else {
            field::plan_on_map_cancellable(&map, &start, &goal, &options, cancel)
        }
    })?;
    match result {
        Ok(path) => Ok(PyApfPath { path }),
        Err(e) => Err(engine_error(py, &e)),
    }
}
