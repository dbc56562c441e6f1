//! Heuristics: the obstacle-aware 2D relaxation (resumable Dijkstra, cached per goal) and the
//! free-space lattice cost-to-go table.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use thiserror::Error;

use super::Obstacles;
use super::lattice::Lattice;
use crate::lattice::heading::angle_difference;
use crate::primitive::StartState;
use crate::primitive::symmetry::GridSymmetry;

/// The 16 steps of the grid relaxation: 8 neighbours and 8 knight moves, with lengths.
pub(crate) const GRID_STEPS: [(i32, i32, f64); 16] = {
    const D: f64 = std::f64::consts::SQRT_2;
    const K: f64 = 2.236_067_977_499_79; // √5
    [
        (1, 0, 1.0),
        (-1, 0, 1.0),
        (0, 1, 1.0),
        (0, -1, 1.0),
        (1, 1, D),
        (1, -1, D),
        (-1, 1, D),
        (-1, -1, D),
        (2, 1, K),
        (2, -1, K),
        (-2, 1, K),
        (-2, -1, K),
        (1, 2, K),
        (1, -2, K),
        (-1, 2, K),
        (-1, -2, K),
    ]
};

/// The open set of the 2D Dijkstra: a bucket queue (Dial) for the grid relaxation, whose
/// bucket width is at most the smallest step so that a bucket's cells cannot improve one
/// another (exact), or a binary heap for the displacement relaxation.
#[derive(Debug, Clone)]
enum Queue {
    Buckets {
        width: f64,
        ring: Vec<Vec<u32>>,
        /// Absolute index of the bucket being drained.
        current: u64,
        live: usize,
    },
    Heap(BinaryHeap<Reverse<(u64, u32)>>),
}

impl Queue {
    fn push(&mut self, d: f64, cell: u32) {
        match self {
            Queue::Buckets {
                width, ring, live, ..
            } => {
                let b = (d / *width) as u64;
                let n = ring.len() as u64;
                ring[(b % n) as usize].push(cell);
                *live += 1;
            }
            Queue::Heap(h) => h.push(Reverse((d.to_bits(), cell))),
        }
    }
    /// A lower bound on the distance of every cell still queued (∞ if none).
    fn min_bound(&mut self) -> f64 {
        match self {
            Queue::Buckets {
                width,
                ring,
                current,
                live,
            } => {
                if *live == 0 {
                    return f64::INFINITY;
                }
                let n = ring.len() as u64;
                while ring[(*current % n) as usize].is_empty() {
                    *current += 1;
                }
                *current as f64 * *width
            }
            Queue::Heap(h) => h
                .peek()
                .map_or(f64::INFINITY, |Reverse((d, _))| f64::from_bits(*d)),
        }
    }
    fn pop(&mut self) -> Option<u32> {
        match self {
            Queue::Buckets {
                ring,
                current,
                live,
                ..
            } => {
                if *live == 0 {
                    return None;
                }
                let n = ring.len() as u64;
                loop {
                    if let Some(c) = ring[(*current % n) as usize].pop() {
                        *live -= 1;
                        return Some(c);
                    }
                    *current += 1;
                }
            }
            Queue::Heap(h) => h.pop().map(|Reverse((_, c))| c),
        }
    }
}

/// Backward Dijkstra from the goal cells over a relaxation of the lattice (see
/// [`super::Relaxation`]), run on demand: a cell's value is settled the first time it is
/// asked for.
#[derive(Debug, Clone)]
pub(crate) struct Grid2d {
    width: i32,
    height: i32,
    /// Settled: the distance (≥ 0). Tentative: `−(distance) − 1` (−∞ if none yet).
    dist: Vec<f64>,
    queue: Queue,
    exhausted: bool,
    pub(crate) settled_count: usize,
    /// Checked every 4096 settled cells: stop settling when the deadline passes or the flag
    /// is raised (values are then lower bounds, still admissible) and set `interrupted`.
    pub(crate) deadline: Option<Instant>,
    pub(crate) cancel: Option<Arc<AtomicBool>>,
    pub(crate) interrupted: bool,
}

#[inline]
fn tentative(x: f64) -> f64 {
    -x - 1.0
}

