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

/// Hostile values for a number flag: NaN, ±∞, negative, zero, huge (also beyond f64 and
/// u64), empty and not a number.
const HOSTILE: [&str; 10] = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e300",
    "",
    "abc",
    "1e400",
    "99999999999999999999999",
];

/// Runs `usv ARGS… FLAG=VALUE` and checks the outcome: a value not in `accepted` exits 4
/// with a message naming the flag; an accepted one exits with one of the documented codes
/// (0, 2 no path, 3 budget, 4 a typed refusal of the resulting problem); never a panic.
fn check_flag(args: &[&str], flag: &str, values: &[&str], accepted: &[&str]) {
    for value in values {
        let out = Command::new(env!("CARGO_BIN_EXE_usv"))
            .args(args)
            .arg(format!("{flag}={value}"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{flag}={value}: {err}");
        let code = out.status.code();
        if accepted.contains(value) {
            assert!(
                matches!(code, Some(0 | 2 | 3 | 4)),
                "{flag}={value}: exit {code:?}: {err}"
            );
        } else {
            assert_eq!(code, Some(4), "{flag}={value}: {err}");
            assert!(err.contains(flag), "{flag}={value}: {err}");
        }
    }
}

#[test]
fn every_hostile_number_of_plan_and_apf_is_refused_naming_its_flag() {
    let (map, set) = (data("maps/canal.yaml"), data("primitives/thesis.usvp"));
    let (map, set) = (map.to_str().unwrap(), set.to_str().unwrap());
    let plan = [
        "plan",
        "--map",
        map,
        "--primitives",
        set,
        "--start",
        "120,100,10",
        "--goal",
        "880,150,32",
    ];
    const HUGE: [&str; 2] = ["1e300", "99999999999999999999999"];
    let zero_or_huge = ["0", HUGE[0], HUGE[1]];
    for (flag, accepted) in [
        // Zero is a budget that is spent at once (exit 3), not a silent default.
        ("--time-limit", &["0"][..]),
        ("--max-expansions", &["0"][..]),
        ("--max-states", &[][..]),
        ("--epsilon", &HUGE[..]),
        ("--goal-tolerance", &zero_or_huge[..]),
        ("--goal-heading-tolerance", &zero_or_huge[..]),
        // A huge margin blocks the start: a typed refusal (exit 4) of the problem.
        ("--safety-margin", &zero_or_huge[..]),
        ("--sbpl-cost", &zero_or_huge[..]),
    ] {
        check_flag(&plan, flag, &HOSTILE, accepted);
    }
    for flag in ["--start", "--goal"] {
        let poses = [
            "nan,100,10",
            "120,-inf,10",
            "",
            "abc",
            "1,2",
            "1,2,3,4,5",
            "1e400,100,10",
            "120,100,10,nan",
        ];
        check_flag(&plan, flag, &poses, &[]);
        // Far off the map: refused as such (exit 4), not with an overflow.
        check_flag(&plan, flag, &["1e300,1e300,0"], &["1e300,1e300,0"]);
    }
    for (budget, code) in [("--time-limit=0", 3), ("--max-expansions=0", 3)] {
        let out = Command::new(env!("CARGO_BIN_EXE_usv"))
            .args(plan)
            .arg(budget)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{budget}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("budget exhausted"), "{budget}: {err}");
    }

    let apf = [
        "apf", "--map", map, "--start", "120,100", "--goal", "880,150",
    ];
    for (flag, accepted) in [
        ("--kappa-max", &HUGE[..]),
        // A step longer than the map ends the descent at once (collided: exit 2).
        ("--step", &HUGE[..]),
        ("--gain", &zero_or_huge[..]),
        ("--width-px", &HUGE[..]),
        ("--metres-per-pixel", &HUGE[..]),
        ("--goal-tolerance", &zero_or_huge[..]),
        ("--max-steps", &[][..]),
        ("--stuck-window", &[][..]),
        ("--stuck-progress", &zero_or_huge[..]),
    ] {
        check_flag(&apf, flag, &HOSTILE, accepted);
    }

    // `usv follow`: every refusal comes before the sailing (the accepted values would sail
    // for seconds each, so only refused ones are run here).
    let dir = std::env::temp_dir().join(format!("usv-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    let out = Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(plan)
        .arg("--json")
        .arg(&path)
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let follow = [
        "follow",
        "--map",
        map,
        "--primitives",
        set,
        "--path",
        path.to_str().unwrap(),
    ];
    let refused = |accepted: &[&str]| -> Vec<&str> {
        HOSTILE
            .iter()
            .copied()
            .filter(|v| !accepted.contains(v))
            .collect()
    };
    for (flag, accepted) in [
        ("--dt", &[][..]),
        ("--record-interval", &[][..]),
        ("--replan-cross-track", &zero_or_huge[..]),
        ("--safety-margin", &zero_or_huge[..]),
    ] {
        check_flag(&follow, flag, &refused(accepted), &[]);
    }
    let directions = [
        "nan,10", "10,nan", "-1,10", "inf,10", "1e300,10", "10,inf", "", "abc", "1", "1,2,3",
    ];
    for flag in ["--wind", "--current"] {
        check_flag(&follow, flag, &directions, &[]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_map_too_large_or_truncated_is_refused_at_load_with_a_typed_error() {
    let dir = std::env::temp_dir().join(format!("usv-big-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Headers that promise 9·10⁸ cells (above the 10⁸ cap) and 10⁸ cells with two bytes
    // of data: neither may allocate what the header says.
    for (name, header, words) in [
        ("huge.pgm", "P5\n30000 30000\n255\n", "above"),
        ("short.pgm", "P5\n10000 10000\n255\n", "truncated"),
    ] {
        let image = dir.join(name);
        let mut bytes = header.as_bytes().to_vec();
        bytes.extend([0, 0]);
        std::fs::write(&image, bytes).unwrap();
        let yaml = dir.join(format!("{name}.yaml"));
        std::fs::write(
            &yaml,
            format!("image: {name}\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"),
        )
        .unwrap();
        for map in [
            vec![
                "--map".into(),
                image.clone(),
                "--resolution".into(),
                "1".into(),
            ],
            vec!["--map".into(), yaml.clone()],
        ] {
            let out = Command::new(env!("CARGO_BIN_EXE_usv"))
                .arg("plan")
                .args(&map)
                .arg("--primitives")
                .arg(data("primitives/thesis.usvp"))
                .args(["--start", "1,1,0", "--goal", "5,5,0"])
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(4), "{name}: {err}");
            assert!(
                err.contains(name),
                "{name}: the message names the file: {err}"
            );
            assert!(err.to_lowercase().contains(words), "{name}: {err}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sbpl_env_honours_the_memory_limit_at_load() {
    // sbpl_env1's settings on a 400 × 400 free grid (1.2 MiB decoded): refused under
    // --max-memory-mib 1 with the budget's exit code and message, before any output.
    use usv_engine::lattice::format::{read_sbpl_env_file, sbpl_env_to_string};
    let lattice_data = data("crates/usv-lattice/tests/data");
    let mut env = read_sbpl_env_file(&lattice_data.join("sbpl_env1.cfg")).unwrap();
    env.width = 400;
    env.height = 400;
    env.cells = vec![0; 400 * 400];
    let dir = std::env::temp_dir().join(format!("usv-sbpl-env-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("big.cfg");
    std::fs::write(&cfg, sbpl_env_to_string(&env)).unwrap();
    let json = dir.join("plan.json");
    let run = |mib: &str| {
        Command::new(env!("CARGO_BIN_EXE_usv"))
            .arg("plan")
            .arg("--sbpl-env")
            .arg(&cfg)
            .arg("--primitives")
            .arg(lattice_data.join("sbpl_pr2.mprim"))
            .args(["--max-memory-mib", mib, "--force", "--json"])
            .arg(&json)
            .output()
            .unwrap()
    };
    let refused = run("1");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("memory limit") && stderr.contains("big.cfg"),
        "{stderr}"
    );
    assert!(!json.exists(), "nothing is written when the map is refused");
    let room = run("64");
    assert_eq!(
        room.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&room.stderr)
    );
    assert!(json.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
