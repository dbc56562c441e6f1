//! `usv apf`: descend the thesis' potential field on a map and write the path.

use std::path::PathBuf;

use clap::Args;

use usv_engine::apf::{self, ApfOptions, PolygonScene, Steering};
use usv_engine::files::load_map_cancellable;
use usv_engine::lattice::cancel::Cancel;
use usv_engine::output::apf::{ApfReport, apf_svg, write_text};
use usv_engine::output::refuse_existing;

use super::end_pose::EndPose;
use super::{CliError, exit};

#[derive(Args, Debug, Clone)]
pub struct ApfArgs {
    /// The map: a ROS map_server YAML, or a PNG/PGM with --resolution.
    #[arg(long)]
    pub map: PathBuf,
    /// Cell size of a plain image map (metres); its origin is (0, 0).
    #[arg(long)]
    pub resolution: Option<f64>,
    /// Start: X,Y[,HEADING_DEG[,SPEED]] (map frame, metres, degrees from east; the heading
    /// matters with --kappa-max).
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "start_geo"
    )]
    pub start: Option<String>,
    /// Goal: X,Y[,HEADING_DEG[,SPEED]].
    #[arg(long, allow_hyphen_values = true, required_unless_present = "goal_geo")]
    pub goal: Option<String>,
    /// Start on the Earth, for a map with a CRS (its YAML's `crs` key):
    /// LAT,LON,COURSE_DEG[,SPEED] (degrees, WGS 84; the course clockwise from true north).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "start")]
    pub start_geo: Option<String>,
    /// Goal on the Earth: LAT,LON,COURSE_DEG[,SPEED].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "goal")]
    pub goal_geo: Option<String>,
    /// Turn towards the field by at most this curvature (1/m); without it the field is
    /// followed holonomically, as the thesis' planner does.
    #[arg(long)]
    pub kappa_max: Option<f64>,
    /// Step (metres).
    #[arg(long, default_value_t = 1.0)]
    pub step: f64,
    /// Repulsion gain b of b·d·exp(−(d/a)²), d in pixels.
    #[arg(long, default_value_t = apf::THESIS_GAIN)]
    pub gain: f64,
    /// Repulsion width a (pixels).
    #[arg(long, default_value_t = apf::THESIS_WIDTH_PX)]
    pub width_px: f64,
    /// Metres per pixel of the thesis' constants.
    #[arg(long, default_value_t = 1.0)]
    pub metres_per_pixel: f64,
    /// Reached within this distance of the goal (metres).
    #[arg(long, default_value_t = 1.0)]
    pub goal_tolerance: f64,
    /// Step budget.
    #[arg(long, default_value_t = 10_000)]
    pub max_steps: usize,
    /// Stuck after this many steps without --stuck-progress metres of progress.
    #[arg(long, default_value_t = 200)]
    pub stuck_window: usize,
    /// The progress towards the goal that counts (metres).
    #[arg(long, default_value_t = 1.0)]
    pub stuck_progress: f64,
    /// Repel from the thesis' own seven polygons rather than the map's cells (for the
    /// bundled thesis_scene map, which is drawn from them).
    #[arg(long)]
    pub thesis_polygons: bool,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Replace output files that exist.
    #[arg(long)]
    pub force: bool,
}

/// Exits 0 if the field reached the goal, 2 (no path) if it got stuck, collided or ran out
/// of steps; the outputs are written either way.
pub fn run(args: &ApfArgs) -> Result<u8, CliError> {
    for path in [&args.json, &args.svg].into_iter().flatten() {
        refuse_existing(path, args.force)?;
    }
    let start = EndPose::parse(&args.start, &args.start_geo, "start", 2)?;
    let goal = EndPose::parse(&args.goal, &args.goal_geo, "goal", 2)?;
    let options = ApfOptions {
        gain: args.gain,
        width_px: args.width_px,
        metres_per_pixel: args.metres_per_pixel,
        step_m: args.step,
        goal_tolerance_m: args.goal_tolerance,
        max_steps: args.max_steps,
        stuck_window: args.stuck_window,
        stuck_progress_m: args.stuck_progress,
        steering: match args.kappa_max {
            Some(kappa_max_rad_m) => Steering::Kinematic { kappa_max_rad_m },
            None => Steering::Holonomic,
        },
    };
    // Every value is checked before the map is loaded.
    options.validate()?;
    // Ctrl-C from here on ends with the cancelled exit code (the map's reading, the
    // obstacles' preparation and the descent poll it); no output is written then.
    let flag = super::plan::ctrl_c_flag();
    let map = load_map_cancellable(&args.map, args.resolution, None, Some(&flag))?;
    let (start, goal) = (start.on(&map)?, goal.on(&map)?);
    let cancel = Cancel::new(Some(&flag));
    let path = if args.thesis_polygons {
        apf::plan_on_polygons_cancellable(&PolygonScene::thesis(), &start, &goal, &options, cancel)?
    } else {
        apf::plan_on_map_cancellable(&map, &start, &goal, &options, cancel)?
    };
    let report = ApfReport::new(&path, start, goal, &options);
    if let Some(p) = &args.json {
        write_text(p, &report.json())?;
    }
    if let Some(p) = &args.svg {
        write_text(p, &apf_svg(&report, &map)?)?;
    }
    let detail = match path.outcome {
        apf::ApfOutcome::Reached => String::new(),
        apf::ApfOutcome::Stuck {
            x_m,
            y_m,
            distance_to_goal_m,
        } => format!(" at ({x_m:.1}, {y_m:.1}), {distance_to_goal_m:.1} m from the goal"),
        apf::ApfOutcome::Collided { x_m, y_m, off_map } => format!(
            " {} at ({x_m:.1}, {y_m:.1})",
            if off_map {
                "with the map's edge"
            } else {
                "with an obstacle"
            }
        ),
        apf::ApfOutcome::OutOfSteps { distance_to_goal_m } => {
            format!(", {distance_to_goal_m:.1} m from the goal")
        }
    };
    println!(
        "potential field {}{detail}: {} steps, {:.1} m in {:.2} ms",
        path.outcome.name().replace('_', " "),
        path.steps(),
        path.length_m,
        path.planning_time_s * 1000.0
    );
    Ok(if path.reached() {
        exit::OK
    } else {
        exit::NO_PATH
    })
}
