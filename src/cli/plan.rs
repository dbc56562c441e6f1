//! `usv plan`: plan on a map with a primitive set and write the path.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use clap::Args;

use usv_engine::cost::{cell_cost_shape, nav2_options};
use usv_engine::dynamics::Model;
use usv_engine::encounters::{AmongTraffic, Case, SuiteOptions, sail_among};
use usv_engine::files::{SbplProblem, load_map_cancellable, read_file_cancellable};
use usv_engine::follow;
use usv_engine::follow::FollowOptions;
use usv_engine::lattice::cancel::Cancel;
use usv_engine::lattice::format::SbplFootprint;
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::lattice::primitive::PrimitiveSet;
use usv_engine::lattice::search::CellCostRule;
use usv_engine::memory_limit::check_primitive_set;
use usv_engine::output::write_follow_outputs_among;
use usv_engine::output::{
    FollowOutputs, PlanOutputs, PlanReport, TrafficLayer, write_plan_outputs,
    write_plan_outputs_among,
};
use usv_engine::planner::TrafficPath;
use usv_engine::traffic::{Traffic, check_plan_options};
use usv_engine::{MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions};

use super::end_pose::EndPose;
use super::follow::{SailArgs, report, sail_setup, write_and_report};
use super::{CliError, exit};

