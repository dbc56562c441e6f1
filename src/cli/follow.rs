//! `usv follow`: sail a plan file with the vessel's model under a path follower, in wind and
//! current, and write what was sailed; and the follow flags `usv plan --follow` shares.

use std::path::PathBuf;

use clap::Args;

use usv_engine::dynamics::Model;
use usv_engine::files::{load_map_cancellable, load_plan, read_file_cancellable};
use usv_engine::follow::{
    self, FollowOptions, FollowRun, FollowerChoice, ReplanOptions, Verdict,
    environment_from_compass,
};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::output::{FollowOutputs, write_follow_outputs};
use usv_engine::vessel::load_vessel;
use usv_engine::{PlanOptions, Planner, PlannerOptions};

use super::{CliError, exit};

/// How to sail: the vessel, the follower, the weather, replanning.
#[derive(Args, Debug, Clone, Default)]
pub struct SailArgs {
    /// The vessel: a preset (gunnerus, gunnerus-2019) or a vessel TOML file.
    #[arg(long)]
    pub vessel: Option<String>,
    /// The path follower: alos (default), ilos, alos-current, trolley-pid, trolley-pid-thesis.
    #[arg(long)]
    pub controller: Option<String>,
    /// Wind: SPEED_M_S,FROM_DEG (compass degrees, clockwise from the map's north, where it
    /// blows from).
    #[arg(long, allow_hyphen_values = true)]
    pub wind: Option<String>,
    /// Current: SPEED_M_S,TO_DEG (compass degrees, where it flows to).
    #[arg(long, allow_hyphen_values = true)]
    pub current: Option<String>,
    /// Replan from the vessel's state when its cross-track error passes this (metres).
    #[arg(long, allow_hyphen_values = true)]
    pub replan_cross_track: Option<f64>,
    /// Replan every this many seconds from the vessel's state (among traffic the targets'
    /// predictions are renewed from their state then; default there 5 s).
    #[arg(long, allow_hyphen_values = true)]
    pub replan_period: Option<f64>,
    /// The simulation and control step (seconds, 0.0001 to 1; default 0.01).
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Record a sample every this many seconds (default 0.1).
    #[arg(long, allow_hyphen_values = true)]
    pub record_interval: Option<f64>,
}

impl SailArgs {
    /// Whether any flag was given (`usv plan` refuses them without `--follow`).
    pub fn any(&self) -> bool {
        self.vessel.is_some()
            || self.controller.is_some()
            || self.wind.is_some()
            || self.current.is_some()
            || self.replan_cross_track.is_some()
            || self.replan_period.is_some()
            || self.dt.is_some()
            || self.record_interval.is_some()
    }
}

#[derive(Args, Debug, Clone)]
pub struct FollowArgs {
    /// The map: a ROS map_server YAML, or a PNG/PGM with --resolution.
    #[arg(long)]
    pub map: PathBuf,
    /// Cell size of a plain image map (metres); its origin is (0, 0).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// The plan to sail: the JSON `usv plan --json` writes.
    #[arg(long)]
    pub path: PathBuf,
    /// The primitive set the plan was made with: its footprint is the hull and margin, and
    /// it replans (default: the bundled gunnerus set).
    #[arg(long)]
    pub primitives: Option<PathBuf>,
    /// The planner's extra margin (metres): the corridor is the footprint's margin plus it.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub safety_margin: f64,
    #[command(flatten)]
    pub sail: SailArgs,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub csv: Option<PathBuf>,
    #[arg(long)]
    pub svg: Option<PathBuf>,
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// Replace output files that exist.
    #[arg(long)]
    pub force: bool,
}

/// Parses `SPEED,DEG` of `--{what}`.
fn parse_speed_direction(text: &str, what: &str, dir: &str) -> Result<(f64, f64), CliError> {
    let expected = || format!("expected SPEED_M_S,{dir}");
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| CliError::bad_input(format!("--{what} {text:?}: {e} ({})", expected())))?;
    match values[..] {
        [speed, deg] => Ok((speed, deg)),
        _ => Err(CliError::bad_input(format!(
            "--{what} {text:?}: {}",
            expected()
        ))),
    }
}

