//! The encounter suite: each case planned among its targets and measured against their
//! true motion, and, if asked, sailed in closed loop with the path follower, replanning
//! periodically from the vessel's actual state as the targets move.
//!
//! The planner is told constant-velocity predictions made from the targets' true states
//! at the time of each plan ([`Case::prediction_at`]); a target's truth may leave them
//! ([`Deviation`]). The plan among traffic is a [`CasePlanner`]: [`AmongTraffic`] is the
//! lattice planner among the targets, [`IgnoreTraffic`] the static planner (the baseline:
//! it does not see them).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use usv_dynamics::model::Model;
use usv_lattice::map::OccupancyMap;

use crate::encounters::case::{Case, Deviation};
use crate::encounters::metrics::{EncounterMetrics, evaluate};
use crate::encounters::track::Track;
use crate::error::{Error, Result};
use crate::follow::{FollowOptions, FollowRun, PlannedVoyage, ReplanOptions};
use crate::options::{PlanOptions, PlannerOptions};
use crate::output::traffic::TrafficLayer;
use crate::output::{
    FollowOutputs, PlanOutputs, PlanReport, refuse_existing, write_follow_outputs_among,
    write_plan_outputs_among,
};
use crate::planner::{MapPose, PlannedPath, Planner};
use crate::traffic::Traffic;

/// Plans among traffic: from `start` to `goal` given `traffic`'s predictions, the start
/// at `start_time_s` on the traffic clock.
pub trait CasePlanner: Sync {
    /// The plan.
    fn plan(
        &self,
        planner: &Planner,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
    ) -> Result<PlannedPath>;
    /// Its name in tables.
    fn name(&self) -> &'static str;
}

/// The static planner, blind to the targets: the baseline.
#[derive(Debug, Clone, Default)]
pub struct IgnoreTraffic {
    /// The search's options.
    pub options: PlanOptions,
}

impl CasePlanner for IgnoreTraffic {
    fn plan(
        &self,
        planner: &Planner,
        start: &MapPose,
        goal: &MapPose,
        _traffic: &Traffic,
        _start_time_s: f64,
    ) -> Result<PlannedPath> {
        planner.plan(start, goal, &self.options)
    }
    fn name(&self) -> &'static str {
        "static (ignores traffic)"
    }
}

/// The lattice planner among the targets (`Planner::plan_in_traffic`: the space-time
/// swath test, safe-interval search, COLREGs costs, with the case's traffic options).
#[derive(Debug, Clone, Default)]
pub struct AmongTraffic {
    /// The search's options.
    pub options: PlanOptions,
}

impl CasePlanner for AmongTraffic {
    fn plan(
        &self,
        planner: &Planner,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
    ) -> Result<PlannedPath> {
        planner
            .plan_in_traffic(start, goal, traffic, start_time_s, &self.options)
            .map(|p| p.path)
    }
    fn name(&self) -> &'static str {
        "lattice among traffic (SIPP, COLREGs costs)"
    }
}

/// How to run the suite.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    /// Sail every case in closed loop too.
    pub closed_loop: bool,
    /// Replan every this many seconds in closed loop (default 5).
    pub replan_period_s: f64,
    /// The closed loop's settings (follower, step, recording; its `replan` is set from
    /// the period).
    pub follow: FollowOptions,
    /// The static plan's options (the reference of the overhead).
    pub plan_options: PlanOptions,
    /// How the planner was prepared (margin; for the follower's corridor).
    pub planner_options: PlannerOptions,
    /// Write each case's Foxglove logs into this folder, with the targets
    /// ([`crate::output::traffic`]): `<case>.plan.mcap` (the plan among the predicted
    /// targets) and, in closed loop, `<case>.closed_loop.mcap` (the run among the true
    /// targets, with the prediction of each replan).
    pub mcap_dir: Option<PathBuf>,
    /// Replace logs that exist in `mcap_dir` (else they are refused before the suite runs).
    pub replace: bool,
    /// Raised by another thread (Ctrl-C) to stop the suite with [`Error::Cancelled`]:
    /// checked before each case, and passed to the maps' reading, the planners'
    /// preparation, the static plans and the closed-loop sails. A [`CasePlanner`]'s own
    /// searches stop if its options carry the same flag (the faces give them it).
    pub cancel: Option<Arc<AtomicBool>>,
}

/// The phase named when the suite is cancelled.
pub(crate) const RUNNING_THE_SUITE: &str = "running the encounter suite";

