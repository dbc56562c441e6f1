//! What `usv plan` takes, end to end: every bad number refused naming its flag, and
//! `--safety-margin M`: the planned hull (the footprint with its own margin) keeps
//! at least M metres from every occupied cell of the map it was given, measured here with
//! parry2d distances between the placed footprint polygon and each cell's square (not with
//! the planner's inflation or swaths).

use std::process::Command;

use parry2d::math::{Pose as ParryPose, Vector};
use parry2d::query::distance;
use parry2d::shape::Cuboid;

use usv_engine::lattice::map::OccupancyMap;
use usv_engine::lattice::primitive::footprint::Footprint;
use usv_engine::{PlanOptions, PlannedPath, Planner, PlannerOptions, files};

mod support;
use support::data;

/// The smallest distance between the footprint, placed at the path's samples and 8 linear
/// sub-steps between each pair, and any occupied cell's square.
fn min_clearance_m(
    path: &PlannedPath,
    map: &OccupancyMap,
    footprint: &Footprint,
    reach_m: f64,
) -> f64 {
    let r = map.resolution();
    let cell = Cuboid::new(Vector::new((r / 2.0) as f32, (r / 2.0) as f32));
    let mut least = f64::INFINITY;
    for (x, y, h) in support::placements(path) {
        let placed = footprint.placed(x, y, h);
        for (col, row) in support::occupied_cells_near(map, &placed, reach_m) {
            let (cx, cy) = map.cell_center(col, row);
            let at = ParryPose::new(Vector::new((x - cx) as f32, (y - cy) as f32), h as f32);
            let d = distance(&at, footprint.shape(), &ParryPose::IDENTITY, &cell).unwrap();
            least = least.min(f64::from(d.distance));
        }
    }
    least
}

#[test]
fn a_safety_margin_keeps_the_hull_that_far_from_every_obstacle_cell() {
    let map = OccupancyMap::load_ros_yaml(data("maps/harbour.yaml")).unwrap();
    let set = files::read_file(&data("primitives/gunnerus.usvp"), None).unwrap();
    let footprint = Footprint::new(&set.spec.footprint).unwrap();
    let scenario = files::Scenario::load(&data("maps/harbour.scenario.json")).unwrap();
    let plain = Planner::new(map.clone(), set.clone(), &PlannerOptions::default()).unwrap();
    let without = plain
        .plan(&scenario.start, &scenario.goal, &PlanOptions::default())
        .unwrap();
    let margin_m = 4.0;
    let with = Planner::new(
        map.clone(),
        set,
        &PlannerOptions {
            safety_margin_m: margin_m,
            ..PlannerOptions::default()
        },
    )
    .unwrap()
    .plan(&scenario.start, &scenario.goal, &PlanOptions::default())
    .unwrap();
    let clearance_without = min_clearance_m(&without, &map, &footprint, margin_m + 1.0);
    let clearance_with = min_clearance_m(&with, &map, &footprint, margin_m + 1.0);
    eprintln!("clearance without {clearance_without:.3} m, with {clearance_with:.3} m");
    // The harbour's berths make the unmargined plan pass close: else the test proves nothing.
    assert!(
        clearance_without < margin_m,
        "without a margin the plan already keeps {clearance_without:.2} m"
    );
    assert!(
        clearance_with >= margin_m - 1e-3,
        "with a {margin_m} m margin the hull comes within {clearance_with:.3} m of an obstacle cell"
    );
}

#[test]
fn bad_numeric_flags_exit_4_and_name_the_flag() {
    let plan = |flag: &str, value: &str| {
        Command::new(env!("CARGO_BIN_EXE_usv"))
            .args(["plan", "--map"])
            .arg(data("maps/canal.yaml"))
            .arg("--primitives")
            .arg(data("primitives/thesis.usvp"))
            .args(["--start", "120,100,10", "--goal", "880,150,32"])
            .arg(format!("{flag}={value}"))
            .output()
            .unwrap()
    };
    for (flag, values) in [
        ("--time-limit", &["nan", "inf", "-1", "1e30"][..]),
        ("--safety-margin", &["-3", "nan", "inf"][..]),
        ("--epsilon", &["0.5", "nan", "inf", "-2"][..]),
        ("--goal-tolerance", &["-1", "nan", "inf"][..]),
        ("--goal-heading-tolerance", &["-5", "nan", "inf"][..]),
        ("--sbpl-cost", &["-1", "nan", "inf"][..]),
        ("--max-expansions", &["-1", "1.5", "nan"][..]),
        ("--start", &["nan,100,10", "120,inf,10", "120,100,nan"][..]),
        ("--goal", &["880,150,nan,1", "1,2"][..]),
    ] {
        for value in values {
            let out = plan(flag, value);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(4), "{flag}={value}: {err}");
            assert!(
                err.contains(flag),
                "{flag}={value}: the message does not name the flag: {err}"
            );
        }
    }
    // A plain image map needs a positive, finite resolution.
    for value in ["0", "-1", "nan", "inf"] {
        let out = Command::new(env!("CARGO_BIN_EXE_usv"))
            .args(["plan", "--map"])
            .arg(data("maps/canal.png"))
            .arg(format!("--resolution={value}"))
            .arg("--primitives")
            .arg(data("primitives/thesis.usvp"))
            .args(["--start", "120,100,10", "--goal", "880,150,32"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "--resolution={value}: {err}");
        assert!(
            err.contains("--resolution") || err.contains("resolution"),
            "{err}"
        );
    }
}
