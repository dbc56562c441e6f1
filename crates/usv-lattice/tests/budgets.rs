//! The search's budgets and its cancellation, as behaviour (never timing: a busy machine
//! must not fail a test; the latencies are measured by `cargo bench --bench budgets`).
//!
//! The phases are reached deterministically with a map that watches the search: it counts
//! the search's calls and, at a chosen call, raises the flag from another thread or lets the
//! clock run past the budget, so the test knows which phase the search was in.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Barrier, mpsc};
use std::time::Duration;

use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::synthetic::synthetic_set;
use usv_lattice::search::{
    Budget, CostModel, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph, LatticeSearch,
    Obstacles, PoseQuery, Query, Relaxation, SearchConfig, SearchError, SearchMode,
};

/// What the watching map does at its chosen call.
enum Act {
    Nothing,
    /// Asks another thread to raise the flag and waits until it has.
    RaiseFlag {
        ask: mpsc::Sender<()>,
        done: Arc<Barrier>,
    },
    /// Sleeps this long (past the time budget).
    Sleep(Duration),
}

/// A grid that counts `occupied` calls (the 2D heuristic's Dijkstra, with the grid
/// relaxation, makes nearly all of them) and `clearance_cells` calls (one per expansion).
struct Watched {
    grid: GridObstacles,
    occupied_calls: AtomicU64,
    clearance_calls: AtomicU64,
    /// Act on this `occupied` call (1-based; 0: never).
    on_occupied: u64,
    /// Act on this `clearance_cells` call (1-based; 0: never).
    on_clearance: u64,
    act: Act,
}

impl Watched {
    fn new(grid: GridObstacles) -> Self {
        Self {
            grid,
            occupied_calls: AtomicU64::new(0),
            clearance_calls: AtomicU64::new(0),
            on_occupied: 0,
            on_clearance: 0,
            act: Act::Nothing,
        }
    }
    fn act(&self) {
        match &self.act {
            Act::Nothing => {}
            Act::RaiseFlag { ask, done } => {
                ask.send(()).unwrap();
                done.wait();
            }
            Act::Sleep(d) => std::thread::sleep(*d),
        }
    }
}

impl Obstacles for Watched {
    fn width(&self) -> i32 {
        self.grid.width()
    }
    fn height(&self) -> i32 {
        self.grid.height()
    }
    fn resolution_m(&self) -> f64 {
        self.grid.resolution_m()
    }
    fn occupied(&self, col: i32, row: i32) -> bool {
        let n = self.occupied_calls.fetch_add(1, Ordering::Relaxed) + 1;
        if n == self.on_occupied {
            self.act();
        }
        self.grid.occupied(col, row)
    }
    fn clearance_cells(&self, col: i32, row: i32) -> f64 {
        let n = self.clearance_calls.fetch_add(1, Ordering::Relaxed) + 1;
        if n == self.on_clearance {
            self.act();
        }
        self.grid.clearance_cells(col, row)
    }
}

fn set16() -> PrimitiveSet {
    synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true)
}

/// The lattice with the grid relaxation, whose Dijkstra asks `occupied` of every cell it
/// relaxes (the displacement relaxation skips cells far from obstacles).
fn grid16(set: &PrimitiveSet) -> LatticeGraph {
    LatticeGraph::new(set, &CostModel::default())
        .unwrap()
        .with_relaxation(Relaxation::Grid16)
        .unwrap()
}

fn pose(set: &PrimitiveSet, c: i32, r: i32, h: usize) -> PoseQuery {
    let hs = set.spec.heading_set().unwrap();
    PoseQuery::new(f64::from(c), f64::from(r), hs.angle_rad(h), 1.0)
}

fn query(set: &PrimitiveSet, s: [i32; 2], g: [i32; 2]) -> Query {
    Query {
        start: pose(set, s[0], s[1], 0),
        goal: GoalQuery::exact(pose(set, g[0], g[1], 0)),
    }
}

fn cfg(mode: SearchMode) -> SearchConfig {
    SearchConfig {
        mode,
        ..SearchConfig::default()
    }
}

const MODES: [SearchMode; 3] = [
    SearchMode::AStar,
    SearchMode::Weighted { epsilon: 2.0 },
    SearchMode::Anytime {
        initial_epsilon: 3.0,
        decrement: 0.5,
    },
];

