//! `usv encounters`: the encounter suite (the Imazu problems and the canonical encounters)
//! planned among its targets and, with `--closed-loop`, sailed; prints the markdown table
//! and writes it, the CSV and every case's measures.

use std::path::PathBuf;

use clap::Args;

use usv_engine::encounters::{self, AmongTraffic, CasePlanner, IgnoreTraffic, SuiteOptions};
use usv_engine::files::read_file_cancellable;
use usv_engine::output::apf::write_text;
use usv_engine::output::refuse_existing;
use usv_engine::{PlanOptions, bundled};

use super::{CliError, exit};

#[derive(Args, Debug, Clone)]
pub struct EncountersArgs {
    /// The folder of case files (scenario JSON with inline traffic).
    #[arg(long, default_value = "scenarios/encounters")]
    pub cases: PathBuf,
    /// The primitive set (default: the shipped gunnerus set).
    #[arg(long)]
    pub primitives: Option<PathBuf>,
    /// Sail every case in closed loop too (and the deviating targets), replanning
    /// periodically.
    #[arg(long)]
    pub closed_loop: bool,
    /// The closed loop's replanning period (seconds).
    #[arg(long, default_value_t = 5.0)]
    pub replan_period: f64,
    /// Plan with the static planner, blind to the targets (the baseline).
    #[arg(long)]
    pub baseline: bool,
    /// Write the markdown table here.
    #[arg(long)]
    pub markdown: Option<PathBuf>,
    /// Write every case's measures here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the table as CSV here.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write each case's Foxglove logs with the targets here: `<case>.plan.mcap` and, with
    /// --closed-loop, `<case>.closed_loop.mcap`.
    #[arg(long)]
    pub mcap_dir: Option<PathBuf>,
    /// Replace output files that exist.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &EncountersArgs) -> Result<u8, CliError> {
    for path in [&args.markdown, &args.json, &args.csv]
        .into_iter()
        .flatten()
    {
        refuse_existing(path, args.force)?;
    }
    // Ctrl-C from here on stops the suite with the cancelled exit code, writing no table
    let cancel = super::plan::ctrl_c_flag();
    let options = SuiteOptions {
        cancel: Some(cancel.clone()),
        closed_loop: args.closed_loop,
        replan_period_s: args.replan_period,
        mcap_dir: args.mcap_dir.clone(),
        replace: args.force,
        ..SuiteOptions::default()
    };
    // checked before the primitives load and the cases run
    options.validate()?;
    let set = match &args.primitives {
        Some(p) => read_file_cancellable(p, None, Some(&cancel))?,
        None => bundled::gunnerus_primitives()?,
    };
    let plan = PlanOptions {
        cancel: Some(cancel),
        ..PlanOptions::default()
    };
    let among = AmongTraffic {
        options: plan.clone(),
    };
    let blind = IgnoreTraffic { options: plan };
    let case_planner: &dyn CasePlanner = if args.baseline { &blind } else { &among };
    let rows = encounters::run_dir(&args.cases, &set, case_planner, &options)?;
    let table = encounters::markdown(&rows);
    println!("{table}");
    println!(
        "planner: {}",
        rows.first().map_or("", |r| r.planner.as_str())
    );
    if let Some(p) = &args.markdown {
        write_text(p, &table)?;
    }
    if let Some(p) = &args.csv {
        write_text(p, &encounters::csv(&rows))?;
    }
    if let Some(p) = &args.json {
        // numbers, strings and arrays only: serialising cannot fail
        write_text(p, &serde_json::to_string_pretty(&rows).unwrap_or_default())?;
    }
    Ok(exit::OK)
}