impl Grid2d {
    pub(crate) fn new<O: Obstacles>(lattice: &Lattice, obstacles: &O, seeds: &[[i32; 2]]) -> Self {
        let (w, h) = (obstacles.width(), obstacles.height());
        let n = w as usize * h as usize;
        // Smallest and largest step of the relaxation.
        let span = match (lattice.relaxation(), lattice.grid_scale()) {
            (super::Relaxation::Grid16, Some(k)) => Some((k, k * GRID_STEPS[8].2)),
            _ => {
                let costs = lattice.relaxed().iter().map(|m| m.cost);
                let lo = costs.clone().fold(f64::INFINITY, f64::min);
                let hi = costs.fold(0.0, f64::max);
                Some((lo, hi))
            }
        };
        let queue = match span {
            Some((lo, hi)) if lo > 0.0 && lo.is_finite() && hi / lo <= 4096.0 => {
                // Width just under the smallest step: a bucket's cells cannot improve one
                // another, so draining buckets in order settles cells exactly.
                let width = lo * (1.0 - 1e-9);
                let buckets = (hi / width).ceil() as usize + 2;
                Queue::Buckets {
                    width,
                    ring: vec![Vec::new(); buckets],
                    current: 0,
                    live: 0,
                }
            }
            _ => Queue::Heap(BinaryHeap::new()),
        };
        let mut g = Self {
            width: w,
            height: h,
            dist: vec![f64::NEG_INFINITY; n],
            queue,
            exhausted: false,
            settled_count: 0,
            deadline: None,
            cancel: None,
            interrupted: false,
        };
        for &[c, r] in seeds {
            if c >= 0 && r >= 0 && c < w && r < h {
                let i = r as usize * w as usize + c as usize;
                if g.dist[i] < -1.0 {
                    g.dist[i] = tentative(0.0);
                    g.queue.push(0.0, i as u32);
                }
            }
        }
        g
    }

    /// The relaxed cost-to-go from cell `(col, row)` (∞ if the relaxation cannot reach the
    /// goal from it, or the cell is outside the map). The Dijkstra runs on until the cell is
    /// settled or the smallest open distance exceeds `limit`; in the latter case the value
    /// returned is a lower bound on the cell's (the smallest open distance).
    #[inline]
    pub(crate) fn value<O: Obstacles>(
        &mut self,
        lattice: &Lattice,
        obstacles: &O,
        col: i32,
        row: i32,
        limit: f64,
    ) -> f64 {
        if col < 0 || row < 0 || col >= self.width || row >= self.height {
            return f64::INFINITY;
        }
        let i = row as usize * self.width as usize + col as usize;
        let x = self.dist[i];
        if x >= 0.0 {
            return x;
        }
        if self.exhausted {
            return f64::INFINITY;
        }
        if !self.interrupted {
            self.settle_until(lattice, obstacles, i, limit);
            let x = self.dist[i];
            if x >= 0.0 {
                return x;
            }
            if self.exhausted {
                return f64::INFINITY;
            }
        }
        self.queue.min_bound()
    }

    #[cold]
    fn settle_until<O: Obstacles>(
        &mut self,
        lattice: &Lattice,
        obstacles: &O,
        target: usize,
        limit: f64,
    ) {
        let w = self.width;
        let relaxed = lattice.relaxed();
        let grid = match lattice.relaxation() {
            super::Relaxation::Grid16 => lattice.grid_scale(),
            super::Relaxation::Displacements => None,
        };
        let steps = grid.map(|k| GRID_STEPS.map(|(dc, dr, l)| (dc, dr, k * l)));
        loop {
            if self.queue.min_bound() > limit {
                return;
            }
            let Some(v) = self.queue.pop() else {
                break;
            };
            let v = v as usize;
            if self.dist[v] >= 0.0 {
                continue;
            }
            let d = tentative(self.dist[v]);
            self.dist[v] = d;
            self.settled_count += 1;
            if self.settled_count.is_multiple_of(4096) && self.should_stop() {
                self.interrupted = true;
            }
            let (vc, vr) = ((v % w as usize) as i32, (v / w as usize) as i32);
            if let Some(steps) = &steps {
                for &(dc, dr, step) in steps {
                    let (uc, ur) = (vc + dc, vr + dr);
                    if uc < 0 || ur < 0 || uc >= w || ur >= self.height {
                        continue;
                    }
                    let u = ur as usize * w as usize + uc as usize;
                    let nd = d + step;
                    let x = self.dist[u];
                    // Settled (x ≥ 0) or no better: skip. Tentative nd' = −x − 1.
                    if x >= 0.0 || nd >= tentative(x) || obstacles.occupied(uc, ur) {
                        continue;
                    }
                    self.dist[u] = tentative(nd);
                    self.queue.push(nd, u as u32);
                }
            } else {
                for m in relaxed {
                    // Predecessor u = v − d; the relaxed edge u → v must pass its checks at u.
                    let (uc, ur) = (vc - m.dx, vr - m.dy);
                    if uc + m.bbox[0] < 0
                        || ur + m.bbox[1] < 0
                        || uc + m.bbox[2] >= w
                        || ur + m.bbox[3] >= self.height
                    {
                        continue;
                    }
                    let u = ur as usize * w as usize + uc as usize;
                    let nd = d + m.cost;
                    let x = self.dist[u];
                    if x >= 0.0 || nd >= tentative(x) {
                        continue;
                    }
                    let cl = obstacles.clearance_cells(uc, ur);
                    if (cl.is_nan() || cl <= m.reach) && !obstacles.cells_free(uc, ur, &m.cells) {
                        continue;
                    }
                    self.dist[u] = tentative(nd);
                    self.queue.push(nd, u as u32);
                }
            }
            if v == target || self.interrupted {
                return;
            }
        }
        self.exhausted = true;
    }