#[derive(Args, Debug, Clone)]
pub struct PlanArgs {
    /// The map: a ROS map_server YAML, or a PNG/PGM with --resolution.
    #[arg(long, required_unless_present = "sbpl_env")]
    pub map: Option<PathBuf>,
    /// An SBPL environment (.cfg) instead of --map, --start and --goal: its grid, start,
    /// goal, nominal speed and turn time, planned as SBPL plans it with the --primitives
    /// .mprim (SBPL's cost rule and collision cells, goal tolerance 0).
    #[arg(long, conflicts_with_all = ["map", "start", "goal", "sbpl_cost", "resolution", "follow"])]
    pub sbpl_env: Option<PathBuf>,
    /// With --sbpl-env: the robot's footprint polygon X,Y;X,Y;... (metres, x ahead, y to
    /// port), as SBPL's perimeter; without it the robot is a point.
    #[arg(long, requires = "sbpl_env", allow_hyphen_values = true)]
    pub footprint: Option<String>,
    /// Cell size of a plain image map (metres); its origin is (0, 0).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// The primitive set (.usvp, or .mprim / Nav2 .json).
    #[arg(long)]
    pub primitives: PathBuf,
    /// Start pose: X,Y,HEADING_DEG[,SPEED] (map frame, metres, degrees from east).
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present_any = ["sbpl_env", "start_geo"]
    )]
    pub start: Option<String>,
    /// Goal pose: X,Y,HEADING_DEG[,SPEED].
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present_any = ["sbpl_env", "goal_geo"]
    )]
    pub goal: Option<String>,
    /// Start on the Earth, for a map with a CRS (its YAML's `crs` key):
    /// LAT,LON,COURSE_DEG[,SPEED] (degrees, WGS 84; the course clockwise from true north).
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["start", "sbpl_env"])]
    pub start_geo: Option<String>,
    /// Goal on the Earth: LAT,LON,COURSE_DEG[,SPEED].
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["goal", "sbpl_env"])]
    pub goal_geo: Option<String>,
    /// Heuristic inflation ε ≥ 1 (1: optimal on the lattice).
    #[arg(long, default_value_t = 1.0)]
    pub epsilon: f64,
    /// Anytime search: improve from --epsilon towards 1 until the time limit.
    #[arg(long)]
    pub anytime: bool,
    /// Time budget in seconds.
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Expansion budget.
    #[arg(long)]
    pub max_expansions: Option<u64>,
    /// Stored-state budget (≥ 1): the search stops before storing more states, which
    /// bounds its memory (50-70 bytes a state).
    #[arg(long)]
    pub max_states: Option<u64>,
    /// Memory budget (MiB, ≥ 1): the search stops before it could hold more (states, index,
    /// OPEN and the 2D heuristic), and a map or primitive set larger decoded is refused.
    #[arg(long)]
    pub max_memory_mib: Option<u64>,
    /// Goal position tolerance (metres; default: half a lattice cell diagonal).
    #[arg(long)]
    pub goal_tolerance: Option<f64>,
    /// Goal heading tolerance (degrees).
    #[arg(long, default_value_t = 0.0)]
    pub goal_heading_tolerance: f64,
    /// Price edges with SBPL's cost rule, turning 45° on the spot in this many seconds
    /// (SBPL's timetoturn45degsinplace), as SBPL would plan with an .mprim set.
    #[arg(long)]
    pub sbpl_cost: Option<f64>,
    /// Price edges with Nav2's Smac lattice rule (NodeLattice::getTraversalCost) for an
    /// (x, y, θ) set such as a Nav2 lattice .json: length in cells × (1 − retrospective
    /// penalty + cost_penalty · c/252) × the turn penalties, cost_penalty being --cost-weight
    /// (2.0, Nav2's default) and --cost-shape quadratic Nav2's quadratic form. The plan is
    /// the optimum of Nav2's cost (the incoming turn direction is part of the search state).
    #[arg(long, conflicts_with_all = ["sbpl_cost", "sbpl_env"])]
    pub nav2_cost: bool,
    /// With --nav2-cost: factor of a turning move (≥ 1; Nav2's default 1.05).
    #[arg(long)]
    pub non_straight_penalty: Option<f64>,
    /// With --nav2-cost: added to the non-straight penalty when a turn goes the other way
    /// from the move before it (≥ 0; default 0.05).
    #[arg(long)]
    pub change_penalty: Option<f64>,
    /// With --nav2-cost: factor of a move backwards (≥ 1; default 2.0).
    #[arg(long)]
    pub reverse_penalty: Option<f64>,
    /// With --nav2-cost: cost of a turn on the spot, in cells of travel (≥ 0; default 5.0).
    #[arg(long)]
    pub rotation_penalty: Option<f64>,
    /// With --nav2-cost: 1 − the reward per cell travelled (0 to < 1; default 0.015).
    #[arg(long)]
    pub retrospective_penalty: Option<f64>,
    /// Extra inflation of the obstacles (metres), on top of the footprint's margin.
    #[arg(long, default_value_t = 0.0)]
    pub safety_margin: f64,
    /// On a graded map, the weight w of cell costs: an edge over cells costing at most c
    /// (0..252) takes 1 + w·c/252 times its time (Nav2's cost_penalty). SBPL's rule
    /// (--sbpl-cost) multiplies by c + 1 instead.
    #[arg(long, default_value_t = 2.0)]
    pub cost_weight: f64,
    /// How the multiplier grows with the cell cost: linear (1 + w·c/252) or quadratic
    /// (1 + w·(c/252)²).
    #[arg(long, default_value = "linear")]
    pub cost_shape: String,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub csv: Option<PathBuf>,
    #[arg(long)]
    pub svg: Option<PathBuf>,
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// Then sail the path found with the vessel's model (see `usv follow`); the run's
    /// outputs are --follow-json, --follow-csv, --follow-svg, --follow-mcap.
    #[arg(long)]
    pub follow: bool,
    #[command(flatten)]
    pub sail: SailArgs,
    #[arg(long)]
    pub follow_json: Option<PathBuf>,
    #[arg(long)]
    pub follow_csv: Option<PathBuf>,
    #[arg(long)]
    pub follow_svg: Option<PathBuf>,
    #[arg(long)]
    pub follow_mcap: Option<PathBuf>,
    /// Other vessels (a traffic JSON, docs/traffic-format.md): plan among them in space
    /// and time (safe intervals, COLREGs costs); the JSON gains the targets' encounters,
    /// separations and the time waited, the SVG and MCAP draw them. With --follow the plan
    /// is sailed among the targets as the file moves them, replanning every
    /// --replan-period (5 s) from the vessel's and the targets' state then.
    #[arg(long, conflicts_with = "sbpl_env")]
    pub traffic: Option<PathBuf>,
    /// The traffic file's clock at the start (s): the targets are where the file puts them
    /// at this time.
    #[arg(
        long,
        requires = "traffic",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub traffic_start_time: f64,
    /// Replace output files that exist.
    #[arg(long)]
    pub force: bool,
}

