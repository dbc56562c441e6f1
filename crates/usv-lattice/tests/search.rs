//! Properties of the lattice search, checked against a brute-force Dijkstra over the
//! explicitly enumerated lattice of small maps.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::synthetic::{synthetic_set, synthetic_set_with_swath};
use usv_lattice::search::{
    CostModel, FreeSpaceTable, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph,
    LatticeSearch, LatticeState, Obstacles, Plan, PoseQuery, Query, Relaxation, SearchConfig,
    SearchError, SearchMode, TableError,
};

const TOL: f64 = 1e-9;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
}

fn set8() -> PrimitiveSet {
    synthetic_set("uniform8", 1.0, 1.0, 0.3, false)
}

fn random_map(rng: &mut Rng, w: i32, h: i32, density: f64) -> GridObstacles {
    let occ = (0..w * h).map(|_| rng.chance(density)).collect();
    GridObstacles::new(w, h, 1.0, occ)
}

fn n_headings(set: &PrimitiveSet) -> usize {
    set.spec.heading_set().unwrap().len()
}

/// The valid edges of the explicit lattice (one speed and curvature level):
/// `(from state, to state, cost)` with state = (row·w + col)·nh + heading.
fn explicit_edges(set: &PrimitiveSet, map: &GridObstacles) -> Vec<(usize, usize, f64)> {
    let nh = n_headings(set);
    let (w, h) = (map.width(), map.height());
    let mut out = Vec::new();
    for row in 0..h {
        for col in 0..w {
            for p in &set.primitives {
                let free = p
                    .swath
                    .iter()
                    .all(|&[dx, dy]| !map.occupied(col + dx, row + dy));
                let (ec, er) = (col + p.end.dx_cells, row + p.end.dy_cells);
                if !free || !map.in_map(ec, er) {
                    continue;
                }
                let from = (row * w + col) as usize * nh + p.start.heading as usize;
                let to = (er * w + ec) as usize * nh + p.end.heading as usize;
                out.push((from, to, p.cost));
            }
        }
    }
    out
}

