//! The search: queries, configuration, the A* / weighted A* / ARA* engine, and plans.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::time::{Duration, Instant};

use crate::lattice::heading::angle_difference;
use crate::primitive::{PrimitiveSet, StartState};

use super::heuristic::{FreeSpaceTable, GoalKey, Grid2d, HeuristicCache};
use super::index::{ChunkVec, Probe, StateIndex};
use super::lattice::{Lattice, LatticeState, StateKey};
use super::open::OpenList;
use super::{Obstacles, SearchError};

/// A continuous pose in the lattice frame: metres, with cell `(i, j)` centred on
/// `(i·r, j·r)`; heading counter-clockwise from +x (east).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseQuery {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_rad: f64,
    pub speed_m_s: f64,
    pub curvature_1_m: f64,
}

impl PoseQuery {
    /// A pose with zero curvature.
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64, speed_m_s: f64) -> Self {
        Self {
            x_m,
            y_m,
            heading_rad,
            speed_m_s,
            curvature_1_m: 0.0,
        }
    }
}

/// The goal: a pose and tolerances. A state is a goal if its speed level is the one nearest
/// the goal speed (any curvature level), its heading is the nearest to the goal heading or
/// within `heading_tolerance_rad` of it, and its cell is the nearest to the goal point or has
/// its centre within `position_tolerance_m` of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalQuery {
    pub pose: PoseQuery,
    pub position_tolerance_m: f64,
    pub heading_tolerance_rad: f64,
}

impl GoalQuery {
    /// A goal without tolerance (the snapped lattice state, any curvature level).
    pub fn exact(pose: PoseQuery) -> Self {
        Self {
            pose,
            position_tolerance_m: 0.0,
            heading_tolerance_rad: 0.0,
        }
    }
}

/// A planning query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    pub start: PoseQuery,
    pub goal: GoalQuery,
}

/// Which search to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SearchMode {
    /// A*: optimal (with re-opening, so an admissible heuristic suffices).
    AStar,
    /// Weighted A* (`f = g + ε·h`, ε ≥ 1, with re-opening): cost ≤ ε × optimal.
    Weighted { epsilon: f64 },
    /// ARA*: weighted A* from `initial_epsilon`, lowering ε by `decrement` after each
    /// solution down to 1, reusing the search (INCONS); the best solution so far is returned
    /// when the budget runs out.
    Anytime {
        initial_epsilon: f64,
        decrement: f64,
    },
}

/// Search configuration.
#[derive(Debug, Clone)]
pub struct SearchConfig {
    pub mode: SearchMode,
    /// Stop after this many expansions.
    pub max_expansions: Option<u64>,
    /// Stop after this much wall time (checked every `check_interval` expansions).
    pub time_budget: Option<Duration>,
    /// Raised by another thread to stop the search (checked every `check_interval`).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Use the planner's free-space table (if it has one and the goal has no position
    /// tolerance).
    pub use_table: bool,
    /// Expansions between checks of the clock and the cancellation flag (rounded up to a
    /// power of two).
    pub check_interval: u32,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            mode: SearchMode::AStar,
            max_expansions: None,
            time_budget: None,
            cancel: None,
            use_table: true,
            check_interval: 1024,
        }
    }
}

/// How far the snapped lattice state is from the requested pose (lattice − requested).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SnapOffset {
    pub dx_m: f64,
    pub dy_m: f64,
    pub dheading_rad: f64,
    pub dspeed_m_s: f64,
}

/// One step of a plan: the state it starts from and the primitive (index in the set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanEdge {
    pub state: LatticeState,
    pub primitive: u32,
}

/// A dense sample along a plan (metres, lattice frame; radians; seconds from the start).
pub type PathSample = crate::primitive::Pose;