/// Parses a polygon `X,Y;X,Y;...` (metres).
fn parse_polygon(text: &str) -> Result<Vec<[f64; 2]>, CliError> {
    text.split(';')
        .map(|vertex| {
            let v: Vec<f64> = vertex
                .split(',')
                .map(|n| n.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| {
                    CliError::bad_input(format!("--footprint {text:?}: {e} (expected X,Y;X,Y;...)"))
                })?;
            match v[..] {
                [x, y] if x.is_finite() && y.is_finite() => Ok([x, y]),
                _ => Err(CliError::bad_input(format!(
                    "--footprint {text:?}: vertex {vertex:?} is not two finite numbers X,Y"
                ))),
            }
        })
        .collect()
}

pub fn run(args: &PlanArgs) -> Result<u8, CliError> {
    let outputs = PlanOutputs {
        json: args.json.as_deref(),
        csv: args.csv.as_deref(),
        svg: args.svg.as_deref(),
        mcap: args.mcap.as_deref(),
    };
    outputs.refuse_existing(args.force)?;
    let follow_outputs = FollowOutputs {
        json: args.follow_json.as_deref(),
        csv: args.follow_csv.as_deref(),
        svg: args.follow_svg.as_deref(),
        mcap: args.follow_mcap.as_deref(),
    };
    if !args.follow && (args.sail.any() || follow_outputs.paths().next().is_some()) {
        return Err(CliError::bad_input(
            "the follow flags (--vessel, --controller, --wind, --current, --replan-cross-track, \
             --follow-*) need --follow",
        ));
    }
    follow_outputs.refuse_existing(args.force)?;
    let sail = if args.follow {
        Some(sail_setup(&args.sail)?)
    } else {
        None
    };
    let planner_options = PlannerOptions {
        safety_margin_m: args.safety_margin,
        sbpl_time_to_turn_45_deg_s: args.sbpl_cost,
        cell_cost: CellCostRule {
            weight: args.cost_weight,
            shape: cell_cost_shape(&args.cost_shape)?,
        },
        nav2: nav2_options(
            args.nav2_cost,
            [
                args.non_straight_penalty,
                args.change_penalty,
                args.reverse_penalty,
                args.rotation_penalty,
                args.retrospective_penalty,
            ],
        )?,
    };
    let mut options = PlanOptions {
        epsilon: args.epsilon,
        anytime: args.anytime,
        time_limit_s: args.time_limit,
        max_expansions: args.max_expansions,
        max_states: args.max_states,
        max_memory_mib: args.max_memory_mib,
        goal_tolerance_m: args.goal_tolerance,
        goal_heading_tolerance_rad: args.goal_heading_tolerance.to_radians(),
        cancel: None,
    };
    // Every value is checked before the (slow) loading of the map and the set.
    planner_options.validate()?;
    options.validate()?;
    // Ctrl-C from here on ends with the cancelled exit code: the map, the set, the
    // planner, the search and the sail stop at their next poll, and no output is written
    // after a cancel before the search.
    let cancel = ctrl_c_flag();
    options.cancel = Some(cancel.clone());
    let traffic = match &args.traffic {
        Some(path) => {
            check_plan_options(&options)?;
            Some(Traffic::load(path)?)
        }
        None => None,
    };
    if let Some(cfg) = &args.sbpl_env {
        let footprint = match &args.footprint {
            None => SbplFootprint::Point,
            Some(text) => SbplFootprint::Polygon(parse_polygon(text)?),
        };
        let problem = SbplProblem::load_cancellable(
            cfg,
            &args.primitives,
            footprint,
            args.max_memory_mib,
            Cancel::new(Some(&cancel)),
        )?;
        options.goal_tolerance_m = Some(args.goal_tolerance.unwrap_or(0.0));
        options.validate()?;
        let poses = (problem.start, problem.goal);
        return plan_and_write(
            problem.map,
            problem.set,
            &problem.planner_options,
            poses,
            options,
            outputs,
        );
    }
    // Present unless --sbpl-env is (clap checks).
    let Some(map_path) = &args.map else {
        return Err(CliError::bad_input("--map is needed without --sbpl-env"));
    };
    let start = EndPose::parse(&args.start, &args.start_geo, "start", 3)?;
    let goal = EndPose::parse(&args.goal, &args.goal_geo, "goal", 3)?;
    let map = load_map_cancellable(
        map_path,
        args.resolution,
        args.max_memory_mib,
        Some(&cancel),
    )?;
    let start = start.on(&map)?;
    let goal = goal.on(&map)?;
    let set = read_file_cancellable(&args.primitives, None, Some(&cancel))?;
    check_primitive_set(&args.primitives, &set, args.max_memory_mib)?;
    if let Some(traffic) = traffic {
        let among = Among {
            traffic: &traffic,
            start_time_s: args.traffic_start_time,
        };
        // the run is measured on the map as given, not the planner's inflated one
        let plain_map = sail.is_some().then(|| map.clone());
        let (planner, path) = plan_among_and_write(
            map,
            set,
            &planner_options,
            (start, goal),
            options.clone(),
            &among,
            outputs,
        )?;
        let (Some((model, mut follow)), Some(plain_map)) = (sail, plain_map) else {
            return Ok(exit::OK);
        };
        follow.cancel = Some(cancel);
        let sail_among = SailAmong {
            model: &model,
            follow,
            plan_options: options,
            planner_options,
            map_path: map_path.clone(),
        };
        return sail_among.run(
            &planner,
            (start, goal),
            &path,
            &among,
            &plain_map,
            follow_outputs,
        );
    }
    let Some((model, mut follow_options)) = sail else {
        return plan_and_write(map, set, &planner_options, (start, goal), options, outputs);
    };
    // the run is measured on the map as given, not the planner's inflated one
    let plain_map = map.clone();
    let (planner, path) = plan_write(
        map,
        set,
        &planner_options,
        (start, goal),
        options.clone(),
        outputs,
    )?;
    follow_options.cancel = Some(cancel);
    let run = follow::sail_planned(
        &model,
        &planner,
        &planner_options,
        &options,
        &path,
        goal,
        &plain_map,
        &follow_options,
    )?;
    write_and_report(&run, &plain_map, follow_outputs)
}