fn dijkstra(n: usize, adj: &[Vec<(usize, f64)>], sources: &[usize]) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        dist[s] = 0.0;
        heap.push(Reverse((0.0f64.to_bits(), s)));
    }
    while let Some(Reverse((d, u))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[u] {
            continue;
        }
        for &(v, c) in &adj[u] {
            let nd = d + c;
            if nd < dist[v] {
                dist[v] = nd;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    dist
}

/// Optimal cost from `start` to any state with the goal cell and heading (brute force).
fn brute_force(
    set: &PrimitiveSet,
    map: &GridObstacles,
    start: [i32; 3],
    goal: [i32; 3],
) -> Option<f64> {
    let nh = n_headings(set);
    let w = map.width();
    let n = (map.width() * map.height()) as usize * nh;
    let mut adj = vec![Vec::new(); n];
    for (a, b, c) in explicit_edges(set, map) {
        adj[a].push((b, c));
    }
    let s = (start[1] * w + start[0]) as usize * nh + start[2] as usize;
    let g = (goal[1] * w + goal[0]) as usize * nh + goal[2] as usize;
    let d = dijkstra(n, &adj, &[s]);
    d[g].is_finite().then_some(d[g])
}

fn pose(set: &PrimitiveSet, c: i32, r: i32, h: i32) -> PoseQuery {
    let hs = set.spec.heading_set().unwrap();
    let res = set.spec.resolution_m;
    PoseQuery::new(
        f64::from(c) * res,
        f64::from(r) * res,
        hs.angle_rad(h as usize),
        1.0,
    )
}

fn query(set: &PrimitiveSet, s: [i32; 3], g: [i32; 3]) -> Query {
    Query {
        start: pose(set, s[0], s[1], s[2]),
        goal: GoalQuery::exact(pose(set, g[0], g[1], g[2])),
    }
}

fn free_state(rng: &mut Rng, map: &GridObstacles, nh: usize) -> [i32; 3] {
    loop {
        let c = rng.below(map.width() as u64) as i32;
        let r = rng.below(map.height() as u64) as i32;
        if !map.occupied(c, r) {
            return [c, r, rng.below(nh as u64) as i32];
        }
    }
}

fn cfg(mode: SearchMode) -> SearchConfig {
    SearchConfig {
        mode,
        ..SearchConfig::default()
    }
}

fn is_unplannable(e: &SearchError) -> bool {
    matches!(
        e,
        SearchError::NoPath { .. }
            | SearchError::StartInCollision { .. }
            | SearchError::GoalInCollision { .. }
    )
}

/// Checks a plan is a valid chain of collision-free edges from start to goal, and that its
/// cost is the sum of the primitive costs.
fn check_plan(set: &PrimitiveSet, map: &GridObstacles, plan: &Plan, s: [i32; 3], g: [i32; 3]) {
    let mut at = LatticeState {
        col: s[0],
        row: s[1],
        heading: s[2] as u16,
        curvature: 0,
        speed: 0,
    };
    assert_eq!(plan.start, at);
    let mut cost = 0.0;
    for e in &plan.edges {
        assert_eq!(e.state, at, "edges must chain");
        let p = &set.primitives[e.primitive as usize];
        assert_eq!(p.start.heading, at.heading);
        for &[dx, dy] in &p.swath {
            assert!(
                !map.occupied(at.col + dx, at.row + dy),
                "swath cell ({}, {}) of primitive {} from {at:?} is occupied or off the map",
                at.col + dx,
                at.row + dy,
                e.primitive
            );
        }
        cost += p.cost;
        at = LatticeState {
            col: at.col + p.end.dx_cells,
            row: at.row + p.end.dy_cells,
            heading: p.end.heading,
            curvature: p.end.curvature,
            speed: p.end.speed,
        };
    }
    assert_eq!(plan.goal, at);
    assert_eq!([at.col, at.row, i32::from(at.heading)], g);
    assert!((cost - plan.cost).abs() < TOL, "{cost} vs {}", plan.cost);
}

#[test]
fn astar_is_optimal_against_brute_force_on_random_maps() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 6);
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let (mut solved, mut unsolved) = (0, 0);
    for case in 0..120 {
        let (w, h) = (14 + rng.below(12) as i32, 14 + rng.below(12) as i32);
        let map = random_map(&mut rng, w, h, [0.0, 0.03, 0.06, 0.1][case % 4]);
        let s = free_state(&mut rng, &map, 8);
        let g = free_state(&mut rng, &map, 8);
        let truth = brute_force(&set, &map, s, g);
        for (relaxation, with_table) in [
            (Relaxation::Displacements, false),
            (Relaxation::Displacements, true),
            (Relaxation::Grid16, false),
            (Relaxation::Grid16, true),
        ] {
            let lattice = lattice.clone().with_relaxation(relaxation).unwrap();
            let mut planner = LatticeSearch::new(&lattice, &map).unwrap();
            if with_table {
                planner = planner.with_table(&table).unwrap();
            }
            let mut cache = HeuristicCache::default();
            let res = planner.plan(&query(&set, s, g), &cfg(SearchMode::AStar), &mut cache);
            match (truth, res) {
                (Some(opt), Ok(plan)) => {
                    assert!(
                        (plan.cost - opt).abs() < TOL,
                        "case {case} {relaxation:?} table {with_table}: A* {} vs optimal {opt}",
                        plan.cost
                    );
                    assert_eq!(plan.epsilon_bound, 1.0);
                    check_plan(&set, &map, &plan, s, g);
                    solved += 1;
                }
                (None, Err(e)) => {
                    assert!(is_unplannable(&e), "case {case}: unexpected {e:?}");
                    unsolved += 1;
                }
                (t, r) => panic!("case {case} {s:?}→{g:?}: brute force {t:?}, search {r:?}"),
            }
        }
    }
    assert!(
        solved > 100 && unsolved > 10,
        "{solved} solved, {unsolved} unsolved"
    );
}

#[test]
fn sixteen_headings_and_metric_resolution_are_optimal_too() {
    let set = synthetic_set("nonuniform16", 0.5, 2.0, 0.15, true);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let mut rng = Rng(77);
    for case in 0..30 {
        let base = random_map(&mut rng, 16, 14, 0.05);
        let map = GridObstacles::new(16, 14, 0.5, base.occupancy().to_vec());
        let s = free_state(&mut rng, &map, 16);
        let g = free_state(&mut rng, &map, 16);
        let truth = brute_force(&set, &map, s, g);
        let planner = LatticeSearch::new(&lattice, &map).unwrap();
        let res = planner.plan(
            &query(&set, s, g),
            &cfg(SearchMode::AStar),
            &mut HeuristicCache::default(),
        );
        match (truth, res) {
            (Some(opt), Ok(plan)) => {
                assert!(
                    (plan.cost - opt).abs() < TOL,
                    "case {case}: {} vs {opt}",
                    plan.cost
                );
                check_plan(&set, &map, &plan, s, g);
            }
            (None, Err(e)) => assert!(is_unplannable(&e), "{e:?}"),
            (t, r) => panic!("case {case}: brute force {t:?}, search {r:?}"),
        }
    }
}

