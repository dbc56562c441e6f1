//! How well the search keeps its time budget and how fast it honours cancellation, on a
//! large generated map: 2 km × 2 km at 1 m (4 million cells) with seeded islands, the
//! shipped `gunnerus` set, corner to corner. `cargo bench --bench budgets`.
//!
//! Before the criterion runs it prints, per search mode (A*, weighted A* ε = 2, ARA* from
//! ε = 3) and time limit, the overshoot (when `plan` returned minus the limit) over repeated
//! plans: *cold* with a new goal heuristic each time (so short limits end in the 2D
//! heuristic's Dijkstra over the map, the set-up phase) and *warm* with the goal heuristic
//! kept (the limit ends in the search); then the latency from raising the cancellation flag
//! (from another thread) to `plan` returning, in the set-up and in the search, and in the
//! phases around it: reading the shipped set, `Planner::new` on this map, sailing the
//! bundled crossing, reading maps (this map as a ROS map with a cost image, and an
//! 8000 × 8000 PGM), and the encounter suite (flag raised at seeded offsets into each
//! phase). Criterion then
//! times the overshoot of a 50 ms limit per mode (`iter_custom`: the time it reports is the
//! overshoot alone).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use criterion::{Criterion, SamplingMode};

use usv_engine::apf::{self, ApfOptions};
use usv_engine::dynamics::{Model, Vessel};
use usv_engine::files::{SbplProblem, load_map_cancellable, read_file, read_file_cancellable};
use usv_engine::follow::{self, FollowOptions};
use usv_engine::lattice::cancel::Cancel;
use usv_engine::lattice::format::SbplFootprint;
use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_engine::lattice::search::HeuristicCache;
use usv_engine::sweep::Sweep;
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};

const SIDE: u32 = 2000;

/// Round islands (radius 8-60 m) at seeded places, clear of the start and goal corners.
fn island_map(seed: u64) -> OccupancyMap {
    let n = SIDE as usize;
    let mut cells = vec![Occupancy::Free; n * n];
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 33) as f64 / f64::from(1u32 << 31)
    };
    for _ in 0..220 {
        let (cx, cy, r) = (next() * 2000.0, next() * 2000.0, 8.0 + next() * 52.0);
        let clear = |x: f64, y: f64| (x - cx).hypot(y - cy) > r + 120.0;
        if !clear(100.0, 100.0) || !clear(1900.0, 1900.0) {
            continue;
        }
        let (x0, x1) = ((cx - r).max(0.0) as usize, ((cx + r) as usize).min(n - 1));
        let (y0, y1) = ((cy - r).max(0.0) as usize, ((cy + r) as usize).min(n - 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                if (x as f64 + 0.5 - cx).hypot(y as f64 + 0.5 - cy) <= r {
                    cells[y * n + x] = Occupancy::Occupied;
                }
            }
        }
    }
    OccupancyMap::from_cells(SIDE, SIDE, 1.0, Origin::new(0.0, 0.0), cells).expect("map")
}

fn pose(x_m: f64, y_m: f64) -> MapPose {
    MapPose {
        x_m,
        y_m,
        heading_rad: std::f64::consts::FRAC_PI_4,
        speed_m_s: 0.0,
    }
}

