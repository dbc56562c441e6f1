//! Planning throughput: latency of whole plans, expansions per second, swath-check cost and
//! memory per state, on a synthetic 500×500 open map with rectangular obstacles.
//!
//! The figures that criterion does not measure (expansions/s as best of 3, ns per swath
//! check, bytes per state, peak heap per plan) are printed before the criterion runs;
//! criterion also times the Grid16 searches behind the expansions-per-second figure
//! (`A*-grid16/warm`). The peak heap is counted by this binary's global allocator over a warm
//! plan (the search's own structures and its result), and divided by the states the search
//! stored. The bundled maps are timed by `benches/crossing.rs`.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use criterion::Criterion;
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::synthetic::{sbpl_like_set, synthetic_set};
use usv_lattice::search::{
    CostModel, FreeSpaceTable, GoalQuery, GridObstacles, HeuristicCache, LatticeGraph,
    LatticeSearch, Obstacles, PoseQuery, Query, Relaxation, SbplCollision, SearchConfig,
    SearchMode,
};

#[path = "support/peak_alloc.rs"]
mod peak_alloc;

use peak_alloc::{PeakAlloc, mib};

#[global_allocator]
static ALLOC: PeakAlloc = PeakAlloc::new();

const SIZE: i32 = 500;

/// 500×500 cells at 1 m: 70 seeded rectangles of 4–30 cells a side, corners kept free.
fn open_map() -> GridObstacles {
    let mut occ = vec![false; (SIZE * SIZE) as usize];
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = |n: i32| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as i32
    };
    for _ in 0..70 {
        let (w, h) = (4 + next(27), 4 + next(27));
        let (c0, r0) = (next(SIZE - w), next(SIZE - h));
        for r in r0..r0 + h {
            for c in c0..c0 + w {
                let near_corner = (c < 40 && r < 40) || (c > SIZE - 40 && r > SIZE - 40);
                if !near_corner {
                    occ[(r * SIZE + c) as usize] = true;
                }
            }
        }
    }
    GridObstacles::new(SIZE, SIZE, 1.0, occ)
}

/// The open map with Nav2-style graded costs around its obstacles (an inflation layer):
/// 252·exp(−0.25·(d − 1)) out to 12 cells from the nearest obstacle cell, 0 beyond.
fn graded_map(map: &GridObstacles) -> GridObstacles {
    let costs = (0..SIZE * SIZE)
        .map(|i| {
            let (c, r) = (i % SIZE, i / SIZE);
            if map.occupied(c, r) {
                254
            } else {
                let d = map.clearance_cells(c, r);
                if d <= 12.0 {
                    (252.0 * (-0.25 * (d - 1.0)).exp()).min(252.0) as u8
                } else {
                    0
                }
            }
        })
        .collect();
    GridObstacles::with_costs(SIZE, SIZE, 1.0, costs)
}

fn query(set: &PrimitiveSet, from: [i32; 3], to: [i32; 3]) -> Query {
    let hs = set.spec.heading_set().unwrap();
    let p = |s: [i32; 3]| {
        PoseQuery::new(
            f64::from(s[0]),
            f64::from(s[1]),
            hs.angle_rad(s[2] as usize),
            set.spec.speeds[0].speed_m_s,
        )
    };
    Query {
        start: p(from),
        goal: GoalQuery::exact(p(to)),
    }
}

