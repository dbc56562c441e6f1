//! Exact clearance between a hull outline and the obstacles of a map: the question a
//! closed-loop simulation asks at every recorded sample ("how close did the hull come, did
//! it touch?"). See [`HullClearance`] for what is measured and how.

use super::{DistanceField, MapError, OccupancyMap, Outside};

/// What lies near a hull outline placed on a map: the answer of
/// [`OccupancyMap::hull_clearance`] and [`OccupancyMap::hull_clearance_at`].
///
/// # What is measured
///
/// - **Obstacles** are the cells [`OccupancyMap::occupied`] reports (occupied cells,
///   unknown cells unless [`OccupancyMap::unknown_is_occupied`] is false) and
///   **everything outside the map**. Each obstacle cell is its full closed square
///   `[col, col+1] × [row, row+1]` of the grid (in cells; rotated and placed by the map
///   origin), not its centre. Outside the map is the closed complement of the map's open
///   rectangle: a hull partly (or wholly) off the map is a collision, and for a hull on the
///   map the distance to the map's edge counts as clearance.
/// - **The hull** is the filled polygon (interior and boundary) of the outline, in the map
///   frame (metres, x east, y north), either orientation, not made convex. Any simple
///   polygon is measured exactly, convex or not. (A self-intersecting outline is read by
///   the even-odd rule; an inside piece of it that holds neither a vertex nor a cell
///   centre could miss a collision with an obstacle it lies wholly inside.)
/// - **The distance** is the exact Euclidean minimum distance between the hull and the
///   union of obstacle squares, in metres; it is 0 exactly when they touch or overlap, and
///   that is a **collision** (touching counts: the squares are closed).
/// - **Range**: distances up to `range_m` (inclusive) are exact; when nothing lies within
///   `range_m`, the distance is reported as `f64::INFINITY` with no nearest cell.
///
/// # How
///
/// All geometry is in grid coordinates (cells, so every obstacle is an axis-aligned unit
/// square), in `f64`, by hand: segment–box distances and an even-odd scanline. parry2d is
/// not used here: the crate builds it with `f32`, which cannot tell touching from a
/// 10⁻⁴ m gap on a map hundreds of metres across, and its polygon shapes are convex
/// (a non-convex outline would need a decomposition first). A query
///
/// 1. checks the vertices against the map's rectangle (any vertex on or beyond the edge is
///    a collision with the outside; otherwise the nearest edge gives a first distance);
/// 2. checks the cells of the vertices (a hull inside an obstacle) and the cells whose
///    centres lie inside the hull (an obstacle enclosed by the hull touches no edge);
/// 3. scans, for a search radius ρ = 1, 2, 4, … cells (up to the range and the best
///    distance found), the cells within ρ of the outline, row by row, and measures the
///    obstacle cells among them that have a free neighbour (the nearest point of the
///    obstacles always lies on such a cell) exactly against the outline's edges, after a
///    cheap bound from the cell centre. It stops at the first ρ that is at least the best
///    distance found: every closer cell would have been scanned.
///
/// A [`HullClearanceMap`] replaces the widening search by the map's distance field: the
/// field's values on the cells the outline passes through bracket the distance within
/// 2.2 cells, so a hull with nothing in range needs no scan, and otherwise one scan at the
/// upper bound is exact.
///
/// The cost follows the area within the search radius of the hull, whatever the map's
/// size: for the 31 m Gunnerus hull on the 800 × 700 bundled maps with a 30 m range,
/// a few microseconds prepared, some tens unprepared (`benches/hull_clearance.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullClearance {
    /// Exact minimum distance (metres) between the hull and any obstacle cell's square or
    /// the outside of the map; 0 when they touch or overlap; `f64::INFINITY` when nothing
    /// lies within the query's range.
    pub distance_m: f64,
    /// The hull touches or overlaps an obstacle (or reaches the map's edge):
    /// `distance_m == 0`.
    pub collision: bool,
    /// `(col, row)` of an obstacle cell at `distance_m` (for a collision, one of the cells
    /// touched). It may lie outside the map (col −1 or `width`, row −1 or `height`, or
    /// further out for a hull off the map): then the nearest obstacle is the map's edge.
    /// `None` when nothing lies within the range.
    pub nearest_cell: Option<(i32, i32)>,
}

