//! Planning end to end on the bundled maps with the shipped primitive sets: every path is
//! re-checked densely with exact parry2d footprint tests against the map (independent of the
//! swath code), and is continuous in position, heading and curvature at every joint.

use std::path::Path;
use std::process::Command;

use parry2d::math::{Pose as ParryPose, Vector};
use parry2d::query::intersection_test;
use parry2d::shape::Cuboid;

use usv_engine::files as primitive_files;
use usv_engine::{MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions};
use usv_lattice::lattice::LatticeSpec;
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::primitive::footprint::Footprint;

mod support;
use support::{data, pose};

/// Every cell the footprint touches at any placement, found by parry2d, is free: placements
/// are the path's samples and 8 linear sub-steps between each pair.
fn assert_collision_free(path: &PlannedPath, map: &OccupancyMap, footprint: &Footprint) {
    let r = map.resolution();
    let half = Cuboid::new(Vector::new(
        (r / 2.0 - 1e-4) as f32,
        (r / 2.0 - 1e-4) as f32,
    ));
    for (x, y, h) in support::placements(path) {
        let placed = footprint.placed(x, y, h);
        assert!(
            placed.iter().all(|v| map.contains_point(v[0], v[1])),
            "footprint at ({x:.2}, {y:.2}, {h:.3}) leaves the map"
        );
        for (col, row) in support::occupied_cells_near(map, &placed, 0.0) {
            let (cx, cy) = map.cell_center(col, row);
            let at = ParryPose::new(Vector::new((x - cx) as f32, (y - cy) as f32), h as f32);
            let hit =
                intersection_test(&at, footprint.shape(), &ParryPose::IDENTITY, &half).unwrap();
            assert!(
                !hit.intersecting,
                "footprint at ({x:.2}, {y:.2}, {h:.3}) touches occupied cell ({col}, {row})"
            );
        }
    }
}

