//! `usv compare`: the lattice planner and the potential field on seeded pairs of every
//! bundled map; prints the markdown table and writes it, the picture and the results.

use std::path::PathBuf;

use clap::Args;

use usv_engine::bundled;
use usv_engine::compare::{self, CompareOptions};
use usv_engine::files::read_file_cancellable;
use usv_engine::output::apf::write_text;
use usv_engine::output::refuse_existing;

use super::{CliError, exit};

#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// Start and goal pairs per map.
    #[arg(long, default_value_t = 10)]
    pub pairs: usize,
    /// The seed of the pairs.
    #[arg(long, default_value_t = 14)]
    pub seed: u64,
    /// The primitive set of the lattice planner (default: the shipped gunnerus set).
    #[arg(long)]
    pub primitives: Option<PathBuf>,
    /// The lattice planner's time budget per pair (seconds).
    #[arg(long, default_value_t = 10.0)]
    pub time_limit: f64,
    /// Do not sail the paths with the closed-loop follower.
    #[arg(long)]
    pub no_follow: bool,
    /// Only these bundled maps (comma-separated names; default: all).
    #[arg(long, value_delimiter = ',')]
    pub maps: Vec<String>,
    /// Write the markdown table here.
    #[arg(long)]
    pub markdown: Option<PathBuf>,
    /// Write the picture (the field stuck where the lattice finds a path) here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write every pair's results here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Replace output files that exist.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &CompareArgs) -> Result<u8, CliError> {
    for path in [&args.markdown, &args.svg, &args.json]
        .into_iter()
        .flatten()
    {
        refuse_existing(path, args.force)?;
    }
    let options = CompareOptions {
        pairs_per_map: args.pairs,
        seed: args.seed,
        // Ctrl-C stops the comparison with the cancelled exit code, writing nothing
        lattice: usv_engine::PlanOptions {
            time_limit_s: Some(args.time_limit),
            cancel: Some(super::plan::ctrl_c_flag()),
            ..usv_engine::PlanOptions::default()
        },
        follow: !args.no_follow,
        ..CompareOptions::default()
    };
    options.lattice.validate()?;
    let mut maps = bundled::maps()?;
    if !args.maps.is_empty() {
        if let Some(unknown) = args
            .maps
            .iter()
            .find(|n| !maps.iter().any(|m| m.name == **n))
        {
            return Err(CliError::bad_input(format!(
                "--maps: no bundled map `{unknown}` (bundled: {})",
                maps.iter().map(|m| m.name).collect::<Vec<_>>().join(", ")
            )));
        }
        maps.retain(|m| args.maps.iter().any(|n| n == m.name));
    }
    let set = match &args.primitives {
        Some(p) => read_file_cancellable(p, None, options.lattice.cancel.as_deref())?,
        None => bundled::gunnerus_primitives()?,
    };
    let result = compare::compare(&maps, &set, &options, |name| {
        eprintln!("comparing on {name} …")
    })?;
    let table = result.markdown();
    println!("{table}");
    println!(
        "seed {}, {} pairs per map; κ-limited field at κ_max {:.4} 1/m (the set's tightest); planning times are wall times",
        result.seed, result.pairs_per_map, result.kappa_max_rad_m
    );
    if let Some(p) = &args.markdown {
        write_text(p, &table)?;
    }
    if let Some(p) = &args.svg {
        let mut panels: Vec<_> =
            compare::thesis_panel_cancellable(&maps, &set, options.lattice.cancel.as_ref())?
                .into_iter()
                .collect();
        panels.extend(result.stuck_panels(2));
        write_text(p, &compare::figure_svg(&panels, &maps)?)?;
    }
    if let Some(p) = &args.json {
        // numbers, strings and arrays only: serialising cannot fail
        write_text(
            p,
            &serde_json::to_string_pretty(&result).unwrap_or_default(),
        )?;
    }
    Ok(exit::OK)
}
