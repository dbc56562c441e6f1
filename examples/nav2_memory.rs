//! What Nav2's cost rule costs in memory: the same (x, y, θ) set planned with its own (time)
//! costs and under `--nav2-cost`, on the bundled harbour map and on a seeded 2 km × 2 km
//! chart with round islands (corner to corner). Nav2's rule splits every local state in
//! three incoming-turn classes (see the lattice's `nav2_cost` module), so it stores more
//! states and indexes more edges. Prints, per map and rule: expansions, states stored, the
//! search's structures (`search_memory_bytes`), the peak heap of one cold plan (the goal
//! heuristic built; counted by this binary's global allocator over the plan alone) and of
//! building the planner (lattice, map, distance field).
//!
//! ```sh
//! cargo run --example nav2_memory
//! ```
//!
//! Counts and bytes do not depend on the machine or its load.

use usv_engine::cost::nav2_cost_model;
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::lattice::search::synthetic::sbpl_like_set;
use usv_engine::lattice::search::{
    CellCostRule, CostModel, HeuristicCache, LatticeGraph, Nav2Cost,
};
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};

#[path = "../benches/support/peak_alloc.rs"]
mod peak_alloc;

use peak_alloc::{PeakAlloc, mib};

#[global_allocator]
static ALLOC: PeakAlloc = PeakAlloc::new();

/// `side_m` × `side_m` cells at 1 m with seeded round islands (15–150 m), none within 250 m
/// of the corners the route joins.
fn chart(side_m: u32, seed: u64) -> OccupancyMap {
    let far = f64::from(side_m) - 100.0;
    usv_engine::lattice::map::scenes::seeded_chart(side_m, seed, &[[100.0, 100.0], [far, far]])
}

fn pose(x_m: f64, y_m: f64, heading_deg: f64) -> MapPose {
    MapPose {
        x_m,
        y_m,
        heading_rad: heading_deg.to_radians(),
        speed_m_s: 1.0,
    }
}

fn main() {
    let harbour =
        OccupancyMap::load_ros_yaml(concat!(env!("CARGO_MANIFEST_DIR"), "/maps/harbour.yaml"))
            .expect("bundled map");
    let cases = [
        (
            "harbour (600 × 500)",
            harbour,
            pose(480.0, 430.0, -135.0),
            pose(220.0, 150.0, -90.0),
        ),
        (
            "chart 2 km (2000 × 2000)",
            chart(2000, 0x5eed_2024),
            pose(1900.0, 1900.0, -135.0),
            pose(100.0, 100.0, -135.0),
        ),
    ];
    // SBPL-like 16-heading (x, y, θ) set at 1 m: 7 primitives a heading, 1 m/s.
    let set = sbpl_like_set("nonuniform16", 1.0, 1.0, 0.3, 2.0);
    println!(
        "| map | rule | local states | edges | expansions | states stored | search structures (B) | B / state | peak heap, cold plan (B) | peak heap, planner (B) | cost |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, map, start, goal) in cases {
        for (rule, nav2) in [("time", None), ("nav2", Some(Nav2Cost::default()))] {
            let costs = match &nav2 {
                None => CostModel::default(),
                Some(n) => {
                    nav2_cost_model(&set, n, CellCostRule::default()).expect("an (x, y, θ) set")
                }
            };
            let lattice = LatticeGraph::new(&set, &costs).expect("lattice");
            let options = PlannerOptions {
                nav2,
                ..PlannerOptions::default()
            };
            let (planner, planner_heap) = ALLOC
                .measure(|| Planner::new(map.clone(), set.clone(), &options).expect("planner"));
            let (locals, edges) = (lattice.local_count(), lattice.edges().len());
            let (path, heap) = ALLOC.measure(|| {
                let mut cache = HeuristicCache::default();
                planner
                    .plan_with_cache(&start, &goal, &PlanOptions::default(), &mut cache)
                    .expect("a plan")
            });
            println!(
                "| {name} | {rule} | {locals} | {edges} | {} | {} | {} | {:.1} | {heap} ({}) | {planner_heap} | {:.2} |",
                path.expansions,
                path.states_stored,
                path.search_memory_bytes,
                path.search_memory_bytes as f64 / path.states_stored as f64,
                mib(heap),
                path.cost
            );
        }
    }
}
