//! Nav2's Smac lattice traversal cost as a cost model, and the incoming-turn classes that
//! make its change penalty a function of the search state.
//!
//! Nav2's `NodeLattice::getTraversalCost` (nav2_smac_planner/src/node_lattice.cpp) prices
//! the move from a node reached by primitive `prev` over primitive `p` into a child whose
//! highest cell cost along `p` is `c` (0..=252, `n = c / 252`), with `L` the primitive's
//! `trajectory_length` in cells (metres / the lattice resolution):
//!
//! ```text
//! no prev (the start node):       L
//! p turns on the spot (L < 1e-4 m): rotation_penalty · (1 + cost_penalty · n)
//! raw = L · (travel_distance_reward + cost_penalty · n)    (n² if quadratic)
//!       travel_distance_reward = 1 − retrospective_penalty
//! p straight (arc_length < 0.001): raw
//! p turns as prev (same left_turn): raw · non_straight_penalty
//! p turns the other way:          raw · (non_straight_penalty + change_penalty)
//! p backwards:                    × reverse_penalty
//! ```
//!
//! The cost of a move depends on the move before it, so it is not a function of the
//! primitive alone, and Nav2's own A* (nodes keyed by (x, y, θ), the parent primitive
//! overwritten when a node is reached again) is not exactly optimal for it. Here every
//! local state of the [`super::LatticeGraph`] is split in three *incoming-turn classes*:
//! [`Nav2Class::Start`] (no primitive yet: only the start state is in it, since no edge
//! enters it), [`Nav2Class::Right`] and [`Nav2Class::Left`] (reached by a primitive whose
//! `left_turn` is false or true). An edge leaves a state of class `k` over `p` and enters
//! the class of `p`, priced by the rule above for `k`, so the search finds the true
//! optimum of Nav2's cost. The search loop is unchanged: an edge's cost on free cells is
//! its `cost`, and on a graded map it is multiplied by its row of the cell multipliers
//! ([`Nav2CellRule`]): `1 + (cost_penalty / travel_distance_reward) · n` for a move,
//! `1 + cost_penalty · n` for a turn on the spot, 1 for the start's moves. Every multiplier
//! is 1 on a free cell and the heuristics are built from the free-cell costs (the least over
//! the three classes), so they stay admissible.
//!
//! The primitive set holds no `left_turn` or `arc_length`; they are derived from the
//! geometry as Nav2's generator makes them (`lattice_primitives/trajectory_generator.py`):
//! a primitive is straight when it starts and ends at the same heading (Nav2 joins two
//! different headings by an arc, equal ones by a line), and an arc turns left when its
//! heading increases; a straight or a turn on the spot (no arc) counts as `left_turn: true`
//! whichever way it turns, as Nav2's generator writes them (its sample `diff` file marks
//! every rotation so).

use crate::lattice::HeadingSet;
use crate::lattice::heading::angle_difference;
use crate::map::MAX_TRAVERSABLE_COST;
use crate::primitive::Primitive;

use super::cost::CostModel;
use super::error::SearchError;

/// Nav2's `trajectory_length` below which a primitive turns on the spot (metres).
pub const ROTATION_LENGTH_M: f64 = 1e-4;

/// The penalties of Nav2's Smac lattice planner (its parameters of the same names; the
/// defaults are Nav2's). `cost_penalty` and `use_quadratic_cost_penalty` are the cost
/// model's [`super::CellCostRule`] (weight and shape; its default, 2.0 linear, is Nav2's).
///
/// ```
/// use usv_lattice::search::{CostModel, Nav2Cost};
/// let costs = CostModel { nav2: Some(Nav2Cost::default()), ..CostModel::default() };
/// assert_eq!(costs.nav2.unwrap().change_penalty, 0.05);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Nav2Cost {
    /// Factor of a turning move (≥ 1; Nav2's default 1.05).
    pub non_straight_penalty: f64,
    /// Added to `non_straight_penalty` when a move turns the other way from the move
    /// before it (≥ 0; default 0.05).
    pub change_penalty: f64,
    /// Factor of a move backwards (≥ 1; default 2.0).
    pub reverse_penalty: f64,
    /// Cost of a turn on the spot, in cells of travel (≥ 0; default 5.0).
    pub rotation_penalty: f64,
    /// `1 − travel_distance_reward`: the reward for travelled distance (in [0, 1); default
    /// 0.015).
    pub retrospective_penalty: f64,
}