struct Case {
    name: &'static str,
    lattice: LatticeGraph,
    table: FreeSpaceTable,
    query: Query,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let synth = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
    let lattice = LatticeGraph::new(&synth, &CostModel::default()).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 12);
    out.push(Case {
        name: "synthetic16/time",
        query: query(&synth, [20, 20, 0], [480, 480, 4]),
        lattice,
        table,
    });
    for headings in ["uniform8", "nonuniform16"] {
        let set = sbpl_like_set(headings, 1.0, 1.0, 0.3, 2.0);
        let lattice = LatticeGraph::new(&set, &CostModel::sbpl(1.0, 2.0)).unwrap();
        let table = FreeSpaceTable::compute(&lattice, 12);
        out.push(Case {
            name: if headings == "uniform8" {
                "sbpl-like8/sbpl-cost"
            } else {
                "sbpl-like16/sbpl-cost"
            },
            query: query(&set, [20, 20, 0], [480, 480, 2]),
            lattice,
            table,
        });
    }
    // SBPL's polygon test on the 16-heading set: the poses' cells price, the swath is the
    // footprint, checked from cell cost 128 (on the binary map never; on the graded one
    // near obstacles).
    let set = sbpl_like_set("nonuniform16", 1.0, 1.0, 0.3, 2.0);
    let mut costs = CostModel::sbpl(1.0, 2.0);
    let centre = |p: &usv_lattice::primitive::Primitive| {
        let mut cells: Vec<[i32; 2]> = p
            .poses
            .iter()
            .map(|q| [q.x_m.round() as i32, q.y_m.round() as i32])
            .collect();
        cells.dedup();
        cells
    };
    if let Some(s) = costs.sbpl.as_mut() {
        s.collision = Some(Arc::new(SbplCollision {
            obstacle_cost: 253,
            inscribed_cost: 253,
            circumscribed_cost: 128,
            centre_cells: set.primitives.iter().map(centre).collect(),
            footprint_cells: set.primitives.iter().map(|p| p.swath.clone()).collect(),
        }));
    }
    let lattice = LatticeGraph::new(&set, &costs).unwrap();
    let table = FreeSpaceTable::compute(&lattice, 12);
    out.push(Case {
        name: "sbpl-like16/sbpl-polygon",
        query: query(&set, [20, 20, 0], [480, 480, 2]),
        lattice,
        table,
    });
    out
}

fn config(mode: SearchMode, table: bool) -> SearchConfig {
    SearchConfig {
        mode,
        use_table: table,
        ..SearchConfig::default()
    }
}

/// Warm A* (table on) on `map`: best of 5 wall time, expansions, cost.
fn warm_plan<O: Obstacles>(
    lattice: &LatticeGraph,
    table: &FreeSpaceTable,
    map: &O,
    q: &Query,
) -> (f64, u64, f64) {
    let planner = LatticeSearch::new(lattice, map)
        .unwrap()
        .with_table(table)
        .unwrap();
    let cfg = config(SearchMode::AStar, true);
    let mut cache = HeuristicCache::default();
    let _ = planner.plan(q, &cfg, &mut cache);
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..5 {
        let t = Instant::now();
        let p = planner.plan(q, &cfg, &mut cache).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(p);
    }
    let p = last.unwrap();
    (best, p.expansions, p.cost)
}

/// The time per expansion of warm A* on the binary map and on its graded twin. With cell
/// cost weight 0 the graded search expands exactly the binary search's states (every
/// multiplier is 1) but reads every swath's costs: the per-expansion overhead of graded
/// maps alone. With weight 2 (and SBPL's rule) the search itself differs.
fn report_graded(map: &GridObstacles, graded: &GridObstacles, cases: &[Case]) {
    println!("== graded costs: the same map with an inflation layer ==");
    for c in cases {
        let (tb, nb, cb) = warm_plan(&c.lattice, &c.table, map, &c.query);
        let per = |t: f64, n: u64| t / n as f64 * 1e9;
        println!(
            "  {:22} binary           : cost {cb:11.2} | warm {:8.2} ms | {nb:7} exp | {:6.1} ns/exp",
            c.name,
            tb * 1e3,
            per(tb, nb)
        );
        if c.lattice.cost_model().sbpl.is_none() {
            let mut zero = c.lattice.cost_model().clone();
            zero.cell_cost.weight = 0.0;
            let set = synthetic_set("nonuniform16", 1.0, 1.0, 0.3, true);
            let l0 = LatticeGraph::new(&set, &zero).unwrap();
            let (t0, n0, c0) = warm_plan(&l0, &c.table, graded, &c.query);
            assert_eq!((n0, c0), (nb, cb), "weight 0 searches as on the binary map");
            println!(
                "  {:22} graded, weight 0 : cost {c0:11.2} | warm {:8.2} ms | {n0:7} exp | {:6.1} ns/exp | {:.3}× binary per expansion",
                c.name,
                t0 * 1e3,
                per(t0, n0),
                per(t0, n0) / per(tb, nb)
            );
        }
        let (tg, ng, cg) = warm_plan(&c.lattice, &c.table, graded, &c.query);
        println!(
            "  {:22} graded           : cost {cg:11.2} | warm {:8.2} ms | {ng:7} exp | {:6.1} ns/exp | {:.3}× binary per expansion (a {:.0}× larger search)",
            c.name,
            tg * 1e3,
            per(tg, ng),
            per(tg, ng) / per(tb, nb),
            ng as f64 / nb as f64
        );
    }
    println!();
}

