//! SBPL's optimum, recomputed from SBPL's source for the tests that compare usv with it: a
//! Dijkstra over SBPL's (x, y, θ) states that applies `GetActionCost` to the raw grid
//! values and the `.mprim`'s poses (only the rasterisation of the polygon at a pose, SBPL's
//! `get_2d_footprint_cells`, is the crate's): centre cells price the action and must be
//! below `cost_inscribed_thresh`; the footprint's cells over the motion (less those at its
//! first pose) must be below `obsthresh` only where the centre cells reach
//! `cost_possibly_circumscribed_thresh`. A point robot (no polygon) has no footprint cells.

#![allow(dead_code)] // each test file uses a part

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};
use std::f64::consts::{FRAC_PI_4, TAU};

use usv_engine::files::SbplProblem;
use usv_engine::lattice::format::sbpl_cells::sbpl_footprint_cells;
use usv_engine::lattice::format::{MprimSet, SbplEnvironment, SbplFootprint};
use usv_engine::{ErrorKind, PlanOptions, Planner};

pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../usv-lattice/tests/data/");

pub fn data(name: &str) -> std::path::PathBuf {
    format!("{DATA}{name}").into()
}

/// SBPL's `CONTXY2DISC`.
pub fn disc(x: f64, r: f64) -> i64 {
    if x >= 0.0 {
        (x / r) as i64
    } else {
        (x / r) as i64 - 1
    }
}

/// When the oracle checks the footprint cells: as SBPL does, or always, or never (the two
/// others show that the cases exercise the condition).
#[derive(Clone, Copy, PartialEq)]
pub enum FootprintCheck {
    Sbpl,
    Always,
    Never,
}

/// Per primitive: its centre cells, its footprint cells and its action cost before the
/// cell multiplier.
pub struct Action {
    pub start_angle: usize,
    pub end: (i64, i64, usize),
    pub centre: Vec<(i64, i64)>,
    pub footprint: Vec<(i64, i64)>,
    pub base_cost: u64,
}

pub fn actions(env: &SbplEnvironment, mprim: &MprimSet, polygon: &[[f64; 2]]) -> Vec<Action> {
    let r = env.cellsize_m;
    let n = env.num_theta_dirs;
    mprim
        .primitives
        .iter()
        .map(|p| {
            let centre = p
                .poses
                .iter()
                .map(|q| (disc(q[0] + r / 2.0, r), disc(q[1] + r / 2.0, r)))
                .collect();
            // A point (at most one vertex) has no footprint cells.
            let (mut first, mut all) = (BTreeSet::new(), BTreeSet::new());
            if polygon.len() > 1 {
                sbpl_footprint_cells(polygon, p.poses[0], r, &mut first);
                for &q in &p.poses[1..] {
                    sbpl_footprint_cells(polygon, q, r, &mut all);
                }
            }
            let footprint = all
                .difference(&first)
                .map(|c| (i64::from(c[0]), i64::from(c[1])))
                .collect();
            let linear: f64 = p
                .poses
                .windows(2)
                .map(|q| (q[1][0] - q[0][0]).hypot(q[1][1] - q[0][1]))
                .sum();
            let angle = |k: usize| k as f64 * TAU / n as f64;
            let mut dtheta = (angle(p.end_angle) - angle(p.start_angle)).abs();
            if dtheta > std::f64::consts::PI {
                dtheta = TAU - dtheta;
            }
            let angular = dtheta / (FRAC_PI_4 / env.time_to_turn_45_deg_s);
            let base = (1000.0 * (linear / env.nominal_speed_m_s).max(angular)).ceil() as u64
                * u64::from(p.cost_multiplier);
            Action {
                start_angle: p.start_angle,
                end: (i64::from(p.end_dx), i64::from(p.end_dy), p.end_angle),
                centre,
                footprint,
                base_cost: base,
            }
        })
        .collect()
}