impl HullClearance {
    /// Nothing within the range.
    const CLEAR: HullClearance = HullClearance {
        distance_m: f64::INFINITY,
        collision: false,
        nearest_cell: None,
    };
}

/// A hull outline in the body frame (x forward, y to port, metres, about the reference
/// point a pose places), checked once and placed at a pose for each query by
/// [`OccupancyMap::hull_clearance_at`].
///
/// ```
/// use usv_lattice::map::{HullOutline, Occupancy, OccupancyMap, Origin};
/// // A 40 m × 20 m map at 1 m with a wall along the top row.
/// let mut cells = vec![Occupancy::Free; 40 * 20];
/// cells[19 * 40..].fill(Occupancy::Occupied);
/// let map = OccupancyMap::from_cells(40, 20, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
/// let hull = HullOutline::new(&[[5.0, 0.0], [3.0, 2.0], [-5.0, 2.0], [-5.0, -2.0], [3.0, -2.0]])
///     .unwrap();
/// // Heading east at y = 10: the port side (y = 12) is 7 m from the wall (y = 19).
/// let c = map.hull_clearance_at(&hull, 20.0, 10.0, 0.0, 30.0).unwrap();
/// assert!((c.distance_m - 7.0).abs() < 1e-12 && !c.collision);
/// // Heading north, the bow at y = 15 is 4 m from the wall; the map's edges are farther.
/// let c = map.hull_clearance_at(&hull, 20.0, 10.0, std::f64::consts::FRAC_PI_2, 30.0).unwrap();
/// assert!((c.distance_m - 4.0).abs() < 1e-12);
/// // At y = 15.5 heading north the bow (y = 20.5) is past the wall: a collision.
/// let c = map.hull_clearance_at(&hull, 20.0, 15.5, std::f64::consts::FRAC_PI_2, 30.0).unwrap();
/// assert!(c.collision && c.distance_m == 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HullOutline {
    vertices: Vec<[f64; 2]>,
}

impl HullOutline {
    /// The outline as given (at least 3 finite vertices, either orientation; not made
    /// convex).
    pub fn new(polygon_m: &[[f64; 2]]) -> Result<Self, MapError> {
        check_outline(polygon_m)?;
        Ok(HullOutline {
            vertices: polygon_m.to_vec(),
        })
    }

    /// The body-frame vertices.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The outline placed at `(x_m, y_m)` with `heading_rad` (counter-clockwise from east):
    /// map-frame vertices.
    pub fn placed(&self, x_m: f64, y_m: f64, heading_rad: f64) -> Vec<[f64; 2]> {
        let (s, c) = heading_rad.sin_cos();
        self.vertices
            .iter()
            .map(|&[u, v]| [x_m + c * u - s * v, y_m + s * u + c * v])
            .collect()
    }
}

fn check_outline(polygon_m: &[[f64; 2]]) -> Result<(), MapError> {
    if polygon_m.len() < 3 {
        return Err(MapError::OutlineTooShort {
            count: polygon_m.len(),
        });
    }
    for (index, v) in polygon_m.iter().enumerate() {
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(MapError::OutlineNotFinite { index, vertex: *v });
        }
    }
    Ok(())
}

fn check_range(range_m: f64) -> Result<(), MapError> {
    // NaN fails the comparison; +∞ is allowed.
    if range_m >= 0.0 {
        Ok(())
    } else {
        Err(MapError::BadClearanceRange { value: range_m })
    }
}