/// A solution and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub edges: Vec<PlanEdge>,
    pub start: LatticeState,
    /// The goal state reached.
    pub goal: LatticeState,
    pub cost: f64,
    pub expansions: u64,
    /// Successors inside the map that were looked up (an edge is checked for collision only
    /// when it would improve its end state).
    pub generated: u64,
    pub planning_time_s: f64,
    /// Proven bound: `cost ≤ epsilon_bound × optimal cost`.
    pub epsilon_bound: f64,
    /// Search iterations (ARA*: one per ε).
    pub iterations: u32,
    pub start_snap: SnapOffset,
    pub goal_snap: SnapOffset,
    /// States stored by the search (generated and kept).
    pub states_stored: usize,
    /// Memory held by the search structures (nodes, hash table, open list, INCONS).
    pub memory_bytes: usize,
    resolution_m: f64,
    start_sample: PathSample,
}

impl Plan {
    /// Memory per stored state.
    pub fn bytes_per_state(&self) -> f64 {
        self.memory_bytes as f64 / self.states_stored.max(1) as f64
    }

    /// Dense samples: the primitives' poses offset by each edge's start cell, times
    /// accumulated (each primitive's last pose time is added to the clock). A plan without
    /// edges gives the start state alone.
    pub fn samples(&self, set: &PrimitiveSet) -> Vec<PathSample> {
        let r = self.resolution_m;
        let mut out = Vec::new();
        let mut t0 = 0.0;
        for (k, e) in self.edges.iter().enumerate() {
            let Some(p) = set.primitives.get(e.primitive as usize) else {
                continue;
            };
            let (ox, oy) = (f64::from(e.state.col) * r, f64::from(e.state.row) * r);
            for (i, q) in p.poses.iter().enumerate() {
                if i == 0 && k > 0 {
                    continue;
                }
                out.push(PathSample {
                    x_m: ox + q.x_m,
                    y_m: oy + q.y_m,
                    heading_rad: q.heading_rad,
                    curvature_1_m: q.curvature_1_m,
                    speed_m_s: q.speed_m_s,
                    t_s: t0 + q.t_s,
                });
            }
            t0 += p.poses.last().map_or(p.duration_s, |q| q.t_s);
        }
        if out.is_empty() {
            out.push(self.start_sample);
        }
        out
    }
}

/// A lattice on a map, optionally with a free-space table.
#[derive(Debug, Clone, Copy)]
pub struct Planner<'a, O: Obstacles> {
    lattice: &'a Lattice,
    obstacles: &'a O,
    table: Option<&'a FreeSpaceTable>,
}

/// Search node: 24 bytes.
#[derive(Debug, Clone, Copy)]
struct Node {
    key: u64,
    g: f64,
    parent: u32,
    /// Low 24 bits: edge index (into `Lattice::edges`); high 8 bits: the iteration in which
    /// the node was last expanded (0: never).
    edge_stamp: u32,
}

const EDGE_MASK: u32 = 0x00ff_ffff;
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

/// The goal region, as the search tests it.
struct Goal {
    cell: [i32; 2],
    /// Goal point in cells.
    point: [f64; 2],
    tol_cells: f64,
    is_goal_local: Vec<bool>,
    locals: Vec<u16>,
    /// The goal cells the free-space table is looked up from (empty: no table).
    table_seeds: Vec<[i32; 2]>,
}

impl Goal {
    #[inline]
    fn contains(&self, col: i32, row: i32, local: u16) -> bool {
        self.is_goal_local[usize::from(local)] && self.cell_in(col, row)
    }
    #[inline]
    fn cell_in(&self, col: i32, row: i32) -> bool {
        if col == self.cell[0] && row == self.cell[1] {
            return true;
        }
        if self.tol_cells <= 0.0 {
            return false;
        }
        let (dx, dy) = (
            f64::from(col) - self.point[0],
            f64::from(row) - self.point[1],
        );
        dx * dx + dy * dy <= self.tol_cells * self.tol_cells
    }
}

enum Stop {
    Done,
    Exhausted,
    Budget,
    Cancelled,
}