    fn should_stop(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// Identifies what a cached 2D heuristic was computed for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct GoalKey {
    pub cell: [i32; 2],
    pub point_bits: [u64; 2],
    pub tolerance_bits: u64,
    pub map: [i32; 2],
    pub lattice: u64,
    pub relaxation: super::Relaxation,
}

/// Cached obstacle-aware 2D heuristics, keyed by goal (cell, goal point and position
/// tolerance) and by the lattice and map size. Replanning to the same goal on the same map
/// reuses the Dijkstra, including everything it settled so far. Call [`Self::clear`] when
/// the map's occupancy changes: the cache cannot see that.
#[derive(Debug, Clone)]
pub struct HeuristicCache {
    entries: Vec<(GoalKey, Grid2d)>,
    capacity: usize,
    hits: u64,
    misses: u64,
}

impl Default for HeuristicCache {
    fn default() -> Self {
        Self::new(4)
    }
}

impl HeuristicCache {
    /// A cache holding up to `capacity` goals (at least 1), the least recently used evicted.
    pub fn new(capacity: usize) -> Self {
        Self {
            entries: Vec::new(),
            capacity: capacity.max(1),
            hits: 0,
            misses: 0,
        }
    }
    /// Forgets every goal (after a map change).
    pub fn clear(&mut self) {
        self.entries.clear();
    }
    /// Lookups that found a cached goal.
    pub fn hits(&self) -> u64 {
        self.hits
    }
    /// Lookups that had to start a new Dijkstra.
    pub fn misses(&self) -> u64 {
        self.misses
    }
    /// Number of cached goals.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    /// True if no goal is cached.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub(crate) fn get_or_insert<O: Obstacles>(
        &mut self,
        key: GoalKey,
        lattice: &Lattice,
        obstacles: &O,
        seeds: impl FnOnce() -> Vec<[i32; 2]>,
    ) -> &mut Grid2d {
        if let Some(pos) = self.entries.iter().position(|(k, _)| *k == key) {
            self.hits += 1;
            let e = self.entries.remove(pos);
            self.entries.push(e);
        } else {
            self.misses += 1;
            if self.entries.len() >= self.capacity {
                self.entries.remove(0);
            }
            let g = Grid2d::new(lattice, obstacles, &seeds());
            self.entries.push((key, g));
        }
        &mut self.entries.last_mut().expect("just pushed").1
    }
}

/// A free-space table could not be read, or does not belong to a lattice.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    #[error("not a free-space heuristic table (bad magic)")]
    BadMagic,
    #[error("unsupported table version {0}")]
    Version(u32),
    #[error("table truncated: {expected} bytes expected, {got} present")]
    Truncated { expected: usize, got: usize },
    #[error("table checksum mismatch")]
    Checksum,
    #[error(
        "table was computed for another lattice or cost model (fingerprint {table:#x}, lattice {lattice:#x})"
    )]
    FingerprintMismatch { table: u64, lattice: u64 },
    #[error("table field `{0}` is out of range")]
    Invalid(&'static str),
}

const MAGIC: &[u8; 8] = b"USVHTAB\0";
const VERSION: u32 = 2;
/// Bytes before the symmetry permutations (see [`FreeSpaceTable::to_bytes`]).
const HEADER: usize = 48;
/// Largest window radius (lattice cells) a table may have.
const MAX_RADIUS: u32 = 1 << 12;

