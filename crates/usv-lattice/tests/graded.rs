//! Graded cell costs: A* on graded maps against a brute-force Dijkstra whose edge costs are
//! recomputed here from the rules (time mode linear and quadratic, SBPL's `cost × (max cell
//! cost + 1)`), binary maps unchanged, and the map-level cost semantics (Nav2's static layer
//! and inflation layer, cost images).

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::Path;

use usv_lattice::map::scenes::SplitMix64;
use usv_lattice::map::{
    Interpretation, LoadOptions, MapMode, Occupancy, OccupancyMap, Origin, cost_of_ros_value,
    inflation_cost,
};
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::synthetic::synthetic_set;
use usv_lattice::search::{
    CellCostRule, CellCostShape, CostModel, FreeSpaceTable, GoalQuery, GridObstacles,
    HeuristicCache, LatticeGraph, LatticeSearch, MapObstacles, Obstacles, PoseQuery, Query,
    Relaxation, SearchConfig, SearchError, SearchMode,
};

struct Rng(SplitMix64);
impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0.next_u64() % n
    }
}

/// Random costs: blobs of graded cells (some up to 252), scattered lethal cells, free rest.
fn graded_costs(rng: &mut Rng, w: i32, h: i32, lethal: u64) -> Vec<u8> {
    let mut c = vec![0u8; (w * h) as usize];
    for _ in 0..6 {
        let (cx, cy, r) = (
            rng.below(w as u64) as i32,
            rng.below(h as u64) as i32,
            1 + rng.below(4) as i32,
        );
        let level = 1 + rng.below(252) as u8;
        for y in (cy - r).max(0)..(cy + r + 1).min(h) {
            for x in (cx - r).max(0)..(cx + r + 1).min(w) {
                let i = (y * w + x) as usize;
                c[i] = c[i].max(level);
            }
        }
    }
    for v in &mut c {
        if rng.below(100) < lethal {
            *v = [253, 254, 255][rng.below(3) as usize];
        }
    }
    c
}

/// The multiplier of a cell cost under each rule, written out from the documented formulas.
#[derive(Clone, Copy, Debug)]
enum Rule {
    Linear(f64),
    Quadratic(f64),
    Sbpl,
}

fn multiplier(rule: Rule, c: u8) -> f64 {
    let x = f64::from(c) / 252.0;
    match rule {
        _ if c == 0 && !matches!(rule, Rule::Sbpl) => 1.0,
        Rule::Linear(w) => 1.0 + w * x,
        Rule::Quadratic(w) => 1.0 + w * x * x,
        Rule::Sbpl => f64::from(c) + 1.0,
    }
}

fn model(rule: Rule) -> CostModel {
    match rule {
        Rule::Linear(weight) | Rule::Quadratic(weight) => CostModel {
            cell_cost: CellCostRule {
                weight,
                shape: if matches!(rule, Rule::Linear(_)) {
                    CellCostShape::Linear
                } else {
                    CellCostShape::Quadratic
                },
            },
            ..CostModel::default()
        },
        Rule::Sbpl => CostModel::sbpl(0.5, 2.0),
    }
}