#[test]
fn swaths_finer_than_the_lattice_are_searched_in_map_cells() {
    // Lattice at 1 m, swaths and map at 0.5 m: lattice points are the even cells.
    let set = synthetic_set_with_swath("uniform8", 1.0, 0.5, 1.0, 0.3, false);
    let lattice = LatticeGraph::with_swath_resolution(&set, &CostModel::default(), 0.5).unwrap();
    assert_eq!(lattice.cells_per_lattice_cell(), 2);
    assert_eq!(lattice.resolution_m(), 0.5);
    assert!(matches!(
        LatticeSearch::new(&lattice, &GridObstacles::empty(10, 10, 1.0)),
        Err(SearchError::ResolutionMismatch { .. })
    ));
    // Brute force over map cells with end offsets doubled.
    let mut scaled = set.clone();
    for p in &mut scaled.primitives {
        p.end.dx_cells *= 2;
        p.end.dy_cells *= 2;
    }
    let mut rng = Rng(2024);
    let mut solved = 0;
    for case in 0..40 {
        let base = random_map(&mut rng, 44, 44, 0.01);
        let map = GridObstacles::new(44, 44, 0.5, base.occupancy().to_vec());
        let even = |rng: &mut Rng| loop {
            let s = free_state(rng, &map, 8);
            if s[0] % 2 == 0 && s[1] % 2 == 0 {
                return s;
            }
        };
        let (s, g) = (even(&mut rng), even(&mut rng));
        let truth = brute_force(&scaled, &map, s, g);
        let hs = set.spec.heading_set().unwrap();
        let p = |c: [i32; 3]| {
            PoseQuery::new(
                f64::from(c[0]) * 0.5,
                f64::from(c[1]) * 0.5,
                hs.angle_rad(c[2] as usize),
                1.0,
            )
        };
        let q = Query {
            start: p(s),
            goal: GoalQuery::exact(p(g)),
        };
        let r = LatticeSearch::new(&lattice, &map).unwrap().plan(
            &q,
            &cfg(SearchMode::AStar),
            &mut HeuristicCache::default(),
        );
        match (truth, r) {
            (Some(opt), Ok(plan)) => {
                assert!(
                    (plan.cost - opt).abs() < TOL,
                    "case {case}: {} vs {opt}",
                    plan.cost
                );
                check_plan(&scaled, &map, &plan, s, g);
                let last = *plan.samples(&set).last().unwrap();
                assert!((last.x_m - f64::from(g[0]) * 0.5).abs() < 1e-9);
                solved += 1;
            }
            (None, Err(e)) => assert!(is_unplannable(&e), "{e:?}"),
            (t, r) => panic!("case {case}: brute force {t:?}, search {r:?}"),
        }
    }
    assert!(solved > 10, "{solved}");
}

#[test]
fn weighted_astar_is_within_epsilon() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 6);
    let mut rng = Rng(99);
    let mut checked = 0;
    for _ in 0..60 {
        let map = random_map(&mut rng, 18, 18, 0.06);
        let s = free_state(&mut rng, &map, 8);
        let g = free_state(&mut rng, &map, 8);
        let Some(opt) = brute_force(&set, &map, s, g) else {
            continue;
        };
        let planner = LatticeSearch::new(&lattice, &map)
            .unwrap()
            .with_table(&table)
            .unwrap();
        for eps in [1.5, 2.5, 5.0] {
            let plan = planner
                .plan(
                    &query(&set, s, g),
                    &cfg(SearchMode::Weighted { epsilon: eps }),
                    &mut HeuristicCache::default(),
                )
                .unwrap();
            assert!(
                plan.cost <= eps * opt + TOL,
                "ε {eps}: {} vs {opt}",
                plan.cost
            );
            // Without re-opening (as SBPL's first ARA* iteration) the bound is computed from
            // OPEN and INCONS: at least 1, and true.
            assert!(plan.epsilon_bound >= 1.0);
            assert!(plan.cost <= plan.epsilon_bound * opt + TOL);
            check_plan(&set, &map, &plan, s, g);
            checked += 1;
        }
    }
    assert!(checked > 60);
}

