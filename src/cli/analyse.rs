//! `usv analyse`: the model analysis of a vessel.

use std::path::PathBuf;

use clap::Args;

use super::CliError;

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

pub fn run(_args: &AnalyseArgs) -> Result<u8, CliError> {
    Err(CliError::failure("analyse: not built yet"))
}
