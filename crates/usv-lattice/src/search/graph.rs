//! The searchable lattice: a primitive set pre-indexed by local (heading, curvature, speed)
//! state, with edge costs under a [`CostModel`], swaths and their probe groups, start and
//! goal footprints, and the relaxation the 2D heuristic runs on.

use std::sync::OnceLock;

use crate::cancel::Cancel;
use crate::lattice::HeadingSet;
use crate::primitive::{MotionState, PrimitiveSet};

use super::cost::CostModel;
use super::error::SearchError;
use super::local_states::LocalStates;
use super::nav2_cost::{
    Nav2Class, PricedEdge, PricingContext, cell_multiplier_rows, priced_edges, turn_class_gap,
    turn_class_slack,
};
use super::obstacles::Obstacles;
use super::relaxation::{
    Relaxation, Relaxed, chain_costs, relaxed_displacements, swath_chain_length,
};
use super::sbpl_rule::SbplEdgeRule;
use super::state::{LatticeState, StateKey};
use super::swath_check::{SwathGroup, bbox_of, common_cells, group_swath, reach_of};

/// One outgoing edge of a local (heading, curvature, speed) state. Offsets are in map cells
/// (see [`LatticeGraph::cells_per_lattice_cell`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    /// Offset of the end cell along x (map cells).
    pub dx: i32,
    /// Offset of the end cell along y (map cells).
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
    /// by 1e-6 relative + 1e-6, see [`Obstacles::clearance_cells`]).
    pub reach: f64,
    /// Bounding box `[min dx, min dy, max dx, max dy]` of the swath and the end cell.
    pub bbox: [i32; 4],
    /// The swath's cells: a range (offset, length) of the lattice's cells.
    swath: (u32, u32),
    /// The swath's probe groups (see [`SwathGroup`]).
    groups: (u32, u32),
    /// The row of the cell multipliers that prices it on a graded map ([`super::Nav2CellRule`]:
    /// always the model's own but for Nav2's turns on the spot and start moves).
    cell_rule: u8,
}

/// Swaths of at most this many cells are walked whole by [`LatticeGraph::swath_cost`].
const SHORT_SWATH_CELLS: u32 = 24;

/// A primitive set pre-indexed for search under a cost model.
#[derive(Debug, Clone)]
pub struct LatticeGraph {
    /// Map (swath) cell size.
    resolution_m: f64,
    lattice_resolution_m: f64,
    cells_per_lattice_cell: i32,
    headings: HeadingSet,
    /// Speed of each speed level, and its curvature levels.
    speeds: Vec<f64>,
    curvatures: Vec<Vec<f64>>,
    /// Local index ↔ (heading, curvature, speed), in the incoming-turn classes.
    locals: LocalStates,
    /// Under Nav2's rule, the largest [`turn_class_gap`] of a primitive; the dominance
    /// slack between the two turning classes on a binary and on a graded map.
    turn_class_slack: Option<[f64; 2]>,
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
    /// The relaxed moves' chain costs ([`chain_costs`]), made on first use.
    chain_costs: OnceLock<Vec<f64>>,
    relaxation: Relaxation,
    /// `k` of [`Relaxation::Grid16`], if every moving primitive has a swath chain.
    grid_scale: Option<f64>,
    rate_per_cell: f64,
    /// The median of the positive edge costs.
    median_edge_cost: f64,
    fingerprint: u64,
    cost_model: CostModel,
    /// Per [`super::Nav2CellRule`] (row 3 unused), the multiplier of every cell cost: row 0 is
    /// [`CostModel::cell_multiplier`].
    cell_multipliers: Box<[[f64; 256]; 4]>,
    /// SBPL's polygon test ([`super::SbplCollision`]), under SBPL's rule with one: the
    /// swaths are then the centre cells.
    sbpl_rule: Option<SbplEdgeRule>,
}

fn median_positive(costs: impl Iterator<Item = f64>) -> f64 {
    let mut positive: Vec<f64> = costs.filter(|&c| c > 0.0).collect();
    positive.sort_by(f64::total_cmp);
    positive.get(positive.len() / 2).copied().unwrap_or(1.0)
}

fn invalid_set(i: usize, what: &str) -> SearchError {
    SearchError::InvalidSet(format!("primitive {i}: {what}"))
}

