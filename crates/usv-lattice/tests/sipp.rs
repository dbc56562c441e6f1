//! SIPP over the lattice against a brute-force time-expanded search (no dominance: every
//! distinct arrival time is its own node) with the same moves and the same waits, on small
//! cases with the shipped set among a moving disc. Keyed by exact arrival under way
//! (`SippConfig::exact_under_way`), SIPP equals it on every case; by default (earliest
//! arrival under way) it is never below it and equal on all but the known gaps, where a
//! vessel under way, unable to wait, needs a later arrival than the earliest.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};
use std::path::Path;

use usv_lattice::format::read_usvp_file;
use usv_lattice::primitive::{MotionState, PrimitiveSet};
use usv_lattice::search::{
    CostModel, Edge, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph, LatticeSearch,
    PoseQuery, Query, SearchConfig, SippConfig, SippSearch, StateKey, TimeObstacles,
};

/// A disc moving at constant velocity; our hull as a disc of `reach` around the reference
/// point, checked at the primitive's poses and exactly at rest.
struct Disc<'a> {
    set: &'a PrimitiveSet,
    start: (f64, f64),
    velocity: (f64, f64),
    radius: f64,
    reach: f64,
    /// Soft cost per second of a move spent within `3 · radius + reach` of the disc's
    /// centre (at the primitive's poses), growing as the move closes in: 0 for none.
    penalty_per_s: f64,
}

impl Disc<'_> {
    fn at(&self, t: f64) -> (f64, f64) {
        (
            self.start.0 + self.velocity.0 * t,
            self.start.1 + self.velocity.1 * t,
        )
    }
}

impl TimeObstacles for Disc<'_> {
    fn edge_clear(&self, col: i32, row: i32, edge: &Edge, depart_s: f64) -> bool {
        let p = &self.set.primitives[edge.primitive as usize];
        p.poses.iter().all(|q| {
            let c = self.at(depart_s + q.t_s);
            (f64::from(col) + q.x_m - c.0).hypot(f64::from(row) + q.y_m - c.1)
                > self.radius + self.reach
        })
    }

    fn rest_clear(&self, col: i32, row: i32, _local: u16, t0: f64, t1: f64) -> bool {
        // The least distance from a fixed point to the disc's centre over [t0, t1].
        let (px, py) = (f64::from(col), f64::from(row));
        let c0 = self.at(t0);
        let (rx, ry) = (c0.0 - px, c0.1 - py);
        let (vx, vy) = self.velocity;
        let v2 = vx * vx + vy * vy;
        let t = if v2 > 0.0 {
            (-(rx * vx + ry * vy) / v2).clamp(0.0, t1 - t0)
        } else {
            0.0
        };
        (rx + vx * t).hypot(ry + vy * t) > self.radius + self.reach
    }

    fn edge_penalty(&self, col: i32, row: i32, edge: &Edge, depart_s: f64) -> f64 {
        if self.penalty_per_s == 0.0 {
            return 0.0;
        }
        let p = &self.set.primitives[edge.primitive as usize];
        let band = 3.0 * self.radius + self.reach;
        let mut cost = 0.0;
        for w in p.poses.windows(2) {
            let q = &w[1];
            let c = self.at(depart_s + q.t_s);
            let d = (f64::from(col) + q.x_m - c.0).hypot(f64::from(row) + q.y_m - c.1);
            cost += self.penalty_per_s * (q.t_s - w[0].t_s) * (1.0 - d / band).max(0.0);
        }
        cost
    }
}

fn motion(s: usv_lattice::search::LatticeState) -> MotionState {
    MotionState {
        heading: s.heading,
        curvature: s.curvature,
        speed: s.speed,
    }
}

/// The longest wait at one place: longer than any wait these cases need (see the module doc).
const MAX_WAIT_S: f64 = 200.0;

fn set() -> PrimitiveSet {
    read_usvp_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../primitives/gunnerus.usvp"))
        .unwrap()
}

#[derive(PartialEq)]
struct Item(f64, f64, u64, u64);
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0)
            .then(self.1.total_cmp(&o.1))
            .then(o.2.cmp(&self.2))
            .then(o.3.cmp(&self.3))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The time-expanded optimum: A* over (state, exact arrival time) with the Euclidean
