//! `usv._usv.Sweep`: a sweep file expanded into jobs, run here with rayon or a chunk at a
//! time by another process (the Ray backend in `usv/_sweep.py` ships it as bytes).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

use usv_engine::lattice::cancel::Cancel;
use usv_engine::sweep::{RunOptions, Sweep, SweepSpec, SweepTable, Value, read_table};

use crate::arrays::rows_to_array;
use crate::errors::to_py;
use crate::run::interruptible;

/// A column as Python sees it: (name, type, deterministic).
type PyColumn = (String, String, bool);

/// A map for pictures: (name, width, height, resolution_m, origin, blocked cells).
type PyMapGrid<'py> = (String, u32, u32, f64, (f64, f64, f64), Bound<'py, PyBytes>);

/// A run drawn again: (planned (N, 2), sailed (M, 2) or None).
type PyTrack<'py> = (
    Bound<'py, numpy::PyArray2<f64>>,
    Option<Bound<'py, numpy::PyArray2<f64>>>,
);

/// A sweep: its maps, primitive sets and vessels loaded, its runs expanded.
#[pyclass(name = "Sweep", module = "usv._usv", frozen)]
pub struct PySweep {
    sweep: Arc<Sweep>,
}

fn cell<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Str(s) => s.into_pyobject(py)?.into_any(),
        Value::F64(x) => x.into_pyobject(py)?.into_any(),
        Value::U64(n) => n.into_pyobject(py)?.into_any(),
        Value::Bool(b) => b.into_pyobject(py)?.into_any(),
    })
}

