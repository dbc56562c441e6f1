//! The cells SBPL checks for an action, so that a set read from `.mprim` can be searched
//! with SBPL's collision test instead of usv's exact sweep.
//!
//! SBPL (`EnvironmentNAVXYTHETALAT`, complete motion primitives) keeps per action
//!
//! - the *centre cells* (`interm3DcellsV`): the cell of each intermediate pose, taken with
//!   `CONTXY2DISC(x + r/2)` relative to the start cell (consecutive repeats dropped): these
//!   must be below `cost_inscribed_thresh`, and their highest value (with the start and end
//!   cells) prices the action;
//! - for a polygon footprint, the *motion cells* (`get_2d_motion_cells`): the footprint's
//!   cells at every intermediate pose — its outline rasterised with Bresenham's algorithm
//!   (vertices rounded to the nearest cell, a diagonal step closed by an extra cell) and
//!   the cells it encloses — less those of the footprint at the first pose: these must be
//!   below `obsthresh`.
//!
//! Under SBPL's cost rule a polygon is tested as SBPL tests it ([`apply_sbpl_rule`],
//! [`crate::search::SbplCollision`]): the centre cells price the action and must be below
//! `cost_inscribed_thresh`, the motion cells are checked against `obsthresh` only where the
//! centre cells reach `cost_possibly_circumscribed_thresh`.
//!
//! usv's own sweep (the default) takes every cell the footprint touches between the poses
//! too, which is the safe test for a vessel; the SBPL test can slip a diagonal move between
//! two cells that touch at a corner, as SBPL does.

use std::collections::BTreeSet;
use std::sync::Arc;

use super::FormatError;
use super::mprim::MprimSet;
use super::sbpl_env::{SbplEnvironment, sbpl_cell_of};
use crate::primitive::PrimitiveSet;
use crate::search::SbplCollision;

/// The robot as SBPL takes it.
#[derive(Debug, Clone, PartialEq)]
pub enum SbplFootprint {
    /// A point (SBPL's footprint of at most one vertex): the centre cells only.
    Point,
    /// A polygon (metres, in the robot's frame: x ahead, y to port), at least 2 vertices.
    Polygon(Vec<[f64; 2]>),
}

/// SBPL's centre cells of a pose list (x, y metres from the start cell centre).
pub fn sbpl_centre_cells(poses: &[[f64; 3]], cellsize_m: f64) -> Vec<[i32; 2]> {
    let half = cellsize_m / 2.0;
    let mut cells: Vec<[i32; 2]> = Vec::with_capacity(poses.len());
    for p in poses {
        let c = [
            sbpl_cell_of(p[0] + half, cellsize_m) as i32,
            sbpl_cell_of(p[1] + half, cellsize_m) as i32,
        ];
        if cells.last() != Some(&c) {
            cells.push(c);
        }
    }
    cells
}