#[test]
fn anytime_ends_optimal_with_budget_and_bounded_without() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 6);
    let mut rng = Rng(4242);
    let mut checked = 0;
    for _ in 0..100 {
        let map = random_map(&mut rng, 22, 22, 0.05);
        let s = free_state(&mut rng, &map, 8);
        let g = free_state(&mut rng, &map, 8);
        let Some(opt) = brute_force(&set, &map, s, g) else {
            continue;
        };
        let planner = LatticeSearch::new(&lattice, &map)
            .unwrap()
            .with_table(&table)
            .unwrap();
        let mode = SearchMode::Anytime {
            initial_epsilon: 3.0,
            decrement: 0.5,
        };
        let plan = planner
            .plan(
                &query(&set, s, g),
                &cfg(mode),
                &mut HeuristicCache::default(),
            )
            .unwrap();
        assert!((plan.cost - opt).abs() < TOL, "ARA* {} vs {opt}", plan.cost);
        assert_eq!(plan.epsilon_bound, 1.0);
        assert!(
            plan.iterations >= 5,
            "ε 3 → 1 in steps of 0.5 is 5 iterations"
        );
        check_plan(&set, &map, &plan, s, g);
        // A small expansion budget: a solution (if one was found) within its bound.
        let mut small = cfg(mode);
        small.max_expansions = Some(plan.expansions / 3 + 1);
        match planner.plan(&query(&set, s, g), &small, &mut HeuristicCache::default()) {
            Ok(p) => {
                assert!(p.cost <= p.epsilon_bound * opt + TOL);
                assert!(p.expansions <= plan.expansions / 3 + 1);
                check_plan(&set, &map, &p, s, g);
            }
            Err(SearchError::BudgetExhausted { expansions, .. }) => {
                assert_eq!(expansions, plan.expansions / 3 + 1)
            }
            Err(e) => panic!("{e:?}"),
        }
        checked += 1;
    }
    assert!(checked > 20);
}

#[test]
fn walled_off_goal_is_no_path() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let (w, h) = (30, 20);
    let mut occ = vec![false; (w * h) as usize];
    // A box of thickness 2 around (22, 10).
    for r in 4..17 {
        for c in 16..29 {
            if !(6..15).contains(&r) || !(18..27).contains(&c) {
                occ[(r * w + c) as usize] = true;
            }
        }
    }
    let map = GridObstacles::new(w, h, 1.0, occ);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    for mode in [
        SearchMode::AStar,
        SearchMode::Weighted { epsilon: 2.0 },
        SearchMode::Anytime {
            initial_epsilon: 2.0,
            decrement: 0.5,
        },
    ] {
        let r = planner.plan(
            &query(&set, [3, 10, 0], [22, 10, 0]),
            &cfg(mode),
            &mut HeuristicCache::default(),
        );
        assert!(matches!(r, Err(SearchError::NoPath { .. })), "{r:?}");
    }
}

#[test]
fn start_and_goal_errors_carry_the_facts() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let mut occ = vec![false; 100];
    occ[5 * 10 + 5] = true;
    let map = GridObstacles::new(10, 10, 1.0, occ);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let mut cache = HeuristicCache::default();
    let c = cfg(SearchMode::AStar);
    let r = planner.plan(&query(&set, [5, 5, 0], [1, 1, 0]), &c, &mut cache);
    assert_eq!(r, Err(SearchError::StartInCollision { cell: [5, 5] }));
    let r = planner.plan(&query(&set, [1, 1, 0], [5, 5, 0]), &c, &mut cache);
    assert_eq!(r, Err(SearchError::GoalInCollision { cell: [5, 5] }));
    let r = planner.plan(&query(&set, [-3, 1, 0], [2, 2, 0]), &c, &mut cache);
    assert!(
        matches!(r, Err(SearchError::StartOffMap { cell: [-3, 1], .. })),
        "{r:?}"
    );
    let r = planner.plan(&query(&set, [1, 1, 0], [2, 12, 0]), &c, &mut cache);
    assert!(
        matches!(r, Err(SearchError::GoalOffMap { cell: [2, 12], .. })),
        "{r:?}"
    );
    // Resolution mismatch.
    let coarse = GridObstacles::empty(10, 10, 2.0);
    assert_eq!(
        LatticeSearch::new(&lattice, &coarse).err(),
        Some(SearchError::ResolutionMismatch {
            lattice_m: 1.0,
            map_m: 2.0
        })
    );
    // No primitives for a heading.
    let mut partial = set.clone();
    partial.primitives.retain(|p| p.start.heading != 3);
    let pl = LatticeGraph::new(&partial, &CostModel::default()).unwrap();
    let planner = LatticeSearch::new(&pl, &map).unwrap();
    let r = planner.plan(&query(&set, [1, 1, 3], [8, 8, 0]), &c, &mut cache);
    assert!(
        matches!(r, Err(SearchError::NoPrimitivesFor { state }) if state.heading == 3),
        "{r:?}"
    );
    // Bad ε.
    let r = LatticeSearch::new(&lattice, &map).unwrap().plan(
        &query(&set, [1, 1, 0], [8, 8, 0]),
        &cfg(SearchMode::Weighted { epsilon: 0.5 }),
        &mut cache,
    );
    assert!(matches!(r, Err(SearchError::InvalidInput { .. })), "{r:?}");
}

#[test]
fn start_at_goal_is_an_empty_plan() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let map = GridObstacles::empty(10, 10, 1.0);
    let plan = LatticeSearch::new(&lattice, &map)
        .unwrap()
        .plan(
            &query(&set, [4, 4, 2], [4, 4, 2]),
            &cfg(SearchMode::AStar),
            &mut HeuristicCache::default(),
        )
        .unwrap();
    assert!(plan.edges.is_empty());
    assert_eq!(plan.cost, 0.0);
    let samples = plan.samples(&set);
    assert_eq!(samples.len(), 1);
    assert_eq!((samples[0].x_m, samples[0].y_m), (4.0, 4.0));
}

