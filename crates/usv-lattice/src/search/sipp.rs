//! Safe-interval path planning (Phillips & Likhachev, "SIPP: Safe Interval Path Planning
//! for Dynamic Environments", ICRA 2011) over the lattice's states, among obstacles that
//! move ([`TimeObstacles`]).
//!
//! A search node is a lattice state and a *safe interval* of it; its `g` is the earliest
//! arrival there found so far, plus any soft cost. Only states at rest (speed level 0) can
//! wait: a vessel under way cannot stop where it is, so slowing down, stopping (the set's
//! primitives to speed 0) and waiting or turning on the spot there are the ways to let
//! another vessel pass, besides going round it.
//!
//! - At a state at rest, the safe intervals are the maximal runs of clear *wait-grid
//!   blocks* (`[k·step, (k+1)·step]`, [`TimeObstacles::rest_clear`], each block asked once
//!   per state); the node keeps the earliest arrival in each run, from which every later
//!   time in the run is reached by waiting (SIPP's argument). It departs at its arrival,
//!   or at any later time of the wait grid up to `max_wait_s` while the wait stays clear.
//!   The argument needs the wait that a plan makes to fit in `max_wait_s`: a later
//!   arrival in the same run could wait longer, and is pruned.
//! - A state under way cannot wait. By default it has one interval, and the node keeps
//!   the earliest arrival, as SIPP does for every state. That is not the time-expanded
//!   optimum in general (a later arrival under way can get through where the earliest is
//!   blocked). With [`SippConfig::exact_under_way`] states under way are keyed by their
//!   exact arrival time instead: the search is then the time-expanded search under way
//!   and SIPP at rest, and `crates/usv-lattice/tests/sipp.rs` shows it equal to a
//!   brute-force time-expanded search on every one of its cases (the default misses the
//!   optimum on one of them by far). The price is a node per distinct arrival: on the
//!   Imazu cases 1–9 it expanded 1–60 times as many states, for the same costs.
//!
//! The heuristic is the static one (2D Dijkstra, free-space table, Euclidean): waits and
//! soft costs only add cost, so it stays admissible. Edges are checked against the map as
//! the static search does and against the moving obstacles at their departure time.
//!
//! A move is tested against the moving obstacles and priced by their soft cost only when
//! it can change its successor's node. Its new `g` is `w + p`, with `w` the node's `g`
//! plus the wait plus the move's cost and `p ≥ 0` the soft cost
//! ([`TimeObstacles::edge_penalty`]); a node is updated only when the new `g` is below the
//! one it holds, and never once closed. So a move whose node is closed, or holds a `g ≤ w`,
//! changes nothing (in floating point too: `w + p ≥ w` when `p ≥ 0`), and is skipped.
//! Under way the successor's node is known before any test (one interval), and departures
//! come in increasing order, so `w` only grows: the first departure with `g ≤ w` ends the
//! move's departures. The plans, costs and expansions are those of testing every move;
//! `crates/usv-lattice/tests/sipp.rs` checks the search with soft costs against a
//! brute-force time-expanded search.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::time::Instant;

use super::endpoint::{Endpoint, check_free, check_on_map};
use super::error::{Budget, SearchError};
use super::fast_hash::FastMap;
use super::goal::{Goal, snap};
use super::graph::LatticeGraph;
use super::heuristic_cache::HeuristicCache;
use super::obstacles::{BLOCKED, Obstacles};
use super::plan::{PathSample, Plan, PlanEdge};
use super::query::Query;
use super::run::h_value;
use super::state::{LatticeState, StateKey};
use super::time_obstacles::TimeObstacles;
use crate::primitive::PrimitiveSet;
use crate::primitive::free_space::FreeSpaceTable;

/// How the time-aware search waits and when it stops.
#[derive(Debug, Clone)]
pub struct SippConfig {
    /// The wait grid (s): a vessel at rest departs at its arrival or at a multiple of this.
    pub wait_step_s: f64,
    /// The longest wait at one state (s).
    pub max_wait_s: f64,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// Stop when raised.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Use the free-space table when there is one.
    pub use_table: bool,
    /// Key states under way by their exact arrival time (the time-expanded search there):
    /// optimal, at the price of a node per distinct arrival.
    pub exact_under_way: bool,
}

