//! Logs with targets, read back: a plan among traffic and a closed-loop encounter run have
//! the targets on `/traffic/targets` (`foxglove.SceneUpdate`), one message per second of the
//! run and at its end, each target's hull and hard region in it, every message in time order.

use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use serde_json::Value;

use usv_engine::bundled::gunnerus_primitives;
use usv_engine::encounters::{Case, IgnoreTraffic, SuiteOptions, run_case};
use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_engine::output::traffic::{TARGETS_TOPIC, TrafficLayer, grid_times, message_times};
use usv_engine::output::{PlanOutputs, PlanReport, write_plan_outputs_among};
use usv_engine::traffic::Traffic;
use usv_engine::traffic::geometry::point_segment_distance;
use usv_engine::traffic::predict::hull_capsule;
use usv_engine::{Error, MapPose, PlanOptions, Planner, PlannerOptions};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("usv-traffic-logs-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every message of a log: (topic, schema name, log time ns, JSON).
fn read_log(bytes: &[u8]) -> Vec<(String, String, u64, Value)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            assert_eq!(m.channel.message_encoding, "json");
            (
                m.channel.topic.clone(),
                schema.name.clone(),
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect()
}

fn counts(log: &[(String, String, u64, Value)]) -> BTreeMap<String, usize> {
    let mut c = BTreeMap::new();
    for (topic, ..) in log {
        *c.entry(topic.clone()).or_default() += 1;
    }
    c
}

fn point(p: &Value) -> (f64, f64) {
    (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap())
}

#[test]
fn a_plan_among_traffic_logs_its_targets_hulls_and_regions() {
    let map = OccupancyMap::from_cells(
        300,
        300,
        1.0,
        Origin::new(0.0, 0.0),
        vec![Occupancy::Free; 300 * 300],
    )
    .unwrap();
    let set = gunnerus_primitives().unwrap();
    let footprint = set.spec.footprint.clone();
    let planner = Planner::new(map, set, &PlannerOptions::default()).unwrap();
    let traffic = Traffic::parse(
        r#"{"targets": [{"id": "P", "x_m": 260.0, "y_m": 290.0, "course_deg": 180.0,
            "speed_m_s": 2.0, "length_m": 31.25, "beam_m": 9.6}]}"#,
        "passing.json".as_ref(),
    )
    .unwrap();
    let (start, goal) = (
        MapPose::at_rest(150.0, 30.0, FRAC_PI_2),
        MapPose::at_rest(150.0, 270.0, FRAC_PI_2),
    );
    let result = planner.plan_in_traffic(&start, &goal, &traffic, 0.0, &PlanOptions::default());
    let report = PlanReport::in_traffic(&result, start, goal, &traffic.options);
    let found = result.unwrap();
    let layer = TrafficLayer::planned(&traffic, 0.0);
    let dir = temp_dir("plan");
    let write = |name: &str, layer: Option<&TrafficLayer>| {
        let path = dir.join(name);
        write_plan_outputs_among(
            &report,
            planner.map(),
            &footprint,
            layer,
            PlanOutputs {
                mcap: Some(&path),
                ..PlanOutputs::default()
            },
        )
        .unwrap();
        std::fs::read(path).unwrap()
    };
    let bytes = write("among.mcap", Some(&layer));
    assert_eq!(
        bytes,
        write("again.mcap", Some(&layer)),
        "same inputs, same bytes"
    );
    let log = read_log(&bytes);
    let poses = &found.path.poses;
    let times = grid_times(poses[0].t_s, poses[poses.len() - 1].t_s);
    let c = counts(&log);
    assert_eq!(c["/map"], 1);
    assert_eq!(c["/plan/path"], 1);
    assert!(c["/plan/footprints"] >= 2);
    assert_eq!(c[TARGETS_TOPIC], times.len());
    assert!(times.len() as f64 >= found.path.duration_s - poses[0].t_s);
    assert!(
        log.windows(2).all(|w| w[0].2 <= w[1].2),
        "messages out of time order"
    );
    let clearance = traffic.options.min_passing_distance_m + 0.5 * 9.6;
    for (topic, schema, t_ns, m) in &log {
        if topic != TARGETS_TOPIC {
            continue;
        }
        assert_eq!(schema, "foxglove.SceneUpdate");
        let entities = m["entities"].as_array().unwrap();
        assert_eq!(entities.len(), 1);
        assert_eq!(entities[0]["id"], "target-P");
        let lines = entities[0]["lines"].as_array().unwrap();
        assert_eq!(lines.len(), 2, "hull and region");
        // the hull: 4 corners of the 31.25 × 9.6 m rectangle, centred where the target is
        let t_s = *t_ns as f64 * 1e-9;
        let s = traffic.targets[0].state_at(t_s);
        let hull: Vec<(f64, f64)> = lines[0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(point)
            .collect();
        assert_eq!(hull.len(), 4);
        let (cx, cy) = (
            hull.iter().map(|p| p.0).sum::<f64>() / 4.0,
            hull.iter().map(|p| p.1).sum::<f64>() / 4.0,
        );
        assert!((cx - s.x_m).hypot(cy - s.y_m) < 1e-6, "{t_s}: ({cx}, {cy})");
        // the region keeps the passing distance (and more: the uncertainty) from the hull
        let centre_line = hull_capsule(31.25, 9.6, &s, 0.0);
        for p in lines[1]["points"].as_array().unwrap().iter().map(point) {
            let d = point_segment_distance(p, centre_line.a, centre_line.b);
            assert!(
                d >= clearance - 1e-6,
                "{t_s}: region point {p:?} {d} m from the hull's centre line"
            );
        }
    }
    // Without traffic: no targets channel.
    let plain = read_log(&write("plain.mcap", None));
    assert!(!counts(&plain).contains_key(TARGETS_TOPIC));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/encounters")
}

