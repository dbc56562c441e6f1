//! `usv sweep`: runs a sweep file's plans (and closed-loop runs) in parallel into a
//! Parquet or CSV table, resuming from the rows already in it; Ctrl-C stops cleanly.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use usv_engine::lattice::cancel::Cancel;
use usv_engine::sweep::{RunOptions, Sweep};

use super::{CliError, exit};

#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// The sweep file (TOML; see docs/sweep-format.md).
    pub sweep: PathBuf,
    /// The table (`.parquet` or `.csv`). If it exists, its rows are kept and their runs
    /// skipped (resume); --force starts afresh.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write the table as CSV here.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Replace the output files instead of resuming.
    #[arg(long)]
    pub force: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &SweepArgs) -> Result<u8, CliError> {
    // Ctrl-C from here on: the loading of the maps and sets stops with the cancelled exit
    // code, the runs keep the rows of finished jobs (a second Ctrl-C while the first is
    // handled ends the process as usual).
    let cancel = super::plan::ctrl_c_flag();
    let sweep = Sweep::load_cancellable(&args.sweep, Cancel::new(Some(&cancel)))?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(sweep.job_count() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} plans ({elapsed}, ETA {eta})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_message(sweep.spec().name.clone());
    let progress_bar = bar.clone();
    let options = RunOptions {
        threads: args.threads,
        cancel: Some(cancel.clone()),
        progress: Some(Arc::new(move |done, total| {
            progress_bar.set_length(total as u64);
            progress_bar.set_position(done as u64);
        })),
    };
    let mirrors: Vec<&std::path::Path> = args.csv.iter().map(PathBuf::as_path).collect();
    let outcome = sweep.run_to_file(&args.output, &mirrors, args.force, &options)?;
    bar.finish_and_clear();
    let failed = outcome.table.failures();
    println!(
        "{}: {} of {} rows ({} run now, {} plans skipped as already there), {} with an error → {}",
        sweep.spec().name,
        outcome.table.rows.len(),
        sweep.row_count(),
        outcome.new_rows,
        outcome.skipped_jobs,
        failed,
        args.output.display()
    );
    if !outcome.complete {
        eprintln!("usv: stopped before the end: run the same command again to resume");
        return Ok(exit::BUDGET_EXHAUSTED);
    }
    Ok(exit::OK)
}
