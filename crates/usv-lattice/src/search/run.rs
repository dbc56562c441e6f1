//! One run of the search: its nodes, state index, open list and INCONS, the expansion loop
//! (A*, weighted A*, and one ARA* iteration), the bound on a solution's suboptimality, the
//! move to the next ARA* iteration, and the path read back from the parent pointers.

use std::sync::atomic::Ordering as AtomicOrdering;
use std::time::Instant;

use super::cost::proximity_penalty;
use super::error::{Budget, SearchError};
use super::goal::Goal;
use super::graph::LatticeGraph;
use super::heuristic_2d::Grid2d;
use super::index::{self, ChunkVec, Probe, StateIndex};
use super::obstacles::Obstacles;
use super::open::OpenList;
use super::plan::PlanEdge;
use super::query::SearchConfig;
use super::state::{LatticeState, StateKey};
use crate::primitive::free_space::FreeSpaceTable;

/// Search node: 24 bytes.
#[derive(Debug, Clone, Copy)]
struct Node {
    key: u64,
    g: f64,
    parent: u32,
    /// Low 24 bits: edge index (into `LatticeGraph::edges`); high 8 bits: the iteration in which
    /// the node was last expanded (0: never).
    edge_stamp: u32,
}

const EDGE_MASK: u32 = 0x00ff_ffff;
/// Most edges a lattice may have for a node to name its edge.
pub(super) const MAX_EDGES: usize = EDGE_MASK as usize;
const NO_PARENT: u32 = u32::MAX;

impl Node {
    #[inline]
    fn stamp(&self) -> u8 {
        (self.edge_stamp >> 24) as u8
    }
    #[inline]
    fn set_stamp(&mut self, s: u8) {
        self.edge_stamp = (self.edge_stamp & EDGE_MASK) | (u32::from(s) << 24);
    }
}

/// Open-list entry, as the 128-bit key of [`OpenList`] (smallest first): ordered by f, then
/// g descending, then creation order (node index): deterministic, as node indices follow the
/// (deterministic) order states are made in. `f` is the exact f64 (as bits: non-negative, so
/// ordered like the value); `g` is f32 bits, used for tie-breaking and to recognise stale
/// entries (an entry whose g no longer matches its node's). Two g values equal in f32 could
/// let a stale entry pass; it then expands the node with its current g, which is still
/// correct, and is rare.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct OpenEntry {
    f: u64,
    g: u32,
    idx: u32,
}

#[inline]
fn g32(g: f64) -> u32 {
    (g as f32).to_bits()
}

impl OpenEntry {
    #[inline(always)]
    fn key(self) -> u128 {
        u128::from(self.f) << 64 | u128::from(!self.g) << 32 | u128::from(self.idx)
    }
    #[inline(always)]
    fn from_key(k: u128) -> Self {
        Self {
            f: (k >> 64) as u64,
            g: !((k >> 32) as u32),
            idx: k as u32,
        }
    }
}

/// Why [`Run::improve`] returned.
pub(super) enum Stop {
    /// A goal was reached at no more than the smallest f in OPEN.
    Done,
    /// OPEN ran empty.
    Exhausted,
    /// A budget ran out.
    Budget(Budget),
    /// The cancellation flag was raised.
    Cancelled,
}

