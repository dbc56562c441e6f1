//! `usv plan` and `usv apf` with `--start-geo / --goal-geo` on a georeferenced map: the same
//! plan (or descent) as the same poses in map metres, and bad positions refused (exit 4)
//! naming the flag and the field.

use std::path::PathBuf;
use std::process::{Command, Output};

use usv_engine::geo::lat_lon;
use usv_engine::lattice::map::{Georeference, OccupancyMap};

mod support;
use support::data;

/// The canal map tied to ETRS89 / UTM 32N, its frame's (0, 0) near Aalborg.
fn georeferenced_canal(dir: &std::path::Path) -> (PathBuf, OccupancyMap) {
    let mut map = OccupancyMap::load_ros_yaml(data("maps/canal.yaml")).unwrap();
    map.set_georeference(Some(
        Georeference::new("EPSG:25832", 552_000.0, 6_318_000.0).unwrap(),
    ));
    let yaml = dir.join("canal_geo.yaml");
    map.save_ros_yaml(&yaml).unwrap();
    (yaml, map)
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("usv_plan_geo_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn plan(map: &std::path::Path, poses: &[&str], json: Option<&std::path::Path>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_usv"));
    cmd.args(["plan", "--map"])
        .arg(map)
        .arg("--primitives")
        .arg(data("primitives/thesis.usvp"))
        .args(poses);
    if let Some(json) = json {
        cmd.arg("--json").arg(json);
    }
    cmd.output().unwrap()
}

/// A map pose as `LAT,LON,COURSE` for `--start-geo`: the course is the compass direction
/// of the map heading, measured against true north at that point.
fn geo_text(map: &OccupancyMap, x: f64, y: f64, heading_deg: f64) -> String {
    let (lat, lon) = lat_lon(map, x, y).unwrap();
    let north_deg = map
        .georeference()
        .unwrap()
        .true_north_rad(lat, lon)
        .unwrap()
        .to_degrees();
    format!("{lat:?},{lon:?},{:?}", north_deg - heading_deg)
}

fn cost_of(json: &std::path::Path) -> f64 {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(json).unwrap()).unwrap();
    assert_eq!(v["found"], true, "{v}");
    v["cost"].as_f64().unwrap()
}

