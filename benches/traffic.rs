//! Planning among traffic: every encounter case of `scenarios/encounters/` (the 22 Imazu
//! problems and the five canonical encounters), planned from its start among its targets'
//! constant-velocity predictions with the shipped gunnerus set and the default traffic
//! options. `cargo bench --bench traffic`.
//!
//! Before the criterion runs, each case prints its plan: planning time, expansions, states
//! stored, cost (in full: it must not change with the search's speed-ups) and the overhead
//! over the static plan. Criterion then times the three-target cases (Imazu 12–22), each a
//! full plan from the start: the hardest replan of a closed-loop run (the whole encounter
//! still ahead).
//!
//! Then the replans a closed loop really makes: each three-target case is sailed as
//! `usv encounters --closed-loop` sails it (the 6-DOF model and the path follower,
//! replanning every 5 s from the stitched state among the targets predicted from their
//! state then), and every replan's planning time (wall, the whole `plan_in_traffic` call)
//! and expansions are recorded: a table per case (replans, median and largest ms, median
//! and largest expansions) and the median over all of them. Criterion then times the
//! replan of median expansions (`traffic/closed_loop_median_replan`).
//!
//! `TRAFFIC_TABLE_ONLY=1` prints the tables alone; `TRAFFIC_CASE=imazu_1` keeps the cases
//! whose name holds it; `TRAFFIC_NO_CLOSED_LOOP=1` skips the closed loop.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};

use usv_engine::dynamics::{Model, Vessel};
use usv_engine::encounters::{AmongTraffic, Case, CasePlanner, SuiteOptions, sail_among};
use usv_engine::files::load_map;
use usv_engine::traffic::Traffic;
use usv_engine::{MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions};

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// One replan of a closed-loop run: its query and what it cost.
#[derive(Clone)]
struct Replan {
    case: String,
    start: MapPose,
    traffic: Traffic,
    start_time_s: f64,
    wall_ms: f64,
    expansions: Option<u64>,
}

/// The suite's planner among traffic, recording every replan.
struct Recording {
    inner: AmongTraffic,
    case: String,
    log: Mutex<Vec<Replan>>,
}

