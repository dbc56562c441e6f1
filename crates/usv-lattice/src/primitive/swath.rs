//! Swaths: the grid cells a footprint touches while it sails along a primitive.
//!
//! **Cell convention.** Lattice points are cell centres. With cell size `r` (a set's
//! [`swath_cell_size_m`](crate::lattice::LatticeSpec::swath_cell_size_m): the lattice
//! resolution or a whole fraction of it), cell `(i, j)` is the closed square
//! `[i·r − r/2, i·r + r/2] × [j·r − r/2, j·r + r/2]` (map frame, metres, relative to the
//! primitive's start lattice point), so the start lattice point is the centre of cell
//! `(0, 0)`. A cell that the footprint only touches on its border counts.
//!
//! **Motion between poses.** The poses sample the motion; between two consecutive poses
//! the vessel is taken to move with its reference point along the chord and its heading
//! turning by exactly `θ₁ − θ₀` (headings are continuous, not wrapped: a pose list that
//! jumps from 3.1 to −3.1 turns almost a full circle), both in proportion — plus an
//! allowance that also covers a circular arc or a clothoid between the two poses with the
//! poses' curvatures (the way primitives really move). A turn on the spot is a pose list
//! with the same position and changing heading.
//!
//! **Method (conservative).** Each pose-to-pose step is split into sub-steps of at most
//! `β = min(0.25, √(0.08·r / reach))` rad of turn. For a sub-step, the footprint placements
//! at both ends are joined into their convex hull: for a pure translation that hull is
//! exactly the swept area, and a rotation by `β` moves any footprint point at most
//! `reach·β²/8` off the straight line between its end positions. The hull is dilated by
//! `δ` = that rotation allowance + the arc/clothoid allowance (`L·|Δθ|/8`, `L²·|κ|max/8`,
//! `reach·L·|Δκ|/8` for the step of length `L`) + a rounding guard, and every cell that the
//! dilated hull touches is taken. The cell test is exact for a convex polygon against an
//! axis-aligned square: the polygon's boundary is clipped to each row's strip, and its
//! x-extent in the strip decides the row's cells (the dilation by `δ` is done with the
//! square, i.e. slightly more than the round dilation). The result is sorted by `(i, j)`,
//! without duplicates, and deterministic (no hashing, no threads).

use super::footprint::{Footprint, FootprintError, hull_into};
use super::{Pose, PrimitiveSet};

/// Recomputes every primitive's swath from the set's spec (footprint, swath cell size).
pub fn recompute_swaths(set: &mut PrimitiveSet) -> Result<(), FootprintError> {
    let footprint = Footprint::new(&set.spec.footprint)?;
    let r = set.spec.swath_cell_size_m();
    for p in &mut set.primitives {
        p.swath = swath(&p.poses, &footprint, r);
    }
    Ok(())
}

/// The cells (see the module doc) that `footprint` touches while moving through `poses`.
///
/// Sorted by `(i, j)`, deduplicated. An empty pose list gives an empty swath; one pose gives
/// the cells of that single placement.
///
/// # Panics
/// If `resolution_m` is not finite and > 0, or a pose position or heading is not finite, or
/// a pose lies more than 2²⁴ cells from the start (readers of outside data check these).
pub fn swath(poses: &[Pose], footprint: &Footprint, resolution_m: f64) -> Vec<[i32; 2]> {
    match try_swath(poses, footprint, resolution_m, f64::INFINITY) {
        Ok(cells) => cells,
        Err(e) => unreachable!("no limit: {e}"),
    }
}

/// The swath would cover too large a region (see [`try_swath`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the swath's region spans {area_cells:.3e} cells (limit {limit_cells:.3e})")]
pub struct SwathTooLarge {
    /// Cells of the region the poses and footprint span (its bounding box).
    pub area_cells: f64,
    /// The limit it was checked against.
    pub limit_cells: f64,
}

