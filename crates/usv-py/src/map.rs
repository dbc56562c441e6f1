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

use crate::args::count;
use usv_engine::Field;
use usv_engine::geo::{GeoPose, lat_lon, map_xy};
use usv_engine::lattice::cancel::Cancel;
use usv_engine::lattice::map::{
    DistanceField, Georeference, Interpretation, MapError, Occupancy, OccupancyMap, Origin,
    Outside, south_first_rows,
};
use usv_engine::memory_limit::map_within_cancellable;

use crate::errors::{invalid, to_py};
use crate::primitives::check_overwrite;
use crate::run::interruptible;

/// A cancelled pass: only `interruptible` raises the flag, on a signal it raises itself.
fn interrupted() -> PyErr {
    pyo3::exceptions::PyKeyboardInterrupt::new_err("cancelled")
}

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

/// How [`PyMap::from_array`] reads its array's values.
#[derive(Clone, Copy)]
enum ArrayKind {
    /// Nav2 costs (uint8, semantics "costs").
    Costs,
    /// True (1) occupied, False (0) free.
    Occupied,
    /// uint8 occupancy codes (0 free, 255 unknown, else occupied).
    Codes,
}

fn with_unknown(mut map: OccupancyMap, unknown_is_occupied: bool) -> PyMap {
    map.set_unknown_is_occupied(unknown_is_occupied);
    PyMap::new(map)
}