impl Default for Nav2Cost {
    fn default() -> Self {
        Self {
            non_straight_penalty: 1.05,
            change_penalty: 0.05,
            reverse_penalty: 2.0,
            rotation_penalty: 5.0,
            retrospective_penalty: 0.015,
        }
    }
}

/// The incoming-turn class of a search state (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nav2Class {
    /// No primitive yet: the start.
    Start = 0,
    /// Reached by a primitive with `left_turn: false`.
    Right = 1,
    /// Reached by a primitive with `left_turn: true`.
    Left = 2,
}

/// What Nav2's rule reads of a primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nav2MotionKind {
    /// `trajectory_length < 1e-4` m.
    Rotation,
    /// `arc_length < 0.001`: start and end heading are the same.
    Straight,
    /// An arc between two headings.
    Turn,
}

/// A primitive as Nav2's rule sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Nav2Motion {
    /// Rotation, straight or turn.
    pub kind: Nav2MotionKind,
    /// Nav2's `left_turn` (true for a straight or a turn on the spot, as Nav2's files state
    /// it).
    pub left_turn: bool,
}

impl Nav2Motion {
    /// The class a state reached by this primitive is in.
    pub fn class(self) -> Nav2Class {
        if self.left_turn {
            Nav2Class::Left
        } else {
            Nav2Class::Right
        }
    }
}

/// Nav2's view of primitive `p` (see the module doc).
pub fn nav2_motion(p: &Primitive, headings: &HeadingSet) -> Nav2Motion {
    let turn = angle_difference(
        headings.angle_rad(usize::from(p.end.heading)),
        headings.angle_rad(usize::from(p.start.heading)),
    );
    let kind = if p.length_m < ROTATION_LENGTH_M {
        Nav2MotionKind::Rotation
    } else if p.start.heading == p.end.heading {
        Nav2MotionKind::Straight
    } else {
        Nav2MotionKind::Turn
    };
    Nav2Motion {
        kind,
        left_turn: kind != Nav2MotionKind::Turn || turn > 0.0,
    }
}

/// Which row of the cell multipliers prices an edge on a graded map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nav2CellRule {
    /// The model's own multiplier (time, SBPL, or a Nav2 move: `1 + cost_penalty/tdr · n`).
    Model = 0,
    /// A Nav2 turn on the spot: `1 + cost_penalty · n`.
    Rotation = 1,
    /// A Nav2 start move: 1 (Nav2 prices it by its length alone).
    None = 2,
}

/// The cell multiplier rows of [`Nav2CellRule`] under `costs` (row 3 unused): row 0 is
/// [`CostModel::cell_multiplier`].
pub(super) fn cell_multiplier_rows(costs: &CostModel) -> [[f64; 256]; 4] {
    let model = std::array::from_fn(|c| costs.cell_multiplier(c as u8));
    let cp = costs.cell_cost.weight;
    let rotation = std::array::from_fn(|c| {
        let c = (c as u8).min(MAX_TRAVERSABLE_COST);
        1.0 + cp * f64::from(c) / f64::from(MAX_TRAVERSABLE_COST)
    });
    [model, rotation, [1.0; 256], [1.0; 256]]
}

/// How a lattice's local states split in incoming-turn classes: `count` classes (3 under
/// Nav2's rule, else 1) of `base` states each, local `l` in class `l / base`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct TurnClasses {
    count: usize,
    base: usize,
}

