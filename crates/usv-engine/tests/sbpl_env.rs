//! SBPL's own environment and primitives, read unchanged, give SBPL's optimal cost: usv's
//! A* against a Dijkstra that applies SBPL's `GetActionCost` (written here from SBPL's
//! source, not from usv's code) on the file's grid and the `.mprim`'s poses.

use std::collections::BinaryHeap;
use std::f64::consts::{FRAC_PI_4, TAU};

use usv_engine::files::SbplProblem;
use usv_engine::lattice::format::{
    MprimSet, SbplEnvironment, SbplFootprint, read_mprim_file, read_sbpl_env, read_sbpl_env_file,
    sbpl_env_to_string,
};
use usv_engine::{PlanOptions, Planner};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../usv-lattice/tests/data/");

fn data(name: &str) -> std::path::PathBuf {
    format!("{DATA}{name}").into()
}

/// SBPL's `CONTXY2DISC`.
fn disc(x: f64, r: f64) -> i64 {
    if x >= 0.0 {
        (x / r) as i64
    } else {
        (x / r) as i64 - 1
    }
}

/// SBPL's optimum for a point robot: Dijkstra over (x, y, θ) with `GetActionCost`.
fn sbpl_optimum(env: &SbplEnvironment, mprim: &MprimSet) -> Option<u64> {
    let (w, h, n) = (
        i64::from(env.width),
        i64::from(env.height),
        env.num_theta_dirs,
    );
    let r = env.cellsize_m;
    let value = |x: i64, y: i64| -> Option<i32> {
        (x >= 0 && y >= 0 && x < w && y < h).then(|| i32::from(env.cells[(y * w + x) as usize]))
    };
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
    open.push(std::cmp::Reverse((0u64, start)));
    while let Some(std::cmp::Reverse((g, s))) = open.pop() {
        if g > best[index(s)] {
            continue;
        }
        if s == goal {
            return Some(g);
        }
        let (sx, sy, st) = s;
        'actions: for p in mprim.primitives.iter().filter(|p| p.start_angle == st) {
            let (tx, ty) = (sx + i64::from(p.end_dx), sy + i64::from(p.end_dy));
            let valid = |v: Option<i32>| v.is_some_and(|v| v < env.obsthresh);
            if !valid(value(sx, sy)) || !valid(value(tx, ty)) {
                continue;
            }
            if value(tx, ty).unwrap() >= env.cost_inscribed_thresh {
                continue;
            }
            let mut max_cost = 0;
            for q in &p.poses {
                let c = (disc(q[0] + r / 2.0, r) + sx, disc(q[1] + r / 2.0, r) + sy);
                let Some(v) = value(c.0, c.1) else {
                    continue 'actions;
                };
                max_cost = max_cost.max(v);
                if max_cost >= env.cost_inscribed_thresh {
                    continue 'actions;
                }
            }
            max_cost = max_cost
                .max(value(sx, sy).unwrap())
                .max(value(tx, ty).unwrap());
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
            let cost = (1000.0 * (linear / env.nominal_speed_m_s).max(angular)).ceil() as u64
                * u64::from(p.cost_multiplier);
            let ng = g + cost * (max_cost as u64 + 1);
            let t = (tx, ty, p.end_angle);
            if ng < best[index(t)] {
                best[index(t)] = ng;
                open.push(std::cmp::Reverse((ng, t)));
            }
        }
    }
    None
}

