//! The dense index of a lattice's local (heading, curvature, speed) states: every triple a
//! primitive starts or ends at, repeated in each incoming-turn class (see `nav2_cost`).

use crate::primitive::{MotionState, PrimitiveSet};

use super::cost::CostModel;
use super::error::SearchError;
use super::nav2_cost::TurnClasses;

/// Local index ↔ (heading, curvature, speed), over all incoming-turn classes.
#[derive(Debug, Clone)]
pub(super) struct LocalStates {
    /// Dense local index → (heading, curvature, speed).
    states: Vec<MotionState>,
    /// (heading, curvature, speed) → local index in the first class, `u16::MAX` if absent.
    lookup: Vec<u16>,
    n_headings: usize,
    max_curv: usize,
    n_speeds: usize,
    classes: TurnClasses,
}

impl LocalStates {
    /// The local states of `set` (`n_headings` headings, `curvatures` the curvature levels
    /// of each speed level) under `costs`, every primitive's states checked against the
    /// spec.
    pub(super) fn new(
        set: &PrimitiveSet,
        n_headings: usize,
        curvatures: &[Vec<f64>],
        costs: &CostModel,
    ) -> Result<Self, SearchError> {
        let n_speeds = curvatures.len();
        let max_curv = curvatures.iter().map(Vec::len).max().unwrap_or(1).max(1);
        let check = |i: usize, s: MotionState| -> Result<(), SearchError> {
            let what = if usize::from(s.heading) >= n_headings {
                "heading index out of range"
            } else if usize::from(s.speed) >= n_speeds {
                "speed index out of range"
            } else if usize::from(s.curvature) >= curvatures[usize::from(s.speed)].len() {
                "curvature index out of range"
            } else {
                return Ok(());
            };
            Err(SearchError::InvalidSet(format!("primitive {i}: {what}")))
        };
        let mut states: Vec<MotionState> = Vec::new();
        for (i, p) in set.primitives.iter().enumerate() {
            let end = MotionState {
                heading: p.end.heading,
                curvature: p.end.curvature,
                speed: p.end.speed,
            };
            check(i, p.start)?;
            check(i, end)?;
            states.extend([p.start, end]);
        }
        states.sort();
        states.dedup();
        let classes = TurnClasses::new(costs, states.len());
        if classes.locals() >= usize::from(u16::MAX) {
            return Err(SearchError::InvalidSet("too many local states".into()));
        }
        let mut me = Self {
            states: Vec::new(),
            lookup: vec![u16::MAX; n_headings * max_curv * n_speeds],
            n_headings,
            max_curv,
            n_speeds,
            classes,
        };
        for (l, &s) in states.iter().enumerate() {
            // Every state was checked against the spec above, so it has a slot.
            if let Some(i) = me.slot(s) {
                me.lookup[i] = l as u16;
            }
        }
        // The lookup gives the first class: a state given from outside (a start) has no
        // primitive yet.
        me.states = states
            .iter()
            .copied()
            .cycle()
            .take(classes.locals())
            .collect();
        Ok(me)
    }

    fn slot(&self, s: MotionState) -> Option<usize> {
        (usize::from(s.heading) < self.n_headings
            && usize::from(s.curvature) < self.max_curv
            && usize::from(s.speed) < self.n_speeds)
            .then(|| {
                (usize::from(s.heading) * self.max_curv + usize::from(s.curvature)) * self.n_speeds
                    + usize::from(s.speed)
            })
    }

    /// Number of local states (all classes).
    pub(super) fn len(&self) -> usize {
        self.states.len()
    }
    /// Every local state, by index.
    pub(super) fn states(&self) -> &[MotionState] {
        &self.states
    }
    /// The (heading, curvature, speed) of local `l`.
    pub(super) fn state(&self, l: u16) -> MotionState {
        self.states[usize::from(l)]
    }
    /// The local index (first class) of a triple, if a primitive starts or ends at it.
    pub(super) fn index(&self, s: MotionState) -> Option<u16> {
        match self.lookup[self.slot(s)?] {
            u16::MAX => None,
            l => Some(l),
        }
    }
    /// How the states split in incoming-turn classes.
    pub(super) fn classes(&self) -> TurnClasses {
        self.classes
    }
}
