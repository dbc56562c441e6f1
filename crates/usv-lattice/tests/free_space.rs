//! The free-space cost-to-go table: its symmetry reduction against the unreduced table, its
//! serialisation, and A* with it against A* without it and a brute-force Dijkstra.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

use usv_lattice::format::{read_usvp, write_usvp};
use usv_lattice::generate::generate;
use usv_lattice::lattice::LatticeSpec;
use usv_lattice::map::scenes::SplitMix64;
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::synthetic::{synthetic_set, synthetic_set_with_swath};
use usv_lattice::search::{
    CostModel, FreeSpaceTable, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph,
    LatticeSearch, Obstacles, PoseQuery, Query, SearchConfig, SearchError, TableError,
};

/// The scenes' seeded generator, with a bounded draw.
struct Rng(SplitMix64);
impl Rng {
    fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }
    fn below(&mut self, n: u64) -> u64 {
        self.0.next_u64() % n
    }
}

/// Every lookup of `a` and `b` over the window (and one cell past it, and off the lattice
/// points), compared by `same`.
fn compare_all(
    a: &FreeSpaceTable,
    b: &FreeSpaceTable,
    n_local: usize,
    same: impl Fn(f64, f64) -> bool,
) -> usize {
    let (r, m) = (a.radius(), a.cells_per_lattice_cell());
    let mut n = 0;
    for goal in 0..n_local as u16 {
        for from in 0..n_local as u16 {
            for dy in -(r + 1) * m..=(r + 1) * m {
                for dx in -(r + 1) * m..=(r + 1) * m {
                    let (x, y) = (a.lookup(dx, dy, from, goal), b.lookup(dx, dy, from, goal));
                    let inside =
                        dx % m == 0 && dy % m == 0 && (dx / m).abs() <= r && (dy / m).abs() <= r;
                    assert_eq!(x.is_some(), inside, "({dx}, {dy}) {from} → {goal}");
                    assert_eq!(y.is_some(), inside, "({dx}, {dy}) {from} → {goal}");
                    if let (Some(x), Some(y)) = (x, y) {
                        assert!(same(x, y), "({dx}, {dy}) {from} → {goal}: {x} vs {y}");
                        n += 1;
                    }
                }
            }
        }
    }
    n
}

#[test]
fn the_reduced_table_equals_the_unreduced_one_everywhere() {
    // (set, map cells per lattice cell, stored goal states expected)
    let cases: Vec<(PrimitiveSet, f64, usize)> = vec![
        (synthetic_set("uniform8", 1.0, 1.0, 0.3, false), 1.0, 2),
        (synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true), 1.0, 3),
        (
            synthetic_set_with_swath("nonuniform16", 1.0, 0.5, 1.0, 0.3, true),
            0.5,
            3,
        ),
    ];
    for (set, swath_m, stored) in cases {
        let lattice =
            LatticeGraph::with_swath_resolution(&set, &CostModel::default(), swath_m).unwrap();
        let reduced = FreeSpaceTable::compute(&lattice, 5);
        let full = FreeSpaceTable::compute_unreduced(&lattice, 5);
        assert_eq!(reduced.symmetry_count(), 8, "{}", set.spec.name);
        assert_eq!(reduced.stored_goal_states(), stored);
        assert_eq!(full.stored_goal_states(), lattice.local_count());
        assert!(reduced.size_bytes() * lattice.local_count() == full.size_bytes() * stored);
        let n = compare_all(&reduced, &full, lattice.local_count(), |x, y| x == y);
        assert!(n > 1000);
        reduced.check(&lattice).unwrap();
        full.check(&lattice).unwrap();
    }
}