fn same_plan(a: &Plan, b: &Plan) -> bool {
    a.edges == b.edges
        && a.cost.to_bits() == b.cost.to_bits()
        && a.expansions == b.expansions
        && a.generated == b.generated
        && a.goal == b.goal
        && a.epsilon_bound == b.epsilon_bound
        && a.states_stored == b.states_stored
}

#[test]
fn same_inputs_give_identical_plans() {
    let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 8);
    let mut rng = Rng(31337);
    let map = random_map(&mut rng, 60, 60, 0.08);
    let s = free_state(&mut rng, &map, 16);
    let g = free_state(&mut rng, &map, 16);
    let planner = LatticeSearch::new(&lattice, &map)
        .unwrap()
        .with_table(&table)
        .unwrap();
    for mode in [
        SearchMode::AStar,
        SearchMode::Weighted { epsilon: 2.0 },
        SearchMode::Anytime {
            initial_epsilon: 3.0,
            decrement: 1.0,
        },
    ] {
        let mut shared = HeuristicCache::default();
        let a = planner.plan(&query(&set, s, g), &cfg(mode), &mut shared);
        let b = planner.plan(&query(&set, s, g), &cfg(mode), &mut shared);
        let c = planner.plan(
            &query(&set, s, g),
            &cfg(mode),
            &mut HeuristicCache::default(),
        );
        match (a, b, c) {
            (Ok(a), Ok(b), Ok(c)) => {
                assert!(same_plan(&a, &b) && same_plan(&a, &c), "{mode:?}");
            }
            (a, b, c) => assert!(a == b && b == c, "{mode:?}"),
        }
        assert_eq!(
            shared.hits(),
            1,
            "the second plan reuses the cached heuristic"
        );
        assert_eq!(shared.misses(), 1);
    }
}

#[test]
fn cancellation_returns_promptly() {
    let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    // A comb of walls: the lattice has to weave through it.
    let (w, h) = (1200, 1200);
    let mut occ = vec![false; (w * h) as usize];
    for k in 0..(w / 20) {
        let c0 = 10 + k * 20;
        for r in 0..h {
            let gap = if k % 2 == 0 { r < 3 } else { r >= h - 3 };
            if !gap {
                occ[(r * w + c0) as usize] = true;
            }
        }
    }
    let map = GridObstacles::new(w, h, 1.0, occ);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let q = query(&set, [2, 600, 0], [1195, 600, 0]);
    // Raised before the start.
    let flag = Arc::new(AtomicBool::new(true));
    let mut c = cfg(SearchMode::AStar);
    c.cancel = Some(flag.clone());
    let r = planner.plan(&q, &c, &mut HeuristicCache::default());
    assert_eq!(r, Err(SearchError::Cancelled { expansions: 0 }));
    // Raised from another thread while searching.
    flag.store(false, Ordering::SeqCst);
    let raised = Arc::new(std::sync::Mutex::new(None::<Instant>));
    let (f2, r2) = (flag.clone(), raised.clone());
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(30));
        *r2.lock().unwrap() = Some(Instant::now());
        f2.store(true, Ordering::SeqCst);
    });
    let r = planner.plan(&q, &c, &mut HeuristicCache::default());
    let returned = Instant::now();
    t.join().unwrap();
    match r {
        Err(SearchError::Cancelled { expansions }) => {
            let lag = returned - raised.lock().unwrap().expect("flag was raised");
            assert!(
                lag < Duration::from_millis(250),
                "returned {lag:?} after the flag"
            );
            let _ = expansions; // 0 if cancelled while the 2D heuristic was being built
        }
        Ok(_) => {} // finished before the flag: nothing to check
        Err(e) => panic!("{e:?}"),
    }
}

#[test]
fn time_budget_is_honoured() {
    let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let map = GridObstacles::empty(3000, 3000, 1.0);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let mut c = cfg(SearchMode::AStar);
    c.time_budget = Some(Duration::from_millis(1));
    c.check_interval = 64;
    let t0 = Instant::now();
    let r = planner.plan(
        &query(&set, [5, 5, 0], [2990, 2990, 3]),
        &c,
        &mut HeuristicCache::default(),
    );
    match r {
        Err(SearchError::BudgetExhausted { elapsed_s, .. }) => assert!(elapsed_s < 0.5),
        Ok(p) => assert!(p.epsilon_bound >= 1.0),
        Err(e) => panic!("{e:?}"),
    }
    assert!(t0.elapsed() < Duration::from_secs(2));
}

