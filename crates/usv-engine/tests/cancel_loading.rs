//! Cancelling the loading phases and the potential field mid-way: a sweep's maps, sets and
//! random pairs, an SBPL problem (its `.cfg`, grid and `.mprim`), the seeded pairs of a map
//! and the seaworthiness suite's draw (their distance fields), and the APF planner (its
//! obstacles and its descent). A countdown flag ([`Cancel::after_polls`]) cancels at a chosen poll, so each
//! test is the same on a busy machine: the polls of an uncancelled run are counted, the run
//! is cancelled at polls spread over them (each must end with the cancelled error naming
//! the phase) and, given all of them, it gives the uncancelled answer. Behaviour only,
//! never timing.

use std::path::{Path, PathBuf};

use usv_engine::apf::{self, ApfOptions};
use usv_engine::compare::{sample_pairs, sample_pairs_cancellable};
use usv_engine::files::{SbplProblem, load_map};
use usv_engine::lattice::cancel::Cancel;
use usv_engine::lattice::cancel::polls::{
    at as poll_at, count as count_polls, spread as spread_polls,
};
use usv_engine::lattice::format::SbplFootprint;
use usv_engine::seaworthiness::{SuiteOptions, draw_cases};
use usv_engine::sweep::Sweep;
use usv_engine::{Error, ErrorKind, MapPose, bundled};