/// SBPL's `GetActionCost` of `a` from cell `(sx, sy)`, `None` for `INFINITECOST`.
pub fn action_cost(
    env: &SbplEnvironment,
    a: &Action,
    (sx, sy): (i64, i64),
    check: FootprintCheck,
) -> Option<u64> {
    let (w, h) = (i64::from(env.width), i64::from(env.height));
    let value = |x: i64, y: i64| -> Option<i32> {
        (x >= 0 && y >= 0 && x < w && y < h).then(|| i32::from(env.cells[(y * w + x) as usize]))
    };
    let valid = |x: i64, y: i64| value(x, y).is_some_and(|v| v < env.obsthresh);
    let (tx, ty) = (sx + a.end.0, sy + a.end.1);
    if !valid(sx, sy) || !valid(tx, ty) || value(tx, ty)? >= env.cost_inscribed_thresh {
        return None;
    }
    let mut max_cost = 0;
    for &(cx, cy) in &a.centre {
        max_cost = max_cost.max(value(sx + cx, sy + cy)?);
        if max_cost >= env.cost_inscribed_thresh {
            return None;
        }
    }
    let checked = match check {
        FootprintCheck::Sbpl => max_cost >= env.cost_possibly_circumscribed_thresh,
        FootprintCheck::Always => true,
        FootprintCheck::Never => false,
    };
    if checked && a.footprint.iter().any(|&(fx, fy)| !valid(sx + fx, sy + fy)) {
        return None;
    }
    let max_cost = max_cost.max(value(sx, sy)?).max(value(tx, ty)?);
    Some(a.base_cost * (max_cost as u64 + 1))
}

/// The optimum over SBPL's states from the file's start to its goal.
pub fn sbpl_optimum(
    env: &SbplEnvironment,
    actions: &[Action],
    check: FootprintCheck,
) -> Option<u64> {
    let (w, h, n) = (
        i64::from(env.width),
        i64::from(env.height),
        env.num_theta_dirs,
    );
    let r = env.cellsize_m;
    let bin = |theta: f64| {
        let b = TAU / n as f64;
        (((theta + b / 2.0).rem_euclid(TAU)) / TAU * n as f64) as usize % n
    };
    let start = (
        disc(env.start[0], r),
        disc(env.start[1], r),
        bin(env.start[2]),
    );
    let goal = (disc(env.goal[0], r), disc(env.goal[1], r), bin(env.goal[2]));
    let index = |(x, y, t): (i64, i64, usize)| ((y * w + x) as usize) * n + t;
    let mut best = vec![u64::MAX; (w * h) as usize * n];
    let mut open = BinaryHeap::new();
    best[index(start)] = 0;
    open.push(Reverse((0u64, start)));
    while let Some(Reverse((g, s))) = open.pop() {
        if g > best[index(s)] {
            continue;
        }
        if s == goal {
            return Some(g);
        }
        for a in actions.iter().filter(|a| a.start_angle == s.2) {
            let Some(c) = action_cost(env, a, (s.0, s.1), check) else {
                continue;
            };
            let t = (s.0 + a.end.0, s.1 + a.end.1, a.end.2);
            if g + c < best[index(t)] {
                best[index(t)] = g + c;
                open.push(Reverse((g + c, t)));
            }
        }
    }
    None
}

/// usv's optimal cost, `None` when it finds no path; `polygon` empty for a point robot.
pub fn usv_cost(env: SbplEnvironment, mprim: &MprimSet, polygon: &[[f64; 2]]) -> Option<f64> {
    let footprint = if polygon.is_empty() {
        SbplFootprint::Point
    } else {
        SbplFootprint::Polygon(polygon.to_vec())
    };
    let problem = SbplProblem::new(env, mprim, footprint).unwrap();
    let planner = Planner::new(problem.map, problem.set, &problem.planner_options).unwrap();
    let options = PlanOptions {
        goal_tolerance_m: Some(0.0),
        ..PlanOptions::default()
    };
    match planner.plan(&problem.start, &problem.goal, &options) {
        Ok(path) => Some(path.cost),
        Err(e) if e.kind() == ErrorKind::NoPath => None,
        Err(e) => panic!("{e}"),
    }
}
