//! Writes the bundled maps of `maps/` (ROS map YAML + 8-bit grey PNG + scenario JSON).
//!
//! ```text
//! cargo run -p usv-lattice --example make_maps --features test-support --release [-- OUTPUT_DIR]
//! ```
//!
//! The generators live in `usv_lattice::map::scenes` (behind the crate's `test-support`
//! feature, so tests can rebuild the maps in memory); they are deterministic, so running
//! this again writes the same bytes.

use std::path::PathBuf;
use std::time::Instant;

use usv_lattice::map::{OccupancyMap, Outside, scenes};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps"));
    std::fs::create_dir_all(&dir)?;
    for scene in scenes::all() {
        let yaml = dir.join(format!("{}.yaml", scene.name));
        scene.map.save_ros_yaml(&yaml)?;
        std::fs::write(
            dir.join(format!("{}.scenario.json", scene.name)),
            scene.scenario_json(),
        )?;
        // Read it back (a check, and a rough timing; benchmarks belong in `cargo bench`).
        let t0 = Instant::now();
        let loaded = OccupancyMap::load_ros_yaml(&yaml)?;
        let t_load = t0.elapsed();
        if loaded != scene.map {
            return Err(format!("{}: the written map reads back differently", scene.name).into());
        }
        let t0 = Instant::now();
        let df = loaded.distance_field(Outside::Free);
        let t_edt = t0.elapsed();
        let clear = |p: [f64; 3]| df.distance_at_point(p[0], p[1]);
        println!(
            "{:<18} {} x {} cells at {} m; start clearance {:.1} m, goal clearance {:.1} m; \
             load {:.1} ms, distance field {:.1} ms",
            scene.name,
            scene.map.width(),
            scene.map.height(),
            scene.map.resolution(),
            clear(scene.start),
            clear(scene.goal),
            t_load.as_secs_f64() * 1e3,
            t_edt.as_secs_f64() * 1e3,
        );
    }
    Ok(())
}
