//! The search's view of an [`OccupancyMap`]: its blocked cells and their distance field.

use super::obstacles::{BLOCKED, CostLayer, Obstacles};
use std::sync::Arc;

use crate::cancel::{Cancel, Cancelled};

use crate::map::{DistanceField, OccupancyMap, Outside};

/// An occupancy map (already inflated if a safety margin is wanted) with its exact distance
/// field, as the planner reads them. Lattice cell `(col, row)` is map cell `(col, row)`:
/// the lattice frame's origin is the centre of the map's cell (0, 0).
///
/// ```
/// use usv_lattice::map::{Occupancy, OccupancyMap, Origin};
/// use usv_lattice::search::{MapObstacles, Obstacles};
/// let mut cells = vec![Occupancy::Free; 9];
/// cells[4] = Occupancy::Occupied;
/// let map = OccupancyMap::from_cells(3, 3, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
/// let obstacles = MapObstacles::new(map);
/// assert!(obstacles.occupied(1, 1) && !obstacles.occupied(0, 0));
/// assert_eq!(obstacles.clearance_cells(0, 1), 1.0);
/// ```
#[derive(Debug, Clone)]
pub struct MapObstacles {
    map: Arc<OccupancyMap>,
    field: Clearance,
    /// The traversal costs of a graded map.
    costs: Option<CostLayer>,
}

/// What the search reads as a cell's clearance.
#[derive(Debug, Clone)]
enum Clearance {
    /// The exact distance field (metres, 4 bytes a cell).
    Exact(DistanceField),
    /// Whole cells to the nearest blocked cell centre, rounded down, at most
    /// [`CLEARANCE_CELLS_MAX`] (that or more): a byte a cell, for a search that compares
    /// clearances only against reaches below it (the early-outs; a lower value only walks
    /// a swath that needed no walk, with the same answer).
    Cells(Vec<u8>),
}

/// The largest clearance, in cells, the byte clearance holds.
pub const CLEARANCE_CELLS_MAX: f64 = 255.0;

impl MapObstacles {
    /// Wraps `map`, computing its distance field (obstacles inside the map only; leaving
    /// the map is checked by the search itself) and, for a graded map
    /// ([`OccupancyMap::is_graded`]), its traversal costs and their distance field.
    pub fn new(map: OccupancyMap) -> Self {
        crate::cancel::never(Self::new_cancellable(map, Cancel::NEVER))
    }

    /// As [`Self::new`], stopping with [`Cancelled`] once `cancel` is raised (the distance
    /// field polls it once per row).
    pub fn new_cancellable(map: OccupancyMap, cancel: Cancel<'_>) -> Result<Self, Cancelled> {
        let field = Clearance::Exact(DistanceField::new_cancellable(&map, Outside::Free, cancel)?);
        Self::with_field(map, field, cancel)
    }

    /// As [`Self::new_cancellable`] for a search that compares clearances only against
    /// reaches below `max_compared_cells` (see [`super::LatticeGraph::max_clearance_compared`])
    /// and prices no proximity: when that is below [`CLEARANCE_CELLS_MAX`], the clearance is
    /// kept as a byte a cell (rounded down) instead of the exact field's four (on an 8 km chart
    /// at 1 m, 64 MB instead of 256 MB). Plans are the same either way.
    ///
    /// ```
    /// use usv_lattice::cancel::Cancel;
    /// use usv_lattice::map::{Occupancy, OccupancyMap, Origin};
    /// use usv_lattice::search::{MapObstacles, Obstacles};
    /// let mut cells = vec![Occupancy::Free; 16];
    /// cells[0] = Occupancy::Occupied;
    /// let map = OccupancyMap::from_cells(4, 4, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
    /// let bytes = MapObstacles::for_search_cancellable(map, 40.0, Cancel::NEVER).unwrap();
    /// assert!(bytes.distance_field().is_none());
    /// assert_eq!(bytes.clearance_cells(3, 3), 4.0); // √18 = 4.24 cells, rounded down
    /// ```
    pub fn for_search_cancellable(
        map: OccupancyMap,
        max_compared_cells: f64,
        cancel: Cancel<'_>,
    ) -> Result<Self, Cancelled> {
        if max_compared_cells.is_nan() || max_compared_cells >= CLEARANCE_CELLS_MAX {
            return Self::new_cancellable(map, cancel);
        }
        let (w, h) = (map.width() as usize, map.height() as usize);
        let mut cells = Vec::with_capacity(w * h);
        let max = CLEARANCE_CELLS_MAX as u64;
        crate::map::distance::squared_distance_rows(map.blocked_cells(), w, h, cancel, |_, d2| {
            cells.extend(d2.iter().map(|&d| d.min(max * max).isqrt() as u8));
        })?;
        Self::with_field(map, Clearance::Cells(cells), cancel)
    }

