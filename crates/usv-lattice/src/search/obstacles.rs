//! What the search needs of a map, and a plain grid that provides it.

use crate::cancel::{Cancel, Cancelled, map_rows};
use crate::map::Outside;
use crate::map::distance::{squared_distance_cells_with, squared_distance_rows};

/// Occupancy and clearance of the map cells the lattice lives on.
///
/// The map module implements this through an adapter; [`GridObstacles`] is a self-contained
/// implementation for tests and benches.
pub trait Obstacles {
    /// Number of columns (cells along x).
    fn width(&self) -> i32;
    /// Number of rows (cells along y).
    fn height(&self) -> i32;
    /// Cell size in metres (must equal the lattice's [`super::LatticeGraph::resolution_m`],
    /// the primitive set's swath resolution).
    fn resolution_m(&self) -> f64;
    /// True if cell `(col, row)` is occupied; cells outside the map count as occupied.
    fn occupied(&self, col: i32, row: i32) -> bool;
    /// Distance in cells from the centre of `(col, row)` to the nearest occupied cell centre
    /// (0 on an occupied cell). Used for the swath early-out, so it must not overestimate
    /// (the search tolerates rounding up to 1e-6 relative, e.g. an `f32` distance field); it
    /// may ignore the map border (the search checks the bounds itself).
    fn clearance_cells(&self, col: i32, row: i32) -> f64;

    /// True if every cell `(col + dx, row + dy)` is free. The search calls it only when all
    /// the cells are inside the map; implementations may rely on that for speed.
    #[inline]
    fn cells_free(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> bool {
        offsets
            .iter()
            .all(|&[dx, dy]| !self.occupied(col + i32::from(dx), row + i32::from(dy)))
    }

    /// True if `(col, row)` is inside the map.
    #[inline]
    fn in_map(&self, col: i32, row: i32) -> bool {
        col >= 0 && row >= 0 && col < self.width() && row < self.height()
    }

    /// Whether some cell the planner may enter costs more than 0. Only then are edges
    /// priced by cell cost (see [`super::CostModel`]); otherwise the search runs exactly as
    /// on a binary map.
    #[inline]
    fn graded(&self) -> bool {
        false
    }

    /// The traversal cost of a cell: 0..=252, or [`BLOCKED`] where the planner must not go
    /// (an obstacle, an unknown cell that counts as one, outside the map).
    #[inline]
    fn cell_cost(&self, col: i32, row: i32) -> u8 {
        if self.occupied(col, row) { BLOCKED } else { 0 }
    }

    /// Distance in cells from the centre of `(col, row)` to the nearest cell centre that
    /// costs more than 0 or is blocked; as [`Self::clearance_cells`], it must not
    /// overestimate and may ignore the map border.
    #[inline]
    fn cost_clearance_cells(&self, col: i32, row: i32) -> f64 {
        self.clearance_cells(col, row)
    }

    /// The highest [`Self::cell_cost`] of the cells `(col + dx, row + dy)` ([`BLOCKED`] if one
    /// is blocked). Called only when all the cells are inside the map.
    #[inline]
    fn cells_max_cost(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> u8 {
        let mut max = 0;
        for &[dx, dy] in offsets {
            let c = self.cell_cost(col + i32::from(dx), row + i32::from(dy));
            if c == BLOCKED {
                return BLOCKED;
            }
            max = max.max(c);
        }
        max
    }
}

/// The traversal cost of a cell the planner must not enter.
pub const BLOCKED: u8 = 255;

/// A grid's traversal costs and their distance field, for a graded [`GridObstacles`] or
/// [`super::MapObstacles`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CostLayer {
    /// Traversal cost per cell (0..=252, [`BLOCKED`]), row-major.
    pub costs: Vec<u8>,
    /// Distance (cells) to the nearest cell that costs more than 0 or is blocked.
    pub clearance: Vec<f32>,
}

impl CostLayer {
    /// The layer of traversal costs, or `None` if no cell costs anything between 0 and
    /// [`BLOCKED`] (a binary grid).
    pub fn new(costs: Vec<u8>, width: usize, height: usize) -> Option<Self> {
        crate::cancel::never(Self::new_cancellable(costs, width, height, Cancel::NEVER))
    }

