//! Planning on the bundled maps with the shipped primitive sets, as the CLI plans: cold
//! (a new planner: distance field, lattice index, goal heuristic) and replanning to a cached
//! goal. `cargo bench --bench crossing`.
//!
//! Before the criterion runs, each map prints its plan and the peak heap (counted by this
//! binary's global allocator; the map and primitive set it is given are not counted) of a
//! cold plan and of a replan, with the replan's peak per
//! stored state: the replan's heap is the search's alone (the planner and its goal heuristic
//! already exist).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};

use usv_engine::files as primitive_files;
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};
use usv_lattice::map::OccupancyMap;

#[path = "support/peak_alloc.rs"]
mod peak_alloc;

use peak_alloc::{PeakAlloc, mib};

#[global_allocator]
static ALLOC: PeakAlloc = PeakAlloc::new();

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn scenario(name: &str) -> (MapPose, MapPose) {
    let text =
        std::fs::read_to_string(data(&format!("maps/{name}.scenario.json"))).expect("scenario");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let pose = |key: &str| {
        let a: Vec<f64> = v[key]
            .as_array()
            .expect("pose")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        MapPose {
            x_m: a[0],
            y_m: a[1],
            heading_rad: a[2].to_radians(),
            speed_m_s: 0.0,
        }
    };
    (pose("start"), pose("goal"))
}

fn bench_maps(c: &mut Criterion) {
    let set =
        primitive_files::read_file(&data("primitives/gunnerus.usvp"), None).expect("shipped set");
    let options = PlanOptions {
        goal_tolerance_m: Some(5.0 * std::f64::consts::FRAC_1_SQRT_2),
        ..PlanOptions::default()
    };
    let mut group = c.benchmark_group("gunnerus");
    group.sample_size(10);
    for name in [
        "limfjord_crossing",
        "harbour",
        "canal",
        "cluttered",
        "thesis_scene",
    ] {
        let map =
            OccupancyMap::load_ros_yaml(data(&format!("maps/{name}.yaml"))).expect("bundled map");
        let (start, goal) = scenario(name);
        let inputs = (map.clone(), set.clone());
        let (planner, cold_peak) = ALLOC.measure(|| {
            let planner =
                Planner::new(inputs.0, inputs.1, &PlannerOptions::default()).expect("planner");
            let _ = planner.plan(&start, &goal, &options);
            planner
        });
        let (result, replan_peak) = ALLOC.measure(|| planner.plan(&start, &goal, &options));
        match result {
            Ok(path) => println!(
                "{name}: {:.1} s, {:.1} m, {} expansions, {:.1} ms search, {} states; search \
                 structures {}; peak heap: cold plan {}, replan {} ({:.0} B per stored state)",
                path.duration_s,
                path.length_m,
                path.expansions,
                path.planning_time_s * 1e3,
                path.states_stored,
                mib(path.search_memory_bytes),
                mib(cold_peak),
                mib(replan_peak),
                replan_peak as f64 / path.states_stored.max(1) as f64
            ),
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        }
        group.bench_function(format!("{name}/cold"), |b| {
            b.iter(|| {
                let planner = Planner::new(map.clone(), set.clone(), &PlannerOptions::default())
                    .expect("planner");
                black_box(planner.plan(&start, &goal, &options).expect("path"))
            })
        });
        group.bench_function(format!("{name}/replan"), |b| {
            b.iter(|| black_box(planner.plan(&start, &goal, &options).expect("path")))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_maps);
criterion_main!(benches);