/// Scattered square islands, seeded.
fn islands(w: i32, h: i32, seed: u64) -> GridObstacles {
    let mut occ = vec![false; (w * h) as usize];
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 33) as i32
    };
    for _ in 0..(w * h / 400) {
        let (c, r, k) = (next() % w, next() % h, 1 + next() % 4);
        for y in (r - k).max(0)..(r + k).min(h) {
            for x in (c - k).max(0)..(c + k).min(w) {
                occ[(y * w + x) as usize] = true;
            }
        }
    }
    // Keep the corners free for starts and goals.
    for (c0, r0) in [(0, 0), (w - 12, h - 12), (0, h - 12), (w - 12, 0)] {
        for y in r0..r0 + 12 {
            for x in c0..c0 + 12 {
                occ[(y * w + x) as usize] = false;
            }
        }
    }
    GridObstacles::new(w, h, 1.0, occ)
}

/// 1500 × 1500 free cells but a wall across the middle row, open only past column 1400: the
/// 2D heuristic's search (aimed at the start) cannot slip along the diagonal but must settle
/// a wide band before it reaches a start in the far corner.
fn walled_1500() -> GridObstacles {
    let n = 1500;
    let occ = (0..n * n).map(|i| i / n == 750 && i % n < 1400).collect();
    GridObstacles::new(n, n, 1.0, occ)
}

#[test]
fn cancellation_from_another_thread_during_the_heuristic_set_up_is_cancelled() {
    let set = set16();
    let lattice = grid16(&set);
    let (ask, asked) = mpsc::channel::<()>();
    let done = Arc::new(Barrier::new(2));
    let flag = Arc::new(AtomicBool::new(false));
    let mut map = Watched::new(walled_1500());
    // The goal's 2D search, aimed at the start, must go round the wall: it settles about
    // a million cells (up to 16 `occupied` calls each) before it reaches the start; the
    // start and goal checks make a handful.
    map.on_occupied = 100_000;
    map.act = Act::RaiseFlag {
        ask,
        done: done.clone(),
    };
    let raiser = {
        let flag = flag.clone();
        std::thread::spawn(move || {
            for () in asked {
                flag.store(true, Ordering::SeqCst);
                done.wait();
            }
        })
    };
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    for mode in MODES {
        map.occupied_calls.store(0, Ordering::SeqCst);
        flag.store(false, Ordering::SeqCst);
        let mut c = cfg(mode);
        c.cancel = Some(flag.clone());
        let r = planner.plan(
            &query(&set, [5, 5], [1490, 1490]),
            &c,
            &mut HeuristicCache::default(),
        );
        // The 2D search settles lazily (aimed at the start, only as far as the front
        // needs): it may be interrupted in the first check interval of the search itself.
        match r {
            Err(SearchError::Cancelled { expansions }) => assert!(expansions <= 64, "{mode:?}"),
            other => panic!("{mode:?}: {other:?}"),
        }
        let calls = map.occupied_calls.load(Ordering::SeqCst);
        assert!(
            (100_000..1_000_000).contains(&calls),
            "{mode:?}: the Dijkstra made {calls} calls (flag raised at the 100 000th)"
        );
    }
    let _ = planner;
    drop(map); // closes the channel: the raiser ends
    raiser.join().unwrap();
}

#[test]
fn the_time_budget_is_checked_inside_the_heuristic_set_up() {
    let set = set16();
    let lattice = grid16(&set);
    let mut map = Watched::new(walled_1500());
    map.on_occupied = 100_000;
    map.act = Act::Sleep(Duration::from_millis(300));
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    for mode in MODES {
        map.occupied_calls.store(0, Ordering::SeqCst);
        let mut c = cfg(mode);
        c.time_budget = Some(Duration::from_millis(200));
        let r = planner.plan(
            &query(&set, [5, 5], [1490, 1490]),
            &c,
            &mut HeuristicCache::default(),
        );
        match r {
            Err(SearchError::BudgetExhausted {
                budget, expansions, ..
            }) => {
                assert_eq!(budget, Budget::Time, "{mode:?}");
                assert!(expansions <= 64, "{mode:?}: stopped in the 2D heuristic");
            }
            other => panic!("{mode:?}: {other:?}"),
        }
        let calls = map.occupied_calls.load(Ordering::SeqCst);
        assert!(
            (100_000..1_000_000).contains(&calls),
            "{mode:?}: the Dijkstra made {calls} calls (the clock passed the deadline at the 100 000th)"
        );
    }
}

