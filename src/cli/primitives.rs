//! `usv primitives generate|inspect|convert|check`.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use usv_engine::files::{read_file, write_file};
use usv_engine::inspect::{self, Summary};
use usv_engine::lattice::generate::generate;
use usv_engine::lattice::lattice::LatticeSpec;
use usv_engine::lattice::primitive::PrimitiveSet;
use usv_engine::output::refuse_existing;

use super::CliError;

#[derive(Subcommand, Debug)]
pub enum PrimitivesCommand {
    /// Generate a primitive set from a lattice spec (TOML) into a .usvp file.
    Generate(GenerateArgs),
    /// Summarise a primitive file (.usvp, .mprim, Nav2 .json); optionally draw one start state.
    Inspect(InspectArgs),
    /// Convert between primitive formats, by extension: .mprim ↔ .usvp, Nav2 .json → .usvp.
    Convert(ConvertArgs),
    /// Check a spec's limits (or those a .usvp set stores) against a vessel's model: per
    /// speed level the spec's value, the model's sustained figure and the ratio. Exits 5 if
    /// some limit exceeds the model.
    Check(CheckArgs),
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// The lattice spec.
    pub spec: PathBuf,
    /// The .usvp file to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct InspectArgs {
    /// The primitive file.
    pub file: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Draw the primitives (and swaths) of one start state into this SVG file.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// The start heading index to draw.
    #[arg(long, default_value_t = 0)]
    pub heading: u16,
}

#[derive(Args, Debug)]
pub struct ConvertArgs {
    pub input: PathBuf,
    pub output: PathBuf,
    /// A lattice spec whose footprint (and speed) to give primitives read from SBPL or Nav2
    /// files, which carry none.
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The lattice spec (TOML), or a .usvp set whose stored spec to check.
    pub spec: PathBuf,
    /// A vessel preset name or a vessel TOML file (default: the vessel the spec's [limits]
    /// names, else the calibrated R/V Gunnerus).
    #[arg(long)]
    pub vessel: Option<String>,
    /// Print the check as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(command: &PrimitivesCommand) -> Result<u8, CliError> {
    match command {
        PrimitivesCommand::Generate(args) => run_generate(args),
        PrimitivesCommand::Inspect(args) => run_inspect(args),
        PrimitivesCommand::Convert(args) => run_convert(args),
        PrimitivesCommand::Check(args) => run_check(args),
    }
}

fn run_generate(args: &GenerateArgs) -> Result<u8, CliError> {
    refuse_existing(&args.output, args.force)?;
    let spec = LatticeSpec::from_toml_file(&args.spec).map_err(usv_engine::Error::from)?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} connections ({elapsed})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_message(spec.name.clone());
    let generated = generate(&spec, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(usv_engine::Error::from)?;
    bar.finish_and_clear();
    for (start, heading, curvature, speed) in generated.unreachable.iter().filter(|_| !args.quiet) {
        eprintln!(
            "no end cell: from heading {} curvature {} speed {} to heading {heading} curvature {curvature} speed {speed}",
            start.heading, start.curvature, start.speed
        );
    }
    write_file(&generated.set, &args.output)?;
    println!(
        "{}: {} primitives ({} trajectory solves), {} connections without an end cell within {} rings → {}",
        spec.name,
        generated.set.primitives.len(),
        generated.solves,
        generated.unreachable.len(),
        spec.generation.max_ring,
        args.output.display()
    );
    Ok(super::exit::OK)
}

fn load(path: &Path, spec: Option<&Path>) -> Result<PrimitiveSet, CliError> {
    let spec = spec
        .map(LatticeSpec::from_toml_file)
        .transpose()
        .map_err(usv_engine::Error::from)?;
    Ok(read_file(path, spec.as_ref())?)
}

fn run_inspect(args: &InspectArgs) -> Result<u8, CliError> {
    let set = load(&args.file, None)?;
    let summary = Summary::of(&set);
    if args.json {
        println!("{}", summary.json());
    } else {
        print!("{}", summary.table());
    }
    if let Some(svg) = &args.svg {
        let drawing = inspect::draw_start_heading(&set, args.heading)?;
        std::fs::write(svg, drawing).map_err(|source| usv_engine::Error::Write {
            path: svg.clone(),
            source,
        })?;
    }
    Ok(super::exit::OK)
}

fn run_convert(args: &ConvertArgs) -> Result<u8, CliError> {
    refuse_existing(&args.output, args.force)?;
    let set = load(&args.input, args.spec.as_deref())?;
    write_file(&set, &args.output)?;
    println!(
        "{} primitives: {} → {}",
        set.primitives.len(),
        args.input.display(),
        args.output.display()
    );
    Ok(super::exit::OK)
}

fn run_check(args: &CheckArgs) -> Result<u8, CliError> {
    let spec = if args.spec.extension().is_some_and(|e| e == "usvp") {
        load(&args.spec, None)?.spec
    } else {
        LatticeSpec::from_toml_file(&args.spec).map_err(usv_engine::Error::from)?
    };
    let base_dir = args.spec.parent().unwrap_or(Path::new(""));
    let vessel = spec
        .check_vessel(args.vessel.as_deref(), base_dir)
        .map_err(usv_engine::Error::from)?;
    let check = spec
        .check_limits_against(&vessel)
        .map_err(usv_engine::Error::from)?;
    if args.json {
        // Numbers, names and flags only: serialising cannot fail.
        println!(
            "{}",
            serde_json::to_string_pretty(&check).unwrap_or_default()
        );
    } else {
        print!("{check}");
    }
    Ok(if check.exceeds() {
        super::exit::SPEC_EXCEEDS_MODEL
    } else {
        super::exit::OK
    })
}
