//! Determinism and thread safety: the same inputs give the same bytes whatever the number of
//! threads and however often they run, and one planner shared by many threads gives every
//! caller the answer it would have got alone.

mod support;

use rayon::prelude::*;

use usv_engine::dynamics::Model;
use usv_engine::dynamics::vessel::Vessel;
use usv_engine::files::{load_map, read_file};
use usv_engine::follow::{FollowOptions, sail};
use usv_engine::lattice::format::usvp::write_usvp;
use usv_engine::lattice::generate::generate;
use usv_engine::lattice::lattice::LatticeSpec;
use usv_engine::lattice::map::{Occupancy, OccupancyMap};
use usv_engine::lattice::search::HeuristicCache;
use usv_engine::output::follow::follow_csv;
use usv_engine::output::{FollowReport, PlanReport};
use usv_engine::{ErrorKind, MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions};

use support::data;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A free point of `map` (cell centre), drawn from `rng`.
fn free_point(rng: &mut Rng, map: &OccupancyMap) -> (f64, f64) {
    loop {
        let c = (rng.unit() * f64::from(map.width())) as i32;
        let r = (rng.unit() * f64::from(map.height())) as i32;
        if map.is_free(c, r) {
            return map.cell_center(c, r);
        }
    }
}

fn pose(x_m: f64, y_m: f64, heading_rad: f64) -> MapPose {
    MapPose {
        x_m,
        y_m,
        heading_rad,
        speed_m_s: 0.0,
    }
}

/// The plan's JSON without the one measured number (the wall time of the search).
fn plan_json(result: &usv_engine::Result<PlannedPath>, start: MapPose, goal: MapPose) -> String {
    let mut report = PlanReport::new(result, start, goal);
    report.planning_time_s = None;
    report.json()
}

/// Everything a run makes, as bytes: the plans' JSON (planned in parallel on the pool, some
/// stopped by their expansion budget), the thesis set generated and written as `.usvp`, and
/// the JSON and CSV of two sailed plans (in parallel). The wall times, which are measured,
/// are left out.
fn outputs_on(threads: usize) -> Vec<Vec<u8>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let map = load_map(&data("maps/harbour.yaml"), None).unwrap();
        let set = read_file(&data("primitives/gunnerus.usvp"), None).unwrap();
        let planner = Planner::new(map.clone(), set, &PlannerOptions::default()).unwrap();
        let mut rng = Rng(0x5eed);
        let queries: Vec<(MapPose, MapPose)> = (0..12)
            .map(|_| {
                let (a, b) = (free_point(&mut rng, &map), free_point(&mut rng, &map));
                let heading = (b.1 - a.1).atan2(b.0 - a.0);
                (pose(a.0, a.1, heading), pose(b.0, b.1, heading))
            })
            .collect();
        let options = PlanOptions {
            max_expansions: Some(20_000),
            ..PlanOptions::default()
        };
        let results: Vec<_> = queries
            .par_iter()
            .map_init(
                || HeuristicCache::new(4),
                |cache, (s, g)| (planner.plan_with_cache(s, g, &options, cache), *s, *g),
            )
            .collect();
        let mut out: Vec<Vec<u8>> = results
            .iter()
            .map(|(r, s, g)| plan_json(r, *s, *g).into_bytes())
            .collect();
        let spec = LatticeSpec::from_toml_file(&data("primitives/thesis.toml")).unwrap();
        let mut usvp = Vec::new();
        write_usvp(&generate(&spec, &|_, _| {}).unwrap().set, &mut usvp).unwrap();
        out.push(usvp);
        let model = Model::new(Vessel::preset("gunnerus").unwrap()).unwrap();
        let hull = planner.primitive_set().spec.footprint.polygon_m.clone();
        let found: Vec<&PlannedPath> = results
            .iter()
            .filter_map(|(r, _, _)| r.as_ref().ok())
            .take(2)
            .collect();
        assert_eq!(found.len(), 2, "two of the plans find a path");
        let runs: Vec<_> = found
            .par_iter()
            .map(|p| sail(&model, &p.poses, &map, &hull, &FollowOptions::default()).unwrap())
            .collect();
        for run in &runs {
            // Without the one measured number (the wall time of the run).
            let mut run = run.clone();
            run.metrics.wall_time_s = 0.0;
            let run = &run;
            out.push(FollowReport::new(run).json().into_bytes());
            out.push(follow_csv(run).into_bytes());
        }
        out
    })
}

#[test]
fn the_same_inputs_give_the_same_bytes_on_1_2_and_8_threads_and_every_run() {
    let reference = outputs_on(1);
    assert!(reference.iter().all(|b| !b.is_empty()));
    for threads in [1, 2, 8, 8] {
        let again = outputs_on(threads);
        assert_eq!(again.len(), reference.len());
        for (k, (a, b)) in reference.iter().zip(&again).enumerate() {
            if a != b {
                let at = a.iter().zip(b).take_while(|(x, y)| x == y).count();
                let show = |v: &[u8]| {
                    String::from_utf8_lossy(&v[at.saturating_sub(200)..(at + 200).min(v.len())])
                        .into_owned()
                };
                panic!(
                    "output {k} differs on {threads} threads at byte {at}:\n{}\n----\n{}",
                    show(a),
                    show(b)
                );
            }
        }
    }
}

