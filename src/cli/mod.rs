//! Command-line interface. Each sub-command lives in its own file and only parses, calls one
//! library function and writes outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use usv_engine::{Error, ErrorKind, Field};

pub mod analyse;
pub mod apf;
pub mod compare;
pub mod encounters;
pub mod end_pose;
pub mod follow;
pub mod plan;
pub mod primitives;
pub mod sweep;

/// Exit codes of the `usv` command.
pub mod exit {
    /// Success (a path was found, a file was written).
    pub const OK: u8 = 0;
    /// The search finished without a path.
    pub const NO_PATH: u8 = 2;
    /// A time or expansion budget ran out before a path was found.
    pub const BUDGET_EXHAUSTED: u8 = 3;
    /// The input was invalid (a file, an argument).
    pub const BAD_INPUT: u8 = 4;
    /// `usv primitives check`: some limit of the spec exceeds what the vessel's model
    /// sustains (the check ran; its report names the limits).
    pub const SPEC_EXCEEDS_MODEL: u8 = 5;
    /// `usv follow`, `usv plan --follow`: the plan was sailed, but the hull touched an
    /// obstacle, left the margin the plan kept clear, or did not arrive in time (the run's
    /// verdict; its outputs are written).
    pub const UNSOUND_RUN: u8 = 6;
    /// An output could not be written or another unexpected failure.
    pub const FAILURE: u8 = 1;
}

/// An error of the command line: a message and the exit code it maps to.
#[derive(Debug)]
pub struct CliError {
    pub code: u8,
    pub message: String,
}

impl CliError {
    pub fn bad_input(message: impl std::fmt::Display) -> Self {
        Self {
            code: exit::BAD_INPUT,
            message: message.to_string(),
        }
    }
}

/// The flag that sets an engine field.
fn flag(field: Field) -> &'static str {
    match field {
        Field::Start => "--start",
        Field::Goal => "--goal",
        Field::Epsilon => "--epsilon",
        Field::TimeLimit => "--time-limit",
        Field::MaxExpansions => "--max-expansions",
        Field::MaxStates => "--max-states",
        Field::MaxMemory => "--max-memory-mib",
        Field::GoalTolerance => "--goal-tolerance",
        Field::GoalHeadingTolerance => "--goal-heading-tolerance",
        Field::SafetyMargin => "--safety-margin",
        Field::SbplTurnTime => "--sbpl-cost",
        Field::CellCostWeight => "--cost-weight",
        Field::CellCostShape => "--cost-shape",
        Field::Nav2Cost => "--nav2-cost",
        Field::Nav2NonStraightPenalty => "--non-straight-penalty",
        Field::Nav2ChangePenalty => "--change-penalty",
        Field::Nav2ReversePenalty => "--reverse-penalty",
        Field::Nav2RotationPenalty => "--rotation-penalty",
        Field::Nav2RetrospectivePenalty => "--retrospective-penalty",
        Field::MapResolution => "--resolution",
        Field::Heading => "--heading",
        Field::Wind => "--wind",
        Field::Current => "--current",
        Field::FollowStep => "--dt",
        Field::RecordInterval => "--record-interval",
        Field::ArrivalRadius => "--arrival-radius",
        Field::ClearanceRange => "--clearance-range",
        Field::FollowTimeLimit => "--time-limit-factor",
        Field::ReplanThreshold => "--replan-cross-track",
        Field::Follower => "--controller",
        Field::ApfStep => "--step",
        Field::RepulsionGain => "--gain",
        Field::RepulsionWidth => "--width-px",
        Field::MetresPerPixel => "--metres-per-pixel",
        Field::KappaMax => "--kappa-max",
        Field::MaxSteps => "--max-steps",
        Field::StuckWindow => "--stuck-window",
        Field::StuckProgress => "--stuck-progress",
        Field::SailSpeed => "--sail-speed",
        Field::SailAcceleration => "--sail-acceleration",
        Field::ComparePairs => "--pairs",
        // The open-loop simulation has no command (it is Python's `Vessel.simulate`).
        Field::SimDuration
        | Field::RecordEvery
        | Field::Thrust
        | Field::Azimuth
        | Field::InitialPose
        | Field::InitialVelocity => field.describe(),
        Field::SweepJob => "--job",
        Field::Threads => "--threads",
        Field::ReplanPeriod => "--replan-period",
        Field::TrafficStartTime => "--traffic-start-time",
        Field::Latitude | Field::Longitude | Field::Course => "--start-geo/--goal-geo",
        // The chart readers are Python's (`usv.charts`).
        Field::Draft | Field::UnderKeelClearance | Field::DepthScale => field.describe(),
    }
}