#[test]
fn a_zero_time_budget_is_a_time_budget_error_in_every_mode() {
    let set = set16();
    let lattice = grid16(&set);
    let map = islands(200, 200, 3);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    for mode in MODES {
        let mut c = cfg(mode);
        c.time_budget = Some(Duration::ZERO);
        let r = planner.plan(
            &query(&set, [3, 3], [195, 195]),
            &c,
            &mut HeuristicCache::default(),
        );
        assert!(
            matches!(
                r,
                Err(SearchError::BudgetExhausted {
                    budget: Budget::Time,
                    ..
                })
            ),
            "{mode:?}: {r:?}"
        );
    }
}

#[test]
fn anytime_out_of_time_returns_its_best_path_so_far() {
    let set = set16();
    let lattice = grid16(&set);
    let mut map = Watched::new(islands(160, 160, 11));
    let mode = SearchMode::Anytime {
        initial_epsilon: 3.0,
        decrement: 0.5,
    };
    let q = query(&set, [3, 3], [150, 150]);
    let full = LatticeSearch::new(&lattice, &map)
        .unwrap()
        .plan(&q, &cfg(mode), &mut HeuristicCache::default())
        .unwrap();
    // The smallest expansion budget (by doubling) at which ARA* has a path to give back.
    let mut c = cfg(mode);
    c.check_interval = 1;
    let (budgeted, calls) = (0..)
        .map(|k| 1u64 << k)
        .take_while(|&m| m < full.expansions)
        .find_map(|m| {
            c.max_expansions = Some(m);
            map.clearance_calls.store(0, Ordering::SeqCst);
            let planner = LatticeSearch::new(&lattice, &map).unwrap();
            let p = planner.plan(&q, &c, &mut HeuristicCache::default()).ok()?;
            Some((p, map.clearance_calls.load(Ordering::SeqCst)))
        })
        .expect("ARA* finds a first path before it finishes");
    assert!(budgeted.expansions < full.expansions);
    assert!(budgeted.cost >= full.cost - 1e-9);
    // The same search, stopped by the clock at the same expansion: the watcher sleeps past
    // the budget during the last expansion the budgeted run made.
    map.on_clearance = calls;
    map.act = Act::Sleep(Duration::from_millis(1200));
    map.clearance_calls.store(0, Ordering::SeqCst);
    c.max_expansions = None;
    c.time_budget = Some(Duration::from_millis(1000));
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let timed = planner
        .plan(&q, &c, &mut HeuristicCache::default())
        .expect("ARA* out of time returns its best path so far");
    assert_eq!(timed.expansions, budgeted.expansions);
    assert_eq!(timed.edges, budgeted.edges);
    assert_eq!(timed.cost, budgeted.cost);
    // Out of time, the bound does not walk OPEN: it may only be looser.
    assert!(timed.epsilon_bound >= budgeted.epsilon_bound);
    assert!(timed.cost <= timed.epsilon_bound * full.cost + 1e-9);
}

#[test]
fn the_state_budget_stops_before_storing_more_states() {
    let set = set16();
    let lattice = grid16(&set);
    let map = islands(200, 200, 5);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let q = query(&set, [3, 3], [195, 195]);
    for mode in MODES {
        let full = planner
            .plan(&q, &cfg(mode), &mut HeuristicCache::default())
            .unwrap();
        // One state (the start) stored: nothing can be added.
        let mut c = cfg(mode);
        c.max_states = Some(1);
        match planner.plan(&q, &c, &mut HeuristicCache::default()) {
            Err(SearchError::BudgetExhausted {
                budget,
                states_stored,
                expansions,
                ..
            }) => {
                assert_eq!(budget, Budget::States);
                assert_eq!(states_stored, 1);
                assert_eq!(expansions, 1);
            }
            other => panic!("{mode:?}: {other:?}"),
        }
        for n in [10, 1000, full.states_stored / 2, full.states_stored - 1] {
            c.max_states = Some(n);
            match planner.plan(&q, &c, &mut HeuristicCache::default()) {
                Err(SearchError::BudgetExhausted {
                    budget,
                    states_stored,
                    ..
                }) => {
                    assert_eq!(budget, Budget::States, "{mode:?} {n}");
                    assert_eq!(states_stored, n, "{mode:?} {n}");
                }
                // A goal reached before the budget ran out: the best path so far, within
                // its bound, from no more states than allowed.
                Ok(p) => {
                    assert!(p.states_stored <= n, "{mode:?} {n}: {}", p.states_stored);
                    assert!(p.cost <= p.epsilon_bound * full.cost + 1e-9 * full.cost);
                    assert!(p.cost >= full.cost / full.epsilon_bound - 1e-9 * full.cost);
                }
                Err(e) => panic!("{mode:?} {n}: {e:?}"),
            }
        }
        // The full search's own count is enough.
        c.max_states = Some(full.states_stored);
        let same = planner
            .plan(&q, &c, &mut HeuristicCache::default())
            .unwrap();
        assert_eq!(same.edges, full.edges, "{mode:?}");
    }
}

