//! The seaworthiness suite: seeded start/goal pairs across maps, each planned with a
//! primitive set and sailed with the 6-DOF model under a follower in calm water and in
//! wind plus current from seeded directions, judged against what a plan promises: no hull
//! contact, the cross-track error inside the planning margin, its RMS below 1 m, arrival
//! within 10 % of the planned duration.
//!
//! The cases are drawn with SplitMix64 from a seed: start and goal on free cells with a
//! clearance of at least [`SuiteOptions::min_clearance_m`], at least
//! [`SuiteOptions::min_distance_m`] apart, at one of the lattice's headings, at rest. A
//! pair without a path within the time limit is drawn again (counted in
//! [`SuiteCases::unplannable`]).
//!
//! ```no_run
//! use usv_engine::{bundled, seaworthiness::{SuiteOptions, draw_cases, sail_cases}};
//! use usv_engine::dynamics::{Model, Vessel};
//! let s = bundled::crossing().unwrap();
//! let maps = vec![("crossing".to_string(), s.map)];
//! let cases = draw_cases(&maps, &s.primitives, &SuiteOptions::default()).unwrap();
//! let model = Model::new(Vessel::gunnerus()).unwrap();
//! let rows = sail_cases(&model, &maps, &s.primitives, &cases, &SuiteOptions::default()).unwrap();
//! assert_eq!(rows.len(), 2 * cases.cases.len());
//! ```

use std::f64::consts::TAU;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;
use serde::Serialize;

use usv_dynamics::environment::{Current, Environment, Wind};
use usv_dynamics::follower::FollowerConfig;
use usv_dynamics::model::Model;

use usv_lattice::cancel::Cancel;
use usv_lattice::map::{DistanceField, OccupancyMap, Outside};
use usv_lattice::primitive::PrimitiveSet;

use crate::compare::SplitMix64;
use crate::error::Result;
use crate::follow::{FollowMetrics, FollowOptions, sail_planned};
use crate::options::{PlanOptions, PlannerOptions};
use crate::planner::{MapPose, Planner};

/// How the suite draws and sails its cases.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    /// The seed of the draw.
    pub seed: u64,
    /// Cases per map.
    pub cases_per_map: usize,
    /// Start and goal at least this far from any obstacle cell (m).
    pub min_clearance_m: f64,
    /// Start and goal at least this far apart (m).
    pub min_distance_m: f64,
    /// The planner's options (default: no extra margin).
    pub planner: PlannerOptions,
    /// The search's budget per case (expansions): a count, not a time, so that the cases
    /// drawn and their plans are the same on a busy machine as on an idle one.
    pub plan_max_expansions: u64,
    /// The follower.
    pub follower: FollowerConfig,
    /// Wind speed of the windy condition (m/s).
    pub wind_m_s: f64,
    /// Current speed of the windy condition (m/s).
    pub current_m_s: f64,
    /// Raised by another thread to stop the draw or the sails with the cancelled error
    /// ([`crate::Error::Cancelled`]): passed to the planners' preparation, the searches
    /// and the sails.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl SuiteOptions {
    fn plan_options(&self) -> PlanOptions {
        PlanOptions {
            max_expansions: Some(self.plan_max_expansions),
            cancel: self.cancel.clone(),
            ..PlanOptions::default()
        }
    }

    fn planner(&self, map: &OccupancyMap, set: &PrimitiveSet) -> Result<Planner> {
        Planner::new_cancellable(
            map.clone(),
            set.clone(),
            &self.planner,
            self.cancel.as_deref(),
        )
    }
}

impl Default for SuiteOptions {
    fn default() -> Self {
        Self {
            seed: 2020,
            cases_per_map: 12,
            min_clearance_m: 20.0,
            min_distance_m: 150.0,
            planner: PlannerOptions::default(),
            plan_max_expansions: 2_000_000,
            follower: FollowerConfig::default(),
            wind_m_s: 10.0,
            current_m_s: 0.5,
            cancel: None,
        }
    }
}

/// One start/goal pair on one map, with the directions of its windy condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SuiteCase {
    /// Index of the map.
    pub map: usize,
    /// Start (map frame, at rest).
    pub start: MapPose,
    /// Goal (map frame, at rest).
    pub goal: MapPose,
    /// Where the wind comes from (compass, rad).
    pub wind_from_rad: f64,
    /// Where the current flows to (compass, rad).
    pub current_to_rad: f64,
}

/// The drawn cases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteCases {
    /// The cases, map by map.
    pub cases: Vec<SuiteCase>,
    /// Pairs drawn without a path within the time limit (drawn again).
    pub unplannable: usize,
}

/// One case sailed in one condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteRow {
    /// The map's name.
    pub map: String,
    /// The case's index in [`SuiteCases::cases`].
    pub case: usize,
    /// `calm` or `wind+current`.
    pub condition: &'static str,
    /// What the run measured.
    pub metrics: FollowMetrics,
    /// The requirements it meets: no contact, inside the margin, RMS < 1 m, arrival within
    /// 10 %.
    pub passed: bool,
}

