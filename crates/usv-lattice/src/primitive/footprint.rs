//! The vessel footprint: the outline from the spec, made convex and grown by the margin.
//!
//! Body frame: x forward, y to port (left), metres, about the reference point that a
//! lattice state places. The outline used for collision checks and swaths is
//!
//! 1. the **convex hull** of `polygon_m` — a non-convex outline is replaced by its hull,
//!    which is conservative (it never misses a collision) and is what every swath and
//!    shape test in this crate uses; a concave notch of a hull is rarely worth modelling
//!    for a ship, and a planner that needs it can split the outline into convex parts;
//! 2. grown by `margin_m` all round: the exact offset of a convex polygon is its Minkowski
//!    sum with a disc (straight edges pushed out by the margin, round corners). The round
//!    corners are replaced by a *circumscribed* polyline (each corner arc split into pieces
//!    of at most 22.5°, the polyline's vertices at `margin / cos(piece / 2)` from the
//!    corner), so the grown polygon contains the exact offset and exceeds it by at most
//!    `margin · (1 / cos 11.25° − 1)` ≈ 2 % of the margin, only near corners.
//!
//! The result is kept in `f64` (for swaths) and as a parry2d [`ConvexPolygon`] (`f32`, the
//! precision parry2d 0.31 is built with here) for exact shape queries.

use parry2d::math::{Pose as ParryPose, Vector};
use parry2d::shape::ConvexPolygon;
use thiserror::Error;

use crate::lattice::spec::FootprintSpec;
use crate::primitive::Pose;

/// A footprint outline that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FootprintError {
    /// A vertex of `polygon_m` is NaN or infinite.
    #[error("footprint vertex {index} = {vertex:?} is not finite")]
    NonFinite {
        /// Its position in `polygon_m`.
        index: usize,
        /// The vertex.
        vertex: [f64; 2],
    },
    /// `margin_m` is negative, NaN or infinite.
    #[error("footprint margin {0} m must be finite and ≥ 0")]
    BadMargin(f64),
    /// The outline has fewer than three vertices off one line.
    #[error("footprint outline {0:?} has no area (needs 3 vertices not on one line)")]
    Degenerate(Vec<[f64; 2]>),
}

/// The grown convex vessel outline (see the module doc).
#[derive(Debug, Clone)]
pub struct Footprint {
    vertices: Vec<[f64; 2]>,
    reach_m: f64,
    shape: ConvexPolygon,
    hull_taken: bool,
}

impl PartialEq for Footprint {
    fn eq(&self, other: &Self) -> bool {
        self.vertices == other.vertices
    }
}

impl Footprint {
    /// The footprint a lattice spec states.
    pub fn new(spec: &FootprintSpec) -> Result<Self, FootprintError> {
        Self::from_polygon(&spec.polygon_m, spec.margin_m)
    }

    /// The convex hull of `polygon_m` (body frame), grown by `margin_m`.
    pub fn from_polygon(polygon_m: &[[f64; 2]], margin_m: f64) -> Result<Self, FootprintError> {
        for (index, v) in polygon_m.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(FootprintError::NonFinite { index, vertex: *v });
            }
        }
        if !(margin_m.is_finite() && margin_m >= 0.0) {
            return Err(FootprintError::BadMargin(margin_m));
        }
        let hull = convex_hull(polygon_m);
        if hull.len() < 3 || polygon_area(&hull) <= 1e-12 * bbox_diag2(&hull) {
            return Err(FootprintError::Degenerate(polygon_m.to_vec()));
        }
        let hull_taken = !is_same_cycle(polygon_m, &hull);
        let vertices = if margin_m > 0.0 {
            grow(&hull, margin_m)
        } else {
            hull
        };
        let reach_m = vertices
            .iter()
            .map(|v| v[0].hypot(v[1]))
            .fold(0.0, f64::max);
        let points: Vec<Vector> = vertices
            .iter()
            .map(|v| Vector::new(v[0] as f32, v[1] as f32))
            .collect();
        let shape = ConvexPolygon::from_convex_polyline(points)
            .ok_or_else(|| FootprintError::Degenerate(polygon_m.to_vec()))?;
        Ok(Self {
            vertices,
            reach_m,
            shape,
            hull_taken,
        })
    }

    /// The grown convex outline, counter-clockwise, body frame, metres.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The largest distance of the grown outline from the reference point (the body-frame
    /// origin): every point of the vessel lies within this radius of its lattice position,
    /// whatever its heading.
    pub fn reach_m(&self) -> f64 {
        self.reach_m
    }

    /// The grown outline as a parry2d shape (body frame, `f32`).
    pub fn shape(&self) -> &ConvexPolygon {
        &self.shape
    }

    /// True if the spec's outline was not convex (or not counter-clockwise, or had inner
    /// vertices) and its convex hull is used instead.
    pub fn hull_taken(&self) -> bool {
        self.hull_taken
    }

    /// The parry2d placement of the footprint at `pose` (map frame). Note parry2d's `f32`:
    /// for exact tests far from the origin, place relative to a nearby point instead.
    pub fn parry_pose(pose: &Pose) -> ParryPose {
        ParryPose::new(
            Vector::new(pose.x_m as f32, pose.y_m as f32),
            pose.heading_rad as f32,
        )
    }

    /// The grown outline placed at `(x_m, y_m)` with `heading_rad` (map frame, `f64`).
    pub fn placed(&self, x_m: f64, y_m: f64, heading_rad: f64) -> Vec<[f64; 2]> {
        let mut out = Vec::with_capacity(self.vertices.len());
        self.place_into(x_m, y_m, heading_rad, &mut out);
        out
    }

    /// [`Footprint::placed`], appended to `out`.
    pub fn place_into(&self, x_m: f64, y_m: f64, heading_rad: f64, out: &mut Vec<[f64; 2]>) {
        let (s, c) = heading_rad.sin_cos();
        out.extend(
            self.vertices
                .iter()
                .map(|&[u, v]| [x_m + c * u - s * v, y_m + s * u + c * v]),
        );
    }
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points,
/// starting from the lowest-x (then lowest-y) point. Fewer than 3 points come back as the
/// distinct input points.
pub(crate) fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.to_vec();
    p.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    convex_hull_sorted(&p)
}