fn fnv(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The grid symmetries by index (the order of [`GridSymmetry::all`]; 0 is the identity).
const SYMMETRIES: [GridSymmetry; 8] = {
    let mut out = [GridSymmetry::IDENTITY; 8];
    let mut i = 0;
    while i < 8 {
        out[i] = GridSymmetry {
            mirror: i >= 4,
            quarter_turns: (i % 4) as u8,
        };
        i += 1;
    }
    out
};

/// Edge costs that differ by at most this relative amount count as equal when the
/// symmetries of a lattice are sought (an optimiser may solve mirror images of a primitive to
/// costs a few ulps apart).
const SYMMETRY_COST_TOLERANCE: f64 = 1e-9;

/// The grid symmetries of a lattice's free-space graph: for each of the 8 grid symmetries,
/// `Some` local-state permutation if the symmetry is an automorphism (`None` otherwise), and
/// for each edge the least cost over its orbit under the automorphisms found.
///
/// Symmetry `s` is an automorphism when it maps local `l` to `perm[l]` and, for every edge
/// `l → l'` over `(dx, dy)` at cost `c`, there is an edge `perm[l] → perm[l']` over
/// `s(dx, dy)` at cost `c` (to [`SYMMETRY_COST_TOLERANCE`]), and the other way round. With
/// each edge priced at its orbit's least cost the lattice is exactly invariant, so its
/// free-space costs-to-go are (`cost(l, d → g) = cost(perm[l], s(d) → perm[g])`), and they
/// are lower bounds of the lattice's own. The identity is always an automorphism.
pub(crate) struct LatticeSymmetries {
    pub perms: [Option<Vec<u16>>; 8],
    pub edge_costs: Vec<f64>,
}

impl LatticeSymmetries {
    pub(crate) fn of(lattice: &Lattice) -> Self {
        let n = lattice.local_count();
        let headings = lattice.headings();
        let curvatures = lattice.curvatures();
        let edges = lattice.edges();
        // Edge indices leaving `l`, ordered by their image key under (`s`, `perm`), then cost.
        let ordered = |l: u16, perm: &[u16], s: GridSymmetry| {
            let first = lattice.edge_offset(l);
            let mut v: Vec<((i32, i32, u16), u64, usize)> = (first
                ..first + lattice.edges_from(l).len())
                .map(|k| {
                    let e = &edges[k];
                    let [dx, dy] = s.apply_cell([e.dx, e.dy]);
                    (
                        (dx, dy, perm[usize::from(e.end_local)]),
                        e.cost.to_bits(),
                        k,
                    )
                })
                .collect();
            v.sort_unstable();
            v
        };
        let close =
            |a: f64, b: f64| (a - b).abs() <= SYMMETRY_COST_TOLERANCE * a.abs().max(b.abs());
        let identity: Vec<u16> = (0..n as u16).collect();
        let mut edge_costs: Vec<f64> = edges.iter().map(|e| e.cost).collect();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let perms = SYMMETRIES.map(|s| {
            if s == GridSymmetry::IDENTITY {
                return Some(identity.clone());
            }
            // The image of each heading: the heading along the image of its direction
            // vector, at the image of its angle.
            let heading_map = (0..headings.len())
                .map(|h| {
                    let d = s.apply_cell(headings.direction(h));
                    let angle = s.apply_heading(headings.angle_rad(h));
                    headings
                        .directions()
                        .iter()
                        .position(|&e| e[0] * d[1] == e[1] * d[0] && e[0] * d[0] + e[1] * d[1] > 0)
                        .filter(|&k| angle_difference(headings.angle_rad(k), angle).abs() < 1e-9)
                })
                .collect::<Option<Vec<usize>>>()?;
            let mut perm = Vec::with_capacity(n);
            for l in 0..n as u16 {
                let st = lattice.local_state(l);
                let levels = curvatures.get(usize::from(st.speed))?;
                let k = s.apply_curvature(*levels.get(usize::from(st.curvature))?);
                let c = levels.iter().position(|&x| x == k)?;
                let image = StartState {
                    heading: u16::try_from(heading_map[usize::from(st.heading)]).ok()?,
                    curvature: u8::try_from(c).ok()?,
                    speed: st.speed,
                };
                perm.push(lattice.local_index(image)?);
            }
            let mut seen = vec![false; n];
            for &p in &perm {
                if std::mem::replace(&mut seen[usize::from(p)], true) {
                    return None;
                }
            }
            let mut mine = Vec::new();
            for l in 0..n as u16 {
                let a = ordered(l, &perm, s);
                let b = ordered(perm[usize::from(l)], &identity, GridSymmetry::IDENTITY);
                if a.len() != b.len() {
                    return None;
                }
                for (x, y) in a.iter().zip(&b) {
                    if x.0 != y.0 || !close(edges[x.2].cost, edges[y.2].cost) {
                        return None;
                    }
                    mine.push((x.2, y.2));
                }
            }
            pairs.extend(mine);
            Some(perm)
        });
        // Over the group, every edge receives the cost of every edge of its orbit.
        for (from, to) in pairs {
            edge_costs[to] = edge_costs[to].min(edges[from].cost);
        }
        Self { perms, edge_costs }
    }
}

/// The free-space lattice cost-to-go: for every goal local state `g`, start local state `l`
/// and offset `(dx, dy)` (start cell − goal cell) of at most `radius` lattice cells in x and
/// in y, a lower bound on the cost of the cheapest obstacle-free lattice path (exact where
/// it is below the cap).
///
/// Computed by a backward Dijkstra from each goal state over the lattice without obstacles,
/// inside a window of radius `2·radius` lattice cells; paths that leave that window cost at
/// least `rate · m · (3·radius + 2)` (each edge costs at least `rate` per map cell of
/// displacement, `m` map cells per lattice cell), so each value is `min(window cost, that
/// cap)`, rounded down to a multiple of `cap / 65535` and stored in 16 bits: admissible
/// (for the shipped sets the step is about a millisecond of a cost in seconds).
///
/// **Symmetry reduction.** Only lattice points are stored (offsets are multiples of `m`),
/// and only one goal state per orbit of the grid symmetries under which the lattice is
/// invariant: a query `(dx, dy, from, goal)` is mapped through the symmetry that takes
/// `goal` to its orbit's stored representative (the smallest local index of the orbit).
/// Edges whose mirror or rotated images cost a few ulps more or less (an optimiser's
/// rounding; at most 1e-9 relative) still count as symmetric: the Dijkstra then prices each
/// edge at the least cost of its orbit, a lower bound, so the table stays admissible and
/// exactly invariant. With 16 non-uniform
/// headings the D4 group leaves 3 heading orbits of 16, with 8 uniform headings 2 of 8.
#[derive(Clone, PartialEq)]
pub struct FreeSpaceTable {
    /// Window radius in lattice cells.
    radius: i32,
    /// Map cells per lattice cell.
    cells: i32,
    n_local: usize,
    fingerprint: u64,
    /// Bit `s`: symmetry `s` of [`SYMMETRIES`] is used (bit 0, the identity, always).
    mask: u8,
    /// `perms[s · n_local + l]`: the image of local `l` under symmetry `s` (identity for an
    /// unused `s`).
    perms: Vec<u16>,
    /// Per goal local: its stored representative's slot, and the symmetry taking it there.
    goal_slot: Vec<u16>,
    goal_sym: Vec<u8>,
    /// Number of stored goal states.
    slots: usize,
    /// `values[((slot · n_local + from) · side + dy + radius) · side + dx + radius]`, in
    /// units of `scale`.
    values: Vec<u16>,
    /// Cost of one unit of `values`.
    scale: f64,
}

impl std::fmt::Debug for FreeSpaceTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FreeSpaceTable")
            .field("radius", &self.radius)
            .field("cells_per_lattice_cell", &self.cells)
            .field("local_states", &self.n_local)
            .field("stored_goal_states", &self.slots)
            .field("symmetries", &self.mask.count_ones())
            .field("fingerprint", &format_args!("{:#x}", self.fingerprint))
            .field("size_bytes", &self.size_bytes())
            .finish()
    }
}