/// The suite's logs of a closed-loop case (the blind baseline, fast to plan): the plan's
/// and the run's, the run's targets at each second of its samples, the plans as replanned;
/// existing logs are refused before anything runs.
#[test]
fn the_suite_logs_a_closed_loop_case_with_its_targets() {
    let case = Case::load(&cases_dir().join("imazu_01.json")).unwrap();
    let map = OccupancyMap::load_ros_yaml(&case.map_path).unwrap();
    let planner = std::sync::Arc::new(
        Planner::new(
            map,
            gunnerus_primitives().unwrap(),
            &PlannerOptions::default(),
        )
        .unwrap(),
    );
    let model =
        usv_engine::dynamics::model::Model::new(usv_engine::dynamics::vessel::Vessel::gunnerus())
            .unwrap();
    let dir = temp_dir("suite");
    let options = SuiteOptions {
        closed_loop: true,
        replan_period_s: 30.0,
        mcap_dir: Some(dir.clone()),
        ..SuiteOptions::default()
    };
    let row = run_case(&case, &planner, &IgnoreTraffic::default(), &model, &options).unwrap();
    let cl = row.closed_loop.unwrap();
    let (plan_log, run_log) = options.log_paths("imazu_01").unwrap();
    let plan = read_log(&std::fs::read(&plan_log).unwrap());
    assert!(counts(&plan)[TARGETS_TOPIC] >= 100);
    let run = read_log(&std::fs::read(&run_log).unwrap());
    let c = counts(&run);
    let sample_times: Vec<f64> = run
        .iter()
        .filter(|m| m.0 == "/vessel/pose")
        .map(|m| m.2 as f64 * 1e-9)
        .collect();
    assert_eq!(
        c[TARGETS_TOPIC],
        message_times(sample_times.iter().copied()).len()
    );
    assert_eq!(c["/plan/path"], 1 + cl.replans);
    for (topic, schema, _, m) in &run {
        if topic == TARGETS_TOPIC {
            assert_eq!(schema, "foxglove.SceneUpdate");
            assert_eq!(m["entities"][0]["id"], "target-T1");
            assert_eq!(m["entities"][0]["lines"].as_array().unwrap().len(), 2);
        }
    }
    // A second run is refused at once: the logs exist.
    let e = usv_engine::encounters::run_suite(
        &[case],
        &|_| Ok(planner.clone()),
        &IgnoreTraffic::default(),
        &model,
        &options,
    )
    .unwrap_err();
    assert!(matches!(e, Error::OutputExists { .. }), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
