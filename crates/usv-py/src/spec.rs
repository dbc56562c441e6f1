//! `usv.LatticeSpec` and `usv.generate_primitives`.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use usv_engine::lattice::lattice::LatticeSpec;

use crate::errors::{file_error, invalid};
use crate::run::without_gil;
use crate::vessel::PyVessel;

/// The vessel a check runs against: a `Vessel`, or a preset name or TOML file path.
#[derive(FromPyObject)]
enum VesselArg<'py> {
    Vessel(Bound<'py, PyVessel>),
    Name(std::path::PathBuf),
}

/// A lattice specification: resolution, headings, speeds, footprint, costs.
///
/// Keywords are the TOML spec's fields (nested tables as dicts).
#[pyclass(name = "LatticeSpec", module = "usv._usv", frozen, eq)]
#[derive(PartialEq)]
pub struct PyLatticeSpec {
    pub spec: LatticeSpec,
}

/// A Python object as JSON text, through the standard `json` module.
fn to_json_text(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<String> {
    py.import("json")?
        .call_method1("dumps", (value,))?
        .extract()
}

/// JSON text as a Python object.
pub fn from_json_text<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl PyLatticeSpec {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let empty = PyDict::new(py);
        let text = to_json_text(py, fields.unwrap_or(&empty))?;
        let mut spec: LatticeSpec =
            serde_json::from_str(&text).map_err(|e| invalid(format!("LatticeSpec: {e}")))?;
        // `limits` takes the levels' limits from a vessel (a file relative to the current
        // directory): resolve them before the levels are checked.
        without_gil(py, || spec.resolve_limits(std::path::Path::new("")))?
            .map_err(|e| invalid(format!("LatticeSpec: {e}")))?;
        spec.validate()
            .map_err(|e| invalid(format!("LatticeSpec: {e}")))?;
        Ok(Self { spec })
    }

    /// Reads and validates a spec TOML file.
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        let spec = LatticeSpec::from_toml_file(&path)
            .map_err(|e| file_error(format!("{}: {e}", path.display())))?;
        Ok(Self { spec })
    }

    /// Parses and validates a spec TOML text.
    #[staticmethod]
    fn from_toml_str(text: &str) -> PyResult<Self> {
        let spec = LatticeSpec::from_toml_str(text).map_err(file_error)?;
        Ok(Self { spec })
    }

    /// The spec as TOML text.
    fn to_toml(&self) -> String {
        self.spec.to_toml_string()
    }

    /// The spec as nested dicts (the keywords `LatticeSpec(**d)` takes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.spec).map_err(invalid)?;
        from_json_text(py, &text)
    }

    /// Checks every speed level's limits against a vessel's model: one dict per level and
    /// limit with `level`, `speed_m_s`, `limit`, `field`, `spec`, `model`, `ratio` and
    /// `exceeds` (see `usv primitives check`). `vessel`: a `Vessel`, a preset name or a TOML
    /// file; default: the vessel the spec's `limits` names (a file relative to the current
    /// directory), else the calibrated Gunnerus.
    #[pyo3(signature = (vessel = None))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        vessel: Option<VesselArg<'_>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let here = std::path::Path::new("");
        let vessel = match vessel {
            Some(VesselArg::Vessel(v)) => v.get().vessel.clone(),
            Some(VesselArg::Name(name)) => self
                .spec
                .check_vessel(Some(&name.to_string_lossy()), here)
                .map_err(invalid)?,
            None => self.spec.check_vessel(None, here).map_err(invalid)?,
        };
        let check =
            without_gil(py, || self.spec.check_limits_against(&vessel))?.map_err(invalid)?;
        let text = serde_json::to_string(&check.checks).map_err(invalid)?;
        from_json_text(py, &text)
    }

    /// The spec's name.
    #[getter]
    fn name(&self) -> &str {
        &self.spec.name
    }

    /// The lattice cell size (m).
    #[getter]
    fn resolution_m(&self) -> f64 {
        self.spec.resolution_m
    }

    /// The number of lattice headings.
    #[getter]
    fn heading_count(&self) -> PyResult<usize> {
        Ok(self.spec.heading_set().map_err(invalid)?.len())
    }

    fn __repr__(&self) -> String {
        format!(
            "LatticeSpec({:?}, {} m)",
            self.spec.name, self.spec.resolution_m
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from = slf.get_type().getattr("from_toml_str")?;
        Ok((from, (slf.get().spec.to_toml_string(),)))
    }
}
