//! A small synthetic primitive set for tests and benches, until generated sets are shipped:
//! per heading, a straight move along the heading's direction vector (optionally a second,
//! twice as long) and turns to the two neighbouring headings ending at the sum of the two
//! direction vectors. Paths are cubic Hermite curves (so curvature is not held at the
//! lattice's single level 0: the set is for exercising the search, not for sailing); swaths
//! are the cells under a square of half-side `footprint_half_m` at every sample.

use crate::lattice::{HeadingSet, LatticeSpec};
use crate::primitive::{EndState, MotionState, Pose, Primitive, PrimitiveSet};

/// Builds the set. `headings` is a preset name (`"uniform8"`, `"nonuniform16"`, ...).
///
/// # Panics
/// On an unknown preset or non-positive resolution or speed (a test helper).
pub fn synthetic_set(
    headings: &str,
    resolution_m: f64,
    speed_m_s: f64,
    footprint_half_m: f64,
    long_straights: bool,
) -> PrimitiveSet {
    synthetic_set_with_swath(
        headings,
        resolution_m,
        resolution_m,
        speed_m_s,
        footprint_half_m,
        long_straights,
    )
}

/// As [`synthetic_set`], with swaths at `swath_resolution_m` (a whole fraction of
/// `resolution_m`; plan with [`super::LatticeGraph::with_swath_resolution`]).
pub fn synthetic_set_with_swath(
    headings: &str,
    resolution_m: f64,
    swath_resolution_m: f64,
    speed_m_s: f64,
    footprint_half_m: f64,
    long_straights: bool,
) -> PrimitiveSet {
    let h = footprint_half_m;
    let toml = format!(
        r#"
name = "synthetic-{headings}"
resolution_m = {resolution_m:?}
headings = "{headings}"
heading_changes = [-1, 0, 1]
[[speeds]]
speed_m_s = {speed_m_s:?}
max_curvature_1_m = 100.0
[footprint]
polygon_m = [[{h:?}, {h:?}], [-{h:?}, {h:?}], [-{h:?}, -{h:?}], [{h:?}, -{h:?}]]
"#
    );
    let spec = LatticeSpec::from_toml_str(&toml).expect("synthetic spec is valid");
    let set: HeadingSet = spec.heading_set().expect("preset");
    let n = set.len();
    let mut primitives = Vec::new();
    for s in 0..n {
        let d0 = set.direction(s);
        let mut moves: Vec<([i32; 2], usize)> = vec![(d0, s)];
        if long_straights {
            moves.push(([2 * d0[0], 2 * d0[1]], s));
        }
        for e in [(s + 1) % n, (s + n - 1) % n] {
            let d1 = set.direction(e);
            moves.push(([d0[0] + d1[0], d0[1] + d1[1]], e));
        }
        for (end, e) in moves {
            let mut p =
                hermite_primitive(&set, s, e, end, resolution_m, speed_m_s, footprint_half_m);
            if swath_resolution_m != resolution_m {
                p.swath = swath_cells(&p.poses, footprint_half_m, swath_resolution_m);
            }
            primitives.push(p);
        }
    }
    primitives.sort_by_key(|p| (p.start, p.end));
    PrimitiveSet::new(spec, primitives)
}

/// An SBPL-like (x, y, θ) set: per heading a straight move of one direction vector and of
/// four, turns to the neighbouring headings ending at `d(h) + d(h±1)` and at
/// `2·d(h) + 2·d(h±1)`, and turns on the spot to the neighbouring headings (taking
/// `turn_in_place_s`). Seven primitives per heading (SBPL's `pr2.mprim` has 13, with
/// backward and sideways moves a vessel does not make).
///
/// # Panics
/// On an unknown preset or non-positive resolution or speed (a test helper).
pub fn sbpl_like_set(
    headings: &str,
    resolution_m: f64,
    speed_m_s: f64,
    footprint_half_m: f64,
    turn_in_place_s: f64,
) -> PrimitiveSet {
    let mut set = synthetic_set(headings, resolution_m, speed_m_s, footprint_half_m, false);
    let hs = set.spec.heading_set().expect("preset");
    let n = hs.len();
    let mut extra = Vec::new();
    for s in 0..n {
        let d0 = hs.direction(s);
        extra.push(hermite_primitive(
            &hs,
            s,
            s,
            [4 * d0[0], 4 * d0[1]],
            resolution_m,
            speed_m_s,
            footprint_half_m,
        ));
        for e in [(s + 1) % n, (s + n - 1) % n] {
            let d1 = hs.direction(e);
            extra.push(hermite_primitive(
                &hs,
                s,
                e,
                [2 * (d0[0] + d1[0]), 2 * (d0[1] + d1[1])],
                resolution_m,
                speed_m_s,
                footprint_half_m,
            ));
            extra.push(turn_in_place(
                &hs,
                s,
                e,
                turn_in_place_s,
                footprint_half_m,
                resolution_m,
            ));
        }
    }
    set.primitives.extend(extra);
    set.primitives.sort_by_key(|p| (p.start, p.end));
    set
}