/// The bundled cluttered map with a walled lagoon in open water (goals inside cannot be
/// reached), and the lagoon's centre.
fn map_with_lagoon() -> (OccupancyMap, (f64, f64)) {
    let map = load_map(&data("maps/cluttered.yaml"), None).unwrap();
    let (w, h) = (map.width() as i32, map.height() as i32);
    // The first 80 × 80 block of free cells, scanning from the south-west.
    let block = (0..h - 80)
        .step_by(20)
        .flat_map(|r| (0..w - 80).step_by(20).map(move |c| (c, r)))
        .find(|&(c0, r0)| (r0..r0 + 80).all(|r| (c0..c0 + 80).all(|c| map.is_free(c, r))))
        .expect("open water for the lagoon");
    let mut cells = map.cells().to_vec();
    let (c0, r0) = (block.0 + 20, block.1 + 20);
    for r in r0..r0 + 40 {
        for c in c0..c0 + 40 {
            // Thicker than the longest primitive, so that the 2D heuristic (which relaxes
            // the primitives to displacements) cannot hop over it: the goal's Dijkstra runs
            // dry inside and the plan is refused before any expansion.
            let wall = r < r0 + 12 || r >= r0 + 28 || c < c0 + 12 || c >= c0 + 28;
            if wall {
                cells[(r * w + c) as usize] = Occupancy::Occupied;
            }
        }
    }
    let lagoon = OccupancyMap::from_cells(
        map.width(),
        map.height(),
        map.resolution(),
        map.origin(),
        cells,
    )
    .unwrap();
    let centre = lagoon.cell_center(c0 + 20, r0 + 20);
    (lagoon, centre)
}

/// What a caller is told: the path (without the wall time) or the kind of failure with its
/// expansions.
#[derive(Debug, PartialEq)]
enum Answer {
    Path(PlannedPath),
    Failed(ErrorKind, Option<u64>),
}

fn answer(r: usv_engine::Result<PlannedPath>) -> Answer {
    match r {
        Ok(mut p) => {
            p.planning_time_s = 0.0;
            Answer::Path(p)
        }
        Err(e) => Answer::Failed(e.kind(), e.expansions()),
    }
}

#[test]
fn one_planner_shared_by_many_threads_gives_every_caller_its_own_answer() {
    let (map, lagoon) = map_with_lagoon();
    let set = read_file(&data("primitives/thesis.usvp"), None).unwrap();
    let planner = Planner::new(map.clone(), set, &PlannerOptions::default()).unwrap();
    let mut rng = Rng(0xfeed_beef);
    // Mixed: short trips that succeed, goals in the walled lagoon (no path), goals on an
    // obstacle (bad input), trips stopped by a tiny expansion budget.
    let queries: Vec<(MapPose, MapPose, PlanOptions)> = (0..600)
        .map(|i| {
            let a = free_point(&mut rng, &map);
            let b = loop {
                let b = free_point(&mut rng, &map);
                if (b.0 - a.0).hypot(b.1 - a.1) < 40.0 {
                    break b;
                }
            };
            let heading = (rng.unit() - 0.5) * std::f64::consts::TAU;
            let start = pose(a.0, a.1, heading);
            // A cap on every plan: a goal the lattice cannot reach (a heading it cannot
            // take beside a wall) would otherwise cost a search of the whole map.
            let mut options = PlanOptions {
                max_expansions: Some(10_000),
                ..PlanOptions::default()
            };
            let goal = match i % 8 {
                0 => pose(lagoon.0, lagoon.1, 0.0),
                1 => {
                    let (c, r) = loop {
                        let c = (rng.unit() * f64::from(map.width())) as i32;
                        let r = (rng.unit() * f64::from(map.height())) as i32;
                        if !map.is_free(c, r) {
                            break (c, r);
                        }
                    };
                    let (x, y) = map.cell_center(c, r);
                    pose(x, y, 0.0)
                }
                2 => {
                    options.max_expansions = Some(3);
                    pose(b.0, b.1, heading)
                }
                _ => pose(b.0, b.1, heading),
            };
            (start, goal, options)
        })
        .collect();
    let alone: Vec<Answer> = queries
        .iter()
        .map(|(s, g, o)| answer(planner.plan(s, g, o)))
        .collect();
    let kinds = |k: ErrorKind| {
        alone
            .iter()
            .filter(|a| matches!(a, Answer::Failed(kind, _) if *kind == k))
            .count()
    };
    let found = alone
        .iter()
        .filter(|a| matches!(a, Answer::Path(_)))
        .count();
    assert!(found > 250, "{found} paths");
    // (A start can fall inside the lagoon or too near an obstacle: not every planted
    // failure is of its kind.)
    for (kind, planted) in [
        (ErrorKind::NoPath, 75),
        (ErrorKind::BudgetExhausted, 75),
        (ErrorKind::InvalidInput, 75),
    ] {
        let n = kinds(kind);
        assert!(n >= planted * 2 / 3, "{kind:?}: {n}");
    }
    // Every query 4 times, in a shuffled order: 2400 plans, which 8 threads take round
    // robin, all on the one planner (and its one cache).
    let mut jobs: Vec<usize> = (0..4).flat_map(|_| 0..queries.len()).collect();
    for k in (1..jobs.len()).rev() {
        jobs.swap(k, (rng.next() % (k as u64 + 1)) as usize);
    }
    let threads = 8;
    let shared: Vec<(usize, Answer)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let (planner, queries, jobs) = (&planner, &queries, &jobs);
                scope.spawn(move || {
                    jobs.iter()
                        .skip(t)
                        .step_by(threads)
                        .map(|&i| {
                            let (s, g, o) = &queries[i];
                            (i, answer(planner.plan(s, g, o)))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert_eq!(shared.len(), jobs.len());
    for (i, a) in shared {
        assert!(a == alone[i], "query {i}: {a:?} alone {:?}", alone[i]);
    }
}
