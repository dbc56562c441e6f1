//! The two planners of the thesis compared with numbers: seeded start and goal pairs on
//! every map, the lattice planner and the potential field (holonomic, and with the set's
//! turning limit) on each, and every path that reached its goal sailed by the closed-loop
//! follower, so the table says which planner's paths a vessel can follow.
//!
//! Deterministic for a seed, except the planning times.
//!
//! ```no_run
//! use usv_engine::{bundled, compare};
//! let maps = bundled::maps().unwrap();
//! let set = bundled::gunnerus_primitives().unwrap();
//! let result = compare::compare(&maps, &set, &compare::CompareOptions::default(), |_| {}).unwrap();
//! println!("{}", result.markdown());
//! ```

mod figure;
mod pairs;
mod table;
pub use table::{Summary, summarise};

pub use figure::{Panel, figure_svg, thesis_panel, thesis_panel_cancellable};
pub use pairs::{Pair, SplitMix64, map_seed, sample_pairs, sample_pairs_cancellable};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use usv_dynamics::model::Model;
use usv_dynamics::vessel::Vessel;
use usv_lattice::cancel::Cancel;
use usv_lattice::primitive::PrimitiveSet;

use crate::apf::{self, ApfOptions, ApfOutcome, SailProfile};
use crate::bundled::BundledMap;
use crate::error::{Error, Field, Result};
use crate::follow::{self, FollowOptions, Verdict};
use crate::options::{PlanOptions, PlannerOptions};
use crate::planner::Planner;

/// The largest number of pairs per map a comparison draws.
pub const MAX_PAIRS: usize = 10_000;

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Start and goal pairs per map.
    pub pairs_per_map: usize,
    /// The seed of the pairs.
    pub seed: u64,
    /// Start and goal keep this far from obstacles and the map's edge (m): the suggested
    /// problems' 20 m, so that the hull fits at both.
    pub clearance_m: f64,
    /// Start and goal at least this far apart, as a fraction of the map's shorter side.
    pub separation_fraction: f64,
    /// The potential field (its goal tolerance is replaced by the lattice planner's).
    pub apf: ApfOptions,
    /// Also descend the field with the set's turning limit (its tightest curvature).
    pub kinematic: bool,
    /// The lattice planner's search (the time limit keeps a hard pair from stalling). Its
    /// cancel flag stops the whole comparison with [`Error::Cancelled`]: checked before
    /// each map and after its pairs, and passed to the planner's preparation, the
    /// searches and the sails.
    pub lattice: PlanOptions,
    /// Sail the paths that reach their goal (with the shipped vessel, calm).
    pub follow: bool,
    /// How a field path is sailed.
    pub sail: SailProfile,
}

impl Default for CompareOptions {
    fn default() -> Self {
        Self {
            pairs_per_map: 10,
            seed: 14,
            clearance_m: 20.0,
            separation_fraction: 0.5,
            apf: ApfOptions::default(),
            kinematic: true,
            lattice: PlanOptions {
                time_limit_s: Some(10.0),
                ..PlanOptions::default()
            },
            follow: true,
            sail: SailProfile::default(),
        }
    }
}

/// Which planner made an attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerKind {
    /// The state-lattice planner with the primitive set.
    Lattice,
    /// The thesis' potential field, holonomic.
    Apf,
    /// The potential field with the set's turning limit.
    ApfKinematic,
}

impl PlannerKind {
    /// Its name in the table.
    pub fn label(self) -> &'static str {
        match self {
            Self::Lattice => "lattice",
            Self::Apf => "APF",
            Self::ApfKinematic => "APF, κ-limited",
        }
    }
}

/// A closed-loop run of a path, in short.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sailed {
    /// The run's verdict.
    pub verdict: Verdict,
    /// Its largest cross-track error (m).
    pub cross_track_max_m: f64,
    /// The hull's smallest clearance (m).
    pub min_clearance_m: f64,
    /// It arrived at the path's end.
    pub arrived: bool,
    /// Hull contacts.
    pub collisions: usize,
}

impl Sailed {
    /// Arrived without touching anything (whatever the cross-track error).
    pub fn arrived_clear(&self) -> bool {
        self.arrived && self.collisions == 0
    }
}

