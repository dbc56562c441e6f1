//! `usv.Map`: occupancy maps from files or arrays, inflation, distance fields.
//!
//! Arrays are indexed `[row, col]` with row 0 at the top (north), as in an image file; the
//! library's cells run from the bottom row, so rows are flipped at this boundary only.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin, Outside};

use crate::errors::{invalid, to_py};
use crate::primitives::check_overwrite;

/// An occupancy map: x east, y north, origin at the lower-left corner (as ROS).
///
/// Arrays are indexed [row, col] with row 0 at the top (north), as in the image file.
#[pyclass(name = "Map", module = "usv._usv", frozen)]
pub struct PyMap {
    pub map: Arc<OccupancyMap>,
}

impl PyMap {
    pub fn new(map: OccupancyMap) -> Self {
        Self { map: Arc::new(map) }
    }
}

fn origin_of(origin: Vec<f64>) -> PyResult<Origin> {
    match origin[..] {
        [x_m, y_m] => Ok(Origin::new(x_m, y_m)),
        [x_m, y_m, yaw_rad] => Ok(Origin { x_m, y_m, yaw_rad }),
        _ => Err(PyValueError::new_err(format!(
            "origin: expected (x_m, y_m) or (x_m, y_m, yaw_rad), got {} values",
            origin.len()
        ))),
    }
}

fn occupancy_code(c: Occupancy) -> u8 {
    match c {
        Occupancy::Free => 0,
        Occupancy::Occupied => 100,
        Occupancy::Unknown => 255,
    }
}

fn occupancy_of_code(v: u8) -> Occupancy {
    match v {
        0 => Occupancy::Free,
        255 => Occupancy::Unknown,
        _ => Occupancy::Occupied,
    }
}

/// Cells from image rows (row 0 = north) to the library's order (row 0 = south).
fn flip_rows<T: Copy>(values: &[T], width: usize) -> Vec<T> {
    values
        .chunks_exact(width.max(1))
        .rev()
        .flatten()
        .copied()
        .collect()
}

fn with_unknown(mut map: OccupancyMap, unknown_is_occupied: bool) -> PyMap {
    map.set_unknown_is_occupied(unknown_is_occupied);
    PyMap::new(map)
}