/// [`swath`], refused before any work if the region the footprint may sweep (the poses'
/// bounding box grown by the reach and the largest dilation) spans more than `max_cells`
/// cells: time and memory stay bounded for outside data.
///
/// # Panics
/// As [`swath`].
pub fn try_swath(
    poses: &[Pose],
    footprint: &Footprint,
    resolution_m: f64,
    max_cells: f64,
) -> Result<Vec<[i32; 2]>, SwathTooLarge> {
    assert!(
        resolution_m.is_finite() && resolution_m > 0.0,
        "swath resolution {resolution_m} must be finite and > 0"
    );
    if poses.is_empty() {
        return Ok(Vec::new());
    }
    let r = resolution_m;
    let reach = footprint.reach_m();
    let limit = r * f64::from(1u32 << 24);
    let mut extent = 0.0f64;
    for (k, p) in poses.iter().enumerate() {
        assert!(
            p.x_m.is_finite() && p.y_m.is_finite() && p.heading_rad.is_finite(),
            "pose {k} is not finite: {p:?}"
        );
        assert!(
            p.x_m.abs() <= limit && p.y_m.abs() <= limit,
            "pose {k} lies beyond 2^24 cells: {p:?}"
        );
        extent = extent.max(p.x_m.abs()).max(p.y_m.abs());
    }
    // Rounding guard: far above the f64 error of placing vertices, far below a cell.
    let guard = 1e-9 * (1.0 + reach + extent) + 1e-9 * r;
    let beta_max = (0.08 * r / reach.max(1e-12)).sqrt().min(0.25);

    // Per step: the number of sub-steps and the dilation.
    let plan: Vec<(usize, f64)> = poses
        .windows(2)
        .map(|w| step_plan(&w[0], &w[1], reach, beta_max, guard))
        .collect();
    let max_delta = plan.iter().map(|p| p.1).fold(guard, f64::max);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in poses {
        lo = [lo[0].min(p.x_m), lo[1].min(p.y_m)];
        hi = [hi[0].max(p.x_m), hi[1].max(p.y_m)];
    }
    let grow = 2.0 * (reach + max_delta + r);
    let area_cells = ((hi[0] - lo[0] + grow) / r + 1.0) * ((hi[1] - lo[1] + grow) / r + 1.0);
    if area_cells > max_cells {
        return Err(SwathTooLarge {
            area_cells,
            limit_cells: max_cells,
        });
    }
    let mut sweep = Sweeper::new(poses, reach + max_delta + 2.0 * r, r);
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(2 * footprint.vertices().len());
    if poses.len() == 1 {
        let p = &poses[0];
        footprint.place_into(p.x_m, p.y_m, p.heading_rad, &mut pts);
        sweep.add_polygon_points(&mut pts, guard);
    }
    let n = footprint.vertices().len();
    let mut prev: Vec<[f64; 2]> = Vec::with_capacity(n);
    let mut next: Vec<[f64; 2]> = Vec::with_capacity(n);
    for (w, &(steps, delta)) in poses.windows(2).zip(&plan) {
        let (a, b) = (&w[0], &w[1]);
        let dtheta = b.heading_rad - a.heading_rad;
        let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
        prev.clear();
        footprint.place_into(a.x_m, a.y_m, a.heading_rad, &mut prev);
        for s in 1..=steps {
            let t = s as f64 / steps as f64;
            next.clear();
            if s == steps {
                footprint.place_into(b.x_m, b.y_m, b.heading_rad, &mut next);
            } else {
                let h = a.heading_rad + t * dtheta;
                footprint.place_into(a.x_m + t * dx, a.y_m + t * dy, h, &mut next);
            }
            pts.clear();
            pts.extend_from_slice(&prev);
            pts.extend_from_slice(&next);
            sweep.add_polygon_points(&mut pts, delta);
            std::mem::swap(&mut prev, &mut next);
        }
    }
    Ok(sweep.finish())
}

