//! Sweeps: many plans (and closed-loop runs) described by one TOML file, expanded into
//! runs with deterministic ids and run in parallel, one table row per run.
//!
//! A sweep is a list of *jobs*, one per map × primitive set × start/goal pair; a job plans
//! once and, with `[follow]`, sails the plan once per vessel × controller × condition of
//! the environment grid, each sail a row. A failure (no path, budget, a plan that cannot
//! be sailed) is a row with its stage and kind, never a lost run. The table is sorted by
//! run id, so it is the same whatever the thread count or the order of completion; only
//! `planning_time_s` (a wall time) differs between runs.
//!
//! ```
//! use usv_engine::sweep::{RunOptions, Sweep};
//! let sweep = Sweep::parse(r#"
//!     [[map]]
//!     bundled = "limfjord_crossing"
//!     [scenarios.random]
//!     pairs_per_map = 2
//!     separation_m = 100.0
//! "#, "doc.toml".as_ref()).unwrap();
//! assert_eq!(sweep.job_count(), 2);
//! let table = sweep.run(&RunOptions::default()).unwrap();
//! assert_eq!(table.rows.len(), 2);
//! ```

pub mod files;
mod inputs;
mod jobs;
use jobs::{conditions, expand_jobs};
mod resume;
mod spec;
mod table;
mod tracks;
pub use tracks::RunTrack;
pub mod traffic;

pub use files::{TableFormat, read_table, write_table};
pub use inputs::SweepInputs;
pub use resume::SweepOutcome;
pub use spec::{
    EnvironmentGrid, ExplicitPair, FollowSettings, PlanSettings, RandomPairs, RecordSettings,
    Scenarios, Source, SweepSpec,
};
pub use table::{ALWAYS_RECORDED, COLUMNS, Column, ColumnType, SweepTable, Value};
pub use traffic::TrafficCase;

use std::collections::HashSet;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use rayon::prelude::*;

use usv_dynamics::model::Model;
use usv_lattice::cancel::Cancel;

use crate::compare::{map_seed, sample_pairs_cancellable};
use crate::error::{Error, ErrorKind, Result};
use crate::follow::{FollowOptions, FollowerChoice, environment_from_compass, sail_planned};
use crate::options::{PlanOptions, PlannerOptions};
use crate::output::refuse_existing;
use crate::planner::{MapPose, Planner};
use inputs::Packed;
use spec::spec_error;

/// One plan of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Index of the map.
    pub map: usize,
    /// Index of the primitive set.
    pub set: usize,
    /// The pair's index on its map (explicit pairs first).
    pub case: usize,
    /// The start (at rest).
    pub start: MapPose,
    /// The goal (at rest).
    pub goal: MapPose,
}

/// One way a plan is sailed.
#[derive(Debug, Clone, PartialEq)]
pub struct Sail {
    /// Index of the vessel.
    pub vessel: usize,
    /// The follower.
    pub controller: FollowerChoice,
    /// Index in the environment grid.
    pub condition: usize,
    /// Wind (m/s, from compass °) and current (m/s, to compass °).
    pub wind: (f64, f64),
    /// See [`Self::wind`].
    pub current: (f64, f64),
    /// The traffic met.
    pub traffic: TrafficCase,
}

/// A sweep ready to run: its spec, its loaded inputs and its jobs.
pub struct Sweep {
    spec: SweepSpec,
    inputs: SweepInputs,
    jobs: Vec<Job>,
    sails: Vec<Sail>,
    columns: Vec<Column>,
    planner_options: PlannerOptions,
    plan_options: PlanOptions,
    follow_options: Option<FollowOptions>,
    models: Vec<std::result::Result<Model, String>>,
    /// One planner per map × set, built by the first job that needs it (a cancelled
    /// build is not kept: the next run builds it again).
    planners: Vec<OnceLock<std::result::Result<Planner, (ErrorKind, String)>>>,
    /// Held while a planner of [`Self::planners`] is built, so it is built once.
    building: Vec<Mutex<()>>,
}

/// How to run a sweep.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Raised (by Ctrl-C) to stop: no job starts after it, searches in flight stop, and the
    /// rows of finished jobs are kept.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Called after each job with (jobs done, jobs to do).
    pub progress: Option<Arc<dyn Fn(usize, usize) + Send + Sync>>,
}

