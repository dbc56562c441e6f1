//! Computing the free-space heuristic table ([`FreeSpaceTable`], whose data and byte codec
//! live with the primitive set in [`crate::primitive::free_space`]) on a [`LatticeGraph`],
//! and checking that a table belongs to one: the lattice's grid symmetries, then one backward
//! Dijkstra without obstacles per stored goal state.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use super::graph::LatticeGraph;
use crate::lattice::heading::angle_difference;
use crate::primitive::MotionState;
use crate::primitive::free_space::{FreeSpaceTable, MAX_RADIUS, SYMMETRIES, TableError};
use crate::primitive::symmetry::GridSymmetry;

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
    pub(crate) fn of(lattice: &LatticeGraph) -> Self {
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
                let image = MotionState {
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
    pub fn compute(lattice: &LatticeGraph, radius_cells: u32) -> Self {
        let syms = LatticeSymmetries::of(lattice);
        Self::compute_with(lattice, radius_cells, syms.perms, &syms.edge_costs)
    }

    /// As [`Self::compute`], without the symmetry reduction (one Dijkstra per goal state):
    /// the reference the reduced table is tested against.
    pub fn compute_unreduced(lattice: &LatticeGraph, radius_cells: u32) -> Self {
        let mut syms: [Option<Vec<u16>>; 8] = Default::default();
        syms[0] = Some((0..lattice.local_count() as u16).collect());
        let costs: Vec<f64> = lattice.edges().iter().map(|e| e.cost).collect();
        Self::compute_with(lattice, radius_cells, syms, &costs)
    }

    fn compute_with(
        lattice: &LatticeGraph,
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

    /// Checks that the table belongs to `lattice`: the same fingerprint (local states, edges
    /// and their costs), local state count and lattice spacing, and every symmetry it was
    /// reduced by is one of the lattice's (recomputed from its edges).
    pub fn check(&self, lattice: &LatticeGraph) -> Result<(), TableError> {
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

    /// Reads a table written by [`Self::to_bytes`] and checks it belongs to `lattice` (see
    /// [`Self::check`]).
    pub fn from_bytes(bytes: &[u8], lattice: &LatticeGraph) -> Result<Self, TableError> {
        let t = Self::parse(bytes)?;
        t.check(lattice)?;
        Ok(t)
    }
}