impl SuiteRow {
    fn judge(metrics: &FollowMetrics) -> bool {
        metrics.collisions == 0
            && !metrics.left_margin
            && metrics.cross_track_rms_m < 1.0
            && metrics.arrival_error.is_some_and(|e| e.abs() <= 0.10)
    }
}

/// The phase a cancel during [`draw_cases`]' distance fields names.
const DRAWING_THE_CASES: &str = "drawing the suite's cases";

/// Draws `options.cases_per_map` plannable cases on each map (each map's distance field
/// polls `options.cancel` once a row).
pub fn draw_cases(
    maps: &[(String, OccupancyMap)],
    set: &PrimitiveSet,
    options: &SuiteOptions,
) -> Result<SuiteCases> {
    let headings = set.spec.heading_set()?;
    let mut rng = SplitMix64::new(options.seed);
    let mut cases = Vec::new();
    let mut unplannable = 0;
    let plan_options = options.plan_options();
    for (index, (_, map)) in maps.iter().enumerate() {
        let cancel = Cancel::new(options.cancel.as_deref());
        let field =
            DistanceField::new_cancellable(map, Outside::Occupied, cancel).map_err(|_| {
                crate::Error::Cancelled {
                    during: DRAWING_THE_CASES,
                }
            })?;
        let planner = options.planner(map, set)?;
        let (w, h) = (map.width() as usize, map.height() as usize);
        // a map without such clearance anywhere (a narrow canal) gives up after 10 000 draws
        let pose = |rng: &mut SplitMix64| {
            (0..10_000).find_map(|_| {
                let col = (rng.unit() * w as f64) as usize;
                let row = (rng.unit() * h as f64) as usize;
                (f64::from(field.values()[row * w + col]) >= options.min_clearance_m).then(|| {
                    let (x, y) = map.cell_center(col as i32, row as i32);
                    let k = (rng.unit() * headings.len() as f64) as usize % headings.len();
                    MapPose::at_rest(x, y, headings.angle_rad(k) + map.origin().yaw_rad)
                })
            })
        };
        let mut found = 0;
        let mut attempts = 0;
        while found < options.cases_per_map && attempts < 50 * options.cases_per_map {
            attempts += 1;
            let (Some(start), Some(goal)) = (pose(&mut rng), pose(&mut rng)) else {
                break;
            };
            let (wind_from_rad, current_to_rad) = (rng.unit() * TAU, rng.unit() * TAU);
            if (start.x_m - goal.x_m).hypot(start.y_m - goal.y_m) < options.min_distance_m {
                continue;
            }
            match planner.plan(&start, &goal, &plan_options) {
                // not unplannable: the draw stops
                Err(e) if e.kind() == crate::ErrorKind::Cancelled => return Err(e),
                Err(_) => {
                    unplannable += 1;
                    continue;
                }
                Ok(_) => {}
            }
            cases.push(SuiteCase {
                map: index,
                start,
                goal,
                wind_from_rad,
                current_to_rad,
            });
            found += 1;
        }
    }
    Ok(SuiteCases { cases, unplannable })
}

/// Plans and sails every case in calm water and in wind plus current, in parallel; the
/// rows come in case order, calm first (the same whatever the thread count).
pub fn sail_cases(
    model: &Model,
    maps: &[(String, OccupancyMap)],
    set: &PrimitiveSet,
    cases: &SuiteCases,
    options: &SuiteOptions,
) -> Result<Vec<SuiteRow>> {
    let planners = maps
        .iter()
        .map(|(_, m)| options.planner(m, set))
        .collect::<Result<Vec<_>>>()?;
    let plan_options = options.plan_options();
    let rows: Vec<Result<Vec<SuiteRow>>> = cases
        .cases
        .par_iter()
        .enumerate()
        .map(|(i, case)| {
            let planner = &planners[case.map];
            let plan = planner.plan(&case.start, &case.goal, &plan_options)?;
            let windy = Environment {
                wind: Wind {
                    speed_m_s: options.wind_m_s,
                    direction_from_rad: case.wind_from_rad,
                },
                current: Current {
                    speed_m_s: options.current_m_s,
                    direction_rad: case.current_to_rad,
                },
            };
            [("calm", Environment::CALM), ("wind+current", windy)]
                .into_iter()
                .map(|(condition, environment)| {
                    let follow = FollowOptions {
                        follower: options.follower.clone(),
                        environment,
                        cancel: options.cancel.clone(),
                        ..FollowOptions::default()
                    };
                    let run = sail_planned(
                        model,
                        planner,
                        &options.planner,
                        &plan_options,
                        &plan,
                        case.goal,
                        &maps[case.map].1,
                        &follow,
                    )?;
                    Ok(SuiteRow {
                        map: maps[case.map].0.clone(),
                        case: i,
                        condition,
                        passed: SuiteRow::judge(&run.metrics),
                        metrics: run.metrics,
                    })
                })
                .collect()
        })
        .collect();
    let mut out = Vec::with_capacity(2 * cases.cases.len());
    for r in rows {
        out.extend(r?);
    }
    Ok(out)
}