/// `v` (0 ≤ v ≤ 65535·scale) in units of `scale`, rounded down: `units · scale ≤ v`.
fn units_down(v: f64, scale: f64) -> u16 {
    if scale.is_nan() || scale <= 0.0 {
        return 0;
    }
    let mut u = (v / scale).floor().clamp(0.0, 65535.0);
    while u > 0.0 && u * scale > v {
        u -= 1.0;
    }
    u as u16
}

impl FreeSpaceTable {
    /// Computes the table for `lattice` within `radius_cells` lattice cells (map cells when
    /// the lattice has one map cell per lattice cell), storing one goal state per orbit of
    /// the lattice's symmetries (in parallel over those goal states; the result does not
    /// depend on the thread count).
    pub fn compute(lattice: &Lattice, radius_cells: u32) -> Self {
        let syms = LatticeSymmetries::of(lattice);
        Self::compute_with(lattice, radius_cells, syms.perms, &syms.edge_costs)
    }

    /// As [`Self::compute`], without the symmetry reduction (one Dijkstra per goal state):
    /// the reference the reduced table is tested against.
    pub fn compute_unreduced(lattice: &Lattice, radius_cells: u32) -> Self {
        let mut syms: [Option<Vec<u16>>; 8] = Default::default();
        syms[0] = Some((0..lattice.local_count() as u16).collect());
        let costs: Vec<f64> = lattice.edges().iter().map(|e| e.cost).collect();
        Self::compute_with(lattice, radius_cells, syms, &costs)
    }