/// One planner on one pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    /// Which planner.
    pub planner: PlannerKind,
    /// `reached`, or the failure: the field's `stuck` / `collided` / `out_of_steps`, the
    /// lattice's `no_path` / `budget` / `invalid` (start or goal rejected for the hull).
    pub outcome: String,
    /// Its path reached the goal.
    pub reached: bool,
    /// The path's length, if it reached the goal (m).
    pub length_m: Option<f64>,
    /// Wall time of the planning (s).
    pub planning_time_s: f64,
    /// The closed-loop run, if the path reached the goal and sailing was asked for (`None`
    /// also when the path could not be turned into a plan to sail).
    pub sailed: Option<Sailed>,
    /// The path's points (map frame), also for failures (where the field ended).
    #[serde(skip)]
    pub points: Vec<[f64; 2]>,
    /// Where the field got stuck, if it did.
    pub stuck_at: Option<[f64; 2]>,
}

/// One pair with every planner's attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairResult {
    /// The map's name.
    pub map: String,
    /// The pair.
    pub pair: Pair,
    /// The attempts, lattice first.
    pub attempts: Vec<Attempt>,
}

/// A whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The seed.
    pub seed: u64,
    /// Pairs asked per map.
    pub pairs_per_map: usize,
    /// The field's turning limit when kinematic (1/m).
    pub kappa_max_rad_m: f64,
    /// Every pair, map by map, in order.
    pub results: Vec<PairResult>,
}

/// The tightest curvature of the set's moving speed levels (1/m): the κ_max a fair
/// κ-limited field gets.
pub fn set_kappa_max(set: &PrimitiveSet) -> f64 {
    set.spec
        .speeds
        .iter()
        .filter(|l| l.speed_m_s > 0.0)
        .map(|l| l.max_curvature_1_m)
        .fold(0.0, f64::max)
}

/// Compares the planners on `maps` with `set` (see the module doc); `progress` is told each
/// map's name before it starts.
pub fn compare(
    maps: &[BundledMap],
    set: &PrimitiveSet,
    options: &CompareOptions,
    progress: impl Fn(&str),
) -> Result<Comparison> {
    if !(1..=MAX_PAIRS).contains(&options.pairs_per_map) {
        return Err(Error::InvalidValue {
            field: Field::ComparePairs,
            value: options.pairs_per_map.to_string(),
            reason: "must be at least 1 and at most 10 000",
        });
    }
    options.apf.validate()?;
    options.lattice.validate()?;
    let kappa = set_kappa_max(set);
    let apf_options = ApfOptions {
        goal_tolerance_m: options
            .lattice
            .goal_tolerance_m
            .unwrap_or_else(|| crate::planner::default_goal_tolerance_m(set)),
        ..options.apf.clone()
    };
    let model = Model::new(Vessel::gunnerus())?;
    let footprint = set.spec.footprint.clone();
    let mut results = Vec::new();
    let flag = options.lattice.cancel.as_deref();
    let check_cancel = || match flag {
        Some(c) if c.load(std::sync::atomic::Ordering::Relaxed) => Err(Error::Cancelled {
            during: "comparing the planners",
        }),
        _ => Ok(()),
    };
    for m in maps {
        check_cancel()?;
        progress(m.name);
        let planner =
            Planner::new_cancellable(m.map.clone(), set.clone(), &PlannerOptions::default(), flag)?;
        let (w, h) = m.map.size_m();
        let cancel = Cancel::new(flag);
        let pairs = sample_pairs_cancellable(
            &m.map,
            options.pairs_per_map,
            map_seed(options.seed, m.name),
            options.clearance_m,
            options.separation_fraction * w.min(h),
            cancel,
        )
        .map_err(|_| Error::Cancelled {
            during: "comparing the planners",
        })?;
        let field = apf::MapField::new_cancellable(&m.map, apf_options.range_m(), cancel).map_err(
            |_| Error::Cancelled {
                during: "comparing the planners",
            },
        )?;
        let sail_apf = |path: &apf::ApfPath| -> Option<Sailed> {
            let poses = apf::reference_poses(path, &options.sail).ok()?;
            let follow_options = FollowOptions {
                margin_m: footprint.margin_m,
                ..FollowOptions::default()
            };
            let run = follow::sail(
                &model,
                &poses,
                &m.map,
                &footprint.polygon_m,
                &follow_options,
            )
            .ok()?;
            Some(sailed(&run))
        };
        let field_attempt = |planner: PlannerKind, o: &ApfOptions, pair: &Pair| {
            let Ok(path) = apf::descend_cancellable(
                &field,
                [pair.start.x_m, pair.start.y_m],
                pair.start.heading_rad,
                [pair.goal.x_m, pair.goal.y_m],
                o,
                cancel,
            ) else {
                // a cancelled descent: the rows are dropped by the check after them
                return Attempt {
                    planner,
                    outcome: "cancelled".to_string(),
                    reached: false,
                    length_m: None,
                    planning_time_s: 0.0,
                    sailed: None,
                    points: Vec::new(),
                    stuck_at: None,
                };
            };
            let stuck_at = match path.outcome {
                ApfOutcome::Stuck { x_m, y_m, .. } => Some([x_m, y_m]),
                _ => None,
            };
            Attempt {
                planner,
                outcome: path.outcome.name().to_string(),
                reached: path.reached(),
                length_m: path.reached().then_some(path.length_m),
                planning_time_s: path.planning_time_s,
                sailed: (options.follow && path.reached())
                    .then(|| sail_apf(&path))
                    .flatten(),
                points: path.points,
                stuck_at,
            }
        };
        let kinematic = apf_options.clone().kinematic(kappa);
        let rows: Vec<PairResult> = pairs
            .par_iter()
            .map(|pair| {
                let mut attempts = vec![lattice_attempt(&planner, &model, m, pair, options)];
                attempts.push(field_attempt(PlannerKind::Apf, &apf_options, pair));
                if options.kinematic {
                    attempts.push(field_attempt(PlannerKind::ApfKinematic, &kinematic, pair));
                }
                PairResult {
                    map: m.name.to_string(),
                    pair: *pair,
                    attempts,
                }
            })
            .collect();
        // a cancelled search or sail made a row that is not the answer
        check_cancel()?;
        results.extend(rows);
    }
    Ok(Comparison {
        seed: options.seed,
        pairs_per_map: options.pairs_per_map,
        kappa_max_rad_m: kappa,
        results,
    })
}

