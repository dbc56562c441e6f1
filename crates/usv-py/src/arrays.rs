//! numpy conversions shared by the classes.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

/// Rows of `N` values as an (rows, N) array, moved into numpy without a copy.
pub fn rows_to_array<'py, T: numpy::Element, const N: usize>(
    py: Python<'py>,
    rows: impl IntoIterator<Item = [T; N]>,
) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = rows.into_iter().flatten().collect();
    let n = flat.len() / N;
    Array2::from_shape_vec((n, N), flat)
        .expect("the length is a multiple of N by construction")
        .into_pyarray(py)
}
