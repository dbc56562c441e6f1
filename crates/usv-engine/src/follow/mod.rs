//! Closed-loop runs: sail a plan with the 6-DOF vessel model under a path follower, in wind
//! and current, replanning when asked, and measure what was sailed against the map.
//!
//! - [`sail`]: a plan, a map, a vessel and a hull outline;
//! - [`sail_planned`]: a plan made by a [`Planner`], with its footprint and margin, and
//!   replanning from the vessel's actual state if the options ask for it;
//! - [`PlannedVoyage::sail`]: the same with a replanning function of one's own.
//!
//! ```
//! use usv_engine::{bundled, follow, PlanOptions, Planner, PlannerOptions};
//! use usv_engine::dynamics::{Model, Vessel};
//! let scenario = bundled::crossing().unwrap();
//! let map = scenario.map.clone();
//! let planner = Planner::new(scenario.map, scenario.primitives, &PlannerOptions::default()).unwrap();
//! let plan = planner.plan(&scenario.start, &scenario.goal, &PlanOptions::default()).unwrap();
//! let model = Model::new(Vessel::gunnerus()).unwrap();
//! let run = follow::sail_planned(&model, &planner, &PlannerOptions::default(), &PlanOptions::default(),
//!     &plan, scenario.goal, &map, &follow::FollowOptions::default()).unwrap();
//! assert!(run.metrics.arrived);
//! assert!(run.metrics.cross_track_max_m < 10.0);
//! ```

mod choice;
mod metrics;
mod options;
mod reference;
mod replan;
mod run;

pub use choice::{
    CURRENT_GAIN, FollowerChoice, ILOS_GAIN, current_from_compass, environment_from_compass,
    wind_from_compass,
};
pub use metrics::{FollowMetrics, Verdict};
pub use options::{CANCEL_CHECK_STEPS, FollowOptions, MAX_RUN_S, MAX_TIME_LIMIT_FACTOR, MIN_DT_S};
pub(crate) use options::{check_environment, check_step};
pub use reference::{MAX_POSE_GAP_M, reference_path as reference_path_of, to_map, to_ned};
pub(crate) use replan::check_period as check_replan_period;
pub use replan::{MapChange, PlanFn, ReplanEvent, ReplanOptions, ReplanReason};
pub use run::{FollowRun, FollowSample, FollowedPlan};

use usv_dynamics::model::Model;
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::Pose;

use crate::error::Result;
use crate::options::{PlanOptions, PlannerOptions};
use crate::planner::{MapPose, PlannedPath, Planner};
use run::{Voyage, run};

/// Sails `poses` (a plan in the map frame) with `model` on `map`, measuring the clearance
/// of `hull_m` (the outline in BODY axes, x forward, y to port). Replanning needs a planner:
/// `options.replan` is ignored here (see [`sail_planned`]).
pub fn sail(
    model: &Model,
    poses: &[Pose],
    map: &OccupancyMap,
    hull_m: &[[f64; 2]],
    options: &FollowOptions,
) -> Result<FollowRun> {
    run(
        &Voyage {
            model,
            poses,
            map,
            hull_m,
        },
        options,
        None,
    )
}

/// Sails `plan`, made by `planner` towards `goal`, on `map` (not inflated), with the hull
/// of the planner's footprint and its margin (the footprint's plus the safety margin) as
/// the corridor; replans with `planner` if `options.replan` asks for it.
#[allow(clippy::too_many_arguments)]
pub fn sail_planned(
    model: &Model,
    planner: &Planner,
    planner_options: &PlannerOptions,
    plan_options: &PlanOptions,
    plan: &PlannedPath,
    goal: MapPose,
    map: &OccupancyMap,
    options: &FollowOptions,
) -> Result<FollowRun> {
    let voyage = PlannedVoyage {
        model,
        planner,
        planner_options,
        plan_options,
        plan,
        goal,
        map,
    };
    voyage.sail(options, None)
}

/// A plan made by a planner, to sail: [`sail_planned`] with its parts named, and a
/// replanning function of one's own (e.g. among moving targets, with `options.replan`'s
/// period: see [`PlanFn`]).
pub struct PlannedVoyage<'a> {
    /// The vessel.
    pub model: &'a Model,
    /// The planner that made the plan (its footprint is the hull; it replans).
    pub planner: &'a Planner,
    /// How the planner was prepared (its safety margin widens the corridor).
    pub planner_options: &'a PlannerOptions,
    /// The replans' search options.
    pub plan_options: &'a PlanOptions,
    /// The plan.
    pub plan: &'a PlannedPath,
    /// Its goal (the replans').
    pub goal: MapPose,
    /// The map sailed on, as given (not inflated).
    pub map: &'a OccupancyMap,
}

impl PlannedVoyage<'_> {
    /// Sails it with the planner's footprint as the hull and, as the corridor, the
    /// footprint's margin plus the planner's safety margin; replans (with `plan_fn`, else
    /// the planner) if `options.replan` asks for it.
    pub fn sail(&self, options: &FollowOptions, plan_fn: Option<&PlanFn<'_>>) -> Result<FollowRun> {
        let footprint = &self.planner.primitive_set().spec.footprint;
        let mut options = options.clone();
        options.margin_m = footprint.margin_m + self.planner_options.safety_margin_m;
        let voyage = Voyage {
            model: self.model,
            poses: &self.plan.poses,
            map: self.map,
            hull_m: &footprint.polygon_m,
        };
        let Some(r) = &options.replan else {
            return run(&voyage, &options, None);
        };
        let mut replanner = replan::Replanner::new(
            self.planner,
            self.planner_options,
            self.plan_options,
            self.goal,
            r,
            self.plan,
        );
        if let Some(f) = plan_fn {
            replanner = replanner.with_plan_fn(f);
        }
        run(&voyage, &options, Some(&mut replanner))
    }
}