impl TurnClasses {
    /// The classes of `base` local states under `costs`.
    pub(super) fn new(costs: &CostModel, base: usize) -> Self {
        Self {
            count: if costs.nav2.is_some() { 3 } else { 1 },
            base,
        }
    }
    /// Local states in all classes.
    pub(super) fn locals(self) -> usize {
        self.count * self.base
    }
    /// The class of local `l`.
    pub(super) fn class_of(self, l: usize) -> Nav2Class {
        match l / self.base.max(1) {
            0 => Nav2Class::Start,
            1 => Nav2Class::Right,
            _ => Nav2Class::Left,
        }
    }
    /// The local of state `base_local` in class `class`.
    fn local(self, class: Nav2Class, base_local: usize) -> usize {
        class as usize * self.base + base_local
    }
    /// The same state in the other turning class (Right ↔ Left), if `l` is in one.
    pub(super) fn other_turn(self, l: usize) -> Option<usize> {
        match self.class_of(l) {
            _ if self.count == 1 => None,
            Nav2Class::Start => None,
            Nav2Class::Right => Some(l + self.base),
            Nav2Class::Left => Some(l - self.base),
        }
    }
    /// Local `l`'s state in every class (`l` itself under the other rules).
    pub(super) fn siblings(self, l: usize) -> impl Iterator<Item = usize> {
        let n = self.base.max(1);
        (0..self.count).map(move |k| k * n + l % n)
    }
}

/// One edge over a primitive, before its swath is attached: its local states (in their
/// classes), its cost on free cells and the row that prices it on a graded map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PricedEdge {
    pub from: usize,
    pub to: usize,
    pub cost: f64,
    pub rule: Nav2CellRule,
}

/// The largest difference between the free-cell costs of a primitive's edges from the two
/// turning classes (0 unless `priced` holds the three edges of Nav2's rule): the change
/// penalty of its turn. A state reached in one turning class at `g` is dominated by the
/// same state in the other class reached at `g'` when `g' + gap · (largest cell multiplier)
/// ≤ g: every continuation from it costs at most that much more (only the first move's
/// change penalty depends on the class, and both reach the same successor states).
pub(super) fn turn_class_gap(priced: &[PricedEdge]) -> f64 {
    match priced {
        [_, right, left] => (right.cost - left.cost).abs(),
        _ => 0.0,
    }
}

/// The dominance slack between the turning classes on a binary and on a graded map, under
/// Nav2's rule: the largest [`turn_class_gap`] `gap`, times the largest multiplier of
/// `model_row` (the row that prices turns) on a graded map; padded so that rounding never
/// drops a state cheaper by an ulp.
pub(super) fn turn_class_slack(
    costs: &CostModel,
    gap: f64,
    model_row: &[f64; 256],
) -> Option<[f64; 2]> {
    let max_multiplier = model_row[..=usize::from(MAX_TRAVERSABLE_COST)]
        .iter()
        .fold(1.0f64, |a, &b| a.max(b));
    let pad = |slack: f64| slack * (1.0 + 1e-9) + 1e-12;
    costs
        .nav2
        .is_some()
        .then(|| [pad(gap), pad(gap * max_multiplier)])
}

/// What [`priced_edges`] reads of a primitive besides its index and itself.
pub(super) struct PricingContext<'a> {
    pub costs: &'a CostModel,
    pub classes: TurnClasses,
    pub headings: &'a HeadingSet,
    pub speeds: &'a [f64],
    /// The lattice spacing (Nav2 measures lengths in its cells).
    pub lattice_resolution_m: f64,
}

