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

/// A free-space table could not be read.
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
const VERSION: u32 = 1;

fn fnv(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The free-space lattice cost-to-go: for every goal local state `g`, start local state `l`
/// and offset `(dx, dy)` (start cell − goal cell) with `|dx|, |dy| ≤ radius`, a lower bound on
/// the cost of the cheapest obstacle-free lattice path (exact where it is below the cap).
///
/// Computed by a backward Dijkstra from each goal state over the lattice without obstacles,
/// inside a window of radius `2·radius`; paths that leave that window cost at least
/// `rate · (3·radius + 2)` (each edge costs at least `rate` per cell of displacement), so
/// each value is `min(window cost, that cap)`, rounded down to `f32`: admissible.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSpaceTable {
    radius: i32,
    n_local: usize,
    fingerprint: u64,
    values: Vec<f32>,
}

fn f32_down(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) > v { f.next_down() } else { f }
}

impl FreeSpaceTable {
    /// Computes the table for `lattice` within `radius_cells` (in parallel over goal states).
    pub fn compute(lattice: &Lattice, radius_cells: u32) -> Self {
        let radius = radius_cells.min(1 << 12) as i32;
        let rc = 2 * radius;
        let side_c = (2 * rc + 1) as usize;
        let n_local = lattice.local_count();
        let side = (2 * radius + 1) as usize;
        let cap = lattice.rate_per_cell() * f64::from(3 * radius + 2);
        let per_goal: Vec<Vec<f32>> = (0..n_local)
            .into_par_iter()
            .map(|goal| {
                let idx = |x: i32, y: i32, l: usize| {
                    (((y + rc) as usize) * side_c + (x + rc) as usize) * n_local + l
                };
                let mut dist = vec![f64::INFINITY; side_c * side_c * n_local];
                let mut heap = BinaryHeap::new();
                dist[idx(0, 0, goal)] = 0.0;
                heap.push(Reverse((0.0f64.to_bits(), idx(0, 0, goal) as u32)));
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
                        let (sx, sy) = (x - e.dx, y - e.dy);
                        if sx.abs() > rc || sy.abs() > rc {
                            continue;
                        }
                        let s = idx(sx, sy, usize::from(e.start_local));
                        let nd = d + e.cost;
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
                            out.push(f32_down(dist[idx(dx, dy, l)].min(cap)));
                        }
                    }
                }
                out
            })
            .collect();
        Self {
            radius,
            n_local,
            fingerprint: lattice.fingerprint(),
            values: per_goal.concat(),
        }
    }

    /// Window radius in cells.
    pub fn radius(&self) -> i32 {
        self.radius
    }

    /// The fingerprint of the lattice (and cost model) it was computed for.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Lower bound on the free-space cost from local state `from` at offset `(dx, dy)` (start
    /// cell − goal cell) to local state `goal`; `None` outside the window.
    #[inline]
    pub fn lookup(&self, dx: i32, dy: i32, from: u16, goal: u16) -> Option<f64> {
        let r = self.radius;
        if dx.abs() > r || dy.abs() > r {
            return None;
        }
        let side = (2 * r + 1) as usize;
        let i = ((usize::from(goal) * self.n_local + usize::from(from)) * side + (dy + r) as usize)
            * side
            + (dx + r) as usize;
        self.values.get(i).map(|&v| f64::from(v))
    }

    /// Bytes per entry × entries: the memory the table holds.
    pub fn size_bytes(&self) -> usize {
        self.values.len() * 4
    }

    /// Serialises: magic `USVHTAB\0`, then little-endian u32 version, u32 radius,
    /// u32 local-state count, u64 lattice fingerprint, the f32 values
    /// (goal-major, then start local, row dy, column dx), and a u64 FNV-1a checksum of all
    /// the bytes before it.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(28 + self.values.len() * 4 + 8);
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(self.radius as u32).to_le_bytes());
        b.extend_from_slice(&(self.n_local as u32).to_le_bytes());
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        for v in &self.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a table written by [`Self::to_bytes`] and checks it belongs to `lattice`.
    pub fn from_bytes(bytes: &[u8], lattice: &Lattice) -> Result<Self, TableError> {
        const HEADER: usize = 28;
        if bytes.len() < HEADER + 8 {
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
        let radius = u32_at(12);
        let n_local = u32_at(16) as usize;
        if radius > 1 << 12 {
            return Err(TableError::Invalid("radius"));
        }
        if n_local > usize::from(u16::MAX) {
            return Err(TableError::Invalid("local state count"));
        }
        let fingerprint = u64::from_le_bytes(bytes[20..28].try_into().expect("8 bytes"));
        let side = 2 * radius as usize + 1;
        let count = n_local
            .checked_mul(n_local)
            .and_then(|v| v.checked_mul(side * side))
            .ok_or(TableError::Invalid("size"))?;
        let expected = count
            .checked_mul(4)
            .and_then(|v| v.checked_add(HEADER + 8))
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
        if fingerprint != lattice.fingerprint() || n_local != lattice.local_count() {
            return Err(TableError::FingerprintMismatch {
                table: fingerprint,
                lattice: lattice.fingerprint(),
            });
        }
        let mut values = Vec::with_capacity(count);
        for c in body[HEADER..].chunks_exact(4) {
            let v = f32::from_le_bytes(c.try_into().expect("4 bytes"));
            if v.is_nan() || v < 0.0 {
                return Err(TableError::Invalid("value"));
            }
            values.push(v);
        }
        Ok(Self {
            radius: radius as i32,
            n_local,
            fingerprint,
            values,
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
