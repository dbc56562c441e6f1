//! `usv.Vessel`: vessel parameters, simulation and the model analysis.

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use usv_engine::dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_engine::dynamics::model::{Command, Model, State};
use usv_engine::dynamics::nalgebra::Vector6;
use usv_engine::dynamics::simulate::{SimOptions, simulate};
use usv_engine::dynamics::thruster::ThrusterState;
use usv_engine::dynamics::vessel::{PRESETS, Vessel};
use usv_engine::vessel::analyse_vessel;

use crate::arrays::rows_to_array;
use crate::errors::{file_error, invalid, to_py};
use crate::run::without_gil;

/// A vessel's 6-DOF model parameters (Fossen), e.g. the R/V Gunnerus presets.
#[pyclass(name = "Vessel", module = "usv._usv", frozen, eq)]
#[derive(PartialEq)]
pub struct PyVessel {
    pub vessel: Vessel,
}

/// One value for every thruster, or a value per thruster.
#[derive(FromPyObject)]
enum PerThruster {
    All(f64),
    Each(Vec<f64>),
}

impl PerThruster {
    fn values(&self, n: usize, what: &str) -> PyResult<Vec<f64>> {
        let values = match self {
            Self::All(v) => vec![*v; n],
            Self::Each(v) if v.len() == n => v.clone(),
            Self::Each(v) => {
                return Err(invalid(format!(
                    "{what}: {} values for a vessel with {n} thrusters",
                    v.len()
                )));
            }
        };
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(invalid(format!("{what}: {bad} is not finite")));
        }
        Ok(values)
    }
}

fn vector6(values: Option<Vec<f64>>, what: &str) -> PyResult<Vector6<f64>> {
    match values {
        None => Ok(Vector6::zeros()),
        Some(v) if v.len() == 6 && v.iter().all(|x| x.is_finite()) => {
            Ok(Vector6::from_column_slice(&v))
        }
        Some(v) => Err(invalid(format!(
            "{what}: expected 6 finite numbers, got {v:?}"
        ))),
    }
}

#[pymethods]
impl PyVessel {
    /// The names of the built-in presets.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESETS.to_vec()
    }

    /// A built-in preset by name (see `presets()`).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let vessel = Vessel::preset(name).map_err(invalid)?;
        Ok(Self { vessel })
    }

    /// Reads a vessel TOML file.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        let vessel = Vessel::from_toml_file(&path)
            .map_err(|e| file_error(format!("{}: {e}", path.display())))?;
        Ok(Self { vessel })
    }

    /// Parses a vessel TOML text.
    #[staticmethod]
    fn from_toml_str(text: &str) -> PyResult<Self> {
        let vessel = Vessel::from_toml_str(text).map_err(file_error)?;
        Ok(Self { vessel })
    }

    /// The vessel as TOML text (`from_toml_str` reads it back).
    fn to_toml(&self) -> String {
        self.vessel.to_toml_string()
    }

    /// The vessel's name.
    #[getter]
    fn name(&self) -> &str {
        &self.vessel.name
    }

    /// The number of azimuth thrusters.
    #[getter]
    fn thruster_count(&self) -> usize {
        self.vessel.thrusters.len()
    }

    /// Simulates under a constant command; returns (t (N,), eta (N, 6) NED, nu (N, 6) BODY).
    #[pyo3(signature = (duration_s, *, thrust_n, azimuth_rad = PerThruster::All(0.0), dt_s = 0.01,
        record_every = 10, eta0 = None, nu0 = None, current_speed_m_s = 0.0,
        current_direction_rad = 0.0, wind_speed_m_s = 0.0, wind_direction_from_rad = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        duration_s: f64,
        thrust_n: PerThruster,
        azimuth_rad: PerThruster,
        dt_s: f64,
        record_every: usize,
        eta0: Option<Vec<f64>>,
        nu0: Option<Vec<f64>>,
        current_speed_m_s: f64,
        current_direction_rad: f64,
        wind_speed_m_s: f64,
        wind_direction_from_rad: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(invalid(format!(
                "duration_s = {duration_s}: must be finite and ≥ 0"
            )));
        }
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(invalid(format!("dt_s = {dt_s}: must be finite and > 0")));
        }
        if duration_s / dt_s > 1e9 {
            return Err(invalid(format!(
                "duration_s / dt_s = {:.3e} steps: at most 1e9",
                duration_s / dt_s
            )));
        }
        let n = self.vessel.thrusters.len();
        let thrust = thrust_n.values(n, "thrust_n")?;
        let angle = azimuth_rad.values(n, "azimuth_rad")?;
        let mut command = Command::default();
        for (i, slot) in command.thrusters.iter_mut().take(n).enumerate() {
            *slot = ThrusterState {
                thrust_n: thrust[i],
                angle_rad: angle[i],
            };
        }
        let mut initial = State::at_rest(vector6(eta0, "eta0")?);
        initial.nu = vector6(nu0, "nu0")?;
        let env = EnvironmentSchedule::constant(Environment {
            current: Current {
                speed_m_s: current_speed_m_s,
                direction_rad: current_direction_rad,
            },
            wind: Wind {
                speed_m_s: wind_speed_m_s,
                direction_from_rad: wind_direction_from_rad,
            },
        });
        let model = Model::new(self.vessel.clone()).map_err(invalid)?;
        let options = SimOptions {
            dt_s,
            record_every: record_every.max(1),
        };
        let trajectory = without_gil(py, || {
            simulate(&model, initial, duration_s, options, &env, |_, _| command)
        })?;
        let t: Bound<'py, PyArray1<f64>> = trajectory
            .samples
            .iter()
            .map(|s| s.t_s)
            .collect::<Vec<_>>()
            .into_pyarray(py);
        let eta: Bound<'py, PyArray2<f64>> =
            rows_to_array(py, trajectory.samples.iter().map(|s| s.eta));
        let nu: Bound<'py, PyArray2<f64>> =
            rows_to_array(py, trajectory.samples.iter().map(|s| s.nu));
        PyTuple::new(py, [t.into_any(), eta.into_any(), nu.into_any()])
    }

    /// The model analysis (the same numbers as `usv analyse --json`).
    fn analyse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let vessel = self.vessel.clone();
        let analysis = without_gil(py, || analyse_vessel(vessel))?.map_err(to_py)?;
        let text = usv_engine::output::analysis::json(&analysis);
        py.import("json")?.call_method1("loads", (text,))
    }

    fn __repr__(&self) -> String {
        format!(
            "Vessel({:?}, {} thrusters)",
            self.vessel.name,
            self.vessel.thrusters.len()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from = slf.get_type().getattr("from_toml_str")?;
        Ok((from, (slf.get().vessel.to_toml_string(),)))
    }
}