impl Default for SuiteOptions {
    fn default() -> Self {
        Self {
            closed_loop: false,
            replan_period_s: 5.0,
            follow: FollowOptions::default(),
            plan_options: PlanOptions::default(),
            planner_options: PlannerOptions::default(),
            mcap_dir: None,
            replace: false,
            cancel: None,
        }
    }
}

impl SuiteOptions {
    /// Checks the suite's own settings (the replanning period: finite, > 0 and at most an
    /// hour) and the closed loop's and the plans' options.
    ///
    /// ```
    /// use usv_engine::encounters::SuiteOptions;
    /// assert!(SuiteOptions::default().validate().is_ok());
    /// let bad = SuiteOptions { replan_period_s: 0.0, ..SuiteOptions::default() };
    /// assert!(bad.validate().unwrap_err().to_string().contains("replanning period"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        crate::follow::check_replan_period(self.replan_period_s)?;
        self.follow.validate()?;
        self.plan_options.validate()?;
        self.planner_options.validate()
    }

    /// [`Error::Cancelled`] if [`Self::cancel`] is raised.
    pub fn check_cancel(&self) -> Result<()> {
        match &self.cancel {
            Some(c) if c.load(Ordering::Relaxed) => Err(Error::Cancelled {
                during: RUNNING_THE_SUITE,
            }),
            _ => Ok(()),
        }
    }

    /// The static plans' options, with the suite's cancel flag.
    fn plan_options(&self) -> PlanOptions {
        PlanOptions {
            cancel: self
                .cancel
                .clone()
                .or_else(|| self.plan_options.cancel.clone()),
            ..self.plan_options.clone()
        }
    }

    /// The logs of case `name` in [`SuiteOptions::mcap_dir`]: the plan's, the closed
    /// loop's.
    pub fn log_paths(&self, name: &str) -> Option<(PathBuf, PathBuf)> {
        self.mcap_dir.as_ref().map(|dir| {
            (
                dir.join(format!("{name}.plan.mcap")),
                dir.join(format!("{name}.closed_loop.mcap")),
            )
        })
    }
}

/// What the closed loop measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoopResult {
    /// Targets whose hull the sailed hull touched.
    pub collisions: usize,
    /// The smallest CPA over the targets (m).
    pub min_cpa_m: f64,
    /// The compliance score of what was sailed.
    pub compliance_score: f64,
    /// Replans that found a path.
    pub replans: usize,
    /// Replans tried.
    pub replans_tried: usize,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// The measures in full.
    pub metrics: EncounterMetrics,
}

/// One row of the suite's table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The case.
    pub case: String,
    /// The planner.
    pub planner: String,
    /// Number of targets.
    pub targets: usize,
    /// The own ship's duty towards each target (short names).
    pub duties: Vec<String>,
    /// Whether a plan was found (if not, `error` says why and the measures are empty).
    pub found: bool,
    /// Why not.
    pub error: Option<String>,
    /// Targets the planned hull touched.
    pub collisions: usize,
    /// The smallest CPA of the plan (m).
    pub min_cpa_m: f64,
    /// When (s).
    pub time_to_cpa_s: f64,
    /// The compliance score of the plan.
    pub compliance_score: f64,
    /// The plan's duration (s).
    pub duration_s: f64,
    /// The same plan without traffic (s).
    pub static_duration_s: f64,
    /// (duration − static) / static.
    pub overhead: f64,
    /// The plan's search time (s).
    pub planning_time_s: f64,
    /// How long the plan brakes straight ahead first: the planner's fallback when its
    /// search found no path (`crate::planner::BRAKING_STEP`), `None` otherwise.
    pub braking_s: Option<f64>,
    /// The plan's measures in full.
    pub metrics: Option<EncounterMetrics>,
    /// The closed loop, if sailed.
    pub closed_loop: Option<ClosedLoopResult>,
}

/// Deviations the suite sails in closed loop besides the nominal cases: a target that
/// turns or speeds up half-way to the collision point, against its prediction.
pub fn standard_deviations() -> Vec<(&'static str, Deviation)> {
    let half = 0.5 * crate::encounters::cases::time_to_collision_s();
    let d = |id: &str, turn_deg: f64, speed_factor: f64| Deviation {
        target_id: id.to_string(),
        at_s: half,
        turn_deg,
        speed_factor,
    };
    vec![
        ("imazu_01", d("T1", -30.0, 1.0)),
        ("imazu_02", d("T1", 0.0, 1.5)),
        ("crossing_stand_on", d("T1", 45.0, 1.0)),
        ("imazu_12", d("T2", -30.0, 1.0)),
    ]
}