/// Plans on `map` with `set` (Ctrl-C cancels the search), writes the outputs (a failed plan
/// too: its report says why) and prints a line about the path.
pub fn plan_and_write(
    map: OccupancyMap,
    set: PrimitiveSet,
    planner_options: &PlannerOptions,
    (start, goal): (MapPose, MapPose),
    options: PlanOptions,
    outputs: PlanOutputs<'_>,
) -> Result<u8, CliError> {
    plan_write(map, set, planner_options, (start, goal), options, outputs)?;
    Ok(exit::OK)
}

/// The traffic of a plan among targets.
struct Among<'a> {
    traffic: &'a Traffic,
    start_time_s: f64,
}

/// Plans among `among`'s targets (Ctrl-C cancels), writes the outputs with the targets (a
/// failed plan too) and prints a line about the path and each target.
fn plan_among_and_write(
    map: OccupancyMap,
    set: PrimitiveSet,
    planner_options: &PlannerOptions,
    (start, goal): (MapPose, MapPose),
    mut options: PlanOptions,
    among: &Among<'_>,
    outputs: PlanOutputs<'_>,
) -> Result<(Planner, PlannedPath), CliError> {
    let footprint = set.spec.footprint.clone();
    let cancel = options.cancel.get_or_insert_with(ctrl_c_flag).clone();
    let planner = Planner::new_cancellable(map, set, planner_options, Some(&cancel))?;
    let result =
        planner.plan_in_traffic(&start, &goal, among.traffic, among.start_time_s, &options);
    let report = PlanReport::in_traffic(&result, start, goal, &among.traffic.options);
    let layer = TrafficLayer::planned(among.traffic, among.start_time_s);
    write_plan_outputs_among(&report, planner.map(), &footprint, Some(&layer), outputs)?;
    let found = result?;
    print_found_among(&found);
    Ok((planner, found.path))
}

