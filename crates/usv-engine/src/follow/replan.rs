//! Replanning during a run: from the vessel's actual state, when it strays further from the
//! path than a threshold, or when the map changes under it; and every period (among
//! moving targets, whose predictions change as they move).
//!
//! After a stray or a map change the new plan starts where the vessel will be a lead time
//! ahead (its position advanced along its ground velocity, its heading, its speed along the
//! path), snapped to the lattice by the planner, so that the vessel joins the new path
//! ahead of it rather than behind; the new path's schedule starts at that time. A periodic
//! replan while the vessel tracks its plan is *stitched* instead (as receding-horizon
//! planners on road vehicles do): it starts at the first lattice state of the plan in force
//! at or after the lead time, exactly (position, heading and speed level), and the path
//! handed to the follower is the plan in force up to there followed by the new plan. A
//! vessel snapped from its measured speed to the nearest speed level would instead restart
//! every acceleration each period, and one at rest would never leave. When the map changes,
//! the planner is rebuilt on the new map (inflated as the first was) and a replan runs at once; the
//! run's clearances are measured on the new map from then on. A replan that fails (no
//! path, start blocked, budget) keeps the old path and is recorded; it is retried after the
//! minimum interval.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use usv_dynamics::follower::{FollowerMode, FollowerSignals};
use usv_dynamics::guidance::path::ReferencePath;
use usv_dynamics::model::State;
use usv_lattice::map::OccupancyMap;

use crate::error::{Field, Result};
use crate::follow::reference::{reference_path, to_map};
use crate::options::{PlanOptions, PlannerOptions, non_negative};
use crate::planner::{MapPose, PathStep, PlannedPath, Planner};
use usv_lattice::primitive::Pose;

/// A new map from a given time on (an obstacle appears, a chart is updated).
#[derive(Debug, Clone)]
pub struct MapChange {
    /// From when (s from the run's start).
    pub t_s: f64,
    /// The map from then on (not inflated: the planner inflates it as it did the first).
    pub map: Arc<OccupancyMap>,
}

/// When and how to replan.
#[derive(Debug, Clone)]
pub struct ReplanOptions {
    /// Replan when |cross-track error| exceeds this (m); `None`: never for this reason.
    pub cross_track_threshold_m: Option<f64>,
    /// Map changes during the run, each answered by a replan.
    pub map_changes: Vec<MapChange>,
    /// The new plan starts where the vessel will be this far ahead (s; default 5).
    pub lead_time_s: f64,
    /// At least this long between two replans for the cross-track error (s; default 20).
    pub min_interval_s: f64,
    /// At most this many replans in a run for the cross-track error or a map change
    /// (default 20; periodic replans are bounded by their period).
    pub max_replans: usize,
    /// Replan every this many seconds (among moving targets, whose predictions change as
    /// they move); `None` (default): never for this reason.
    pub period_s: Option<f64>,
    /// A periodic replan is stitched onto the plan in force (see the module doc) while the
    /// vessel's |cross-track error| is at most this (m; default 5); beyond it, it starts
    /// from the vessel's actual state.
    pub stitch_cross_track_m: f64,
}

impl Default for ReplanOptions {
    fn default() -> Self {
        Self {
            cross_track_threshold_m: None,
            map_changes: Vec::new(),
            lead_time_s: 5.0,
            min_interval_s: 20.0,
            max_replans: 20,
            period_s: None,
            stitch_cross_track_m: 5.0,
        }
    }
}

impl ReplanOptions {
    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        if let Some(m) = self.cross_track_threshold_m {
            non_negative(Field::ReplanThreshold, m)?;
        }
        non_negative(Field::ReplanThreshold, self.lead_time_s)?;
        non_negative(Field::ReplanThreshold, self.min_interval_s)?;
        non_negative(Field::ReplanThreshold, self.stitch_cross_track_m)?;
        if let Some(p) = self.period_s {
            check_period(p)?;
        }
        for c in &self.map_changes {
            non_negative(Field::FollowTimeLimit, c.t_s)?;
        }
        Ok(())
    }
}

/// Checks a replanning period: finite, > 0 and at most an hour.
pub(crate) fn check_period(period_s: f64) -> Result<()> {
    if period_s.is_finite() && period_s > 0.0 && period_s <= 3600.0 {
        Ok(())
    } else {
        Err(crate::error::Error::InvalidValue {
            field: Field::ReplanPeriod,
            value: period_s.to_string(),
            reason: "must be a number of seconds > 0 and ≤ 3600",
        })
    }
}