/// Sub-steps and dilation for the step from pose `a` to pose `b` (see the module doc).
fn step_plan(a: &Pose, b: &Pose, reach: f64, beta_max: f64, guard: f64) -> (usize, f64) {
    use std::f64::consts::FRAC_PI_2;
    let dtheta = (b.heading_rad - a.heading_rad).abs();
    let chord = (b.x_m - a.x_m).hypot(b.y_m - a.y_m);
    // Arc length of a circular arc with this chord and turn (≥ chord; for turns of π or
    // more, where no such arc exists, the semicircle's π/2 · chord).
    let half = 0.5 * dtheta;
    let len = if half >= FRAC_PI_2 {
        chord * FRAC_PI_2
    } else if half > 1e-6 {
        chord * half / half.sin()
    } else {
        chord
    };
    let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
    let kmax = finite_or_zero(a.curvature_1_m.abs().max(b.curvature_1_m.abs()));
    let dk = finite_or_zero((b.curvature_1_m - a.curvature_1_m).abs());
    // Off the chord by at most len/8 · max(|Δθ|, len·|κ|), and never more than len/2 (no
    // path of length len between the two positions gets farther from their chord); the
    // heading off the proportional turn by at most len·|Δκ|/8, and a footprint point never
    // more than 2·reach off.
    let position = ((len * dtheta).max(len * len * kmax) / 8.0).min(0.5 * len);
    let heading = (reach * len * dk / 8.0).min(2.0 * reach);
    let path_allowance = position + heading;
    let steps = ((dtheta / beta_max).ceil() as usize).max(1);
    let beta = dtheta / steps as f64;
    (steps, reach * beta * beta / 8.0 + path_allowance + guard)
}

/// Accumulates, per grid row, the column intervals touched by dilated convex polygons.
struct Sweeper {
    r: f64,
    row0: i64,
    /// Per row (from `row0`): disjoint column intervals, in insertion order.
    rows: Vec<Vec<(i32, i32)>>,
    /// Scratch: per row, the x-range of the current polygon within the row's strip.
    lo: Vec<f64>,
    hi: Vec<f64>,
    hull: Vec<[f64; 2]>,
}