#[pymethods]
impl PyMap {
    /// Reads a ROS map_server YAML and its PGM/PNG image.
    #[staticmethod]
    #[pyo3(signature = (path, unknown_is_occupied = true))]
    fn from_yaml(path: PathBuf, unknown_is_occupied: bool) -> PyResult<Self> {
        let map = OccupancyMap::load_ros_yaml(&path).map_err(to_py)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    /// Reads a plain PNG/PGM (dark = occupied) with the given cell size and origin (x, y, yaw).
    #[staticmethod]
    #[pyo3(signature = (path, resolution, origin = vec![0.0, 0.0, 0.0], unknown_is_occupied = true))]
    fn from_image(
        path: PathBuf,
        resolution: f64,
        origin: Vec<f64>,
        unknown_is_occupied: bool,
    ) -> PyResult<Self> {
        let map = OccupancyMap::from_image(&path, resolution, origin_of(origin)?).map_err(to_py)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    /// From a 2D array: bool (True = occupied), or uint8 (0 free, 255 unknown, else occupied).
    #[staticmethod]
    #[pyo3(signature = (cells, resolution, origin = vec![0.0, 0.0, 0.0], unknown_is_occupied = true))]
    fn from_array(
        cells: &Bound<'_, PyUntypedArray>,
        resolution: f64,
        origin: Vec<f64>,
        unknown_is_occupied: bool,
    ) -> PyResult<Self> {
        if cells.ndim() != 2 {
            return Err(PyValueError::new_err(format!(
                "cells: expected a 2-D array (rows, cols), got shape {:?}",
                cells.shape()
            )));
        }
        let (height, width) = (cells.shape()[0], cells.shape()[1]);
        if height == 0 || width == 0 {
            return Err(PyValueError::new_err(format!(
                "cells: expected at least one row and one column, got shape {:?}",
                cells.shape()
            )));
        }
        let image_rows: Vec<Occupancy> = if let Ok(a) = cells.cast::<PyArray2<bool>>() {
            let a = a.readonly();
            a.as_array()
                .iter()
                .map(|&b| {
                    if b {
                        Occupancy::Occupied
                    } else {
                        Occupancy::Free
                    }
                })
                .collect()
        } else if let Ok(a) = cells.cast::<PyArray2<u8>>() {
            let a = a.readonly();
            a.as_array().iter().map(|&v| occupancy_of_code(v)).collect()
        } else {
            return Err(PyTypeError::new_err(format!(
                "cells: expected dtype bool or uint8, got {}",
                cells.dtype()
            )));
        };
        let (w, h) = (
            u32::try_from(width).map_err(|_| invalid("cells: too many columns"))?,
            u32::try_from(height).map_err(|_| invalid("cells: too many rows"))?,
        );
        let map = OccupancyMap::from_cells(
            w,
            h,
            resolution,
            origin_of(origin)?,
            flip_rows(&image_rows, width),
        )
        .map_err(invalid)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    /// (height, width) uint8: 0 free, 100 occupied, 255 unknown.
    fn to_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let codes: Vec<u8> = self
            .map
            .cells()
            .iter()
            .map(|&c| occupancy_code(c))
            .collect();
        let (w, h) = (self.map.width() as usize, self.map.height() as usize);
        Array2::from_shape_vec((h, w), flip_rows(&codes, w))
            .expect("width × height cells")
            .into_pyarray(py)
    }

    /// Cells per row.
    #[getter]
    fn width(&self) -> u32 {
        self.map.width()
    }

    /// Rows.
    #[getter]
    fn height(&self) -> u32 {
        self.map.height()
    }

    /// Cell size (m).
    #[getter]
    fn resolution(&self) -> f64 {
        self.map.resolution()
    }

    /// (x_m, y_m, yaw_rad) of the lower-left corner.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        let o = self.map.origin();
        (o.x_m, o.y_m, o.yaw_rad)
    }

    /// Whether unknown cells count as obstacles.
    #[getter]
    fn unknown_is_occupied(&self) -> bool {
        self.map.unknown_is_occupied()
    }

    /// Whether the point lies in a free cell of the map.
    fn is_free(&self, x_m: f64, y_m: f64) -> bool {
        self.map
            .cell_of_point(x_m, y_m)
            .is_some_and(|(c, r)| self.map.is_free(c, r))
    }

    /// A copy with every obstacle grown by `margin_m` (Euclidean).
    fn inflate(&self, py: Python<'_>, margin_m: f64) -> PyResult<Self> {
        if !margin_m.is_finite() || margin_m < 0.0 {
            return Err(invalid(format!(
                "margin_m = {margin_m}: must be finite and ≥ 0"
            )));
        }
        let map = self.map.clone();
        Ok(Self::new(py.detach(|| map.inflate(margin_m))))
    }

    /// A copy with every cell blocked whose square comes within `margin_m` of an obstacle
    /// cell's square: what `Planner(..., safety_margin_m=m)` plans on, so that a footprint in
    /// free cells keeps at least `m` from every obstacle.
    fn inflate_clearance(&self, py: Python<'_>, margin_m: f64) -> PyResult<Self> {
        if !margin_m.is_finite() || margin_m < 0.0 {
            return Err(invalid(format!(
                "margin_m = {margin_m}: must be finite and ≥ 0"
            )));
        }
        let map = self.map.clone();
        Ok(Self::new(py.detach(|| map.inflate_clearance(margin_m))))
    }

    /// (height, width) exact Euclidean distance (m) from each cell to the nearest obstacle.
    fn distance_field<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let map = self.map.clone();
        let field = py.detach(|| map.distance_field(Outside::Free));
        let (w, h) = (field.width() as usize, field.height() as usize);
        Array2::from_shape_vec((h, w), flip_rows(field.values(), w))
            .expect("width × height values")
            .into_pyarray(py)
    }

    /// Writes a ROS map_server YAML and its PNG beside it.
    #[pyo3(signature = (path, overwrite = false))]
    fn save_yaml(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        check_overwrite(&path, overwrite)?;
        check_overwrite(&path.with_extension("png"), overwrite)?;
        self.map.save_ros_yaml(&path).map_err(to_py)
    }

    fn __eq__(&self, other: &Self) -> bool {
        let (a, b) = (&*self.map, &*other.map);
        a.width() == b.width()
            && a.height() == b.height()
            && a.resolution() == b.resolution()
            && a.origin() == b.origin()
            && a.unknown_is_occupied() == b.unknown_is_occupied()
            && a.cells() == b.cells()
    }

    fn __repr__(&self) -> String {
        format!(
            "Map({}×{} cells of {} m, origin {:?})",
            self.map.width(),
            self.map.height(),
            self.map.resolution(),
            self.origin()
        )
    }

    /// Rebuilds a map from `__reduce__`'s state.
    #[staticmethod]
    fn _from_state(
        width: u32,
        height: u32,
        resolution: f64,
        origin: Vec<f64>,
        cells: &[u8],
        unknown_is_occupied: bool,
    ) -> PyResult<Self> {
        let cells = cells.iter().map(|&v| occupancy_of_code(v)).collect();
        let map = OccupancyMap::from_cells(width, height, resolution, origin_of(origin)?, cells)
            .map_err(invalid)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (u32, u32, f64, (f64, f64, f64), Bound<'py, PyBytes>, bool),
    )> {
        let this = slf.get();
        let codes: Vec<u8> = this
            .map
            .cells()
            .iter()
            .map(|&c| occupancy_code(c))
            .collect();
        Ok((
            slf.get_type().getattr("_from_state")?,
            (
                this.map.width(),
                this.map.height(),
                this.map.resolution(),
                this.origin(),
                PyBytes::new(slf.py(), &codes),
                this.map.unknown_is_occupied(),
            ),
        ))
    }
}
