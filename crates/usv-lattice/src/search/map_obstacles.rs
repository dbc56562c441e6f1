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
    field: DistanceField,
    /// The traversal costs of a graded map.
    costs: Option<CostLayer>,
}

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
        let field = DistanceField::new_cancellable(&map, Outside::Free, cancel)?;
        let costs = if map.has_cost_layer() {
            CostLayer::new(
                map.traversal_costs(),
                map.width() as usize,
                map.height() as usize,
            )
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

    /// The distance field (metres).
    pub fn distance_field(&self) -> &DistanceField {
        &self.field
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
        f64::from(self.field.distance(col, row)) / self.map.resolution()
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
