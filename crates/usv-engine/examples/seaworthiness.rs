//! The full seaworthiness suite: 12 seeded start/goal pairs on each bundled map (60 in
//! all), planned with the shipped R/V Gunnerus set and sailed with the default follower in
//! calm water and in 10 m/s wind plus 0.5 m/s current, in parallel; prints the table.
//!
//! ```sh
//! cargo run --release -p usv-engine --example seaworthiness [-- --controller trolley-pid]
//! cargo run --release -p usv-engine --example seaworthiness -- --primitives SET.usvp
//! cargo run --release -p usv-engine --example seaworthiness -- --wind 10 --current 0
//! ```

use std::path::Path;
use std::time::Instant;

use usv_engine::dynamics::follower::{FollowerConfig, TrolleyConfig};
use usv_engine::dynamics::{Model, Vessel};
use usv_engine::files::{load_map, read_file};
use usv_engine::seaworthiness::{SuiteOptions, draw_cases, sail_cases};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let args: Vec<String> = std::env::args().collect();
    let set_path = args
        .iter()
        .position(|a| a == "--primitives")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| root.join("primitives/gunnerus.usvp"), Into::into);
    let set = read_file(&set_path, None)?;
    let mut maps = Vec::new();
    for name in [
        "limfjord_crossing",
        "harbour",
        "canal",
        "cluttered",
        "thesis_scene",
    ] {
        maps.push((
            name.to_string(),
            load_map(&root.join(format!("maps/{name}.yaml")), None)?,
        ));
    }
    let model = Model::new(Vessel::gunnerus())?;
    let mut options = SuiteOptions::default();
    let number = |flag: &str| -> Result<Option<f64>, Box<dyn std::error::Error>> {
        match args.iter().position(|a| a == flag) {
            None => Ok(None),
            Some(i) => Ok(Some(
                args.get(i + 1)
                    .ok_or(format!("{flag} needs a value"))?
                    .parse()?,
            )),
        }
    };
    if let Some(w) = number("--wind")? {
        options.wind_m_s = w;
    }
    if let Some(c) = number("--current")? {
        options.current_m_s = c;
    }
    if args.iter().any(|a| a == "trolley-pid") {
        options.follower =
            FollowerConfig::TrolleyPid(TrolleyConfig::scaled(model.vessel().hull.length_overall_m));
    }
    let started = Instant::now();
    let cases = draw_cases(&maps, &set, &options)?;
    let drawn = started.elapsed().as_secs_f64();
    let rows = sail_cases(&model, &maps, &set, &cases, &options)?;
    let wall = started.elapsed().as_secs_f64() - drawn;
    println!(
        "{} cases ({} pairs without a path redrawn), {} runs in {wall:.1} s on {} threads (draw {drawn:.1} s)",
        cases.cases.len(),
        cases.unplannable,
        rows.len(),
        rayon::current_num_threads()
    );
    println!(
        "| map | case | condition | xte RMS m | xte max m | min clearance m | contacts | arrival error | saturated | pass |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let m = &r.metrics;
        println!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {} | {} | {:.2} | {} |",
            r.map,
            r.case,
            r.condition,
            m.cross_track_rms_m,
            m.cross_track_max_m,
            m.min_clearance_m,
            m.collisions,
            m.arrival_error
                .map_or("not arrived".to_string(), |e| format!(
                    "{:+.1} %",
                    100.0 * e
                )),
            m.saturation_fraction,
            if r.passed { "yes" } else { "no" }
        );
    }
    for condition in ["calm", "wind+current"] {
        let of: Vec<_> = rows.iter().filter(|r| r.condition == condition).collect();
        let n = of.len().max(1) as f64;
        let mean = |f: &dyn Fn(&usv_engine::follow::FollowMetrics) -> f64| {
            of.iter().map(|r| f(&r.metrics)).sum::<f64>() / n
        };
        println!(
            "{condition}: {} / {} pass; mean xte RMS {:.2} m, mean xte max {:.2} m, worst xte max {:.2} m, min clearance {:.2} m, runs with contact {}, arrived {}, mean |arrival error| {:.1} %",
            of.iter().filter(|r| r.passed).count(),
            of.len(),
            mean(&|m| m.cross_track_rms_m),
            mean(&|m| m.cross_track_max_m),
            of.iter()
                .map(|r| r.metrics.cross_track_max_m)
                .fold(0.0, f64::max),
            of.iter()
                .map(|r| r.metrics.min_clearance_m)
                .fold(f64::INFINITY, f64::min),
            of.iter().filter(|r| r.metrics.collisions > 0).count(),
            of.iter().filter(|r| r.metrics.arrived).count(),
            100.0
                * of.iter()
                    .filter_map(|r| r.metrics.arrival_error)
                    .map(f64::abs)
                    .sum::<f64>()
                / n,
        );
    }
    Ok(())
}