/// The edges over primitive `p` (index `i`), from base local `start_local` to `end_local`:
/// one under the time and SBPL rules ([`CostModel::edge_cost`]), one per class it may leave
/// under Nav2's (into the class of its own turn).
pub(super) fn priced_edges(
    cx: &PricingContext<'_>,
    i: usize,
    p: &Primitive,
    start_local: usize,
    end_local: usize,
) -> Vec<PricedEdge> {
    let Some(n2) = &cx.costs.nav2 else {
        return vec![PricedEdge {
            from: start_local,
            to: end_local,
            cost: cx.costs.edge_cost(i, p, cx.headings, cx.speeds),
            rule: Nav2CellRule::Model,
        }];
    };
    let motion = nav2_motion(p, cx.headings);
    let backwards =
        cx.speeds[usize::from(p.start.speed)] < 0.0 || cx.speeds[usize::from(p.end.speed)] < 0.0;
    let length_cells = p.length_m / cx.lattice_resolution_m;
    let to = cx.classes.local(motion.class(), end_local);
    [Nav2Class::Start, Nav2Class::Right, Nav2Class::Left]
        .into_iter()
        .map(|from| {
            let (cost, rule) = n2.edge(from, motion, length_cells, backwards);
            PricedEdge {
                from: cx.classes.local(from, start_local),
                to,
                cost,
                rule,
            }
        })
        .collect()
}

impl Nav2Cost {
    /// `travel_distance_reward = 1 − retrospective_penalty`.
    pub fn travel_distance_reward(&self) -> f64 {
        1.0 - self.retrospective_penalty
    }

    /// The cost on free cells of an edge over `p` (motion `m`, `length_cells` its
    /// `trajectory_length` in cells) leaving a state of class `from`, and its cell rule.
    pub(super) fn edge(
        &self,
        from: Nav2Class,
        m: Nav2Motion,
        length_cells: f64,
        backwards: bool,
    ) -> (f64, Nav2CellRule) {
        if from == Nav2Class::Start {
            return (length_cells, Nav2CellRule::None);
        }
        if m.kind == Nav2MotionKind::Rotation {
            return (self.rotation_penalty, Nav2CellRule::Rotation);
        }
        let mut factor = match m.kind {
            Nav2MotionKind::Turn if m.class() == from => self.non_straight_penalty,
            Nav2MotionKind::Turn => self.non_straight_penalty + self.change_penalty,
            _ => 1.0,
        };
        if backwards {
            factor *= self.reverse_penalty;
        }
        (
            length_cells * self.travel_distance_reward() * factor,
            Nav2CellRule::Model,
        )
    }