/// [`convex_hull`] of points already sorted by (x, y) and deduplicated.
pub(crate) fn convex_hull_sorted(p: &[[f64; 2]]) -> Vec<[f64; 2]> {
    if p.len() < 3 {
        return p.to_vec();
    }
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(p.len() + 1);
    hull_into(p, &mut hull);
    hull
}

/// [`convex_hull_sorted`] into a reused buffer.
pub(crate) fn hull_into(p: &[[f64; 2]], hull: &mut Vec<[f64; 2]>) {
    hull.clear();
    if p.len() < 3 {
        hull.extend_from_slice(p);
        return;
    }
    for &q in p {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
            hull.pop();
        }
        hull.push(q);
    }
    hull.pop();
    let start = hull.len();
    for &q in p.iter().rev() {
        while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
        {
            hull.pop();
        }
        hull.push(q);
    }
    hull.pop();
}

/// (b − a) × (c − a).
#[inline]
pub(crate) fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0
}

fn bbox_diag2(p: &[[f64; 2]]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for v in p {
        for k in 0..2 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)
}

/// True if `a` lists the same vertices as `hull` in the same cyclic order.
fn is_same_cycle(a: &[[f64; 2]], hull: &[[f64; 2]]) -> bool {
    if a.len() != hull.len() {
        return false;
    }
    let Some(start) = a.iter().position(|v| *v == hull[0]) else {
        return false;
    };
    (0..a.len()).all(|k| a[(start + k) % a.len()] == hull[k])
}

/// Grows a convex counter-clockwise polygon by `margin` (see the module doc).
fn grow(hull: &[[f64; 2]], margin: f64) -> Vec<[f64; 2]> {
    use std::f64::consts::PI;
    let n = hull.len();
    let normal = |i: usize| {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        [dy / len, -dx / len]
    };
    let mut out = Vec::with_capacity(n * 4);
    for (i, &v) in hull.iter().enumerate() {
        let na = normal((i + n - 1) % n);
        let nb = normal(i);
        let alpha = na[1].atan2(na[0]);
        let turn = (na[0] * nb[1] - na[1] * nb[0]).atan2(na[0] * nb[0] + na[1] * nb[1]);
        let turn = turn.max(0.0);
        let pieces = ((turn / (PI / 8.0)).ceil() as usize).max(1);
        let step = turn / pieces as f64;
        let dist = margin / (step / 2.0).cos();
        for j in 0..pieces {
            let a = alpha + (j as f64 + 0.5) * step;
            out.push([v[0] + dist * a.cos(), v[1] + dist * a.sin()]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_without_margin_is_itself() {
        let rect = [[1.0, 0.5], [-1.0, 0.5], [-1.0, -0.5], [1.0, -0.5]];
        let f = Footprint::from_polygon(&rect, 0.0).unwrap();
        assert_eq!(f.vertices().len(), 4);
        assert!((f.reach_m() - 1.25f64.sqrt()).abs() < 1e-12);
        assert!(!f.hull_taken());
    }

    #[test]
    fn margin_contains_exact_offset_and_stays_tight() {
        let tri = [[2.0, 0.0], [-1.0, 1.0], [-1.0, -1.0]];
        let m = 0.3;
        let f = Footprint::from_polygon(&tri, m).unwrap();
        let hull = convex_hull(&tri);
        // Distance from each grown vertex to the original triangle lies in [m, m / cos 11.25°].
        for &v in f.vertices() {
            let d = (0..3)
                .map(|i| seg_dist(v, hull[i], hull[(i + 1) % 3]))
                .fold(f64::INFINITY, f64::min);
            assert!(d >= m - 1e-12 && d <= m / (std::f64::consts::PI / 16.0).cos() + 1e-12);
        }
        // Every edge of the grown outline stays at distance ≥ m from the triangle
        // (so the exact offset is inside): check the edge midpoints too.
        let g = f.vertices();
        for i in 0..g.len() {
            let (a, b) = (g[i], g[(i + 1) % g.len()]);
            let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            let d = (0..3)
                .map(|k| seg_dist(mid, hull[k], hull[(k + 1) % 3]))
                .fold(f64::INFINITY, f64::min);
            assert!(d >= m - 1e-9, "edge {i} midpoint at {d}");
        }
        assert!((f.reach_m() - (2.0 + m / (std::f64::consts::PI / 16.0).cos())).abs() < 0.02);
    }

    #[test]
    fn non_convex_outline_uses_hull() {
        let notch = [
            [1.0, 1.0],
            [0.0, 0.2],
            [-1.0, 1.0],
            [-1.0, -1.0],
            [1.0, -1.0],
        ];
        let f = Footprint::from_polygon(&notch, 0.0).unwrap();
        assert!(f.hull_taken());
        assert_eq!(f.vertices().len(), 4);
        assert!(matches!(
            Footprint::from_polygon(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], 0.1),
            Err(FootprintError::Degenerate(_))
        ));
        assert!(Footprint::from_polygon(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 2.0]], 0.1).is_err());
        assert!(Footprint::from_polygon(&notch, -1.0).is_err());
    }

    fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    }
}
