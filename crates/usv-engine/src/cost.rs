//! The cost model both faces plan with: time (the set's own primitive costs), SBPL's
//! xytheta rule when a time to turn 45° on the spot is given, or Nav2's Smac lattice rule;
//! on a graded map, cell costs multiply each (see [`CostModel`]).

use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::{CellCostRule, CellCostShape, CostModel, Nav2Cost};

use crate::error::{Field, Result};
use crate::options::non_negative;

/// SBPL's cost rule for `set` (SBPL's xytheta environment: `ceil(1000 · max(length /
/// nominal speed, Δθ · t45 / (π/4))) · additionalactioncostmult`): the nominal speed is the
/// set's first moving speed level, and each primitive's multiplier its `cost_multiplier`;
/// a set's SBPL polygon test ([`PrimitiveSet::sbpl_collision`]) comes with it.
///
/// ```
/// use usv_engine::cost::sbpl_costs;
/// let set = usv_lattice::format::read_usvp_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../primitives/thesis.usvp").as_ref()).unwrap();
/// assert!(sbpl_costs(&set, 2.0).sbpl.is_some());
/// ```
pub fn sbpl_costs(set: &PrimitiveSet, time_to_turn_45_deg_s: f64) -> CostModel {
    let nominal = set
        .spec
        .speeds
        .iter()
        .map(|s| s.speed_m_s.abs())
        .find(|&v| v > 0.0)
        .unwrap_or(1.0);
    let mut costs = CostModel::sbpl(nominal, time_to_turn_45_deg_s);
    if let Some(sbpl) = costs.sbpl.as_mut() {
        sbpl.multipliers = set.primitives.iter().map(|p| p.cost_multiplier).collect();
        // A set read with an SBPL environment and a polygon: SBPL's own test of it.
        sbpl.collision = set.sbpl_collision.clone();
    }
    costs
}

/// The largest cell cost weight accepted (an edge may cost up to `1 + w` times its time).
pub const MAX_CELL_COST_WEIGHT: f64 = 1e6;

/// The cost model for `set`: time, or SBPL's rule when `sbpl_time_to_turn_45_deg_s` is
/// given (see [`sbpl_costs`]), with the time-mode cell cost rule `cell_cost`; the turn time
/// and the cell cost weight must be finite and ≥ 0.
pub fn cost_model(
    set: &PrimitiveSet,
    sbpl_time_to_turn_45_deg_s: Option<f64>,
    cell_cost: CellCostRule,
) -> Result<CostModel> {
    check_cell_cost(&cell_cost)?;
    let mut model = match sbpl_time_to_turn_45_deg_s {
        None => CostModel::default(),
        Some(t45) => {
            non_negative(Field::SbplTurnTime, t45)?;
            sbpl_costs(set, t45)
        }
    };
    model.cell_cost = cell_cost;
    Ok(model)
}

/// Checks the cell cost weight: finite, in `[0, MAX_CELL_COST_WEIGHT]`.
pub(crate) fn check_cell_cost(rule: &CellCostRule) -> Result<()> {
    non_negative(Field::CellCostWeight, rule.weight)?;
    if rule.weight > MAX_CELL_COST_WEIGHT {
        return Err(crate::error::Error::InvalidValue {
            field: Field::CellCostWeight,
            value: rule.weight.to_string(),
            reason: "must be at most 1e6",
        });
    }
    Ok(())
}

/// The cell cost shape by its name at the faces: `linear` or `quadratic`.
pub fn cell_cost_shape(name: &str) -> Result<CellCostShape> {
    match name {
        "linear" => Ok(CellCostShape::Linear),
        "quadratic" => Ok(CellCostShape::Quadratic),
        other => Err(crate::error::Error::InvalidValue {
            field: Field::CellCostShape,
            value: other.to_string(),
            reason: "expected linear or quadratic",
        }),
    }
}

