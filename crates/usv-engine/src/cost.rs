//! The cost model both faces plan with: time (the set's own primitive costs), or SBPL's
//! xytheta rule when a time to turn 45° on the spot is given; on a graded map, cell costs
//! multiply either (see [`CostModel`]).

use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::{CellCostRule, CellCostShape, CostModel};

use crate::error::{Field, Result};
use crate::options::non_negative;

/// SBPL's cost rule for `set` (SBPL's xytheta environment: `ceil(1000 · max(length /
/// nominal speed, Δθ · t45 / (π/4))) · additionalactioncostmult`): the nominal speed is the
/// set's first moving speed level, and each primitive's multiplier its `cost_multiplier`.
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