/// The one mapping of engine errors to exit codes and messages.
impl From<Error> for CliError {
    fn from(error: Error) -> Self {
        let code = match error.kind() {
            ErrorKind::InvalidInput | ErrorKind::FileFormat => exit::BAD_INPUT,
            ErrorKind::NoPath => exit::NO_PATH,
            ErrorKind::BudgetExhausted | ErrorKind::Cancelled => exit::BUDGET_EXHAUSTED,
            ErrorKind::Output => exit::FAILURE,
        };
        let message = match &error {
            Error::InvalidValue { field, .. } => format!("{}: {error}", flag(*field)),
            Error::OutputExists { .. } => format!("{error}: pass --force to replace it"),
            _ => error.to_string(),
        };
        Self { code, message }
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "usv",
    version,
    about = "Planning engine for autonomous surface vessels"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Derive the vessel's limits from its dynamic model: top speed, turn rate per speed,
    /// turning circle, zig-zag, acceleration and stopping.
    Analyse(analyse::AnalyseArgs),
    /// Plan a path on a map with a primitive set.
    Plan(Box<plan::PlanArgs>),
    /// Sail a plan (the JSON `usv plan` writes) with the vessel's model under a path
    /// follower, in wind and current, and measure it against the map.
    Follow(Box<follow::FollowArgs>),
    /// Descend the thesis' artificial potential field on a map (a point vessel).
    Apf(Box<apf::ApfArgs>),
    /// Compare the lattice planner and the potential field on seeded pairs of every bundled
    /// map: a markdown table, a picture, every pair's results.
    Compare(Box<compare::CompareArgs>),
    /// Run a sweep file's plans (and closed-loop runs) in parallel into a Parquet or CSV
    /// table, one row per run; resumes from the rows already in the table.
    Sweep(Box<sweep::SweepArgs>),
    /// Run the encounter suite (the Imazu problems and the canonical encounters): plan each
    /// case among its targets, measure CPA, collisions and COLREGs compliance, and with
    /// --closed-loop sail it, replanning as the targets move.
    Encounters(Box<encounters::EncountersArgs>),
    /// Generate, inspect, convert and check motion-primitive files and specs.
    #[command(subcommand)]
    Primitives(primitives::PrimitivesCommand),
}

/// The folder the bare `usv` run writes into.
pub const DEFAULT_OUTPUT_DIR: &str = "out";

/// Runs the command line and maps the result to an exit code.
pub fn main() -> ExitCode {
    // clap's own usage errors exit 2, which here means "no path": they are bad input (4).
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            let _ = e.print();
            return ExitCode::from(exit::BAD_INPUT);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Some(Command::Analyse(args)) => analyse::run(&args),
        Some(Command::Primitives(command)) => primitives::run(&command),
        Some(Command::Plan(args)) => plan::run(&args),
        Some(Command::Follow(args)) => follow::run(&args),
        Some(Command::Apf(args)) => apf::run(&args),
        Some(Command::Compare(args)) => compare::run(&args),
        Some(Command::Sweep(args)) => sweep::run(&args),
        Some(Command::Encounters(args)) => encounters::run(&args),
        None => default_run(),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(err) => {
            eprintln!("usv: {}", err.message);
            ExitCode::from(err.code)
        }
    }
}

/// The bare `usv`: the project's main job. Plans the bundled Limfjord crossing (pier to
/// pier, from rest to rest) with the shipped R/V Gunnerus primitives, both compiled into the
/// binary, and runs the model analysis of the vessel; writes everything into `out/`.
fn default_run() -> Result<u8, CliError> {
    let dir = PathBuf::from(DEFAULT_OUTPUT_DIR);
    std::fs::create_dir_all(&dir).map_err(|source| Error::Write {
        path: dir.clone(),
        source,
    })?;
    println!(
        "Planning the bundled Limfjord crossing ({}) with the shipped R/V Gunnerus primitives ({}):",
        usv_engine::bundled::CROSSING_MAP,
        usv_engine::bundled::GUNNERUS_PRIMITIVES
    );
    let scenario = usv_engine::bundled::crossing()?;
    let outputs = [
        dir.join("plan.json"),
        dir.join("plan.csv"),
        dir.join("plan.svg"),
        dir.join("plan.mcap"),
    ];
    let code = plan::plan_and_write(
        scenario.map,
        scenario.primitives,
        &usv_engine::PlannerOptions::default(),
        (scenario.start, scenario.goal),
        usv_engine::PlanOptions::default(),
        usv_engine::output::PlanOutputs {
            json: Some(&outputs[0]),
            csv: Some(&outputs[1]),
            svg: Some(&outputs[2]),
            mcap: Some(&outputs[3]),
        },
    )?;
    println!("\nModel analysis of the vessel:");
    let args = analyse::AnalyseArgs {
        vessel: None,
        json: Some(dir.join("analysis.json")),
        svg: Some(dir.join("analysis.svg")),
    };
    analyse::run(&args)?;
    println!(
        "\nWrote {}/plan.{{json,csv,svg,mcap}} and {}/analysis.{{json,svg}}",
        dir.display(),
        dir.display()
    );
    Ok(code)
}
