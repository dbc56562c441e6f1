//! The exception hierarchy: `UsvError` and one subclass per kind of failure.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

use usv::lattice::search::SearchError;
use usv::planning::PlanningError;

create_exception!(
    usv._usv,
    UsvError,
    PyException,
    "Base class of every error the engine raises."
);
create_exception!(
    usv._usv,
    InvalidInputError,
    UsvError,
    "A value, setting or pose that cannot be used (e.g. a start in collision)."
);
create_exception!(
    usv._usv,
    FileFormatError,
    UsvError,
    "A file that cannot be read or written (missing, truncated, malformed)."
);
create_exception!(
    usv._usv,
    NoPathError,
    UsvError,
    "The search exhausted every reachable state without reaching the goal."
);
create_exception!(
    usv._usv,
    BudgetExhaustedError,
    UsvError,
    "The time or expansion budget ran out before any path was found."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("UsvError", py.get_type::<UsvError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("FileFormatError", py.get_type::<FileFormatError>())?;
    m.add("NoPathError", py.get_type::<NoPathError>())?;
    m.add(
        "BudgetExhaustedError",
        py.get_type::<BudgetExhaustedError>(),
    )?;
    Ok(())
}

/// A file error with the library's message (which names the file and field).
pub fn file_error(message: impl std::fmt::Display) -> PyErr {
    FileFormatError::new_err(message.to_string())
}

/// An invalid-input error with the library's message.
pub fn invalid(message: impl std::fmt::Display) -> PyErr {
    InvalidInputError::new_err(message.to_string())
}

/// The exception of a planning failure; no-path and budget errors carry `expansions`.
/// A cancelled search (Ctrl-C) is turned into `KeyboardInterrupt` by the caller.
pub fn planning_error(py: Python<'_>, error: &PlanningError) -> PyErr {
    let message = error.to_string();
    let with_expansions = |err: PyErr, expansions: u64| {
        // Setting an attribute on a fresh exception instance cannot fail in practice; if it
        // did, the exception still carries the message.
        let _ = err.value(py).setattr("expansions", expansions);
        err
    };
    match error {
        PlanningError::Search(SearchError::NoPath { expansions }) => {
            with_expansions(NoPathError::new_err(message), *expansions)
        }
        PlanningError::Search(
            SearchError::BudgetExhausted { expansions, .. } | SearchError::Cancelled { expansions },
        ) => with_expansions(BudgetExhaustedError::new_err(message), *expansions),
        _ => InvalidInputError::new_err(message),
    }
}