/// Brute force over the explicit lattice: each edge costs its base cost (from the lattice,
/// whose SBPL pricing the search tests check on their own) times the multiplier of the
/// highest cell cost under its swath; cells above 252 block.
fn brute_force(
    set: &PrimitiveSet,
    lattice: &LatticeGraph,
    costs: &[u8],
    (w, h): (i32, i32),
    rule: Rule,
    s: [i32; 3],
    g: [i32; 3],
) -> Option<f64> {
    let nh = set.spec.heading_set().unwrap().len();
    let n = (w * h) as usize * nh;
    let mut adj = vec![Vec::new(); n];
    let cell = |x: i32, y: i32| -> Option<u8> {
        (x >= 0 && y >= 0 && x < w && y < h).then(|| costs[(y * w + x) as usize])
    };
    for row in 0..h {
        for col in 0..w {
            for e in lattice.edges() {
                let p = &set.primitives[e.primitive as usize];
                let mut max = 0u8;
                let mut ok = cell(col + p.end.dx_cells, row + p.end.dy_cells).is_some();
                for &[dx, dy] in &p.swath {
                    match cell(col + dx, row + dy) {
                        Some(c) if c <= 252 => max = max.max(c),
                        _ => ok = false,
                    }
                }
                if !ok {
                    continue;
                }
                let from = (row * w + col) as usize * nh + p.start.heading as usize;
                let to = ((row + p.end.dy_cells) * w + col + p.end.dx_cells) as usize * nh
                    + p.end.heading as usize;
                adj[from].push((to, e.cost * multiplier(rule, max)));
            }
        }
    }
    let mut dist = vec![f64::INFINITY; n];
    let src = (s[1] * w + s[0]) as usize * nh + s[2] as usize;
    dist[src] = 0.0;
    let mut heap = BinaryHeap::from([Reverse((0.0f64.to_bits(), src))]);
    while let Some(Reverse((d, u))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[u] {
            continue;
        }
        for &(v, c) in &adj[u] {
            if d + c < dist[v] {
                dist[v] = d + c;
                heap.push(Reverse(((d + c).to_bits(), v)));
            }
        }
    }
    let goal = (g[1] * w + g[0]) as usize * nh + g[2] as usize;
    dist[goal].is_finite().then_some(dist[goal])
}

fn query(set: &PrimitiveSet, s: [i32; 3], g: [i32; 3]) -> Query {
    let hs = set.spec.heading_set().unwrap();
    let p = |c: [i32; 3]| {
        PoseQuery::new(
            f64::from(c[0]),
            f64::from(c[1]),
            hs.angle_rad(c[2] as usize),
            1.0,
        )
    };
    Query {
        start: p(s),
        goal: GoalQuery::exact(p(g)),
    }
}

fn free_state(rng: &mut Rng, costs: &[u8], w: i32, h: i32) -> [i32; 3] {
    loop {
        let (c, r) = (rng.below(w as u64) as i32, rng.below(h as u64) as i32);
        if costs[(r * w + c) as usize] <= 252 {
            return [c, r, rng.below(8) as i32];
        }
    }
}

fn unplannable(e: &SearchError) -> bool {
    matches!(
        e,
        SearchError::NoPath { .. }
            | SearchError::StartInCollision { .. }
            | SearchError::GoalInCollision { .. }
    )
}

#[test]
fn astar_is_optimal_on_graded_maps_under_every_rule() {
    let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    let mut rng = Rng(SplitMix64::new(0x6ead_ed00));
    let (mut solved, mut graded_paths) = (0, 0);
    for rule in [
        Rule::Linear(2.0),
        Rule::Linear(50.0),
        Rule::Quadratic(3.0),
        Rule::Sbpl,
    ] {
        let lattice = LatticeGraph::new(&set, &model(rule)).unwrap();
        let table = FreeSpaceTable::compute(&lattice, 6);
        for case in 0..30 {
            let (w, h) = (14 + rng.below(8) as i32, 14 + rng.below(8) as i32);
            let costs = graded_costs(&mut rng, w, h, [0, 3, 6][case % 3]);
            let grid = GridObstacles::with_costs(w, h, 1.0, costs.clone());
            let s = free_state(&mut rng, &costs, w, h);
            let g = free_state(&mut rng, &costs, w, h);
            let truth = brute_force(&set, &lattice, &costs, (w, h), rule, s, g);
            let binary: Vec<bool> = costs.iter().map(|&c| c > 252).collect();
            let flat = brute_force(
                &set,
                &lattice,
                &binary
                    .iter()
                    .map(|&b| if b { 254 } else { 0 })
                    .collect::<Vec<_>>(),
                (w, h),
                rule,
                s,
                g,
            );
            for (relaxation, with_table) in [
                (Relaxation::Displacements, false),
                (Relaxation::Displacements, true),
                (Relaxation::Grid16, true),
            ] {
                let l = lattice.clone().with_relaxation(relaxation).unwrap();
                let mut planner = LatticeSearch::new(&l, &grid).unwrap();
                if with_table {
                    planner = planner.with_table(&table).unwrap();
                }
                let cfg = SearchConfig {
                    mode: SearchMode::AStar,
                    ..SearchConfig::default()
                };
                let r = planner.plan(&query(&set, s, g), &cfg, &mut HeuristicCache::default());
                match (truth, r) {
                    (Some(opt), Ok(p)) => {
                        assert!(
                            (p.cost - opt).abs() <= 1e-9 * opt.max(1.0),
                            "{rule:?} case {case} {relaxation:?} table {with_table}: A* {} vs brute force {opt}",
                            p.cost
                        );
                        solved += 1;
                        if flat.is_some_and(|f| opt > f + 1e-9) {
                            graded_paths += 1;
                        }
                    }
                    (None, Err(e)) => assert!(unplannable(&e), "{e:?}"),
                    (t, r) => panic!("{rule:?} case {case}: brute force {t:?}, search {r:?}"),
                }
            }
        }
    }
    // The costs mattered: many optimal paths cost more than on the same map made binary.
    assert!(
        solved > 200 && graded_paths > 100,
        "{solved} solved, {graded_paths} graded"
    );
}