/// The model and the run's options from the flags, every value checked (before any slow
/// loading).
pub fn sail_setup(sail: &SailArgs) -> Result<(Model, FollowOptions), CliError> {
    let wind = sail
        .wind
        .as_deref()
        .map(|w| parse_speed_direction(w, "wind", "FROM_DEG"))
        .transpose()?;
    let current = sail
        .current
        .as_deref()
        .map(|c| parse_speed_direction(c, "current", "TO_DEG"))
        .transpose()?;
    let choice = sail
        .controller
        .as_deref()
        .map(FollowerChoice::from_name)
        .transpose()?
        .unwrap_or_default();
    let vessel = load_vessel(sail.vessel.as_deref())?;
    let defaults = FollowOptions::default();
    let options = FollowOptions {
        dt_s: sail.dt.unwrap_or(defaults.dt_s),
        record_interval_s: sail.record_interval.unwrap_or(defaults.record_interval_s),
        follower: choice.config(&vessel),
        environment: environment_from_compass(wind, current),
        replan: (sail.replan_cross_track.is_some() || sail.replan_period.is_some()).then(|| {
            ReplanOptions {
                cross_track_threshold_m: sail.replan_cross_track,
                period_s: sail.replan_period,
                ..ReplanOptions::default()
            }
        }),
        ..defaults
    };
    options.validate()?;
    let model = Model::new(vessel).map_err(usv_engine::Error::from)?;
    Ok((model, options))
}

/// The exit code of a run, and a line about it on stdout.
pub fn report(run: &FollowRun) -> u8 {
    let m = &run.metrics;
    let verdict = m.verdict();
    let words = match verdict {
        Verdict::Sound => "arrived",
        Verdict::Collided => "COLLIDED",
        Verdict::LeftMargin => "left the margin",
        Verdict::NotArrived => "did not arrive",
    };
    println!(
        "sailed: {words} after {:.1} s (planned {:.1} s), cross-track rms {:.2} m, max {:.2} m \
         (margin {:.2} m), min clearance {:.2} m, {} contact(s), {} replan(s)",
        m.simulated_s,
        m.planned_arrival_s,
        m.cross_track_rms_m,
        m.cross_track_max_m,
        m.margin_m,
        m.min_clearance_m,
        m.collisions,
        m.replans
    );
    if verdict == Verdict::Sound {
        exit::OK
    } else {
        exit::UNSOUND_RUN
    }
}

/// Writes a run's outputs and reports it.
pub fn write_and_report(
    run: &FollowRun,
    map: &OccupancyMap,
    outputs: FollowOutputs<'_>,
) -> Result<u8, CliError> {
    write_follow_outputs(run, map, outputs)?;
    Ok(report(run))
}

pub fn run(args: &FollowArgs) -> Result<u8, CliError> {
    let outputs = FollowOutputs {
        json: args.json.as_deref(),
        csv: args.csv.as_deref(),
        svg: args.svg.as_deref(),
        mcap: args.mcap.as_deref(),
    };
    outputs.refuse_existing(args.force)?;
    let (model, mut options) = sail_setup(&args.sail)?;
    let planner_options = PlannerOptions {
        safety_margin_m: args.safety_margin,
        ..PlannerOptions::default()
    };
    planner_options.validate()?;
    // Ctrl-C from here on ends with the cancelled exit code (see `usv plan`).
    let cancel = super::plan::ctrl_c_flag();
    options.cancel = Some(cancel.clone());
    let (report, plan) = load_plan(&args.path)?;
    let map = load_map_cancellable(&args.map, args.resolution, None, Some(&cancel))?;
    let set = match &args.primitives {
        Some(p) => read_file_cancellable(p, None, Some(&cancel))?,
        None => usv_engine::bundled::gunnerus_primitives()?,
    };
    let run = if options.replan.is_some() {
        // replanning needs the planner: the map and the set the plan was made with
        let planner = Planner::new_cancellable(map.clone(), set, &planner_options, Some(&cancel))?;
        follow::sail_planned(
            &model,
            &planner,
            &planner_options,
            &PlanOptions {
                cancel: Some(cancel.clone()),
                ..PlanOptions::default()
            },
            &plan,
            report.goal,
            &map,
            &options,
        )?
    } else {
        let footprint = &set.spec.footprint;
        options.margin_m = footprint.margin_m + planner_options.safety_margin_m;
        follow::sail(&model, &plan.poses, &map, &footprint.polygon_m, &options)?
    };
    write_and_report(&run, &map, outputs)
}