/// A map prepared for many hull clearance queries: the map (borrowed, so it cannot change
/// under the queries) and its [`DistanceField`], computed once (a few milliseconds for the
/// bundled 800 × 700 maps). The distances and collisions are those of
/// [`OccupancyMap::hull_clearance`], to the last bit (of cells exactly as near, the one named
/// may differ); the field only narrows the search: a hull with nothing within range is
/// answered from the field alone, and otherwise one scan suffices instead of a search
/// widened step by step.
///
/// ```
/// use usv_lattice::map::{HullClearanceMap, HullOutline, Occupancy, OccupancyMap, Origin};
/// let mut cells = vec![Occupancy::Free; 200 * 100];
/// cells[50 * 200 + 120] = Occupancy::Occupied; // a buoy, the square [120, 121] × [50, 51]
/// let map = OccupancyMap::from_cells(200, 100, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
/// let prepared = HullClearanceMap::new(&map);
/// let hull = HullOutline::new(&[[5.0, 0.0], [3.0, 2.0], [-5.0, 2.0], [-5.0, -2.0], [3.0, -2.0]])
///     .unwrap();
/// // Heading east at (100, 50.5): the bow (x = 105) is 15 m from the buoy.
/// let c = prepared.clearance_at(&hull, 100.0, 50.5, 0.0, 30.0).unwrap();
/// assert!((c.distance_m - 15.0).abs() < 1e-12);
/// assert_eq!(c, map.hull_clearance_at(&hull, 100.0, 50.5, 0.0, 30.0).unwrap());
/// // Nothing within 10 m.
/// assert_eq!(prepared.clearance_at(&hull, 100.0, 50.5, 0.0, 10.0).unwrap().nearest_cell, None);
/// ```
#[derive(Debug, Clone)]
pub struct HullClearanceMap<'a> {
    map: &'a OccupancyMap,
    field: DistanceField,
}

impl<'a> HullClearanceMap<'a> {
    /// Prepares `map` (computes its distance field).
    pub fn new(map: &'a OccupancyMap) -> Self {
        HullClearanceMap {
            map,
            field: DistanceField::new(map, Outside::Free),
        }
    }

    /// As [`Self::new`], stopping with [`Cancelled`](crate::cancel::Cancelled) once `cancel`
    /// is raised (the distance field polls it once per row).
    pub fn new_cancellable(
        map: &'a OccupancyMap,
        cancel: crate::cancel::Cancel<'_>,
    ) -> Result<Self, crate::cancel::Cancelled> {
        Ok(HullClearanceMap {
            map,
            field: DistanceField::new_cancellable(map, Outside::Free, cancel)?,
        })
    }

    /// The map queried.
    pub fn map(&self) -> &'a OccupancyMap {
        self.map
    }

    /// [`OccupancyMap::hull_clearance`], faster.
    pub fn clearance(
        &self,
        outline_m: &[[f64; 2]],
        range_m: f64,
    ) -> Result<HullClearance, MapError> {
        let grid = self.map.outline_to_grid(outline_m, range_m)?;
        Ok(self
            .map
            .clearance_in_grid(&grid, range_m, Some(self.field.values())))
    }

    /// [`OccupancyMap::hull_clearance_at`], faster.
    pub fn clearance_at(
        &self,
        hull: &HullOutline,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
        range_m: f64,
    ) -> Result<HullClearance, MapError> {
        let grid = self
            .map
            .hull_to_grid(hull, x_m, y_m, heading_rad, range_m)?;
        Ok(self
            .map
            .clearance_in_grid(&grid, range_m, Some(self.field.values())))
    }
}

/// Half the diagonal of a cell, in cells: how far a point of a cell can be from its centre.
const HALF_DIAGONAL: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Slack (cells) added to scan intervals so that rounding never leaves a cell out.
const SLACK: f64 = 1e-9;

