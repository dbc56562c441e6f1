//! `usv plan --traffic`: a plan among targets keeps the minimum passing distance, reports
//! them, draws and logs them; bad traffic and a start inside a target's region exit 4
//! naming what is wrong. Small scenes (300 m of open water, one target passing at about
//! 100 m) keep each plan well under a second.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod support;
use support::data;

/// A folder of its own for one test, with a 300 × 300 m open-water map at 1 m cells.
fn scene(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("usv-plan-traffic-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut pgm = b"P5\n300 300\n255\n".to_vec();
    pgm.extend(std::iter::repeat_n(254u8, 300 * 300));
    std::fs::write(dir.join("sea.pgm"), pgm).unwrap();
    dir
}

/// A southbound target that passes east of our northbound track at about 100 m.
const PASSING: &str = r#"{"targets": [{"id": "P", "x_m": 260.0, "y_m": 290.0, "course_deg": 180.0,
    "speed_m_s": 2.0, "length_m": 31.25, "beam_m": 9.6}]}"#;

fn plan(dir: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(["plan", "--resolution", "1", "--map"])
        .arg(dir.join("sea.pgm"))
        .arg("--primitives")
        .arg(data("primitives/gunnerus.usvp"))
        .args(["--start", "150,30,90", "--goal", "150,270,90", "--force"])
        .args(extra)
        .output()
        .unwrap()
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_plan_among_traffic_keeps_its_distance_reports_and_logs_the_targets() {
    let dir = scene("ok");
    let traffic = dir.join("traffic.json");
    std::fs::write(&traffic, PASSING).unwrap();
    let (out_json, svg, mcap) = (dir.join("p.json"), dir.join("p.svg"), dir.join("p.mcap"));
    let o = plan(
        &dir,
        &[
            "--traffic",
            traffic.to_str().unwrap(),
            "--json",
            out_json.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
            "--mcap",
            mcap.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report = json(&out_json);
    assert_eq!(report["found"], true);
    let t = &report["traffic"];
    assert_eq!(t["targets"][0]["id"], "P");
    assert!(t["targets"][0]["encounter"].is_string());
    let d = t["min_passing_distance_m"].as_f64().unwrap();
    let sep = t["min_separation_m"].as_f64().unwrap();
    assert!(sep >= d, "passed at {sep} m < {d} m");
    assert_eq!(t["targets"][0]["min_separation_m"].as_f64().unwrap(), sep);
    // every pose keeps its time, increasing
    let times: Vec<f64> = report["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[5].as_f64().unwrap())
        .collect();
    assert!(times.windows(2).all(|w| w[1] >= w[0]), "{times:?}");
    // the picture names the target; the log has its channel (read back in the engine's tests)
    assert!(std::fs::read_to_string(&svg).unwrap().contains(">P<"));
    let log = std::fs::read(&mcap).unwrap();
    assert!(log.starts_with(b"\x89MCAP0\r\n"));
    assert!(
        log.windows(16).any(|w| w == b"/traffic/targets"),
        "no targets channel"
    );

    // The same targets placed by the file's clock: the file at t = 40 s is the file moved
    // 80 m south at t = 0; the plans are the same.
    let later = dir.join("later.json");
    std::fs::write(&later, PASSING.replace("290.0", "370.0")).unwrap();
    let shifted = dir.join("shifted.json");
    let o = plan(
        &dir,
        &[
            "--traffic",
            later.to_str().unwrap(),
            "--traffic-start-time",
            "40",
            "--json",
            shifted.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let shifted = json(&shifted);
    assert_eq!(shifted["poses"], report["poses"]);
    assert_eq!(shifted["traffic"]["start_time_s"], 40.0);

    // No traffic flag: the static report, without a `traffic` key.
    let plain = dir.join("plain.json");
    let o = plan(&dir, &["--json", plain.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(json(&plain).get("traffic").is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_traffic_and_a_start_in_a_target_region_exit_4_naming_what() {
    let dir = scene("bad");
    let cases: BTreeMap<&str, (String, &[&str])> = BTreeMap::from([
        (
            "negative length",
            (
                PASSING.replace("\"length_m\": 31.25", "\"length_m\": -3"),
                &["`P`", "length_m"][..],
            ),
        ),
        (
            "negative speed",
            (
                PASSING.replace("\"speed_m_s\": 2.0", "\"speed_m_s\": -1"),
                &["`P`", "speed_m_s"][..],
            ),
        ),
        (
            "a typo",
            (
                PASSING.replace("speed_m_s", "speed_kn"),
                &["`P`", "speed_kn"][..],
            ),
        ),
        (
            "not JSON",
            ("{\"targets\": [".to_string(), &["not JSON"][..]),
        ),
        (
            "start inside the region",
            (
                PASSING.replace(
                    "\"x_m\": 260.0, \"y_m\": 290.0",
                    "\"x_m\": 180.0, \"y_m\": 30.0",
                ),
                &["start lies inside", "`P`"][..],
            ),
        ),
    ]);
    for (what, (text, words)) in cases {
        let path = dir.join("traffic.json");
        std::fs::write(&path, &text).unwrap();
        let o = plan(&dir, &["--traffic", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(4), "{what}: {}", stderr(&o));
        for w in words {
            assert!(
                stderr(&o).contains(w),
                "{what}: {w:?} not in {}",
                stderr(&o)
            );
        }
    }
    // A time budget is not applied among traffic: refused, not ignored.
    std::fs::write(dir.join("traffic.json"), PASSING).unwrap();
    let path = dir.join("traffic.json");
    let o = plan(
        &dir,
        &["--traffic", path.to_str().unwrap(), "--time-limit", "5"],
    );
    assert_eq!(o.status.code(), Some(4));
    assert!(stderr(&o).contains("--time-limit"), "{}", stderr(&o));
    // --traffic-start-time needs --traffic.
    let o = plan(&dir, &["--traffic-start-time", "3"]);
    assert_eq!(o.status.code(), Some(4));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--traffic --follow`: the plan is sailed among the file's targets, replanned every
/// period from their state then; the run's outputs draw and log them, and the report
/// names each target with its closest approach.
#[test]
fn a_plan_among_traffic_is_sailed_among_the_targets() {
    let dir = scene("follow");
    let traffic = dir.join("traffic.json");
    std::fs::write(&traffic, PASSING).unwrap();
    let (run_json, run_mcap) = (dir.join("run.json"), dir.join("run.mcap"));
    let o = plan(
        &dir,
        &[
            "--traffic",
            traffic.to_str().unwrap(),
            "--follow",
            "--replan-period",
            "10",
            "--follow-json",
            run_json.to_str().unwrap(),
            "--follow-mcap",
            run_mcap.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("sailed: arrived"), "{stdout}");
    assert!(stdout.contains("  P: closest"), "{stdout}");
    let run = json(&run_json);
    assert_eq!(run["metrics"]["collisions"], 0);
    let events = run["replan_events"].as_array().unwrap();
    assert!(events.len() >= 10, "{events:?}");
    assert!(events.iter().all(|e| e["reason"] == "periodic"));
    let log = std::fs::read(&run_mcap).unwrap();
    assert!(
        log.windows(16).any(|w| w == b"/traffic/targets"),
        "no targets channel"
    );
    // a bad period is refused before anything is planned
    let o = plan(
        &dir,
        &[
            "--traffic",
            traffic.to_str().unwrap(),
            "--follow",
            "--replan-period",
            "0",
        ],
    );
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The traffic file's `options` are the ones the plan keeps: a wider passing distance is
/// reported and kept; one that takes in the start is refused as such.
#[test]
fn the_traffic_files_options_are_the_plans() {
    let dir = scene("options");
    let with = |options: &str| PASSING.replacen("]}", &format!("], \"options\": {options}}}"), 1);
    let run = |name: &str, text: &str| {
        let (traffic, out) = (
            dir.join(format!("{name}.json")),
            dir.join(format!("{name}.out.json")),
        );
        std::fs::write(&traffic, text).unwrap();
        let o = plan(
            &dir,
            &[
                "--traffic",
                traffic.to_str().unwrap(),
                "--json",
                out.to_str().unwrap(),
            ],
        );
        (o, out)
    };
    let (o, default_out) = run("default", PASSING);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let default_sep = json(&default_out)["traffic"]["min_separation_m"]
        .as_f64()
        .unwrap();
    let (o, wide_out) = run("wide", &with(r#"{"min_passing_distance_m": 120}"#));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let t = json(&wide_out)["traffic"].clone();
    assert_eq!(t["min_passing_distance_m"].as_f64(), Some(120.0));
    let sep = t["min_separation_m"].as_f64().unwrap();
    assert!(sep >= 120.0, "passed at {sep} m < 120 m");
    assert!(
        default_sep < 120.0,
        "the default plan passed at {default_sep} m: the test shows nothing"
    );
    let (o, _) = run("huge", &with(r#"{"min_passing_distance_m": 400}"#));
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("inside the predicted region of target `P`"),
        "{}",
        stderr(&o)
    );
    let (o, _) = run("typo", &with(r#"{"port_turn_wieght": 1}"#));
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("options.port_turn_wieght"),
        "{}",
        stderr(&o)
    );
}
