//! An SBPL problem: an environment file (`.cfg`) and its motion primitives (`.mprim`), read
//! unchanged and set up to plan as SBPL's `EnvironmentNAVXYTHETALAT` would: its grid as the
//! map, its start and goal states, its cost rule (nominal speed and turn time from the
//! file) and its collision test ([`usv_lattice::format::sbpl_cells`]).
//!
//! A point robot is tested on its centre cells (by SBPL's rule below where
//! `cost_inscribed_thresh > obsthresh`, which lets an intermediate centre cell cost more
//! than the end cells may). A polygon footprint is tested as SBPL's
//! `GetActionCost` tests it ([`usv_lattice::search::SbplCollision`]): the centre cells price
//! the action and must be below `cost_inscribed_thresh`, and the footprint's cells over the
//! motion must be below `obsthresh` where the centre cells reach
//! `cost_possibly_circumscribed_thresh` (elsewhere SBPL trusts the map's inflation, and so
//! does this). Start and goal are tested on their cells, as SBPL does (its footprint test
//! of them only warns). The map keeps every value below `max(obsthresh,
//! cost_inscribed_thresh)` for the polygon test; a value there above 252, which usv's cost
//! layer cannot hold, is refused ([`FormatError::Unsupported`]).

use std::f64::consts::TAU;
use std::path::Path;

use usv_lattice::cancel::Cancel;
use usv_lattice::format::{
    self, FormatError, ImportOptions, SbplCell, SbplEnvironment, SbplFootprint,
};
use usv_lattice::lattice::spec::FootprintSpec;
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::PrimitiveSet;

use crate::error::Result;
use crate::files::primitives::import_options;
use crate::options::PlannerOptions;
use crate::pose::MapPose;

/// SBPL's tolerance between the `.mprim` resolution and the cell size (`ERR_EPS`).
pub const RESOLUTION_EPS_M: f64 = 1e-4;

/// The phase named when reading an SBPL problem is cancelled.
const READING_THE_SBPL_PROBLEM: &str = "reading the SBPL problem";

/// A cancelled reading as [`crate::Error::Cancelled`], any other error as it is.
fn cancelled(e: FormatError) -> crate::Error {
    if e.is_cancelled() {
        crate::Error::Cancelled {
            during: READING_THE_SBPL_PROBLEM,
        }
    } else {
        e.into()
    }
}

fn poll(cancel: Cancel<'_>) -> Result<()> {
    cancel.check().map_err(|_| crate::Error::Cancelled {
        during: READING_THE_SBPL_PROBLEM,
    })
}

/// An SBPL environment and primitive set, ready to plan on.
#[derive(Debug, Clone)]
pub struct SbplProblem {
    /// The environment as read.
    pub env: SbplEnvironment,
    /// Its grid as a cost map.
    pub map: OccupancyMap,
    /// The primitives, with SBPL's collision cells as swaths and the file's nominal speed.
    pub set: PrimitiveSet,
    /// The start state's cell centre and heading (map frame).
    pub start: MapPose,
    /// The goal state's cell centre and heading.
    pub goal: MapPose,
    /// SBPL's cost rule with the file's turn time.
    pub planner_options: PlannerOptions,
}

impl SbplProblem {
    /// Reads `cfg` and `mprim` and sets them up (see the module doc). Plan with a goal
    /// tolerance of 0 (SBPL's goal is one state).
    ///
    /// ```
    /// use usv_engine::files::SbplProblem;
    /// use usv_engine::lattice::format::SbplFootprint;
    /// let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../usv-lattice/tests/data/");
    /// let p = SbplProblem::load(format!("{data}sbpl_env1.cfg").as_ref(),
    ///     format!("{data}sbpl_pr2.mprim").as_ref(), SbplFootprint::Point).unwrap();
    /// assert_eq!(p.planner_options.sbpl_time_to_turn_45_deg_s, Some(p.env.time_to_turn_45_deg_s));
    /// ```
    pub fn load(cfg: &Path, mprim: &Path, footprint: SbplFootprint) -> Result<Self> {
        Self::load_with(cfg, mprim, footprint, None)
    }

    /// As [`Self::load`], refusing (with [`crate::Error::OverMemoryLimit`]) a grid whose map
    /// would be over `max_memory_mib` before the map is made, and a primitive set over it.
    pub fn load_with(
        cfg: &Path,
        mprim: &Path,
        footprint: SbplFootprint,
        max_memory_mib: Option<u64>,
    ) -> Result<Self> {
        Self::load_cancellable(cfg, mprim, footprint, max_memory_mib, Cancel::NEVER)
    }

