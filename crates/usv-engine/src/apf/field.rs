//! The obstacles a potential field sees, and the field itself: the thesis' repulsion from
//! each obstacle's closest point plus a unit pull to the goal.
//!
//! Two sources of obstacles: a map, whose blocked cells split into connected obstacles
//! with their closest points from a feature transform ([`ObstacleComponents`]), and
//! polygons (the thesis' scene, its closest points computed as its code does, edge by edge).

use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::map::{ObstacleComponents, OccupancyMap, first_blocked_on_segment, thesis};

use super::options::ApfOptions;

/// Where a step ran into something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// East (m): the blocked cell's centre, or where the step crosses a polygon's edge.
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
    /// The step left the map (or the scene's bounds) rather than hit an obstacle.
    pub off_map: bool,
}

/// What the field needs of its obstacles.
pub trait FieldObstacles {
    /// Replaces `out` with the closest point `[x_m, y_m]` of every obstacle within
    /// `range_m` of `(x_m, y_m)`.
    fn closest_points(&self, x_m: f64, y_m: f64, range_m: f64, out: &mut Vec<[f64; 2]>);
    /// The first contact of a point moving straight from `a` to `b`, if any.
    fn contact(&self, a: [f64; 2], b: [f64; 2]) -> Option<Contact>;
}

/// A map's obstacles for the field.
#[derive(Debug, Clone)]
pub struct MapField<'a> {
    map: &'a OccupancyMap,
    obstacles: ObstacleComponents,
}

impl<'a> MapField<'a> {
    /// The obstacles of `map`, their closest points prepared within `range_m`.
    pub fn new(map: &'a OccupancyMap, range_m: f64) -> Self {
        Self {
            map,
            obstacles: ObstacleComponents::new(map, range_m),
        }
    }

    /// As [`Self::new`], stopping with [`Cancelled`] once `cancel` is raised (polled once
    /// per row of the map and of each obstacle's closest-point field).
    pub fn new_cancellable(
        map: &'a OccupancyMap,
        range_m: f64,
        cancel: Cancel<'_>,
    ) -> std::result::Result<Self, Cancelled> {
        Ok(Self {
            map,
            obstacles: ObstacleComponents::new_cancellable(map, range_m, cancel)?,
        })
    }

    /// How many obstacles the map holds.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }
}

impl FieldObstacles for MapField<'_> {
    fn closest_points(&self, x_m: f64, y_m: f64, range_m: f64, out: &mut Vec<[f64; 2]>) {
        out.clear();
        self.obstacles.for_each_closest(x_m, y_m, |c| {
            if c.distance_m <= range_m {
                out.push([c.x_m, c.y_m]);
            }
        });
    }

    fn contact(&self, a: [f64; 2], b: [f64; 2]) -> Option<Contact> {
        let (col, row) = first_blocked_on_segment(self.map, (a[0], a[1]), (b[0], b[1]))?;
        let off_map = self.map.index(col, row).is_none();
        let (x_m, y_m) = if col == i32::MIN {
            (b[0], b[1])
        } else {
            self.map.cell_center(col, row)
        };
        Some(Contact { x_m, y_m, off_map })
    }
}

/// Obstacle polygons in a rectangle (map frame, metres), as the thesis' scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonScene {
    /// The polygons, each a ring of vertices (either orientation, not closed).
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// The scene's rectangle: `[min_x, min_y, max_x, max_y]` (m).
    pub bounds_m: [f64; 4],
}

impl PolygonScene {
    /// The thesis' scene: its seven polygons (`APF test/APF_v2.py`), 1 m per pixel, on
    /// 500 × 500 m, in map coordinates (`y_map = 500 − y_image`).
    ///
    /// ```
    /// let scene = usv_engine::apf::PolygonScene::thesis();
    /// assert_eq!(scene.polygons.len(), 7);
    /// assert!(scene.contains([300.0, 300.0])); // inside the concave obstacle
    /// assert!(!scene.contains([400.0, 150.0])); // the thesis' start
    /// ```
    pub fn thesis() -> Self {
        Self {
            polygons: thesis::THESIS_POLYGONS_IMAGE
                .iter()
                .map(|poly| {
                    poly.iter()
                        .map(|&p| {
                            let (x, y) = thesis::thesis_image_to_map(p);
                            [x, y]
                        })
                        .collect()
                })
                .collect(),
            bounds_m: [0.0, 0.0, 500.0, 500.0],
        }
    }