/// heuristic, the same departures as SIPP (at arrival; at rest also on the wait grid).
#[allow(clippy::too_many_arguments)]
fn brute_force(
    l: &LatticeGraph,
    moving: &Disc<'_>,
    start: StateKey,
    goal: (i32, i32, u16),
    step: f64,
    max_wait: f64,
    bounds: (i32, i32),
) -> Option<f64> {
    let top = l.speeds().iter().copied().fold(0.0, f64::max);
    let h = |c: i32, r: i32| f64::from(c - goal.0).hypot(f64::from(r - goal.1)) / top;
    let mut open = BinaryHeap::new();
    let mut closed = HashSet::new();
    open.push(Item(
        h(start.col(), start.row()),
        0.0,
        start.0,
        0f64.to_bits(),
    ));
    let mut pops = 0u64;
    while let Some(Item(_, g, key, tb)) = open.pop() {
        if !closed.insert((key, tb)) {
            continue;
        }
        pops += 1;
        assert!(pops < 3_000_000, "brute force too large");
        let k = StateKey(key);
        let (c, r, local) = (k.col(), k.row(), k.local());
        if (c, r, local) == goal {
            return Some(g);
        }
        let t = f64::from_bits(tb);
        let mut departures = vec![t];
        let s = l.local_state(local);
        if l.speeds()[usize::from(s.speed)] == 0.0 {
            let mut m = (t / step).floor() as u64 + 1;
            while m as f64 * step - t <= max_wait
                && moving.rest_clear(c, r, local, t, m as f64 * step)
            {
                departures.push(m as f64 * step);
                m += 1;
            }
        }
        for e in l.edges_from(local) {
            let (nc, nr) = (c + e.dx, r + e.dy);
            if c + e.bbox[0] < 0
                || r + e.bbox[1] < 0
                || c + e.bbox[2] >= bounds.0
                || r + e.bbox[3] >= bounds.1
            {
                continue;
            }
            for &d in &departures {
                if moving.edge_clear(c, r, e, d) {
                    let ng = g + (d - t) + e.cost + moving.edge_penalty(c, r, e, d);
                    let nt = d + e.duration_s;
                    let nk = StateKey::pack(nc, nr, e.end_local);
                    if !closed.contains(&(nk.0, nt.to_bits())) {
                        open.push(Item(ng + h(nc, nr), ng, nk.0, nt.to_bits()));
                    }
                }
            }
        }
    }
    None
}

/// The open water both tests plan in: 130 m × 110 m (wide enough for the set's 2 m/s turns,
/// about 105 m in radius, to leave the track), from (20, 55) to (100, 55) at rest, heading
/// east, with a disc crossing the track northwards at x = 60.
struct Scene {
    w: i32,
    h: i32,
    grid: GridObstacles,
    query: Query,
    cfg: SippConfig,
    exact_cfg: SippConfig,
}

const TRACK_ROW: i32 = 55;

fn scene() -> Scene {
    let (w, h) = (130, 110);
    let y = f64::from(TRACK_ROW);
    let cfg = SippConfig {
        wait_step_s: 5.0,
        max_wait_s: MAX_WAIT_S,
        use_table: false,
        ..SippConfig::default()
    };
    Scene {
        w,
        h,
        grid: GridObstacles::new(w, h, 1.0, vec![false; (w * h) as usize]),
        query: Query {
            start: PoseQuery::new(20.0, y, 0.0, 0.0),
            goal: GoalQuery::exact(PoseQuery::new(100.0, y, 0.0, 0.0)),
        },
        exact_cfg: SippConfig {
            exact_under_way: true,
            ..cfg.clone()
        },
        cfg,
    }
}