/// Nav2's Smac lattice rule for `set` with penalties `nav2` and `cost_penalty` (and its
/// quadratic form) from `cell_cost` (see [`usv_lattice::search::Nav2Cost`]): the plan is
/// the optimum of Nav2's `getTraversalCost`, the incoming turn direction carried in the
/// search state. The set must be an (x, y, θ) set, as Nav2's are: every primitive at
/// curvature level 0, keeping its speed level (a reversing level is priced backwards).
///
/// ```
/// use usv_engine::cost::nav2_cost_model;
/// use usv_lattice::search::{CellCostRule, Nav2Cost};
/// let set = usv_lattice::format::read_usvp_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../primitives/thesis.usvp").as_ref()).unwrap();
/// let model = nav2_cost_model(&set, &Nav2Cost::default(), CellCostRule::default()).unwrap();
/// assert!(model.nav2.is_some());
/// let bad = Nav2Cost { non_straight_penalty: 0.5, ..Nav2Cost::default() };
/// assert!(nav2_cost_model(&set, &bad, CellCostRule::default()).is_err());
/// ```
pub fn nav2_cost_model(
    set: &PrimitiveSet,
    nav2: &Nav2Cost,
    cell_cost: CellCostRule,
) -> Result<CostModel> {
    check_cell_cost(&cell_cost)?;
    check_nav2(nav2)?;
    if let Some(p) = set
        .primitives
        .iter()
        .find(|p| p.start.curvature != 0 || p.end.curvature != 0 || p.start.speed != p.end.speed)
    {
        return Err(crate::error::Error::InvalidValue {
            field: Field::Nav2Cost,
            value: format!(
                "a primitive from heading {} curvature level {} speed level {} to curvature \
                 level {} speed level {}",
                p.start.heading, p.start.curvature, p.start.speed, p.end.curvature, p.end.speed
            ),
            reason: "Nav2's rule needs an (x, y, θ) set: every primitive at curvature level 0, \
                     keeping its speed level",
        });
    }
    Ok(CostModel {
        nav2: Some(nav2.clone()),
        cell_cost,
        ..CostModel::default()
    })
}

/// Checks Nav2's penalties (their ranges as [`Nav2Cost`] documents them), naming the one out
/// of range.
pub(crate) fn check_nav2(n: &Nav2Cost) -> Result<()> {
    for (field, v, min) in [
        (Field::Nav2NonStraightPenalty, n.non_straight_penalty, 1.0),
        (Field::Nav2ChangePenalty, n.change_penalty, 0.0),
        (Field::Nav2ReversePenalty, n.reverse_penalty, 1.0),
        (Field::Nav2RotationPenalty, n.rotation_penalty, 0.0),
    ] {
        if !(v.is_finite() && v >= min && v <= 1e6) {
            return Err(crate::error::Error::InvalidValue {
                field,
                value: v.to_string(),
                reason: if min > 0.0 {
                    "must be finite, ≥ 1 and ≤ 1e6"
                } else {
                    "must be finite, ≥ 0 and ≤ 1e6"
                },
            });
        }
    }
    let r = n.retrospective_penalty;
    if !(r.is_finite() && (0.0..1.0).contains(&r)) {
        return Err(crate::error::Error::InvalidValue {
            field: Field::Nav2RetrospectivePenalty,
            value: r.to_string(),
            reason: "must be finite, ≥ 0 and < 1",
        });
    }
    Ok(())
}

/// Nav2's rule as a face gives it: `enabled`, and each penalty (`[non_straight, change,
/// reverse, rotation, retrospective]`) if given, Nav2's default otherwise. A penalty given
/// without `enabled` is refused, naming it.
///
/// ```
/// use usv_engine::cost::nav2_options;
/// assert!(nav2_options(false, [None; 5]).unwrap().is_none());
/// let n = nav2_options(true, [None, Some(0.5), None, None, None]).unwrap().unwrap();
/// assert_eq!(n.change_penalty, 0.5);
/// assert!(nav2_options(false, [None, Some(0.5), None, None, None]).is_err());
/// assert!(nav2_options(true, [Some(f64::NAN), None, None, None, None]).is_err());
/// ```
pub fn nav2_options(enabled: bool, penalties: [Option<f64>; 5]) -> Result<Option<Nav2Cost>> {
    let fields = [
        Field::Nav2NonStraightPenalty,
        Field::Nav2ChangePenalty,
        Field::Nav2ReversePenalty,
        Field::Nav2RotationPenalty,
        Field::Nav2RetrospectivePenalty,
    ];
    if !enabled {
        if let Some((field, v)) = fields
            .iter()
            .zip(penalties)
            .find_map(|(&f, v)| v.map(|v| (f, v)))
        {
            return Err(crate::error::Error::InvalidValue {
                field,
                value: v.to_string(),
                reason: "is a penalty of Nav2's cost rule: give it with the Nav2 rule on",
            });
        }
        return Ok(None);
    }
    let d = Nav2Cost::default();
    let [ns, ch, rv, ro, re] = penalties;
    let n = Nav2Cost {
        non_straight_penalty: ns.unwrap_or(d.non_straight_penalty),
        change_penalty: ch.unwrap_or(d.change_penalty),
        reverse_penalty: rv.unwrap_or(d.reverse_penalty),
        rotation_penalty: ro.unwrap_or(d.rotation_penalty),
        retrospective_penalty: re.unwrap_or(d.retrospective_penalty),
    };
    check_nav2(&n)?;
    Ok(Some(n))
}