fn usv_cost(env: SbplEnvironment, mprim: &MprimSet) -> Option<f64> {
    let problem = SbplProblem::new(env, mprim, SbplFootprint::Point).unwrap();
    let planner = Planner::new(problem.map, problem.set, &problem.planner_options).unwrap();
    let options = PlanOptions {
        goal_tolerance_m: Some(0.0),
        ..PlanOptions::default()
    };
    match planner.plan(&problem.start, &problem.goal, &options) {
        Ok(path) => Some(path.cost),
        Err(e) if e.kind() == usv_engine::ErrorKind::NoPath => None,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn sbpl_env1_with_pr2_mprim_reads_unchanged_and_costs_what_sbpl_finds() {
    let env = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let oracle = sbpl_optimum(&env, &mprim).expect("SBPL finds a path on env1");
    let ours = usv_cost(env, &mprim).expect("usv finds a path on env1");
    assert_eq!(ours, oracle as f64);
}

/// Graded variants of env1 (values below obsthresh priced as SBPL prices them), and random
/// walls: usv's optimum equals SBPL's on each, and both agree on when there is no path.
#[test]
fn graded_and_random_sbpl_grids_cost_what_sbpl_finds() {
    let base = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let mut state = 0x5B_91_u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as u32
    };
    let mut found = 0;
    for case in 0..12 {
        let mut env = base.clone();
        env.width = 24;
        env.height = 20;
        env.obsthresh = 20;
        env.cost_inscribed_thresh = 20;
        env.cells = (0..24 * 20)
            .map(|_| match next() % 10 {
                0 => 20,
                1 | 2 => (next() % 19) as u8,
                _ => 0,
            })
            .collect();
        env.start = [0.0125, 0.0125, 0.0];
        env.goal = [0.5875, 0.4875, f64::from(case % 4) * FRAC_PI_4 * 2.0];
        env.cells[0] = 0;
        env.cells[24 * 20 - 24 + 23] = 0;
        // Through the writer and reader, as a file made with these tools would be.
        let env = read_sbpl_env(&sbpl_env_to_string(&env)).unwrap();
        let oracle = sbpl_optimum(&env, &mprim);
        let ours = usv_cost(env, &mprim);
        assert_eq!(ours, oracle.map(|c| c as f64), "case {case}");
        found += usize::from(oracle.is_some());
    }
    assert!(found >= 6, "only {found} of 12 cases have a path");
}

#[test]
fn mismatched_files_are_refused_and_polygons_on_graded_grids_plan() {
    let env = read_sbpl_env_file(&data("sbpl_env1.cfg")).unwrap();
    let mprim = read_mprim_file(&data("sbpl_pr2.mprim")).unwrap();
    let thesis = read_mprim_file(&data("thesis_test1.mprim")).unwrap();
    let e = SbplProblem::new(env.clone(), &thesis, SbplFootprint::Point).unwrap_err();
    assert!(e.to_string().contains("resolution"), "{e}");
    let square = SbplFootprint::Polygon(vec![
        [0.01, 0.01],
        [-0.01, 0.01],
        [-0.01, -0.01],
        [0.01, -0.01],
    ]);
    let plan = |env: SbplEnvironment| {
        let problem = SbplProblem::new(env, &mprim, square.clone()).unwrap();
        let planner = Planner::new(problem.map, problem.set, &problem.planner_options).unwrap();
        let options = PlanOptions {
            goal_tolerance_m: Some(0.0),
            ..PlanOptions::default()
        };
        planner
            .plan(&problem.start, &problem.goal, &options)
            .unwrap()
            .cost
    };
    // On env1 a small polygon plans, at least at the point's cost.
    let on_env1 = plan(env.clone());
    assert!(on_env1 >= usv_cost(env.clone(), &mprim).unwrap());
    // Once refused: a graded grid (env1's walls at 5 = obsthresh, its start cell at 3, so
    // the first action costs × 4), and cost_inscribed_thresh below obsthresh (the walls
    // then only refuse centres: the footprint may lie on them, never at a higher cost).
    let mut graded = env.clone();
    graded.obsthresh = 5;
    graded.cost_inscribed_thresh = 5;
    graded.cells.iter_mut().for_each(|v| *v *= 5);
    let start = env.start_cell();
    graded.cells[(start.y * env.width + start.x) as usize] = 3;
    assert!(plan(graded) > on_env1);
    let mut inscribed = env.clone();
    inscribed.obsthresh = 2;
    assert!(plan(inscribed) <= on_env1);
}