/// Prints expansions/s (warm 2D heuristic, so the search alone), latency (cold), memory.
fn report(map: &GridObstacles, cases: &[Case]) {
    println!("\n== planning report: {SIZE}×{SIZE} map, start (20,20) → goal (480,480) ==");
    for c in cases {
        let per_state = c.lattice.edges().len() as f64 / c.lattice.local_count() as f64;
        println!(
            "{}: {} primitives ({per_state:.1} per state), table {} KiB, grid k = {:?}",
            c.name,
            c.lattice.edges().len(),
            c.table.size_bytes() / 1024,
            c.lattice.grid_scale()
        );
        for relaxation in [Relaxation::Grid16, Relaxation::Displacements] {
            let Ok(lattice) = c.lattice.clone().with_relaxation(relaxation) else {
                continue;
            };
            let planner = LatticeSearch::new(&lattice, map)
                .unwrap()
                .with_table(&c.table)
                .unwrap();
            for (label, mode, table) in [
                ("A*", SearchMode::AStar, false),
                ("A*", SearchMode::AStar, true),
                ("WA* ε=2", SearchMode::Weighted { epsilon: 2.0 }, true),
                (
                    "ARA* 3→1",
                    SearchMode::Anytime {
                        initial_epsilon: 3.0,
                        decrement: 0.5,
                    },
                    true,
                ),
            ] {
                let cfg = config(mode, table);
                let t0 = Instant::now();
                let cold = planner.plan(&c.query, &cfg, &mut HeuristicCache::default());
                let cold_s = t0.elapsed().as_secs_f64();
                let mut cache = HeuristicCache::default();
                let _ = planner.plan(&c.query, &cfg, &mut cache);
                // Warm: the 2D heuristic is settled; best of 3.
                let mut best = f64::INFINITY;
                let mut last = None;
                let mut peak = 0;
                for _ in 0..3 {
                    let t = Instant::now();
                    let (p, bytes) = ALLOC.measure(|| planner.plan(&c.query, &cfg, &mut cache));
                    best = best.min(t.elapsed().as_secs_f64());
                    last = Some(p);
                    peak = bytes;
                }
                match (cold, last.unwrap()) {
                    (Ok(_), Ok(p)) => println!(
                        "  {:13} {label:9} table={table:5}: cost {:9.2} bound {:.2} | cold {:7.2} ms | \
                         warm {:7.2} ms | {:7} exp {:8} gen | {:5.2} M exp/s warm | {:4.1} B/state | \
                         peak heap {} ({:4.1} B/state)",
                        format!("{relaxation:?}"),
                        p.cost,
                        p.epsilon_bound,
                        cold_s * 1e3,
                        best * 1e3,
                        p.expansions,
                        p.generated,
                        p.expansions as f64 / best / 1e6,
                        p.bytes_per_state(),
                        mib(peak),
                        peak as f64 / p.states_stored.max(1) as f64
                    ),
                    (a, b) => println!("  {label} table={table}: {a:?} / {b:?}"),
                }
            }
        }
    }
    // Swath checks: every primitive of the first case at 200k cells, full walk and with the
    // clearance early-out, as the search does it.
    let c = &cases[0];
    let edges = c.lattice.edges();
    let span = i64::from(SIZE - 80);
    let cells: Vec<[i32; 2]> = (0..200_000i64)
        .map(|i| {
            [
                40 + ((i * 7919) % span) as i32,
                40 + ((i * 104_729) % span) as i32,
            ]
        })
        .collect();
    let t = Instant::now();
    let mut free = 0u64;
    let mut walked_cells = 0u64;
    for &[col, row] in &cells {
        for e in edges {
            let sw = c.lattice.swath(e);
            walked_cells += sw.len() as u64;
            free += u64::from(map.cells_free(col, row, sw));
        }
    }
    let full = t.elapsed().as_secs_f64();
    let n = (cells.len() * edges.len()) as f64;
    let t = Instant::now();
    let mut free2 = 0u64;
    for &[col, row] in &cells {
        let cl = map.clearance_cells(col, row);
        for e in edges {
            free2 += u64::from(cl > e.reach || map.cells_free(col, row, c.lattice.swath(e)));
        }
    }
    let early = t.elapsed().as_secs_f64();
    assert_eq!(black_box(free), black_box(free2));
    println!(
        "swath check ({}, {:.1} cells/swath avg): {:.1} ns full walk, {:.1} ns with early-out ({:.2} ns/cell)",
        c.name,
        walked_cells as f64 / n,
        full / n * 1e9,
        early / n * 1e9,
        full / walked_cells as f64 * 1e9
    );
    println!();
}