/// Runs one case with `case_planner` on `planner` (built on the case's map).
pub fn run_case(
    case: &Case,
    planner: &Planner,
    case_planner: &dyn CasePlanner,
    model: &Model,
    options: &SuiteOptions,
) -> Result<CaseResult> {
    let own_hull = planner.primitive_set().spec.footprint.polygon_m.clone();
    let duties: Vec<String> = case
        .duties()
        .iter()
        .map(|d| d.short().to_string())
        .collect();
    options.check_cancel()?;
    let static_plan = planner.plan(&case.start, &case.goal, &options.plan_options())?;
    let mut row = CaseResult {
        case: case.name.clone(),
        planner: case_planner.name().to_string(),
        targets: case.truth.targets.len(),
        duties,
        found: false,
        error: None,
        collisions: 0,
        min_cpa_m: f64::NAN,
        time_to_cpa_s: f64::NAN,
        compliance_score: f64::NAN,
        duration_s: f64::NAN,
        static_duration_s: static_plan.duration_s,
        overhead: f64::NAN,
        planning_time_s: f64::NAN,
        braking_s: None,
        metrics: None,
        closed_loop: None,
    };
    let started = Instant::now();
    let plan = match case_planner.plan(
        planner,
        &case.start,
        &case.goal,
        &case.prediction_at(0.0),
        0.0,
    ) {
        Ok(p) => p,
        // a cancelled search is no row: the suite stops
        Err(e) if e.kind() == crate::ErrorKind::Cancelled => return Err(e),
        Err(e) => {
            row.error = Some(e.to_string());
            row.planning_time_s = started.elapsed().as_secs_f64();
            return Ok(row);
        }
    };
    let own = Track::from_poses(&plan.poses, 0.0);
    let t_end = own.span_s().1;
    let m = evaluate(&own, &own_hull, &case.truth_tracks(t_end), 0.0, t_end);
    row.found = true;
    row.collisions = m.collisions;
    row.min_cpa_m = m.min_cpa_m;
    row.time_to_cpa_s = m.time_to_cpa_s;
    row.compliance_score = m.compliance_score;
    row.duration_s = plan.duration_s;
    row.overhead = (plan.duration_s - static_plan.duration_s) / static_plan.duration_s;
    row.planning_time_s = plan.planning_time_s;
    row.braking_s = plan
        .steps
        .first()
        .filter(|s| s.primitive == crate::planner::BRAKING_STEP)
        .map(|s| s.duration_s);
    row.metrics = Some(m);
    if let Some((plan_log, _)) = options.log_paths(&case.name) {
        let layer = TrafficLayer {
            truth: case.truth.clone(),
            predictions: vec![(0.0, case.prediction_at(0.0))],
            start_time_s: 0.0,
            clearance_m: case.truth.options.min_passing_distance_m,
            uncertainty: case.truth.options.uncertainty,
        };
        write_plan_outputs_among(
            &PlanReport::new(&Ok(plan.clone()), case.start, case.goal),
            planner.map(),
            &planner.primitive_set().spec.footprint,
            Some(&layer),
            PlanOutputs {
                mcap: Some(&plan_log),
                ..PlanOutputs::default()
            },
        )?;
    }
    if options.closed_loop {
        row.closed_loop = Some(sail_case(
            case,
            planner,
            case_planner,
            model,
            options,
            &plan,
        )?);
    }
    Ok(row)
}

/// A closed-loop run among a case's true targets: what was sailed, and what it measured
/// against the targets.
#[derive(Debug, Clone)]
pub struct SailedAmong {
    /// The run (trajectory, plans, replans, the map measures).
    pub run: FollowRun,
    /// Its measures against the targets' true motion.
    pub result: ClosedLoopResult,
}

impl SailedAmong {
    /// The targets of the run for its pictures and logs: the truth, and the prediction
    /// each plan was made with.
    pub fn traffic_layer(&self, case: &Case) -> TrafficLayer {
        TrafficLayer::sailed(&case.truth, &self.run)
    }
}