fn modes() -> [(&'static str, PlanOptions); 3] {
    let base = PlanOptions::default();
    [
        ("A*", base.clone()),
        (
            "weighted A* (ε 2)",
            PlanOptions {
                epsilon: 2.0,
                ..base.clone()
            },
        ),
        (
            "ARA* (ε 3 → 1)",
            PlanOptions {
                epsilon: 3.0,
                anytime: true,
                ..base
            },
        ),
    ]
}

struct Setup {
    planner: Planner,
    start: MapPose,
    goal: MapPose,
}

impl Setup {
    /// Plans once under `options`; returns the wall time of the call and whether a path
    /// came back.
    fn timed(&self, options: &PlanOptions, cache: &mut HeuristicCache) -> (Duration, bool) {
        let t0 = Instant::now();
        let r = self
            .planner
            .plan_with_cache(&self.start, &self.goal, options, cache);
        (t0.elapsed(), r.is_ok())
    }

    /// The overshoot (ms, negative if it returned early) of a plan limited to `limit`.
    fn overshoot_ms(
        &self,
        options: &PlanOptions,
        limit: Duration,
        cache: &mut HeuristicCache,
    ) -> (f64, bool) {
        let options = PlanOptions {
            time_limit_s: Some(limit.as_secs_f64()),
            ..options.clone()
        };
        let (t, found) = self.timed(&options, cache);
        ((t.as_secs_f64() - limit.as_secs_f64()) * 1e3, found)
    }

    /// Raises the flag `after` the call starts, from another thread; the latency (ms) from
    /// raising it to the call's return.
    fn cancel_latency_ms(
        &self,
        options: &PlanOptions,
        after: Duration,
        cache: &mut HeuristicCache,
    ) -> f64 {
        let flag = Arc::new(AtomicBool::new(false));
        let options = PlanOptions {
            cancel: Some(flag.clone()),
            ..options.clone()
        };
        std::thread::scope(|scope| {
            let raiser = scope.spawn(|| {
                std::thread::sleep(after);
                flag.store(true, Ordering::Relaxed);
                Instant::now()
            });
            let r = self
                .planner
                .plan_with_cache(&self.start, &self.goal, &options, cache);
            let returned = Instant::now();
            let raised = raiser.join().expect("raiser");
            // A plan that finished before the flag has no latency to report.
            if r.is_ok() && returned < raised {
                return f64::NAN;
            }
            returned.saturating_duration_since(raised).as_secs_f64() * 1e3
        })
    }
}

fn summary(mut v: Vec<f64>) -> String {
    let all = v.len();
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return "–".into();
    }
    v.sort_by(f64::total_cmp);
    // Calls that finished before the flag have no latency.
    let finished = if v.len() < all {
        format!(" ({} of {all} cancelled)", v.len())
    } else {
        String::new()
    };
    format!(
        "median {:6.2} ms, max {:6.2} ms{finished}",
        v[v.len() / 2],
        v[v.len() - 1]
    )
}

const SAMPLES: usize = 12;

fn report(setup: &Setup) {
    println!("\n== time budget: overshoot (returned at − limit), {SAMPLES} plans each ==");
    for (name, options) in modes() {
        for limit_ms in [10u64, 50, 200, 1000] {
            let limit = Duration::from_millis(limit_ms);
            for warm in [false, true] {
                let mut cache = HeuristicCache::new(1);
                if warm {
                    // Settle the goal heuristic fully first (an unlimited plan would take
                    // minutes: a long limit settles enough of it).
                    setup.overshoot_ms(&options, Duration::from_secs(3), &mut cache);
                }
                let mut found = 0;
                let v: Vec<f64> = (0..SAMPLES)
                    .map(|_| {
                        if !warm {
                            cache = HeuristicCache::new(1);
                        }
                        let (o, f) = setup.overshoot_ms(&options, limit, &mut cache);
                        found += usize::from(f);
                        o
                    })
                    .collect();
                println!(
                    "{name:18} limit {limit_ms:5} ms {:4}: {} ({found}/{SAMPLES} with a path)",
                    if warm { "warm" } else { "cold" },
                    summary(v)
                );
            }
        }
    }
    println!(
        "\n== cancellation: flag raised by another thread → plan returned, {SAMPLES} plans each =="
    );
    for (name, options) in modes() {
        let cold: Vec<f64> = (0..SAMPLES)
            .map(|_| {
                setup.cancel_latency_ms(
                    &options,
                    Duration::from_millis(5),
                    &mut HeuristicCache::new(1),
                )
            })
            .collect();
        let mut cache = HeuristicCache::new(1);
        setup.overshoot_ms(&options, Duration::from_secs(3), &mut cache);
        // raised half-way through a warm plan: a fixed offset outlived the faster searches
        let started = Instant::now();
        let _ = setup
            .planner
            .plan_with_cache(&setup.start, &setup.goal, &options, &mut cache);
        let half = started.elapsed() / 2;
        let warm: Vec<f64> = (0..SAMPLES)
            .map(|_| setup.cancel_latency_ms(&options, half, &mut cache))
            .collect();
        println!(
            "{name:18} in the set-up (5 ms): {}; in the search (at {:.0} ms, half a warm plan): {}",
            summary(cold),
            half.as_secs_f64() * 1e3,
            summary(warm)
        );
    }
}