#[test]
fn a_plan_from_latitude_and_longitude_is_the_plan_from_the_same_map_poses() {
    let dir = temp_dir("same");
    let (yaml, map) = georeferenced_canal(&dir);
    let (in_metres, in_degrees) = (dir.join("metres.json"), dir.join("degrees.json"));
    let out = plan(
        &yaml,
        // off the ties between lattice points (at x.5 m), which a 1 nm round trip could flip
        &["--start", "120.2,100.2,10", "--goal", "880.2,150.2,32"],
        Some(&in_metres),
    );
    assert!(out.status.success(), "{out:?}");
    let start = geo_text(&map, 120.2, 100.2, 10.0);
    let goal = geo_text(&map, 880.2, 150.2, 32.0);
    let out = plan(
        &yaml,
        &["--start-geo", &start, "--goal-geo", &goal],
        Some(&in_degrees),
    );
    assert!(out.status.success(), "{start} {goal}: {out:?}");
    assert_eq!(
        cost_of(&in_metres),
        cost_of(&in_degrees),
        "{}",
        dir.display()
    );
    // a geographic start with a map-frame goal works too
    let out = plan(
        &yaml,
        &["--start-geo", &start, "--goal", "880,150,32"],
        None,
    );
    assert!(out.status.success(), "{out:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `run` (`usv plan` or `usv apf`) refuses each bad geographic start of `cases` (the start,
/// words its error must name), a geographic start on a map without a CRS, and both forms of
/// one end, each with exit 4 naming the flag and never a panic.
fn refuses_bad_positions(
    run: fn(&std::path::Path, &[&str], Option<&std::path::Path>) -> Output,
    dir_name: &str,
    cases: &[(&str, &str)],
    start_m: &str,
    goal_m: &str,
) {
    let dir = temp_dir(dir_name);
    let (yaml, map) = georeferenced_canal(&dir);
    let goal = geo_text(&map, 880.0, 150.0, 32.0);
    for (start, names) in cases {
        let out = run(&yaml, &["--start-geo", start, "--goal-geo", &goal], None);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{start}: {err}");
        assert!(
            err.contains("--start-geo") && err.contains(names),
            "{start}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // a map without a CRS cannot take positions on the Earth
    let out = run(
        &data("maps/canal.yaml"),
        &["--start-geo", "57.05,9.9,0", "--goal", goal_m],
        None,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(
        err.contains("--start-geo") && err.contains("no CRS"),
        "{err}"
    );
    // both forms of one end are refused by the argument parser (exit 4, not 2)
    let out = run(
        &yaml,
        &[
            "--start",
            start_m,
            "--start-geo",
            "57.05,9.9,0",
            "--goal",
            goal_m,
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(4), "{out:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_positions_exit_4_naming_the_flag_and_the_field() {
    refuses_bad_positions(
        plan,
        "bad",
        &[
            ("nan,9.9,0", "latitude"),
            ("57.05,nan,0", "longitude"),
            ("91,9.9,0", "latitude"),
            ("57.05,9.9,inf", "course"),
            // 9.9° W: a sign error, far outside zone 32
            ("57.05,-9.9,0", "EPSG:25832"),
            ("57.05,9.9", "LAT,LON,COURSE_DEG"),
            ("57.05,abc,0", "LAT,LON,COURSE_DEG"),
        ],
        "120,100,10",
        "880,150,32",
    );
}

fn apf(map: &std::path::Path, poses: &[&str], json: Option<&std::path::Path>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_usv"));
    // the heading matters when the turn rate is bounded
    cmd.args(["apf", "--map"])
        .arg(map)
        .args(["--kappa-max", "0.05", "--max-steps", "400"])
        .args(poses);
    if let Some(json) = json {
        cmd.arg("--json").arg(json);
    }
    cmd.output().unwrap()
}

fn apf_report(json: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(json).unwrap()).unwrap()
}

#[test]
fn a_potential_field_descent_from_latitude_and_longitude_is_the_one_from_the_same_map_poses() {
    let dir = temp_dir("apf");
    let (yaml, map) = georeferenced_canal(&dir);
    let (in_metres, in_degrees) = (dir.join("metres.json"), dir.join("degrees.json"));
    let out = apf(
        &yaml,
        &["--start", "120.2,100.2,10", "--goal", "880.2,150.2,32"],
        Some(&in_metres),
    );
    assert!(
        out.status.code().is_some_and(|c| c == 0 || c == 2),
        "{out:?}"
    );
    let start = geo_text(&map, 120.2, 100.2, 10.0);
    let goal = geo_text(&map, 880.2, 150.2, 32.0);
    let out = apf(
        &yaml,
        &["--start-geo", &start, "--goal-geo", &goal],
        Some(&in_degrees),
    );
    assert!(
        out.status.code().is_some_and(|c| c == 0 || c == 2),
        "{out:?}"
    );
    let (a, b) = (apf_report(&in_metres), apf_report(&in_degrees));
    assert_eq!(a["outcome"], b["outcome"]);
    assert_eq!(a["steps"], b["steps"]);
    let (pa, pb) = (
        a["points"].as_array().unwrap(),
        b["points"].as_array().unwrap(),
    );
    assert!(pa.len() > 10, "{}", pa.len());
    assert_eq!(pa.len(), pb.len());
    // the projection round trip moves a point by nanometres, nothing more
    for (p, q) in pa.iter().zip(pb) {
        for k in 0..3 {
            let (x, y) = (p[k].as_f64().unwrap(), q[k].as_f64().unwrap());
            assert!((x - y).abs() < 1e-6, "{p} vs {q}");
        }
    }
    // a heading off by 90° gives another descent: the course was converted, not dropped
    let turned = geo_text(&map, 120.2, 100.2, 100.0);
    let json = dir.join("turned.json");
    let out = apf(
        &yaml,
        &["--start-geo", &turned, "--goal-geo", &goal],
        Some(&json),
    );
    assert!(
        out.status.code().is_some_and(|c| c == 0 || c == 2),
        "{out:?}"
    );
    let c = apf_report(&json);
    let heading0 = c["points"][0][2].as_f64().unwrap();
    assert!((heading0 - 100f64.to_radians()).abs() < 1e-9, "{heading0}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_positions_for_the_potential_field_exit_4_naming_the_flag() {
    refuses_bad_positions(
        apf,
        "apf_bad",
        &[
            ("91,9.9,0", "latitude"),
            ("57.05,nan,0", "longitude"),
            ("57.05,9.9", "LAT,LON,COURSE_DEG"),
        ],
        "120,100",
        "880,150",
    );
}
