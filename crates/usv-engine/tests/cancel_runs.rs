//! Cancellation of the reading of a map and of the runs made of many plans (the encounter
//! suite, a sweep, the planner comparison, the seaworthiness suite): the flag raised before
//! the call, or raised mid-way by the run's own callback (deterministic whatever the
//! machine's load), stops with the cancelled error naming the phase and writes nothing
//! more; not raised, the run gives its full answer. Behaviour only, never timing.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use usv_engine::dynamics::model::Model;
use usv_engine::dynamics::vessel::Vessel;
use usv_engine::encounters::{Case, IgnoreTraffic, SuiteOptions, run_suite};
use usv_engine::files::{load_map, load_map_cancellable};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::sweep::{RunOptions, Sweep};
use usv_engine::{Error, ErrorKind, Planner, PlannerOptions, bundled};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("usv-cancel-runs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn assert_cancelled(e: &Error, during: &str) {
    assert!(
        matches!(e, Error::Cancelled { during: d } if *d == during),
        "{e}"
    );
    assert_eq!(e.kind(), ErrorKind::Cancelled);
}

#[test]
fn reading_a_map_is_cancelled_when_raised_and_unchanged_when_not() {
    let yaml = data("maps/harbour.yaml");
    let raised = AtomicBool::new(true);
    let e = load_map_cancellable(&yaml, None, None, Some(&raised)).unwrap_err();
    assert_cancelled(&e, "reading the map");
    let lowered = AtomicBool::new(false);
    let read = load_map_cancellable(&yaml, None, None, Some(&lowered)).unwrap();
    assert_eq!(read, load_map(&yaml, None).unwrap());
}

#[test]
fn a_large_map_raised_from_another_thread_is_cancelled_or_read_whole() {
    // 3000 × 3000 cells of a generated PGM; whenever the raise lands, the answer is the
    // cancelled error or the whole map, never a part of it.
    let (w, h) = (3000usize, 3000usize);
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    bytes.extend((0..w * h).map(|i| if (i / 97 + i / w) % 5 == 0 { 0u8 } else { 254 }));
    let dir = temp_dir("map");
    let path = dir.join("large.pgm");
    std::fs::write(&path, &bytes).unwrap();
    let plain = load_map(&path, Some(1.0)).unwrap();
    for _ in 0..3 {
        let flag = Arc::new(AtomicBool::new(false));
        let raiser = {
            let flag = flag.clone();
            std::thread::spawn(move || flag.store(true, Ordering::Relaxed))
        };
        let r = load_map_cancellable(&path, Some(1.0), None, Some(&flag));
        raiser.join().unwrap();
        match r {
            Ok(m) => assert_eq!(m, plain),
            Err(e) => assert_cancelled(&e, "reading the map"),
        }
    }
    // raised after the thread joined: always cancelled
    let raised = AtomicBool::new(true);
    let e = load_map_cancellable(&path, Some(1.0), None, Some(&raised)).unwrap_err();
    assert_cancelled(&e, "reading the map");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn two_cases() -> Vec<Case> {
    let cases = Case::load_dir(&data("scenarios/encounters")).unwrap();
    cases
        .into_iter()
        .filter(|c| c.name == "head_on" || c.name == "imazu_01")
        .collect()
}

#[test]
fn the_encounter_suite_raised_before_writes_nothing_and_mid_way_stops_at_the_next_case() {
    let cases = two_cases();
    assert_eq!(cases.len(), 2);
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let map = OccupancyMap::load_ros_yaml(&cases[0].map_path).unwrap();
    let set = bundled::gunnerus_primitives().unwrap();
    let planner = Arc::new(Planner::new(map, set.clone(), &PlannerOptions::default()).unwrap());
    let dir = temp_dir("suite");
    let logs = dir.join("logs");
    let flag = Arc::new(AtomicBool::new(true));
    let options = SuiteOptions {
        mcap_dir: Some(logs.clone()),
        cancel: Some(flag.clone()),
        ..SuiteOptions::default()
    };
    let blind = IgnoreTraffic::default();
    // raised before: no case runs, the log folder is not even made
    let e = run_suite(&cases, &|_| Ok(planner.clone()), &blind, &model, &options).unwrap_err();
    assert_cancelled(&e, "running the encounter suite");
    assert!(!logs.exists());
    // raised when the second case asks for its planner: the first case's log only
    flag.store(false, Ordering::Relaxed);
    let asked = AtomicUsize::new(0);
    let planner_for = |_: &Case| {
        if asked.fetch_add(1, Ordering::Relaxed) == 1 {
            flag.store(true, Ordering::Relaxed);
        }
        Ok(planner.clone())
    };
    let e = run_suite(&cases, &planner_for, &blind, &model, &options).unwrap_err();
    assert_cancelled(&e, "running the encounter suite");
    assert_eq!(asked.load(Ordering::Relaxed), 2);
    assert!(logs.join(format!("{}.plan.mcap", cases[0].name)).exists());
    assert!(!logs.join(format!("{}.plan.mcap", cases[1].name)).exists());
    // not raised: both rows
    flag.store(false, Ordering::Relaxed);
    let options = SuiteOptions {
        replace: true,
        ..options
    };
    let rows = run_suite(&cases, &|_| Ok(planner.clone()), &blind, &model, &options).unwrap();
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|r| r.found), "{rows:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_suite_from_a_folder_is_cancelled_before_it_reads_a_map() {
    // raised before: run_dir reads no case, map or planner
    let raised = SuiteOptions {
        cancel: Some(Arc::new(AtomicBool::new(true))),
        ..SuiteOptions::default()
    };
    let set = bundled::gunnerus_primitives().unwrap();
    let e = usv_engine::encounters::run_dir(
        &data("scenarios/encounters"),
        &set,
        &IgnoreTraffic::default(),
        &raised,
    )
    .unwrap_err();
    assert_cancelled(&e, "running the encounter suite");
}