    fn compute_with(
        lattice: &Lattice,
        radius_cells: u32,
        syms: [Option<Vec<u16>>; 8],
        edge_costs: &[f64],
    ) -> Self {
        let radius = radius_cells.min(MAX_RADIUS) as i32;
        let m = lattice.cells_per_lattice_cell();
        let n_local = lattice.local_count();
        let mut mask = 0u8;
        let mut perms = Vec::with_capacity(8 * n_local);
        for (s, p) in syms.iter().enumerate() {
            match p {
                Some(p) => {
                    mask |= 1 << s;
                    perms.extend_from_slice(p);
                }
                None => perms.extend(0..n_local as u16),
            }
        }
        // Each goal's representative: the smallest local of its orbit.
        let (mut goal_slot, mut goal_sym) = (vec![0u16; n_local], vec![0u8; n_local]);
        let mut canonical: Vec<u16> = Vec::new();
        for g in 0..n_local {
            let (c, s) = (0..8)
                .filter(|&s| mask & (1 << s) != 0)
                .map(|s| (perms[s * n_local + g], s))
                .min()
                .expect("the identity is always used");
            if usize::from(c) == g {
                goal_slot[g] = canonical.len() as u16;
                canonical.push(c);
            } else {
                goal_slot[g] = goal_slot[usize::from(c)];
            }
            goal_sym[g] = s as u8;
        }
        let rc = 2 * radius;
        let side_c = (2 * rc + 1) as usize;
        let side = (2 * radius + 1) as usize;
        let cap = lattice.rate_per_cell() * f64::from(m) * f64::from(3 * radius + 2);
        let scale = if cap.is_finite() && cap > 0.0 {
            cap / 65535.0
        } else {
            0.0
        };
        let per_goal: Vec<Vec<u16>> = canonical
            .par_iter()
            .map(|&goal| {
                let idx = |x: i32, y: i32, l: usize| {
                    (((y + rc) as usize) * side_c + (x + rc) as usize) * n_local + l
                };
                let mut dist = vec![f64::INFINITY; side_c * side_c * n_local];
                let mut heap = BinaryHeap::new();
                let g = usize::from(goal);
                dist[idx(0, 0, g)] = 0.0;
                heap.push(Reverse((0.0f64.to_bits(), idx(0, 0, g) as u32)));
                let edges = lattice.edges();
                while let Some(Reverse((d_bits, t))) = heap.pop() {
                    let d = f64::from_bits(d_bits);
                    let t = t as usize;
                    if d > dist[t] {
                        continue;
                    }
                    let l = t % n_local;
                    let cell = t / n_local;
                    let (x, y) = ((cell % side_c) as i32 - rc, (cell / side_c) as i32 - rc);
                    for &k in lattice.edges_into(l as u16) {
                        let e = &edges[k as usize];
                        // Edge offsets are whole lattice cells (m map cells each).
                        let (sx, sy) = (x - e.dx / m, y - e.dy / m);
                        if sx.abs() > rc || sy.abs() > rc {
                            continue;
                        }
                        let s = idx(sx, sy, usize::from(e.start_local));
                        let nd = d + edge_costs[k as usize];
                        if nd < dist[s] {
                            dist[s] = nd;
                            heap.push(Reverse((nd.to_bits(), s as u32)));
                        }
                    }
                }
                let mut out = Vec::with_capacity(n_local * side * side);
                for l in 0..n_local {
                    for dy in -radius..=radius {
                        for dx in -radius..=radius {
                            out.push(units_down(dist[idx(dx, dy, l)].min(cap), scale));
                        }
                    }
                }
                out
            })
            .collect();
        Self {
            radius,
            cells: m,
            n_local,
            fingerprint: lattice.fingerprint(),
            mask,
            perms,
            goal_slot,
            goal_sym,
            slots: canonical.len(),
            values: per_goal.concat(),
            scale,
        }
    }

    /// Window radius in lattice cells.
    pub fn radius(&self) -> i32 {
        self.radius
    }

    /// Map cells per lattice cell of the lattice it was computed for.
    pub fn cells_per_lattice_cell(&self) -> i32 {
        self.cells
    }

    /// The fingerprint of the lattice (and cost model) it was computed for.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Number of local (heading, curvature, speed) states of its lattice.
    pub fn local_count(&self) -> usize {
        self.n_local
    }

    /// Number of goal states stored (one per symmetry orbit).
    pub fn stored_goal_states(&self) -> usize {
        self.slots
    }

    /// Number of grid symmetries used for the reduction (1 to 8, the identity included).
    pub fn symmetry_count(&self) -> u32 {
        self.mask.count_ones()
    }

    /// Lower bound on the free-space cost from local state `from` at offset `(dx, dy)` (start
    /// cell − goal cell, in map cells) to local state `goal`; `None` outside the window (or
    /// off the lattice points, or for an unknown local state).
    #[inline]
    pub fn lookup(&self, dx: i32, dy: i32, from: u16, goal: u16) -> Option<f64> {
        let (dx, dy) = if self.cells == 1 {
            (dx, dy)
        } else if dx % self.cells == 0 && dy % self.cells == 0 {
            (dx / self.cells, dy / self.cells)
        } else {
            return None;
        };
        let r = self.radius;
        if dx.abs() > r || dy.abs() > r {
            return None;
        }
        let g = usize::from(goal);
        let s = usize::from(*self.goal_sym.get(g)?);
        let slot = usize::from(self.goal_slot[g]);
        let from = usize::from(*self.perms.get(s * self.n_local + usize::from(from))?);
        let [dx, dy] = SYMMETRIES[s].apply_cell([dx, dy]);
        let side = (2 * r + 1) as usize;
        let i =
            ((slot * self.n_local + from) * side + (dy + r) as usize) * side + (dx + r) as usize;
        self.values.get(i).map(|&v| f64::from(v) * self.scale)
    }

    /// Bytes per entry (2) × entries: the memory the table's values hold.
    pub fn size_bytes(&self) -> usize {
        self.values.len() * 2
    }

    /// Checks that the table belongs to `lattice`: the same fingerprint (local states, edges
    /// and their costs), local state count and lattice spacing, and every symmetry it was
    /// reduced by is one of the lattice's (recomputed from its edges).
    pub fn check(&self, lattice: &Lattice) -> Result<(), TableError> {
        if self.fingerprint != lattice.fingerprint()
            || self.n_local != lattice.local_count()
            || self.cells != lattice.cells_per_lattice_cell()
        {
            return Err(TableError::FingerprintMismatch {
                table: self.fingerprint,
                lattice: lattice.fingerprint(),
            });
        }
        let syms = LatticeSymmetries::of(lattice);
        for (s, sym) in syms.perms.iter().enumerate() {
            if self.mask & (1 << s) == 0 {
                continue;
            }
            let mine = &self.perms[s * self.n_local..(s + 1) * self.n_local];
            if sym.as_deref() != Some(mine) {
                return Err(TableError::Invalid("symmetry"));
            }
        }
        Ok(())
    }