#[pymethods]
impl PyMap {
    /// Reads a ROS map_server YAML and its PGM/PNG image; `max_memory_mib` refuses a map
    /// larger decoded (from the image header, `BudgetExhaustedError`). The GIL is released
    /// and Ctrl-C stops the reading (`KeyboardInterrupt`).
    #[staticmethod]
    #[pyo3(signature = (path, unknown_is_occupied = true, max_memory_mib = None))]
    fn from_yaml(
        py: Python<'_>,
        path: PathBuf,
        unknown_is_occupied: bool,
        max_memory_mib: Option<i128>,
    ) -> PyResult<Self> {
        let mib = count(Field::MaxMemory, max_memory_mib)?;
        let map = interruptible(py, |cancel| {
            map_within_cancellable(&path, mib, Some(&cancel), |o| {
                OccupancyMap::load_ros_yaml_with(&path, o)
            })
        })?
        .map_err(to_py)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    /// Reads a plain PNG/PGM (dark = occupied) with the given cell size and origin (x, y, yaw).
    /// The GIL is released and Ctrl-C stops the reading (`KeyboardInterrupt`).
    #[staticmethod]
    #[pyo3(signature = (path, resolution, origin = vec![0.0, 0.0, 0.0], unknown_is_occupied = true,
        max_memory_mib = None))]
    fn from_image(
        py: Python<'_>,
        path: PathBuf,
        resolution: f64,
        origin: Vec<f64>,
        unknown_is_occupied: bool,
        max_memory_mib: Option<i128>,
    ) -> PyResult<Self> {
        let mib = count(Field::MaxMemory, max_memory_mib)?;
        let origin = origin_of(origin)?;
        let plain = Interpretation::default();
        let map = interruptible(py, |cancel| {
            map_within_cancellable(&path, mib, Some(&cancel), |o| {
                OccupancyMap::from_image_with(&path, resolution, origin, &plain, o)
            })
        })?
        .map_err(to_py)?;
        Ok(with_unknown(map, unknown_is_occupied))
    }

    /// From a 2D array: bool (True = occupied), or uint8 read as `semantics` says:
    /// "occupancy" (0 free, 255 unknown, else occupied) or "costs" (Nav2 costs: 0..252
    /// traversable at that cost, 253 inscribed, 254 lethal, 255 unknown). Built without
    /// the GIL once copied, interruptible by Ctrl-C.
    #[staticmethod]
    #[pyo3(signature = (cells, resolution, origin = vec![0.0, 0.0, 0.0], unknown_is_occupied = true, semantics = "occupancy"))]
    fn from_array(
        py: Python<'_>,
        cells: &Bound<'_, PyUntypedArray>,
        resolution: f64,
        origin: Vec<f64>,
        unknown_is_occupied: bool,
        semantics: &str,
    ) -> PyResult<Self> {
        let as_costs = match semantics {
            "occupancy" => false,
            "costs" => true,
            other => {
                return Err(invalid(format!(
                    "semantics = {other:?}: expected \"occupancy\" or \"costs\""
                )));
            }
        };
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
        let (w, h) = (
            u32::try_from(width).map_err(|_| invalid("cells: too many columns"))?,
            u32::try_from(height).map_err(|_| invalid("cells: too many rows"))?,
        );
        let origin = origin_of(origin)?;
        // Copied under the GIL (numpy's buffer needs it); flipped and built without it,
        // interruptible by Ctrl-C.
        let (bytes, kind) = if as_costs {
            let Ok(a) = cells.cast::<PyArray2<u8>>() else {
                return Err(PyTypeError::new_err(format!(
                    "cells: semantics \"costs\" expects dtype uint8, got {}",
                    cells.dtype()
                )));
            };
            let bytes: Vec<u8> = a.readonly().as_array().iter().copied().collect();
            (bytes, ArrayKind::Costs)
        } else if let Ok(a) = cells.cast::<PyArray2<bool>>() {
            let bytes: Vec<u8> = a
                .readonly()
                .as_array()
                .iter()
                .map(|&b| u8::from(b))
                .collect();
            (bytes, ArrayKind::Occupied)
        } else if let Ok(a) = cells.cast::<PyArray2<u8>>() {
            let bytes: Vec<u8> = a.readonly().as_array().iter().copied().collect();
            (bytes, ArrayKind::Codes)
        } else {
            return Err(PyTypeError::new_err(format!(
                "cells: expected dtype bool or uint8, got {}",
                cells.dtype()
            )));
        };
        let map = interruptible(py, |cancel| {
            let cancel = Cancel::new(Some(&cancel));
            let cancelled = |_| MapError::Cancelled {
                path: "<array>".into(),
            };
            match kind {
                ArrayKind::Costs => {
                    let costs =
                        south_first_rows(&bytes, width, |&c| c, cancel).map_err(cancelled)?;
                    OccupancyMap::from_costs_cancellable(w, h, resolution, origin, costs, cancel)
                }
                ArrayKind::Occupied | ArrayKind::Codes => {
                    let cell = |&v: &u8| match kind {
                        ArrayKind::Occupied if v != 0 => Occupancy::Occupied,
                        ArrayKind::Occupied => Occupancy::Free,
                        _ => occupancy_of_code(v),
                    };
                    let cells = south_first_rows(&bytes, width, cell, cancel).map_err(cancelled)?;
                    OccupancyMap::from_cells_cancellable(w, h, resolution, origin, cells, cancel)
                }
            }
        })?
        .map_err(|e| match e {
            MapError::Cancelled { .. } => to_py(e),
            e => invalid(e),
        })?;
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

    /// (height, width) uint8 Nav2 costs: 0..252 traversable at that cost, 253 inscribed,
    /// 254 lethal, 255 unknown (a map without a cost layer: 0, 254, 255).
    fn costs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let (w, h) = (self.map.width() as usize, self.map.height() as usize);
        Array2::from_shape_vec((h, w), flip_rows(&self.map.costs(), w))
            .expect("width × height cells")
            .into_pyarray(py)
    }

    /// Whether some cell the planner may enter costs more than 0 (edges are then priced by
    /// cell cost).
    #[getter]
    fn is_graded(&self) -> bool {
        self.map.is_graded()
    }

    /// A copy whose cost layer holds Nav2's inflation: 253 within `inscribed_radius_m` of an
    /// obstacle cell centre, 252·exp(−k·(d − inscribed_radius_m)) out to
    /// `inflation_radius_m` (k = `cost_scaling_factor`), each cell keeping the larger of its
    /// own cost and the inflation's.
    #[pyo3(signature = (inscribed_radius_m, inflation_radius_m, cost_scaling_factor = 10.0))]
    fn inflate_costs(
        &self,
        py: Python<'_>,
        inscribed_radius_m: f64,
        inflation_radius_m: f64,
        cost_scaling_factor: f64,
    ) -> PyResult<Self> {
        let map = self.map.clone();
        let radii = (inscribed_radius_m, inflation_radius_m);
        let out = interruptible(py, |flag| {
            map.inflate_costs_cancellable(radii, cost_scaling_factor, Cancel::new(Some(&flag)))
        })?;
        Ok(Self::new(out.map_err(invalid)?))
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

    /// The projected CRS of the map frame (`"EPSG:<code>"`), or None.
    #[getter]
    fn crs(&self) -> Option<String> {
        self.map.georeference().map(|g| g.crs())
    }

    /// (easting_m, northing_m) of the map frame's (0, 0) in the CRS, or None.
    #[getter]
    fn crs_offset(&self) -> Option<(f64, f64)> {
        self.map.georeference().map(|g| g.offset_m())
    }

    /// A copy tied to a projected CRS in metres (`"EPSG:<code>"`): map-frame (x, y) is
    /// (easting − offset_m[0], northing − offset_m[1]); `crs=None` unties it. Saved with
    /// the map YAML (`crs`, `crs_offset`).
    #[pyo3(signature = (crs, offset_m = (0.0, 0.0)))]
    fn with_crs(&self, crs: Option<&str>, offset_m: (f64, f64)) -> PyResult<Self> {
        let georeference = match crs {
            None => None,
            Some(crs) => Some(Georeference::new(crs, offset_m.0, offset_m.1).map_err(to_py)?),
        };
        let mut map = (*self.map).clone();
        map.set_georeference(georeference);
        Ok(Self::new(map))
    }

    /// The map-frame point (x_m, y_m) of a latitude and longitude (degrees, WGS 84), on a
    /// map with a CRS.
    fn to_map_xy(&self, lat_deg: f64, lon_deg: f64) -> PyResult<(f64, f64)> {
        map_xy(&self.map, lat_deg, lon_deg).map_err(to_py)
    }

    /// The (lat_deg, lon_deg) (WGS 84) of a map-frame point, on a map with a CRS.
    fn to_lat_lon(&self, x_m: f64, y_m: f64) -> PyResult<(f64, f64)> {
        lat_lon(&self.map, x_m, y_m).map_err(to_py)
    }

    /// A start or goal for `Planner.plan` from a position on the Earth: (x_m, y_m,
    /// heading_rad, speed_m_s), the course (degrees clockwise from true north) turned into
    /// a map-frame heading with the grid convergence.
    #[pyo3(signature = (lat_deg, lon_deg, course_deg, speed_m_s = 0.0))]
    fn to_map_pose(
        &self,
        lat_deg: f64,
        lon_deg: f64,
        course_deg: f64,
        speed_m_s: f64,
    ) -> PyResult<(f64, f64, f64, f64)> {
        let pose = GeoPose {
            lat_deg,
            lon_deg,
            course_deg,
            speed_m_s,
        }
        .to_map_pose(&self.map)
        .map_err(to_py)?;
        Ok((pose.x_m, pose.y_m, pose.heading_rad, pose.speed_m_s))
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
        let out = interruptible(py, |flag| {
            map.inflate_cancellable(margin_m, Cancel::new(Some(&flag)))
        })?;
        Ok(Self::new(out.map_err(|_| interrupted())?))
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
        let out = interruptible(py, |flag| {
            map.inflate_clearance_cancellable(margin_m, Cancel::new(Some(&flag)))
        })?;
        Ok(Self::new(out.map_err(|_| interrupted())?))
    }

    /// (height, width) exact Euclidean distance (m) from each cell to the nearest obstacle.
    fn distance_field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let map = self.map.clone();
        let field = interruptible(py, |flag| {
            DistanceField::new_cancellable(&map, Outside::Free, Cancel::new(Some(&flag)))
        })?
        .map_err(|_| interrupted())?;
        let (w, h) = (field.width() as usize, field.height() as usize);
        Ok(Array2::from_shape_vec((h, w), flip_rows(field.values(), w))
            .expect("width × height values")
            .into_pyarray(py))
    }

    /// Writes a ROS map_server YAML and its PNG beside it (and, for a map with a cost
    /// layer, its costs as STEM.cost.png).
    #[pyo3(signature = (path, overwrite = false))]
    fn save_yaml(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        check_overwrite(&path, overwrite)?;
        check_overwrite(&path.with_extension("png"), overwrite)?;
        if self.map.has_cost_layer() {
            check_overwrite(&path.with_extension("cost.png"), overwrite)?;
        }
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
            && a.costs() == b.costs()
            && a.georeference() == b.georeference()
    }

    fn __repr__(&self) -> String {
        let crs = match self.map.georeference() {
            Some(g) => format!(", crs {} offset {:?}", g.crs(), g.offset_m()),
            None => String::new(),
        };
        format!(
            "Map({}×{} cells of {} m, origin {:?}{crs})",
            self.map.width(),
            self.map.height(),
            self.map.resolution(),
            self.origin()
        )
    }

    /// Rebuilds a map from `__reduce__`'s state.
    #[staticmethod]
    #[pyo3(signature = (width, height, resolution, origin, cells, unknown_is_occupied, costs, crs = None))]
    #[allow(clippy::too_many_arguments)]
    fn _from_state(
        width: u32,
        height: u32,
        resolution: f64,
        origin: Vec<f64>,
        cells: &[u8],
        unknown_is_occupied: bool,
        costs: Option<&[u8]>,
        crs: Option<(String, f64, f64)>,
    ) -> PyResult<Self> {
        let map = match costs {
            Some(costs) => OccupancyMap::from_costs(
                width,
                height,
                resolution,
                origin_of(origin)?,
                costs.to_vec(),
            ),
            None => {
                let cells = cells.iter().map(|&v| occupancy_of_code(v)).collect();
                OccupancyMap::from_cells(width, height, resolution, origin_of(origin)?, cells)
            }
        }
        .map_err(invalid)?;
        let mut map = map;
        if let Some((crs, east, north)) = crs {
            map.set_georeference(Some(Georeference::new(&crs, east, north).map_err(to_py)?));
        }
        Ok(with_unknown(map, unknown_is_occupied))
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (
            u32,
            u32,
            f64,
            (f64, f64, f64),
            Bound<'py, PyBytes>,
            bool,
            Option<Bound<'py, PyBytes>>,
            Option<(String, f64, f64)>,
        ),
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
                this.map
                    .has_cost_layer()
                    .then(|| PyBytes::new(slf.py(), &this.map.costs())),
                this.map.georeference().map(|g| {
                    let (east, north) = g.offset_m();
                    (g.crs(), east, north)
                }),
            ),
        ))
    }
}