impl Default for SippConfig {
    fn default() -> Self {
        Self {
            wait_step_s: 5.0,
            max_wait_s: 300.0,
            max_expansions: None,
            cancel: None,
            use_table: true,
            exact_under_way: false,
        }
    }
}

/// A plan with the time each step departs (waits are the gaps).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPlan {
    /// The plan (its `cost` includes waits and soft costs).
    pub plan: Plan,
    /// When each of `plan.edges` departs (s from the start).
    pub departures_s: Vec<f64>,
    /// When the goal is reached (s).
    pub arrival_s: f64,
}

impl TimedPlan {
    /// Dense samples with the waits: a wait repeats the pose it waits at, at its end time.
    pub fn samples(&self, set: &PrimitiveSet) -> Vec<PathSample> {
        let r = self.plan.resolution_m;
        let mut out: Vec<PathSample> = Vec::new();
        for (k, (e, &t0)) in self.plan.edges.iter().zip(&self.departures_s).enumerate() {
            let Some(p) = set.primitives.get(e.primitive as usize) else {
                continue;
            };
            let (ox, oy) = (f64::from(e.state.col) * r, f64::from(e.state.row) * r);
            if let Some(last) = out.last().copied()
                && t0 > last.t_s
            {
                out.push(PathSample { t_s: t0, ..last });
            }
            for (i, q) in p.poses.iter().enumerate() {
                if i == 0 && k > 0 {
                    continue;
                }
                out.push(PathSample {
                    x_m: ox + q.x_m,
                    y_m: oy + q.y_m,
                    t_s: t0 + q.t_s,
                    ..*q
                });
            }
        }
        if out.is_empty() {
            out.push(self.plan.start_sample);
        }
        out
    }
}

/// The interval tag of a state under way (it has one).
const UNDER_WAY: u64 = u64::MAX;
/// Tags of arrivals at rest in a wait-grid block that is not clear at rest: `BLOCK + k`.
const BLOCK: u64 = 1 << 62;

/// Per state at rest, whether each wait-grid block `[k·step, (k+1)·step]` is clear at rest
/// and where the run of clear blocks holding it starts (a state's safe intervals are those
/// runs), filled from block 0 as far as the search asks, each block asked once.
#[derive(Default)]
struct RestBlocks {
    /// `(clear, run start)` per block, per state.
    known: FastMap<u64, Vec<(bool, u32)>>,
}

impl RestBlocks {
    /// The blocks of `key` up to `k` at least.
    fn upto<T: TimeObstacles>(
        &mut self,
        moving: &T,
        key: StateKey,
        step: f64,
        k: usize,
    ) -> &[(bool, u32)] {
        let blocks = self.known.entry(key.0).or_default();
        while blocks.len() <= k {
            let j = blocks.len();
            let clear = moving.rest_clear(
                key.col(),
                key.row(),
                key.local(),
                j as f64 * step,
                (j + 1) as f64 * step,
            );
            let start = match blocks.last() {
                Some(&(true, s)) if clear => s,
                _ => j as u32,
            };
            blocks.push((clear, start));
        }
        blocks
    }
}

struct Node {
    key: StateKey,
    t: f64,
    g: f64,
    parent: u32,
    primitive: u32,
    depart: f64,
    closed: bool,
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    node: u32,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on f, ties to the larger g (deeper), then the node index (determinism).
        o.f.total_cmp(&self.f)
            .then(self.g.total_cmp(&o.g))
            .then(o.node.cmp(&self.node))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// SIPP over a lattice on a map, among moving obstacles.
#[derive(Debug, Clone, Copy)]
pub struct SippSearch<'a, O: Obstacles> {
    lattice: &'a LatticeGraph,
    obstacles: &'a O,
    table: Option<&'a FreeSpaceTable>,
}