impl Sweeper {
    /// Rows for polygons within `pad` (metres) of the poses' positions.
    fn new(poses: &[Pose], pad: f64, r: f64) -> Self {
        let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in poses {
            ymin = ymin.min(p.y_m);
            ymax = ymax.max(p.y_m);
        }
        let row0 = ((ymin - pad) / r).floor() as i64;
        let row1 = ((ymax + pad) / r).ceil() as i64;
        let n = (row1 - row0 + 1) as usize;
        Self {
            r,
            row0,
            rows: vec![Vec::new(); n],
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::NEG_INFINITY; n],
            hull: Vec::new(),
        }
    }

    /// Adds the cells touched by the convex hull of `pts`, dilated by `delta`.
    fn add_polygon_points(&mut self, pts: &mut Vec<[f64; 2]>, delta: f64) {
        pts.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        pts.dedup();
        let mut hull = std::mem::take(&mut self.hull);
        hull_into(pts, &mut hull);
        if hull.is_empty() {
            self.hull = hull;
            return;
        }
        let r = self.r;
        let half = 0.5 * r + delta;
        let n = hull.len();
        let (mut jmin, mut jmax) = (i64::MAX, i64::MIN);
        for k in 0..n {
            let a = hull[k];
            let b = if n == 1 { a } else { hull[(k + 1) % n] };
            let (ylo, yhi) = if a[1] <= b[1] {
                (a[1], b[1])
            } else {
                (b[1], a[1])
            };
            let j0 = ((ylo - half) / r).ceil() as i64;
            let j1 = ((yhi + half) / r).floor() as i64;
            for j in j0..=j1 {
                let (s0, s1) = (j as f64 * r - half, j as f64 * r + half);
                // The part of segment a–b with y in [s0, s1]: its x-range.
                let (x0, x1) = if (b[1] - a[1]).abs() <= f64::MIN_POSITIVE {
                    (a[0].min(b[0]), a[0].max(b[0]))
                } else {
                    let inv = 1.0 / (b[1] - a[1]);
                    let ta = ((s0 - a[1]) * inv).clamp(0.0, 1.0);
                    let tb = ((s1 - a[1]) * inv).clamp(0.0, 1.0);
                    let xa = a[0] + ta * (b[0] - a[0]);
                    let xb = a[0] + tb * (b[0] - a[0]);
                    (xa.min(xb), xa.max(xb))
                };
                let idx = (j - self.row0) as usize;
                self.lo[idx] = self.lo[idx].min(x0);
                self.hi[idx] = self.hi[idx].max(x1);
                jmin = jmin.min(j);
                jmax = jmax.max(j);
            }
        }
        for j in jmin..=jmax {
            let idx = (j - self.row0) as usize;
            let (x0, x1) = (self.lo[idx], self.hi[idx]);
            self.lo[idx] = f64::INFINITY;
            self.hi[idx] = f64::NEG_INFINITY;
            if x0 > x1 {
                continue;
            }
            let i0 = ((x0 - half) / r).ceil() as i32;
            let i1 = ((x1 + half) / r).floor() as i32;
            if i0 > i1 {
                continue;
            }
            let row = &mut self.rows[idx];
            match row.last_mut() {
                Some(last) if i0 <= last.1 + 1 && i1 >= last.0 - 1 => {
                    last.0 = last.0.min(i0);
                    last.1 = last.1.max(i1);
                }
                _ => row.push((i0, i1)),
            }
        }
        self.hull = hull;
    }

    fn finish(self) -> Vec<[i32; 2]> {
        let mut cells = Vec::new();
        for (idx, mut row) in self.rows.into_iter().enumerate() {
            if row.is_empty() {
                continue;
            }
            let j = (self.row0 + idx as i64) as i32;
            row.sort_unstable();
            let mut cur = row[0];
            for &(a, b) in &row[1..] {
                if a <= cur.1 + 1 {
                    cur.1 = cur.1.max(b);
                } else {
                    cells.extend((cur.0..=cur.1).map(|i| [i, j]));
                    cur = (a, b);
                }
            }
            cells.extend((cur.0..=cur.1).map(|i| [i, j]));
        }
        cells.sort_unstable();
        cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, h: f64) -> Pose {
        Pose {
            x_m: x,
            y_m: y,
            heading_rad: h,
            curvature_1_m: 0.0,
            speed_m_s: 1.0,
            t_s: 0.0,
        }
    }

    #[test]
    fn unit_square_at_a_cell_centre_touches_its_neighbours_borders() {
        // A 1 m square centred on cell (0,0) at 1 m resolution: touches the borders of all
        // 8 neighbours (closed cells).
        let sq = [[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]];
        let f = Footprint::from_polygon(&sq, 0.0).unwrap();
        let s = swath(&[pose(0.0, 0.0, 0.0)], &f, 1.0);
        assert_eq!(s.len(), 9);
        // A slightly smaller one only its own cell.
        let small = [[0.4, 0.4], [-0.4, 0.4], [-0.4, -0.4], [0.4, -0.4]];
        let f = Footprint::from_polygon(&small, 0.0).unwrap();
        assert_eq!(swath(&[pose(0.0, 0.0, 0.0)], &f, 1.0), vec![[0, 0]]);
        // Moving it one cell east adds exactly cell (1, 0).
        let s = swath(&[pose(0.0, 0.0, 0.0), pose(1.0, 0.0, 0.0)], &f, 1.0);
        assert_eq!(s, vec![[0, 0], [1, 0]]);
        assert!(swath(&[], &f, 1.0).is_empty());
    }
}