impl OccupancyMap {
    /// The exact clearance of the hull `outline_m` (map-frame vertices, metres; at least
    /// 3, finite) from the map's obstacles and the outside of the map; distances beyond
    /// `range_m` (≥ 0, may be `f64::INFINITY`) are reported as `f64::INFINITY`. See the
    /// [`HullClearance`] for the semantics; [`Self::hull_clearance_at`] places a
    /// body-frame [`HullOutline`] instead.
    ///
    /// ```
    /// use usv_lattice::map::{MapError, Occupancy, OccupancyMap, Origin};
    /// let mut cells = vec![Occupancy::Free; 10 * 10];
    /// cells[5 * 10 + 5] = Occupancy::Occupied; // the square [5, 6] × [5, 6]
    /// let map = OccupancyMap::from_cells(10, 10, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
    /// // A triangle whose tip is 1 m below and 1 m left of the square's corner: √2 m.
    /// let c = map.hull_clearance(&[[4.0, 4.0], [2.0, 4.0], [4.0, 2.0]], 30.0).unwrap();
    /// assert!((c.distance_m - 2f64.sqrt()).abs() < 1e-12);
    /// assert_eq!(c.nearest_cell, Some((5, 5)));
    /// // Touching the square's edge is a collision.
    /// let c = map.hull_clearance(&[[5.0, 5.5], [3.0, 6.0], [3.0, 5.0]], 30.0).unwrap();
    /// assert!(c.collision && c.distance_m == 0.0);
    /// // Within 1 m there is nothing.
    /// let c = map.hull_clearance(&[[4.0, 4.0], [2.0, 4.0], [4.0, 2.0]], 1.0).unwrap();
    /// assert_eq!(c.distance_m, f64::INFINITY);
    /// assert!(matches!(
    ///     map.hull_clearance(&[[0.0, 0.0], [1.0, 1.0]], 1.0),
    ///     Err(MapError::OutlineTooShort { count: 2 })
    /// ));
    /// ```
    pub fn hull_clearance(
        &self,
        outline_m: &[[f64; 2]],
        range_m: f64,
    ) -> Result<HullClearance, MapError> {
        let grid = self.outline_to_grid(outline_m, range_m)?;
        Ok(self.clearance_in_grid(&grid, range_m, None))
    }

    /// [`Self::hull_clearance`] of `hull` placed at `(x_m, y_m)` with `heading_rad`
    /// (counter-clockwise from east). A non-finite pose is an
    /// [`MapError::OutlineNotFinite`] error.
    pub fn hull_clearance_at(
        &self,
        hull: &HullOutline,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
        range_m: f64,
    ) -> Result<HullClearance, MapError> {
        let grid = self.hull_to_grid(hull, x_m, y_m, heading_rad, range_m)?;
        Ok(self.clearance_in_grid(&grid, range_m, None))
    }

    /// A checked outline in grid coordinates.
    fn outline_to_grid(
        &self,
        outline_m: &[[f64; 2]],
        range_m: f64,
    ) -> Result<Vec<[f64; 2]>, MapError> {
        check_outline(outline_m)?;
        check_range(range_m)?;
        Ok(outline_m
            .iter()
            .map(|&[x, y]| {
                let (gx, gy) = self.point_to_grid(x, y);
                [gx, gy]
            })
            .collect())
    }

    /// A placed hull in grid coordinates.
    fn hull_to_grid(
        &self,
        hull: &HullOutline,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
        range_m: f64,
    ) -> Result<Vec<[f64; 2]>, MapError> {
        check_range(range_m)?;
        let (s, c) = heading_rad.sin_cos();
        let mut grid = Vec::with_capacity(hull.vertices.len());
        for (index, &[u, v]) in hull.vertices.iter().enumerate() {
            let (x, y) = (x_m + c * u - s * v, y_m + s * u + c * v);
            if !(x.is_finite() && y.is_finite()) {
                return Err(MapError::OutlineNotFinite {
                    index,
                    vertex: [x, y],
                });
            }
            let (gx, gy) = self.point_to_grid(x, y);
            grid.push([gx, gy]);
        }
        Ok(grid)
    }