fn assert_cancelled(e: &Error, during: &[&str], at: u64) {
    assert_eq!(e.kind(), ErrorKind::Cancelled, "poll {at}: {e}");
    assert!(
        matches!(e, Error::Cancelled { during: d } if during.contains(d)),
        "poll {at}: {e}"
    );
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("usv-cancel-loading-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shipped(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

#[test]
fn a_sweep_is_cancelled_while_its_map_and_set_are_read() {
    let dir = temp_dir("sweep");
    let (w, h) = (500usize, 700usize);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    pgm.extend((0..w * h).map(|i| {
        if (i / 13 + i / w).is_multiple_of(40) {
            0u8
        } else {
            254
        }
    }));
    std::fs::write(dir.join("open.pgm"), &pgm).unwrap();
    let set = shipped("primitives/gunnerus.usvp");
    let toml = format!(
        "seed = 1\n[[map]]\npath = \"open.pgm\"\nresolution_m = 1.0\n[[primitives]]\npath = {:?}\n\
         [scenarios.random]\npairs_per_map = 2\nseparation_m = 100.0\n",
        set.display().to_string()
    );
    let path = dir.join("s.toml");
    std::fs::write(&path, toml).unwrap();
    let plain = Sweep::load(&path).unwrap().to_bytes().unwrap();
    let (total, whole) = count_polls(|c| Sweep::load_cancellable(&path, c));
    assert_eq!(whole.unwrap().to_bytes().unwrap(), plain);
    // the map's rows and the set's primitives
    assert!(total >= h as u64 + 100, "{total} polls");
    let phases = [
        "loading the sweep",
        "reading the map",
        "reading the primitive set",
    ];
    for at in spread_polls(total) {
        let e = poll_at(at, |c| Sweep::load_cancellable(&path, c))
            .err()
            .unwrap();
        assert_cancelled(&e, &phases, at);
    }
    // early: in the map; then in the set; last, in the random pairs' distance field
    let e = poll_at(h as u64 / 2, |c| Sweep::load_cancellable(&path, c))
        .err()
        .unwrap();
    assert_cancelled(&e, &["reading the map"], h as u64 / 2);
    let map = load_map(&dir.join("open.pgm"), Some(1.0)).unwrap();
    let (field_polls, _) =
        count_polls(|c| sample_pairs_cancellable(&map, 2, 1, 0.0, 100.0, c).map(|_| ()));
    assert!(field_polls >= h as u64, "{field_polls} polls in the field");
    let in_set = total - field_polls - 3;
    let e = poll_at(in_set, |c| Sweep::load_cancellable(&path, c))
        .err()
        .unwrap();
    assert_cancelled(
        &e,
        &["reading the primitive set", "loading the sweep"],
        in_set,
    );
    for at in [total - field_polls + 1, total - 1] {
        let e = poll_at(at, |c| Sweep::load_cancellable(&path, c))
            .err()
            .unwrap();
        assert_cancelled(&e, &["loading the sweep"], at);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_sbpl_problem_is_cancelled_in_its_file_its_grid_and_its_map() {
    let dir = temp_dir("sbpl");
    let n = 400usize;
    let mut cfg = format!(
        "discretization(cells): {n} {n}\nobsthresh: 1\ncost_inscribed_thresh: 1\n\
         cost_possibly_circumscribed_thresh: 0\ncellsize(meters): 0.025\n\
         nominalvel(mpersecs): 1.0\ntimetoturn45degsinplace(secs): 2.0\n\
         start(meters,rads): 0.11 0.11 0\nend(meters,rads): 9.5 9.5 0\nenvironment:\n"
    );
    for r in 0..n {
        let row: Vec<&str> = (0..n)
            .map(|c| {
                if r % 50 == 25 && c % 100 < 60 {
                    "1"
                } else {
                    "0"
                }
            })
            .collect();
        cfg.push_str(&row.join(" "));
        cfg.push('\n');
    }
    let cfg_path = dir.join("big.cfg");
    std::fs::write(&cfg_path, cfg).unwrap();
    let mprim =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../usv-lattice/tests/data/sbpl_pr2.mprim");
    let load = |c: Cancel<'_>| {
        SbplProblem::load_cancellable(&cfg_path, &mprim, SbplFootprint::Point, None, c)
    };
    let plain = SbplProblem::load(&cfg_path, &mprim, SbplFootprint::Point).unwrap();
    let (total, whole) = count_polls(load);
    let whole = whole.unwrap();
    assert_eq!(
        (whole.map, whole.start, whole.goal),
        (plain.map, plain.start, plain.goal)
    );
    // the grid's lines, then the cost map's passes
    assert!(total >= 3 * n as u64, "{total} polls");
    for at in spread_polls(total) {
        assert_cancelled(&load_err(load, at), &["reading the SBPL problem"], at);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn load_err(load: impl Fn(Cancel<'_>) -> usv_engine::Result<SbplProblem>, at: u64) -> Error {
    poll_at(at, load).err().unwrap()
}

#[test]
fn the_potential_field_is_cancelled_in_its_obstacles_and_in_its_descent() {
    let map = bundled::crossing().unwrap().map;
    let start = MapPose::at_rest(300.0, 140.0, 1.57);
    let goal = MapPose::at_rest(320.0, 420.0, 1.57);
    let options = ApfOptions::default();
    let plain = apf::plan_on_map(&map, &start, &goal, &options).unwrap();
    let plan = |c: Cancel<'_>| apf::plan_on_map_cancellable(&map, &start, &goal, &options, c);
    let (total, whole) = count_polls(plan);
    let whole = whole.unwrap();
    assert_eq!(
        (&whole.points, whole.outcome),
        (&plain.points, plain.outcome)
    );
    // the map's rows, then a poll a step
    let steps = plain.steps() as u64;
    assert!(steps > 50, "{steps} steps");
    assert!(
        total >= u64::from(map.height()) + steps,
        "{total} polls, {steps} steps"
    );
    let during = ["descending the potential field"];
    for at in spread_polls(total) {
        assert_cancelled(&poll_at(at, plan).unwrap_err(), &during, at);
    }
    // in the descent itself, a few steps before its end
    assert_cancelled(&poll_at(total - 5, plan).unwrap_err(), &during, total - 5);
    // the polygon scene's descent too
    let scene = apf::PolygonScene::thesis();
    let (s, g) = apf::PolygonScene::thesis_start_goal();
    let (s, g) = (
        MapPose::at_rest(s[0], s[1], 0.0),
        MapPose::at_rest(g[0], g[1], 0.0),
    );
    let on_scene = |c: Cancel<'_>| apf::plan_on_polygons_cancellable(&scene, &s, &g, &options, c);
    let (scene_polls, path) = count_polls(on_scene);
    assert!(scene_polls as usize >= path.unwrap().steps());
    assert_cancelled(
        &poll_at(scene_polls / 2, on_scene).unwrap_err(),
        &during,
        scene_polls / 2,
    );
}

/// The seeded pairs of a map poll once a row of its distance field (seconds of work on an
/// 8000 × 8000 map); given every poll, the same pairs as the uncancellable draw.
#[test]
fn seeded_pairs_are_cancelled_in_their_distance_field() {
    let map = bundled::crossing().unwrap().map;
    let draw = |c: Cancel<'_>| sample_pairs_cancellable(&map, 4, 7, 20.0, 200.0, c);
    let (total, whole) = count_polls(draw);
    assert_eq!(whole.unwrap(), sample_pairs(&map, 4, 7, 20.0, 200.0));
    assert!(total >= u64::from(map.height()), "{total} polls");
    for at in spread_polls(total) {
        assert!(poll_at(at, draw).is_err(), "poll {at} of {total}");
    }
}

/// The suite's draw computes each map's distance field before its planner: a raised flag
/// stops it there, in the field, not later in a plan.
#[test]
fn the_seaworthiness_draw_is_cancelled_in_its_distance_field() {
    let maps = vec![("crossing".to_string(), bundled::crossing().unwrap().map)];
    let set = bundled::gunnerus_primitives().unwrap();
    let raised = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let options = SuiteOptions {
        cancel: Some(raised),
        ..SuiteOptions::default()
    };
    let e = draw_cases(&maps, &set, &options).err().unwrap();
    assert_cancelled(&e, &["drawing the suite's cases"], 0);
}
