//! The map's obstacles one by one: its blocked cells split into connected obstacles
//! (8-neighbours), and for each the closest point to any position within a range, from a
//! feature transform (the distance field that also keeps *which* cell is nearest) over a
//! window around the obstacle. A potential field repels from every obstacle's closest
//! point, as the thesis' field does from every polygon's.

use super::OccupancyMap;
use super::distance::nearest_blocked_cells_cancellable;
use crate::cancel::{Cancel, Cancelled};

/// The closest point of one obstacle to a position (map frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// Which obstacle (its index in [`ObstacleComponents`], in row-major order of its first
    /// cell from the south-west corner).
    pub obstacle: u32,
    /// East (m).
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
    /// From the position (m).
    pub distance_m: f64,
}

/// One obstacle: its window of the map and, per window cell, the nearest of its cells.
#[derive(Debug, Clone, PartialEq)]
struct Component {
    col0: i32,
    row0: i32,
    width: usize,
    height: usize,
    cells: usize,
    /// Window index `row * width + col` of the nearest cell of this obstacle (`u32::MAX`:
    /// none, only for an empty window, which cannot happen).
    nearest: Vec<u32>,
}

/// The connected obstacles of a map (blocked cells, unknown ones too unless the map says
/// otherwise), each with its closest points within `range_m`.
///
/// The closest point is the nearest point of the obstacle cell whose centre is nearest to
/// the centre of the cell containing the position (exact for cell centres; off by less
/// than a cell diagonal elsewhere).
///
/// ```
/// use usv_lattice::map::{ObstacleComponents, Occupancy, OccupancyMap, Origin};
/// let mut cells = vec![Occupancy::Free; 10 * 10];
/// cells[5 * 10 + 2] = Occupancy::Occupied; // (2, 5)
/// cells[5 * 10 + 8] = Occupancy::Occupied; // (8, 5), a second obstacle
/// let map = OccupancyMap::from_cells(10, 10, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
/// let obstacles = ObstacleComponents::new(&map, 20.0);
/// assert_eq!(obstacles.len(), 2);
/// let mut near = Vec::new();
/// obstacles.closest_points(5.5, 5.5, &mut near);
/// assert_eq!(near.len(), 2);
/// assert!((near[0].x_m - 3.0).abs() < 1e-12 && (near[0].distance_m - 2.5).abs() < 1e-12);
/// assert!((near[1].x_m - 8.0).abs() < 1e-12 && (near[1].distance_m - 2.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleComponents {
    map_width: i32,
    map_height: i32,
    range_m: f64,
    resolution: f64,
    origin: super::Origin,
    cos_yaw: f64,
    sin_yaw: f64,
    components: Vec<Component>,
}

impl ObstacleComponents {
    /// Splits `map`'s blocked cells into obstacles and prepares the closest points of each
    /// within `range_m` of it (a negative or NaN range is taken as 0).
    pub fn new(map: &OccupancyMap, range_m: f64) -> Self {
        crate::cancel::never(Self::new_cancellable(map, range_m, Cancel::NEVER))
    }