    /// Lower and upper bounds (cells) on the distance from the outline's edges to the
    /// blocked cells inside the map, from the distance field (metres) of the cells the edges
    /// pass through.
    fn field_bounds(&self, edges: &[Edge], field: &[f32]) -> (f64, f64) {
        let w = self.width as usize;
        let mut min_m = f32::INFINITY;
        for e in edges {
            let row_lo = (ceil_i(e.y_lo) - 1).max(0);
            let row_hi = floor_i(e.y_hi).min(self.height as i64 - 1);
            for row in row_lo..=row_hi {
                if let Some((xa, xb)) = e.x_range_in_band(row as f64, row as f64 + 1.0) {
                    let c_lo = (ceil_i(xa) - 1).max(0) as usize;
                    let c_hi = floor_i(xb).min(w as i64 - 1);
                    if c_hi >= c_lo as i64 {
                        let base = row as usize * w;
                        min_m = field[base + c_lo..=base + c_hi as usize]
                            .iter()
                            .fold(min_m, |m, &d| m.min(d));
                    }
                }
            }
        }
        let d = min_m as f64 / self.resolution;
        // The field is f32: allow for its rounding.
        let slack = 1e-6 * (1.0 + d);
        (
            d - 2.0 * HALF_DIAGONAL - slack,
            d + HALF_DIAGONAL + slack + SLACK,
        )
    }

    /// The query on an outline in grid coordinates (cells), with the map's distance field
    /// (metres, [`Outside::Free`]) if there is one.
    fn clearance_in_grid(
        &self,
        p: &[[f64; 2]],
        range_m: f64,
        field: Option<&[f32]>,
    ) -> HullClearance {
        let res = self.resolution;
        let (w, h) = (self.width as f64, self.height as f64);
        let (wi, hi) = (self.width as i32, self.height as i32);
        let collision = |cell: (i32, i32)| HullClearance {
            distance_m: 0.0,
            collision: true,
            nearest_cell: Some(cell),
        };

        // 1. The outside of the map: any vertex on or beyond the edge touches it (the map's
        //    rectangle is convex, so an outline with every vertex strictly inside is inside).
        let mut best = f64::INFINITY; // cells
        let mut best_cell = None;
        for &[x, y] in p {
            if !(x > 0.0 && x < w && y > 0.0 && y < h) {
                let col = if x <= 0.0 {
                    x.ceil() as i32 - 1
                } else if x >= w {
                    x.floor() as i32
                } else {
                    (x.floor() as i32).clamp(0, wi - 1)
                };
                let row = if y <= 0.0 {
                    y.ceil() as i32 - 1
                } else if y >= h {
                    y.floor() as i32
                } else {
                    (y.floor() as i32).clamp(0, hi - 1)
                };
                return collision((col, row));
            }
            let (col, row) = (x.floor() as i32, y.floor() as i32);
            for (d, cell) in [
                (x, (-1, row)),
                (w - x, (wi, row)),
                (y, (col, -1)),
                (h - y, (col, hi)),
            ] {
                if d < best {
                    best = d;
                    best_cell = Some(cell);
                }
            }
        }

        // 2. A hull inside an obstacle (one vertex would do for a simple outline), and
        //    obstacles enclosed by the hull.
        for &[x, y] in p {
            let cell = (floor_i(x) as i32, floor_i(y) as i32);
            if self.occupied(cell.0, cell.1) {
                return collision(cell);
            }
        }
        if let Some(cell) = self.blocked_centre_inside(p) {
            return collision(cell);
        }

        // 3. The outline's edges against obstacle cells with a free neighbour, within a
        //    search radius doubled until it covers the best distance (or the range).
        let range = range_m / res;
        let edges = Edge::of(p);
        let extent = y_extent(p);
        if let Some(field) = field {
            // The distance field brackets the answer: for a cell A that the outline passes
            // through, every point of A is within ½√2 of A's centre, and the obstacle
            // squares nearest A's centre lie within DF(A) of it, so
            // min DF(A) − √2 ≤ distance ≤ min DF(A) + ½√2 (cells).
            let (lower, upper) = self.field_bounds(&edges, field);
            let limit = best.min(range);
            if lower <= limit {
                self.scan_edges(
                    &edges,
                    extent,
                    upper.min(limit),
                    range,
                    &mut best,
                    &mut best_cell,
                );
            }
        } else {
            let mut rho: f64 = 1.0;
            loop {
                let radius = rho.min(range);
                self.scan_edges(&edges, extent, radius, range, &mut best, &mut best_cell);
                if best <= radius || radius >= range {
                    break;
                }
                rho *= 2.0;
            }
        }
        if best <= range {
            HullClearance {
                distance_m: best * res,
                collision: best == 0.0,
                nearest_cell: best_cell,
            }
        } else {
            HullClearance::CLEAR
        }
    }

