//! `usv.PrimitiveSet` and `usv.Primitive`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::args::count;
use usv_engine::Field;
use usv_engine::files::{
    PrimitiveFileKind, read_file, read_file_as, read_file_cancellable, write_file_as,
};
use usv_engine::lattice::format::{read_usvp, write_usvp};
use usv_engine::lattice::primitive::PrimitiveSet;
use usv_engine::memory_limit::check_primitive_set;

use crate::arrays::rows_to_array;
use crate::errors::to_py;
use crate::run::interruptible;
use crate::spec::PyLatticeSpec;

/// A lattice spec and its motion primitives.
#[pyclass(name = "PrimitiveSet", module = "usv._usv", frozen, eq, sequence)]
pub struct PyPrimitiveSet {
    pub set: Arc<PrimitiveSet>,
}

impl PartialEq for PyPrimitiveSet {
    fn eq(&self, other: &Self) -> bool {
        self.set == other.set
    }
}

impl PyPrimitiveSet {
    pub fn new(set: PrimitiveSet) -> Self {
        Self { set: Arc::new(set) }
    }
}

/// Refuses to replace an existing file unless asked to.
pub fn check_overwrite(path: &Path, overwrite: bool) -> PyResult<()> {
    usv_engine::output::refuse_existing(path, overwrite).map_err(to_py)
}

fn read(
    path: &Path,
    kind: Option<PrimitiveFileKind>,
    spec: Option<&PyLatticeSpec>,
) -> PyResult<PyPrimitiveSet> {
    let spec = spec.map(|s| &s.spec);
    let set = match kind {
        Some(kind) => read_file_as(path, kind, spec),
        None => read_file(path, spec),
    }
    .map_err(to_py)?;
    Ok(PyPrimitiveSet::new(set))
}

#[pymethods]
impl PyPrimitiveSet {
    /// Reads .usvp, SBPL .mprim or Nav2 .json by extension (foreign files borrow `spec`'s
    /// footprint); `max_memory_mib` refuses a set larger decoded (`BudgetExhaustedError`).
    #[staticmethod]
    #[pyo3(signature = (path, spec = None, max_memory_mib = None))]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        spec: Option<PyRef<'_, PyLatticeSpec>>,
        max_memory_mib: Option<i128>,
    ) -> PyResult<Self> {
        let mib = count(Field::MaxMemory, max_memory_mib)?;
        let spec = spec.as_deref().map(|s| s.spec.clone());
        // Without the GIL, and Ctrl-C stops the reading (a .usvp polls once per primitive).
        let set = interruptible(py, |cancel| {
            read_file_cancellable(&path, spec.as_ref(), Some(&cancel))
        })?
        .map_err(to_py)?;
        check_primitive_set(&path, &set, mib).map_err(to_py)?;
        Ok(PyPrimitiveSet::new(set))
    }

    /// Reads an SBPL .mprim file.
    #[staticmethod]
    #[pyo3(signature = (path, spec = None))]
    fn from_mprim(path: PathBuf, spec: Option<PyRef<'_, PyLatticeSpec>>) -> PyResult<Self> {
        read(&path, Some(PrimitiveFileKind::Mprim), spec.as_deref())
    }

    /// Reads a Nav2 Smac lattice-planner JSON file.
    #[staticmethod]
    #[pyo3(signature = (path, spec = None))]
    fn from_nav2_json(path: PathBuf, spec: Option<PyRef<'_, PyLatticeSpec>>) -> PyResult<Self> {
        read(&path, Some(PrimitiveFileKind::Nav2Json), spec.as_deref())
    }

    /// Reads .usvp bytes.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self::new(read_usvp(data).map_err(to_py)?))
    }

    /// The set as .usvp bytes (deterministic).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut bytes = Vec::new();
        write_usvp(&self.set, &mut bytes).map_err(to_py)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// Writes .usvp or .mprim by extension; refuses an existing file unless `overwrite`.
    #[pyo3(signature = (path, overwrite = false))]
    fn save(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        let kind = PrimitiveFileKind::of(&path).map_err(to_py)?;
        check_overwrite(&path, overwrite)?;
        write_file_as(&self.set, &path, kind).map_err(to_py)
    }

    /// Writes an SBPL .mprim file; refuses an existing file unless `overwrite`.
    #[pyo3(signature = (path, overwrite = false))]
    fn to_mprim(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        check_overwrite(&path, overwrite)?;
        write_file_as(&self.set, &path, PrimitiveFileKind::Mprim).map_err(to_py)
    }

    /// The lattice spec the set was made for.
    #[getter]
    fn spec(&self) -> PyLatticeSpec {
        PyLatticeSpec {
            spec: self.set.spec.clone(),
        }
    }

    fn __len__(&self) -> usize {
        self.set.primitives.len()
    }

    fn __getitem__(&self, index: isize) -> PyResult<PyPrimitive> {
        let n = self.set.primitives.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(PyIndexError::new_err(format!(
                "primitive index {index} out of range for a set of {n}"
            )));
        }
        Ok(PyPrimitive {
            set: self.set.clone(),
            index: i as usize,
        })
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PrimitiveIter {
        PrimitiveIter {
            set: slf.set.clone(),
            next: 0,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "PrimitiveSet({:?}, {} primitives)",
            self.set.spec.name,
            self.set.primitives.len()
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let from = slf.get_type().getattr("from_bytes")?;
        Ok((from, (slf.get().to_bytes(slf.py())?,)))
    }
}