impl<'a, O: Obstacles> SippSearch<'a, O> {
    /// The search; `table` must have been computed for `lattice` (the caller checks, as
    /// [`super::LatticeSearch::with_table`] does).
    pub fn new(
        lattice: &'a LatticeGraph,
        obstacles: &'a O,
        table: Option<&'a FreeSpaceTable>,
    ) -> Self {
        Self {
            lattice,
            obstacles,
            table: table.filter(|t| t.fingerprint() == lattice.fingerprint()),
        }
    }

    fn at_rest(&self, local: u16) -> bool {
        let s = self.lattice.local_state(local);
        self.lattice.speeds()[usize::from(s.speed)] == 0.0
    }

    /// The interval tag of arriving at rest at `(col, row, local)` at `t`: the first block
    /// of the run of clear wait-grid blocks holding `t` (`BLOCK + k` when `t`'s own block
    /// is not clear at rest).
    #[allow(clippy::too_many_arguments)]
    fn rest_tag<T: TimeObstacles>(
        &self,
        moving: &T,
        blocks: &mut RestBlocks,
        step: f64,
        key: StateKey,
        t: f64,
    ) -> u64 {
        let k = (t / step).floor().max(0.0) as usize;
        match blocks.upto(moving, key, step, k)[k] {
            (true, start) => u64::from(start),
            (false, _) => BLOCK + k as u64,
        }
    }

