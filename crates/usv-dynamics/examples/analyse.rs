//! Runs the model analysis of a preset and prints its results:
//! `cargo run --release -p usv-dynamics --example analyse -- gunnerus`
//! (the `usv analyse` command prints the same as a table and writes JSON/SVG), and how long
//! the analysis and its lattice limits alone take.

use usv_dynamics::{AnalysisConfig, Model, Vessel, analyse};

fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "gunnerus".to_string());
    let vessel = match Vessel::preset(&name) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(4);
        }
    };
    let model = Model::new(vessel).expect("presets are valid");
    let t = std::time::Instant::now();
    let a = analyse(&model, &AnalysisConfig::default());
    println!("{a:#?}");
    eprintln!("analysis took {:.2} s", t.elapsed().as_secs_f64());
    let t = std::time::Instant::now();
    let _ = usv_dynamics::analysis::lattice_limits(&model, &AnalysisConfig::default());
    eprintln!(
        "its lattice limits alone (what a spec with [limits] runs) took {:.2} s",
        t.elapsed().as_secs_f64()
    );
}