impl CasePlanner for Recording {
    fn plan(
        &self,
        planner: &Planner,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
    ) -> usv_engine::Result<PlannedPath> {
        let t0 = Instant::now();
        let out = self.inner.plan(planner, start, goal, traffic, start_time_s);
        let wall_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.log.lock().expect("log").push(Replan {
            case: self.case.clone(),
            start: *start,
            traffic: traffic.clone(),
            start_time_s,
            wall_ms,
            expansions: out.as_ref().ok().map(|p| p.expansions),
        });
        out
    }
    fn name(&self) -> &'static str {
        self.inner.name()
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench_traffic(c: &mut Criterion) {
    let set =
        usv_engine::files::read_file(&data("primitives/gunnerus.usvp"), None).expect("shipped set");
    let cases = Case::load_dir(&data("scenarios/encounters")).expect("encounter cases");
    let map = load_map(&cases[0].map_path, None).expect("open-water map");
    let planner = Planner::new(map.clone(), set, &PlannerOptions::default()).expect("planner");
    let options = PlanOptions::default();
    let table_only = std::env::var_os("TRAFFIC_TABLE_ONLY").is_some();
    let closed_loop = std::env::var_os("TRAFFIC_NO_CLOSED_LOOP").is_none();
    let only = std::env::var("TRAFFIC_CASE").unwrap_or_default();
    let mut group = c.benchmark_group("traffic");
    group.sample_size(10);
    println!("| case | targets | planning ms | expansions | states | cost s | overhead % |");
    println!("|---|---|---|---|---|---|---|");
    let mut three: Vec<(&Case, PlannedPath)> = Vec::new();
    for case in cases.iter().filter(|c| c.name.contains(&only)) {
        let traffic = case.prediction_at(0.0);
        let plan =
            |p: &Planner| p.plan_in_traffic(&case.start, &case.goal, &traffic, 0.0, &options);
        let static_plan = planner
            .plan(&case.start, &case.goal, &options)
            .expect("static plan");
        match plan(&planner) {
            Ok(p) => {
                println!(
                    "| {} | {} | {:.1} | {} | {} | {} | {:.1} |",
                    case.name,
                    traffic.targets.len(),
                    p.path.planning_time_s * 1e3,
                    p.path.expansions,
                    p.path.states_stored,
                    p.path.cost,
                    100.0 * (p.path.duration_s - static_plan.duration_s) / static_plan.duration_s,
                );
                if traffic.targets.len() >= 3 {
                    three.push((case, p.path));
                }
            }
            Err(e) => println!(
                "| {} | {} | – | – | – | – | {e} |",
                case.name,
                traffic.targets.len()
            ),
        }
        if table_only || traffic.targets.len() < 3 {
            continue;
        }
        group.measurement_time(Duration::from_secs(3));
        group.warm_up_time(Duration::from_millis(500));
        group.bench_function(&case.name, |b| b.iter(|| black_box(plan(&planner))));
    }
    if closed_loop && !three.is_empty() {
        let model = Model::new(Vessel::gunnerus()).expect("gunnerus model");
        let suite = SuiteOptions {
            closed_loop: true,
            ..SuiteOptions::default()
        };
        println!();
        println!(
            "| case (closed loop) | replans found/tried | median ms | max ms | median expansions | max expansions | collisions |"
        );
        println!("|---|---|---|---|---|---|---|");
        let mut all: Vec<Replan> = Vec::new();
        for (case, plan) in &three {
            let recording = Recording {
                inner: AmongTraffic::default(),
                case: case.name.clone(),
                log: Mutex::new(Vec::new()),
            };
            let sailed = sail_among(case, &planner, &recording, &model, &map, &suite, plan)
                .expect("closed-loop sail");
            let log = recording.log.into_inner().expect("log");
            let found: Vec<u64> = log.iter().filter_map(|r| r.expansions).collect();
            println!(
                "| {} | {}/{} | {:.1} | {:.1} | {} | {} | {} |",
                case.name,
                found.len(),
                log.len(),
                median(log.iter().map(|r| r.wall_ms).collect()),
                log.iter().map(|r| r.wall_ms).fold(0.0, f64::max),
                median(found.iter().map(|&e| e as f64).collect()),
                found.iter().copied().max().unwrap_or(0),
                sailed.result.collisions,
            );
            all.extend(log);
        }
        let found: Vec<f64> = all
            .iter()
            .filter_map(|r| r.expansions.map(|e| e as f64))
            .collect();
        println!(
            "\nall {} closed-loop replans of the three-target cases: median {:.1} ms, median {} expansions",
            all.len(),
            median(all.iter().map(|r| r.wall_ms).collect()),
            median(found.clone()),
        );
        // The replan of median expansions (the lower median), timed by criterion.
        let mut by_expansions: Vec<&Replan> =
            all.iter().filter(|r| r.expansions.is_some()).collect();
        by_expansions.sort_by_key(|r| (r.expansions, r.case.clone()));
        if let Some(r) = by_expansions
            .get(by_expansions.len().saturating_sub(1) / 2)
            .copied()
            .filter(|_| !table_only)
        {
            let (case, _) = three
                .iter()
                .find(|(c, _)| c.name == r.case)
                .expect("its case");
            println!(
                "criterion: traffic/closed_loop_median_replan is {} at t = {:.1} s ({} expansions)",
                r.case,
                r.start_time_s,
                r.expansions.unwrap_or(0)
            );
            group.bench_function("closed_loop_median_replan", |b| {
                b.iter(|| {
                    black_box(planner.plan_in_traffic(
                        &r.start,
                        &case.goal,
                        &r.traffic,
                        r.start_time_s,
                        &options,
                    ))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_traffic);
criterion_main!(benches);