#[test]
fn sipp_is_the_time_expanded_optimum_on_small_cases() {
    let set = set();
    let l = LatticeGraph::with_swath_resolution(&set, &CostModel::default(), 1.0).unwrap();
    let Scene {
        w,
        h,
        grid,
        query,
        cfg,
        exact_cfg,
    } = scene();
    let mut cache = HeuristicCache::new(2);
    let static_cost = LatticeSearch::new(&l, &grid)
        .unwrap()
        .plan(
            &query,
            &SearchConfig {
                use_table: false,
                ..SearchConfig::default()
            },
            &mut cache,
        )
        .unwrap()
        .cost;
    let mut slowed = 0;
    // A disc crossing our track northwards at x = 60, at several speeds and phases.
    for (y0, v, known_gap) in [
        (-20.0, 1.0, false),
        (0.0, 1.5, false),
        (20.0, 0.8, false),
        (-40.0, 2.0, true),
        (30.0, 0.5, false),
    ] {
        let disc = Disc {
            set: &set,
            start: (60.0, y0),
            velocity: (0.0, v),
            radius: 6.0,
            reach: 17.0,
            penalty_per_s: 0.0,
        };
        let sipp = SippSearch::new(&l, &grid, None)
            .plan(&query, &cfg, &disc, &mut cache)
            .unwrap();
        let start = StateKey::pack(
            20,
            TRACK_ROW,
            l.local_index(motion(sipp.plan.start)).unwrap(),
        );
        let goal_local = l.local_index(motion(sipp.plan.goal)).unwrap();
        let brute = brute_force(
            &l,
            &disc,
            start,
            (100, TRACK_ROW, goal_local),
            5.0,
            MAX_WAIT_S,
            (w, h),
        )
        .expect("the brute force finds a path");
        // Keyed by exact arrival under way, the search is the time-expanded optimum.
        let exact = SippSearch::new(&l, &grid, None)
            .plan(&query, &exact_cfg, &disc, &mut cache)
            .unwrap();
        assert!(
            (exact.plan.cost - brute).abs() < 1e-9,
            "disc from {y0} at {v} m/s: exact SIPP {} vs brute force {brute}",
            exact.plan.cost
        );
        // Never below the optimum (every SIPP plan is a time-expanded plan).
        assert!(
            sipp.plan.cost >= brute - 1e-9,
            "SIPP {} below the optimum {brute}",
            sipp.plan.cost
        );
        // The known gap (see the module doc of usv_lattice::search::SippSearch): by default
        // SIPP keeps only the earliest arrival at a state under way, where the brute force
        // may arrive later and get through; there only the bound above is asserted.
        if !known_gap {
            assert!(
                (sipp.plan.cost - brute).abs() < 1e-9,
                "disc from {y0} at {v} m/s: SIPP {} vs brute force {brute}",
                sipp.plan.cost
            );
        }
        // Both plans are clear: every move at its departure, every wait.
        for timed in [&sipp, &exact] {
            let mut clock = 0.0;
            for (e, &d) in timed.plan.edges.iter().zip(&timed.departures_s) {
                let local = l.local_index(motion(e.state)).unwrap();
                let edge = l
                    .edges_from(local)
                    .iter()
                    .find(|x| x.primitive == e.primitive)
                    .unwrap();
                assert!(d >= clock - 1e-12);
                if d > clock {
                    assert!(disc.rest_clear(e.state.col, e.state.row, local, clock, d));
                }
                assert!(disc.edge_clear(e.state.col, e.state.row, edge, d));
                clock = d + edge.duration_s;
            }
        }
        if sipp.plan.cost > static_cost + 1e-9 {
            slowed += 1;
        }
    }
    // The disc is in the way in most cases (the comparison is not only of static plans).
    assert!(slowed >= 3, "{slowed}");
}

/// With soft costs (a time-dependent penalty near the disc, as the rules and the ship
/// domain add near a target), SIPP keyed by exact arrival under way is still the
/// time-expanded optimum, and the default is never below it. The search skips the soft
/// cost (and the space-time test) of a move that cannot beat the `g` a node holds; were
/// that unsound (a skipped move that would have been cheaper), a plan here would cost
/// more than the brute force.
#[test]
fn sipp_with_soft_costs_is_the_time_expanded_optimum() {
    let set = set();
    let l = LatticeGraph::with_swath_resolution(&set, &CostModel::default(), 1.0).unwrap();
    let Scene {
        w,
        h,
        grid,
        query,
        cfg,
        exact_cfg,
    } = scene();
    let mut cache = HeuristicCache::new(2);
    let mut priced = 0;
    for (y0, v, weight) in [(-20.0, 1.0, 2.0), (0.0, 1.5, 5.0), (30.0, 0.5, 3.0)] {
        let disc = |penalty_per_s| Disc {
            set: &set,
            start: (60.0, y0),
            velocity: (0.0, v),
            radius: 6.0,
            reach: 17.0,
            penalty_per_s,
        };
        let (free, soft) = (disc(0.0), disc(weight));
        let exact = SippSearch::new(&l, &grid, None)
            .plan(&query, &exact_cfg, &soft, &mut cache)
            .unwrap();
        let sipp = SippSearch::new(&l, &grid, None)
            .plan(&query, &cfg, &soft, &mut cache)
            .unwrap();
        let start = StateKey::pack(
            20,
            TRACK_ROW,
            l.local_index(motion(exact.plan.start)).unwrap(),
        );
        let goal_local = l.local_index(motion(exact.plan.goal)).unwrap();
        let brute = |d: &Disc<'_>| {
            brute_force(
                &l,
                d,
                start,
                (100, TRACK_ROW, goal_local),
                5.0,
                MAX_WAIT_S,
                (w, h),
            )
            .expect("the brute force finds a path")
        };
        let (optimum, unpriced) = (brute(&soft), brute(&free));
        assert!(
            (exact.plan.cost - optimum).abs() < 1e-9,
            "disc from {y0} at {v} m/s, {weight}/s: exact SIPP {} vs brute force {optimum}",
            exact.plan.cost
        );
        assert!(
            sipp.plan.cost >= optimum - 1e-9,
            "SIPP {} below the optimum {optimum}",
            sipp.plan.cost
        );
        // The soft cost is felt: the optimum pays it or goes round it.
        if optimum > unpriced + 1e-6 {
            priced += 1;
        }
    }
    assert!(priced >= 2, "{priced}");
}