impl Sweep {
    /// Reads a sweep file (files it names are relative to its folder).
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_cancellable(path, Cancel::NEVER)
    }

    /// As [`Self::load`], stopping with [`Error::Cancelled`] once `cancel` is raised (by
    /// another thread: Ctrl-C; [`Cancel::new`] of a flag): the maps and sets it names poll
    /// it as they are read (per MiB, per image row, per primitive), and between them.
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_engine::lattice::cancel::Cancel;
    /// use usv_engine::{ErrorKind, sweep::Sweep};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../sweeps/short_plans.toml");
    /// let raised = AtomicBool::new(true);
    /// let e = Sweep::load_cancellable(path.as_ref(), Cancel::new(Some(&raised))).err().unwrap();
    /// assert_eq!(e.kind(), ErrorKind::Cancelled);
    /// ```
    pub fn load_cancellable(path: &Path, cancel: Cancel<'_>) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::SweepFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_spec_cancellable(SweepSpec::parse(&text, path)?, base, path, cancel)
    }

    /// Parses sweep TOML; files it names are relative to the current folder.
    pub fn parse(text: &str, name: &Path) -> Result<Self> {
        Self::from_spec(SweepSpec::parse(text, name)?, Path::new("."), name)
    }

    /// Loads what `spec` names (relative to `base_dir`) and expands it.
    pub fn from_spec(spec: SweepSpec, base_dir: &Path, spec_path: &Path) -> Result<Self> {
        Self::from_spec_cancellable(spec, base_dir, spec_path, Cancel::NEVER)
    }

    /// As [`Self::from_spec`], cancellable as [`Self::load_cancellable`] is.
    pub fn from_spec_cancellable(
        spec: SweepSpec,
        base_dir: &Path,
        spec_path: &Path,
        cancel: Cancel<'_>,
    ) -> Result<Self> {
        let inputs = SweepInputs::load_cancellable(&spec, base_dir, spec_path, cancel)?;
        Self::new(spec, inputs, spec_path, cancel)
    }

    /// The sweep as plain bytes (its spec and every map, primitive set and vessel it
    /// loaded): another process rebuilds it with [`Self::from_bytes`], reading no file.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let packed = Packed::pack(&self.spec, &self.inputs)?;
        serde_json::to_vec(&packed).map_err(|e| Error::SweepFile {
            path: "<packed sweep>".into(),
            message: e.to_string(),
        })
    }

    /// Rebuilds a sweep from [`Self::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let path = Path::new("<packed sweep>");
        let packed: Packed = serde_json::from_slice(bytes).map_err(|e| Error::SweepFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let (spec, inputs) = packed.unpack()?;
        Self::new(spec, inputs, path, Cancel::NEVER)
    }

    fn new(spec: SweepSpec, inputs: SweepInputs, path: &Path, cancel: Cancel<'_>) -> Result<Self> {
        let columns =
            SweepTable::select(spec.record.columns.as_deref()).map_err(|m| spec_error(path, m))?;
        let planner_options = PlannerOptions {
            safety_margin_m: spec.plan.safety_margin_m,
            ..PlannerOptions::default()
        };
        planner_options
            .validate()
            .map_err(|e| spec_error(path, format!("[plan] {e}")))?;
        let plan_options = PlanOptions {
            epsilon: spec.plan.epsilon,
            time_limit_s: spec.plan.time_limit_s,
            max_expansions: Some(spec.plan.max_expansions),
            goal_tolerance_m: spec.plan.goal_tolerance_m,
            ..PlanOptions::default()
        };
        plan_options
            .validate()
            .map_err(|e| spec_error(path, format!("[plan] {e}")))?;
        let traffic = traffic::traffic_cases(spec.traffic.as_ref(), path)?;
        let (follow_options, sails) = match &spec.follow {
            None => {
                if spec.environment.is_some() || !spec.vessels.is_empty() {
                    return Err(spec_error(
                        path,
                        "[environment] and [[vessel]] are for sailing the plans: add [follow]"
                            .into(),
                    ));
                }
                (None, Vec::new())
            }
            Some(f) => {
                let options = FollowOptions {
                    dt_s: f.dt_s,
                    time_limit_factor: f.time_limit_factor,
                    arrival_radius_m: f.arrival_radius_m,
                    ..FollowOptions::default()
                };
                options
                    .validate()
                    .map_err(|e| spec_error(path, format!("[follow] {e}")))?;
                let controllers = f
                    .controllers
                    .iter()
                    .map(|c| FollowerChoice::from_name(c))
                    .collect::<Result<Vec<_>>>()
                    .map_err(|e| spec_error(path, format!("[follow] controllers: {e}")))?;
                let conditions = conditions(spec.environment.as_ref());
                for &(wind, current) in &conditions {
                    let mut o = options.clone();
                    o.environment = environment_from_compass(Some(wind), Some(current));
                    o.validate()
                        .map_err(|e| spec_error(path, format!("[environment] {e}")))?;
                }
                let mut sails = Vec::new();
                for vessel in 0..inputs.vessels.len() {
                    for &controller in &controllers {
                        for (condition, &(wind, current)) in conditions.iter().enumerate() {
                            for &traffic in &traffic {
                                sails.push(Sail {
                                    vessel,
                                    controller,
                                    condition,
                                    wind,
                                    current,
                                    traffic,
                                });
                            }
                        }
                    }
                }
                (Some(options), sails)
            }
        };
        let jobs = expand_jobs(&spec, &inputs, path, cancel)?;
        let models = inputs
            .vessels
            .iter()
            .map(|(_, v)| Model::new(v.clone()).map_err(|e| e.to_string()))
            .collect();
        let planners = (0..inputs.maps.len() * inputs.sets.len())
            .map(|_| OnceLock::new())
            .collect();
        let building = (0..inputs.maps.len() * inputs.sets.len())
            .map(|_| Mutex::new(()))
            .collect();
        Ok(Self {
            spec,
            inputs,
            jobs,
            sails,
            columns,
            planner_options,
            plan_options,
            follow_options,
            models,
            planners,
            building,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// The loaded inputs.
    pub fn inputs(&self) -> &SweepInputs {
        &self.inputs
    }

    /// The jobs (one plan each), in run-id order.
    pub fn jobs(&self) -> &[Job] {
        &self.jobs
    }

    /// How many jobs.
    pub fn job_count(&self) -> usize {
        self.jobs.len()
    }

    /// How many rows a complete table has.
    pub fn row_count(&self) -> usize {
        self.jobs.len() * self.sails.len().max(1)
    }

    /// The table's columns.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The id of job `job`: `map/primitives/case` (the case zero-padded, so that ids sort
    /// in the order of the jobs).
    pub fn job_id(&self, job: usize) -> String {
        let j = &self.jobs[job];
        format!(
            "{}/{}/{:05}",
            self.inputs.maps[j.map].0, self.inputs.sets[j.set].0, j.case
        )
    }

    /// The run ids of job `job`: its id, then for each sail `/vessel/controller/eNNN`.
    pub fn run_ids(&self, job: usize) -> Vec<String> {
        let id = self.job_id(job);
        if self.sails.is_empty() {
            return vec![id];
        }
        self.sails
            .iter()
            .map(|s| {
                format!(
                    "{id}/{}/{}/e{:03}{}",
                    self.inputs.vessels[s.vessel].0,
                    s.controller.name(),
                    s.condition,
                    s.traffic.id()
                )
            })
            .collect()
    }

    /// The input columns of a run (the first 16 of [`COLUMNS`]).
    fn input_values(&self, j: &Job, id: &str, sail: Option<&Sail>) -> Vec<Value> {
        let s = |v: &str| Value::Str(v.to_string());
        let f = |v: f64| Value::F64(Some(v));
        vec![
            s(id),
            s(&self.inputs.maps[j.map].0),
            s(&self.inputs.sets[j.set].0),
            Value::U64(Some(j.case as u64)),
            f(j.start.x_m),
            f(j.start.y_m),
            f(j.start.heading_rad.to_degrees()),
            f(j.goal.x_m),
            f(j.goal.y_m),
            f(j.goal.heading_rad.to_degrees()),
            s(sail.map_or("", |s| &self.inputs.vessels[s.vessel].0)),
            s(sail.map_or("", |s| s.controller.name())),
            Value::F64(sail.map(|s| s.wind.0)),
            Value::F64(sail.map(|s| s.wind.1)),
            Value::F64(sail.map(|s| s.current.0)),
            Value::F64(sail.map(|s| s.current.1)),
        ]
    }

    /// Every run's id and input columns.
    fn all_inputs(&self) -> std::collections::HashMap<String, Vec<Value>> {
        (0..self.jobs.len())
            .flat_map(|j| {
                let ids = self.run_ids(j);
                let sails: Vec<Option<&Sail>> = if self.sails.is_empty() {
                    vec![None]
                } else {
                    self.sails.iter().map(Some).collect()
                };
                ids.into_iter()
                    .zip(sails)
                    .map(move |(id, s)| {
                        let v = self.input_values(&self.jobs[j], &id, s);
                        (id, v)
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    fn planner(
        &self,
        job: &Job,
        cancel: Option<&Arc<AtomicBool>>,
    ) -> std::result::Result<&Planner, (ErrorKind, String)> {
        let (map, set) = (&self.inputs.maps[job.map].1, &self.inputs.sets[job.set].1);
        let slot = job.map * self.inputs.sets.len() + job.set;
        let cell = &self.planners[slot];
        if let Some(built) = cell.get() {
            return built.as_ref().map_err(Clone::clone);
        }
        let _building = self.building[slot]
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if let Some(built) = cell.get() {
            return built.as_ref().map_err(Clone::clone);
        }
        let flag = cancel.map(|c| &**c);
        let built = Planner::new_cancellable(map.clone(), set.clone(), &self.planner_options, flag)
            .map_err(|e| (e.kind(), e.to_string()));
        if let Err(e @ (ErrorKind::Cancelled, _)) = built {
            return Err(e);
        }
        cell.get_or_init(|| built).as_ref().map_err(Clone::clone)
    }

    /// Plans (and sails) job `job`: its full rows (every column of [`COLUMNS`]), or `None`
    /// if it was cancelled before it finished.
    pub fn run_job(&self, job: usize, cancel: Option<&Arc<AtomicBool>>) -> Option<Vec<Vec<Value>>> {
        let j = &self.jobs[job];
        let ids = self.run_ids(job);
        let mut plan_options = self.plan_options.clone();
        plan_options.cancel = cancel.cloned();
        let inputs = |id: &str, sail: Option<&Sail>| self.input_values(j, id, sail);
        let failed = |row: &mut Vec<Value>, stage: &str, kind: ErrorKind, message: &str| {
            row.push(Value::Str(stage.into()));
            row.push(Value::Str(kind_name(kind).into()));
            row.push(Value::Str(message.into()));
        };
        let mut failed_expansions = None;
        let planned = self.planner(j, cancel).and_then(|planner| {
            planner
                .plan(&j.start, &j.goal, &plan_options)
                .map(|p| (planner, p))
                .map_err(|e| {
                    failed_expansions = e.expansions();
                    (e.kind(), e.to_string())
                })
        });
        if matches!(&planned, Err((ErrorKind::Cancelled, _))) {
            return None;
        }
        let sails: Vec<Option<&Sail>> = if self.sails.is_empty() {
            vec![None]
        } else {
            self.sails.iter().map(Some).collect()
        };
        let mut cancelled_sail = false;
        let rows = sails
            .into_iter()
            .zip(&ids)
            .map(|(sail, id)| {
                let mut row = inputs(id, sail);
                let (planner, plan) = match &planned {
                    Err((kind, message)) => {
                        failed(&mut row, "plan", *kind, message);
                        row.push(Value::Bool(Some(false)));
                        row.extend(std::iter::repeat_n(Value::F64(None), 3));
                        row.push(Value::U64(failed_expansions));
                        row.push(Value::F64(None));
                        push_no_sail(&mut row, sail.is_some());
                        return row;
                    }
                    Ok(p) => p,
                };
                let mut tail = vec![
                    Value::Bool(Some(true)),
                    Value::F64(Some(plan.cost)),
                    Value::F64(Some(plan.duration_s)),
                    Value::F64(Some(plan.length_m)),
                    Value::U64(Some(plan.expansions)),
                    Value::F64(Some(plan.planning_time_s)),
                ];
                let Some(sail) = sail else {
                    row.extend(std::iter::repeat_n(Value::Str(String::new()), 3));
                    row.append(&mut tail);
                    push_no_sail(&mut row, false);
                    return row;
                };
                let sailed = self.sail(j, sail, planner, plan, &plan_options);
                if matches!(&sailed, Err((ErrorKind::Cancelled, _))) {
                    cancelled_sail = true;
                }
                match sailed {
                    Err((kind, message)) => {
                        failed(&mut row, "sail", kind, &message);
                        row.append(&mut tail);
                        push_no_sail(&mut row, true);
                    }
                    Ok(m) => {
                        row.extend(std::iter::repeat_n(Value::Str(String::new()), 3));
                        row.append(&mut tail);
                        row.extend([
                            Value::Bool(Some(true)),
                            Value::Str(verdict_name(m.verdict()).into()),
                            Value::Bool(Some(m.arrived)),
                            Value::F64(Some(m.cross_track_rms_m)),
                            Value::F64(Some(m.cross_track_max_m)),
                            Value::F64(Some(m.min_clearance_m)),
                            Value::U64(Some(m.collisions as u64)),
                            Value::F64(m.arrival_error),
                            Value::F64(Some(m.saturation_fraction)),
                        ]);
                    }
                }
                row
            })
            .collect();
        // a job whose sail was cancelled is not finished: its rows are not kept
        (!cancelled_sail).then_some(rows)
    }

    fn sail(
        &self,
        job: &Job,
        sail: &Sail,
        planner: &Planner,
        plan: &crate::PlannedPath,
        plan_options: &PlanOptions,
    ) -> std::result::Result<crate::follow::FollowMetrics, (ErrorKind, String)> {
        let model = self.models[sail.vessel]
            .as_ref()
            .map_err(|m| (ErrorKind::InvalidInput, m.clone()))?;
        let mut options = self.follow_options.clone().unwrap_or_default();
        options.cancel = plan_options.cancel.clone();
        options.follower = sail.controller.config(&self.inputs.vessels[sail.vessel].1);
        options.environment = environment_from_compass(Some(sail.wind), Some(sail.current));
        sail_planned(
            model,
            planner,
            &self.planner_options,
            plan_options,
            plan,
            job.goal,
            &self.inputs.maps[job.map].1,
            &options,
        )
        .map(|run| run.metrics)
        .map_err(|e| (e.kind(), e.to_string()))
    }

    /// Runs `jobs` (indices) in parallel: their full rows, in job order, skipping those
    /// cancelled before they finished.
    pub fn run_jobs(&self, jobs: &[usize], options: &RunOptions) -> Result<Vec<Vec<Value>>> {
        if let Some(&bad) = jobs.iter().find(|&&j| j >= self.jobs.len()) {
            return Err(Error::InvalidValue {
                field: crate::Field::SweepJob,
                value: bad.to_string(),
                reason: "no such job in this sweep",
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads)
            .build()
            .map_err(|e| Error::InvalidValue {
                field: crate::Field::Threads,
                value: options.threads.to_string(),
                reason: if e.to_string().is_empty() {
                    "cannot start threads"
                } else {
                    "cannot start that many threads"
                },
            })?;
        let done = AtomicUsize::new(0);
        let cancel = options.cancel.as_ref();
        let rows: Vec<Option<Vec<Vec<Value>>>> = pool.install(|| {
            jobs.par_iter()
                .map(|&j| {
                    if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                        return None;
                    }
                    let rows = self.run_job(j, cancel);
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(p) = &options.progress {
                        p(n, jobs.len());
                    }
                    rows
                })
                .collect()
        });
        Ok(rows.into_iter().flatten().flatten().collect())
    }

    /// Runs every job: the table.
    pub fn run(&self, options: &RunOptions) -> Result<SweepTable> {
        let all: Vec<usize> = (0..self.jobs.len()).collect();
        let rows = self.run_jobs(&all, options)?;
        Ok(self.table(rows))
    }

    /// A table of this sweep's columns from full rows, sorted by run id.
    pub fn table(&self, rows: Vec<Vec<Value>>) -> SweepTable {
        let mut table = SweepTable::new(self.columns.clone());
        table.extend_full(rows);
        table.sort();
        table
    }

    /// The jobs whose rows are not all in `table`.
    pub fn jobs_missing_from(&self, table: &SweepTable) -> Vec<usize> {
        let have: HashSet<&str> = table.run_ids().collect();
        (0..self.jobs.len())
            .filter(|&j| !self.run_ids(j).iter().all(|id| have.contains(id.as_str())))
            .collect()
    }
}

fn push_no_sail(row: &mut Vec<Value>, _asked: bool) {
    row.extend([
        Value::Bool(Some(false)),
        Value::Str(String::new()),
        Value::Bool(None),
        Value::F64(None),
        Value::F64(None),
        Value::F64(None),
        Value::U64(None),
        Value::F64(None),
        Value::F64(None),
    ]);
}

/// The name of an error kind in the table.
pub fn kind_name(kind: ErrorKind) -> &'static str {
    match kind {
        ErrorKind::InvalidInput => "invalid_input",
        ErrorKind::FileFormat => "file_format",
        ErrorKind::NoPath => "no_path",
        ErrorKind::BudgetExhausted => "budget_exhausted",
        ErrorKind::Cancelled => "cancelled",
        ErrorKind::Output => "output",
    }
}

fn verdict_name(v: crate::follow::Verdict) -> &'static str {
    use crate::follow::Verdict;
    match v {
        Verdict::Collided => "collided",
        Verdict::LeftMargin => "left_margin",
        Verdict::NotArrived => "not_arrived",
        Verdict::Sound => "sound",
    }
}