fn sailed(run: &follow::FollowRun) -> Sailed {
    Sailed {
        verdict: run.metrics.verdict(),
        cross_track_max_m: run.metrics.cross_track_max_m,
        min_clearance_m: run.metrics.min_clearance_m,
        arrived: run.metrics.arrived,
        collisions: run.metrics.collisions,
    }
}

fn lattice_attempt(
    planner: &Planner,
    model: &Model,
    m: &BundledMap,
    pair: &Pair,
    options: &CompareOptions,
) -> Attempt {
    let started = std::time::Instant::now();
    let result = planner.plan(&pair.start, &pair.goal, &options.lattice);
    let planning_time_s = started.elapsed().as_secs_f64();
    match result {
        Ok(path) => {
            let sailed = options
                .follow
                .then(|| {
                    follow::sail_planned(
                        model,
                        planner,
                        &PlannerOptions::default(),
                        &options.lattice,
                        &path,
                        pair.goal,
                        &m.map,
                        &FollowOptions {
                            cancel: options.lattice.cancel.clone(),
                            ..FollowOptions::default()
                        },
                    )
                    .ok()
                    .map(|run| sailed(&run))
                })
                .flatten();
            Attempt {
                planner: PlannerKind::Lattice,
                outcome: "reached".into(),
                reached: true,
                length_m: Some(path.length_m),
                planning_time_s,
                sailed,
                points: path.poses.iter().map(|p| [p.x_m, p.y_m]).collect(),
                stuck_at: None,
            }
        }
        Err(e) => Attempt {
            planner: PlannerKind::Lattice,
            outcome: match e.kind() {
                crate::ErrorKind::NoPath => "no_path",
                crate::ErrorKind::BudgetExhausted | crate::ErrorKind::Cancelled => "budget",
                _ => "invalid",
            }
            .into(),
            reached: false,
            length_m: None,
            planning_time_s,
            sailed: None,
            points: Vec::new(),
            stuck_at: None,
        },
    }
}