struct Search<'s, 'a, O: Obstacles> {
    planner: &'s Planner<'a, O>,
    grid: &'s mut Grid2d,
    goal: Goal,
    nodes: ChunkVec<Node>,
    index: StateIndex,
    open: OpenList,
    incons: Vec<u32>,
    eps: f64,
    iter: u8,
    reopen: bool,
    expansions: u64,
    generated: u64,
    best_goal: Option<(f64, u32)>,
    h_limit: f64,
    started: Instant,
    cfg: &'s SearchConfig,
    check_mask: u64,
}

impl<'a, O: Obstacles> Planner<'a, O> {
    /// A planner for `lattice` on `obstacles`; the map's cell size must be the lattice's
    /// [`Lattice::resolution_m`] (the swath resolution), relative 1e-9.
    pub fn new(lattice: &'a Lattice, obstacles: &'a O) -> Result<Self, SearchError> {
        let (a, b) = (lattice.resolution_m(), obstacles.resolution_m());
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) || a.is_nan() || b.is_nan() {
            return Err(SearchError::ResolutionMismatch {
                lattice_m: a,
                map_m: b,
            });
        }
        if obstacles.width() <= 0
            || obstacles.height() <= 0
            || obstacles.width() >= StateKey::COORD_LIMIT
            || obstacles.height() >= StateKey::COORD_LIMIT
        {
            return Err(SearchError::InvalidInput {
                field: "map size",
                value: format!("{}×{}", obstacles.width(), obstacles.height()),
                reason: "each side must be between 1 and 2^24 − 1 cells",
            });
        }
        if lattice.edges().len() > EDGE_MASK as usize {
            return Err(SearchError::InvalidSet("more than 2^24 primitives".into()));
        }
        Ok(Self {
            lattice,
            obstacles,
            table: None,
        })
    }

    /// Adds a free-space table, which must have been computed for this lattice.
    pub fn with_table(mut self, table: &'a FreeSpaceTable) -> Result<Self, SearchError> {
        if table.fingerprint() != self.lattice.fingerprint() {
            return Err(SearchError::InvalidInput {
                field: "table",
                value: format!("fingerprint {:#x}", table.fingerprint()),
                reason: "computed for another lattice or cost model",
            });
        }
        self.table = Some(table);
        Ok(self)
    }

    /// The lattice.
    pub fn lattice(&self) -> &'a Lattice {
        self.lattice
    }

    fn snap(
        &self,
        p: &PoseQuery,
        field: &'static str,
    ) -> Result<([i64; 2], StartState, SnapOffset), SearchError> {
        let l = self.lattice;
        if ![p.x_m, p.y_m, p.heading_rad, p.speed_m_s, p.curvature_1_m]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(SearchError::InvalidInput {
                field,
                value: format!("{p:?}"),
                reason: "pose values must be finite",
            });
        }
        // Round to the nearest lattice point, in map cells.
        let r = l.resolution_m();
        let (rl, m) = (
            l.lattice_resolution_m(),
            f64::from(l.cells_per_lattice_cell()),
        );
        let col = (p.x_m / rl).round() * m;
        let row = (p.y_m / rl).round() * m;
        let clamp = |v: f64| v.clamp(-9.0e18, 9.0e18) as i64;
        let heading = l.headings().nearest(p.heading_rad);
        let nearest = |vals: &[f64], v: f64| {
            let mut best = (f64::INFINITY, 0usize);
            for (i, &x) in vals.iter().enumerate() {
                if (x - v).abs() < best.0 {
                    best = ((x - v).abs(), i);
                }
            }
            best.1
        };
        let speed = nearest(l.speeds(), p.speed_m_s);
        let curvature = nearest(&l.curvatures()[speed], p.curvature_1_m);
        let state = StartState {
            heading: heading as u16,
            curvature: curvature as u8,
            speed: speed as u8,
        };
        let off = SnapOffset {
            dx_m: col * r - p.x_m,
            dy_m: row * r - p.y_m,
            dheading_rad: angle_difference(l.headings().angle_rad(heading), p.heading_rad),
            dspeed_m_s: l.speeds()[speed] - p.speed_m_s,
        };
        Ok(([clamp(col), clamp(row)], state, off))
    }

    fn in_map(&self, c: [i64; 2]) -> bool {
        c[0] >= 0
            && c[1] >= 0
            && c[0] < i64::from(self.obstacles.width())
            && c[1] < i64::from(self.obstacles.height())
    }

    fn first_collision(&self, col: i32, row: i32, cells: &[[i16; 2]]) -> Option<[i32; 2]> {
        cells.iter().find_map(|&[dx, dy]| {
            let c = [col + i32::from(dx), row + i32::from(dy)];
            self.obstacles.occupied(c[0], c[1]).then_some(c)
        })
    }

    fn build_goal(&self, q: &GoalQuery) -> Result<(Goal, SnapOffset), SearchError> {
        for (field, v) in [
            ("position_tolerance_m", q.position_tolerance_m),
            ("heading_tolerance_rad", q.heading_tolerance_rad),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SearchError::InvalidInput {
                    field,
                    value: format!("{v}"),
                    reason: "must be finite and ≥ 0",
                });
            }
        }
        let (cell, snapped, off) = self.snap(&q.pose, "goal")?;
        if !self.in_map(cell) {
            return Err(SearchError::GoalOffMap {
                cell,
                width: self.obstacles.width(),
                height: self.obstacles.height(),
            });
        }
        let cell = [cell[0] as i32, cell[1] as i32];
        let l = self.lattice;
        let mut is_goal_local = vec![false; l.local_count()];
        let mut locals = Vec::new();
        for k in 0..l.local_count() as u16 {
            let s = l.local_state(k);
            let heading_ok = s.heading == snapped.heading
                || angle_difference(
                    l.headings().angle_rad(usize::from(s.heading)),
                    q.pose.heading_rad,
                )
                .abs()
                    <= q.heading_tolerance_rad;
            if heading_ok && s.speed == snapped.speed && !l.edges_into(k).is_empty() {
                is_goal_local[usize::from(k)] = true;
                locals.push(k);
            }
        }
        if locals.is_empty() {
            return Err(SearchError::NoPrimitivesInto {
                heading: snapped.heading,
                speed: snapped.speed,
            });
        }
        let r = l.resolution_m();
        let goal = Goal {
            cell,
            point: [q.pose.x_m / r, q.pose.y_m / r],
            tol_cells: q.position_tolerance_m / r,
            is_goal_local,
            locals,
            table_seeds: Vec::new(),
        };
        if goal.tol_cells > 0.0 {
            if self.obstacles.occupied(cell[0], cell[1]) {
                return Err(SearchError::GoalInCollision { cell });
            }
        } else {
            let mut first = None;
            let mut any_free = false;
            for &k in &goal.locals {
                match self.first_collision(cell[0], cell[1], l.footprint(k)) {
                    Some(c) => {
                        first.get_or_insert(c);
                    }
                    None => any_free = true,
                }
            }
            if !any_free {
                return Err(SearchError::GoalInCollision {
                    cell: first.unwrap_or(cell),
                });
            }
        }
        Ok((goal, off))
    }

    fn goal_seeds(&self, goal: &Goal) -> Vec<[i32; 2]> {
        let mut seeds = vec![goal.cell];
        let m = self.lattice.cells_per_lattice_cell();
        if goal.tol_cells > 0.0 {
            let t = goal.tol_cells.ceil() as i32 + 1;
            let (pc, pr) = (goal.point[0].round() as i32, goal.point[1].round() as i32);
            for row in pr - t..=pr + t {
                for col in pc - t..=pc + t {
                    // Only lattice points hold states: other cells would seed the 2D
                    // heuristic on cells no state ever stands on (m² more work).
                    if (col, row) != (goal.cell[0], goal.cell[1])
                        && col.rem_euclid(m) == 0
                        && row.rem_euclid(m) == 0
                        && goal.cell_in(col, row)
                        && self.obstacles.in_map(col, row)
                    {
                        seeds.push([col, row]);
                    }
                }
            }
        }
        seeds
    }

    /// The goal cells to look the free-space table up from: every goal seed, so that the
    /// minimum over them bounds the cost to reach any (a goal tolerance of half a cell
    /// diagonal gives up to four). Too many would make each lookup dear: then none.
    fn table_seeds(&self, goal: &Goal, use_table: bool) -> Vec<[i32; 2]> {
        const MAX_TABLE_SEEDS: usize = 16;
        if !use_table || self.table.is_none() {
            return Vec::new();
        }
        let seeds = self.goal_seeds(goal);
        if seeds.len() > MAX_TABLE_SEEDS {
            return Vec::new();
        }
        seeds
    }

    fn goal_key(&self, goal: &Goal) -> GoalKey {
        GoalKey {
            cell: goal.cell,
            point_bits: [goal.point[0].to_bits(), goal.point[1].to_bits()],
            tolerance_bits: goal.tol_cells.to_bits(),
            map: [self.obstacles.width(), self.obstacles.height()],
            lattice: self.lattice.fingerprint(),
            relaxation: self.lattice.relaxation(),
        }
    }

    /// The heuristic value of `state` for `goal` (fully settling the 2D heuristic), for
    /// inspection and tests. `∞` means the goal cannot be reached from the state's cell.
    pub fn heuristic(
        &self,
        state: LatticeState,
        goal: &GoalQuery,
        use_table: bool,
        cache: &mut HeuristicCache,
    ) -> Result<f64, SearchError> {
        let (mut g, _) = self.build_goal(goal)?;
        g.table_seeds = self.table_seeds(&g, use_table);
        let Some(key) = self.lattice.pack(state) else {
            return Ok(f64::INFINITY);
        };
        let grid = cache.get_or_insert(self.goal_key(&g), self.lattice, self.obstacles, || {
            self.goal_seeds(&g)
        });
        Ok(h_value(
            self,
            grid,
            &g,
            key.col(),
            key.row(),
            key.local(),
            f64::INFINITY,
        ))
    }

    /// Plans `query` under `cfg`, reusing (and filling) `cache`.
    pub fn plan(
        &self,
        query: &Query,
        cfg: &SearchConfig,
        cache: &mut HeuristicCache,
    ) -> Result<Plan, SearchError> {
        let started = Instant::now();
        let (eps0, reopen0) = match cfg.mode {
            SearchMode::AStar => (1.0, true),
            SearchMode::Weighted { epsilon } => {
                check_eps("epsilon", epsilon)?;
                (epsilon, true)
            }
            SearchMode::Anytime {
                initial_epsilon,
                decrement,
            } => {
                check_eps("initial_epsilon", initial_epsilon)?;
                if !(decrement.is_finite() && decrement > 0.0) {
                    return Err(SearchError::InvalidInput {
                        field: "decrement",
                        value: format!("{decrement}"),
                        reason: "must be finite and > 0",
                    });
                }
                (initial_epsilon, initial_epsilon <= 1.0)
            }
        };
        if let Some(c) = &cfg.cancel
            && c.load(AtomicOrdering::Relaxed)
        {
            return Err(SearchError::Cancelled { expansions: 0 });
        }
        let l = self.lattice;
        // Start.
        let (cell, start_state, start_snap) = self.snap(&query.start, "start")?;
        if !self.in_map(cell) {
            return Err(SearchError::StartOffMap {
                cell,
                width: self.obstacles.width(),
                height: self.obstacles.height(),
            });
        }
        let (sc, sr) = (cell[0] as i32, cell[1] as i32);
        let Some(start_local) = l
            .local_index(start_state)
            .filter(|&k| !l.edges_from(k).is_empty())
        else {
            return Err(SearchError::NoPrimitivesFor { state: start_state });
        };
        if let Some(c) = self.first_collision(sc, sr, l.footprint(start_local)) {
            return Err(SearchError::StartInCollision { cell: c });
        }
        // Goal.
        let (mut goal, goal_snap) = self.build_goal(&query.goal)?;
        goal.table_seeds = self.table_seeds(&goal, cfg.use_table);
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
        let make_plan =
            |edges: Vec<PlanEdge>, goal_state, cost, s: &Search<'_, '_, O>, bound| Plan {
                edges,
                start,
                goal: goal_state,
                cost,
                expansions: s.expansions,
                generated: s.generated,
                planning_time_s: started.elapsed().as_secs_f64(),
                epsilon_bound: bound,
                iterations: u32::from(s.iter),
                start_snap,
                goal_snap,
                states_stored: s.nodes.len(),
                memory_bytes: s.memory_bytes(),
                resolution_m: r,
                start_sample,
            };

        let grid = cache.get_or_insert(self.goal_key(&goal), self.lattice, self.obstacles, || {
            self.goal_seeds(&goal)
        });
        let mut s = Search {
            planner: self,
            grid,
            goal,
            nodes: ChunkVec::new(),
            index: StateIndex::new(
                self.obstacles.width(),
                self.obstacles.height(),
                l.cells_per_lattice_cell(),
                l.local_count(),
            ),
            open: OpenList::new(open_bucket_cost(self.lattice)),
            incons: Vec::new(),
            eps: eps0,
            iter: 1,
            reopen: reopen0,
            expansions: 0,
            generated: 0,
            best_goal: None,
            h_limit: f64::INFINITY,
            started,
            cfg,
            check_mask: u64::from(cfg.check_interval.max(1).next_power_of_two()) - 1,
        };
        s.grid.interrupted = false;
        s.grid.cancel = cfg.cancel.clone();
        s.grid.deadline = cfg.time_budget.and_then(|t| started.checked_add(t));
        let h0 = s.h(sc, sr, start_local);
        if s.grid.interrupted {
            return Err(s.interruption());
        }
        if h0.is_infinite() {
            return Err(SearchError::NoPath { expansions: 0 });
        }
        s.h_limit = 2.0 * h0 + 10.0 * l.rate_per_cell();
        let key0 = StateKey::pack(sc, sr, start_local).0;
        s.nodes.push(Node {
            key: key0,
            g: 0.0,
            parent: NO_PARENT,
            edge_stamp: EDGE_MASK,
        });
        // The index is new, so the start is vacant.
        if let Probe::Vacant(place) = s.index.probe(key0, 0.0, |_| key0, |_| 0.0) {
            s.index.insert(place, 0, 0.0, |_| key0);
        }
        if s.goal.contains(sc, sr, start_local) {
            return Ok(make_plan(Vec::new(), start, 0.0, &s, 1.0));
        }
        s.open.push(
            OpenEntry {
                f: (eps0 * h0).to_bits(),
                g: g32(0.0),
                idx: 0,
            }
            .key(),
        );

        loop {
            let stop = s.improve();
            match stop {
                Stop::Cancelled => {
                    return Err(SearchError::Cancelled {
                        expansions: s.expansions,
                    });
                }
                Stop::Budget => {
                    let Some((cost, gi)) = s.best_goal else {
                        return Err(SearchError::BudgetExhausted {
                            expansions: s.expansions,
                            elapsed_s: started.elapsed().as_secs_f64(),
                        });
                    };
                    let bound = s.bound(cost, false, false);
                    let (edges, gs, cost) = s.path(gi);
                    return Ok(make_plan(edges, gs, cost, &s, bound));
                }
                Stop::Done | Stop::Exhausted => {
                    let Some((cost, gi)) = s.best_goal else {
                        return Err(SearchError::NoPath {
                            expansions: s.expansions,
                        });
                    };
                    let finished = s.eps <= 1.0 || !matches!(cfg.mode, SearchMode::Anytime { .. });
                    if finished {
                        let bound = if s.eps <= 1.0 && s.reopen {
                            1.0
                        } else {
                            s.bound(cost, matches!(stop, Stop::Exhausted), true)
                        };
                        let (edges, gs, cost) = s.path(gi);
                        return Ok(make_plan(edges, gs, cost, &s, bound));
                    }
                    let SearchMode::Anytime { decrement, .. } = cfg.mode else {
                        unreachable!("only the anytime mode iterates")
                    };
                    s.eps = (s.eps - decrement).max(1.0);
                    if s.iter >= 254 {
                        s.eps = 1.0;
                    }
                    if s.eps <= 1.0 {
                        s.reopen = true;
                    }
                    s.next_iteration();
                }
            }
        }
    }
}