#[test]
fn an_asymmetric_set_keeps_only_its_symmetries() {
    // Without one turn of heading 1 = (2, 1), which no grid symmetry but the identity fixes,
    // the set has no symmetry left.
    let mut set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let k = set
        .primitives
        .iter()
        .position(|p| p.start.heading == 1 && p.end.heading == 2)
        .unwrap();
    set.primitives.remove(k);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let reduced = FreeSpaceTable::compute(&lattice, 4);
    assert_eq!(reduced.symmetry_count(), 1);
    assert_eq!(reduced.stored_goal_states(), lattice.local_count());
    let full = FreeSpaceTable::compute_unreduced(&lattice, 4);
    compare_all(&reduced, &full, lattice.local_count(), |x, y| x == y);
    // Without the left turns of the axis headings, the rotations remain, not the mirrors.
    let mut set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
    set.primitives.retain(|p| {
        let left = (p.end.heading + 8 - p.start.heading) % 8 == 1;
        !(left && p.start.heading % 2 == 0)
    });
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let reduced = FreeSpaceTable::compute(&lattice, 4);
    let full = FreeSpaceTable::compute_unreduced(&lattice, 4);
    assert_eq!(reduced.symmetry_count(), 4);
    assert_eq!(reduced.stored_goal_states(), 2);
    compare_all(&reduced, &full, lattice.local_count(), |x, y| x == y);
}

fn small_spec() -> LatticeSpec {
    LatticeSpec::from_toml_str(
        r#"
name = "small"
resolution_m = 1.0
headings = "uniform8"
heading_changes = [-2, -1, 0, 1, 2]

[[speeds]]
speed_m_s = 0.0
turn_rate_rad_s = 0.5
curvatures_1_m = [0.0]
max_accel_m_s2 = 0.5

[[speeds]]
speed_m_s = 1.0
curvatures_1_m = [0.0]
max_curvature_1_m = 0.4
max_accel_m_s2 = 0.5

[generation]
max_ring = 6

[heuristic]
free_space_radius_cells = 6

[footprint]
polygon_m = [[0.4, 0.0], [0.2, 0.2], [-0.4, 0.2], [-0.4, -0.2], [0.2, -0.2]]
"#,
    )
    .unwrap()
}

#[test]
fn generation_stores_a_table_that_survives_the_file_and_bounds_the_unreduced_one() {
    let set = generate(&small_spec(), &|_, _| {}).unwrap().set;
    let table = set.free_space.clone().expect("the spec asks for a table");
    let lattice = LatticeGraph::with_swath_resolution(
        &set,
        &CostModel::default(),
        set.spec.swath_cell_size_m(),
    )
    .unwrap();
    table.check(&lattice).unwrap();
    assert_eq!(table.radius(), 6);
    assert!(table.stored_goal_states() < lattice.local_count());
    // Images of a primitive may cost a few ulps apart: the reduced table prices each edge
    // at its orbit's least cost, so it may sit a hair below the unreduced one, never above.
    let full = FreeSpaceTable::compute_unreduced(&lattice, 6);
    // (Both are in steps of cap / 65535, here 20 s / 65535.)
    compare_all(&table, &full, lattice.local_count(), |x, y| {
        x <= y && x >= y * (1.0 - 1e-6) - 1e-3
    });
    // Through the file, byte-identically.
    let mut bytes = Vec::new();
    write_usvp(&set, &mut bytes).unwrap();
    let back = read_usvp(&bytes).unwrap();
    assert_eq!(back, set);
    let mut again = Vec::new();
    write_usvp(&back, &mut again).unwrap();
    assert_eq!(bytes, again);
    // No table asked for: none made.
    let mut spec = small_spec();
    spec.heuristic.free_space_radius_cells = Some(0);
    assert!(
        generate(&spec, &|_, _| {})
            .unwrap()
            .set
            .free_space
            .is_none()
    );
}

