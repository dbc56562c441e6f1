//! The cost model: how an edge over a primitive is priced (the primitive's own cost or
//! SBPL's rule, plus curvature, reversing and proximity penalties).

use std::f64::consts::FRAC_PI_4;
use std::sync::Arc;

use super::error::SearchError;
use super::nav2_cost::Nav2Cost;
use super::obstacles::Obstacles;
use super::sbpl_rule::SbplCollision;
use crate::lattice::HeadingSet;
use crate::primitive::Primitive;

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
/// The angles are SBPL's `DiscTheta2ContNew` of the heading indices, in [0, 2π)
/// ([`HeadingSet::sbpl_angle_rad`]; non-uniform sets use their own angles), and the linear
/// distance is summed over the primitive's poses as the file gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct SbplCost {
    /// `nominalvel_mpersecs`: the speed that prices distance (m/s, > 0).
    pub nominal_speed_m_s: f64,
    /// `timetoturn45degsinplace_secs`: the time that prices turning (s per 45°, ≥ 0; 0
    /// prices turning at nothing).
    pub time_to_turn_45_deg_s: f64,
    /// `additionalactioncostmult` per primitive (index order of the set); empty means 1 for all.
    pub multipliers: Vec<u32>,
    /// SBPL's test of a polygon robot ([`SbplCollision`]): the edges are then tested and
    /// priced by their centre and footprint cells as SBPL's `GetActionCost` does, not by
    /// their swaths. `None`: by the swaths (a point robot's swath is its centre cells).
    pub collision: Option<Arc<SbplCollision>>,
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
///
/// On a graded map ([`super::Obstacles::graded`]) the base cost plus the curvature and
/// reversing penalties is multiplied by [`Self::cell_multiplier`] of `c`, the highest cell
/// cost (0..=252) under the edge's swath: `1 + w·c/252` ([`CellCostShape::Linear`], Nav2's
/// `cost_penalty` form) or `1 + w·(c/252)²` ([`CellCostShape::Quadratic`]) with
/// `w = cell_cost.weight`, and `c + 1` under SBPL's rule (its `GetActionCost`). The
/// multiplier of a free cell (c = 0) is 1 in every mode, so the heuristics stay admissible;
/// on a binary map every edge keeps its cost exactly.
///
/// With [`Self::nav2`] the edges are priced by Nav2's Smac lattice rule instead (see
/// [`Nav2Cost`] and the `nav2_cost` module): its `cost_penalty` is `cell_cost.weight`, its
/// quadratic form `cell_cost.shape`, and the curvature, reversing and proximity weights must
/// be 0 (Nav2's rule has its own penalties).
#[derive(Debug, Clone, PartialEq)]
pub struct CostModel {
    /// `None`: the primitive's own `cost`.
    pub sbpl: Option<SbplCost>,
    /// Nav2's Smac lattice rule (exclusive with `sbpl`).
    pub nav2: Option<Nav2Cost>,
    /// Weight of `∫κ² ds` (cost per 1/m).
    pub curvature_weight: f64,
    /// Weight of the duration of a move that starts or ends reversing (cost per second).
    pub reverse_weight: f64,
    /// Weight of the proximity penalty (cost per second at zero clearance).
    pub proximity_weight: f64,
    /// Clearance (metres) from which on a move has no proximity penalty.
    pub proximity_distance_m: f64,
    /// How cell costs raise an edge's cost in time mode (SBPL's rule ignores it).
    pub cell_cost: CellCostRule,
}

/// How the highest cell cost `c` under an edge grows its multiplier in time mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CellCostShape {
    /// `1 + w·c/252` (Nav2's `cost_penalty`).
    #[default]
    Linear,
    /// `1 + w·(c/252)²`.
    Quadratic,
}

impl CellCostShape {
    /// The spelling at the faces: `linear` or `quadratic`.
    pub fn as_str(self) -> &'static str {
        match self {
            CellCostShape::Linear => "linear",
            CellCostShape::Quadratic => "quadratic",
        }
    }
}

/// The time-mode cell cost rule: weight and shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellCostRule {
    /// `w` (finite, ≥ 0; 0 ignores cell costs).
    pub weight: f64,
    /// Linear or quadratic in the cell cost.
    pub shape: CellCostShape,
}

/// Nav2's default `cost_penalty` (2.0), linear.
impl Default for CellCostRule {
    fn default() -> Self {
        CellCostRule {
            weight: 2.0,
            shape: CellCostShape::Linear,
        }
    }
}