fn turn_in_place(hs: &HeadingSet, s: usize, e: usize, t: f64, half_m: f64, r: f64) -> Primitive {
    let (a0, a1) = (hs.angle_rad(s), hs.angle_rad(e));
    let da = crate::lattice::heading::angle_difference(a1, a0);
    let steps = 8;
    let poses: Vec<Pose> = (0..=steps)
        .map(|k| {
            let u = f64::from(k) / f64::from(steps);
            Pose {
                x_m: 0.0,
                y_m: 0.0,
                heading_rad: if k == steps { a1 } else { a0 + u * da },
                curvature_1_m: 0.0,
                speed_m_s: 0.0,
                t_s: u * t,
            }
        })
        .collect();
    // The footprint square, rotated: every cell its circumscribed circle meets.
    let reach = half_m * std::f64::consts::SQRT_2 / r;
    let k = (reach + 0.5).floor() as i32;
    let mut swath = Vec::new();
    for y in -k..=k {
        for x in -k..=k {
            // Distance from the origin to the nearest point of cell (x, y).
            let nx = (f64::from(x.abs()) - 0.5).max(0.0);
            let ny = (f64::from(y.abs()) - 0.5).max(0.0);
            if nx.hypot(ny) <= reach {
                swath.push([x, y]);
            }
        }
    }
    Primitive {
        start: MotionState {
            heading: s as u16,
            curvature: 0,
            speed: 0,
        },
        end: EndState {
            dx_cells: 0,
            dy_cells: 0,
            heading: e as u16,
            curvature: 0,
            speed: 0,
        },
        curvature_knots_1_m: Vec::new(),
        length_m: 0.0,
        duration_s: t,
        cost: t,
        cost_multiplier: 1,
        poses,
        swath,
    }
}

fn hermite_primitive(
    set: &HeadingSet,
    start: usize,
    end_heading: usize,
    end: [i32; 2],
    r: f64,
    v: f64,
    half_m: f64,
) -> Primitive {
    let (a0, a1) = (set.angle_rad(start), set.angle_rad(end_heading));
    let p1 = [f64::from(end[0]) * r, f64::from(end[1]) * r];
    let l = p1[0].hypot(p1[1]);
    let (t0, t1) = ([l * a0.cos(), l * a0.sin()], [l * a1.cos(), l * a1.sin()]);
    let samples = 64;
    let mut pts = Vec::with_capacity(samples + 1);
    for k in 0..=samples {
        let u = k as f64 / samples as f64;
        // P(u) = h10·T0 + h01·P1 + h11·T1 (P0 = 0), and its derivatives.
        let (h10, h01, h11) = (
            u.powi(3) - 2.0 * u * u + u,
            -2.0 * u.powi(3) + 3.0 * u * u,
            u.powi(3) - u * u,
        );
        let (d10, d01, d11) = (
            3.0 * u * u - 4.0 * u + 1.0,
            -6.0 * u * u + 6.0 * u,
            3.0 * u * u - 2.0 * u,
        );
        let (s10, s01, s11) = (6.0 * u - 4.0, -12.0 * u + 6.0, 6.0 * u - 2.0);
        let comb = |a: f64, b: f64, c: f64| {
            [
                a * t0[0] + b * p1[0] + c * t1[0],
                a * t0[1] + b * p1[1] + c * t1[1],
            ]
        };
        let p = comb(h10, h01, h11);
        let dp = comb(d10, d01, d11);
        let ddp = comb(s10, s01, s11);
        let speed = dp[0].hypot(dp[1]);
        let kappa = (dp[0] * ddp[1] - dp[1] * ddp[0]) / speed.powi(3);
        pts.push((p, dp[1].atan2(dp[0]), kappa));
    }
    let mut poses = Vec::with_capacity(pts.len());
    let mut s_acc = 0.0;
    for k in 0..pts.len() {
        if k > 0 {
            let (a, b) = (pts[k - 1].0, pts[k].0);
            s_acc += (b[0] - a[0]).hypot(b[1] - a[1]);
        }
        let (p, heading, kappa) = pts[k];
        poses.push(Pose {
            x_m: p[0],
            y_m: p[1],
            heading_rad: heading,
            curvature_1_m: kappa,
            speed_m_s: v,
            t_s: s_acc / v,
        });
    }
    // Exact end pose.
    if let Some(last) = poses.last_mut() {
        last.x_m = p1[0];
        last.y_m = p1[1];
        last.heading_rad = a1;
    }
    let swath = swath_cells(&poses, half_m, r);
    let duration = s_acc / v;
    Primitive {
        start: MotionState {
            heading: start as u16,
            curvature: 0,
            speed: 0,
        },
        end: EndState {
            dx_cells: end[0],
            dy_cells: end[1],
            heading: end_heading as u16,
            curvature: 0,
            speed: 0,
        },
        curvature_knots_1_m: Vec::new(),
        length_m: s_acc,
        duration_s: duration,
        cost: duration,
        cost_multiplier: 1,
        poses,
        swath,
    }
}

/// Cells of size `r` under a square of half-side `half_m` at every pose.
fn swath_cells(poses: &[Pose], half_m: f64, r: f64) -> Vec<[i32; 2]> {
    let mut swath = Vec::new();
    for q in poses {
        for (ox, oy) in [
            (0.0, 0.0),
            (half_m, half_m),
            (-half_m, half_m),
            (half_m, -half_m),
            (-half_m, -half_m),
        ] {
            swath.push([
                ((q.x_m + ox) / r).round() as i32,
                ((q.y_m + oy) / r).round() as i32,
            ]);
        }
    }
    swath.sort_unstable();
    swath.dedup();
    swath
}
