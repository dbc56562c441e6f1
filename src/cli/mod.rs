//! Command-line interface. Each sub-command lives in its own file and only parses, calls one
//! library function and writes outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod analyse;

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
        Self { code: exit::BAD_INPUT, message: message.to_string() }
    }
    pub fn failure(message: impl std::fmt::Display) -> Self {
        Self { code: exit::FAILURE, message: message.to_string() }
    }
}

#[derive(Parser, Debug)]
#[command(name = "usv", version, about = "Planning engine for autonomous surface vessels")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Derive the vessel's limits from its dynamic model: top speed, turn rate per speed,
    /// turning circle, zig-zag, acceleration and stopping.
    Analyse(analyse::AnalyseArgs),
}

/// The folder the bare `usv` run writes into.
pub const DEFAULT_OUTPUT_DIR: &str = "out";

/// Runs the command line and maps the result to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Analyse(args)) => analyse::run(&args),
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

/// The bare `usv`: the project's main job. Until the planner lands it is the model analysis
/// of the default vessel, written to `out/`.
fn default_run() -> Result<u8, CliError> {
    let dir = PathBuf::from(DEFAULT_OUTPUT_DIR);
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::failure(format!("cannot create {}: {e}", dir.display())))?;
    let args = analyse::AnalyseArgs {
        vessel: None,
        json: Some(dir.join("analysis.json")),
        svg: Some(dir.join("analysis.svg")),
    };
    analyse::run(&args)
}