#[test]
fn the_memory_budget_stops_before_the_search_holds_more() {
    let set = set16();
    let lattice = grid16(&set);
    let map = islands(300, 300, 5);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let q = query(&set, [3, 3], [295, 295]);
    let memory = |limit: usize, mode| {
        let mut c = cfg(mode);
        c.max_memory_bytes = Some(limit);
        planner.plan(&q, &c, &mut HeuristicCache::default())
    };
    for mode in MODES {
        let full = planner
            .plan(&q, &cfg(mode), &mut HeuristicCache::default())
            .unwrap();
        // What every search holds before its first expansion (the heuristic's distances,
        // the empty index): too much for 1000 bytes.
        let fixed = match memory(1000, mode) {
            Err(SearchError::BudgetExhausted {
                budget: Budget::Memory { held_bytes, .. },
                expansions: 0,
                ..
            }) => held_bytes,
            other => panic!("{mode:?}: {other:?}"),
        };
        let mut stopped_mid_search = false;
        for limit in [
            fixed + full.memory_bytes,
            fixed + 2 * full.memory_bytes + (1 << 20),
            fixed + 4 * full.memory_bytes + (4 << 20),
        ] {
            match memory(limit, mode) {
                Err(SearchError::BudgetExhausted {
                    budget:
                        Budget::Memory {
                            limit_bytes,
                            held_bytes,
                        },
                    expansions,
                    ..
                }) => {
                    assert_eq!(limit_bytes, limit);
                    if expansions > 0 {
                        assert!(held_bytes <= limit, "{mode:?}: {held_bytes} > {limit}");
                        stopped_mid_search = true;
                    } else {
                        // Stopped at once only when the smallest allowance (1 MiB) did not fit.
                        assert!(held_bytes + (1 << 20) > limit, "{mode:?}: {held_bytes}");
                    }
                }
                // Within the budget (or the best path so far when it ran out): its arrays
                // never held more than the limit.
                Ok(p) => {
                    assert!(
                        p.memory_bytes + fixed <= limit,
                        "{mode:?}: {}",
                        p.memory_bytes
                    );
                    assert!(p.cost <= p.epsilon_bound * full.cost + 1e-9 * full.cost);
                    if limit >= fixed + 4 * full.memory_bytes {
                        // Room for every growth: the search is the unbounded one.
                        assert_eq!(p.edges, full.edges, "{mode:?}");
                    }
                }
                Err(e) => panic!("{mode:?} {limit}: {e:?}"),
            }
        }
        if mode == SearchMode::AStar {
            // Its arrays (3 MB) outgrow the smallest allowance: the budget of what the full
            // search held stops it on the way.
            assert!(stopped_mid_search, "{mode:?}");
        }
    }
}

#[test]
fn a_memory_budget_smaller_than_the_heuristic_stops_before_expanding() {
    let set = set16();
    let lattice = grid16(&set);
    let map = islands(200, 200, 5);
    let planner = LatticeSearch::new(&lattice, &map).unwrap();
    let q = query(&set, [3, 3], [195, 195]);
    let mut c = cfg(SearchMode::AStar);
    c.max_memory_bytes = Some(64 * 1024);
    match planner.plan(&q, &c, &mut HeuristicCache::default()) {
        Err(
            e @ SearchError::BudgetExhausted {
                budget: Budget::Memory { held_bytes, .. },
                expansions: 0,
                ..
            },
        ) => {
            // The 2D heuristic's distances alone: 8 bytes a map cell here (grid relaxation).
            assert!(held_bytes >= 200 * 200 * 8, "{held_bytes}");
            assert!(e.to_string().contains("memory budget exhausted"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}
