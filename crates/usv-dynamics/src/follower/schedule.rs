//! Keeping the plan's schedule, as both followers do while sailing: the speed asked is the
//! planned speed where the vessel is, plus a bounded correction towards where the schedule
//! says it should be, u_ref = v(s) + sat(k_s (s_sched(t) − s)), never above the leg's top
//! speed by more than the correction, and never faster than the vessel can stop from at the
//! leg's end: u_ref ≤ max(v(s), √(v_end² + 2 a_b (s_end − s))). A vessel behind its schedule
//! must not make up time on the approach to a pivot or to the goal, where the plan stops.

use crate::guidance::path::{Leg, Projection, ReferencePath};
use crate::model::{Model, State};

/// The schedule's gain and bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Schedule {
    /// k_s (1/s).
    pub(crate) gain_1_s: f64,
    /// The largest correction of the planned speed (m/s).
    pub(crate) max_correction_m_s: f64,
    /// The deceleration the approach to a stop may count on, a_b (m/s²).
    pub(crate) braking_m_s2: f64,
}

impl Schedule {
    /// The schedule keeping of a follower of `model` with these gains (the braking from the
    /// model, [`crate::follower::hold::braking_m_s2`]).
    pub(crate) fn new(model: &Model, gain_1_s: f64, max_correction_m_s: f64) -> Self {
        Self {
            gain_1_s,
            max_correction_m_s,
            braking_m_s2: crate::follower::hold::braking_m_s2(model),
        }
    }

    /// The speed to ask (m/s) at projection `p` on `leg`, `t_path` s into the path's
    /// schedule, and how far the vessel is behind the schedule (m; < 0: ahead).
    pub(crate) fn speed_reference(
        &self,
        path: &ReferencePath,
        leg: &Leg,
        t_path: f64,
        p: &Projection,
    ) -> (f64, f64) {
        let lead = path.scheduled_s(t_path) - p.s_m;
        let m = self.max_correction_m_s;
        let u_ref =
            (p.speed_m_s + (self.gain_1_s * lead).clamp(-m, m)).clamp(0.0, leg.top_speed_m_s + m);
        let v_end = path.points()[leg.last].speed_m_s;
        let to_end_m = (path.s_at_point(leg.last) - p.s_m).max(0.0);
        let stoppable = (v_end * v_end + 2.0 * self.braking_m_s2 * to_end_m).sqrt();
        (u_ref.min(stoppable.max(p.speed_m_s)), lead)
    }
}

/// The vessel's speed over ground along the path's direction at `p` (m/s).
pub(crate) fn speed_along(state: &State, p: &Projection) -> f64 {
    let (vn, ve) = state.ground_velocity_ned();
    let (st, ct) = p.tangent_sin_cos;
    vn * ct + ve * st
}