#[test]
fn a_table_is_refused_by_another_lattice_and_damage_is_caught() {
    let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::new(&set, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 3);
    let bytes = table.to_bytes();
    assert_eq!(FreeSpaceTable::from_bytes(&bytes, &lattice).unwrap(), table);
    // Another cost model, another spacing: refused.
    let sbpl = LatticeGraph::new(&set, &CostModel::sbpl(1.0, 1.0)).unwrap();
    assert!(matches!(
        table.check(&sbpl),
        Err(TableError::FingerprintMismatch { .. })
    ));
    let curvy = LatticeGraph::new(
        &set,
        &CostModel {
            curvature_weight: 1.0,
            ..CostModel::default()
        },
    )
    .unwrap();
    assert!(table.check(&curvy).is_err());
    let empty = GridObstacles::empty(8, 8, 1.0);
    let planner = LatticeSearch::new(&sbpl, &empty).unwrap();
    assert!(planner.with_table(&table).is_err());
    // A permutation byte changed (checksum fixed up): the symmetry data no longer agree.
    let fix = |mut b: Vec<u8>| {
        let n = b.len() - 8;
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for &x in &b[..n] {
            h ^= u64::from(x);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        b[n..].copy_from_slice(&h.to_le_bytes());
        b
    };
    let n = lattice.local_count();
    // The second used symmetry's first entry (after the identity's n entries).
    let at = 48 + 2 * n;
    let mut bad = bytes.clone();
    bad[at] ^= 1;
    assert!(FreeSpaceTable::parse(&fix(bad)).is_err());
    let mut bad = bytes.clone();
    bad[44] = 0; // the identity bit cleared
    assert!(matches!(
        FreeSpaceTable::parse(&fix(bad)),
        Err(TableError::Invalid(_))
    ));
    let mut bad = bytes.clone();
    bad[8] = 1; // version 1
    assert_eq!(
        FreeSpaceTable::parse(&fix(bad)),
        Err(TableError::Version(1))
    );
    for k in 0..bytes.len().min(400) {
        assert!(FreeSpaceTable::parse(&bytes[..k]).is_err());
        let mut b = bytes.clone();
        b[k] ^= 0x40;
        assert!(FreeSpaceTable::parse(&b).is_err(), "byte {k}");
    }
}

/// Optimal cost over the explicit lattice (lattice points every `m` map cells), by
/// Dijkstra from the start over the set's primitives with their swaths.
fn brute_force(
    set: &PrimitiveSet,
    m: i32,
    map: &GridObstacles,
    s: [i32; 3],
    g: [i32; 3],
) -> Option<f64> {
    brute_force_to(set, m, map, s, |u| u == g)
}

/// As [`brute_force`], to the cheapest state that `is_goal` accepts.
fn brute_force_to(
    set: &PrimitiveSet,
    m: i32,
    map: &GridObstacles,
    s: [i32; 3],
    is_goal: impl Fn([i32; 3]) -> bool,
) -> Option<f64> {
    let mut dist: HashMap<[i32; 3], f64> = HashMap::new();
    let mut heap = BinaryHeap::new();
    dist.insert(s, 0.0);
    heap.push(Reverse((0.0f64.to_bits(), s)));
    while let Some(Reverse((d, u))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[&u] {
            continue;
        }
        if is_goal(u) {
            return Some(d);
        }
        for p in set
            .primitives
            .iter()
            .filter(|p| i32::from(p.start.heading) == u[2])
        {
            let v = [
                u[0] + m * p.end.dx_cells,
                u[1] + m * p.end.dy_cells,
                i32::from(p.end.heading),
            ];
            if !map.in_map(v[0], v[1])
                || p.swath
                    .iter()
                    .any(|&[dx, dy]| map.occupied(u[0] + dx, u[1] + dy))
            {
                continue;
            }
            let nd = d + p.cost;
            if dist.get(&v).is_none_or(|&x| nd < x) {
                dist.insert(v, nd);
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    None
}

#[test]
fn astar_with_the_table_is_optimal_and_expands_no_more() {
    let mut rng = Rng::new(0x0007_ab1e_5eed_0004);
    let (mut solved, mut fewer, mut worst) = (0, 0, 0.0f64);
    let (mut with_total, mut without_total) = (0u64, 0u64);
    for (set, m) in [
        (synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true), 1),
        (synthetic_set("uniform8", 1.0, 1.0, 0.3, false), 1),
        (
            synthetic_set_with_swath("nonuniform16", 1.0, 0.5, 1.0, 0.3, true),
            2,
        ),
    ] {
        let res = set.spec.resolution_m / f64::from(m);
        let lattice =
            LatticeGraph::with_swath_resolution(&set, &CostModel::default(), res).unwrap();
        let table = FreeSpaceTable::compute(&lattice, 6);
        let hs = set.spec.heading_set().unwrap();
        let nh = hs.len() as u64;
        for case in 0..60 {
            let (w, h) = (20 + rng.below(10) as i32, 20 + rng.below(10) as i32);
            let (w, h) = (w * m, h * m);
            let density = [0.0, 0.02, 0.05, 0.08][case % 4];
            let occ = (0..w * h)
                .map(|_| rng.below(1000) < (density * 1000.0) as u64)
                .collect();
            let map = GridObstacles::new(w, h, res, occ);
            let mut state = || {
                [
                    m * rng.below((w / m) as u64) as i32,
                    m * rng.below((h / m) as u64) as i32,
                    rng.below(nh) as i32,
                ]
            };
            let (s, g) = (state(), state());
            let pose = |c: [i32; 3]| {
                PoseQuery::new(
                    f64::from(c[0]) * res,
                    f64::from(c[1]) * res,
                    hs.angle_rad(c[2] as usize),
                    1.0,
                )
            };
            let query = Query {
                start: pose(s),
                goal: GoalQuery::exact(pose(g)),
            };
            let truth = brute_force(&set, m, &map, s, g);
            let without = LatticeSearch::new(&lattice, &map).unwrap().plan(
                &query,
                &SearchConfig::default(),
                &mut HeuristicCache::default(),
            );
            let with = LatticeSearch::new(&lattice, &map)
                .unwrap()
                .with_table(&table)
                .unwrap()
                .plan(
                    &query,
                    &SearchConfig::default(),
                    &mut HeuristicCache::default(),
                );
            match (truth, without, with) {
                (Some(opt), Ok(a), Ok(b)) => {
                    assert!(
                        (a.cost - opt).abs() < 1e-9,
                        "case {case}: {} vs {opt}",
                        a.cost
                    );
                    assert!(
                        (b.cost - opt).abs() < 1e-9,
                        "case {case}: {} vs {opt}",
                        b.cost
                    );
                    // Per query the table can cost a few expansions: it is not consistent
                    // at its window's edge (beyond it only the 2D bound is left), so A*
                    // may re-open states. Bounded here; in total it must save.
                    assert!(
                        b.expansions as f64 <= 1.05 * a.expansions as f64 + 16.0,
                        "case {case} ({s:?} → {g:?}): {} expansions with the table, {} without",
                        b.expansions,
                        a.expansions
                    );
                    worst = worst.max(b.expansions as f64 / a.expansions.max(1) as f64);
                    fewer += usize::from(b.expansions < a.expansions);
                    with_total += b.expansions;
                    without_total += a.expansions;
                    solved += 1;
                }
                (None, Err(a), Err(b)) => {
                    let unplannable = |e: &SearchError| {
                        matches!(
                            e,
                            SearchError::NoPath { .. }
                                | SearchError::StartInCollision { .. }
                                | SearchError::GoalInCollision { .. }
                        )
                    };
                    assert!(unplannable(&a) && unplannable(&b), "{a:?} / {b:?}");
                }
                (t, a, b) => panic!(
                    "case {case}: brute force {t:?}, without {:?}, with {:?}",
                    a.map(|p| p.cost),
                    b.map(|p| p.cost)
                ),
            }
        }
    }
    println!(
        "{solved} solved, {fewer} with fewer expansions, worst ratio {worst:.3}, total {with_total} vs {without_total}"
    );
    assert!(solved >= 30, "{solved}");
    assert!(fewer > solved / 2, "{fewer} of {solved}");
    assert!(with_total < without_total);
}

#[test]
fn astar_with_the_table_is_optimal_into_a_goal_region() {
    // A goal point between lattice points with a tolerance: several goal cells, the table
    // looked up from each (the minimum bounds them all).
    let mut rng = Rng::new(0x0007_ab1e_5eed_0005);
    let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::with_swath_resolution(&set, &CostModel::default(), 1.0).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 6);
    let hs = set.spec.heading_set().unwrap();
    let (mut solved, mut with_total, mut without_total) = (0, 0u64, 0u64);
    for case in 0..300 {
        let (w, h) = (20 + rng.below(10) as i32, 20 + rng.below(10) as i32);
        let density = [0.0, 0.03, 0.06][case % 3];
        let occ = (0..w * h)
            .map(|_| rng.below(1000) < (density * 1000.0) as u64)
            .collect();
        let map = GridObstacles::new(w, h, 1.0, occ);
        let s = [
            rng.below(w as u64) as i32,
            rng.below(h as u64) as i32,
            rng.below(hs.len() as u64) as i32,
        ];
        // Between cells, and inside the map once snapped.
        let point = [
            rng.below(w as u64 - 1) as f64 + 0.5,
            rng.below(h as u64 - 1) as f64 + 0.5,
        ];
        let heading = rng.below(hs.len() as u64) as i32;
        let tolerance = [0.75, 1.2, 2.0][case % 3];
        let query = Query {
            start: PoseQuery::new(
                f64::from(s[0]),
                f64::from(s[1]),
                hs.angle_rad(s[2] as usize),
                1.0,
            ),
            goal: GoalQuery {
                pose: PoseQuery::new(point[0], point[1], hs.angle_rad(heading as usize), 1.0),
                position_tolerance_m: tolerance,
                heading_tolerance_rad: 0.0,
            },
        };
        let plan = |with_table: bool| {
            let planner = LatticeSearch::new(&lattice, &map).unwrap();
            let planner = if with_table {
                planner.with_table(&table).unwrap()
            } else {
                planner
            };
            planner.plan(
                &query,
                &SearchConfig::default(),
                &mut HeuristicCache::default(),
            )
        };
        let (without, with) = (plan(false), plan(true));
        // The planner's goal region: the snapped cell, and every cell within the tolerance.
        let snapped = [point[0].round() as i32, point[1].round() as i32];
        let in_region = |u: [i32; 3]| {
            u[2] == heading
                && ([u[0], u[1]] == snapped
                    || (f64::from(u[0]) - point[0]).hypot(f64::from(u[1]) - point[1]) <= tolerance)
        };
        let truth = brute_force_to(&set, 1, &map, s, in_region);
        let (Ok(a), Ok(b), Some(truth)) = (&without, &with, truth) else {
            // Both searches fail alike: no path (the brute force agrees), or a start or
            // snapped goal cell in collision (refused before searching; the brute force
            // does not model that check).
            let kind = |r: &Result<_, SearchError>| match r {
                Err(SearchError::NoPath { .. }) => "no path",
                Err(SearchError::StartInCollision { .. } | SearchError::GoalInCollision { .. }) => {
                    "collision"
                }
                _ => "other",
            };
            let (k, k2) = (kind(&without), kind(&with));
            assert!(
                k == k2 && (k == "collision" || (k == "no path" && truth.is_none())),
                "case {case}: brute force {truth:?}, without {:?}, with {:?}",
                without.map(|p| p.cost),
                with.map(|p| p.cost)
            );
            continue;
        };
        assert!(
            (a.cost - truth).abs() < 1e-9,
            "case {case}: {} vs {truth}",
            a.cost
        );
        assert!(
            (b.cost - truth).abs() < 1e-9,
            "case {case}: {} vs {truth}",
            b.cost
        );
        with_total += b.expansions;
        without_total += a.expansions;
        solved += 1;
    }
    println!("{solved} solved, expansions {with_total} with the table vs {without_total}");
    assert!(solved >= 20, "{solved}");
    assert!(
        with_total < without_total,
        "{with_total} vs {without_total}"
    );
}

#[test]
fn sets_share_their_table() {
    let set = generate(&small_spec(), &|_, _| {}).unwrap().set;
    let copy = set.clone();
    assert!(Arc::ptr_eq(
        set.free_space.as_ref().unwrap(),
        copy.free_space.as_ref().unwrap()
    ));
}
