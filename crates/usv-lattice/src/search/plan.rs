//! What a search returns: the plan (its edges, cost and search statistics) and its dense
//! samples.

use super::query::SnapOffset;
use super::state::LatticeState;
use crate::primitive::PrimitiveSet;

/// One step of a plan: the state it starts from and the primitive (index in the set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanEdge {
    /// The state the step starts from.
    pub state: LatticeState,
    /// The primitive sailed (its index in the set).
    pub primitive: u32,
}

/// A dense sample along a plan (metres, lattice frame; radians; seconds from the start).
pub type PathSample = crate::primitive::Pose;

/// A solution and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The steps, from the start.
    pub edges: Vec<PlanEdge>,
    /// The (snapped) start state.
    pub start: LatticeState,
    /// The goal state reached.
    pub goal: LatticeState,
    /// The plan's cost under the lattice's cost model.
    pub cost: f64,
    /// States expanded.
    pub expansions: u64,
    /// Successors inside the map that were looked up (an edge is checked for collision only
    /// when it would improve its end state).
    pub generated: u64,
    /// Wall time of the search (seconds).
    pub planning_time_s: f64,
    /// Proven bound: `cost ≤ epsilon_bound × optimal cost`.
    pub epsilon_bound: f64,
    /// Search iterations (ARA*: one per ε).
    pub iterations: u32,
    /// How far the start state lies from the start pose.
    pub start_snap: SnapOffset,
    /// How far the snapped goal state lies from the goal pose.
    pub goal_snap: SnapOffset,
    /// States stored by the search (generated and kept).
    pub states_stored: usize,
    /// Memory held by the search structures (nodes, hash table, open list, INCONS).
    pub memory_bytes: usize,
    /// Map cell size (metres), to place the primitives' poses.
    pub(super) resolution_m: f64,
    /// The start state's sample, for a plan without edges.
    pub(super) start_sample: PathSample,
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
