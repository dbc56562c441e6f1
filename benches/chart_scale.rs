//! Chart scale: planning across a whole chart, with the shipped gunnerus set, on seeded maps
//! this bench builds itself: 8 km × 8 km and 2 km × 2 km at 1 m cells with scattered round
//! islands. On the 8 km map the goal sits near the south-west corner and the start on the
//! diagonal 1, 2, 5 and 11 km from it; on the 2 km map the route runs corner to corner
//! (2.5 km). `cargo bench --bench chart_scale`.
//!
//! Before the criterion runs, each route prints its plan: planning time, expansions, states
//! stored, the search's structures, and the peak heap of the first (cold: the goal heuristic
//! is built) plan, counted by this binary's global allocator over the plan alone (the map,
//! its distance field and the lattice already exist). Criterion then times cold plans (a
//! new goal heuristic cache each time). `CHART_SCALE_TABLE_ONLY=1` prints the table alone;
//! `CHART_SCALE_WRITE_MAPS=DIR` also writes each chart as a ROS map (`DIR/chart_8km.yaml`
//! and its PNG), for measuring a whole `usv plan` run on it.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};

use usv_engine::files as primitive_files;
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};
use usv_lattice::map::OccupancyMap;
use usv_lattice::search::HeuristicCache;

#[path = "support/peak_alloc.rs"]
mod peak_alloc;

use peak_alloc::{PeakAlloc, mib};

#[global_allocator]
static ALLOC: PeakAlloc = PeakAlloc::new();

/// Where routes end: this far (m) from the map's south-west corner, on both axes.
const CORNER_M: f64 = 100.0;

/// A `side_m` × `side_m` chart at 1 m with seeded round islands (about one per 0.4 km², radii
/// 15–150 m), none within 250 m of the route ends (the corners' diagonal points).
fn chart(side_m: u32, seed: u64) -> OccupancyMap {
    let ends: Vec<[f64; 2]> = route_ends(side_m)
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .collect();
    usv_lattice::map::scenes::seeded_chart(side_m, seed, &ends)
}

/// The (start, goal) points of the routes planned on a chart of side `side_m`: on the 8 km
/// chart 1, 2, 5 km and corner to corner along the diagonal, on others corner to corner.
fn route_ends(side_m: u32) -> Vec<([f64; 2], [f64; 2])> {
    let goal = [CORNER_M, CORNER_M];
    let far = f64::from(side_m) - CORNER_M;
    let mut lengths: Vec<f64> = if side_m >= 8000 {
        vec![1000.0, 2000.0, 5000.0]
    } else {
        Vec::new()
    };
    lengths.push((far - CORNER_M) * std::f64::consts::SQRT_2);
    lengths
        .into_iter()
        .map(|d| {
            let a = CORNER_M + d / std::f64::consts::SQRT_2;
            ([a, a], goal)
        })
        .collect()
}

fn pose(p: [f64; 2]) -> MapPose {
    // Heading south-west, towards the goal.
    MapPose {
        x_m: p[0],
        y_m: p[1],
        heading_rad: -0.75 * std::f64::consts::PI,
        speed_m_s: 0.0,
    }
}

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn bench_charts(c: &mut Criterion) {
    let set =
        primitive_files::read_file(&data("primitives/gunnerus.usvp"), None).expect("shipped set");
    let options = PlanOptions::default();
    let table_only = std::env::var_os("CHART_SCALE_TABLE_ONLY").is_some();
    let mut group = c.benchmark_group("chart_scale");
    group.sample_size(10);
    for (side_m, seed) in [
        (2000u32, 0x2545_f491_4f6c_dd1d),
        (8000, 0x9e37_79b9_7f4a_7c15),
    ] {
        let t = Instant::now();
        let map = chart(side_m, seed);
        if let Some(dir) = std::env::var_os("CHART_SCALE_WRITE_MAPS") {
            let path = PathBuf::from(dir).join(format!("chart_{}km.yaml", side_m / 1000));
            map.save_ros_yaml(&path).expect("write the chart");
            println!("wrote {}", path.display());
        }
        let planner = Planner::new(map, set.clone(), &PlannerOptions::default()).expect("planner");
        println!(
            "{} km chart: built with its distance field in {:.1} s",
            side_m / 1000,
            t.elapsed().as_secs_f64()
        );
        for (from, to) in route_ends(side_m) {
            let (start, goal) = (pose(from), pose(to));
            let route_km = (from[0] - to[0]).hypot(from[1] - to[1]) / 1000.0;
            let name = format!("{}km_chart/{route_km:.0}km", side_m / 1000);
            let (result, peak) = ALLOC.measure(|| {
                planner.plan_with_cache(&start, &goal, &options, &mut HeuristicCache::new(1))
            });
            let path = result.expect("path");
            println!(
                "{name}: {:.3} s planning, {} expansions ({:.2} per lattice cell of route), {} \
                 states, search structures {}, peak heap {}; path {:.0} m, cost {:.2}",
                path.planning_time_s,
                path.expansions,
                path.expansions as f64 / (route_km * 1000.0 / 5.0),
                path.states_stored,
                mib(path.search_memory_bytes),
                mib(peak),
                path.length_m,
                path.cost
            );
            if table_only {
                continue;
            }
            // Each sample is one cold plan: keep the big cases to their ten.
            let each = Duration::from_secs_f64(path.planning_time_s.max(0.01));
            group.measurement_time(each * 12);
            group.warm_up_time(each.min(Duration::from_secs(1)));
            group.bench_function(&name, |b| {
                b.iter(|| {
                    black_box(
                        planner
                            .plan_with_cache(&start, &goal, &options, &mut HeuristicCache::new(1))
                            .expect("path"),
                    )
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_charts);
criterion_main!(benches);