/// A search in progress: what it searches on, its nodes (parents and costs), the index from
/// states to nodes, OPEN and INCONS, ε and the counters. ARA* iterations reuse one run.
pub(super) struct Run<'s, 'a, O: Obstacles> {
    lattice: &'a LatticeGraph,
    obstacles: &'a O,
    table: Option<&'a FreeSpaceTable>,
    /// The goal's 2D heuristic (from the cache).
    pub(super) grid: &'s mut Grid2d,
    pub(super) goal: Goal,
    nodes: ChunkVec<Node>,
    index: StateIndex,
    open: OpenList,
    incons: Vec<u32>,
    pub(super) eps: f64,
    /// The iteration (1 for the first; stamps mark nodes expanded in it).
    pub(super) iter: u8,
    /// Re-open closed nodes whose cost improves (A*, weighted A*, ARA*'s ε = 1 iteration);
    /// otherwise they go to INCONS.
    pub(super) reopen: bool,
    pub(super) expansions: u64,
    pub(super) generated: u64,
    /// The cheapest goal node found so far: its cost and index.
    pub(super) best_goal: Option<(f64, u32)>,
    /// The f up to which a state's heuristic must be exact: the 2D heuristic of a state
    /// reached at cost `g` is settled up to `(h_limit − g) / ε` (see [`Grid2d::value`]); past
    /// that a lower bound does (the state is not expanded before f reaches it, and it is
    /// looked at again when popped). The largest f popped so far plus [`Self::h_pad`].
    pub(super) h_limit: f64,
    /// How far past the search front the 2D heuristic settles: two median edges, so that a
    /// state popped with a bound is pushed back at least that much further.
    pub(super) h_pad: f64,
    started: Instant,
    cfg: &'s SearchConfig,
    check_mask: u64,
    /// `cfg.max_states`, or no limit.
    max_states: usize,
    /// With a memory budget: bytes one check interval can add to the arrays at most, beyond
    /// one doubling of what they hold (see [`Self::over_memory`]).
    growth_floor_bytes: usize,
}

/// Bytes a new state can cost at most while no array doubles: its node, an OPEN entry per
/// push and its index entry (a page of the paged index is counted in the fixed part).
const STATE_BYTES_BOUND: usize = size_of::<Node>() + 2 * size_of::<u128>() + 16;

/// The fixed part of the growth allowance: a new chunk of nodes and of index pages, and the
/// first buckets of OPEN.
const GROWTH_FIXED_BYTES: usize = 1 << 20;

/// The width, in cost, of a bucket of the open list: 1/32 of the median edge cost. Measured
/// (`cargo bench --bench planning`, `--bench crossing`): 1/8 to 1/128 are within a few per
/// cent of each other; widths from the cheapest edge, which can be 30 times below the median
/// (gunnerus), made the bundled replans 5-15 % slower.
fn open_bucket_cost(lattice: &LatticeGraph) -> f64 {
    lattice.median_edge_cost() / 32.0
}

/// `max(h_2d, h_table, h_euclid)` at a state (`table`: the free-space table, used when the
/// goal has table seeds).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn h_value<O: Obstacles>(
    lattice: &LatticeGraph,
    obstacles: &O,
    table: Option<&FreeSpaceTable>,
    grid: &mut Grid2d,
    goal: &Goal,
    col: i32,
    row: i32,
    local: u16,
    limit: f64,
) -> f64 {
    let h2 = grid.value(lattice, obstacles, col, row, limit);
    if h2.is_infinite() {
        return h2;
    }
    let l = usize::from(local);
    let h2 = goal.transitions.with_2d(l, h2);
    let (dxc, dyc) = (col - goal.cell[0], row - goal.cell[1]);
    let d_cell = f64::from(dxc * dxc + dyc * dyc).sqrt();
    let d_region = if goal.tol_cells > 0.0 {
        let (px, py) = (
            f64::from(col) - goal.point[0],
            f64::from(row) - goal.point[1],
        );
        d_cell.min((px * px + py * py).sqrt() - goal.tol_cells)
    } else {
        d_cell
    };
    let mut h = h2.max(goal.transitions.with_distance(l, d_region));
    if !goal.table_seeds.is_empty()
        && let Some(t) = table
    {
        // The cheapest way into any goal state at any goal cell; a cell outside the
        // table's window bounds nothing.
        let mut best = f64::INFINITY;
        'seeds: for seed in &goal.table_seeds {
            for &g in &goal.locals {
                match t.lookup(col - seed[0], row - seed[1], local, g) {
                    Some(v) => best = best.min(v),
                    None => {
                        best = 0.0;
                        break 'seeds;
                    }
                }
            }
        }
        if best.is_finite() {
            h = h.max(best);
        }
    }
    h
}

