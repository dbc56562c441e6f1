//! The searchable lattice: a primitive set pre-indexed by start state, with edge costs,
//! swath reaches, footprints and the displacement relaxation the 2D heuristic runs on.

use std::f64::consts::FRAC_PI_4;

use crate::lattice::HeadingSet;
use crate::lattice::heading::angle_difference;
use crate::primitive::{Primitive, PrimitiveSet, StartState};

use super::SearchError;

/// A lattice state: a map cell (a lattice point: with `m` map cells per lattice cell, column
/// and row are multiples of `m`) and indices into the heading set, the curvature levels of
/// the speed level, and the speed levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LatticeState {
    pub col: i32,
    pub row: i32,
    pub heading: u16,
    pub curvature: u8,
    pub speed: u8,
}

/// A state packed in 64 bits: `row << 40 | col << 16 | local`, where `local` is the dense
/// index of the (heading, curvature, speed) triple in the [`Lattice`]. Rows and columns must
/// lie in `0 .. 2^24` (states outside the map are never made).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateKey(pub u64);

impl StateKey {
    /// Largest column or row a key holds, plus one.
    pub const COORD_LIMIT: i32 = 1 << 24;

    /// Packs a cell and a local (heading, curvature, speed) index.
    #[inline]
    pub fn pack(col: i32, row: i32, local: u16) -> Self {
        debug_assert!((0..Self::COORD_LIMIT).contains(&col));
        debug_assert!((0..Self::COORD_LIMIT).contains(&row));
        Self((row as u64) << 40 | (col as u64) << 16 | u64::from(local))
    }
    /// The column.
    #[inline]
    pub fn col(self) -> i32 {
        ((self.0 >> 16) & 0xff_ffff) as i32
    }
    /// The row.
    #[inline]
    pub fn row(self) -> i32 {
        (self.0 >> 40) as i32
    }
    /// The local (heading, curvature, speed) index.
    #[inline]
    pub fn local(self) -> u16 {
        self.0 as u16
    }
}

/// SBPL's `EnvironmentNAVXYTHETALAT` action cost (integer, "milliseconds").
///
/// From `PrecomputeActionswithCompleteMotionPrimitive` in SBPL's
/// `environment_navxythetalat.cpp`:
///
/// ```text
/// linear_time  = linear_distance / nominalvel_mpersecs;   // sum of segment lengths of intermptV
/// angular_time = angular_distance / ((PI_CONST / 4.0) / timetoturn45degsinplace_secs);
///                // angular_distance = |computeMinUnsignedAngleDiff(endtheta, starttheta)|
/// cost = (int)(ceil(NAVXYTHETALAT_COSTMULT_MTOMM * max(linear_time, angular_time)));  // × 1000
/// cost *= additionalactioncostmult;
/// ```
///
/// (SBPL's `GetActionCost` then multiplies by `max cell cost + 1`; on a binary map that is 1.)
/// Here the angles are the lattice's heading angles (non-uniform sets included) and the
/// linear distance is summed over the primitive's poses.
#[derive(Debug, Clone, PartialEq)]
pub struct SbplCost {
    pub nominal_speed_m_s: f64,
    pub time_to_turn_45_deg_s: f64,
    /// `additionalactioncostmult` per primitive (index order of the set); empty means 1 for all.
    pub multipliers: Vec<u32>,
}

/// How an edge is priced. Cost of an edge over primitive `p`:
///
/// ```text
/// base(p)                                   p.cost (time in seconds by default) or SbplCost
/// + curvature_weight · ∫κ² ds               (trapezoid over p.poses)
/// + reverse_weight · p.duration_s           if p starts or ends at a negative speed level
/// + proximity_weight · p.duration_s · max(0, 1 − c / proximity_distance_m)
///       c = min(clearance at the start cell, clearance at the end cell) in metres
/// ```
///
/// All penalties are ≥ 0, so the heuristics (built from the fixed part) stay admissible.
/// They come on top of whatever the generator already folded into `p.cost` (the spec's
/// [`crate::lattice::spec::CostSpec`]); leave them at 0 to search on `p.cost` alone.
#[derive(Debug, Clone, PartialEq)]
pub struct CostModel {
    /// `None`: the primitive's own `cost`.
    pub sbpl: Option<SbplCost>,
    pub curvature_weight: f64,
    pub reverse_weight: f64,
    pub proximity_weight: f64,
    pub proximity_distance_m: f64,
}

impl Default for CostModel {
    fn default() -> Self {
        Self {
            sbpl: None,
            curvature_weight: 0.0,
            reverse_weight: 0.0,
            proximity_weight: 0.0,
            proximity_distance_m: 0.0,
        }
    }
}