/// Why a replan ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplanReason {
    /// The cross-track error passed the threshold.
    CrossTrack,
    /// The map changed.
    MapChanged,
    /// The replanning period passed.
    Periodic,
}

/// One replanning attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplanEvent {
    /// When (s).
    pub t_s: f64,
    /// Why.
    pub reason: ReplanReason,
    /// The pose planned from (map frame, before snapping).
    pub start: MapPose,
    /// Whether a new path was found and taken.
    pub found: bool,
    /// The new path's duration (s), if found.
    pub planned_duration_s: Option<f64>,
    /// Why not, if not.
    pub error: Option<String>,
}

/// A new path: the follower's, its poses (map frame) and when its schedule starts.
pub(crate) type NewPath = (ReferencePath, Vec<[f64; 6]>, f64);

/// A replanning function: a plan from `start` (map frame, at its speed) whose schedule
/// starts at `start_time_s` on the run's clock, made at `now_s` (what is known then: e.g.
/// a plan among moving targets predicted from their state at `now_s`). Called as
/// `plan_fn(start, start_time_s, now_s)`.
pub type PlanFn<'a> = dyn Fn(&MapPose, f64, f64) -> Result<PlannedPath> + 'a;

/// The plan the follower is on: its poses and primitives (times from its schedule's
/// start) and when that schedule starts on the run's clock.
struct InForce {
    poses: Vec<Pose>,
    steps: Vec<PathStep>,
    from_t_s: f64,
}

impl InForce {
    /// The first primitive that starts at or after `at_s` (run clock), if any.
    fn first_step_from(&self, at_s: f64) -> Option<usize> {
        let r = at_s - self.from_t_s;
        let k = self.steps.partition_point(|s| s.start_t_s < r - 1e-9);
        (k < self.steps.len()).then_some(k)
    }

    /// This plan from the primitive sailed at `now_s` up to primitive `k`, followed by
    /// `next` (which starts at primitive `k`'s start state): the stitched plan, and its
    /// schedule's start on the run's clock.
    fn stitched(&self, now_s: f64, k: usize, next: &PlannedPath) -> InForce {
        let r = now_s - self.from_t_s;
        let j = self
            .steps
            .partition_point(|s| s.start_t_s <= r)
            .saturating_sub(1)
            .min(k);
        let (base, cut) = (self.steps[j].start_t_s, self.steps[k].start_t_s);
        let shift = cut - base;
        let mut poses: Vec<Pose> = self
            .poses
            .iter()
            .filter(|p| p.t_s >= base - 1e-9 && p.t_s < cut - 1e-9)
            .map(|p| Pose {
                t_s: p.t_s - base,
                ..*p
            })
            .collect();
        poses.extend(next.poses.iter().map(|p| Pose {
            t_s: p.t_s + shift,
            ..*p
        }));
        let mut steps: Vec<PathStep> = self.steps[j..k]
            .iter()
            .map(|s| PathStep {
                start_t_s: s.start_t_s - base,
                ..*s
            })
            .collect();
        steps.extend(next.steps.iter().map(|s| PathStep {
            start_t_s: s.start_t_s + shift,
            ..*s
        }));
        InForce {
            poses,
            steps,
            from_t_s: self.from_t_s + base,
        }
    }
}

/// The replanning state of one run.
pub(crate) struct Replanner<'a> {
    planner: &'a Planner,
    /// The planner on the changed map, once the map changed.
    rebuilt: Option<Planner>,
    planner_options: PlannerOptions,
    plan_options: PlanOptions,
    goal: MapPose,
    options: ReplanOptions,
    next_change: usize,
    last_replan_s: f64,
    events: Vec<ReplanEvent>,
    map: Option<Arc<OccupancyMap>>,
    last_periodic_s: f64,
    plan_fn: Option<&'a PlanFn<'a>>,
    in_force: InForce,
}

impl<'a> Replanner<'a> {
    pub(crate) fn new(
        planner: &'a Planner,
        planner_options: &PlannerOptions,
        plan_options: &PlanOptions,
        goal: MapPose,
        options: &ReplanOptions,
        plan: &PlannedPath,
    ) -> Self {
        let mut options = options.clone();
        options.map_changes.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        Self {
            planner,
            rebuilt: None,
            planner_options: planner_options.clone(),
            plan_options: plan_options.clone(),
            goal,
            options,
            next_change: 0,
            last_replan_s: f64::NEG_INFINITY,
            events: Vec::new(),
            map: None,
            last_periodic_s: 0.0,
            plan_fn: None,
            in_force: InForce {
                poses: plan.poses.clone(),
                steps: plan.steps.clone(),
                from_t_s: 0.0,
            },
        }
    }