impl<'s, 'a, O: Obstacles> Run<'s, 'a, O> {
    /// A run with no nodes yet, at ε `eps` (re-opening if `reopen`), started at `started`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        lattice: &'a LatticeGraph,
        obstacles: &'a O,
        table: Option<&'a FreeSpaceTable>,
        grid: &'s mut Grid2d,
        goal: Goal,
        cfg: &'s SearchConfig,
        eps: f64,
        reopen: bool,
        started: Instant,
    ) -> Self {
        Self {
            lattice,
            obstacles,
            table,
            grid,
            goal,
            nodes: ChunkVec::new(),
            index: StateIndex::new(
                obstacles.width(),
                obstacles.height(),
                lattice.cells_per_lattice_cell(),
                lattice.local_count(),
            ),
            open: OpenList::new(open_bucket_cost(lattice)),
            incons: Vec::new(),
            eps,
            iter: 1,
            reopen,
            expansions: 0,
            generated: 0,
            best_goal: None,
            h_limit: f64::INFINITY,
            h_pad: 2.0 * lattice.median_edge_cost(),
            started,
            cfg,
            check_mask: u64::from(cfg.check_interval.max(1).next_power_of_two()) - 1,
            max_states: cfg.max_states.unwrap_or(usize::MAX),
            growth_floor_bytes: if cfg.max_memory_bytes.is_some() {
                let degree = (0..lattice.local_count())
                    .map(|l| lattice.edges_from(l as u16).len())
                    .max()
                    .unwrap_or(0);
                let interval = cfg.check_interval.max(1).next_power_of_two() as usize;
                GROWTH_FIXED_BYTES + interval * degree * STATE_BYTES_BOUND
            } else {
                0
            },
        }
    }

    /// Makes the start node (index 0) for `key`; the run must have no node yet.
    pub(super) fn add_start(&mut self, key: StateKey) {
        let key0 = key.0;
        self.nodes.push(Node {
            key: key0,
            g: 0.0,
            parent: NO_PARENT,
            edge_stamp: EDGE_MASK,
        });
        // The index is new, so the start is vacant.
        if let Probe::Vacant(place) = self.index.probe(key0, 0.0, |_| key0, |_| 0.0) {
            self.index.insert(place, 0, 0.0, |_| key0);
        }
    }

    /// Opens the start node, whose heuristic is `h0`.
    pub(super) fn open_start(&mut self, h0: f64) {
        self.open.push(
            OpenEntry {
                f: (self.eps * h0).to_bits(),
                g: g32(0.0),
                idx: 0,
            }
            .key(),
        );
    }

    /// Number of nodes (states stored).
    pub(super) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The heuristic at a state reached at cost `g`, settling the 2D heuristic up to
    /// [`Self::h_limit`].
    #[inline]
    pub(super) fn h(&mut self, col: i32, row: i32, local: u16, g: f64) -> f64 {
        // What the transitions add is known: the 2D part need only be exact up to the rest.
        let limit = ((self.h_limit - g) / self.eps - self.goal.transitions.rel[usize::from(local)])
            .max(0.0);
        h_value(
            self.lattice,
            self.obstacles,
            self.table,
            self.grid,
            &self.goal,
            col,
            row,
            local,
            limit,
        )
    }

    fn cancelled(&self) -> bool {
        self.cfg
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
    }

    /// Why the search must stop now, if it must: the cancellation flag or the clock.
    pub(super) fn interrupted(&self) -> Option<Stop> {
        if self.cancelled() {
            Some(Stop::Cancelled)
        } else if self
            .cfg
            .time_budget
            .is_some_and(|t| self.started.elapsed() >= t)
        {
            Some(Stop::Budget(Budget::Time))
        } else {
            None
        }
    }

    /// The error for a search stopped by `stop` before it found a solution.
    pub(super) fn failure(&self, stop: &Stop) -> SearchError {
        match stop {
            Stop::Cancelled => SearchError::Cancelled {
                expansions: self.expansions,
            },
            Stop::Budget(budget) => SearchError::BudgetExhausted {
                budget: *budget,
                expansions: self.expansions,
                states_stored: self.node_count(),
                elapsed_s: self.started.elapsed().as_secs_f64(),
            },
            Stop::Done | Stop::Exhausted => SearchError::NoPath {
                expansions: self.expansions,
            },
        }
    }

    /// The error for a search whose 2D heuristic stopped settling (its set-up was
    /// interrupted by the flag or the clock) before it started expanding.
    pub(super) fn interruption(&self) -> SearchError {
        if self.cancelled() {
            self.failure(&Stop::Cancelled)
        } else {
            self.failure(&Stop::Budget(Budget::Time))
        }
    }

    /// The memory budget's stop, if what the search holds (its arrays and the 2D
    /// heuristic's distances) plus what it may allocate before the next check could pass
    /// `cfg.max_memory_bytes`: one doubling of every array (a `Vec` or hash table grows by
    /// doubling, the chunked ones by less) or, while they are small, what one check interval
    /// of new states can take.
    pub(super) fn over_memory(&self) -> Option<Stop> {
        let limit = self.cfg.max_memory_bytes?;
        let arrays = self.memory_bytes();
        let held = arrays + self.grid.distance_bytes();
        let growth = arrays.max(self.growth_floor_bytes);
        (held.saturating_add(growth) > limit).then_some(Stop::Budget(Budget::Memory {
            limit_bytes: limit,
            held_bytes: held,
        }))
    }

    pub(super) fn memory_bytes(&self) -> usize {
        self.nodes.capacity_bytes()
            + self.index.memory_bytes()
            + self.open.capacity_bytes()
            + self.incons.capacity() * size_of::<u32>()
    }

    /// Expands nodes until a goal is proven reached at the current ε, OPEN runs empty, the
    /// budget runs out or the search is cancelled.
    pub(super) fn improve(&mut self) -> Stop {
        let lattice = self.lattice;
        let obstacles = self.obstacles;
        let (w, h) = (obstacles.width(), obstacles.height());
        let r = lattice.resolution_m();
        let cm = lattice.cost_model();
        let (prox_w, prox_d) = (cm.proximity_weight, cm.proximity_distance_m);
        // Edges tested and priced by cell cost (a graded map, SBPL's polygon test) or by
        // swath occupancy.
        let graded = lattice.prices_cells(obstacles);
        let nav2 = cm.nav2.is_some();
        loop {
            if self.expansions & self.check_mask == 0 {
                if self.grid.interrupted {
                    self.grid.interrupted = false;
                    return if self.cancelled() {
                        Stop::Cancelled
                    } else {
                        Stop::Budget(Budget::Time)
                    };
                }
                if let Some(stop) = self.interrupted().or_else(|| self.over_memory()) {
                    return stop;
                }
            }
            if let Some(m) = self.cfg.max_expansions
                && self.expansions >= m
            {
                return Stop::Budget(Budget::Expansions);
            }
            let Some(top) = self.open.peek().map(OpenEntry::from_key) else {
                return Stop::Exhausted;
            };
            let f_top = f64::from_bits(top.f);
            if let Some((gc, _)) = self.best_goal
                && gc <= f_top
            {
                return Stop::Done;
            }
            self.open.pop();
            if let Some(next) = self.open.peek() {
                // Most likely the next node to expand.
                let i = OpenEntry::from_key(next).idx as usize;
                if let Some(n) = self.nodes.get(i) {
                    index::prefetch(n);
                }
            }
            let idx = top.idx;
            let node = self.nodes[idx as usize];
            if g32(node.g) != top.g || node.stamp() == self.iter {
                continue;
            }
            let key = StateKey(node.key);
            let (col, row, local) = (key.col(), key.row(), key.local());
            if self.goal.contains(col, row, local) {
                continue;
            }
            if f_top + self.h_pad > self.h_limit {
                self.h_limit = f_top + self.h_pad;
            }
            // A 2D heuristic that was a bound when the state was pushed may be known better
            // now: push the state back if it is (its f then exceeds the front).
            let g = node.g;
            let h2 = self.grid.value(
                lattice,
                obstacles,
                col,
                row,
                ((self.h_limit - g) / self.eps - self.goal.transitions.rel[usize::from(local)])
                    .max(0.0),
            );
            if h2.is_infinite() {
                continue;
            }
            let f_now = g + self.eps * self.goal.transitions.with_2d(usize::from(local), h2);
            if f_now.is_infinite() {
                continue;
            }
            if f_now > f_top {
                self.open.push(
                    OpenEntry {
                        f: f_now.to_bits(),
                        g: top.g,
                        idx,
                    }
                    .key(),
                );
                continue;
            }
            self.nodes[idx as usize].set_stamp(self.iter);
            self.expansions += 1;
            let clearance = obstacles.clearance_cells(col, row);
            let clearance = if clearance.is_nan() { 0.0 } else { clearance };
            let cost_clearance = if graded {
                let c = obstacles.cost_clearance_cells(col, row);
                if c.is_nan() { 0.0 } else { c }
            } else {
                clearance
            };
            let edge_base = lattice.edge_offset(local);
            let edges = lattice.edges_from(local);
            for (j, e) in edges.iter().enumerate() {
                if col + e.bbox[0] < 0
                    || row + e.bbox[1] < 0
                    || col + e.bbox[2] >= w
                    || row + e.bbox[3] >= h
                {
                    continue;
                }
                let (nc, nr) = (col + e.dx, row + e.dy);
                let mut penalty = 0.0;
                if prox_w > 0.0 && prox_d > 0.0 {
                    penalty = proximity_penalty(
                        obstacles,
                        clearance,
                        nc,
                        nr,
                        e.duration_s,
                        r,
                        prox_w,
                        prox_d,
                    );
                }
                // On a graded map this is a lower bound (cell cost 0) until the swath is read.
                let mut ng = g + (e.cost + penalty);
                let nkey = StateKey::pack(nc, nr, e.end_local).0;
                self.generated += 1;
                let nodes = &self.nodes;
                let probe =
                    self.index
                        .probe(nkey, ng, |i| nodes[i as usize].key, |i| nodes[i as usize].g);
                let edge_idx = (edge_base + j) as u32;
                // Most successors reach a state again at no lower cost: looking that up
                // before the swath check spares them the check, with the same result.
                if graded && !matches!(probe, Probe::NotBetter) {
                    let cc = lattice.edge_cell_cost(obstacles, col, row, e, cost_clearance);
                    if cc == super::obstacles::BLOCKED {
                        continue;
                    }
                    if cc > 0 {
                        ng = g + (e.cost * lattice.edge_cell_multiplier(e, cc) + penalty);
                        if let Probe::Better(ni, _) = probe
                            && ng >= self.nodes[ni as usize].g
                        {
                            continue;
                        }
                    }
                }
                // Under Nav2's rule, a state the same state in the other turning class
                // dominates is not stored (see `LatticeGraph::turn_class_sibling`).
                if nav2
                    && !matches!(probe, Probe::NotBetter)
                    && let Some((other, slack)) =
                        lattice.turn_class_sibling(e.end_local, obstacles.graded())
                {
                    let okey = StateKey::pack(nc, nr, other).0;
                    let nodes = &self.nodes;
                    let sibling = self.index.probe(
                        okey,
                        ng - slack,
                        |i| nodes[i as usize].key,
                        |i| nodes[i as usize].g,
                    );
                    if matches!(sibling, Probe::NotBetter) {
                        continue;
                    }
                }
                let ni = match probe {
                    Probe::NotBetter => continue,
                    _ if !graded
                        && clearance <= e.reach
                        && !lattice.swath_free(obstacles, col, row, e) =>
                    {
                        continue;
                    }
                    Probe::Better(ni, place) => {
                        self.index.lower(place, ng);
                        let n = &mut self.nodes[ni as usize];
                        n.g = ng;
                        n.parent = idx;
                        n.edge_stamp = (n.edge_stamp & !EDGE_MASK) | edge_idx;
                        if n.stamp() == self.iter {
                            if self.reopen {
                                n.set_stamp(0);
                            } else {
                                self.incons.push(ni);
                                self.note_goal(nc, nr, e.end_local, ng, ni);
                                continue;
                            }
                        }
                        ni
                    }
                    Probe::Vacant(_) if self.nodes.len() >= self.max_states => {
                        // Stop before the store grows past the budget (the states already
                        // stored keep the best goal found so far, if any).
                        return Stop::Budget(Budget::States);
                    }
                    Probe::Vacant(place) => {
                        let new_idx = self.nodes.len() as u32;
                        let nodes = &self.nodes;
                        self.index
                            .insert(place, new_idx, ng, |i| nodes[i as usize].key);
                        self.nodes.push(Node {
                            key: nkey,
                            g: ng,
                            parent: idx,
                            edge_stamp: edge_idx,
                        });
                        new_idx
                    }
                };
                let hv = self.h(nc, nr, e.end_local, ng);
                if hv.is_infinite() {
                    // Cannot reach the goal: keep the node (so it is not re-evaluated) but
                    // never open it.
                    continue;
                }
                self.open.push(
                    OpenEntry {
                        f: (ng + self.eps * hv).to_bits(),
                        g: g32(ng),
                        idx: ni,
                    }
                    .key(),
                );
                self.note_goal(nc, nr, e.end_local, ng, ni);
            }
        }
    }

    #[inline]
    fn note_goal(&mut self, col: i32, row: i32, local: u16, g: f64, ni: u32) {
        if self.goal.contains(col, row, local) && self.best_goal.is_none_or(|(b, _)| g < b) {
            self.best_goal = Some((g, ni));
        }
    }

    /// `cost / min(g + h over OPEN ∪ INCONS)`, at least 1; for an iteration that ended
    /// (`finished`) with re-opening, also at most ε. `quick`: the search is out of time
    /// (or cancelled), so OPEN is bounded by its smallest key alone (`g + h ≥ (g + ε·h)/ε`),
    /// a looser bound that costs no walk over OPEN (millions of entries on a large map).
    pub(super) fn bound(&mut self, cost: f64, exhausted: bool, finished: bool, quick: bool) -> f64 {
        if exhausted && self.reopen {
            return 1.0;
        }
        let mut lb = f64::INFINITY;
        if quick {
            if let Some(top) = self.open.peek() {
                lb = f64::from_bits(OpenEntry::from_key(top).f) / self.eps.max(1.0);
            }
        } else {
            let entries: Vec<OpenEntry> = self.open.iter().map(OpenEntry::from_key).collect();
            for e in entries {
                let n = self.nodes[e.idx as usize];
                if g32(n.g) != e.g || n.stamp() == self.iter {
                    continue;
                }
                let k = StateKey(n.key);
                lb = lb.min(n.g + self.h(k.col(), k.row(), k.local(), n.g));
            }
        }
        for i in self.incons.clone() {
            let n = self.nodes[i as usize];
            let k = StateKey(n.key);
            lb = lb.min(n.g + self.h(k.col(), k.row(), k.local(), n.g));
        }
        let mut b = if lb >= cost || lb.is_infinite() {
            1.0
        } else if lb > 0.0 {
            cost / lb
        } else {
            f64::INFINITY
        };
        if self.reopen && finished {
            b = b.min(self.eps);
        }
        b.max(1.0)
    }

    /// Moves INCONS into OPEN, re-keys OPEN with the new ε and starts a new iteration.
    /// Returns false, leaving the run unfit to go on, if the flag or the clock stops it
    /// midway: the walk over OPEN (millions of entries on a large map) is checked every
    /// 4096 entries, so that a budget holds here too.
    pub(super) fn next_iteration(&mut self) -> bool {
        // Each node once (OPEN may hold stale duplicates, INCONS overlaps it), marked in a
        // bit set rather than sorted: the new OPEN pops in key order (f, g, index), whatever
        // order its keys come in, so no sort is needed for a deterministic search.
        let mut seen = vec![0u64; self.nodes.len().div_ceil(64)];
        let mut first = |i: u32| {
            let (word, bit) = (i as usize / 64, i % 64);
            let new = seen[word] >> bit & 1 == 0;
            seen[word] |= 1 << bit;
            new
        };
        let mut ids: Vec<u32> = Vec::with_capacity(self.open.len() + self.incons.len());
        for e in self.open.take_all().into_iter().map(OpenEntry::from_key) {
            let n = &self.nodes[e.idx as usize];
            if g32(n.g) == e.g && n.stamp() != self.iter && first(e.idx) {
                ids.push(e.idx);
            }
        }
        for i in std::mem::take(&mut self.incons) {
            if first(i) {
                ids.push(i);
            }
        }
        self.iter += 1;
        let mut entries = Vec::with_capacity(ids.len());
        for (k, i) in ids.into_iter().enumerate() {
            if k % 4096 == 4095 && self.interrupted().is_some() {
                return false;
            }
            let n = self.nodes[i as usize];
            let key = StateKey(n.key);
            let hv = self.h(key.col(), key.row(), key.local(), n.g);
            if hv.is_finite() {
                entries.push(
                    OpenEntry {
                        f: (n.g + self.eps * hv).to_bits(),
                        g: g32(n.g),
                        idx: i,
                    }
                    .key(),
                );
            }
        }
        self.open = OpenList::from_keys(open_bucket_cost(self.lattice), entries);
        true
    }

    /// The path to a node by parent pointers, and its cost recomputed edge by edge. (In
    /// ARA*, a closed node whose cost improves is re-parented but its descendants keep their
    /// costs until it is re-expanded, so the path can be cheaper than the node's `g`.)
    pub(super) fn path(&self, goal_idx: u32) -> (Vec<PlanEdge>, LatticeState, f64) {
        let l = self.lattice;
        let obstacles = self.obstacles;
        let cm = l.cost_model();
        let mut edges = Vec::new();
        let mut i = goal_idx;
        let goal_state = l.unpack(StateKey(self.nodes[i as usize].key));
        let mut costs = Vec::new();
        while self.nodes[i as usize].parent != NO_PARENT && edges.len() <= self.nodes.len() {
            let n = self.nodes[i as usize];
            let p = self.nodes[n.parent as usize];
            let e = &l.edges()[(n.edge_stamp & EDGE_MASK) as usize];
            let ps = l.unpack(StateKey(p.key));
            let mut c = e.cost;
            if l.prices_cells(obstacles) {
                let cc = l.edge_cell_cost(obstacles, ps.col, ps.row, e, 0.0);
                if cc > 0 {
                    c = e.cost * l.edge_cell_multiplier(e, cc);
                }
            }
            if cm.proximity_weight > 0.0 && cm.proximity_distance_m > 0.0 {
                let cl = obstacles.clearance_cells(ps.col, ps.row);
                let cl = if cl.is_nan() { 0.0 } else { cl };
                c += proximity_penalty(
                    obstacles,
                    cl,
                    ps.col + e.dx,
                    ps.row + e.dy,
                    e.duration_s,
                    l.resolution_m(),
                    cm.proximity_weight,
                    cm.proximity_distance_m,
                );
            }
            costs.push(c);
            edges.push(PlanEdge {
                state: ps,
                primitive: e.primitive,
            });
            i = n.parent;
        }
        edges.reverse();
        // Sum in path order, as g accumulates.
        let cost = costs.iter().rev().fold(0.0, |a, &c| a + c);
        (edges, goal_state, cost)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_list_orders_by_f_then_deeper_g_then_creation() {
        let e = |f: f64, g: f64, idx| OpenEntry {
            f: f.to_bits(),
            g: g32(g),
            idx,
        };
        let mut heap = OpenList::new(1.0);
        for x in [
            e(2.0, 1.0, 0),
            e(1.0, 0.5, 5),
            e(1.0, 0.7, 9),
            e(1.0, 0.7, 3),
            e(3.0, 0.0, 1),
        ] {
            heap.push(x.key());
            assert_eq!(OpenEntry::from_key(x.key()), x);
        }
        let order: Vec<u32> =
            std::iter::from_fn(|| heap.pop().map(|x| OpenEntry::from_key(x).idx)).collect();
        assert_eq!(order, vec![3, 9, 5, 0, 1]);
        assert_eq!(size_of::<Node>(), 24);
    }
}