/// True cost-to-go to the goal states (backward Dijkstra over the explicit lattice).
fn cost_to_go(set: &PrimitiveSet, map: &GridObstacles, goals: &[usize]) -> Vec<f64> {
    let nh = n_headings(set);
    let n = (map.width() * map.height()) as usize * nh;
    let mut radj = vec![Vec::new(); n];
    for (a, b, c) in explicit_edges(set, map) {
        radj[b].push((a, c));
    }
    dijkstra(n, &radj, goals)
}

#[test]
fn heuristic_is_admissible() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 6);
    let mut rng = Rng(2718);
    let mut checked = 0;
    for case in 0..25 {
        let map = random_map(&mut rng, 16, 16, [0.0, 0.05, 0.1][case % 3]);
        let g = free_state(&mut rng, &map, 8);
        let tolerance = [0.0, 0.0, 2.0][case % 3];
        let goal = GoalQuery {
            pose: pose(&set, g[0], g[1], g[2]),
            position_tolerance_m: tolerance,
            heading_tolerance_rad: 0.0,
        };
        let w = map.width();
        let mut goals = Vec::new();
        for r in 0..map.height() {
            for c in 0..w {
                let d2 = (c - g[0]).pow(2) + (r - g[1]).pow(2);
                if f64::from(d2) <= tolerance * tolerance {
                    goals.push((r * w + c) as usize * 8 + g[2] as usize);
                }
            }
        }
        let truth = cost_to_go(&set, &map, &goals);
        let grid16 = lattice.clone().with_relaxation(Relaxation::Grid16).unwrap();
        let planner = LatticeSearch::new(&lattice, &map)
            .unwrap()
            .with_table(&table)
            .unwrap();
        let planner16 = LatticeSearch::new(&grid16, &map)
            .unwrap()
            .with_table(&table)
            .unwrap();
        let mut cache = HeuristicCache::default();
        for _ in 0..60 {
            let s = free_state(&mut rng, &map, 8);
            let state = LatticeState {
                col: s[0],
                row: s[1],
                heading: s[2] as u16,
                curvature: 0,
                speed: 0,
            };
            let idx = (s[1] * w + s[0]) as usize * 8 + s[2] as usize;
            for (p, use_table) in [
                (&planner, false),
                (&planner, true),
                (&planner16, false),
                (&planner16, true),
            ] {
                let Ok(hv) = p.heuristic(state, &goal, use_table, &mut cache) else {
                    continue; // goal in collision
                };
                assert!(
                    hv <= truth[idx] + TOL,
                    "case {case}: h({s:?}) = {hv} > true cost {}",
                    truth[idx]
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 2000);
}

#[test]
fn free_space_table_equals_dijkstra_on_an_empty_map() {
    for (preset, long) in [("uniform8", false), ("nonuniform16", true)] {
        let set = synthetic_set(preset, 1.0, 1.0, 0.3, long);
        let nh = n_headings(&set);
        let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
        let radius = 8;
        let table = FreeSpaceTable::compute(&lattice, radius);
        let cap = lattice.rate_per_cell() * f64::from(3 * radius + 2);
        // A map large enough that no optimal path to the centre within the window meets its edge.
        let size = 61;
        let map = GridObstacles::empty(size, size, 1.0);
        let centre = size / 2;
        let mut exact_entries = 0;
        for goal_h in 0..nh {
            let goal_idx = (centre * size + centre) as usize * nh + goal_h;
            let truth = cost_to_go(&set, &map, &[goal_idx]);
            let goal_local = lattice
                .local_index(usv_lattice::primitive::MotionState {
                    heading: goal_h as u16,
                    curvature: 0,
                    speed: 0,
                })
                .unwrap();
            for dy in -(radius as i32)..=radius as i32 {
                for dx in -(radius as i32)..=radius as i32 {
                    for h in 0..nh {
                        let idx = ((centre + dy) * size + centre + dx) as usize * nh + h;
                        let from = lattice
                            .local_index(usv_lattice::primitive::MotionState {
                                heading: h as u16,
                                curvature: 0,
                                speed: 0,
                            })
                            .unwrap();
                        let v = table.lookup(dx, dy, from, goal_local).unwrap();
                        let t = truth[idx];
                        assert!(v <= t + TOL, "{preset}: table {v} > true {t}");
                        if t < cap {
                            // Values are stored in 16-bit steps of cap / 65535, rounded down.
                            assert!(
                                (v - t).abs() <= cap / 65535.0 + 1e-9 * t.max(1.0),
                                "{preset} ({dx},{dy},{h})→{goal_h}: table {v} vs Dijkstra {t}"
                            );
                            exact_entries += 1;
                        }
                    }
                }
            }
        }
        assert!(exact_entries > 500, "{preset}: {exact_entries}");
        assert!(table.lookup(radius as i32 + 1, 0, 0, 0).is_none());
    }
}

#[test]
fn free_space_table_round_trips_and_rejects_damage() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 4);
    let bytes = table.to_bytes();
    assert_eq!(FreeSpaceTable::from_bytes(&bytes, &lattice).unwrap(), table);
    let mut bad = bytes.clone();
    bad[40] ^= 1;
    assert_eq!(
        FreeSpaceTable::from_bytes(&bad, &lattice),
        Err(TableError::Checksum)
    );
    assert!(matches!(
        FreeSpaceTable::from_bytes(&bytes[..bytes.len() - 3], &lattice),
        Err(TableError::Truncated { .. })
    ));
    assert_eq!(
        FreeSpaceTable::from_bytes(b"nonsense-and-more-bytes-here-1234567", &lattice),
        Err(TableError::BadMagic)
    );
    // Another cost model: another fingerprint.
    let other = LatticeGraph::new(&set, &CostModel::sbpl(1.0, 1.0)).unwrap();
    assert!(matches!(
        FreeSpaceTable::from_bytes(&bytes, &other),
        Err(TableError::FingerprintMismatch { .. })
    ));
    // Every truncation is an error, never a panic.
    for n in 0..bytes.len().min(200) {
        assert!(FreeSpaceTable::from_bytes(&bytes[..n], &lattice).is_err());
    }
}