/// A line about a path found among targets, and one per target.
fn print_found_among(found: &TrafficPath) {
    let path = &found.path;
    println!(
        "path found among {} targets: {:.1} s ({:.1} s waiting), {:.1} m, cost {:.3}, {} expansions in {:.3} s",
        found.traffic.targets.len(),
        path.duration_s,
        found.traffic.waited_s,
        path.length_m,
        path.cost,
        path.expansions,
        path.planning_time_s,
    );
    if let Some(b) = found.traffic.braking_s {
        println!("  the search found no path: the plan brakes straight ahead for {b:.1} s first");
    }
    for t in &found.traffic.targets {
        println!(
            "  {}: {}, closest {:.1} m at {:.1} s",
            t.id, t.encounter, t.min_separation_m, t.min_separation_t_s
        );
    }
}

/// How `usv plan --traffic --follow` sails the path found among the targets.
struct SailAmong<'a> {
    model: &'a Model,
    follow: FollowOptions,
    plan_options: PlanOptions,
    planner_options: PlannerOptions,
    map_path: PathBuf,
}

impl SailAmong<'_> {
    /// Sails `path` among `among`'s targets as the file moves them (replanning among their
    /// renewed predictions), writes the run's outputs with the targets, reports the run and
    /// each target, and gives the exit code (unsound on contact with the map or a target).
    fn run(
        self,
        planner: &Planner,
        (start, goal): (MapPose, MapPose),
        path: &PlannedPath,
        among: &Among<'_>,
        map: &OccupancyMap,
        outputs: FollowOutputs<'_>,
    ) -> Result<u8, CliError> {
        let case = Case {
            name: "plan".into(),
            map_path: self.map_path,
            start,
            goal,
            truth: among.traffic.from_clock(among.start_time_s)?,
        };
        let case_planner = AmongTraffic {
            options: self.plan_options.clone(),
        };
        let suite = SuiteOptions {
            closed_loop: true,
            replan_period_s: self
                .follow
                .replan
                .as_ref()
                .and_then(|r| r.period_s)
                .unwrap_or(SuiteOptions::default().replan_period_s),
            follow: self.follow,
            plan_options: self.plan_options,
            planner_options: self.planner_options,
            ..SuiteOptions::default()
        };
        suite.validate()?;
        let sailed = sail_among(&case, planner, &case_planner, self.model, map, &suite, path)?;
        let layer = sailed.traffic_layer(&case);
        write_follow_outputs_among(&sailed.run, map, Some(&layer), outputs)?;
        let code = report(&sailed.run);
        for t in &sailed.result.metrics.targets {
            println!(
                "  {}: closest {:.1} m at {:.1} s, hulls {}",
                t.id,
                t.geometry.cpa_m,
                t.geometry.t_cpa_s,
                match t.geometry.contact_s {
                    Some(at) => format!("TOUCHED at {at:.1} s"),
                    None => format!(
                        "{:.1} m apart at the closest",
                        t.geometry.min_hull_distance_m
                    ),
                }
            );
        }
        Ok(if sailed.result.collisions > 0 {
            exit::UNSOUND_RUN
        } else {
            code
        })
    }
}

/// The flag Ctrl-C raises; its handler is installed on the first call (once a process).
pub(crate) fn ctrl_c_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = cancel.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
        cancel
    })
    .clone()
}

/// [`plan_and_write`], giving back the planner and the path.
fn plan_write(
    map: OccupancyMap,
    set: PrimitiveSet,
    planner_options: &PlannerOptions,
    (start, goal): (MapPose, MapPose),
    mut options: PlanOptions,
    outputs: PlanOutputs<'_>,
) -> Result<(Planner, PlannedPath), CliError> {
    let footprint = set.spec.footprint.clone();
    let cancel = options.cancel.get_or_insert_with(ctrl_c_flag).clone();
    let planner = Planner::new_cancellable(map, set, planner_options, Some(&cancel))?;
    let result = planner.plan(&start, &goal, &options);
    let report = PlanReport::new(&result, start, goal);
    write_plan_outputs(&report, planner.map(), &footprint, outputs)?;
    let path = result?;
    println!(
        "path found: {:.1} s, {:.1} m, cost {:.3}, {} expansions in {:.3} s (bound ε ≤ {:.3})",
        path.duration_s,
        path.length_m,
        path.cost,
        path.expansions,
        path.planning_time_s,
        path.epsilon_bound
    );
    Ok((planner, path))
}
