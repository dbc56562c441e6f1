//! `usv analyse`: the model analysis of a vessel (see `usv_dynamics::analysis`).

use std::path::PathBuf;

use clap::Args;

use usv_engine::output::analysis::{self, AnalysisOutputs};
use usv_engine::vessel::{analyse_vessel, load_vessel};

use super::{CliError, exit};

#[derive(Args, Debug)]
pub struct AnalyseArgs {
    /// A vessel preset name or a vessel TOML file (default: the calibrated R/V Gunnerus).
    #[arg(long)]
    pub vessel: Option<String>,
    /// Write the analysis as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a plot of turn rate and radius against speed as SVG to this file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(args: &AnalyseArgs) -> Result<u8, CliError> {
    let analysis = analyse_vessel(load_vessel(args.vessel.as_deref())?)?;
    print!("{}", analysis::report(&analysis));
    analysis::write_analysis_outputs(
        &analysis,
        AnalysisOutputs {
            json: args.json.as_deref(),
            svg: args.svg.as_deref(),
        },
    )?;
    Ok(exit::OK)
}
