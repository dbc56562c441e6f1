//! SBPL exactly: its bundled `pr2.mprim` read unchanged, every primitive priced as SBPL's
//! `EnvironmentNAVXYTHETALAT` prices it (recomputed here from the file's text), errors that
//! name the start angle and the primitive id, and weighted A* that expands no state twice.

use std::f64::consts::PI;

use usv_lattice::format::{ImportOptions, mprim_to_primitive_set, read_mprim};
use usv_lattice::lattice::spec::FootprintSpec;
use usv_lattice::map::scenes::SplitMix64;
use usv_lattice::search::synthetic::synthetic_set;
use usv_lattice::search::{
    CostModel, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph, LatticeSearch, PoseQuery,
    Query, SearchConfig, SearchMode,
};

const PR2: &str = include_str!("data/sbpl_pr2.mprim");

/// One primitive as the file writes it: start angle, end cell and angle, multiplier, poses.
struct FilePrimitive {
    id: u32,
    start: usize,
    end: (i32, i32, i64),
    mult: u32,
    poses: Vec<[f64; 3]>,
}

/// A plain reading of the file's tokens (no snapping, no canonical angles).
fn file_primitives(text: &str) -> (usize, Vec<FilePrimitive>) {
    let t: Vec<&str> = text.split_whitespace().collect();
    let n: usize = t[3].parse().unwrap();
    let total: usize = t[5].parse().unwrap();
    let mut at = 6;
    let mut out = Vec::new();
    for _ in 0..total {
        let num = |i: usize| t[at + i].parse::<f64>().unwrap();
        let id = num(1) as u32;
        let start = num(3) as usize;
        let end = (num(5) as i32, num(6) as i32, num(7) as i64);
        let mult = num(9) as u32;
        let np = num(11) as usize;
        let poses = (0..np)
            .map(|k| [num(12 + 3 * k), num(13 + 3 * k), num(14 + 3 * k)])
            .collect();
        at += 12 + 3 * np;
        out.push(FilePrimitive {
            id,
            start,
            end,
            mult,
            poses,
        });
    }
    (n, out)
}

/// SBPL's `computeMinUnsignedAngleDiff` (both angles normalised to [0, 2π)).
fn min_unsigned_angle_diff(a: f64, b: f64) -> f64 {
    let norm = |x: f64| {
        let mut x = x;
        if x.abs() > 2.0 * PI {
            x -= ((x / (2.0 * PI)) as i64) as f64 * 2.0 * PI;
        }
        if x < 0.0 {
            x += 2.0 * PI;
        }
        x
    };
    let mut d = norm(a) - norm(b);
    if d < 0.0 {
        d = -d;
    }
    if d > PI {
        d = 2.0 * PI - d;
    }
    d
}

/// `PrecomputeActionswithCompleteMotionPrimitive`: the action cost in SBPL's units.
fn sbpl_cost(p: &FilePrimitive, n: usize, v: f64, t45: f64) -> f64 {
    let linear: f64 = p
        .poses
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum();
    let disc = |k: i64| k.rem_euclid(n as i64) as f64 * (2.0 * PI / n as f64);
    let angular = min_unsigned_angle_diff(disc(p.end.2), disc(p.start as i64)).abs();
    let linear_time = linear / v;
    let angular_time = angular / ((PI / 4.0) / t45);
    (1000.0 * linear_time.max(angular_time)).ceil() * f64::from(p.mult)
}

fn point() -> FootprintSpec {
    FootprintSpec {
        polygon_m: vec![[1e-6, 1e-6], [-1e-6, 1e-6], [-1e-6, -1e-6], [1e-6, -1e-6]],
        margin_m: 0.0,
    }
}

#[test]
fn pr2_reads_unchanged_and_prices_as_sbpl() {
    let file = read_mprim(PR2).unwrap();
    let set = mprim_to_primitive_set(&file, &ImportOptions::new(point())).unwrap();
    assert_eq!(set.primitives.len(), 112);
    let (n, raw) = file_primitives(PR2);
    assert_eq!((n, raw.len()), (16, 112));
    for (v, t45) in [(1.0, 2.0), (0.5, 1.0), (0.25, 0.5)] {
        let mut model = CostModel::sbpl(v, t45);
        if let Some(s) = model.sbpl.as_mut() {
            s.multipliers = set.primitives.iter().map(|p| p.cost_multiplier).collect();
        }
        let lattice = LatticeGraph::new(&set, &model).unwrap();
        assert_eq!(lattice.edges().len(), 112);
        for e in lattice.edges() {
            let p = &set.primitives[e.primitive as usize];
            let matches: Vec<&FilePrimitive> = raw
                .iter()
                .filter(|r| {
                    r.start == usize::from(p.start.heading)
                        && r.end.0 == p.end.dx_cells
                        && r.end.1 == p.end.dy_cells
                        && r.end.2.rem_euclid(16) as usize == usize::from(p.end.heading)
                })
                .collect();
            assert_eq!(matches.len(), 1, "primitive {:?}", p.start);
            let r = matches[0];
            assert_eq!(
                e.cost,
                sbpl_cost(r, n, v, t45),
                "v {v} t45 {t45}: start angle {} primID {}",
                r.start,
                r.id
            );
        }
    }
    // The 7-cell arc's end keeps the file's 0.1750, not 7 × 0.025.
    let arc = set
        .primitives
        .iter()
        .find(|p| p.start.heading == 1 && p.end.dx_cells == 7)
        .unwrap();
    assert_eq!(arc.poses.last().unwrap().x_m, 0.1750);
}