    /// Plans `query` among `moving`, reusing `cache` for the 2D heuristic.
    pub fn plan<T: TimeObstacles>(
        &self,
        query: &Query,
        cfg: &SippConfig,
        moving: &T,
        cache: &mut HeuristicCache,
    ) -> Result<TimedPlan, SearchError> {
        let started = Instant::now();
        for (field, v) in [
            ("wait_step_s", cfg.wait_step_s),
            ("max_wait_s", cfg.max_wait_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SearchError::InvalidInput {
                    field,
                    value: format!("{v}"),
                    reason: "must be finite and > 0",
                });
            }
        }
        let l = self.lattice;
        let obstacles = self.obstacles;
        let (cell, start_state, start_snap) = snap(l, &query.start, "start")?;
        check_on_map(obstacles, Endpoint::Start, cell)?;
        let (sc, sr) = (cell[0] as i32, cell[1] as i32);
        let Some(start_local) = l
            .local_index(start_state)
            .filter(|&k| !l.edges_from(k).is_empty())
        else {
            return Err(SearchError::NoPrimitivesFor { state: start_state });
        };
        check_free(
            obstacles,
            Endpoint::Start,
            [sc, sr],
            l.footprint(start_local),
        )?;
        let (mut goal, goal_snap) = Goal::new(l, obstacles, &query.goal)?;
        goal.table_seeds = goal.table_seeds(l, obstacles, cfg.use_table && self.table.is_some());
        let grid = cache.get_or_insert(
            goal.cache_key(l, obstacles),
            &goal.transitions.relaxed_costs,
            l,
            obstacles,
            || goal.seeds(l, obstacles),
        );
        let table = self.table;
        let mut h = |col: i32, row: i32, local: u16| {
            h_value(
                l,
                obstacles,
                table,
                grid,
                &goal,
                col,
                row,
                local,
                f64::INFINITY,
            )
        };
        let start = l.unpack(StateKey::pack(sc, sr, start_local));
        let r = l.resolution_m();
        let start_sample = PathSample {
            x_m: f64::from(sc) * r,
            y_m: f64::from(sr) * r,
            heading_rad: l.headings().angle_rad(usize::from(start.heading)),
            curvature_1_m: l.curvatures()[usize::from(start.speed)][usize::from(start.curvature)],
            speed_m_s: l.speeds()[usize::from(start.speed)],
            t_s: 0.0,
        };
        let h0 = h(sc, sr, start_local);
        if h0.is_infinite() {
            return Err(SearchError::NoPath { expansions: 0 });
        }
        let step = cfg.wait_step_s;
        let mut blocks = RestBlocks::default();
        let tag_of = |blocks: &mut RestBlocks, key: StateKey, t: f64| {
            if self.at_rest(key.local()) {
                self.rest_tag(moving, blocks, step, key, t)
            } else if cfg.exact_under_way {
                t.to_bits()
            } else {
                UNDER_WAY
            }
        };
        let mut nodes: Vec<Node> = Vec::new();
        let mut index: FastMap<(u64, u64), u32> = FastMap::default();
        let mut open = BinaryHeap::new();
        let start_key = StateKey::pack(sc, sr, start_local);
        nodes.push(Node {
            key: start_key,
            t: 0.0,
            g: 0.0,
            parent: u32::MAX,
            primitive: u32::MAX,
            depart: 0.0,
            closed: false,
        });
        index.insert((start_key.0, tag_of(&mut blocks, start_key, 0.0)), 0);
        open.push(Open {
            f: h0,
            g: 0.0,
            node: 0,
        });
        let (w, hgt) = (obstacles.width(), obstacles.height());
        let mut expansions = 0u64;
        let mut generated = 0u64;
        let mut departures: Vec<f64> = Vec::new();
        let mut seen_tags: Vec<u64> = Vec::new();
        while let Some(Open { node, g, .. }) = open.pop() {
            let n = &nodes[node as usize];
            if n.closed || g > n.g {
                continue;
            }
            let (key, t) = (n.key, n.t);
            let (col, row, local) = (key.col(), key.row(), key.local());
            if goal.contains(col, row, local) {
                return Ok(self.finish(
                    &nodes,
                    node,
                    start,
                    start_snap,
                    goal_snap,
                    expansions,
                    generated,
                    started,
                    index.len(),
                    start_sample,
                ));
            }
            nodes[node as usize].closed = true;
            expansions += 1;
            if let Some(max) = cfg.max_expansions
                && expansions > max
            {
                return Err(SearchError::BudgetExhausted {
                    budget: Budget::Expansions,
                    expansions,
                    states_stored: nodes.len(),
                    elapsed_s: started.elapsed().as_secs_f64(),
                });
            }
            if expansions.is_multiple_of(256)
                && let Some(c) = &cfg.cancel
                && c.load(AtomicOrdering::Relaxed)
            {
                return Err(SearchError::Cancelled { expansions });
            }
            // Departure times: now, and (at rest) the wait grid while the wait is clear.
            departures.clear();
            departures.push(t);
            if self.at_rest(local) {
                // To the next grid time, then whole blocks while each is clear.
                let first = (t / step).floor() as usize + 1;
                let last = ((t + cfg.max_wait_s) / step).floor() as usize;
                if last >= first && moving.rest_clear(col, row, local, t, first as f64 * step) {
                    let known = blocks.upto(moving, key, step, last);
                    departures.push(first as f64 * step);
                    for (k, &(clear, _)) in known.iter().enumerate().take(last).skip(first) {
                        if !clear {
                            break;
                        }
                        departures.push((k + 1) as f64 * step);
                    }
                }
            }
            let cost_clearance = obstacles.cost_clearance_cells(col, row);
            let cost_clearance = if cost_clearance.is_nan() {
                0.0
            } else {
                cost_clearance
            };
            for e in l.edges_from(local) {
                if col + e.bbox[0] < 0
                    || row + e.bbox[1] < 0
                    || col + e.bbox[2] >= w
                    || row + e.bbox[3] >= hgt
                {
                    continue;
                }
                let (nc, nr) = (col + e.dx, row + e.dy);
                let nkey = StateKey::pack(nc, nr, e.end_local);
                // A successor under way has one node, known before any test: when it is
                // closed, or when it holds a `g` no departure can beat (see `bound`
                // below), the move changes nothing, and its tests are not made.
                let single = !cfg.exact_under_way && !self.at_rest(e.end_local);
                let bound = match single.then(|| index.get(&(nkey.0, UNDER_WAY))).flatten() {
                    Some(&m) if nodes[m as usize].closed => continue,
                    Some(&m) => nodes[m as usize].g,
                    None => f64::INFINITY,
                };
                // As the static search does: a swath within the state's cost clearance
                // holds no costly cell, so it is not read (the same answer).
                let cc = l.edge_cell_cost(obstacles, col, row, e, cost_clearance);
                if cc == BLOCKED {
                    continue;
                }
                let base = e.cost * l.edge_cell_multiplier(e, cc);
                let hn = h(nc, nr, e.end_local);
                if hn.is_infinite() {
                    continue;
                }
                seen_tags.clear();
                for &d in &departures {
                    // The new `g` is this plus the move's soft cost, which is ≥ 0: if this
                    // is no less than the `g` held, neither is the new one (in floating
                    // point too: adding a number ≥ 0 never rounds below). Departures are in
                    // increasing order, so no later one beats it either.
                    let wait_and_move = g + (d - t) + base;
                    if wait_and_move >= bound {
                        break;
                    }
                    generated += 1;
                    if !moving.edge_clear(col, row, e, d) {
                        continue;
                    }
                    let arrival = d + e.duration_s;
                    let tag = if single {
                        UNDER_WAY
                    } else {
                        tag_of(&mut blocks, nkey, arrival)
                    };
                    if seen_tags.contains(&tag) {
                        continue;
                    }
                    seen_tags.push(tag);
                    // the successor's node as this departure reaches it, soft cost priced
                    // only when it may be kept
                    let reached = || Node {
                        key: nkey,
                        t: arrival,
                        g: wait_and_move + moving.edge_penalty(col, row, e, d),
                        parent: node,
                        primitive: e.primitive,
                        depart: d,
                        closed: false,
                    };
                    let ni = match index.entry((nkey.0, tag)) {
                        std::collections::hash_map::Entry::Occupied(o) => {
                            let m = &mut nodes[*o.get() as usize];
                            if m.closed || wait_and_move >= m.g {
                                None
                            } else {
                                let reached = reached();
                                let ng = reached.g;
                                (ng < m.g).then(|| {
                                    *m = reached;
                                    (*o.get(), ng)
                                })
                            }
                        }
                        std::collections::hash_map::Entry::Vacant(v) => {
                            let reached = reached();
                            let (ni, ng) = (nodes.len() as u32, reached.g);
                            v.insert(ni);
                            nodes.push(reached);
                            Some((ni, ng))
                        }
                    };
                    if let Some((ni, ng)) = ni {
                        open.push(Open {
                            f: ng + hn,
                            g: ng,
                            node: ni,
                        });
                    }
                    // Under way, later departures only arrive later at the same node (and
                    // `seen_tags` would skip them): do not test their moves at all.
                    if tag == UNDER_WAY {
                        break;
                    }
                }
            }
        }
        Err(SearchError::NoPath { expansions })
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        nodes: &[Node],
        goal_node: u32,
        start: LatticeState,
        start_snap: super::query::SnapOffset,
        goal_snap: super::query::SnapOffset,
        expansions: u64,
        generated: u64,
        started: Instant,
        stored: usize,
        start_sample: PathSample,
    ) -> TimedPlan {
        let mut edges = Vec::new();
        let mut departures_s = Vec::new();
        let mut i = goal_node;
        while nodes[i as usize].parent != u32::MAX {
            let n = &nodes[i as usize];
            let p = &nodes[n.parent as usize];
            edges.push(PlanEdge {
                state: self.lattice.unpack(p.key),
                primitive: n.primitive,
            });
            departures_s.push(n.depart);
            i = n.parent;
        }
        edges.reverse();
        departures_s.reverse();
        let g = &nodes[goal_node as usize];
        TimedPlan {
            plan: Plan {
                edges,
                start,
                goal: self.lattice.unpack(g.key),
                cost: g.g,
                expansions,
                generated,
                planning_time_s: started.elapsed().as_secs_f64(),
                epsilon_bound: 1.0,
                iterations: 1,
                start_snap,
                goal_snap,
                states_stored: stored,
                memory_bytes: std::mem::size_of_val(nodes)
                    + stored * (std::mem::size_of::<(u64, u64, u32)>() + 8),
                resolution_m: self.lattice.resolution_m(),
                start_sample,
            },
            departures_s,
            arrival_s: g.t,
        }
    }
}