impl CostModel {
    /// SBPL's cost rule, without penalties.
    pub fn sbpl(nominal_speed_m_s: f64, time_to_turn_45_deg_s: f64) -> Self {
        Self {
            sbpl: Some(SbplCost {
                nominal_speed_m_s,
                time_to_turn_45_deg_s,
                multipliers: Vec::new(),
            }),
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), SearchError> {
        let check = |field: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(SearchError::InvalidInput {
                    field,
                    value: format!("{v}"),
                    reason: "must be finite and ≥ 0",
                })
            }
        };
        check("curvature_weight", self.curvature_weight)?;
        check("reverse_weight", self.reverse_weight)?;
        check("proximity_weight", self.proximity_weight)?;
        check("proximity_distance_m", self.proximity_distance_m)?;
        if let Some(s) = &self.sbpl
            && !(s.nominal_speed_m_s.is_finite()
                && s.nominal_speed_m_s > 0.0
                && s.time_to_turn_45_deg_s.is_finite()
                && s.time_to_turn_45_deg_s >= 0.0)
        {
            return Err(SearchError::InvalidInput {
                field: "sbpl",
                value: format!("{s:?}"),
                reason: "nominal speed must be > 0 and the 45° turn time ≥ 0",
            });
        }
        Ok(())
    }
}

/// One outgoing edge of a local (heading, curvature, speed) state. Offsets are in map cells
/// (see [`Lattice::cells_per_lattice_cell`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    pub dx: i32,
    pub dy: i32,
    /// Local index of the start (heading, curvature, speed).
    pub start_local: u16,
    /// Local index of the end (heading, curvature, speed).
    pub end_local: u16,
    /// Index of the primitive in the set.
    pub primitive: u32,
    /// Base cost plus the fixed penalties (curvature, reversing).
    pub cost: f64,
    /// The primitive's duration (for the proximity penalty).
    pub duration_s: f64,
    /// Largest distance (cells) of a swath cell centre from the start cell centre (padded
    /// by 1e-6 relative + 1e-6, see [`super::Obstacles::clearance_cells`]).
    pub reach: f64,
    /// Bounding box `[min dx, min dy, max dx, max dy]` of the swath and the end cell.
    pub bbox: [i32; 4],
    swath: (u32, u32),
    /// The swath's probe groups (see [`SwathGroup`]).
    groups: (u32, u32),
}

/// A block of a swath's cells and the cell nearest the block's middle (its probe): if the
/// distance field at the probe exceeds `radius_cells`, no cell of the block is occupied and
/// the block is not walked. Blocks of 8 × 8 cells turn an open-water check of a ferry's
/// thousand-cell swath into a few dozen look-ups.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwathGroup {
    pub probe: [i16; 2],
    pub radius_cells: f64,
    cells: (u32, u32),
}

/// Side of a swath group's block, in cells.
const GROUP_BLOCK: i32 = 8;

/// Splits a sorted swath into blocks; returns the groups (cell ranges into `out`).
fn group_swath(swath: &[[i16; 2]], out: &mut Vec<[i16; 2]>) -> Vec<SwathGroup> {
    let block = |c: &[i16; 2]| {
        (
            i32::from(c[0]).div_euclid(GROUP_BLOCK),
            i32::from(c[1]).div_euclid(GROUP_BLOCK),
        )
    };
    // Sorted by (block, cell) through one packed integer key per cell: the cells are
    // distinct, so an unstable sort gives the same order, and planner set-up spends most of
    // its time here (a comparison sort computing the block in every comparison took 3×).
    let packed = |c: &[i16; 2]| {
        let (bx, by) = block(c);
        let biased = |v: i32| u64::from((v + 0x8000) as u16);
        biased(bx) << 48
            | biased(by) << 32
            | biased(i32::from(c[0])) << 16
            | biased(i32::from(c[1]))
    };
    let mut keys: Vec<u64> = swath.iter().map(packed).collect();
    keys.sort_unstable();
    let by_block: Vec<[i16; 2]> = keys
        .iter()
        .map(|k| {
            let unbias = |v: u64| ((v & 0xffff) as i32 - 0x8000) as i16;
            [unbias(k >> 16), unbias(*k)]
        })
        .collect();
    let mut groups = Vec::new();
    let mut start = 0;
    while start < by_block.len() {
        let b = block(&by_block[start]);
        let end = start
            + by_block[start..]
                .iter()
                .take_while(|c| block(c) == b)
                .count();
        let cells = &by_block[start..end];
        let middle = [
            f64::from(b.0 * GROUP_BLOCK) + f64::from(GROUP_BLOCK - 1) / 2.0,
            f64::from(b.1 * GROUP_BLOCK) + f64::from(GROUP_BLOCK - 1) / 2.0,
        ];
        let d2 = |c: &[i16; 2], p: [f64; 2]| {
            (f64::from(c[0]) - p[0]).powi(2) + (f64::from(c[1]) - p[1]).powi(2)
        };
        let probe = *cells
            .iter()
            .min_by(|a, b| d2(a, middle).total_cmp(&d2(b, middle)).then(a.cmp(b)))
            .expect("a block holds a cell");
        let p = [f64::from(probe[0]), f64::from(probe[1])];
        let radius = cells.iter().map(|c| d2(c, p)).fold(0.0, f64::max).sqrt();
        let offset = out.len() as u32;
        out.extend_from_slice(cells);
        groups.push(SwathGroup {
            probe,
            // Padded like `reach` against the f32 distance field's rounding.
            radius_cells: radius * (1.0 + 1e-6) + 1e-6,
            cells: (offset, cells.len() as u32),
        });
        start = end;
    }
    groups
}