fn check_eps(field: &'static str, e: f64) -> Result<(), SearchError> {
    if e.is_finite() && e >= 1.0 {
        Ok(())
    } else {
        Err(SearchError::InvalidInput {
            field,
            value: format!("{e}"),
            reason: "ε must be finite and ≥ 1",
        })
    }
}

/// The width, in cost, of a bucket of the open list: 1/32 of the median edge cost. Measured
/// (`cargo bench --bench planning`, `--bench crossing`): 1/8 to 1/128 are within a few per
/// cent of each other; widths from the cheapest edge, which can be 30 times below the median
/// (gunnerus), made the bundled replans 5-15 % slower.
fn open_bucket_cost(lattice: &Lattice) -> f64 {
    lattice.median_edge_cost() / 32.0
}

/// `max(h_2d, h_table, h_euclid)` at a state.
#[inline(always)]
fn h_value<O: Obstacles>(
    p: &Planner<'_, O>,
    grid: &mut Grid2d,
    goal: &Goal,
    col: i32,
    row: i32,
    local: u16,
    limit: f64,
) -> f64 {
    let h2 = grid.value(p.lattice, p.obstacles, col, row, limit);
    if h2.is_infinite() {
        return h2;
    }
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
    let mut h = h2.max(p.lattice.rate_per_cell() * d_region.max(0.0));
    if !goal.table_seeds.is_empty()
        && let Some(t) = p.table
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

impl<O: Obstacles> Search<'_, '_, O> {
    #[inline]
    fn h(&mut self, col: i32, row: i32, local: u16) -> f64 {
        h_value(
            self.planner,
            self.grid,
            &self.goal,
            col,
            row,
            local,
            self.h_limit,
        )
    }

    fn cancelled(&self) -> bool {
        self.cfg
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(AtomicOrdering::Relaxed))
    }

    /// The error for a search interrupted before it started expanding.
    fn interruption(&self) -> SearchError {
        if self.cancelled() {
            SearchError::Cancelled {
                expansions: self.expansions,
            }
        } else {
            SearchError::BudgetExhausted {
                expansions: self.expansions,
                elapsed_s: self.started.elapsed().as_secs_f64(),
            }
        }
    }

    fn memory_bytes(&self) -> usize {
        self.nodes.capacity_bytes()
            + self.index.memory_bytes()
            + self.open.capacity_bytes()
            + self.incons.capacity() * size_of::<u32>()
    }

    fn improve(&mut self) -> Stop {
        let lattice = self.planner.lattice;
        let obstacles = self.planner.obstacles;
        let (w, h) = (obstacles.width(), obstacles.height());
        let r = lattice.resolution_m();
        let cm = lattice.cost_model();
        let (prox_w, prox_d) = (cm.proximity_weight, cm.proximity_distance_m);
        loop {
            if self.expansions & self.check_mask == 0 {
                if self.grid.interrupted {
                    self.grid.interrupted = false;
                    return if self.cancelled() {
                        Stop::Cancelled
                    } else {
                        Stop::Budget
                    };
                }
                if let Some(c) = &self.cfg.cancel
                    && c.load(AtomicOrdering::Relaxed)
                {
                    return Stop::Cancelled;
                }
                if let Some(t) = self.cfg.time_budget
                    && self.started.elapsed() >= t
                {
                    return Stop::Budget;
                }
            }
            if let Some(m) = self.cfg.max_expansions
                && self.expansions >= m
            {
                return Stop::Budget;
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
                    super::index::prefetch(n);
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
            if 1.5 * f_top > self.h_limit {
                self.h_limit = 1.5 * f_top;
            }
            self.nodes[idx as usize].set_stamp(self.iter);
            self.expansions += 1;
            let g = node.g;
            let clearance = obstacles.clearance_cells(col, row);
            let clearance = if clearance.is_nan() { 0.0 } else { clearance };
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
                let mut c = e.cost;
                if prox_w > 0.0 && prox_d > 0.0 {
                    c += proximity(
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
                let ng = g + c;
                let nkey = StateKey::pack(nc, nr, e.end_local).0;
                self.generated += 1;
                let nodes = &self.nodes;
                let probe =
                    self.index
                        .probe(nkey, ng, |i| nodes[i as usize].key, |i| nodes[i as usize].g);
                let edge_idx = (edge_base + j) as u32;
                // Most successors reach a state again at no lower cost: looking that up
                // before the swath check spares them the check, with the same result.
                let ni = match probe {
                    Probe::NotBetter => continue,
                    _ if clearance <= e.reach && !lattice.swath_free(obstacles, col, row, e) => {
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
                let hv = self.h(nc, nr, e.end_local);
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
    /// (`finished`) with re-opening, also at most ε.
    fn bound(&mut self, cost: f64, exhausted: bool, finished: bool) -> f64 {
        if exhausted && self.reopen {
            return 1.0;
        }
        let mut lb = f64::INFINITY;
        let entries: Vec<OpenEntry> = self.open.iter().map(OpenEntry::from_key).collect();
        for e in entries {
            let n = self.nodes[e.idx as usize];
            if g32(n.g) != e.g || n.stamp() == self.iter {
                continue;
            }
            let k = StateKey(n.key);
            lb = lb.min(n.g + self.h(k.col(), k.row(), k.local()));
        }
        for i in self.incons.clone() {
            let n = self.nodes[i as usize];
            let k = StateKey(n.key);
            lb = lb.min(n.g + self.h(k.col(), k.row(), k.local()));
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
    fn next_iteration(&mut self) {
        let mut ids: Vec<u32> = Vec::with_capacity(self.open.len() + self.incons.len());
        for e in self.open.take_all().into_iter().map(OpenEntry::from_key) {
            let n = &self.nodes[e.idx as usize];
            if g32(n.g) == e.g && n.stamp() != self.iter {
                ids.push(e.idx);
            }
        }
        ids.append(&mut self.incons);
        ids.sort_unstable();
        ids.dedup();
        self.iter += 1;
        let mut entries = Vec::with_capacity(ids.len());
        for i in ids {
            let n = self.nodes[i as usize];
            let k = StateKey(n.key);
            let hv = self.h(k.col(), k.row(), k.local());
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
        self.open = OpenList::from_keys(open_bucket_cost(self.planner.lattice), entries);
    }

    /// The path to a node by parent pointers, and its cost recomputed edge by edge. (In
    /// ARA*, a closed node whose cost improves is re-parented but its descendants keep their
    /// costs until it is re-expanded, so the path can be cheaper than the node's `g`.)
    fn path(&self, goal_idx: u32) -> (Vec<PlanEdge>, LatticeState, f64) {
        let l = self.planner.lattice;
        let obstacles = self.planner.obstacles;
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
            if cm.proximity_weight > 0.0 && cm.proximity_distance_m > 0.0 {
                let cl = obstacles.clearance_cells(ps.col, ps.row);
                let cl = if cl.is_nan() { 0.0 } else { cl };
                c += proximity(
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

/// The proximity penalty of an edge: `weight · duration · max(0, 1 − c / distance)`, with `c`
/// the smaller clearance (metres) of the start and end cells.
#[allow(clippy::too_many_arguments)]
#[inline]
fn proximity<O: Obstacles>(
    obstacles: &O,
    start_clearance_cells: f64,
    end_col: i32,
    end_row: i32,
    duration_s: f64,
    r: f64,
    weight: f64,
    distance_m: f64,
) -> f64 {
    let ce = obstacles.clearance_cells(end_col, end_row);
    let ce = if ce.is_nan() { 0.0 } else { ce };
    let cl = start_clearance_cells.min(ce) * r;
    weight * duration_s * (1.0 - cl / distance_m).max(0.0)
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