/// The latency (ms) from raising the flag `after` the call starts (from another thread)
/// to `call` returning; NaN if the call finished before the flag (nothing to measure).
fn phase_latency_ms(after: Duration, call: impl FnOnce(&Arc<AtomicBool>) -> bool) -> f64 {
    let flag = Arc::new(AtomicBool::new(false));
    std::thread::scope(|scope| {
        let raiser = scope.spawn(|| {
            std::thread::sleep(after);
            flag.store(true, Ordering::Relaxed);
            Instant::now()
        });
        let cancelled = call(&flag);
        let returned = Instant::now();
        let raised = raiser.join().expect("raiser");
        if !cancelled {
            return f64::NAN;
        }
        returned.saturating_duration_since(raised).as_secs_f64() * 1e3
    })
}

/// Seeded offsets in `[lo, hi)` ms, so the flag falls anywhere in a phase.
fn offsets(seed: u64, lo_ms: f64, hi_ms: f64, n: usize) -> Vec<Duration> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            Duration::from_secs_f64((lo_ms + u * (hi_ms - lo_ms)) / 1e3)
        })
        .collect()
}

/// Cancellation latency of the phases before and after the search: reading the shipped
/// set, preparing a planner on the island map, and sailing the bundled crossing.
fn report_phases(set_path: &std::path::Path, map: &OccupancyMap) {
    println!(
        "\n== cancellation per phase: flag raised by another thread at a seeded offset → call returned, {SAMPLES} calls each =="
    );
    let reading: Vec<f64> = offsets(1, 0.0, 30.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                read_file_cancellable(set_path, None, Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "reading gunnerus.usvp (offset 0-30 ms): {}",
        summary(reading)
    );
    let set = read_file(set_path, None).expect("shipped set");
    let preparing: Vec<f64> = offsets(2, 0.0, 200.0, SAMPLES)
        .into_iter()
        .map(|after| {
            let (map, set) = (map.clone(), set.clone());
            phase_latency_ms(after, |flag| {
                Planner::new_cancellable(map, set, &PlannerOptions::default(), Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "Planner::new on the {SIDE} × {SIDE} map (offset 0-200 ms): {}",
        summary(preparing)
    );
    let s = usv_engine::bundled::crossing().expect("bundled crossing");
    let plain = s.map.clone();
    let planner = Planner::new(s.map, s.primitives, &PlannerOptions::default()).expect("planner");
    let plan = planner
        .plan(&s.start, &s.goal, &PlanOptions::default())
        .expect("crossing plan");
    let model = Model::new(Vessel::gunnerus()).expect("model");
    let sailing: Vec<f64> = offsets(3, 0.0, 50.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                let options = FollowOptions {
                    cancel: Some(flag.clone()),
                    ..FollowOptions::default()
                };
                follow::sail_planned(
                    &model,
                    &planner,
                    &PlannerOptions::default(),
                    &PlanOptions::default(),
                    &plan,
                    s.goal,
                    &plain,
                    &options,
                )
                .is_err()
            })
        })
        .collect();
    println!(
        "sailing the crossing, closed loop (offset 0-50 ms): {}",
        summary(sailing)
    );
    report_reading_and_suite(map);
}

/// Cancellation latency of reading a map (the island map as a ROS map with a graded cost
/// image, an 8000 × 8000 PGM) and of the encounter suite.
fn report_reading_and_suite(map: &OccupancyMap) {
    let dir = std::env::temp_dir().join(format!("usv-bench-budgets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let costs: Vec<u8> = map
        .costs()
        .iter()
        .enumerate()
        .map(|(i, &c)| if c == 0 { (i % 97) as u8 } else { c })
        .collect();
    let graded = OccupancyMap::from_costs(map.width(), map.height(), 1.0, Origin::default(), costs)
        .expect("graded map");
    let yaml = dir.join("islands.yaml");
    graded.save_ros_yaml(&yaml).expect("map written");
    let ros: Vec<f64> = offsets(4, 0.0, 60.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                load_map_cancellable(&yaml, None, None, Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "reading the {SIDE} × {SIDE} map as ROS YAML + PNG + cost PNG (offset 0-60 ms): {}",
        summary(ros)
    );
    let side = 8000usize;
    let mut pgm = format!("P5\n{side} {side}\n255\n").into_bytes();
    pgm.extend((0..side * side).map(|i| {
        if (i / 131 + i / side).is_multiple_of(7) {
            0u8
        } else {
            254
        }
    }));
    let pgm_path = dir.join("large.pgm");
    std::fs::write(&pgm_path, &pgm).expect("pgm written");
    drop(pgm);
    let large: Vec<f64> = offsets(5, 0.0, 200.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                load_map_cancellable(&pgm_path, Some(1.0), None, Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "reading an {side} × {side} PGM (offset 0-200 ms): {}",
        summary(large)
    );
    report_loading(&dir, &graded);
    std::fs::remove_dir_all(&dir).expect("temp dir removed");
    let cases = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/encounters");
    let set = usv_engine::bundled::gunnerus_primitives().expect("shipped set");
    let suite: Vec<f64> = offsets(6, 0.0, 1000.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                let plan = PlanOptions {
                    cancel: Some(flag.clone()),
                    ..PlanOptions::default()
                };
                let among = usv_engine::encounters::AmongTraffic { options: plan };
                let options = usv_engine::encounters::SuiteOptions {
                    cancel: Some(flag.clone()),
                    ..Default::default()
                };
                usv_engine::encounters::run_dir(&cases, &set, &among, &options).is_err()
            })
        })
        .collect();
    println!(
        "the encounter suite, plans among traffic (offset 0-1000 ms): {}",
        summary(suite)
    );
}

/// Cancellation latency of the loading phases and passes polled since: an interlaced PNG,
/// `Planner::new` on the graded map (its cost layer), a sweep naming the large PGM (in
/// `dir`), an SBPL environment of 3000 × 3000 cells, and the potential field's descent.
fn report_loading(dir: &std::path::Path, graded: &OccupancyMap) {
    let side = 4000usize;
    let px: Vec<u8> = (0..side * side)
        .map(|i| {
            if (i / 97 + i / side).is_multiple_of(9) {
                0
            } else {
                254
            }
        })
        .collect();
    let png = dir.join("interlaced.png");
    std::fs::write(
        &png,
        usv_engine::lattice::map::interlaced_png::interlaced_grey_png(side, side, &px),
    )
    .expect("png written");
    drop(px);
    let interlaced: Vec<f64> = offsets(7, 0.0, 150.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                load_map_cancellable(&png, Some(1.0), None, Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "reading a {side} × {side} interlaced PNG (offset 0-150 ms): {}",
        summary(interlaced)
    );
    let set = usv_engine::bundled::gunnerus_primitives().expect("shipped set");
    let costed: Vec<f64> = offsets(8, 0.0, 300.0, SAMPLES)
        .into_iter()
        .map(|after| {
            let (map, set) = (graded.clone(), set.clone());
            phase_latency_ms(after, |flag| {
                Planner::new_cancellable(map, set, &PlannerOptions::default(), Some(flag)).is_err()
            })
        })
        .collect();
    println!(
        "Planner::new on the graded {SIDE} × {SIDE} map, its cost layer (offset 0-300 ms): {}",
        summary(costed)
    );
    let sweep = dir.join("large.toml");
    std::fs::write(
        &sweep,
        "seed = 1\n[[map]]\npath = \"large.pgm\"\nresolution_m = 1.0\n\
         [scenarios.random]\npairs_per_map = 1\nseparation_m = 100.0\n",
    )
    .expect("sweep written");
    let sweeping: Vec<f64> = offsets(9, 0.0, 200.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                Sweep::load_cancellable(&sweep, Cancel::new(Some(flag))).is_err()
            })
        })
        .collect();
    println!(
        "Sweep::load of a sweep naming the 8000 × 8000 PGM (offset 0-200 ms): {}",
        summary(sweeping)
    );
    let n = 3000usize;
    let mut cfg = format!(
        "discretization(cells): {n} {n}\nobsthresh: 1\ncost_inscribed_thresh: 1\n\
         cost_possibly_circumscribed_thresh: 0\ncellsize(meters): 0.025\n\
         nominalvel(mpersecs): 1.0\ntimetoturn45degsinplace(secs): 2.0\n\
         start(meters,rads): 0.11 0.11 0\nend(meters,rads): 9.5 9.5 0\nenvironment:\n"
    );
    for r in 0..n {
        cfg.extend((0..n).map(|c| {
            if (c / 40 + r / 40).is_multiple_of(7) {
                "1 "
            } else {
                "0 "
            }
        }));
        cfg.push('\n');
    }
    let cfg_path = dir.join("large.cfg");
    std::fs::write(&cfg_path, cfg).expect("cfg written");
    let mprim = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/usv-lattice/tests/data/sbpl_pr2.mprim");
    let sbpl: Vec<f64> = offsets(10, 0.0, 300.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                let point = SbplFootprint::Point;
                let cancel = Cancel::new(Some(flag));
                SbplProblem::load_cancellable(&cfg_path, &mprim, point, None, cancel).is_err()
            })
        })
        .collect();
    println!(
        "SbplProblem::load of a {n} × {n} environment (offset 0-300 ms): {}",
        summary(sbpl)
    );
    let water = OccupancyMap::filled(SIDE, SIDE, 1.0, Origin::default(), Occupancy::Free)
        .expect("open water");
    let options = ApfOptions {
        step_m: 0.001,
        max_steps: 10_000_000,
        stuck_window: 10_000_000,
        stuck_progress_m: 0.0,
        ..ApfOptions::default()
    };
    let descending: Vec<f64> = offsets(11, 0.0, 300.0, SAMPLES)
        .into_iter()
        .map(|after| {
            phase_latency_ms(after, |flag| {
                let (start, goal) = (pose(1.0, 1.0), pose(1999.0, 1999.0));
                let cancel = Cancel::new(Some(flag));
                apf::plan_on_map_cancellable(&water, &start, &goal, &options, cancel).is_err()
            })
        })
        .collect();
    println!(
        "the potential field's descent, 1 mm steps across open water (offset 0-300 ms): {}",
        summary(descending)
    );
}

fn main() {
    let set = read_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("primitives/gunnerus.usvp"),
        None,
    )
    .expect("shipped set");
    let map = island_map(2026);
    report_phases(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("primitives/gunnerus.usvp"),
        &map,
    );
    let t0 = Instant::now();
    let planner = Planner::new(map, set, &PlannerOptions::default()).expect("planner");
    println!(
        "planner on the {SIDE} × {SIDE} map ready in {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    let setup = Setup {
        planner,
        start: pose(100.0, 100.0),
        goal: pose(1900.0, 1900.0),
    };
    report(&setup);

    let mut crit = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut group = crit.benchmark_group("budgets");
    group.sampling_mode(SamplingMode::Flat);
    for (name, options) in modes() {
        let id = format!("overshoot of a 50 ms limit, cold/{name}");
        group.bench_function(id, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let mut cache = HeuristicCache::new(1);
                    let limit = Duration::from_millis(50);
                    let opts = PlanOptions {
                        time_limit_s: Some(limit.as_secs_f64()),
                        ..options.clone()
                    };
                    let (t, _) = setup.timed(&opts, &mut cache);
                    total += t.saturating_sub(limit);
                }
                total
            })
        });
    }
    group.finish();
    crit.final_summary();
}