/// SBPL's `get_2d_footprint_cells` for a polygon placed at `pose`: adds its cells to `cells`.
pub fn sbpl_footprint_cells(
    polygon: &[[f64; 2]],
    pose: [f64; 3],
    cellsize_m: f64,
    cells: &mut BTreeSet<[i32; 2]>,
) {
    let (sth, cth) = pose[2].sin_cos();
    // SBPL rounds half away from zero: (int)(v > 0 ? v + 0.5 : v - 0.5).
    let round = |v: f64| -> i32 {
        let q = v / cellsize_m;
        (if v > 0.0 { q + 0.5 } else { q - 0.5 }) as i32
    };
    let mut disc: Vec<[i32; 2]> = polygon
        .iter()
        .map(|&[x, y]| {
            [
                round(cth * x - sth * y + pose[0]),
                round(sth * x + cth * y + pose[1]),
            ]
        })
        .collect();
    let (minx, maxx) = (
        disc.iter().map(|p| p[0]).min().unwrap_or(0),
        disc.iter().map(|p| p[0]).max().unwrap_or(0),
    );
    let (miny, maxy) = (
        disc.iter().map(|p| p[1]).min().unwrap_or(0),
        disc.iter().map(|p| p[1]).max().unwrap_or(0),
    );
    disc.push(disc[0]);
    // A grid with a free border one cell wide, so that the outside is one connected region.
    let sx = (maxx - minx + 3) as usize;
    let sy = (maxy - miny + 3) as usize;
    let mut outline = vec![false; sx * sy];
    let mut mark = |gx: i32, gy: i32, cells: &mut BTreeSet<[i32; 2]>| {
        outline[gx as usize * sy + gy as usize] = true;
        cells.insert([gx - 1 + minx, gy - 1 + miny]);
    };
    for w in disc.windows(2) {
        let (mut x0, mut y0) = (w[0][0] - minx + 1, w[0][1] - miny + 1);
        let (mut x1, mut y1) = (w[1][0] - minx + 1, w[1][1] - miny + 1);
        let steep = (y1 - y0).abs() > (x1 - x0).abs();
        if steep {
            std::mem::swap(&mut x0, &mut y0);
            std::mem::swap(&mut x1, &mut y1);
        }
        if x0 > x1 {
            std::mem::swap(&mut x0, &mut x1);
            std::mem::swap(&mut y0, &mut y1);
        }
        let dx = x1 - x0;
        let dy = (y1 - y0).abs();
        let mut error = dx / 2;
        let ystep = if y0 < y1 { 1 } else { -1 };
        let mut y = y0;
        let mut plot = |a: i32, b: i32, cells: &mut BTreeSet<[i32; 2]>| {
            if steep {
                mark(b, a, cells)
            } else {
                mark(a, b, cells)
            }
        };
        for x in x0..=x1 {
            plot(x, y, cells);
            let last_error = error;
            error -= dy;
            if error < 0 && x != x1 {
                // Close the diagonal step, so that the fill cannot leak through it.
                if last_error < -error {
                    plot(x, y + ystep, cells);
                } else {
                    plot(x + 1, y, cells);
                }
                y += ystep;
                error += dx;
            }
        }
    }
    // 8-connected fill of the outside from the corner; what it does not reach is inside.
    let mut outside = vec![false; sx * sy];
    let mut stack = vec![(0usize, 0usize)];
    outside[0] = true;
    while let Some((x, y)) = stack.pop() {
        for (ddx, ddy) in [
            (-1i64, -1i64),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let (nx, ny) = (x as i64 + ddx, y as i64 + ddy);
            if nx < 0 || ny < 0 || nx >= sx as i64 || ny >= sy as i64 {
                continue;
            }
            let k = nx as usize * sy + ny as usize;
            if !outside[k] && !outline[k] {
                outside[k] = true;
                stack.push((nx as usize, ny as usize));
            }
        }
    }
    for gx in 1..sx - 1 {
        for gy in 1..sy - 1 {
            if !outside[gx * sy + gy] {
                cells.insert([gx as i32 - 1 + minx, gy as i32 - 1 + miny]);
            }
        }
    }
}

/// SBPL's `get_2d_motion_cells`: the polygon's cells over all poses, less those at the first.
pub fn sbpl_motion_cells(
    polygon: &[[f64; 2]],
    poses: &[[f64; 3]],
    cellsize_m: f64,
) -> Vec<[i32; 2]> {
    let Some(&first) = poses.first() else {
        return Vec::new();
    };
    let mut at_first = BTreeSet::new();
    sbpl_footprint_cells(polygon, first, cellsize_m, &mut at_first);
    let mut all = at_first.clone();
    for &p in &poses[1..] {
        sbpl_footprint_cells(polygon, p, cellsize_m, &mut all);
    }
    all.difference(&at_first).copied().collect()
}