    /// Checks the penalties' ranges (see the fields), naming the one out of range.
    pub(super) fn validate(&self) -> Result<(), SearchError> {
        let bad = |field: &'static str, v: f64, reason: &'static str| {
            Err(SearchError::InvalidInput {
                field,
                value: format!("{v}"),
                reason,
            })
        };
        for (field, v, min) in [
            ("non_straight_penalty", self.non_straight_penalty, 1.0),
            ("change_penalty", self.change_penalty, 0.0),
            ("reverse_penalty", self.reverse_penalty, 1.0),
            ("rotation_penalty", self.rotation_penalty, 0.0),
        ] {
            if !(v.is_finite() && v >= min && v <= 1e6) {
                return bad(
                    field,
                    v,
                    if min > 0.0 {
                        "must be finite, ≥ 1 and ≤ 1e6"
                    } else {
                        "must be finite, ≥ 0 and ≤ 1e6"
                    },
                );
            }
        }
        let r = self.retrospective_penalty;
        if !(r.is_finite() && (0.0..1.0).contains(&r)) {
            return bad("retrospective_penalty", r, "must be finite, ≥ 0 and < 1");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_prices_each_case_as_nav2() {
        let n = Nav2Cost::default();
        let left = Nav2Motion {
            kind: Nav2MotionKind::Turn,
            left_turn: true,
        };
        let right = Nav2Motion {
            kind: Nav2MotionKind::Turn,
            left_turn: false,
        };
        let straight = Nav2Motion {
            kind: Nav2MotionKind::Straight,
            left_turn: true,
        };
        let spin = Nav2Motion {
            kind: Nav2MotionKind::Rotation,
            left_turn: true,
        };
        let tdr = 0.985;
        assert_eq!(n.edge(Nav2Class::Start, left, 7.0, false).0, 7.0);
        assert_eq!(n.edge(Nav2Class::Start, spin, 0.0, false).0, 0.0);
        assert_eq!(n.edge(Nav2Class::Left, spin, 0.0, true).0, 5.0);
        assert_eq!(n.edge(Nav2Class::Right, straight, 3.0, false).0, 3.0 * tdr);
        assert!((n.edge(Nav2Class::Left, left, 3.0, false).0 - 3.0 * tdr * 1.05).abs() < 1e-12);
        assert!((n.edge(Nav2Class::Left, right, 3.0, false).0 - 3.0 * tdr * 1.1).abs() < 1e-12);
        assert!((n.edge(Nav2Class::Right, right, 3.0, true).0 - 3.0 * tdr * 2.1).abs() < 1e-12);
        for bad in [
            Nav2Cost {
                non_straight_penalty: 0.9,
                ..Nav2Cost::default()
            },
            Nav2Cost {
                change_penalty: f64::NAN,
                ..Nav2Cost::default()
            },
            Nav2Cost {
                retrospective_penalty: 1.0,
                ..Nav2Cost::default()
            },
        ] {
            assert!(bad.validate().is_err());
        }
    }

    #[test]
    fn turning_classes_are_siblings_and_their_slack_is_the_change_penalty() {
        use crate::search::LatticeGraph;
        use crate::search::synthetic::sbpl_like_set;
        let set = sbpl_like_set("uniform8", 1.0, 1.0, 0.3, 2.0);
        let n = Nav2Cost::default();
        let costs = CostModel {
            nav2: Some(n.clone()),
            ..CostModel::default()
        };
        let lat = LatticeGraph::new(&set, &costs).unwrap();
        let hs = set.spec.heading_set().unwrap();
        // Nav2's change penalty on the longest arc: raw · change_penalty, raw = L · tdr.
        let longest_arc_cells = set
            .primitives
            .iter()
            .filter(|p| nav2_motion(p, &hs).kind == Nav2MotionKind::Turn)
            .map(|p| p.length_m / set.spec.resolution_m)
            .fold(0.0, f64::max);
        assert!(longest_arc_cells > 1.0);
        let gap = longest_arc_cells * n.travel_distance_reward() * n.change_penalty;
        let graded_gap = gap * (1.0 + costs.cell_cost.weight / n.travel_distance_reward());
        let mut turning = 0;
        for l in 0..lat.local_count() as u16 {
            let sibling = lat.turn_class_sibling(l, false);
            if lat.nav2_class(l) == Nav2Class::Start {
                assert_eq!(sibling, None);
                continue;
            }
            let (other, slack) = sibling.unwrap();
            turning += 1;
            assert_ne!(lat.nav2_class(other), lat.nav2_class(l));
            assert_ne!(lat.nav2_class(other), Nav2Class::Start);
            assert_eq!(lat.local_state(other), lat.local_state(l));
            assert_eq!(lat.turn_class_sibling(other, false).unwrap().0, l);
            assert!(
                slack >= gap && slack <= gap * (1.0 + 1e-8) + 1e-11,
                "{slack} vs {gap}"
            );
            let (_, graded) = lat.turn_class_sibling(l, true).unwrap();
            assert!(
                graded >= graded_gap && graded <= graded_gap * (1.0 + 1e-8) + 1e-11,
                "{graded} vs {graded_gap}"
            );
        }
        assert_eq!(turning, 2 * lat.local_count() / 3);
        // Under the other rules no state has a sibling.
        let lat = LatticeGraph::new(&set, &CostModel::default()).unwrap();
        assert!((0..lat.local_count() as u16).all(|l| lat.turn_class_sibling(l, true).is_none()));
    }
}