    /// As [`Self::new`], stopping with [`Cancelled`] once `cancel` is raised (each pass
    /// over the cells, the distance field's among them, polls it once a row).
    pub fn new_cancellable(
        costs: Vec<u8>,
        width: usize,
        height: usize,
        cancel: Cancel<'_>,
    ) -> Result<Option<Self>, Cancelled> {
        let mut graded = false;
        for row in costs.chunks(width.max(1)) {
            cancel.check()?;
            if row.iter().any(|&c| c != 0 && c != BLOCKED) {
                graded = true;
                break;
            }
        }
        if !graded {
            return Ok(None);
        }
        let mask = map_rows(&costs, width, cancel, |_, &c| u8::from(c != 0))?;
        let mut clearance = Vec::with_capacity(costs.len());
        squared_distance_rows(&mask, width, height, cancel, |_, d2| {
            clearance.extend(d2.iter().map(|&d2| {
                if d2 == crate::map::distance::INF_SQ {
                    f32::INFINITY
                } else {
                    // Rounded down so it never overestimates.
                    let d = (d2 as f64).sqrt();
                    let f = d as f32;
                    if f64::from(f) > d { f.next_down() } else { f }
                }
            }));
        })?;
        Ok(Some(Self { costs, clearance }))
    }

    #[inline]
    pub fn max_cost(&self, width: i32, col: i32, row: i32, offsets: &[[i16; 2]]) -> u8 {
        let base = row as isize * width as isize + col as isize;
        let mut max = 0;
        for &[dx, dy] in offsets {
            let i = base + isize::from(dy) * width as isize + isize::from(dx);
            let c = self.costs[i as usize];
            if c == BLOCKED {
                return BLOCKED;
            }
            max = max.max(c);
        }
        max
    }
}

/// A boolean occupancy grid with an exact Euclidean distance transform (cells outside the
/// map count as occupied for the clearance too).
#[derive(Debug, Clone, PartialEq)]
pub struct GridObstacles {
    width: i32,
    height: i32,
    resolution_m: f64,
    occupied: Vec<bool>,
    clearance: Vec<f64>,
    costs: Option<CostLayer>,
}

impl GridObstacles {
    /// A grid from row-major occupancy (`occupied[row * width + col]`), row 0 at y = 0.
    ///
    /// # Panics
    /// If `occupied.len() != width * height`, a dimension is not positive, or the
    /// resolution is not finite and positive (this is a test and bench helper).
    pub fn new(width: i32, height: i32, resolution_m: f64, occupied: Vec<bool>) -> Self {
        assert!(width > 0 && height > 0, "grid dimensions must be positive");
        assert!(resolution_m.is_finite() && resolution_m > 0.0);
        assert_eq!(occupied.len(), width as usize * height as usize);
        let clearance = distance_transform(width as usize, height as usize, &occupied);
        Self {
            width,
            height,
            resolution_m,
            occupied,
            clearance,
            costs: None,
        }
    }

    /// A grid of traversal costs (`costs[row * width + col]`): 0..=252 free at that cost,
    /// anything above blocked.
    ///
    /// # Panics
    /// As [`Self::new`].
    pub fn with_costs(width: i32, height: i32, resolution_m: f64, costs: Vec<u8>) -> Self {
        let occupied = costs
            .iter()
            .map(|&c| c > crate::map::MAX_TRAVERSABLE_COST)
            .collect();
        let mut g = Self::new(width, height, resolution_m, occupied);
        let costs = costs
            .into_iter()
            .map(|c| {
                if c > crate::map::MAX_TRAVERSABLE_COST {
                    BLOCKED
                } else {
                    c
                }
            })
            .collect();
        g.costs = CostLayer::new(costs, width as usize, height as usize);
        g
    }