/// Sails `plan` in closed loop on `map` (as given, not inflated) among the case's true
/// targets, replanning with `case_planner` every [`SuiteOptions::replan_period_s`] from
/// the vessel's state and the targets' state then (and also on the follow options' own
/// replanning triggers, e.g. a cross-track threshold), and measures the run against the
/// targets.
pub fn sail_among(
    case: &Case,
    planner: &Planner,
    case_planner: &dyn CasePlanner,
    model: &Model,
    map: &OccupancyMap,
    options: &SuiteOptions,
    plan: &PlannedPath,
) -> Result<SailedAmong> {
    let own_hull = planner.primitive_set().spec.footprint.polygon_m.clone();
    let mut follow = options.follow.clone();
    if options.cancel.is_some() {
        follow.cancel = options.cancel.clone();
    }
    let plan_options = options.plan_options();
    follow.replan = Some(ReplanOptions {
        period_s: Some(options.replan_period_s),
        ..follow.replan.unwrap_or_default()
    });
    let goal = case.goal;
    let replan = |start: &MapPose, start_time_s: f64, now_s: f64| {
        case_planner.plan(
            planner,
            start,
            &goal,
            &case.prediction_at(now_s),
            start_time_s,
        )
    };
    let voyage = PlannedVoyage {
        model,
        planner,
        planner_options: &options.planner_options,
        plan_options: &plan_options,
        plan,
        goal,
        map,
    };
    let run = voyage.sail(&follow, Some(&replan))?;
    let own = Track::from_samples(&run.samples);
    let t_end = own.span_s().1;
    let m = evaluate(&own, &own_hull, &case.truth_tracks(t_end), 0.0, t_end);
    let result = ClosedLoopResult {
        collisions: m.collisions,
        min_cpa_m: m.min_cpa_m,
        compliance_score: m.compliance_score,
        replans: run.replan_events.iter().filter(|e| e.found).count(),
        replans_tried: run.replan_events.len(),
        simulated_s: run.metrics.simulated_s,
        metrics: m,
    };
    Ok(SailedAmong { run, result })
}

/// [`sail_among`] on the planner's map, writing the run's log if the options ask.
pub fn sail_case(
    case: &Case,
    planner: &Planner,
    case_planner: &dyn CasePlanner,
    model: &Model,
    options: &SuiteOptions,
    plan: &PlannedPath,
) -> Result<ClosedLoopResult> {
    let sailed = sail_among(
        case,
        planner,
        case_planner,
        model,
        planner.map(),
        options,
        plan,
    )?;
    if let Some((_, run_log)) = options.log_paths(&case.name) {
        write_follow_outputs_among(
            &sailed.run,
            planner.map(),
            Some(&sailed.traffic_layer(case)),
            FollowOutputs {
                mcap: Some(&run_log),
                ..FollowOutputs::default()
            },
        )?;
    }
    Ok(sailed.result)
}

/// Refuses, before anything runs, a log of the suite that exists (unless
/// [`SuiteOptions::replace`]), and creates the folder.
fn refuse_existing_logs(cases: &[Case], options: &SuiteOptions) -> Result<()> {
    let Some(dir) = &options.mcap_dir else {
        return Ok(());
    };
    let mut names: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
    if options.closed_loop {
        for (name, d) in standard_deviations() {
            if cases.iter().any(|c| c.name == name) {
                names.push(format!("{name}+{}", d.label()));
            }
        }
    }
    for name in names {
        if let Some((plan_log, run_log)) = options.log_paths(&name) {
            refuse_existing(&plan_log, options.replace)?;
            if options.closed_loop {
                refuse_existing(&run_log, options.replace)?;
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.clone(),
        source,
    })
}

/// Runs every case (in order), and with `closed_loop` the standard deviations of the
/// cases present too (closed loop only). `planner_for` gives the planner of a case's map.
pub fn run_suite(
    cases: &[Case],
    planner_for: &dyn Fn(&Case) -> Result<std::sync::Arc<Planner>>,
    case_planner: &dyn CasePlanner,
    model: &Model,
    options: &SuiteOptions,
) -> Result<Vec<CaseResult>> {
    options.validate()?;
    options.check_cancel()?;
    refuse_existing_logs(cases, options)?;
    let mut rows = Vec::with_capacity(cases.len());
    for case in cases {
        options.check_cancel()?;
        let planner = planner_for(case)?;
        rows.push(run_case(case, &planner, case_planner, model, options)?);
    }
    if options.closed_loop {
        for (name, d) in standard_deviations() {
            if let Some(case) = cases.iter().find(|c| c.name == name) {
                options.check_cancel()?;
                let deviating = case.with_deviation(&d)?;
                let planner = planner_for(&deviating)?;
                rows.push(run_case(
                    &deviating,
                    &planner,
                    case_planner,
                    model,
                    options,
                )?);
            }
        }
    }
    Ok(rows)
}