    /// As [`Self::new`], stopping with [`Cancelled`] once `cancel` is raised: polled once
    /// per row of the map's cells and per row of each obstacle's closest-point field.
    pub fn new_cancellable(
        map: &OccupancyMap,
        range_m: f64,
        cancel: Cancel<'_>,
    ) -> Result<Self, Cancelled> {
        let range_m = if range_m.is_finite() {
            range_m.max(0.0)
        } else if range_m == f64::INFINITY {
            f64::MAX
        } else {
            0.0
        };
        let (w, h) = (map.width() as usize, map.height() as usize);
        let blocked = map.blocked_cells();
        let mut label = vec![u32::MAX; w * h];
        let mut components = Vec::new();
        let mut stack = Vec::new();
        let margin = (range_m / map.resolution())
            .ceil()
            .min(f64::from(i32::MAX / 4)) as i64
            + 1;
        for start in 0..w * h {
            if start % w.max(1) == 0 {
                cancel.check()?;
            }
            if blocked[start] == 0 || label[start] != u32::MAX {
                continue;
            }
            let id = components.len() as u32;
            label[start] = id;
            stack.push(start);
            let (mut c0, mut c1, mut r0, mut r1) = (start % w, start % w, start / w, start / w);
            let mut members = Vec::new();
            while let Some(i) = stack.pop() {
                // a row's worth of cells of a large obstacle between polls
                if members.len() % w.max(1) == w.max(1) - 1 {
                    cancel.check()?;
                }
                members.push(i);
                let (c, r) = (i % w, i / w);
                (c0, c1, r0, r1) = (c0.min(c), c1.max(c), r0.min(r), r1.max(r));
                for dr in -1i64..=1 {
                    for dc in -1i64..=1 {
                        let (cc, rr) = (c as i64 + dc, r as i64 + dr);
                        if cc < 0 || rr < 0 || cc >= w as i64 || rr >= h as i64 {
                            continue;
                        }
                        let j = rr as usize * w + cc as usize;
                        if blocked[j] != 0 && label[j] == u32::MAX {
                            label[j] = id;
                            stack.push(j);
                        }
                    }
                }
            }
            let col0 = (c0 as i64 - margin).max(0) as usize;
            let row0 = (r0 as i64 - margin).max(0) as usize;
            let col1 = (c1 as i64 + margin).min(w as i64 - 1) as usize;
            let row1 = (r1 as i64 + margin).min(h as i64 - 1) as usize;
            let (ww, wh) = (col1 - col0 + 1, row1 - row0 + 1);
            let mut window = vec![0u8; ww * wh];
            for &i in &members {
                window[(i / w - row0) * ww + (i % w - col0)] = 1;
            }
            let nearest = nearest_blocked_cells_cancellable(&window, ww, wh, cancel)?
                .into_iter()
                .map(|n| n.unwrap_or(u32::MAX))
                .collect();
            components.push(Component {
                col0: col0 as i32,
                row0: row0 as i32,
                width: ww,
                height: wh,
                cells: members.len(),
                nearest,
            });
        }
        Ok(Self {
            map_width: map.width() as i32,
            map_height: map.height() as i32,
            range_m,
            resolution: map.resolution(),
            origin: map.origin(),
            cos_yaw: map.cos_yaw,
            sin_yaw: map.sin_yaw,
            components,
        })
    }

    /// How many obstacles the map holds.
    pub fn len(&self) -> usize {
        self.components.len()
    }

    /// Whether the map holds no obstacle.
    pub fn is_empty(&self) -> bool {
        self.components.is_empty()
    }

    /// The cells of obstacle `index`.
    pub fn cell_count(&self, index: usize) -> Option<usize> {
        self.components.get(index).map(|c| c.cells)
    }

    /// The range the closest points were prepared for (m).
    pub fn range_m(&self) -> f64 {
        self.range_m
    }

    /// Replaces `out` with the closest point of every obstacle within the range of the
    /// map-frame point `(x_m, y_m)`, in obstacle order (none for a point off the map).
    pub fn closest_points(&self, x_m: f64, y_m: f64, out: &mut Vec<ClosestPoint>) {
        out.clear();
        self.for_each_closest(x_m, y_m, |c| out.push(c));
    }

    /// Calls `f` with the closest point of every obstacle within the range of `(x_m, y_m)`,
    /// in obstacle order (as [`Self::closest_points`], without a buffer).
    pub fn for_each_closest(&self, x_m: f64, y_m: f64, mut f: impl FnMut(ClosestPoint)) {
        let (dx, dy) = (x_m - self.origin.x_m, y_m - self.origin.y_m);
        let gx = (self.cos_yaw * dx + self.sin_yaw * dy) / self.resolution;
        let gy = (-self.sin_yaw * dx + self.cos_yaw * dy) / self.resolution;
        let (c, r) = (gx.floor(), gy.floor());
        // NaN fails every comparison.
        if !(c >= 0.0
            && r >= 0.0
            && c < f64::from(self.map_width)
            && r < f64::from(self.map_height))
        {
            return;
        }
        let (c, r) = (c as i32, r as i32);
        for (id, comp) in self.components.iter().enumerate() {
            let (lc, lr) = (c - comp.col0, r - comp.row0);
            if lc < 0 || lr < 0 || lc as usize >= comp.width || lr as usize >= comp.height {
                continue;
            }
            let n = comp.nearest[lr as usize * comp.width + lc as usize];
            if n == u32::MAX {
                continue;
            }
            let n = n as usize;
            let nc = f64::from(comp.col0) + (n % comp.width) as f64;
            let nr = f64::from(comp.row0) + (n / comp.width) as f64;
            // The nearest point of that cell's square.
            let (qx, qy) = (gx.clamp(nc, nc + 1.0), gy.clamp(nr, nr + 1.0));
            let distance_m = (qx - gx).hypot(qy - gy) * self.resolution;
            if distance_m > self.range_m {
                continue;
            }
            let (u, v) = (qx * self.resolution, qy * self.resolution);
            f(ClosestPoint {
                obstacle: id as u32,
                x_m: self.origin.x_m + self.cos_yaw * u - self.sin_yaw * v,
                y_m: self.origin.y_m + self.sin_yaw * u + self.cos_yaw * v,
                distance_m,
            });
        }
    }
}