    /// An empty (all free) grid.
    pub fn empty(width: i32, height: i32, resolution_m: f64) -> Self {
        Self::new(
            width,
            height,
            resolution_m,
            vec![false; width as usize * height as usize],
        )
    }

    /// The row-major occupancy.
    pub fn occupancy(&self) -> &[bool] {
        &self.occupied
    }
}

impl Obstacles for GridObstacles {
    #[inline]
    fn width(&self) -> i32 {
        self.width
    }
    #[inline]
    fn height(&self) -> i32 {
        self.height
    }
    #[inline]
    fn resolution_m(&self) -> f64 {
        self.resolution_m
    }
    #[inline]
    fn occupied(&self, col: i32, row: i32) -> bool {
        if !self.in_map(col, row) {
            return true;
        }
        self.occupied[row as usize * self.width as usize + col as usize]
    }
    #[inline]
    fn clearance_cells(&self, col: i32, row: i32) -> f64 {
        if !self.in_map(col, row) {
            return 0.0;
        }
        self.clearance[row as usize * self.width as usize + col as usize]
    }
    #[inline]
    fn graded(&self) -> bool {
        self.costs.is_some()
    }
    #[inline]
    fn cell_cost(&self, col: i32, row: i32) -> u8 {
        if !self.in_map(col, row) {
            return BLOCKED;
        }
        let i = row as usize * self.width as usize + col as usize;
        match &self.costs {
            Some(l) => l.costs[i],
            None if self.occupied[i] => BLOCKED,
            None => 0,
        }
    }
    #[inline]
    fn cost_clearance_cells(&self, col: i32, row: i32) -> f64 {
        match &self.costs {
            Some(l) if self.in_map(col, row) => {
                f64::from(l.clearance[row as usize * self.width as usize + col as usize])
            }
            Some(_) => 0.0,
            None => self.clearance_cells(col, row),
        }
    }
    #[inline]
    fn cells_max_cost(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> u8 {
        match &self.costs {
            Some(l) => l.max_cost(self.width, col, row, offsets),
            None if self.cells_free(col, row, offsets) => 0,
            None => BLOCKED,
        }
    }
    #[inline]
    fn cells_free(&self, col: i32, row: i32, offsets: &[[i16; 2]]) -> bool {
        let w = self.width as isize;
        let base = row as isize * w + col as isize;
        let occ = &self.occupied[..];
        offsets.iter().all(|&[dx, dy]| {
            let i = base + isize::from(dy) * w + isize::from(dx);
            !occ[i as usize]
        })
    }
}

/// Exact Euclidean distance (in cells) from each cell centre to the nearest occupied cell
/// centre, with a ring of occupied cells around the map: the map's distance transform
/// ([`crate::map::DistanceField`] uses it too), whose integer arithmetic is exact.
fn distance_transform(width: usize, height: usize, occupied: &[bool]) -> Vec<f64> {
    let blocked: Vec<u8> = occupied.iter().map(|&o| u8::from(o)).collect();
    squared_distance_cells_with(&blocked, width, height, Outside::Occupied)
        .into_iter()
        .map(|d2| (d2 as f64).sqrt())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_transform_matches_brute_force() {
        let (w, h) = (23usize, 17usize);
        let mut seed = 12345u64;
        let occ: Vec<bool> = (0..w * h)
            .map(|_| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 33).is_multiple_of(11)
            })
            .collect();
        let g = GridObstacles::new(w as i32, h as i32, 1.0, occ.clone());
        for r in 0..h as i32 {
            for c in 0..w as i32 {
                let mut best = f64::INFINITY;
                for rr in -1..=h as i32 {
                    for cc in -1..=w as i32 {
                        if g.occupied(cc, rr) {
                            let d = f64::from((cc - c).pow(2) + (rr - r).pow(2)).sqrt();
                            best = best.min(d);
                        }
                    }
                }
                assert_eq!(g.clearance_cells(c, r), best, "cell ({c}, {r})");
            }
        }
    }
}