/// Iterates over a set's primitives.
#[pyclass(module = "usv._usv")]
pub struct PrimitiveIter {
    set: Arc<PrimitiveSet>,
    next: usize,
}

#[pymethods]
impl PrimitiveIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&mut self) -> Option<PyPrimitive> {
        (self.next < self.set.primitives.len()).then(|| {
            self.next += 1;
            PyPrimitive {
                set: self.set.clone(),
                index: self.next - 1,
            }
        })
    }
}

/// One motion primitive of a set.
#[pyclass(name = "Primitive", module = "usv._usv", frozen)]
pub struct PyPrimitive {
    set: Arc<PrimitiveSet>,
    index: usize,
}

impl PyPrimitive {
    fn primitive(&self) -> &usv_engine::lattice::primitive::Primitive {
        &self.set.primitives[self.index]
    }
}

#[pymethods]
impl PyPrimitive {
    /// The primitive's index in its set.
    #[getter]
    fn index(&self) -> usize {
        self.index
    }

    /// (heading, curvature, speed) indices of the start state.
    #[getter]
    fn start(&self) -> (u16, u8, u8) {
        let s = self.primitive().start;
        (s.heading, s.curvature, s.speed)
    }

    /// (dx_cells, dy_cells, heading, curvature, speed) of the end state.
    #[getter]
    fn end(&self) -> (i32, i32, u16, u8, u8) {
        let e = self.primitive().end;
        (e.dx_cells, e.dy_cells, e.heading, e.curvature, e.speed)
    }

    /// Path length (m; 0 for a turn on the spot).
    #[getter]
    fn length_m(&self) -> f64 {
        self.primitive().length_m
    }

    /// Time to sail it (s).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.primitive().duration_s
    }

    /// Search cost.
    #[getter]
    fn cost(&self) -> f64 {
        self.primitive().cost
    }

    /// (N, 6) samples [x, y, heading, curvature, speed, t] from the start cell.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_to_array(py, self.primitive().poses.iter().map(|p| p.to_array()))
    }

    /// (M, 2) cells [dx, dy] that the footprint touches, relative to the start cell.
    #[getter]
    fn swath<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i32>> {
        rows_to_array(py, self.primitive().swath.iter().copied())
    }

    /// Curvature (1/m) at equally spaced knots along the arc length (empty if unknown).
    #[getter]
    fn curvature_knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.primitive()
            .curvature_knots_1_m
            .clone()
            .into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "Primitive({}: start {:?} → end {:?}, {:.2} m, {:.2} s)",
            self.index,
            self.start(),
            self.end(),
            self.length_m(),
            self.duration_s()
        )
    }
}