#[test]
fn sbpl_cost_follows_the_sbpl_rule() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::sbpl(0.5, 2.0)).unwrap();
    for e in lattice.edges() {
        let p = &set.primitives[e.primitive as usize];
        let linear: f64 = p
            .poses
            .windows(2)
            .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
            .sum();
        let turns = if p.start.heading == p.end.heading {
            0.0
        } else {
            1.0
        };
        let expected = (1000.0 * (linear / 0.5).max(2.0 * turns)).ceil();
        assert_eq!(e.cost, expected, "primitive {}", e.primitive);
        assert_eq!(e.cost.fract(), 0.0);
    }
    // Straight (1,0) at 0.5 m/s: 2 s → 2000.
    let straight = lattice
        .edges()
        .iter()
        .find(|e| set.primitives[e.primitive as usize].start.heading == 0 && e.dx == 1 && e.dy == 0)
        .unwrap();
    assert_eq!(straight.cost, 2000.0);
    // Multipliers.
    let mut costs = CostModel::sbpl(0.5, 2.0);
    if let Some(s) = costs.sbpl.as_mut() {
        s.multipliers = vec![3; set.primitives.len()];
    }
    let tripled = LatticeGraph::new(&set, &costs).unwrap();
    for (a, b) in lattice.edges().iter().zip(tripled.edges()) {
        assert_eq!(b.cost, 3.0 * a.cost);
    }
    // A* in SBPL units is still optimal against brute force in the same units.
    let mut sbpl_set = set.clone();
    for e in lattice.edges() {
        sbpl_set.primitives[e.primitive as usize].cost = e.cost;
    }
    let mut rng = Rng(555);
    for _ in 0..20 {
        let map = random_map(&mut rng, 14, 14, 0.05);
        let s = free_state(&mut rng, &map, 8);
        let g = free_state(&mut rng, &map, 8);
        let truth = brute_force(&sbpl_set, &map, s, g);
        let r = LatticeSearch::new(&lattice, &map).unwrap().plan(
            &query(&set, s, g),
            &cfg(SearchMode::AStar),
            &mut HeuristicCache::default(),
        );
        match (truth, r) {
            (Some(opt), Ok(p)) => assert!((p.cost - opt).abs() < TOL),
            (None, Err(e)) => assert!(is_unplannable(&e)),
            (t, r) => panic!("{t:?} {r:?}"),
        }
    }
}