#[test]
fn weighted_astar_stays_within_epsilon_on_graded_maps() {
    let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    let lattice = LatticeGraph::new(&set, &model(Rule::Linear(4.0))).unwrap();
    let mut rng = Rng(SplitMix64::new(77));
    for _ in 0..30 {
        let costs = graded_costs(&mut rng, 18, 18, 3);
        let grid = GridObstacles::with_costs(18, 18, 1.0, costs.clone());
        let (s, g) = (
            free_state(&mut rng, &costs, 18, 18),
            free_state(&mut rng, &costs, 18, 18),
        );
        let Some(opt) = brute_force(&set, &lattice, &costs, (18, 18), Rule::Linear(4.0), s, g)
        else {
            continue;
        };
        let cfg = SearchConfig {
            mode: SearchMode::Weighted { epsilon: 2.5 },
            ..SearchConfig::default()
        };
        let p = LatticeSearch::new(&lattice, &grid)
            .unwrap()
            .plan(&query(&set, s, g), &cfg, &mut HeuristicCache::default())
            .unwrap();
        assert!(
            p.cost >= opt - 1e-9 && p.cost <= 2.5 * opt + 1e-9,
            "{} vs {opt}",
            p.cost
        );
    }
}

#[test]
fn a_map_cost_layer_plans_as_the_grid_and_binary_maps_as_before() {
    let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let mut rng = Rng(SplitMix64::new(4242));
    let cfg = SearchConfig::default();
    for _ in 0..20 {
        let costs = graded_costs(&mut rng, 20, 16, 4);
        let grid = GridObstacles::with_costs(20, 16, 1.0, costs.clone());
        let map = OccupancyMap::from_costs(20, 16, 1.0, Origin::default(), costs.clone()).unwrap();
        assert!(map.is_graded());
        let obstacles = MapObstacles::new(map);
        assert!(obstacles.graded() && grid.graded());
        let (s, g) = (
            free_state(&mut rng, &costs, 20, 16),
            free_state(&mut rng, &costs, 20, 16),
        );
        let q = query(&set, s, g);
        let a = LatticeSearch::new(&lattice, &grid).unwrap().plan(
            &q,
            &cfg,
            &mut HeuristicCache::default(),
        );
        let b = LatticeSearch::new(&lattice, &obstacles).unwrap().plan(
            &q,
            &cfg,
            &mut HeuristicCache::default(),
        );
        match (a, b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a.cost, b.cost);
                assert_eq!(a.edges, b.edges);
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("{a:?} / {b:?}"),
        }
        // The same map without the graded cells: not graded, and the plan of the plain
        // occupancy map exactly (cost, edges, expansions).
        let binary: Vec<u8> = costs.iter().map(|&c| if c > 252 { c } else { 0 }).collect();
        let cells: Vec<Occupancy> = binary.iter().map(|&c| Occupancy::of_cost(c)).collect();
        let layered = OccupancyMap::from_costs(20, 16, 1.0, Origin::default(), binary).unwrap();
        assert!(!layered.is_graded());
        let plain = OccupancyMap::from_cells(20, 16, 1.0, Origin::default(), cells).unwrap();
        let (l, p) = (MapObstacles::new(layered), MapObstacles::new(plain));
        assert!(!l.graded());
        let a = LatticeSearch::new(&lattice, &l).unwrap().plan(
            &q,
            &cfg,
            &mut HeuristicCache::default(),
        );
        let b = LatticeSearch::new(&lattice, &p).unwrap().plan(
            &q,
            &cfg,
            &mut HeuristicCache::default(),
        );
        match (a, b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(
                    (a.cost, &a.edges, a.expansions),
                    (b.cost, &b.edges, b.expansions)
                );
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("{a:?} / {b:?}"),
        }
    }
}