    fn with_field(
        map: OccupancyMap,
        field: Clearance,
        cancel: Cancel<'_>,
    ) -> Result<Self, Cancelled> {
        let costs = if map.has_cost_layer() {
            CostLayer::new_cancellable(
                map.traversal_costs_cancellable(cancel)?,
                map.width() as usize,
                map.height() as usize,
                cancel,
            )?
        } else {
            None
        };
        Ok(Self {
            map: Arc::new(map),
            field,
            costs,
        })
    }

    /// The map.
    pub fn map(&self) -> &OccupancyMap {
        &self.map
    }

    /// The map, shared (for callers that keep it beyond the planner, e.g. with a path).
    pub fn shared_map(&self) -> Arc<OccupancyMap> {
        self.map.clone()
    }

    /// The exact distance field (metres), unless the clearance is kept in bytes
    /// ([`Self::for_search_cancellable`]).
    pub fn distance_field(&self) -> Option<&DistanceField> {
        match &self.field {
            Clearance::Exact(f) => Some(f),
            Clearance::Cells(_) => None,
        }
    }
}

impl Obstacles for MapObstacles {
    fn width(&self) -> i32 {
        self.map.width() as i32
    }

    fn height(&self) -> i32 {
        self.map.height() as i32
    }

    fn resolution_m(&self) -> f64 {
        self.map.resolution()
    }

    #[inline]
    fn occupied(&self, col: i32, row: i32) -> bool {
        self.map.occupied(col, row)
    }

    #[inline]
    fn clearance_cells(&self, col: i32, row: i32) -> f64 {
        match &self.field {
            Clearance::Exact(f) => f64::from(f.distance(col, row)) / self.map.resolution(),
            Clearance::Cells(c) => self.map.index(col, row).map_or(0.0, |i| f64::from(c[i])),
        }
    }

    #[inline]
    fn graded(&self) -> bool {
        self.costs.is_some()
    }

    #[inline]
    fn cell_cost(&self, col: i32, row: i32) -> u8 {
        match (self.map.index(col, row), &self.costs) {
            (None, _) => BLOCKED,
            (Some(i), Some(l)) => l.costs[i],
            (Some(i), None) if self.map.blocked_cells()[i] != 0 => BLOCKED,
            (Some(_), None) => 0,
        }
    }

    #[inline]
    fn cost_clearance_cells(&self, col: i32, row: i32) -> f64 {
        match (&self.costs, self.map.index(col, row)) {
            (Some(l), Some(i)) => f64::from(l.clearance[i]),
            (Some(_), None) => 0.0,
            (None, _) => self.clearance_cells(col, row),
        }
    }

    #[inline]
    fn cells_max_cost(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> u8 {
        match &self.costs {
            Some(l) => l.max_cost(self.map.width() as i32, col, row, offsets),
            None if self.cells_free(col, row, offsets) => 0,
            None => BLOCKED,
        }
    }

    #[inline]
    fn cells_free(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> bool {
        let blocked = self.map.blocked_cells();
        let width = self.map.width() as i32;
        // The search calls this only when every cell is inside the map.
        offsets.iter().all(|&[dx, dy]| {
            let index = (row + i32::from(dy)) * width + col + i32::from(dx);
            blocked[index as usize] == 0
        })
    }
}