/// Every cell SBPL checks for an action with end cell `end`: the start and end cells, the
/// centre cells and, for a polygon, the motion cells; sorted by (x, y), without repeats.
pub fn sbpl_checked_cells(
    footprint: &SbplFootprint,
    poses: &[[f64; 3]],
    end: [i32; 2],
    cellsize_m: f64,
) -> Vec<[i32; 2]> {
    let mut cells: BTreeSet<[i32; 2]> = sbpl_centre_cells(poses, cellsize_m).into_iter().collect();
    cells.insert([0, 0]);
    cells.insert(end);
    if let SbplFootprint::Polygon(polygon) = footprint {
        cells.extend(sbpl_motion_cells(polygon, poses, cellsize_m));
    }
    cells.into_iter().collect()
}

/// Gives each primitive of `set` — converted from `mprim` by
/// [`super::mprim_to_primitive_set`] — the cells SBPL checks (from the file's own poses) as
/// its swath, so that a search refuses and prices exactly the actions SBPL does for a point
/// robot. For a polygon every cell SBPL may check is in the swath (a safe test under any
/// cost model); SBPL's own test of a polygon is [`apply_sbpl_rule`]'s.
pub fn apply_sbpl_collision(
    set: &mut PrimitiveSet,
    mprim: &MprimSet,
    footprint: &SbplFootprint,
) -> Result<(), FormatError> {
    let order = matched_order(set, mprim, footprint)?;
    let r = mprim.resolution_m;
    for (p, k) in set.primitives.iter_mut().zip(order) {
        let m = &mprim.primitives[k];
        p.swath = sbpl_checked_cells(footprint, &m.poses, [m.end_dx, m.end_dy], r);
    }
    Ok(())
}

/// As [`apply_sbpl_collision`], and for a polygon also SBPL's own test of it with `env`'s
/// thresholds ([`PrimitiveSet::sbpl_collision`]): under SBPL's cost rule a search then
/// prices an action by its centre cells and checks the footprint's cells only where those
/// reach `cost_possibly_circumscribed_thresh`, as SBPL's `GetActionCost` does. A point
/// robot gets the rule too (without footprint cells) where `cost_inscribed_thresh` is
/// above `obsthresh`: SBPL then lets an intermediate centre cell cost up to the former,
/// the end cells only up to the latter, which one blocking value cannot say. Returns
/// whether the set has the rule (the map must then be made with
/// [`SbplEnvironment::cost_map`]`(true)`).
pub fn apply_sbpl_rule(
    set: &mut PrimitiveSet,
    mprim: &MprimSet,
    footprint: &SbplFootprint,
    env: &SbplEnvironment,
) -> Result<bool, FormatError> {
    apply_sbpl_collision(set, mprim, footprint)?;
    let polygon = match footprint {
        SbplFootprint::Polygon(polygon) => Some(polygon),
        SbplFootprint::Point if env.cost_inscribed_thresh > env.obsthresh => None,
        SbplFootprint::Point => {
            set.sbpl_collision = None;
            return Ok(false);
        }
    };
    let order = matched_order(set, mprim, footprint)?;
    let r = mprim.resolution_m;
    let (mut centre_cells, mut footprint_cells) = (Vec::new(), Vec::new());
    for k in order {
        let m = &mprim.primitives[k];
        centre_cells.push(sbpl_centre_cells(&m.poses, r));
        footprint_cells.push(polygon.map_or_else(Vec::new, |p| sbpl_motion_cells(p, &m.poses, r)));
    }
    set.sbpl_collision = Some(Arc::new(SbplCollision {
        obstacle_cost: env.obsthresh,
        inscribed_cost: env.cost_inscribed_thresh,
        circumscribed_cost: env.cost_possibly_circumscribed_thresh,
        centre_cells,
        footprint_cells,
    }));
    Ok(true)
}

