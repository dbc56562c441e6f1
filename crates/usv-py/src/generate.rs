//! `usv.generate_primitives`: a lattice spec in, its optimised control set out.

use std::sync::Mutex;

use pyo3::prelude::*;

use usv_engine::lattice::generate::generate;

use crate::errors::to_py;
use crate::primitives::PyPrimitiveSet;
use crate::run::without_gil;
use crate::spec::PyLatticeSpec;

/// Generates the spec's control set by trajectory optimisation (parallel, deterministic).
///
/// `progress(done, total)` is called as connections finish; an exception it raises is
/// re-raised when generation ends.
#[pyfunction]
#[pyo3(signature = (spec, progress = None))]
pub fn generate_primitives(
    py: Python<'_>,
    spec: &PyLatticeSpec,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyPrimitiveSet> {
    let failure: Mutex<Option<PyErr>> = Mutex::new(None);
    let report = |done: usize, total: usize| {
        if let Some(callback) = &progress {
            Python::attach(|py| {
                if let Err(e) = callback.call1(py, (done, total)) {
                    let mut slot = failure.lock().unwrap_or_else(|p| p.into_inner());
                    slot.get_or_insert(e);
                }
            });
        }
    };
    let generated = without_gil(py, || generate(&spec.spec, &report))?.map_err(to_py)?;
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    Ok(PyPrimitiveSet::new(generated.set))
}
