//! `usv follow` and `usv plan --follow` end to end on the bundled crossing: the report, the
//! exit codes (4 for bad input naming the flag or file, 6 for a run that collides), and
//! nothing overwritten unasked.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod support;
use support::data;

/// A fresh folder for one test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("usv-follow-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn usv(args: &[&str], paths: &[(&str, &Path)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_usv"));
    c.args(args);
    for (flag, path) in paths {
        c.arg(flag).arg(path);
    }
    c.output().expect("the CLI runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn map() -> PathBuf {
    data("maps/limfjord_crossing.yaml")
}

/// Plans the bundled crossing into `dir/plan.json`.
fn plan_crossing(dir: &Path) -> PathBuf {
    let json = dir.join("plan.json");
    let out = usv(
        &["plan", "--start", "300,140,90", "--goal", "520,560,90"],
        &[
            ("--map", &map()),
            ("--primitives", &data("primitives/gunnerus.usvp")),
            ("--json", &json),
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    json
}

fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// The plan file with every pose moved by (dx, dy).
fn shifted(plan: &Path, to: &Path, dx: f64, dy: f64) {
    let mut report = read_json(plan);
    for p in report["poses"].as_array_mut().unwrap() {
        p[0] = (p[0].as_f64().unwrap() + dx).into();
        p[1] = (p[1].as_f64().unwrap() + dy).into();
    }
    std::fs::write(to, report.to_string()).unwrap();
}

/// The exit code a report's verdict means.
fn code_of(report: &Value) -> i32 {
    if report["verdict"] == "sound" { 0 } else { 6 }
}

#[test]
fn a_plan_file_is_sailed_and_reported() {
    let dir = folder("sail");
    let plan = plan_crossing(&dir);
    let (json, csv, svg, mcap) = (
        dir.join("run.json"),
        dir.join("run.csv"),
        dir.join("run.svg"),
        dir.join("run.mcap"),
    );
    let out = usv(
        &["follow"],
        &[
            ("--map", &map()),
            ("--path", &plan),
            ("--json", &json),
            ("--csv", &csv),
            ("--svg", &svg),
            ("--mcap", &mcap),
        ],
    );
    let report = read_json(&json);
    assert_eq!(
        out.status.code(),
        Some(code_of(&report)),
        "{}",
        stderr(&out)
    );
    let m = &report["metrics"];
    assert_eq!(m["arrived"], true, "{m}");
    assert_eq!(report["non_finite_values"], 0);
    for key in [
        "cross_track_rms_m",
        "cross_track_max_m",
        "min_clearance_m",
        "margin_m",
        "saturation_fraction",
        "sailed_length_m",
        "simulated_s",
    ] {
        assert!(m[key].is_number(), "{key}");
    }
    // the gunnerus footprint's margin, no safety margin
    assert_eq!(m["margin_m"], 3.0);
    let samples = report["samples"].as_array().unwrap();
    let duration = m["simulated_s"].as_f64().unwrap();
    let expected = duration / 0.1 + 1.0;
    assert!(
        (samples.len() as f64 - expected).abs() <= 2.0,
        "{} samples over {duration} s",
        samples.len()
    );
    assert_eq!(report["thrusters"].as_array().unwrap().len(), 2);
    assert_eq!(report["plans"].as_array().unwrap().len(), 1);
    let csv = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(csv.lines().count(), samples.len() + 1);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    assert!(std::fs::metadata(&mcap).unwrap().len() > 1000);

    // nothing is overwritten unasked
    let out = usv(
        &["follow"],
        &[
            ("--map", &map()),
            ("--path", &plan),
            ("--csv", &dir.join("run.csv")),
        ],
    );
    assert_eq!(out.status.code(), Some(4));
    assert!(stderr(&out).contains("--force"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_weather_a_bad_controller_and_bad_plan_files_are_bad_input() {
    let dir = folder("bad");
    let plan = plan_crossing(&dir);
    for (flag, value) in [
        ("--wind", "nan,0"),
        ("--wind", "-3,0"),
        ("--current", "1,inf"),
        ("--current", "1"),
        ("--controller", "pid"),
        ("--replan-cross-track", "-1"),
        ("--dt", "0"),
        ("--dt", "1e-9"),
        ("--dt", "nan"),
        ("--record-interval", "-0.1"),
        ("--record-interval", "1e9"),
    ] {
        let out = usv(
            &["follow", flag, value],
            &[("--map", &map()), ("--path", &plan)],
        );
        assert_eq!(
            out.status.code(),
            Some(4),
            "{flag} {value}: {}",
            stderr(&out)
        );
        assert!(
            stderr(&out).contains(flag),
            "{flag} {value}: {}",
            stderr(&out)
        );
    }

    let off_map = dir.join("off_map.json");
    shifted(&plan, &off_map, 5000.0, 0.0);
    let out = usv(&["follow"], &[("--map", &map()), ("--path", &off_map)]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    assert!(stderr(&out).contains("outside the map"), "{}", stderr(&out));

    let malformed = dir.join("malformed.json");
    std::fs::write(&malformed, "{\"found\": true, \"poses\": [[1, 2]").unwrap();
    let out = usv(&["follow"], &[("--map", &map()), ("--path", &malformed)]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    assert!(stderr(&out).contains("malformed.json"), "{}", stderr(&out));

    // a plan that would keep the simulation busy for days is refused, not sailed
    let mut endless = read_json(&plan);
    let poses = endless["poses"].as_array_mut().unwrap();
    let last = poses.len() - 1;
    poses[last][5] = 1e12.into();
    let endless_path = dir.join("endless.json");
    std::fs::write(&endless_path, endless.to_string()).unwrap();
    let out = usv(&["follow"], &[("--map", &map()), ("--path", &endless_path)]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--time-limit-factor"),
        "{}",
        stderr(&out)
    );

    let mut failed = read_json(&plan);
    failed["found"] = false.into();
    failed["error"] = "no path".into();
    let failed_path = dir.join("failed.json");
    std::fs::write(&failed_path, failed.to_string()).unwrap();
    let out = usv(&["follow"], &[("--map", &map()), ("--path", &failed_path)]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    assert!(stderr(&out).contains("failed.json"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_plan_into_the_bank_collides_and_exits_6() {
    let dir = folder("collide");
    let plan = plan_crossing(&dir);
    // 110 m south: the start lies on the bank (the planner refuses a start at y = 20)
    let into_bank = dir.join("into_bank.json");
    shifted(&plan, &into_bank, 0.0, -110.0);
    let json = dir.join("run.json");
    let out = usv(
        &["follow"],
        &[("--map", &map()), ("--path", &into_bank), ("--json", &json)],
    );
    assert_eq!(out.status.code(), Some(6), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("COLLIDED"));
    let report = read_json(&json);
    assert_eq!(report["verdict"], "collided");
    assert!(report["metrics"]["collisions"].as_u64().unwrap() >= 1);
    assert_eq!(report["metrics"]["min_clearance_m"], 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_follow_plans_then_sails_in_one_go() {
    let dir = folder("plan-follow");
    let (plan, run) = (dir.join("plan.json"), dir.join("run.json"));
    let args = ["plan", "--start", "300,140,90", "--goal", "520,560,90"];
    let set = data("primitives/gunnerus.usvp");
    let out = usv(
        &[&args[..], &["--follow", "--current", "0.3,45"]].concat(),
        &[
            ("--map", &map()),
            ("--primitives", &set),
            ("--json", &plan),
            ("--follow-json", &run),
        ],
    );
    let report = read_json(&run);
    assert_eq!(
        out.status.code(),
        Some(code_of(&report)),
        "{}",
        stderr(&out)
    );
    assert_eq!(read_json(&plan)["found"], true);
    assert_eq!(report["plans"][0]["poses"], read_json(&plan)["poses"]);
    // the controllers are tuned elsewhere: whether it arrives in this current is not held
    assert!(report["metrics"]["arrived"].is_boolean());

    // the follow flags without --follow are refused
    let out = usv(
        &[&args[..], &["--wind", "5,0"]].concat(),
        &[("--map", &map()), ("--primitives", &set)],
    );
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    assert!(stderr(&out).contains("--follow"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}
