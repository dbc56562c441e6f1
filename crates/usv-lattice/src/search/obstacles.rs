//! What the search needs of a map, and a plain grid that provides it.

use crate::map::Outside;
use crate::map::distance::squared_distance_cells_with;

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
        }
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