/// For each primitive of `set`, the index of its primitive in `mprim`.
fn matched_order(
    set: &PrimitiveSet,
    mprim: &MprimSet,
    footprint: &SbplFootprint,
) -> Result<Vec<usize>, FormatError> {
    if let SbplFootprint::Polygon(p) = footprint
        && (p.len() < 2 || p.iter().flatten().any(|v| !v.is_finite()))
    {
        return Err(FormatError::Invalid {
            format: ".mprim",
            primitive: None,
            message: format!("an SBPL footprint polygon needs ≥ 2 finite vertices, got {p:?}"),
        });
    }
    if set.primitives.len() != mprim.primitives.len() {
        return Err(FormatError::Invalid {
            format: ".mprim",
            primitive: None,
            message: "the set was not converted from this file".into(),
        });
    }
    // The conversion orders primitives by (start, end), stably: match them by that key,
    // equal keys in file order.
    let mut order: Vec<usize> = (0..mprim.primitives.len()).collect();
    let key = |k: &usize| {
        let p = &mprim.primitives[*k];
        (p.start_angle, p.end_dx, p.end_dy, p.end_angle)
    };
    order.sort_by_key(key);
    for (p, &k) in set.primitives.iter().zip(&order) {
        let m = &mprim.primitives[k];
        let same = usize::from(p.start.heading) == m.start_angle
            && p.end.dx_cells == m.end_dx
            && p.end.dy_cells == m.end_dy
            && usize::from(p.end.heading) == m.end_angle;
        if !same {
            return Err(FormatError::Invalid {
                format: ".mprim",
                primitive: Some(m.id as usize),
                message: format!(
                    "(start angle {}) does not match the set's primitive: the set was not \
                     converted from this file",
                    m.start_angle
                ),
            });
        }
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_cells_follow_sbpl_rounding() {
        // A (2, 1) knight move at 1 m cells: its poses pass through cells SBPL lists, and not
        // through the corner-touching cells an exact sweep adds.
        let poses: Vec<[f64; 3]> = (0..=10)
            .map(|k| {
                let s = f64::from(k) / 10.0;
                [2.0 * s, s, 0.4636]
            })
            .collect();
        let cells = sbpl_centre_cells(&poses, 1.0);
        assert_eq!(cells, vec![[0, 0], [1, 0], [1, 1], [2, 1]]);
    }

    #[test]
    fn a_square_footprint_covers_its_outline_and_inside() {
        // A 0.5 m square at 0.1 m cells: vertices at ±0.25 round to ±3 (half away from
        // zero), so a 7 x 7 block.
        let square = vec![[0.25, 0.25], [-0.25, 0.25], [-0.25, -0.25], [0.25, -0.25]];
        let mut cells = BTreeSet::new();
        sbpl_footprint_cells(&square, [0.0, 0.0, 0.0], 0.1, &mut cells);
        assert_eq!(cells.len(), 49);
        assert!(cells.contains(&[0, 0]) && cells.contains(&[3, -3]) && !cells.contains(&[4, 0]));
        // Rotated by 45°, a diamond: the outline is closed (no diagonal leak), the inside
        // filled, every cell within the diamond's |x| + |y| ≤ 3.54 cells.
        let mut diamond = BTreeSet::new();
        sbpl_footprint_cells(
            &square,
            [0.0, 0.0, std::f64::consts::FRAC_PI_4],
            0.1,
            &mut diamond,
        );
        assert!(diamond.contains(&[0, 0]) && diamond.contains(&[2, 1]));
        assert!(diamond.iter().all(|c| c[0].abs() + c[1].abs() <= 5));
    }

    #[test]
    fn motion_cells_leave_out_the_first_footprint() {
        let square = vec![[0.05, 0.05], [-0.05, 0.05], [-0.05, -0.05], [0.05, -0.05]];
        let poses = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]];
        let cells = sbpl_motion_cells(&square, &poses, 0.1);
        let mut first = BTreeSet::new();
        sbpl_footprint_cells(&square, poses[0], 0.1, &mut first);
        assert!(!cells.is_empty() && cells.iter().all(|c| !first.contains(c)));
        assert!(cells.contains(&[3, 0]));
    }
}