/// A table's rows as tuples.
fn rows<'py>(py: Python<'py>, table: &SweepTable) -> PyResult<Vec<Bound<'py, PyTuple>>> {
    table
        .rows
        .iter()
        .map(|r| {
            let cells = r
                .iter()
                .map(|v| cell(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            PyTuple::new(py, cells)
        })
        .collect()
}

fn columns(table: &SweepTable) -> Vec<PyColumn> {
    table
        .columns
        .iter()
        .map(|c| {
            let kind = serde_json::to_value(c.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            (c.name.to_string(), kind, c.deterministic)
        })
        .collect()
}

#[pymethods]
impl PySweep {
    /// Reads a sweep file (files it names are relative to its folder). The GIL is released
    /// and Ctrl-C stops the loading of its maps and sets (`KeyboardInterrupt`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let sweep = interruptible(py, |cancel| {
            Sweep::load_cancellable(&path, Cancel::new(Some(&cancel)))
        })?
        .map_err(to_py)?;
        Ok(Self {
            sweep: Arc::new(sweep),
        })
    }

    /// Parses sweep TOML; files it names are relative to `base_dir` (default: the current
    /// folder). The GIL is released and Ctrl-C stops the loading (`KeyboardInterrupt`).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_toml(py: Python<'_>, text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let name = Path::new("<sweep>");
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let sweep = interruptible(py, |cancel| {
            SweepSpec::parse(text, name).and_then(|s| {
                Sweep::from_spec_cancellable(s, &base, name, Cancel::new(Some(&cancel)))
            })
        })?
        .map_err(to_py)?;
        Ok(Self {
            sweep: Arc::new(sweep),
        })
    }

    /// Rebuilds a sweep from `to_bytes` (reads no file).
    #[staticmethod]
    fn from_bytes(py: Python<'_>, data: &[u8]) -> PyResult<Self> {
        let sweep = py.detach(|| Sweep::from_bytes(data)).map_err(to_py)?;
        Ok(Self {
            sweep: Arc::new(sweep),
        })
    }

    /// The sweep as plain bytes: its spec and the maps, primitive sets and vessels it read.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = py.detach(|| self.sweep.to_bytes()).map_err(to_py)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The sweep's name.
    #[getter]
    fn name(&self) -> String {
        self.sweep.spec().name.clone()
    }

    /// How many jobs (one plan each).
    #[getter]
    fn job_count(&self) -> usize {
        self.sweep.job_count()
    }

    /// How many rows the complete table has.
    #[getter]
    fn row_count(&self) -> usize {
        self.sweep.row_count()
    }

    /// The table's columns: (name, type, deterministic), type one of `str`, `f64`, `u64`,
    /// `bool`.
    fn columns(&self) -> Vec<PyColumn> {
        columns(&SweepTable::new(self.sweep.columns().to_vec()))
    }

    /// The map (name, width, height, resolution_m, origin (x, y, yaw), blocked cells as
    /// bytes row by row from the south) of each map, for pictures.
    fn maps<'py>(&self, py: Python<'py>) -> Vec<PyMapGrid<'py>> {
        self.sweep
            .inputs()
            .maps
            .iter()
            .map(|(n, m)| {
                let o = m.origin();
                (
                    n.clone(),
                    m.width(),
                    m.height(),
                    m.resolution(),
                    (o.x_m, o.y_m, o.yaw_rad),
                    PyBytes::new(py, m.blocked_cells()),
                )
            })
            .collect()
    }

    /// Plans the run `run_id` again (and sails it, for a sailed run), as the sweep did:
    /// (planned (N, 2) [x_m, y_m], sailed (M, 2) or None). The table keeps metrics only;
    /// this is what draws a run on its map. The GIL is released while it runs.
    fn run_track<'py>(&self, py: Python<'py>, run_id: String) -> PyResult<PyTrack<'py>> {
        let sweep = self.sweep.clone();
        let track = interruptible(py, move |cancel| {
            sweep.run_track_cancellable(&run_id, Some(&cancel))
        })?
        .map_err(to_py)?;
        let sailed = track
            .sailed
            .as_deref()
            .map(|s| rows_to_array(py, s.iter().copied()));
        Ok((rows_to_array(py, track.planned.iter().copied()), sailed))
    }

    /// Runs `jobs` (indices; default: all) on `threads` threads (0: one per core): the
    /// rows (tuples in `columns()` order), sorted by run id. Ctrl-C stops it
    /// (`KeyboardInterrupt`).
    #[pyo3(signature = (jobs = None, threads = 0))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        jobs: Option<Vec<usize>>,
        threads: usize,
    ) -> PyResult<Vec<Bound<'py, PyTuple>>> {
        let sweep = self.sweep.clone();
        let jobs = jobs.unwrap_or_else(|| (0..sweep.job_count()).collect());
        let table = interruptible(py, move |cancel| {
            let options = RunOptions {
                threads,
                cancel: Some(cancel),
                progress: None,
            };
            sweep.run_jobs(&jobs, &options).map(|r| sweep.table(r))
        })?
        .map_err(to_py)?;
        rows(py, &table)
    }

    /// Runs the sweep into `output` (`.parquet` or `.csv`), resuming from the rows already
    /// there unless `overwrite`; `csv` is a second copy. Returns (rows, complete).
    #[pyo3(signature = (output, csv = None, overwrite = false, threads = 0))]
    fn run_to_file<'py>(
        &self,
        py: Python<'py>,
        output: PathBuf,
        csv: Option<PathBuf>,
        overwrite: bool,
        threads: usize,
    ) -> PyResult<(Vec<Bound<'py, PyTuple>>, bool)> {
        let sweep = self.sweep.clone();
        let outcome = interruptible(py, move |cancel| {
            let options = RunOptions {
                threads,
                cancel: Some(cancel),
                progress: None,
            };
            let mirrors: Vec<&Path> = csv.iter().map(PathBuf::as_path).collect();
            sweep.run_to_file(&output, &mirrors, overwrite, &options)
        })?
        .map_err(to_py)?;
        Ok((rows(py, &outcome.table)?, outcome.complete))
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let from = slf.get_type().getattr("from_bytes")?;
        Ok((from, (slf.get().to_bytes(slf.py())?,)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Sweep({:?}, {} jobs, {} rows)",
            self.sweep.spec().name,
            self.sweep.job_count(),
            self.sweep.row_count()
        )
    }
}

/// Reads a table `usv sweep` wrote: (columns, rows) as `Sweep.columns()` and `Sweep.run`
/// (private: `usv.read_table` builds the table from them).
#[pyfunction(name = "_read_sweep_table")]
pub fn read_sweep_table<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(Vec<PyColumn>, Vec<Bound<'py, PyTuple>>)> {
    let table = py.detach(|| read_table(&path)).map_err(to_py)?;
    Ok((columns(&table), rows(py, &table)?))
}