/// The primitives' own costs, without penalties.
impl Default for CostModel {
    fn default() -> Self {
        Self {
            sbpl: None,
            nav2: None,
            curvature_weight: 0.0,
            reverse_weight: 0.0,
            proximity_weight: 0.0,
            proximity_distance_m: 0.0,
            cell_cost: CellCostRule::default(),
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
                collision: None,
            }),
            ..Self::default()
        }
    }

    /// The factor of an edge's cost whose swath's highest cell cost is `c` (0..=252; see
    /// the type's documentation). 1 for `c = 0`.
    pub fn cell_multiplier(&self, c: u8) -> f64 {
        let c = c.min(crate::map::MAX_TRAVERSABLE_COST);
        if self.sbpl.is_some() {
            return f64::from(c) + 1.0;
        }
        if c == 0 {
            return 1.0;
        }
        let x = f64::from(c) / f64::from(crate::map::MAX_TRAVERSABLE_COST);
        let mut w = self.cell_cost.weight;
        if let Some(n) = &self.nav2 {
            // Nav2 prices L·(tdr + w·x); the edge's free-cell cost is L·tdr.
            w /= n.travel_distance_reward();
        }
        match self.cell_cost.shape {
            CellCostShape::Linear => 1.0 + w * x,
            CellCostShape::Quadratic => 1.0 + w * x * x,
        }
    }

    /// The cost of an edge over primitive `p` (index `index` in its set) without the
    /// proximity penalty, which depends on the map (see [`proximity_penalty`]): the base cost
    /// plus the curvature and reversing penalties. `speeds` are the speed levels' speeds.
    pub(super) fn edge_cost(
        &self,
        index: usize,
        p: &Primitive,
        headings: &HeadingSet,
        speeds: &[f64],
    ) -> f64 {
        let base = match &self.sbpl {
            None => p.cost,
            Some(s) => {
                let linear: f64 = p
                    .poses
                    .windows(2)
                    .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
                    .sum();
                let linear_time = linear / s.nominal_speed_m_s;
                let dtheta = sbpl_unsigned_angle_diff(
                    headings.sbpl_angle_rad(usize::from(p.end.heading)),
                    headings.sbpl_angle_rad(usize::from(p.start.heading)),
                );
                let angular_time = if s.time_to_turn_45_deg_s > 0.0 {
                    dtheta / (FRAC_PI_4 / s.time_to_turn_45_deg_s)
                } else {
                    0.0
                };
                let mult = s.multipliers.get(index).copied().unwrap_or(1);
                (1000.0 * linear_time.max(angular_time)).ceil() * f64::from(mult)
            }
        };
        let reversing =
            speeds[usize::from(p.start.speed)] < 0.0 || speeds[usize::from(p.end.speed)] < 0.0;
        let mut cost = base;
        if self.curvature_weight > 0.0 {
            cost += self.curvature_weight * curvature_integral(p);
        }
        if reversing && self.reverse_weight > 0.0 {
            cost += self.reverse_weight * p.duration_s;
        }
        cost
    }

    pub(super) fn validate(&self) -> Result<(), SearchError> {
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
        check("cell_cost_weight", self.cell_cost.weight)?;
        if let Some(n) = &self.nav2 {
            n.validate()?;
            if self.sbpl.is_some() {
                return Err(SearchError::InvalidInput {
                    field: "nav2",
                    value: "with sbpl".into(),
                    reason: "Nav2's and SBPL's cost rules exclude each other",
                });
            }
            for (field, v) in [
                ("curvature_weight", self.curvature_weight),
                ("reverse_weight", self.reverse_weight),
                ("proximity_weight", self.proximity_weight),
            ] {
                if v != 0.0 {
                    return Err(SearchError::InvalidInput {
                        field,
                        value: format!("{v}"),
                        reason: "must be 0 with Nav2's rule (it has its own penalties)",
                    });
                }
            }
        }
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

/// SBPL's `computeMinUnsignedAngleDiff` of two angles already in [0, 2π): `|a − b|`, or
/// `2π − |a − b|` above π. (Wrapping `a − b` into (−π, π] instead can come out a hair above
/// the true difference, and `ceil` then prices 1 ms more.)
fn sbpl_unsigned_angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    if d > std::f64::consts::PI {
        std::f64::consts::TAU - d
    } else {
        d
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

/// The proximity penalty of an edge: `weight · duration · max(0, 1 − c / distance)`, with `c`
/// the smaller clearance (metres) of the start and end cells.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn proximity_penalty<O: Obstacles>(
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