    /// A blocked cell whose centre lies inside the outline (even-odd rule), if any. The
    /// outline lies inside the map.
    fn blocked_centre_inside(&self, p: &[[f64; 2]]) -> Option<(i32, i32)> {
        let (ymin, ymax) = y_extent(p);
        let w = self.width as usize;
        let row_lo = floor_i(ymin - 0.5).max(0);
        let row_hi = ceil_i(ymax - 0.5).min(self.height as i64 - 1);
        let mut xs: Vec<f64> = Vec::with_capacity(8);
        for row in row_lo..=row_hi {
            let yc = row as f64 + 0.5;
            xs.clear();
            let mut a = p[p.len() - 1];
            for &b in p {
                if (a[1] > yc) != (b[1] > yc) {
                    let x = a[0] + (yc - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                    // Insertion sort: a handful of crossings.
                    let k = xs.partition_point(|&v| v <= x);
                    xs.insert(k, x);
                }
                a = b;
            }
            let cells = &self.blocked[row as usize * w..(row as usize + 1) * w];
            for pair in xs.chunks_exact(2) {
                let lo = ceil_i(pair[0] - 0.5).max(0) as usize;
                let hi = floor_i(pair[1] - 0.5).min(w as i64 - 1);
                if hi < lo as i64 {
                    continue;
                }
                if let Some(k) = cells[lo..=hi as usize].iter().position(|&b| b != 0) {
                    return Some(((lo + k) as i32, row as i32));
                }
            }
        }
        None
    }

    /// Measures the blocked cells with a free neighbour that lie within `radius` (cells) of
    /// the outline's edges, keeping the nearest in `best` (cells) / `best_cell`; cells
    /// farther than `range` (cells) need not be measured.
    fn scan_edges(
        &self,
        edges: &[Edge],
        (ymin, ymax): (f64, f64),
        radius: f64,
        range: f64,
        best: &mut f64,
        best_cell: &mut Option<(i32, i32)>,
    ) {
        let w = self.width as usize;
        let row_lo = ceil_i(ymin - radius - 1.0 - SLACK).max(0);
        let row_hi = floor_i(ymax + radius + SLACK).min(self.height as i64 - 1);
        for row in row_lo..=row_hi {
            // Cells of this row within `radius` of an edge lie within `radius` (across) of
            // the part of the edge in the band y ∈ [row − radius, row + 1 + radius].
            let (y0, y1) = (row as f64 - radius, row as f64 + 1.0 + radius);
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for e in edges {
                if let Some((xa, xb)) = e.x_range_in_band(y0, y1) {
                    lo = lo.min(xa);
                    hi = hi.max(xb);
                }
            }
            if lo > hi {
                continue;
            }
            let c_lo = ceil_i(lo - radius - 1.0 - SLACK).max(0) as usize;
            let c_hi = floor_i(hi + radius + SLACK).min(w as i64 - 1);
            if c_hi < c_lo as i64 {
                continue;
            }
            let row = row as i32;
            let base = row as usize * w;
            let cells = &self.blocked[base + c_lo..=base + c_hi as usize];
            for (chunk_index, chunk) in cells.chunks(32).enumerate() {
                if chunk.iter().fold(0u8, |acc, &b| acc | b) == 0 {
                    continue;
                }
                for (k, &b) in chunk.iter().enumerate() {
                    if b == 0 {
                        continue;
                    }
                    let col = (c_lo + chunk_index * 32 + k) as i32;
                    if !self.has_free_neighbour(col, row) {
                        continue;
                    }
                    measure_cell(edges, col, row, range, best, best_cell);
                }
            }
        }
    }

    #[inline]
    fn has_free_neighbour(&self, col: i32, row: i32) -> bool {
        !self.occupied(col - 1, row)
            || !self.occupied(col + 1, row)
            || !self.occupied(col, row - 1)
            || !self.occupied(col, row + 1)
    }
}

/// The exact distance from the outline's edges to the square of cell (col, row), kept if
/// it beats `best` (cells); distances beyond `range` (cells) need not be measured.
#[inline]
fn measure_cell(
    edges: &[Edge],
    col: i32,
    row: i32,
    range: f64,
    best: &mut f64,
    best_cell: &mut Option<(i32, i32)>,
) {
    let lo = [col as f64, row as f64];
    let hi = [lo[0] + 1.0, lo[1] + 1.0];
    let centre = [lo[0] + 0.5, lo[1] + 0.5];
    // An edge farther than min(best, range) + half a diagonal from the centre cannot come
    // within min(best, range) of the square.
    let bound = best.min(range) + HALF_DIAGONAL;
    let bound2 = bound * bound;
    let mut best2 = *best * *best;
    let mut improved = false;
    for e in edges {
        if e.point_d2(centre) <= bound2 {
            let d2 = e.box_d2(lo, hi);
            if d2 < best2 {
                best2 = d2;
                improved = true;
            }
        }
    }
    if improved {
        *best = best2.sqrt();
        *best_cell = Some((col, row));
    }
}

/// An outline edge a–b (grid coordinates) with what the scans reuse.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: [f64; 2],
    b: [f64; 2],
    /// b − a.
    d: [f64; 2],
    /// 1 / |b − a|² (0 for a point).
    inv_len2: f64,
    /// The y-extent, and x at its ends.
    y_lo: f64,
    y_hi: f64,
    x_at_y_lo: f64,
    /// dx / dy (0 for a horizontal edge).
    dx_dy: f64,
    /// The x-extent.
    x_min: f64,
    x_max: f64,
}