    /// As [`Self::load_with`], stopping with [`crate::Error::Cancelled`] (`reading the SBPL
    /// problem`) once `cancel` is raised (by another thread: Ctrl-C; [`Cancel::new`] of a
    /// flag): polled per MiB of the `.cfg` read, per line of its grid and per row of each
    /// pass over the cells.
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_engine::files::SbplProblem;
    /// use usv_engine::lattice::cancel::Cancel;
    /// use usv_engine::lattice::format::SbplFootprint;
    /// let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../usv-lattice/tests/data/");
    /// let raised = AtomicBool::new(true);
    /// let e = SbplProblem::load_cancellable(format!("{data}sbpl_env1.cfg").as_ref(),
    ///     format!("{data}sbpl_pr2.mprim").as_ref(), SbplFootprint::Point, None,
    ///     Cancel::new(Some(&raised))).unwrap_err();
    /// assert_eq!(e.kind(), usv_engine::ErrorKind::Cancelled);
    /// ```
    pub fn load_cancellable(
        cfg: &Path,
        mprim: &Path,
        footprint: SbplFootprint,
        max_memory_mib: Option<u64>,
        cancel: Cancel<'_>,
    ) -> Result<Self> {
        let env = format::read_sbpl_env_file_cancellable(cfg, cancel).map_err(cancelled)?;
        crate::memory_limit::check_map_size(
            cfg,
            u64::from(env.width),
            u64::from(env.height),
            max_memory_mib,
        )?;
        let file = format::read_mprim_file_cancellable(mprim, cancel).map_err(cancelled)?;
        let problem =
            Self::new_cancellable(env, &file, footprint, cancel).map_err(|e| match e {
                crate::Error::Format(f) => crate::Error::Format(FormatError::InFile {
                    path: format!("{} with {}", cfg.display(), mprim.display()),
                    source: Box::new(f),
                }),
                other => other,
            })?;
        crate::memory_limit::check_primitive_set(mprim, &problem.set, max_memory_mib)?;
        Ok(problem)
    }

    /// Sets up an environment and a parsed `.mprim` (see [`Self::load`]).
    pub fn new(
        env: SbplEnvironment,
        mprim: &format::MprimSet,
        footprint: SbplFootprint,
    ) -> Result<Self> {
        Self::new_cancellable(env, mprim, footprint, Cancel::NEVER)
    }

    /// As [`Self::new`], cancellable as [`Self::load_cancellable`] is.
    pub fn new_cancellable(
        env: SbplEnvironment,
        mprim: &format::MprimSet,
        footprint: SbplFootprint,
        cancel: Cancel<'_>,
    ) -> Result<Self> {
        let unsupported = |message: String| FormatError::Unsupported {
            format: "SBPL .cfg",
            message,
        };
        if (mprim.resolution_m - env.cellsize_m).abs() > RESOLUTION_EPS_M {
            return Err(unsupported(format!(
                "the primitives' resolution {} m is not the cell size {} m",
                mprim.resolution_m, env.cellsize_m
            ))
            .into());
        }
        if mprim.number_of_angles != env.num_theta_dirs {
            return Err(unsupported(format!(
                "the primitives have {} angles, the environment {} (NumThetaDirs)",
                mprim.number_of_angles, env.num_theta_dirs
            ))
            .into());
        }
        if let SbplFootprint::Polygon(vertices) = &footprint
            && (vertices.len() < 3 || vertices.iter().flatten().any(|v| !v.is_finite()))
        {
            return Err(unsupported(format!(
                "a footprint polygon needs at least 3 finite vertices (none for a point robot), \
                 got {vertices:?}"
            ))
            .into());
        }
        let mut options: ImportOptions = import_options(None);
        options.name = "sbpl".into();
        options.nominal_speed_m_s = env.nominal_speed_m_s;
        if env.time_to_turn_45_deg_s > 0.0 {
            options.turn_rate_rad_s = std::f64::consts::FRAC_PI_4 / env.time_to_turn_45_deg_s;
        }
        if let SbplFootprint::Polygon(vertices) = &footprint {
            options.footprint = FootprintSpec {
                polygon_m: vertices.clone(),
                margin_m: 0.0,
            };
        }
        let mut set = format::mprim_to_primitive_set(mprim, &options)?;
        let sbpl_rule = format::apply_sbpl_rule(&mut set, mprim, &footprint, &env)?;
        poll(cancel)?;
        let map = env
            .cost_map_cancellable(sbpl_rule, cancel)
            .map_err(cancelled)?;
        let pose = |c: SbplCell| MapPose {
            x_m: (f64::from(c.x) + 0.5) * env.cellsize_m,
            y_m: (f64::from(c.y) + 0.5) * env.cellsize_m,
            heading_rad: c.theta as f64 * TAU / env.num_theta_dirs as f64,
            speed_m_s: 0.0,
        };
        let (start, goal) = (pose(env.start_cell()), pose(env.goal_cell()));
        let planner_options = PlannerOptions {
            sbpl_time_to_turn_45_deg_s: Some(env.time_to_turn_45_deg_s),
            ..PlannerOptions::default()
        };
        Ok(Self {
            env,
            map,
            set,
            start,
            goal,
            planner_options,
        })
    }
}