const SWEEP: &str = "seed = 3\n[[map]]\nbundled = \"canal\"\n[scenarios.random]\npairs_per_map = 3\nseparation_m = 100.0\n";

#[test]
fn a_sweep_cancelled_keeps_only_finished_jobs_and_caches_no_cancelled_planner() {
    let sweep = Sweep::parse(SWEEP, "s.toml".as_ref()).unwrap();
    let full = sweep.run(&RunOptions::default()).unwrap();
    assert_eq!(full.rows.len(), 3);
    let id = sweep.run_ids(0).remove(0);
    // raised before the track: cancelled in the planner's preparation
    let fresh = Sweep::parse(SWEEP, "s.toml".as_ref()).unwrap();
    let raised = Arc::new(AtomicBool::new(true));
    let e = fresh.run_track_cancellable(&id, Some(&raised)).unwrap_err();
    assert_cancelled(&e, "preparing the planner");
    let cancelled = fresh
        .run(&RunOptions {
            threads: 1,
            cancel: Some(raised),
            progress: None,
        })
        .unwrap();
    assert!(cancelled.rows.is_empty());
    // the planner cancelled is built again, not kept as an error (the rows differ in
    // their wall-clock planning time only)
    let ids = |t: &usv_engine::sweep::SweepTable| -> Vec<String> {
        t.run_ids().map(str::to_string).collect()
    };
    let rerun = fresh.run(&RunOptions::default()).unwrap();
    assert_eq!(ids(&rerun), ids(&full));
    assert_eq!(rerun.failures(), 0);
    assert!(fresh.run_track(&id).unwrap().planned.len() > 2);
    // raised by the progress callback after the first job: that job's row only
    let again = Sweep::parse(SWEEP, "s.toml".as_ref()).unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    let raise = flag.clone();
    let table = again
        .run(&RunOptions {
            threads: 1,
            cancel: Some(flag),
            progress: Some(Arc::new(move |_, _| raise.store(true, Ordering::Relaxed))),
        })
        .unwrap();
    assert_eq!(ids(&table), ids(&full)[..1]);
}

#[test]
fn the_comparison_is_cancelled_before_and_between_its_maps() {
    let maps: Vec<_> = bundled::maps()
        .unwrap()
        .into_iter()
        .filter(|m| m.name == "canal" || m.name == "cluttered")
        .collect();
    assert_eq!(maps.len(), 2);
    let set = bundled::gunnerus_primitives().unwrap();
    let flag = Arc::new(AtomicBool::new(true));
    let mut options = usv_engine::compare::CompareOptions {
        pairs_per_map: 1,
        follow: false,
        kinematic: false,
        ..Default::default()
    };
    options.lattice.cancel = Some(flag.clone());
    let e = usv_engine::compare::compare(&maps, &set, &options, |_| {}).unwrap_err();
    assert_cancelled(&e, "comparing the planners");
    // raised as the second map starts: its planner's preparation stops
    flag.store(false, Ordering::Relaxed);
    let started = AtomicUsize::new(0);
    let e = usv_engine::compare::compare(&maps, &set, &options, |_| {
        if started.fetch_add(1, Ordering::Relaxed) == 1 {
            flag.store(true, Ordering::Relaxed);
        }
    })
    .unwrap_err();
    assert_cancelled(&e, "preparing the planner");
    assert_eq!(started.load(Ordering::Relaxed), 2);
}

#[test]
fn the_seaworthiness_draw_is_cancelled_not_counted_unplannable() {
    let s = bundled::crossing().unwrap();
    let maps = vec![("limfjord_crossing".to_string(), s.map)];
    let options = usv_engine::seaworthiness::SuiteOptions {
        cases_per_map: 1,
        cancel: Some(Arc::new(AtomicBool::new(true))),
        ..Default::default()
    };
    let Err(e) = usv_engine::seaworthiness::draw_cases(&maps, &s.primitives, &options) else {
        panic!("a raised flag did not cancel the draw")
    };
    // the draw's distance field is the first phase that polls
    assert_cancelled(&e, "drawing the suite's cases");
}