/// The first cell a straight segment between two map-frame points passes through that is
/// blocked or off the map (every cell the segment touches, in order from `a`), or `None`.
///
/// ```
/// use usv_lattice::map::{first_blocked_on_segment, Occupancy, OccupancyMap, Origin};
/// let mut cells = vec![Occupancy::Free; 5 * 5];
/// cells[2 * 5 + 2] = Occupancy::Occupied;
/// let map = OccupancyMap::from_cells(5, 5, 1.0, Origin::new(0.0, 0.0), cells).unwrap();
/// assert_eq!(first_blocked_on_segment(&map, (0.5, 2.5), (4.5, 2.5)), Some((2, 2)));
/// assert_eq!(first_blocked_on_segment(&map, (0.5, 0.5), (4.5, 0.5)), None);
/// assert_eq!(first_blocked_on_segment(&map, (4.5, 0.5), (5.5, 0.5)), Some((5, 0)));
/// ```
pub fn first_blocked_on_segment(
    map: &OccupancyMap,
    a: (f64, f64),
    b: (f64, f64),
) -> Option<(i32, i32)> {
    let (ax, ay) = map.point_to_grid(a.0, a.1);
    let (bx, by) = map.point_to_grid(b.0, b.1);
    if !(ax.is_finite() && ay.is_finite() && bx.is_finite() && by.is_finite()) {
        return Some((i32::MIN, i32::MIN));
    }
    // Amanatides & Woo's traversal; a segment through a cell corner visits both side cells
    // (conservative: a point vessel may not slip between two diagonal blocked cells).
    let clamp = |v: f64| v.clamp(f64::from(i32::MIN / 2), f64::from(i32::MAX / 2)) as i64;
    let (mut c, mut r) = (clamp(ax.floor()), clamp(ay.floor()));
    let (ec, er) = (clamp(bx.floor()), clamp(by.floor()));
    let blocked = |c: i64, r: i64| {
        let (ci, ri) = (c as i32, r as i32);
        (c != i64::from(ci) || r != i64::from(ri) || map.occupied(ci, ri)).then_some((ci, ri))
    };
    let (dx, dy) = (bx - ax, by - ay);
    let (sc, sr) = (dx.signum() as i64, dy.signum() as i64);
    let next = |p: f64, d: f64| {
        if d > 0.0 {
            p.floor() + 1.0 - p
        } else {
            p - p.floor()
        }
    };
    let (mut tx, mut ty) = (
        if dx != 0.0 {
            next(ax, dx) / dx.abs()
        } else {
            f64::INFINITY
        },
        if dy != 0.0 {
            next(ay, dy) / dy.abs()
        } else {
            f64::INFINITY
        },
    );
    let (stx, sty) = (1.0 / dx.abs(), 1.0 / dy.abs());
    let steps = (ec - c).abs() + (er - r).abs();
    if let Some(hit) = blocked(c, r) {
        return Some(hit);
    }
    for _ in 0..steps {
        if (tx - ty).abs() < 1e-12 {
            // Through a corner: both neighbours, then the diagonal cell.
            if let Some(hit) = blocked(c + sc, r).or_else(|| blocked(c, r + sr)) {
                return Some(hit);
            }
            c += sc;
            r += sr;
            tx += stx;
            ty += sty;
        } else if tx < ty {
            c += sc;
            tx += stx;
        } else {
            r += sr;
            ty += sty;
        }
        if let Some(hit) = blocked(c, r) {
            return Some(hit);
        }
        if c == ec && r == er {
            break;
        }
    }
    None
}
