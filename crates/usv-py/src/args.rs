//! Python arguments the engine takes in Rust types that Python's own cannot reach.

use pyo3::prelude::*;

use usv_engine::Field;
use usv_engine::options;

use crate::errors::to_py;

/// A count argument (`max_expansions=`, `max_steps=`, ...), taken from Python as an `i128`
/// (pyo3 refuses a non-int with a `TypeError` naming the argument) so that a negative or
/// huge count reaches the engine's check ([`options::count`]) and is refused as
/// `InvalidInputError`, where an unsigned conversion would raise `OverflowError`.
pub fn count(field: Field, value: Option<i128>) -> PyResult<Option<u64>> {
    value
        .map(|v| options::count(field, v))
        .transpose()
        .map_err(to_py)
}

/// [`count`] for an engine field held in a `usize`.
pub fn count_usize(field: Field, value: i128) -> PyResult<usize> {
    let n = options::count(field, value).map_err(to_py)?;
    usize::try_from(n).map_err(|_| {
        to_py(usv_engine::Error::InvalidValue {
            field,
            value: n.to_string(),
            reason: "too large for this machine's addresses",
        })
    })
}