    /// Replans with `plan_fn` instead of the planner's static `plan` (not after a map
    /// change, which rebuilds the planner).
    pub(crate) fn with_plan_fn(mut self, plan_fn: &'a PlanFn<'a>) -> Self {
        self.plan_fn = Some(plan_fn);
        self
    }

    pub(crate) fn events(&self) -> Vec<ReplanEvent> {
        self.events.clone()
    }

    /// Called every step: a changed map (if it changed now) and a new path (if one was
    /// planned now).
    pub(crate) fn step(
        &mut self,
        t_s: f64,
        state: &State,
        signals: &FollowerSignals,
    ) -> Result<(Option<Arc<OccupancyMap>>, Option<NewPath>)> {
        let mut changed = None;
        let mut reason = None;
        while let Some(c) = self.options.map_changes.get(self.next_change) {
            if c.t_s > t_s {
                break;
            }
            self.rebuilt = Some(Planner::new(
                (*c.map).clone(),
                self.planner.primitive_set().clone(),
                &self.planner_options,
            )?);
            self.map = Some(Arc::clone(&c.map));
            changed = Some(Arc::clone(&c.map));
            reason = Some(ReplanReason::MapChanged);
            self.next_change += 1;
        }
        if reason.is_none()
            && signals.mode == FollowerMode::Sailing
            && self
                .options
                .cross_track_threshold_m
                .is_some_and(|m| signals.cross_track_m.abs() > m)
            && t_s - self.last_replan_s >= self.options.min_interval_s
        {
            reason = Some(ReplanReason::CrossTrack);
        }
        if reason.is_none()
            && self
                .options
                .period_s
                .is_some_and(|p| t_s - self.last_periodic_s >= p)
        {
            self.last_periodic_s = t_s;
            reason = Some(ReplanReason::Periodic);
        }
        let Some(reason) = reason else {
            return Ok((changed, None));
        };
        let unscheduled = self
            .events
            .iter()
            .filter(|e| e.reason != ReplanReason::Periodic)
            .count();
        if reason != ReplanReason::Periodic && unscheduled >= self.options.max_replans {
            return Ok((changed, None));
        }
        self.last_replan_s = t_s;
        let lead = self.options.lead_time_s;
        let stitch = if reason == ReplanReason::Periodic
            && signals.mode == FollowerMode::Sailing
            && signals.cross_track_m.abs() <= self.options.stitch_cross_track_m
        {
            match self.in_force.first_step_from(t_s + lead) {
                Some(k) => Some(k),
                // the plan in force ends within the lead time: nothing left to replan
                None => return Ok((changed, None)),
            }
        } else {
            None
        };
        let (start, start_time_s) = match stitch {
            Some(k) => {
                let step = &self.in_force.steps[k];
                (step.start, self.in_force.from_t_s + step.start_t_s)
            }
            None => {
                let (vn, ve) = state.ground_velocity_ned();
                let mut start = to_map(
                    state.eta[0] + vn * lead,
                    state.eta[1] + ve * lead,
                    state.eta[5],
                );
                start.speed_m_s = signals.speed_m_s.max(0.0);
                (start, t_s + lead)
            }
        };
        let planner = self.rebuilt.as_ref().unwrap_or(self.planner);
        let planned = match (self.plan_fn, &self.rebuilt) {
            (Some(f), None) => f(&start, start_time_s, t_s),
            _ => planner.plan(&start, &self.goal, &self.plan_options),
        };
        let map = self.map.as_deref().unwrap_or(planner.map());
        let new_path = planned.and_then(|p| {
            let in_force = match stitch {
                Some(k) => self.in_force.stitched(t_s, k, &p),
                None => InForce {
                    poses: p.poses.clone(),
                    steps: p.steps.clone(),
                    from_t_s: start_time_s,
                },
            };
            let path = reference_path(&in_force.poses, map)?;
            Ok((path, in_force, p.duration_s))
        });
        let (event_found, duration, error, out) = match new_path {
            Ok((path, in_force, duration)) => {
                let out = (
                    path,
                    in_force.poses.iter().map(|q| q.to_array()).collect(),
                    in_force.from_t_s,
                );
                self.in_force = in_force;
                (true, Some(duration), None, Some(out))
            }
            Err(e) => (false, None, Some(e.to_string()), None),
        };
        self.events.push(ReplanEvent {
            t_s,
            reason,
            start,
            found: event_found,
            planned_duration_s: duration,
            error,
        });
        Ok((changed, out))
    }
}