/// Which relaxation of the lattice the obstacle-aware 2D heuristic runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relaxation {
    /// A 16-connected grid over free cells (the 8 neighbours and the 8 knight moves, step
    /// costs `k·1`, `k·√2`, `k·√5`), where `k` is the smallest, over all moving primitives,
    /// of the primitive's cost divided by the length of the shortest 16-connected chain of
    /// its swath cells from its start cell to its end cell. Every lattice edge thus has a
    /// grid path of no greater cost through its (free) swath: admissible and consistent.
    /// Needs every moving primitive to have such a chain. (A knight step only needs its two
    /// end cells free, so the grid can slip diagonally past a one-cell wall corner that the
    /// lattice cannot: a weaker, still admissible bound there.)
    Grid16,
    /// Any displacement a primitive makes, from any cell, at the cheapest such primitive's
    /// cost, allowed when the cells common to those primitives' swaths are free (so the
    /// footprint's width counts). The default: much tighter than `Grid16` (on the bench's
    /// 500×500 map, 8–170× fewer A* expansions), at one edge per distinct displacement.
    Displacements,
}

/// A displacement of the relaxed (heading-free) lattice used by the 2D heuristic.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Relaxed {
    pub dx: i32,
    pub dy: i32,
    pub cost: f64,
    pub reach: f64,
    pub bbox: [i32; 4],
    pub cells: Vec<[i16; 2]>,
}

/// A primitive set pre-indexed for search under a cost model.
#[derive(Debug, Clone)]
pub struct Lattice {
    /// Map (swath) cell size.
    resolution_m: f64,
    lattice_resolution_m: f64,
    cells_per_lattice_cell: i32,
    headings: HeadingSet,
    /// Speed of each speed level, and its curvature levels.
    speeds: Vec<f64>,
    curvatures: Vec<Vec<f64>>,
    /// Dense local index → (heading, curvature, speed).
    locals: Vec<StartState>,
    /// (heading, curvature, speed) → local index, `u16::MAX` if absent.
    local_lookup: Vec<u16>,
    max_curv: usize,
    n_speeds: usize,
    edges: Vec<Edge>,
    /// `edges[edge_start[l] .. edge_start[l + 1]]` start at local `l`.
    edge_start: Vec<u32>,
    /// Edge indices grouped by end local: `into[into_start[l] .. into_start[l + 1]]`.
    into: Vec<u32>,
    into_start: Vec<u32>,
    cells: Vec<[i16; 2]>,
    /// Swath cells ordered by group, and the groups of every edge.
    group_cells: Vec<[i16; 2]>,
    groups: Vec<SwathGroup>,
    footprint: Vec<Vec<[i16; 2]>>,
    relaxed: Vec<Relaxed>,
    relaxation: Relaxation,
    /// `k` of [`Relaxation::Grid16`], if every moving primitive has a swath chain.
    grid_scale: Option<f64>,
    rate_per_cell: f64,
    /// The median of the positive edge costs.
    median_edge_cost: f64,
    fingerprint: u64,
    cost_model: CostModel,
}

fn median_positive(costs: impl Iterator<Item = f64>) -> f64 {
    let mut positive: Vec<f64> = costs.filter(|&c| c > 0.0).collect();
    positive.sort_by(f64::total_cmp);
    positive.get(positive.len() / 2).copied().unwrap_or(1.0)
}

fn invalid_set(i: usize, what: &str) -> SearchError {
    SearchError::InvalidSet(format!("primitive {i}: {what}"))
}

fn sorted_intersection(a: &[[i16; 2]], b: &[[i16; 2]]) -> Vec<[i16; 2]> {
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out
}

/// Largest distance of a cell centre from the origin, padded (relative 1e-6 plus 1e-6) so
/// that a clearance rounded up (e.g. through `f32`) can never skip a walk that is needed.
fn reach_of(cells: &[[i16; 2]]) -> f64 {
    let r = cells
        .iter()
        .map(|&[x, y]| f64::from(i32::from(x).pow(2) + i32::from(y).pow(2)))
        .fold(0.0, f64::max)
        .sqrt();
    r * (1.0 + 1e-6) + 1e-6
}