impl Edge {
    fn new(a: [f64; 2], b: [f64; 2]) -> Self {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let (low, _) = if a[1] <= b[1] { (a, b) } else { (b, a) };
        Edge {
            a,
            b,
            d,
            inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
            y_lo: a[1].min(b[1]),
            y_hi: a[1].max(b[1]),
            x_at_y_lo: low[0],
            dx_dy: if d[1] != 0.0 { d[0] / d[1] } else { 0.0 },
            x_min: a[0].min(b[0]),
            x_max: a[0].max(b[0]),
        }
    }

    /// The outline's edges, the last vertex joined to the first.
    fn of(p: &[[f64; 2]]) -> Vec<Edge> {
        let mut a = p[p.len() - 1];
        p.iter()
            .map(|&b| {
                let e = Edge::new(a, b);
                a = b;
                e
            })
            .collect()
    }

    /// The x-range (with [`SLACK`]) of the part of the edge with y in [y0, y1], if any.
    #[inline]
    fn x_range_in_band(&self, y0: f64, y1: f64) -> Option<(f64, f64)> {
        let (ya, yb) = (y0.max(self.y_lo), y1.min(self.y_hi));
        if ya > yb {
            return None;
        }
        if self.d[1] == 0.0 {
            return Some((self.x_min - SLACK, self.x_max + SLACK));
        }
        let xa = self.x_at_y_lo + (ya - self.y_lo) * self.dx_dy;
        let xb = self.x_at_y_lo + (yb - self.y_lo) * self.dx_dy;
        Some((
            xa.min(xb).max(self.x_min) - SLACK,
            xa.max(xb).min(self.x_max) + SLACK,
        ))
    }