    /// Serialises (little-endian): magic `USVHTAB\0`; u32 version (2), u32 radius (lattice
    /// cells), u32 map cells per lattice cell, u32 local-state count `n`, u32 stored goal
    /// states `k`, u64 lattice fingerprint, f64 scale (cost of one value unit), u8 symmetry
    /// mask (bit `s`: symmetry `s` used; bit 0, the identity, always set), 3 bytes 0; for each
    /// used symmetry in bit order, `n` u16 (the image of each local state); for each local
    /// state, u16 slot and u8 symmetry (taking it to its slot's stored state), u8 0; the
    /// `k · n · (2·radius + 1)²` u16 values (slot-major, then start local, row dy, column dx);
    /// a u64 FNV-1a checksum of all the bytes before it. The layout is specified in
    /// `docs/usvp-format.md` (`HEUR`).
    pub fn to_bytes(&self) -> Vec<u8> {
        let used = self.mask.count_ones() as usize;
        let mut b = Vec::with_capacity(
            HEADER + used * self.n_local * 2 + self.n_local * 4 + self.size_bytes() + 8,
        );
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(self.radius as u32).to_le_bytes());
        b.extend_from_slice(&(self.cells as u32).to_le_bytes());
        b.extend_from_slice(&(self.n_local as u32).to_le_bytes());
        b.extend_from_slice(&(self.slots as u32).to_le_bytes());
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        b.extend_from_slice(&self.scale.to_le_bytes());
        b.extend_from_slice(&[self.mask, 0, 0, 0]);
        for s in 0..8 {
            if self.mask & (1 << s) != 0 {
                for p in &self.perms[s * self.n_local..(s + 1) * self.n_local] {
                    b.extend_from_slice(&p.to_le_bytes());
                }
            }
        }
        for (slot, sym) in self.goal_slot.iter().zip(&self.goal_sym) {
            b.extend_from_slice(&slot.to_le_bytes());
            b.extend_from_slice(&[*sym, 0]);
        }
        for v in &self.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a table written by [`Self::to_bytes`] and checks it belongs to `lattice` (see
    /// [`Self::check`]).
    pub fn from_bytes(bytes: &[u8], lattice: &Lattice) -> Result<Self, TableError> {
        let t = Self::parse(bytes)?;
        t.check(lattice)?;
        Ok(t)
    }

    /// Reads a table written by [`Self::to_bytes`], checking its layout, its checksum and
    /// the consistency of its symmetry data, but not which lattice it belongs to (use
    /// [`Self::check`] before planning with it).
    pub fn parse(bytes: &[u8]) -> Result<Self, TableError> {
        if bytes.len() < 12 {
            return Err(TableError::Truncated {
                expected: HEADER + 8,
                got: bytes.len(),
            });
        }
        if &bytes[..8] != MAGIC {
            return Err(TableError::BadMagic);
        }
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
        let version = u32_at(8);
        if version != VERSION {
            return Err(TableError::Version(version));
        }
        if bytes.len() < HEADER + 8 {
            return Err(TableError::Truncated {
                expected: HEADER + 8,
                got: bytes.len(),
            });
        }
        let radius = u32_at(12);
        let cells = u32_at(16);
        let n_local = u32_at(20) as usize;
        let slots = u32_at(24) as usize;
        let fingerprint = u64::from_le_bytes(bytes[28..36].try_into().expect("8 bytes"));
        let scale = f64::from_le_bytes(bytes[36..44].try_into().expect("8 bytes"));
        let mask = bytes[44];
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(TableError::Invalid("scale"));
        }
        if radius > MAX_RADIUS {
            return Err(TableError::Invalid("radius"));
        }
        if cells == 0 || cells > 1 << 12 {
            return Err(TableError::Invalid("cells per lattice cell"));
        }
        if n_local > usize::from(u16::MAX) {
            return Err(TableError::Invalid("local state count"));
        }
        if slots > n_local || (n_local > 0 && slots == 0) {
            return Err(TableError::Invalid("stored goal states"));
        }
        if mask & 1 == 0 || bytes[45..48] != [0, 0, 0] {
            return Err(TableError::Invalid("symmetry mask"));
        }
        let side = 2 * radius as usize + 1;
        let used = mask.count_ones() as usize;
        let count = slots
            .checked_mul(n_local)
            .and_then(|v| v.checked_mul(side * side))
            .ok_or(TableError::Invalid("size"))?;
        let expected = count
            .checked_mul(2)
            .and_then(|v| v.checked_add(HEADER + 8 + used * n_local * 2 + n_local * 4))
            .ok_or(TableError::Invalid("size"))?;
        if bytes.len() != expected {
            return Err(TableError::Truncated {
                expected,
                got: bytes.len(),
            });
        }
        let body = &bytes[..expected - 8];
        let sum = u64::from_le_bytes(bytes[expected - 8..].try_into().expect("8 bytes"));
        if fnv(body) != sum {
            return Err(TableError::Checksum);
        }
        let mut at = HEADER;
        let mut perms = Vec::with_capacity(8 * n_local);
        for s in 0..8 {
            if mask & (1 << s) == 0 {
                perms.extend(0..n_local as u16);
                continue;
            }
            let mut seen = vec![false; n_local];
            for c in body[at..at + 2 * n_local].chunks_exact(2) {
                let p = u16::from_le_bytes([c[0], c[1]]);
                if usize::from(p) >= n_local || std::mem::replace(&mut seen[usize::from(p)], true) {
                    return Err(TableError::Invalid("symmetry permutation"));
                }
                perms.push(p);
            }
            at += 2 * n_local;
        }
        if perms[..n_local]
            .iter()
            .enumerate()
            .any(|(l, &p)| usize::from(p) != l)
        {
            return Err(TableError::Invalid("symmetry permutation"));
        }
        let (mut goal_slot, mut goal_sym) =
            (Vec::with_capacity(n_local), Vec::with_capacity(n_local));
        for c in body[at..at + 4 * n_local].chunks_exact(4) {
            let slot = u16::from_le_bytes([c[0], c[1]]);
            if usize::from(slot) >= slots || c[2] >= 8 || mask & (1 << c[2]) == 0 || c[3] != 0 {
                return Err(TableError::Invalid("goal map"));
            }
            goal_slot.push(slot);
            goal_sym.push(c[2]);
        }
        at += 4 * n_local;
        // Each slot's stored state maps to itself; every goal maps onto its slot's.
        let mut stored = vec![u16::MAX; slots];
        for g in 0..n_local {
            if goal_sym[g] == 0 {
                let s = &mut stored[usize::from(goal_slot[g])];
                if *s != u16::MAX {
                    return Err(TableError::Invalid("goal map"));
                }
                *s = g as u16;
            }
        }
        for g in 0..n_local {
            let image = perms[usize::from(goal_sym[g]) * n_local + g];
            if stored[usize::from(goal_slot[g])] != image {
                return Err(TableError::Invalid("goal map"));
            }
        }
        let mut values = Vec::with_capacity(count);
        for c in body[at..].chunks_exact(2) {
            values.push(u16::from_le_bytes([c[0], c[1]]));
        }
        Ok(Self {
            radius: radius as i32,
            cells: cells as i32,
            n_local,
            fingerprint,
            mask,
            perms,
            goal_slot,
            goal_sym,
            slots,
            values,
            scale,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::synthetic::synthetic_set;
    use crate::search::{CostModel, GridObstacles, Relaxation};

    fn map() -> GridObstacles {
        let (w, h) = (40, 30);
        let mut seed = 7u64;
        let occ = (0..w * h)
            .map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                (seed >> 40).is_multiple_of(9)
            })
            .collect();
        GridObstacles::new(w, h, 1.0, occ)
    }

    #[test]
    fn bucket_queue_settles_exactly_like_a_heap() {
        let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
        let map = map();
        for relaxation in [Relaxation::Displacements, Relaxation::Grid16] {
            let lat = Lattice::new(&set, &CostModel::default())
                .unwrap()
                .with_relaxation(relaxation)
                .unwrap();
            let seeds = [[20, 15], [21, 15]];
            let mut buckets = Grid2d::new(&lat, &map, &seeds);
            assert!(matches!(buckets.queue, Queue::Buckets { .. }));
            let mut heap = Grid2d::new(&lat, &map, &seeds);
            heap.queue = Queue::Heap(BinaryHeap::new());
            for &[c, r] in &seeds {
                heap.queue.push(0.0, (r * 40 + c) as u32);
            }
            for r in 0..30 {
                for c in 0..40 {
                    let a = buckets.value(&lat, &map, c, r, f64::INFINITY);
                    let b = heap.value(&lat, &map, c, r, f64::INFINITY);
                    assert!(
                        a == b || (a - b).abs() < 1e-9,
                        "{relaxation:?} ({c}, {r}): {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_limited_settle_gives_a_lower_bound() {
        let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, false);
        let lat = Lattice::new(&set, &CostModel::default()).unwrap();
        let map = map();
        let mut full = Grid2d::new(&lat, &map, &[[5, 5]]);
        let mut lim = Grid2d::new(&lat, &map, &[[5, 5]]);
        for (c, r) in [(35, 25), (30, 5), (5, 28)] {
            let exact = full.value(&lat, &map, c, r, f64::INFINITY);
            let bound = lim.value(&lat, &map, c, r, 4.0);
            assert!(bound <= exact, "({c}, {r}): {bound} > {exact}");
            assert!(bound >= 4.0 || bound.is_infinite() || bound == exact);
        }
    }
}
