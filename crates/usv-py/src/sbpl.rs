//! SBPL problems: `usv.SbplProblem.load` reads an SBPL environment (`.cfg`) and its `.mprim`
//! unchanged, set up to plan as SBPL plans (see `usv_engine::files::sbpl_env`).

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;

use usv_engine::files::SbplProblem;
use usv_engine::lattice::format::SbplFootprint;

use crate::errors::to_py;
use crate::map::PyMap;
use crate::primitives::PyPrimitiveSet;
use crate::run::interruptible;
use usv_engine::lattice::cancel::Cancel;

/// An SBPL environment and its primitives: the grid as a map, the primitives with SBPL's
/// collision cells, the start and goal states and SBPL's turn time. Plan it with
/// `Planner(p.map, p.primitives, sbpl_cost_t45_s=p.sbpl_cost_t45_s).plan(p.start, p.goal,
/// goal_tolerance_m=0.0)`.
#[pyclass(name = "SbplProblem", module = "usv._usv", frozen)]
pub struct PySbplProblem {
    problem: SbplProblem,
}

#[pymethods]
impl PySbplProblem {
    /// Reads `cfg` and `mprim`; `footprint` is SBPL's perimeter `[(x_m, y_m), ...]` (x ahead,
    /// y to port), `None` for a point robot. The GIL is released and Ctrl-C stops the
    /// reading (`KeyboardInterrupt`).
    #[staticmethod]
    #[pyo3(signature = (cfg, mprim, footprint = None))]
    fn load(
        py: Python<'_>,
        cfg: PathBuf,
        mprim: PathBuf,
        footprint: Option<Vec<(f64, f64)>>,
    ) -> PyResult<Self> {
        let footprint = match footprint {
            None => SbplFootprint::Point,
            Some(v) => SbplFootprint::Polygon(v.into_iter().map(|(x, y)| [x, y]).collect()),
        };
        let problem = interruptible(py, |cancel| {
            SbplProblem::load_cancellable(&cfg, &mprim, footprint, None, Cancel::new(Some(&cancel)))
        })?
        .map_err(to_py)?;
        Ok(Self { problem })
    }

    /// The grid as a cost map (cells at or above the blocking threshold lethal).
    #[getter]
    fn map(&self) -> PyMap {
        PyMap::new(self.problem.map.clone())
    }

    /// The primitives, with SBPL's collision cells as swaths.
    #[getter]
    fn primitives(&self) -> PyPrimitiveSet {
        PyPrimitiveSet {
            set: Arc::new(self.problem.set.clone()),
        }
    }

    /// The start state: `(x_m, y_m, heading_rad, speed_m_s)` of its cell centre.
    #[getter]
    fn start(&self) -> (f64, f64, f64, f64) {
        let p = &self.problem.start;
        (p.x_m, p.y_m, p.heading_rad, p.speed_m_s)
    }

    /// The goal state, as `start`.
    #[getter]
    fn goal(&self) -> (f64, f64, f64, f64) {
        let p = &self.problem.goal;
        (p.x_m, p.y_m, p.heading_rad, p.speed_m_s)
    }

    /// SBPL's `timetoturn45degsinplace` (s), for the planner's SBPL cost rule.
    #[getter]
    fn sbpl_cost_t45_s(&self) -> f64 {
        self.problem.env.time_to_turn_45_deg_s
    }
}