fn bbox_of(cells: &[[i16; 2]], end: [i32; 2]) -> [i32; 4] {
    let mut b = [end[0].min(0), end[1].min(0), end[0].max(0), end[1].max(0)];
    for &[x, y] in cells {
        let (x, y) = (i32::from(x), i32::from(y));
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    b
}

/// Length of the shortest 16-connected chain of swath cells from (0, 0) to `end` (steps 1,
/// √2 and √5), if there is one.
fn swath_chain_length(swath: &[[i16; 2]], end: [i32; 2]) -> Option<f64> {
    let pos = |c: [i32; 2]| {
        let (Ok(x), Ok(y)) = (i16::try_from(c[0]), i16::try_from(c[1])) else {
            return None;
        };
        swath.binary_search(&[x, y]).ok()
    };
    let (start, goal) = (pos([0, 0])?, pos(end)?);
    // Dijkstra over the swath's cells with a heap (swaths hold thousands of cells).
    let mut dist = vec![f64::INFINITY; swath.len()];
    let mut heap = std::collections::BinaryHeap::new();
    dist[start] = 0.0;
    heap.push((std::cmp::Reverse(OrderedDistance(0.0)), start));
    while let Some((std::cmp::Reverse(OrderedDistance(d)), u)) = heap.pop() {
        if d > dist[u] {
            continue;
        }
        if u == goal {
            return Some(d);
        }
        let [x, y] = swath[u];
        for (dx, dy, w) in super::heuristic::GRID_STEPS {
            if let Some(v) = pos([i32::from(x) + dx, i32::from(y) + dy])
                && d + w < dist[v]
            {
                dist[v] = d + w;
                heap.push((std::cmp::Reverse(OrderedDistance(d + w)), v));
            }
        }
    }
    None
}

/// A finite distance ordered by `total_cmp`, for the heap above.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrderedDistance(f64);

impl Eq for OrderedDistance {}

impl PartialOrd for OrderedDistance {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrderedDistance {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// ∫κ² ds over a primitive's poses (trapezoid rule on the segment lengths).
fn curvature_integral(p: &Primitive) -> f64 {
    p.poses
        .windows(2)
        .map(|w| {
            let ds = (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
            0.5 * (w[0].curvature_1_m.powi(2) + w[1].curvature_1_m.powi(2)) * ds
        })
        .sum()
}

impl Lattice {
    /// Indexes `set` for search, pricing edges with `costs`; swaths (and the map) at the
    /// lattice resolution.
    pub fn new(set: &PrimitiveSet, costs: &CostModel) -> Result<Self, SearchError> {
        Self::with_swath_resolution(set, costs, set.spec.resolution_m)
    }

    /// As [`Self::new`], for a set whose swaths are at `swath_resolution_m`, a whole fraction
    /// of the lattice resolution (`m = resolution_m / swath_resolution_m` map cells per
    /// lattice cell); the map must then be at `swath_resolution_m`.
    pub fn with_swath_resolution(
        set: &PrimitiveSet,
        costs: &CostModel,
        swath_resolution_m: f64,
    ) -> Result<Self, SearchError> {
        costs.validate()?;
        let spec = &set.spec;
        let headings = spec
            .heading_set()
            .map_err(|e| SearchError::InvalidSet(e.to_string()))?;
        if !(spec.resolution_m.is_finite() && spec.resolution_m > 0.0) {
            return Err(SearchError::InvalidSet(format!(
                "resolution_m = {}",
                spec.resolution_m
            )));
        }
        // Swaths (and the map) may be finer than the lattice: m map cells per lattice cell.
        let map_res = swath_resolution_m;
        let ratio = spec.resolution_m / map_res;
        let m = ratio.round();
        if !(map_res.is_finite() && map_res > 0.0 && m >= 1.0 && (ratio - m).abs() < 1e-6) {
            return Err(SearchError::InvalidSet(format!(
                "resolution_m {} is not a whole multiple of the swath resolution {map_res}",
                spec.resolution_m
            )));
        }
        let m = m as i32;
        if let Some(s) = &costs.sbpl
            && !s.multipliers.is_empty()
            && s.multipliers.len() != set.primitives.len()
        {
            return Err(SearchError::InvalidInput {
                field: "sbpl.multipliers",
                value: format!("{} entries", s.multipliers.len()),
                reason: "need one multiplier per primitive (or none)",
            });
        }
        let nh = headings.len();
        let speeds: Vec<f64> = spec.speeds.iter().map(|s| s.speed_m_s).collect();
        let curvatures: Vec<Vec<f64>> = spec
            .speeds
            .iter()
            .map(|s| s.curvatures_1_m.clone())
            .collect();
        if nh > usize::from(u16::MAX) || speeds.len() > 256 {
            return Err(SearchError::InvalidSet(
                "too many headings or speeds".into(),
            ));
        }
        let max_curv = curvatures.iter().map(Vec::len).max().unwrap_or(1).max(1);
        let n_speeds = speeds.len();
        let check_state = |i: usize, h: u16, c: u8, v: u8| -> Result<(), SearchError> {
            if usize::from(h) >= nh {
                return Err(invalid_set(i, "heading index out of range"));
            }
            if usize::from(v) >= n_speeds {
                return Err(invalid_set(i, "speed index out of range"));
            }
            if usize::from(c) >= curvatures[usize::from(v)].len() {
                return Err(invalid_set(i, "curvature index out of range"));
            }
            Ok(())
        };
        // Local states: every (heading, curvature, speed) a primitive starts or ends at.
        let mut locals: Vec<StartState> = Vec::new();
        for (i, p) in set.primitives.iter().enumerate() {
            check_state(i, p.start.heading, p.start.curvature, p.start.speed)?;
            check_state(i, p.end.heading, p.end.curvature, p.end.speed)?;
            locals.push(p.start);
            locals.push(StartState {
                heading: p.end.heading,
                curvature: p.end.curvature,
                speed: p.end.speed,
            });
        }
        locals.sort();
        locals.dedup();
        if locals.len() >= usize::from(u16::MAX) {
            return Err(SearchError::InvalidSet("too many local states".into()));
        }
        let lookup_index = |s: StartState| -> usize {
            (usize::from(s.heading) * max_curv + usize::from(s.curvature)) * n_speeds
                + usize::from(s.speed)
        };
        let mut local_lookup = vec![u16::MAX; nh * max_curv * n_speeds];
        for (l, &s) in locals.iter().enumerate() {
            local_lookup[lookup_index(s)] = l as u16;
        }

        // Edges.
        let mut by_start: Vec<Vec<(Edge, Vec<[i16; 2]>)>> = vec![Vec::new(); locals.len()];
        for (i, p) in set.primitives.iter().enumerate() {
            let mut swath: Vec<[i16; 2]> = Vec::with_capacity(p.swath.len());
            for &[x, y] in &p.swath {
                let (Ok(x), Ok(y)) = (i16::try_from(x), i16::try_from(y)) else {
                    return Err(invalid_set(i, "swath offset does not fit in 16 bits"));
                };
                swath.push([x, y]);
            }
            swath.sort_unstable();
            swath.dedup();
            let (Some(edx), Some(edy)) =
                (p.end.dx_cells.checked_mul(m), p.end.dy_cells.checked_mul(m))
            else {
                return Err(invalid_set(i, "end offset does not fit in 16 bits"));
            };
            if i16::try_from(edx).is_err() || i16::try_from(edy).is_err() {
                return Err(invalid_set(i, "end offset does not fit in 16 bits"));
            }
            let base = match &costs.sbpl {
                None => p.cost,
                Some(s) => {
                    let linear: f64 = p
                        .poses
                        .windows(2)
                        .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
                        .sum();
                    let linear_time = linear / s.nominal_speed_m_s;
                    let dtheta = angle_difference(
                        headings.angle_rad(usize::from(p.end.heading)),
                        headings.angle_rad(usize::from(p.start.heading)),
                    )
                    .abs();
                    let angular_time = if s.time_to_turn_45_deg_s > 0.0 {
                        dtheta / (FRAC_PI_4 / s.time_to_turn_45_deg_s)
                    } else {
                        0.0
                    };
                    let mult = s.multipliers.get(i).copied().unwrap_or(1);
                    (1000.0 * linear_time.max(angular_time)).ceil() * f64::from(mult)
                }
            };
            let reversing =
                speeds[usize::from(p.start.speed)] < 0.0 || speeds[usize::from(p.end.speed)] < 0.0;
            let mut cost = base;
            if costs.curvature_weight > 0.0 {
                cost += costs.curvature_weight * curvature_integral(p);
            }
            if reversing && costs.reverse_weight > 0.0 {
                cost += costs.reverse_weight * p.duration_s;
            }
            if !(cost.is_finite() && cost >= 0.0) {
                return Err(invalid_set(i, "cost must be finite and ≥ 0"));
            }
            let end_local = local_lookup[lookup_index(StartState {
                heading: p.end.heading,
                curvature: p.end.curvature,
                speed: p.end.speed,
            })];
            let edge = Edge {
                dx: edx,
                dy: edy,
                start_local: local_lookup[lookup_index(p.start)],
                end_local,
                primitive: i as u32,
                cost,
                duration_s: if p.duration_s.is_finite() {
                    p.duration_s.max(0.0)
                } else {
                    0.0
                },
                reach: reach_of(&swath),
                bbox: bbox_of(&swath, [edx, edy]),
                swath: (0, 0),
                groups: (0, 0),
            };
            by_start[local_lookup[lookup_index(p.start)] as usize].push((edge, swath));
        }
        let mut edges = Vec::new();
        let mut edge_start = vec![0u32];
        let mut cells: Vec<[i16; 2]> = Vec::new();
        let mut group_cells: Vec<[i16; 2]> = Vec::new();
        let mut groups: Vec<SwathGroup> = Vec::new();
        let mut edge_swaths: Vec<Vec<[i16; 2]>> = Vec::new();
        for list in by_start {
            for (mut e, swath) in list {
                e.swath = (cells.len() as u32, swath.len() as u32);
                let mine = group_swath(&swath, &mut group_cells);
                e.groups = (groups.len() as u32, mine.len() as u32);
                groups.extend(mine);
                cells.extend_from_slice(&swath);
                edges.push(e);
                edge_swaths.push(swath);
            }
            edge_start.push(edges.len() as u32);
        }
        // Edges by end local.
        let mut into_lists: Vec<Vec<u32>> = vec![Vec::new(); locals.len()];
        for (k, e) in edges.iter().enumerate() {
            into_lists[usize::from(e.end_local)].push(k as u32);
        }
        let mut into = Vec::new();
        let mut into_start = vec![0u32];
        for l in into_lists {
            into.extend(l);
            into_start.push(into.len() as u32);
        }
        // Footprints: the cells common to every swath leaving a local state and to every
        // swath entering it (shifted to the state's cell). Both contain the footprint at the
        // state (swaths are conservative); their intersection is close to it. Every move
        // from and every move to the state touches these cells, so a collision there means
        // the state can be neither left nor reached: the check never rejects a plannable
        // query.
        let mut footprint = Vec::with_capacity(locals.len());
        for l in 0..locals.len() {
            let mut acc: Option<Vec<[i16; 2]>> = None;
            let mut meet = |cells: Vec<[i16; 2]>| {
                acc = Some(match acc.take() {
                    None => cells,
                    Some(a) => sorted_intersection(&a, &cells),
                });
            };
            for k in edge_start[l]..edge_start[l + 1] {
                meet(edge_swaths[k as usize].clone());
            }
            for k in into_start[l]..into_start[l + 1] {
                let e = &edges[into[k as usize] as usize];
                let mut shifted: Vec<[i16; 2]> = edge_swaths[into[k as usize] as usize]
                    .iter()
                    .map(|&[x, y]| [x - e.dx as i16, y - e.dy as i16])
                    .collect();
                shifted.sort_unstable();
                meet(shifted);
            }
            footprint.push(acc.unwrap_or_default());
        }
        // Relaxed displacements for the 2D heuristic.
        let mut disp: Vec<(i32, i32, f64, Vec<[i16; 2]>)> = Vec::new();
        {
            let mut order: Vec<usize> = (0..edges.len()).collect();
            order.sort_by_key(|&k| (edges[k].dx, edges[k].dy, k));
            for k in order {
                let e = &edges[k];
                if e.dx == 0 && e.dy == 0 {
                    continue;
                }
                match disp.last_mut() {
                    Some(d) if d.0 == e.dx && d.1 == e.dy => {
                        d.2 = d.2.min(e.cost);
                        d.3 = sorted_intersection(&d.3, &edge_swaths[k]);
                    }
                    _ => disp.push((e.dx, e.dy, e.cost, edge_swaths[k].clone())),
                }
            }
        }
        let relaxed: Vec<Relaxed> = disp
            .into_iter()
            .map(|(dx, dy, cost, mut cells)| {
                // A relaxation may check fewer cells: keep at most 16, evenly spread.
                if cells.len() > 16 {
                    let n = cells.len();
                    cells = (0..16).map(|i| cells[i * (n - 1) / 15]).collect();
                }
                Relaxed {
                    dx,
                    dy,
                    cost,
                    reach: reach_of(&cells),
                    bbox: bbox_of(&cells, [dx, dy]),
                    cells,
                }
            })
            .collect();
        let rate_per_cell = relaxed
            .iter()
            .map(|r| r.cost / f64::from(r.dx * r.dx + r.dy * r.dy).sqrt())
            .fold(f64::INFINITY, f64::min);
        // The Grid16 scale is computed when that relaxation is chosen (it walks every swath).
        let grid_scale = None;
        let rate_per_cell = if rate_per_cell.is_finite() {
            rate_per_cell
        } else {
            0.0
        };
        // FNV-1a over what the free-space table depends on.
        let mut fingerprint = 0xcbf2_9ce4_8422_2325u64;
        let mut mix = |v: u64| {
            for b in v.to_le_bytes() {
                fingerprint ^= u64::from(b);
                fingerprint = fingerprint.wrapping_mul(0x0100_0000_01b3);
            }
        };
        mix(locals.len() as u64);
        for s in &locals {
            mix(u64::from(s.heading) << 16 | u64::from(s.curvature) << 8 | u64::from(s.speed));
        }
        for (l, w) in edge_start.windows(2).enumerate() {
            for e in &edges[w[0] as usize..w[1] as usize] {
                mix(l as u64);
                mix(e.dx as u64);
                mix(e.dy as u64);
                mix(u64::from(e.end_local));
                mix(e.cost.to_bits());
            }
        }
        let median_edge_cost = median_positive(edges.iter().map(|e| e.cost));
        Ok(Self {
            resolution_m: map_res,
            lattice_resolution_m: spec.resolution_m,
            cells_per_lattice_cell: m,
            headings,
            speeds,
            curvatures,
            locals,
            local_lookup,
            max_curv,
            n_speeds,
            edges,
            edge_start,
            into,
            into_start,
            cells,
            group_cells,
            groups,
            footprint,
            relaxed,
            relaxation: Relaxation::Displacements,
            grid_scale,
            rate_per_cell,
            median_edge_cost,
            fingerprint,
            cost_model: costs.clone(),
        })
    }

    /// Replaces the start and goal footprints with caller-given cells per heading index
    /// (relative to the state's cell), e.g. the footprint polygon rasterised at each heading.
    /// (The default, derived from the swaths, can only include cells every move touches; a
    /// rasterised footprint is exact.)
    pub fn with_footprints(mut self, per_heading: &[Vec<[i32; 2]>]) -> Result<Self, SearchError> {
        if per_heading.len() != self.headings.len() {
            return Err(SearchError::InvalidInput {
                field: "footprints",
                value: format!("{} headings", per_heading.len()),
                reason: "need one cell list per heading",
            });
        }
        let mut conv = Vec::with_capacity(per_heading.len());
        for cells in per_heading {
            let mut v = Vec::with_capacity(cells.len());
            for &[x, y] in cells {
                let (Ok(x), Ok(y)) = (i16::try_from(x), i16::try_from(y)) else {
                    return Err(SearchError::InvalidInput {
                        field: "footprints",
                        value: format!("[{x}, {y}]"),
                        reason: "offset does not fit in 16 bits",
                    });
                };
                v.push([x, y]);
            }
            v.sort_unstable();
            v.dedup();
            conv.push(v);
        }
        for (l, s) in self.locals.iter().enumerate() {
            self.footprint[l] = conv[usize::from(s.heading)].clone();
        }
        Ok(self)
    }

    /// Cell size in metres of the map the lattice plans on: the swath resolution (the
    /// spec's `footprint.swath_resolution_m`, by default its `resolution_m`). Search
    /// coordinates (`col`, `row`) and swath and edge offsets are in these cells.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }
    /// The lattice spacing in metres (the spec's `resolution_m`).
    pub fn lattice_resolution_m(&self) -> f64 {
        self.lattice_resolution_m
    }
    /// Map cells per lattice cell (`m`): lattice points are the cells whose column and row
    /// are multiples of `m`, and edge offsets are `m ×` the primitives' `dx_cells, dy_cells`.
    pub fn cells_per_lattice_cell(&self) -> i32 {
        self.cells_per_lattice_cell
    }
    /// The heading set.
    pub fn headings(&self) -> &HeadingSet {
        &self.headings
    }
    /// Speed of each speed level (m/s).
    pub fn speeds(&self) -> &[f64] {
        &self.speeds
    }
    /// Curvature levels of each speed level (1/m).
    pub fn curvatures(&self) -> &[Vec<f64>] {
        &self.curvatures
    }
    /// The cost model the edges were priced with.
    pub fn cost_model(&self) -> &CostModel {
        &self.cost_model
    }
    /// Number of local (heading, curvature, speed) states.
    pub fn local_count(&self) -> usize {
        self.locals.len()
    }
    /// The (heading, curvature, speed) of local index `l`.
    pub fn local_state(&self, l: u16) -> StartState {
        self.locals[usize::from(l)]
    }
    /// The local index of a (heading, curvature, speed) triple, if any primitive uses it.
    pub fn local_index(&self, s: StartState) -> Option<u16> {
        if usize::from(s.heading) >= self.headings.len()
            || usize::from(s.curvature) >= self.max_curv
            || usize::from(s.speed) >= self.n_speeds
        {
            return None;
        }
        let i = (usize::from(s.heading) * self.max_curv + usize::from(s.curvature)) * self.n_speeds
            + usize::from(s.speed);
        match self.local_lookup[i] {
            u16::MAX => None,
            l => Some(l),
        }
    }
    /// The edges leaving local state `l`.
    #[inline]
    pub fn edges_from(&self, l: u16) -> &[Edge] {
        let l = usize::from(l);
        &self.edges[self.edge_start[l] as usize..self.edge_start[l + 1] as usize]
    }
    /// Index in [`Self::edges`] of the first edge leaving local state `l`.
    #[inline]
    pub fn edge_offset(&self, l: u16) -> usize {
        self.edge_start[usize::from(l)] as usize
    }
    /// All edges (grouped by start local).
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }
    /// Indices (into [`Self::edges`]) of the edges ending at local state `l`.
    pub fn edges_into(&self, l: u16) -> &[u32] {
        let l = usize::from(l);
        &self.into[self.into_start[l] as usize..self.into_start[l + 1] as usize]
    }
    /// The swath cells of an edge, relative to its start cell.
    #[inline]
    /// True if no cell of `e`'s swath, placed at `(col, row)`, is occupied. Blocks whose
    /// probe clearance proves them free are not walked. The swath must lie inside the map.
    pub fn swath_free<O: super::Obstacles>(
        &self,
        obstacles: &O,
        col: i32,
        row: i32,
        e: &Edge,
    ) -> bool {
        let groups = &self.groups[e.groups.0 as usize..(e.groups.0 + e.groups.1) as usize];
        groups.iter().all(|g| {
            let [px, py] = g.probe;
            obstacles.clearance_cells(col + i32::from(px), row + i32::from(py)) > g.radius_cells
                || obstacles.cells_free(
                    col,
                    row,
                    &self.group_cells[g.cells.0 as usize..(g.cells.0 + g.cells.1) as usize],
                )
        })
    }

    pub fn swath(&self, e: &Edge) -> &[[i16; 2]] {
        &self.cells[e.swath.0 as usize..(e.swath.0 + e.swath.1) as usize]
    }
    /// Cells checked at a start or goal state with local index `l` (relative to its cell):
    /// the cells common to all swaths leaving and entering the state, unless replaced by
    /// [`Self::with_footprints`].
    pub fn footprint(&self, l: u16) -> &[[i16; 2]] {
        &self.footprint[usize::from(l)]
    }
    /// The smallest edge cost per cell of displacement (the Euclidean heuristic's rate).
    pub fn rate_per_cell(&self) -> f64 {
        self.rate_per_cell
    }
    /// The median of the positive edge costs (1 if there is none).
    pub(crate) fn median_edge_cost(&self) -> f64 {
        self.median_edge_cost
    }
    /// The relaxation the 2D heuristic uses.
    pub fn relaxation(&self) -> Relaxation {
        self.relaxation
    }
    /// Chooses the 2D heuristic's relaxation; `Grid16` needs every moving primitive's swath to
    /// hold an 8-connected chain from its start cell to its end cell.
    pub fn with_relaxation(mut self, r: Relaxation) -> Result<Self, SearchError> {
        if r == Relaxation::Grid16 && self.grid_scale.is_none() {
            self.grid_scale = self.compute_grid_scale();
        }
        if r == Relaxation::Grid16 && self.grid_scale.is_none() {
            return Err(SearchError::InvalidInput {
                field: "relaxation",
                value: "Grid16".into(),
                reason: "a moving primitive's swath has no 8-connected chain from start to end",
            });
        }
        self.relaxation = r;
        Ok(self)
    }
    /// Grid16 scale: min over moving edges of cost / shortest 16-chain through the swath.
    fn compute_grid_scale(&self) -> Option<f64> {
        let mut scale = f64::INFINITY;
        for e in &self.edges {
            if e.dx == 0 && e.dy == 0 {
                continue;
            }
            scale = scale.min(e.cost / swath_chain_length(self.swath(e), [e.dx, e.dy])?);
        }
        scale.is_finite().then_some(scale)
    }

    /// The step cost `k` of the `Grid16` relaxation (per orthogonal step), once that
    /// relaxation is chosen ([`Self::with_relaxation`]).
    pub fn grid_scale(&self) -> Option<f64> {
        self.grid_scale
    }
    pub(crate) fn relaxed(&self) -> &[Relaxed] {
        &self.relaxed
    }
    /// A checksum of the local states and edge costs (the free-space table depends on them).
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
    /// Unpacks a key.
    pub fn unpack(&self, key: StateKey) -> LatticeState {
        let s = self.locals[usize::from(key.local())];
        LatticeState {
            col: key.col(),
            row: key.row(),
            heading: s.heading,
            curvature: s.curvature,
            speed: s.speed,
        }
    }
    /// Packs a state, if its (heading, curvature, speed) is a local state and its cell fits.
    pub fn pack(&self, s: LatticeState) -> Option<StateKey> {
        if !(0..StateKey::COORD_LIMIT).contains(&s.col)
            || !(0..StateKey::COORD_LIMIT).contains(&s.row)
        {
            return None;
        }
        let l = self.local_index(StartState {
            heading: s.heading,
            curvature: s.curvature,
            speed: s.speed,
        })?;
        Some(StateKey::pack(s.col, s.row, l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::synthetic::synthetic_set;

    #[test]
    fn state_keys_round_trip() {
        for (c, r, l) in [
            (0, 0, 0),
            (1, 2, 3),
            ((1 << 24) - 1, (1 << 24) - 1, u16::MAX),
        ] {
            let k = StateKey::pack(c, r, l);
            assert_eq!((k.col(), k.row(), k.local()), (c, r, l));
        }
        let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
        let lat = Lattice::new(&set, &CostModel::default()).unwrap();
        let s = LatticeState {
            col: 17,
            row: 4,
            heading: 9,
            curvature: 0,
            speed: 0,
        };
        assert_eq!(lat.unpack(lat.pack(s).unwrap()), s);
        assert!(lat.pack(LatticeState { heading: 99, ..s }).is_none());
        assert!(lat.pack(LatticeState { col: -1, ..s }).is_none());
    }

    #[test]
    fn chains_follow_the_swath() {
        let straight = [[0, 0], [1, 0], [2, 0], [3, 0]];
        assert_eq!(swath_chain_length(&straight, [3, 0]), Some(3.0));
        assert_eq!(swath_chain_length(&straight, [3, 1]), None);
        // A knight step is one step of √5.
        let k = swath_chain_length(&[[0, 0], [2, 1]], [2, 1]).unwrap();
        assert!((k - 5f64.sqrt()).abs() < 1e-12);
        assert_eq!(swath_chain_length(&[[0, 0], [3, 3]], [3, 3]), None);
    }

    #[test]
    fn footprints_lie_in_every_swath_of_their_state() {
        let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, true);
        let lat = Lattice::new(&set, &CostModel::default()).unwrap();
        for l in 0..lat.local_count() as u16 {
            let fp = lat.footprint(l);
            assert!(fp.contains(&[0, 0]));
            for e in lat.edges_from(l) {
                for c in fp {
                    assert!(lat.swath(e).contains(c));
                }
            }
        }
        let lat = lat.with_relaxation(Relaxation::Grid16).unwrap();
        assert!(lat.grid_scale().is_some());
        assert!(lat.rate_per_cell() > 0.99 && lat.rate_per_cell() <= 1.0 + 1e-12);
    }
}