    /// Squared distance from point q to the edge.
    #[inline]
    fn point_d2(&self, q: [f64; 2]) -> f64 {
        let (qx, qy) = (q[0] - self.a[0], q[1] - self.a[1]);
        let t = ((qx * self.d[0] + qy * self.d[1]) * self.inv_len2).clamp(0.0, 1.0);
        let (ex, ey) = (qx - t * self.d[0], qy - t * self.d[1]);
        ex * ex + ey * ey
    }

    /// Squared distance between the edge and the closed box [lo, hi].
    #[inline]
    fn box_d2(&self, lo: [f64; 2], hi: [f64; 2]) -> f64 {
        segment_box_d2(self.a, self.b, lo, hi)
    }
}

/// ⌊x⌋ as an integer (saturating), without a libm call on targets lacking SSE4.1.
#[inline]
fn floor_i(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from((t as f64) > x)
}

/// ⌈x⌉ as an integer (saturating).
#[inline]
fn ceil_i(x: f64) -> i64 {
    let t = x as i64;
    t + i64::from((t as f64) < x)
}

fn y_extent(p: &[[f64; 2]]) -> (f64, f64) {
    p.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v[1]), hi.max(v[1]))
        })
}

/// Squared distance from point q to segment a–b.
#[inline]
fn point_segment_d2(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (qx, qy) = (q[0] - a[0], q[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((qx * dx + qy * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (qx - t * dx, qy - t * dy);
    ex * ex + ey * ey
}

/// Squared distance from point q to the box [lo, hi].
#[inline]
fn point_box_d2(q: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let ex = (lo[0] - q[0]).max(q[0] - hi[0]).max(0.0);
    let ey = (lo[1] - q[1]).max(q[1] - hi[1]).max(0.0);
    ex * ex + ey * ey
}

/// Whether segment a–b meets the closed box [lo, hi] (Liang–Barsky).
#[inline]
fn segment_hits_box(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        if d == 0.0 {
            if a[axis] < lo[axis] || a[axis] > hi[axis] {
                return false;
            }
        } else {
            let ta = (lo[axis] - a[axis]) / d;
            let tb = (hi[axis] - a[axis]) / d;
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Squared distance between segment a–b and the closed box [lo, hi]: 0 if they meet,
/// else attained at an endpoint of the segment or a corner of the box.
#[inline]
fn segment_box_d2(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    if segment_hits_box(a, b, lo, hi) {
        return 0.0;
    }
    let mut d2 = point_box_d2(a, lo, hi).min(point_box_d2(b, lo, hi));
    for corner in [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]] {
        d2 = d2.min(point_segment_d2(corner, a, b));
    }
    d2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_box_cases() {
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        // Through, touching an edge, touching a corner, apart.
        assert_eq!(segment_box_d2([-1.0, 0.5], [2.0, 0.5], lo, hi), 0.0);
        assert_eq!(segment_box_d2([-1.0, 1.0], [2.0, 1.0], lo, hi), 0.0);
        assert_eq!(segment_box_d2([0.0, 2.0], [2.0, 0.0], lo, hi), 0.0);
        assert_eq!(segment_box_d2([2.0, 0.0], [2.0, 1.0], lo, hi), 1.0);
        assert_eq!(segment_box_d2([0.0, 3.0], [3.0, 0.0], lo, hi), 0.5);
        // A point segment.
        assert_eq!(segment_box_d2([3.0, 5.0], [3.0, 5.0], lo, hi), 4.0 + 16.0);
    }
}