#[test]
fn a_last_pose_at_its_cell_keeps_the_files_value() {
    // 3 × 0.1 = 0.30000000000000004: snapped, 0.3 m at 0.1 m/s cost ceil(3000.0000000000005)
    // = 3001; SBPL prices the file's 0.3000: 3000.
    let text = "resolution_m: 0.100000\nnumberofangles: 4\ntotalnumberofprimitives: 1\n\
                primID: 0\nstartangle_c: 0\nendpose_c: 3 0 0\nadditionalactioncostmult: 1\n\
                intermediateposes: 2\n0.0000 0.0000 0.0000\n0.3000 0.0000 0.0000\n";
    let file = read_mprim(text).unwrap();
    assert_eq!(file.primitives[0].poses[1][0], 0.3);
    let set = mprim_to_primitive_set(&file, &ImportOptions::new(point())).unwrap();
    let lattice = LatticeGraph::new(&set, &CostModel::sbpl(0.1, 1.0)).unwrap();
    let (n, raw) = file_primitives(text);
    assert_eq!(lattice.edges()[0].cost, sbpl_cost(&raw[0], n, 0.1, 1.0));
    assert_eq!(lattice.edges()[0].cost, 3000.0);
}

#[test]
fn a_last_pose_outside_its_bin_names_the_start_angle_and_primitive() {
    // primID 3 of start angle 1 ends at 0.6654 rad (bin 2, 0.12 rad from 2·π/8): accepted.
    // Moved to 0.55 rad it lies in bin 1: refused, naming start angle 1 and primitive 3.
    let bad = PR2.replacen("0.1250 0.1000 0.6654", "0.1250 0.1000 0.5500", 1);
    assert_ne!(bad, PR2);
    let file = read_mprim(&bad).unwrap();
    let e = mprim_to_primitive_set(&file, &ImportOptions::new(point())).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("primitive 3") && msg.contains("start angle 1"),
        "{msg}"
    );
    assert!(msg.contains("end angle 2"), "{msg}");
}

#[test]
fn weighted_astar_expands_no_state_twice() {
    let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let hs = set.spec.heading_set().unwrap();
    let mut rng = SplitMix64::new(31);
    let mut compared = 0;
    for _ in 0..40 {
        let occ: Vec<bool> = (0..40 * 40).map(|_| rng.next_u64() % 100 < 4).collect();
        let map = GridObstacles::new(40, 40, 1.0, occ);
        let free = |rng: &mut SplitMix64| loop {
            let (c, r) = ((rng.next_u64() % 40) as i32, (rng.next_u64() % 40) as i32);
            if !map.occupancy()[(r * 40 + c) as usize] {
                let h = (rng.next_u64() % 8) as usize;
                break PoseQuery::new(f64::from(c), f64::from(r), hs.angle_rad(h), 1.0);
            }
        };
        let q = Query {
            start: free(&mut rng),
            goal: GoalQuery::exact(free(&mut rng)),
        };
        let planner = LatticeSearch::new(&lattice, &map).unwrap();
        let run = |mode| {
            planner.plan(
                &q,
                &SearchConfig {
                    mode,
                    ..SearchConfig::default()
                },
                &mut HeuristicCache::default(),
            )
        };
        let (Ok(opt), Ok(w)) = (
            run(SearchMode::AStar),
            run(SearchMode::Weighted { epsilon: 3.0 }),
        ) else {
            continue;
        };
        // Each state is expanded at most once (the start and goal are never re-expanded).
        assert!(
            w.expansions <= w.states_stored as u64,
            "{} > {}",
            w.expansions,
            w.states_stored
        );
        assert!(w.cost <= w.epsilon_bound * opt.cost + 1e-9);
        assert!(w.cost <= 3.0 * opt.cost + 1e-9 && w.cost >= opt.cost - 1e-9);
        compared += 1;
    }
    assert!(compared > 20, "{compared}");
}