#[test]
fn goal_tolerance_is_consistent_with_the_goal_test() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let mut rng = Rng(8080);
    let mut checked = 0;
    for _ in 0..30 {
        let map = random_map(&mut rng, 18, 18, 0.06);
        let s = free_state(&mut rng, &map, 8);
        let g = free_state(&mut rng, &map, 8);
        let tol = 2.5;
        let goal = GoalQuery {
            pose: pose(&set, g[0], g[1], g[2]),
            position_tolerance_m: tol,
            heading_tolerance_rad: 0.8, // ±45° and a bit: three headings
        };
        let w = map.width();
        let mut goals = Vec::new();
        for r in 0..map.height() {
            for c in 0..w {
                if f64::from((c - g[0]).pow(2) + (r - g[1]).pow(2)) <= tol * tol {
                    for dh in [-1, 0, 1] {
                        goals.push((r * w + c) as usize * 8 + (g[2] + dh).rem_euclid(8) as usize);
                    }
                }
            }
        }
        let truth = cost_to_go(&set, &map, &goals);
        let opt = truth[(s[1] * w + s[0]) as usize * 8 + s[2] as usize];
        let planner = LatticeSearch::new(&lattice, &map).unwrap();
        let q = Query {
            start: pose(&set, s[0], s[1], s[2]),
            goal,
        };
        match planner.plan(&q, &cfg(SearchMode::AStar), &mut HeuristicCache::default()) {
            Ok(p) => {
                assert!((p.cost - opt).abs() < TOL, "{} vs {opt}", p.cost);
                let end = p.goal;
                assert!(f64::from((end.col - g[0]).pow(2) + (end.row - g[1]).pow(2)) <= tol * tol);
                assert!(
                    (i32::from(end.heading) - g[2]).rem_euclid(8) <= 1
                        || (g[2] - i32::from(end.heading)).rem_euclid(8) <= 1
                );
                checked += 1;
            }
            // A start that cannot move is reported even if it already lies in the goal region.
            Err(e @ SearchError::StartInCollision { .. }) => {
                assert!(opt.is_infinite() || opt == 0.0, "{e:?} opt {opt}")
            }
            Err(e) => assert!(opt.is_infinite() && is_unplannable(&e), "{e:?} opt {opt}"),
        }
    }
    assert!(checked > 10);
}

#[test]
fn snapping_reports_offsets_and_samples_are_continuous() {
    let set = set8();
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let map = GridObstacles::empty(30, 30, 1.0);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let q = Query {
        start: PoseQuery::new(3.2, 4.9, 0.1, 0.8),
        goal: GoalQuery::exact(PoseQuery::new(20.4, 17.6, 1.5, 1.0)),
    };
    let plan = planner
        .plan(&q, &cfg(SearchMode::AStar), &mut HeuristicCache::default())
        .unwrap();
    assert_eq!(
        (plan.start.col, plan.start.row, plan.start.heading),
        (3, 5, 0)
    );
    assert!((plan.start_snap.dx_m - (-0.2)).abs() < 1e-12);
    assert!((plan.start_snap.dy_m - 0.1).abs() < 1e-12);
    assert!((plan.start_snap.dheading_rad - (-0.1)).abs() < 1e-12);
    assert!((plan.start_snap.dspeed_m_s - 0.2).abs() < 1e-12);
    assert_eq!(
        (plan.goal.col, plan.goal.row, plan.goal.heading),
        (20, 18, 2)
    );
    assert!((plan.goal_snap.dheading_rad - (std::f64::consts::FRAC_PI_2 - 1.5)).abs() < 1e-12);
    let samples = plan.samples(&set);
    assert!(samples.len() > plan.edges.len());
    for w in samples.windows(2) {
        let d = (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
        assert!(d <= 0.25 + 1e-9, "gap {d}");
        assert!(w[1].t_s >= w[0].t_s);
    }
    let last = samples.last().unwrap();
    assert!((last.x_m - 20.0).abs() < 1e-9 && (last.y_m - 18.0).abs() < 1e-9);
    assert!(
        (last.t_s - plan.cost).abs() < 1e-9,
        "time cost: the clock ends at the cost"
    );
    assert!(plan.bytes_per_state() > 24.0 && plan.bytes_per_state() < 200.0);
}

#[test]
fn penalties_raise_cost_and_keep_paths_valid() {
    let set = set8();
    let mut rng = Rng(1);
    let map = random_map(&mut rng, 24, 24, 0.1);
    let s = free_state(&mut rng, &map, 8);
    let g = free_state(&mut rng, &map, 8);
    let plain = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let costs = CostModel {
        curvature_weight: 0.5,
        proximity_weight: 1.0,
        proximity_distance_m: 3.0,
        ..CostModel::default()
    };
    let penal = LatticeGraph::new(&set, &costs).unwrap();
    let c = cfg(SearchMode::AStar);
    let a = LatticeSearch::new(&plain, &map).unwrap().plan(
        &query(&set, s, g),
        &c,
        &mut HeuristicCache::default(),
    );
    let b = LatticeSearch::new(&penal, &map).unwrap().plan(
        &query(&set, s, g),
        &c,
        &mut HeuristicCache::default(),
    );
    if let (Ok(a), Ok(b)) = (a, b) {
        assert!(b.cost >= a.cost - TOL);
        for e in &b.edges {
            let p = &set.primitives[e.primitive as usize];
            for &[dx, dy] in &p.swath {
                assert!(!map.occupied(e.state.col + dx, e.state.row + dy));
            }
        }
    }
    assert!(matches!(
        LatticeGraph::new(
            &set,
            &CostModel {
                reverse_weight: -1.0,
                ..CostModel::default()
            }
        ),
        Err(SearchError::InvalidInput { .. })
    ));
}