    /// The thesis' start and goal in map coordinates: image (400, 350) and (300, 50).
    pub fn thesis_start_goal() -> ([f64; 2], [f64; 2]) {
        let s = thesis::thesis_image_to_map(thesis::THESIS_APF_START_IMAGE);
        let g = thesis::thesis_image_to_map(thesis::THESIS_APF_GOAL_IMAGE);
        ([s.0, s.1], [g.0, g.1])
    }

    /// Whether `p` lies inside a polygon (even–odd rule) or outside the rectangle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        !self.in_bounds(p) || self.polygons.iter().any(|poly| inside(poly, p))
    }

    fn in_bounds(&self, p: [f64; 2]) -> bool {
        let [x0, y0, x1, y1] = self.bounds_m;
        p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1
    }
}

/// The point of segment `ab` closest to `p` (the thesis' `GetClosestPointOf2`: the
/// projection, clamped to the segment).
fn closest_on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    if len2 == 0.0 {
        return a;
    }
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
    [a[0] + ab[0] * t, a[1] + ab[1] * t]
}

fn edges(poly: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    poly.iter()
        .zip(poly.iter().cycle().skip(1))
        .map(|(&a, &b)| (a, b))
}

fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut odd = false;
    for (a, b) in edges(poly) {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                odd = !odd;
            }
        }
    }
    odd
}

/// Where segments `pq` and `ab` cross, as the fraction along `pq`.
fn crossing(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let r = [q[0] - p[0], q[1] - p[1]];
    let s = [b[0] - a[0], b[1] - a[1]];
    let den = r[0] * s[1] - r[1] * s[0];
    if den == 0.0 {
        return None;
    }
    let ap = [a[0] - p[0], a[1] - p[1]];
    let t = (ap[0] * s[1] - ap[1] * s[0]) / den;
    let u = (ap[0] * r[1] - ap[1] * r[0]) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

impl FieldObstacles for PolygonScene {
    fn closest_points(&self, x_m: f64, y_m: f64, range_m: f64, out: &mut Vec<[f64; 2]>) {
        out.clear();
        let p = [x_m, y_m];
        for poly in &self.polygons {
            let mut best = (f64::INFINITY, p);
            for (a, b) in edges(poly) {
                let q = closest_on_segment(a, b, p);
                let d2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
                if d2 < best.0 {
                    best = (d2, q);
                }
            }
            if best.0.sqrt() <= range_m {
                out.push(best.1);
            }
        }
    }

    fn contact(&self, a: [f64; 2], b: [f64; 2]) -> Option<Contact> {
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let first = self
            .polygons
            .iter()
            .flat_map(|poly| edges(poly))
            .filter_map(|(e0, e1)| crossing(a, b, e0, e1))
            .reduce(f64::min);
        if let Some(t) = first {
            let [x_m, y_m] = at(t);
            return Some(Contact {
                x_m,
                y_m,
                off_map: false,
            });
        }
        if self.polygons.iter().any(|poly| inside(poly, b)) {
            return Some(Contact {
                x_m: b[0],
                y_m: b[1],
                off_map: false,
            });
        }
        (!self.in_bounds(b)).then_some(Contact {
            x_m: b[0],
            y_m: b[1],
            off_map: true,
        })
    }
}

/// The field at `p` towards `goal`: the sum of the repulsions from `closest` (each pointing
/// away from its point) and the unit attraction. A closest point at the position itself
/// adds nothing (its direction is undefined; the thesis' code returns no field there).
pub fn field_at(
    options: &ApfOptions,
    p: [f64; 2],
    goal: [f64; 2],
    closest: &[[f64; 2]],
) -> [f64; 2] {
    let mut f = [0.0, 0.0];
    for q in closest {
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        let d = dx.hypot(dy);
        if d > 0.0 {
            let m = options.repulsion(d) / d;
            f[0] += m * dx;
            f[1] += m * dy;
        }
    }
    let (gx, gy) = (goal[0] - p[0], goal[1] - p[1]);
    let g = gx.hypot(gy);
    if g > 0.0 {
        f[0] += gx / g;
        f[1] += gy / g;
    }
    f
}