/// Times plans of the case's query, each with a new heuristic cache (`cold`) or with one
/// that a first plan has settled (`warm`).
fn bench_plan<O: Obstacles>(
    crit: &mut Criterion,
    name: &str,
    planner: &LatticeSearch<'_, O>,
    query: &Query,
    cfg: &SearchConfig,
    warm: bool,
) {
    let mut cache = HeuristicCache::default();
    if warm {
        let _ = planner.plan(query, cfg, &mut cache);
    }
    crit.bench_function(name, |b| {
        b.iter(|| {
            if !warm {
                cache = HeuristicCache::default();
            }
            black_box(
                planner
                    .plan(black_box(query), cfg, &mut cache)
                    .unwrap()
                    .cost,
            )
        })
    });
}

fn main() {
    let map = open_map();
    let graded = graded_map(&map);
    let cases = cases();
    report(&map, &cases);
    report_graded(&map, &graded, &cases);
    let mut crit = Criterion::default().configure_from_args().sample_size(10);
    for c in &cases {
        let planner = LatticeSearch::new(&c.lattice, &map)
            .unwrap()
            .with_table(&c.table)
            .unwrap();
        let (q, name) = (&c.query, c.name);
        let cfg = config(SearchMode::AStar, true);
        bench_plan(
            &mut crit,
            &format!("plan/{name}/A*/cold"),
            &planner,
            q,
            &cfg,
            false,
        );
        bench_plan(
            &mut crit,
            &format!("plan/{name}/A*/warm"),
            &planner,
            q,
            &cfg,
            true,
        );
        // The expansions-per-second figure: the large search that the 16-connected grid
        // heuristic leaves, warm (its 2D heuristic settled), without the table.
        if let Ok(grid16) = c.lattice.clone().with_relaxation(Relaxation::Grid16) {
            let grid16 = LatticeSearch::new(&grid16, &map).unwrap();
            let cfg = config(SearchMode::AStar, false);
            let name = format!("plan/{name}/A*-grid16/warm");
            bench_plan(&mut crit, &name, &grid16, q, &cfg, true);
        }
        let graded_planner = LatticeSearch::new(&c.lattice, &graded)
            .unwrap()
            .with_table(&c.table)
            .unwrap();
        bench_plan(
            &mut crit,
            &format!("plan/{name}/graded/A*/warm"),
            &graded_planner,
            q,
            &cfg,
            true,
        );
        let wcfg = config(SearchMode::Weighted { epsilon: 2.0 }, true);
        bench_plan(
            &mut crit,
            &format!("plan/{name}/WA*2/cold"),
            &planner,
            q,
            &wcfg,
            false,
        );
    }
    crit.final_summary();
}
