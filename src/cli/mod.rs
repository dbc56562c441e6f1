//! Command-line interface. Each sub-command lives in its own file and only parses, calls one
//! library function and writes outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod analyse;
pub mod plan;
pub mod primitives;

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
    pub fn failure(message: impl std::fmt::Display) -> Self {
        Self {
            code: exit::FAILURE,
            message: message.to_string(),
        }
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

/// The folder the bundled maps and primitive sets live in (this source tree).
pub const DATA_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// The bare `usv`: the project's main job. Plans the bundled Limfjord crossing (pier to
/// pier, from rest to rest) with the shipped R/V Gunnerus primitives and runs the model
/// analysis of the vessel; writes everything into `out/`.
fn default_run() -> Result<u8, CliError> {
    let dir = PathBuf::from(DEFAULT_OUTPUT_DIR);
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", dir.display())))?;
    let data = PathBuf::from(DATA_DIR);
    let scenario_path = data.join("maps/limfjord_crossing.scenario.json");
    let scenario: serde_json::Value = std::fs::read_to_string(&scenario_path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .map_err(|e| CliError::bad_input(format!("{}: {e}", scenario_path.display())))?;
    let pose = |key: &str| -> Result<String, CliError> {
        let values = scenario[key]
            .as_array()
            .filter(|v| v.len() >= 3)
            .ok_or_else(|| {
                CliError::bad_input(format!(
                    "{}: `{key}` must be [x, y, heading_deg]",
                    scenario_path.display()
                ))
            })?;
        Ok(values
            .iter()
            .take(3)
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(","))
    };
    println!("Planning the bundled Limfjord crossing with the shipped R/V Gunnerus primitives:");
    let plan_args = plan::PlanArgs {
        map: data.join("maps/limfjord_crossing.yaml"),
        resolution: None,
        primitives: data.join("primitives/gunnerus.usvp"),
        start: pose("start")?,
        goal: pose("goal")?,
        epsilon: 1.0,
        anytime: false,
        time_limit: None,
        max_expansions: None,
        goal_tolerance: None,
        goal_heading_tolerance: 0.0,
        sbpl_cost: None,
        safety_margin: 0.0,
        json: Some(dir.join("plan.json")),
        csv: Some(dir.join("plan.csv")),
        svg: Some(dir.join("plan.svg")),
        mcap: Some(dir.join("plan.mcap")),
        force: true,
    };
    let code = plan::run(&plan_args)?;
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