#[test]
fn cell_costs_price_edges_exactly() {
    // One straight move east over a cell of cost 126: time mode 1 + 2·126/252 = 2 times the
    // time; SBPL's rule 127 times its cost.
    let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    let mut costs = vec![0u8; 12 * 5];
    costs[2 * 12 + 5] = 126;
    let grid = GridObstacles::with_costs(12, 5, 1.0, costs.clone());
    let q = query(&set, [4, 2, 0], [6, 2, 0]);
    for rule in [Rule::Linear(2.0), Rule::Quadratic(2.0), Rule::Sbpl] {
        let lattice = LatticeGraph::new(&set, &model(rule)).unwrap();
        let free = LatticeSearch::new(&lattice, &GridObstacles::empty(12, 5, 1.0))
            .unwrap()
            .plan(&q, &SearchConfig::default(), &mut HeuristicCache::default())
            .unwrap();
        let p = LatticeSearch::new(&lattice, &grid)
            .unwrap()
            .plan(&q, &SearchConfig::default(), &mut HeuristicCache::default())
            .unwrap();
        let truth =
            brute_force(&set, &lattice, &costs, (12, 5), rule, [4, 2, 0], [6, 2, 0]).unwrap();
        assert_eq!(p.cost, truth, "{rule:?}");
        assert!(p.cost > free.cost, "{rule:?}: {} vs {}", p.cost, free.cost);
    }
    assert_eq!(multiplier(Rule::Linear(2.0), 126), 2.0);
    assert_eq!(model(Rule::Linear(2.0)).cell_multiplier(126), 2.0);
    assert_eq!(model(Rule::Quadratic(2.0)).cell_multiplier(126), 1.5);
    assert_eq!(model(Rule::Sbpl).cell_multiplier(0), 1.0);
    assert_eq!(model(Rule::Sbpl).cell_multiplier(252), 253.0);
    for c in 0..=252u8 {
        for rule in [Rule::Linear(2.0), Rule::Quadratic(7.0), Rule::Sbpl] {
            assert_eq!(
                model(rule).cell_multiplier(c),
                multiplier(rule, c),
                "{rule:?} {c}"
            );
        }
    }
}