impl LatticeGraph {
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
        Self::with_swath_resolution_cancellable(set, costs, swath_resolution_m, Cancel::NEVER)
    }

    /// As [`Self::with_swath_resolution`], stopping with [`SearchError::Cancelled`] (0
    /// expansions) once `cancel` is raised: it is polled once per primitive and per local
    /// state.
    pub fn with_swath_resolution_cancellable(
        set: &PrimitiveSet,
        costs: &CostModel,
        swath_resolution_m: f64,
        cancel: Cancel<'_>,
    ) -> Result<Self, SearchError> {
        let poll = || {
            cancel
                .check()
                .map_err(|_| SearchError::Cancelled { expansions: 0 })
        };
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
        let (sbpl_rule, centre_cells) = match costs.sbpl.as_ref().and_then(|s| s.collision.as_ref())
        {
            Some(c) if m == 1 => {
                let (rule, centres) = SbplEdgeRule::new(c, set.primitives.len())?;
                (Some(rule), centres)
            }
            Some(_) => {
                return Err(SearchError::InvalidSet(
                    "SBPL's collision rule needs swaths at the lattice resolution".into(),
                ));
            }
            None => (None, Vec::new()),
        };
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
        let locals = LocalStates::new(set, nh, &curvatures, costs)?;
        let classes = locals.classes();
        let pricing = PricingContext {
            costs,
            classes,
            headings: &headings,
            speeds: &speeds,
            lattice_resolution_m: spec.resolution_m,
        };

        // Edges.
        let mut class_gap = 0.0f64;
        let mut by_start: Vec<Vec<(Edge, Vec<[i16; 2]>)>> = vec![Vec::new(); locals.len()];
        for (i, p) in set.primitives.iter().enumerate() {
            poll()?;
            let mut swath: Vec<[i16; 2]> = Vec::with_capacity(p.swath.len());
            if let Some(centres) = centre_cells.get(i) {
                // Under SBPL's polygon test the swath is the centre cells (sorted).
                swath.clone_from(centres);
            } else {
                for &[x, y] in &p.swath {
                    let (Ok(x), Ok(y)) = (i16::try_from(x), i16::try_from(y)) else {
                        return Err(invalid_set(i, "swath offset does not fit in 16 bits"));
                    };
                    swath.push([x, y]);
                }
                swath.sort_unstable();
                swath.dedup();
            }
            let (Some(edx), Some(edy)) =
                (p.end.dx_cells.checked_mul(m), p.end.dy_cells.checked_mul(m))
            else {
                return Err(invalid_set(i, "end offset does not fit in 16 bits"));
            };
            if i16::try_from(edx).is_err() || i16::try_from(edy).is_err() {
                return Err(invalid_set(i, "end offset does not fit in 16 bits"));
            }
            let end = MotionState {
                heading: p.end.heading,
                curvature: p.end.curvature,
                speed: p.end.speed,
            };
            let (Some(start_local), Some(end_local)) = (locals.index(p.start), locals.index(end))
            else {
                return Err(invalid_set(i, "state not indexed"));
            };
            let (start_local, end_local) = (usize::from(start_local), usize::from(end_local));
            let priced = priced_edges(&pricing, i, p, start_local, end_local);
            class_gap = class_gap.max(turn_class_gap(&priced));
            let (reach, bbox) = (reach_of(&swath), bbox_of(&swath, [edx, edy]));
            let n_priced = priced.len();
            for (j, e) in priced.into_iter().enumerate() {
                let PricedEdge {
                    from,
                    to,
                    cost,
                    rule,
                } = e;
                if !(cost.is_finite() && cost >= 0.0) {
                    return Err(invalid_set(i, "cost must be finite and ≥ 0"));
                }
                let edge = Edge {
                    dx: edx,
                    dy: edy,
                    start_local: from as u16,
                    end_local: to as u16,
                    primitive: i as u32,
                    cost,
                    duration_s: if p.duration_s.is_finite() {
                        p.duration_s.max(0.0)
                    } else {
                        0.0
                    },
                    reach,
                    bbox,
                    swath: (0, 0),
                    groups: (0, 0),
                    cell_rule: rule as u8,
                };
                let cells = if j + 1 == n_priced {
                    std::mem::take(&mut swath)
                } else {
                    swath.clone()
                };
                by_start[from].push((edge, cells));
            }
        }
        let mut edges = Vec::new();
        let mut edge_start = vec![0u32];
        let mut cells: Vec<[i16; 2]> = Vec::new();
        let mut group_cells: Vec<[i16; 2]> = Vec::new();
        let mut groups: Vec<SwathGroup> = Vec::new();
        let mut edge_swaths: Vec<Vec<[i16; 2]>> = Vec::new();
        for list in by_start {
            poll()?;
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
        // Footprints: the cells every move from and to the state touches (`common_cells`).
        let mut footprint = Vec::with_capacity(locals.len());
        for l in 0..locals.len() {
            poll()?;
            let leaving = (edge_start[l]..edge_start[l + 1]).map(|k| &edge_swaths[k as usize][..]);
            let entering = (into_start[l]..into_start[l + 1]).map(|k| {
                let k = into[k as usize] as usize;
                (&edge_swaths[k][..], [edges[k].dx, edges[k].dy])
            });
            footprint.push(common_cells(leaving, entering));
        }
        poll()?;
        let moves: Vec<(i32, i32, f64)> = edges.iter().map(|e| (e.dx, e.dy, e.cost)).collect();
        let relaxed = relaxed_displacements(&moves, &edge_swaths);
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
        for s in locals.states() {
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
        let cell_multipliers = Box::new(cell_multiplier_rows(costs));
        let turn_class_slack = turn_class_slack(costs, class_gap, &cell_multipliers[0]);
        Ok(Self {
            resolution_m: map_res,
            lattice_resolution_m: spec.resolution_m,
            cells_per_lattice_cell: m,
            headings,
            speeds,
            curvatures,
            locals,
            edges,
            edge_start,
            into,
            into_start,
            cells,
            group_cells,
            groups,
            footprint,
            relaxed,
            chain_costs: OnceLock::new(),
            relaxation: Relaxation::Displacements,
            grid_scale,
            rate_per_cell,
            median_edge_cost,
            fingerprint,
            cost_model: costs.clone(),
            cell_multipliers,
            turn_class_slack,
            sbpl_rule,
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
        for (l, s) in self.locals.states().iter().enumerate() {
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
    pub fn local_state(&self, l: u16) -> MotionState {
        self.locals.state(l)
    }
    /// The local index of a (heading, curvature, speed) triple, if any primitive uses it.
    pub fn local_index(&self, s: MotionState) -> Option<u16> {
        self.locals.index(s)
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
    /// True if no cell of `e`'s swath, placed at `(col, row)`, is occupied. Blocks whose
    /// probe clearance proves them free are not walked. The swath must lie inside the map.
    #[inline]
    pub fn swath_free<O: Obstacles>(&self, obstacles: &O, col: i32, row: i32, e: &Edge) -> bool {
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

    /// The highest traversal cost ([`Obstacles::cell_cost`]) of `e`'s swath placed at
    /// `(col, row)`, [`super::BLOCKED`] if a cell is blocked. Blocks whose probe's cost
    /// clearance proves them free of cost are not walked. The swath must lie inside the map.
    #[inline]
    pub fn swath_cost<O: Obstacles>(&self, obstacles: &O, col: i32, row: i32, e: &Edge) -> u8 {
        // A short swath is walked whole: cheaper than a clearance look-up per block.
        if e.swath.1 <= SHORT_SWATH_CELLS {
            return obstacles.cells_max_cost(col, row, self.swath(e));
        }
        let groups = &self.groups[e.groups.0 as usize..(e.groups.0 + e.groups.1) as usize];
        let mut max = 0;
        for g in groups {
            let [px, py] = g.probe;
            if obstacles.cost_clearance_cells(col + i32::from(px), row + i32::from(py))
                > g.radius_cells
            {
                continue;
            }
            let cells = &self.group_cells[g.cells.0 as usize..(g.cells.0 + g.cells.1) as usize];
            let c = obstacles.cells_max_cost(col, row, cells);
            if c == super::BLOCKED {
                return c;
            }
            max = max.max(c);
        }
        max
    }

    /// Whether edges are tested and priced by cell cost ([`Self::edge_cell_cost`]) rather
    /// than by [`Self::swath_free`]: on a graded map, and under SBPL's polygon test on any.
    #[inline]
    pub fn prices_cells<O: Obstacles>(&self, obstacles: &O) -> bool {
        obstacles.graded() || self.sbpl_rule.is_some()
    }

    /// The highest cell cost that prices edge `e` from `(col, row)`, [`super::BLOCKED`] if
    /// the edge is refused: [`Self::swath_cost`], or under SBPL's polygon test SBPL's own
    /// (see [`super::SbplCollision`]). `cost_clearance` is the start cell's
    /// [`Obstacles::cost_clearance_cells`] (0 reads every cell): within it no cell costs
    /// anything. The edge's bounding box must lie inside the map. The one edge evaluation
    /// of every search (A*, weighted A*, ARA*, SIPP) and of a path's cost.
    #[inline]
    pub fn edge_cell_cost<O: Obstacles>(
        &self,
        obstacles: &O,
        col: i32,
        row: i32,
        e: &Edge,
        cost_clearance: f64,
    ) -> u8 {
        let swath_max = if cost_clearance > e.reach {
            0
        } else {
            self.swath_cost(obstacles, col, row, e)
        };
        match &self.sbpl_rule {
            None => swath_max,
            Some(rule) => rule.cost(
                obstacles,
                col,
                row,
                (e.dx, e.dy),
                e.primitive,
                swath_max,
                cost_clearance,
            ),
        }
    }

    /// [`CostModel::cell_multiplier`] of a cell cost, from a table.
    #[inline(always)]
    pub fn cell_multiplier(&self, c: u8) -> f64 {
        self.cell_multipliers[0][usize::from(c)]
    }

    /// The multiplier of edge `e`'s cost when the highest cell cost under its swath is `c`:
    /// [`Self::cell_multiplier`], but for Nav2's turns on the spot and start moves (see
    /// [`super::Nav2CellRule`]).
    #[inline(always)]
    pub fn edge_cell_multiplier(&self, e: &Edge, c: u8) -> f64 {
        self.cell_multipliers[usize::from(e.cell_rule & 3)][usize::from(c)]
    }

    /// True if some edge enters local state `l` or, under Nav2's rule, the same state in
    /// another incoming-turn class (a start in class [`Nav2Class::Start`] that is also the
    /// goal is reached without a move).
    pub fn is_reached(&self, l: u16) -> bool {
        self.locals
            .classes()
            .siblings(usize::from(l))
            .any(|k| !self.edges_into(k as u16).is_empty())
    }

    /// The incoming-turn class of local state `l` under Nav2's rule (see the `nav2_cost`
    /// module); [`Nav2Class::Start`] for every state under the other rules.
    pub fn nav2_class(&self, l: u16) -> Nav2Class {
        self.locals.classes().class_of(usize::from(l))
    }

    /// Under Nav2's rule, the same state as local `l` in the other turning class, and the
    /// slack by which a state reached there must be cheaper to dominate one reached at `l`
    /// (on a graded map if `graded`; see the `nav2_cost` module): a search may drop a state
    /// so dominated. `None` in the start class and under the other rules.
    #[inline]
    pub fn turn_class_sibling(&self, l: u16, graded: bool) -> Option<(u16, f64)> {
        let slack = self.turn_class_slack?[usize::from(graded)];
        let other = self.locals.classes().other_turn(usize::from(l))?;
        Some((other as u16, slack))
    }

    /// The swath cells of an edge, relative to its start cell.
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
    /// The largest clearance (cells) the search compares a cell's clearance against: the
    /// reaches of the edges and of the relaxed moves, and the swath groups' radii. A
    /// clearance known only up to a bound above it loses no early-out
    /// ([`super::MapObstacles::for_search_cancellable`]).
    pub fn max_clearance_compared(&self) -> f64 {
        let edges = self.edges.iter().map(|e| e.reach);
        let relaxed = self.relaxed.iter().map(|m| m.reach);
        let groups = self.groups.iter().map(|g| g.radius_cells);
        let sbpl = self.sbpl_rule.iter().map(SbplEdgeRule::max_reach);
        edges
            .chain(relaxed)
            .chain(groups)
            .chain(sbpl)
            .fold(0.0, f64::max)
    }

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
    /// The relaxed moves' chain costs (order of [`Self::relaxed`]), computed once.
    pub(crate) fn chain_costs(&self) -> &[f64] {
        self.chain_costs
            .get_or_init(|| chain_costs(&self.relaxed, self.cells_per_lattice_cell))
    }
    /// A checksum of the local states and edge costs (the free-space table depends on them).
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
    /// Unpacks a key.
    pub fn unpack(&self, key: StateKey) -> LatticeState {
        let s = self.locals.state(key.local());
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
        let l = self.local_index(MotionState {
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
        let lat = LatticeGraph::new(&set, &CostModel::default()).unwrap();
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
    fn footprints_lie_in_every_swath_of_their_state() {
        let set = synthetic_set("uniform8", 1.0, 1.0, 0.3, true);
        let lat = LatticeGraph::new(&set, &CostModel::default()).unwrap();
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