/// Samples join up: no jump in position, heading or curvature anywhere along the path.
fn assert_continuous(path: &PlannedPath, set: &PrimitiveSet) {
    let spec = &set.spec;
    let spacing = spec.resolution_m / 4.0;
    let max_curvature = spec
        .speeds
        .iter()
        .map(|s| s.max_curvature_1_m)
        .fold(0.0, f64::max);
    let max_rate = spec
        .speeds
        .iter()
        .filter_map(|s| s.max_curvature_rate_1_m2)
        .fold(0.0, f64::max);
    for w in path.poses.windows(2) {
        let ds = (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
        assert!(
            ds <= spacing + 1e-6,
            "position jumps by {ds} m at t = {}",
            w[0].t_s
        );
        let dh = (w[1].heading_rad - w[0].heading_rad).rem_euclid(std::f64::consts::TAU);
        let dh = dh.min(std::f64::consts::TAU - dh);
        // A turn on the spot turns with ds = 0: bound it by its own rate and time.
        let on_the_spot = spec
            .speeds
            .iter()
            .filter_map(|s| s.turn_rate_rad_s)
            .fold(0.0, f64::max);
        let dt = w[1].t_s - w[0].t_s;
        assert!(dt >= -1e-9, "time goes back at t = {}", w[0].t_s);
        assert!(
            dh <= max_curvature * ds * 1.01 + on_the_spot * dt * 1.01 + 1e-6,
            "heading jumps by {dh} rad at t = {}",
            w[0].t_s
        );
        if spec.generation.continuous_curvature && max_rate > 0.0 {
            let dk = (w[1].curvature_1_m - w[0].curvature_1_m).abs();
            assert!(
                dk <= max_rate * ds * 1.01 + 1e-6,
                "curvature jumps by {dk} 1/m at t = {}",
                w[0].t_s
            );
        }
    }
}

fn plan(map: &Path, set: PrimitiveSet, start: MapPose, goal: MapPose) -> (PlannedPath, Planner) {
    let map = OccupancyMap::load_ros_yaml(map).unwrap();
    let tolerance = set.spec.resolution_m * std::f64::consts::FRAC_1_SQRT_2;
    let planner = Planner::new(map, set, &PlannerOptions::default()).unwrap();
    let options = PlanOptions {
        goal_tolerance_m: Some(tolerance),
        ..PlanOptions::default()
    };
    let path = planner.plan(&start, &goal, &options).unwrap();
    (path, planner)
}

#[test]
fn the_limfjord_crossing_is_collision_free_and_continuous() {
    let set = primitive_files::read_file(&data("primitives/gunnerus.usvp"), None).unwrap();
    let footprint = Footprint::new(&set.spec.footprint).unwrap();
    let (path, planner) = plan(
        &data("maps/limfjord_crossing.yaml"),
        set,
        pose(300.0, 140.0, 90.0),
        pose(520.0, 560.0, 90.0),
    );
    assert_collision_free(&path, planner.map(), &footprint);
    assert_continuous(&path, planner.primitive_set());
    let (first, last) = (path.poses.first().unwrap(), path.poses.last().unwrap());
    assert!(
        (first.x_m - 300.0).hypot(first.y_m - 140.0)
            <= 5.0 * std::f64::consts::FRAC_1_SQRT_2 + 1e-9
    );
    assert!((last.x_m - 520.0).hypot(last.y_m - 560.0) <= 5.0 + 1e-9);
    assert_eq!(
        (first.speed_m_s, last.speed_m_s),
        (0.0, 0.0),
        "from rest to rest"
    );
    // The crossing is ~474 m as the crow flies: the path is longer, but not absurdly.
    assert!(
        path.length_m > 470.0 && path.length_m < 700.0,
        "{} m",
        path.length_m
    );
    assert!((path.duration_s - last.t_s).abs() < 1e-9);
}

#[test]
fn thesis_primitives_cross_the_thesis_scene_where_its_apf_got_stuck() {
    let spec = LatticeSpec::from_toml_file(&data("primitives/thesis.toml")).unwrap();
    let set = primitive_files::read_file(
        &data("crates/usv-lattice/tests/data/thesis_test1.mprim"),
        Some(&spec),
    )
    .unwrap();
    assert_eq!(set.primitives.len(), 72);
    let footprint = Footprint::new(&set.spec.footprint).unwrap();
    // The thesis' APF start (400, 350) and goal (300, 50) in image coordinates, y flipped.
    let (path, planner) = plan(
        &data("maps/thesis_scene.yaml"),
        set,
        pose(400.0, 150.0, 90.0),
        pose(300.0, 450.0, 90.0),
    );
    assert_collision_free(&path, planner.map(), &footprint);
    let last = path.poses.last().unwrap();
    assert!((last.x_m - 300.0).hypot(last.y_m - 450.0) <= 1.0);
}

#[test]
fn the_cli_writes_the_promised_json_and_maps_failures_to_exit_codes() {
    let dir = std::env::temp_dir().join(format!("usv-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("plan.json");
    let run = |start: &str, goal: &str| {
        Command::new(env!("CARGO_BIN_EXE_usv"))
            .args(["plan", "--map"])
            .arg(data("maps/thesis_scene.yaml"))
            .arg("--primitives")
            .arg(data("primitives/thesis.usvp"))
            .args(["--start", start, "--goal", goal, "--force", "--json"])
            .arg(&json)
            .output()
            .unwrap()
    };
    let ok = run("400,150,90", "310,460,90");
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    for key in [
        "found",
        "cost",
        "duration_s",
        "length_m",
        "expansions",
        "planning_time_s",
        "poses",
    ] {
        assert!(report.get(key).is_some(), "JSON lacks `{key}`");
    }
    assert_eq!(report["found"], true);
    assert_eq!(report["poses"][0].as_array().unwrap().len(), 6);
    // A goal off the map is bad input (4); the JSON still says what happened.
    let off = run("400,150,90", "900,900,0");
    assert_eq!(
        off.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&off.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["found"], false);
    // An unparsable pose is bad input too, and names the argument.
    let bad = run("400,150", "310,460,90");
    assert_eq!(bad.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--start"));
    // Outputs are not overwritten unasked.
    let again = Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(["plan", "--map"])
        .arg(data("maps/thesis_scene.yaml"))
        .arg("--primitives")
        .arg(data("primitives/thesis.usvp"))
        .args(["--start", "400,150,90", "--goal", "310,460,90", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(4));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_bare_command_plans_the_crossing_into_out() {
    let dir = std::env::temp_dir().join(format!("usv-bare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_usv"))
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for file in [
        "plan.json",
        "plan.csv",
        "plan.svg",
        "plan.mcap",
        "analysis.json",
        "analysis.svg",
    ] {
        assert!(
            dir.join("out").join(file).metadata().unwrap().len() > 0,
            "{file}"
        );
    }
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/plan.json")).unwrap()).unwrap();
    assert_eq!(report["found"], true);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
#[should_panic(expected = "touches occupied cell")]
fn the_dense_check_catches_a_path_onto_the_bank() {
    let set = primitive_files::read_file(&data("primitives/gunnerus.usvp"), None).unwrap();
    let footprint = Footprint::new(&set.spec.footprint).unwrap();
    let map = OccupancyMap::load_ros_yaml(data("maps/limfjord_crossing.yaml")).unwrap();
    // Due south from off the south pier, straight onto the south bank.
    let poses = (0..=100)
        .map(|i| usv_lattice::primitive::Pose {
            x_m: 300.0,
            y_m: 140.0 - f64::from(i),
            heading_rad: -std::f64::consts::FRAC_PI_2,
            curvature_1_m: 0.0,
            speed_m_s: 1.0,
            t_s: f64::from(i),
        })
        .collect();
    let path = PlannedPath {
        poses,
        steps: Vec::new(),
        cost: 0.0,
        duration_s: 100.0,
        length_m: 100.0,
        expansions: 0,
        planning_time_s: 0.0,
        states_stored: 0,
        search_memory_bytes: 0,
        epsilon_bound: 1.0,
        start_snap_m: [0.0; 2],
        goal_snap_m: [0.0; 2],
    };
    assert_collision_free(&path, &map, &footprint);
}

#[test]
fn sbpl_cost_mode_prices_the_path_as_sbpl_would() {
    let set = primitive_files::read_file(
        &data("crates/usv-lattice/tests/data/thesis_test1.mprim"),
        None,
    )
    .unwrap();
    let costs = usv_engine::cost::sbpl_costs(&set, 2.0);
    let map = OccupancyMap::load_ros_yaml(data("maps/thesis_scene.yaml")).unwrap();
    let planner = Planner::with_cost_model(map, set, 0.0, &costs).unwrap();
    let options = PlanOptions {
        goal_tolerance_m: Some(0.8),
        ..PlanOptions::default()
    };
    let path = planner
        .plan(
            &pose(400.0, 150.0, 90.0),
            &pose(300.0, 450.0, 90.0),
            &options,
        )
        .unwrap();
    // SBPL's rule per primitive: ceil(1000 · max(length / 1 m/s, |Δθ| · 2 s / (π/4))) · 1.
    let expected: f64 = path
        .steps
        .iter()
        .map(|s| {
            let p = &planner.primitive_set().primitives[s.primitive as usize];
            let turn = (p.poses.last().unwrap().heading_rad - p.poses[0].heading_rad).abs();
            let turn = turn
                .rem_euclid(std::f64::consts::TAU)
                .min(std::f64::consts::TAU - turn.rem_euclid(std::f64::consts::TAU));
            let linear: f64 = p
                .poses
                .windows(2)
                .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
                .sum();
            (1000.0 * linear.max(turn * 2.0 / std::f64::consts::FRAC_PI_4)).ceil()
        })
        .sum();
    assert_eq!(path.cost, expected);
}

#[test]
fn a_start_on_the_bank_is_a_collision_not_a_missing_path() {
    let set = primitive_files::read_file(&data("primitives/gunnerus.usvp"), None).unwrap();
    let map = OccupancyMap::load_ros_yaml(data("maps/limfjord_crossing.yaml")).unwrap();
    let planner = Planner::new(map, set, &PlannerOptions::default()).unwrap();
    let on_land = planner.plan(
        &pose(300.0, 20.0, 90.0),
        &pose(520.0, 560.0, 90.0),
        &PlanOptions::default(),
    );
    assert!(
        matches!(
            on_land,
            Err(usv_engine::Error::Search(
                usv_lattice::search::SearchError::StartInCollision { .. }
            ))
        ),
        "{on_land:?}"
    );
    let goal_on_land = planner.plan(
        &pose(300.0, 140.0, 90.0),
        &pose(520.0, 680.0, 90.0),
        &PlanOptions::default(),
    );
    assert!(
        matches!(
            goal_on_land,
            Err(usv_engine::Error::Search(
                usv_lattice::search::SearchError::GoalInCollision { .. }
            ))
        ),
        "{goal_on_land:?}"
    );
}

#[test]
fn a_bad_sbpl_turn_time_is_bad_input() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(["plan", "--map"])
        .arg(data("maps/limfjord_crossing.yaml"))
        .arg("--primitives")
        .arg(data("primitives/gunnerus.usvp"))
        .args([
            "--start",
            "300,140,90",
            "--goal",
            "520,560,90",
            "--sbpl-cost=-1",
        ])
        .output()
        .expect("the CLI runs");
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("45°"));
}

#[test]
fn a_plan_stopped_by_its_budget_exits_3_and_reports_its_work() {
    let dir = std::env::temp_dir().join(format!("usv-plan-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("plan.json");
    let out = Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(["plan", "--map"])
        .arg(data("maps/limfjord_crossing.yaml"))
        .arg("--primitives")
        .arg(data("primitives/gunnerus.usvp"))
        .args(["--start", "300,140,90", "--goal", "520,560,90"])
        .args(["--max-expansions", "10", "--force", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(report["found"], false);
    assert_eq!(report["expansions"], 10);
    assert!(report["planning_time_s"].as_f64().is_some_and(|t| t >= 0.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A graded SBPL environment with a `--footprint` polygon plans as SBPL plans it: a
/// corridor of cells costing 5 between walls the polygon overlaps, goal 20 cells ahead.
/// With `cost_possibly_circumscribed_thresh` 6 SBPL does not check the footprint there
/// (two 8-cell and four 1-cell moves, 500 ms × 6); with 5 it does, and there is no path.
#[test]
fn sbpl_env_with_a_polygon_on_a_graded_grid_plans_at_sbpl_cost() {
    use usv_engine::lattice::format::{read_sbpl_env_file, sbpl_env_to_string};
    let lattice_data = data("crates/usv-lattice/tests/data");
    let mut env = read_sbpl_env_file(&lattice_data.join("sbpl_env1.cfg")).unwrap();
    let (w, h) = (30u32, 7u32);
    env.width = w;
    env.height = h;
    env.obsthresh = 50;
    env.cost_inscribed_thresh = 50;
    env.cells = (0..w * h)
        .map(|k| if k / w == 3 { 5 } else { 60 })
        .collect();
    let r = env.cellsize_m;
    env.start = [2.5 * r, 3.5 * r, 0.0];
    env.goal = [22.5 * r, 3.5 * r, 0.0];
    let dir = std::env::temp_dir().join(format!("usv-sbpl-polygon-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("plan.json");
    for (circumscribed, code) in [(6, 0), (5, 2)] {
        env.cost_possibly_circumscribed_thresh = circumscribed;
        let cfg = dir.join(format!("corridor{circumscribed}.cfg"));
        std::fs::write(&cfg, sbpl_env_to_string(&env)).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_usv"))
            .arg("plan")
            .arg("--sbpl-env")
            .arg(&cfg)
            .arg("--primitives")
            .arg(lattice_data.join("sbpl_pr2.mprim"))
            .args(["--footprint=0.02,0.02;-0.02,0.02;-0.02,-0.02;0.02,-0.02"])
            .args(["--force", "--json"])
            .arg(&json)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{circumscribed}: {stderr}");
        if code == 0 {
            let plan: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            assert_eq!(plan["cost"].as_f64(), Some(3000.0), "{plan}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