#[test]
fn ros_values_become_costs_as_nav2_static_layer() {
    // interpretValue with trinary_costmap false, lethal_threshold 100: v/100·254 truncated.
    assert_eq!(cost_of_ros_value(0), 0);
    assert_eq!(cost_of_ros_value(-1), 255);
    assert_eq!(cost_of_ros_value(100), 254);
    assert_eq!(cost_of_ros_value(101), 254);
    assert_eq!(cost_of_ros_value(-2), 254); // the byte 254
    assert_eq!(cost_of_ros_value(50), 127);
    assert_eq!(cost_of_ros_value(10), 25);
    assert_eq!(cost_of_ros_value(99), 251);
    for v in 0..100i8 {
        assert!(cost_of_ros_value(v) <= 252);
        assert_eq!(
            u32::from(cost_of_ros_value(v)),
            u32::from(v as u8) * 254 / 100
        );
    }
    // A scale-mode PGM: grey levels → map_server values → costs, classes from the costs.
    let pgm: Vec<u8> = [b"P5 4 1 255\n".as_slice(), &[0, 90, 128, 254]].concat();
    let interp = Interpretation {
        mode: MapMode::Scale,
        ..Interpretation::default()
    };
    let m = OccupancyMap::from_image_bytes(
        &pgm,
        Path::new("s.pgm"),
        1.0,
        Origin::default(),
        &interp,
        &LoadOptions::default(),
    )
    .unwrap();
    let ros: Vec<i8> = (0..4).map(|c| m.ros_value(c, 0).unwrap()).collect();
    let costs: Vec<u8> = (0..4).map(|c| m.cost(c, 0).unwrap()).collect();
    assert_eq!(
        costs,
        ros.iter()
            .map(|&v| cost_of_ros_value(v))
            .collect::<Vec<_>>()
    );
    assert_eq!(costs[0], 254);
    assert_eq!(costs[3], 0);
    assert!(costs[1] > costs[2] && costs[2] > 0 && costs[1] <= 252);
    assert_eq!(m.occupancy(1, 0), Some(Occupancy::Free));
    assert!(m.is_graded() && m.is_free(1, 0) && m.occupied(0, 0));
    // Trinary maps keep their classes and have no cost layer.
    let t = OccupancyMap::from_image_bytes(
        &pgm,
        Path::new("t.pgm"),
        1.0,
        Origin::default(),
        &Interpretation::default(),
        &LoadOptions::default(),
    )
    .unwrap();
    assert!(!t.has_cost_layer() && !t.is_graded());
    assert_eq!(t.costs(), vec![254, 255, 255, 0]);
}

#[test]
fn cost_inflation_is_nav2_decay() {
    assert_eq!(inflation_cost(0.0, 1.0, 3.0), 254);
    assert_eq!(inflation_cost(1.0, 1.0, 3.0), 253);
    assert_eq!(
        inflation_cost(2.0, 1.0, 3.0),
        (252.0 * (-3.0f64).exp()) as u8
    );
    let mut cells = vec![Occupancy::Free; 15 * 15];
    cells[7 * 15 + 7] = Occupancy::Occupied;
    let m = OccupancyMap::from_cells(15, 15, 0.5, Origin::default(), cells).unwrap();
    let inf = m.inflate_costs(1.0, 3.0, 2.0).unwrap();
    for row in 0..15 {
        for col in 0..15 {
            let d = 0.5 * f64::from((col - 7) * (col - 7) + (row - 7) * (row - 7)).sqrt();
            let expected = if d == 0.0 {
                254
            } else if d <= 1.0 {
                253
            } else if d <= 3.0 {
                (252.0 * (-2.0 * (d - 1.0)).exp()) as u8
            } else {
                0
            };
            assert_eq!(
                inf.cost(col, row),
                Some(expected),
                "({col}, {row}) at {d} m"
            );
            assert_eq!(inf.occupied(col, row), expected >= 253);
        }
    }
    assert!(inf.is_graded());
    assert!(m.inflate_costs(f64::NAN, 1.0, 1.0).is_err());
    assert!(m.inflate_costs(1.0, -1.0, 1.0).is_err());
}

#[test]
fn cost_layers_round_trip_through_ros_yaml_with_a_cost_image() {
    let dir = std::env::temp_dir().join(format!("usv-graded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng(SplitMix64::new(9));
    let costs = graded_costs(&mut rng, 13, 9, 5);
    let m = OccupancyMap::from_costs(13, 9, 0.5, Origin::new(2.0, -1.0), costs.clone()).unwrap();
    let yaml = dir.join("graded.yaml");
    m.save_ros_yaml(&yaml).unwrap();
    assert!(dir.join("graded.cost.png").exists());
    let back = OccupancyMap::load_ros_yaml(&yaml).unwrap();
    assert_eq!(back.costs(), costs);
    assert_eq!(back.cells(), m.cells());
    // A cost image of another size is refused, naming it.
    let small = OccupancyMap::from_costs(3, 3, 0.5, Origin::default(), vec![7; 9]).unwrap();
    small.save_ros_yaml(dir.join("small.yaml")).unwrap();
    let e = m
        .clone()
        .with_cost_image(dir.join("small.cost.png"), &LoadOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("small.cost.png"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
