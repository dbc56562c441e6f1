//! The outputs of a closed-loop run of the bundled crossing: the MCAP read back with the
//! `mcap` crate's reader (channels, schemas, message counts, the same bytes twice), the
//! JSON report, the CSV and the SVG.

use std::collections::BTreeMap;
use std::io::Cursor;

use serde_json::Value;

use usv_engine::PlanOptions;
use usv_engine::follow::{FollowOptions, FollowRun};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::output::follow::follow_csv;
use usv_engine::output::follow_mcap::write_follow_mcap;
use usv_engine::output::mcap::{GridLayer, occupancy_cells};
use usv_engine::output::{FollowOutputs, FollowReport, write_follow_outputs};

mod support;

fn crossing_run() -> (FollowRun, OccupancyMap) {
    let c = support::crossing();
    let plan = c
        .planner
        .plan(&c.start, &c.goal, &PlanOptions::default())
        .unwrap();
    let run = support::sail(&c.planner, &c.map, &plan, c.goal, &FollowOptions::default()).unwrap();
    (run, c.map)
}

#[test]
fn a_run_logs_every_sample_on_every_channel_and_writes_its_reports() {
    let (run, map) = crossing_run();
    // the controllers are tuned elsewhere: the outputs are checked whatever the verdict
    assert!(run.metrics.arrived, "{:?}", run.metrics);
    let n = run.samples.len();
    assert!(n > 100);
    let cells = occupancy_cells(&map);
    let grid = GridLayer::of(&map, &cells);
    let mut bytes = Cursor::new(Vec::new());
    write_follow_mcap(&mut bytes, &grid, &run).unwrap();
    let bytes = bytes.into_inner();

    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut schemas: BTreeMap<String, String> = BTreeMap::new();
    for channel in summary.channels.values() {
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(channel.message_encoding, "json");
        serde_json::from_slice::<Value>(&schema.data).expect("the schema is JSON");
        schemas.insert(channel.topic.clone(), schema.name.clone());
    }
    let expected: BTreeMap<String, String> = [
        ("/map", "foxglove.Grid"),
        ("/plan/path", "foxglove.PosesInFrame"),
        ("/vessel/pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/vessel/hull", "foxglove.SceneUpdate"),
        ("/follower/signals", "usv.FollowerSignals"),
    ]
    .into_iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect();
    assert_eq!(schemas, expected);

    let mut counts = BTreeMap::<String, usize>::new();
    let mut last_time = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert!(message.log_time >= last_time, "messages in time order");
        last_time = message.log_time;
        *counts.entry(message.channel.topic.clone()).or_default() += 1;
        let value: Value = serde_json::from_slice(&message.data).unwrap();
        match message.channel.topic.as_str() {
            "/follower/signals" => {
                let thrusters = value["thrusters"].as_array().unwrap();
                assert_eq!(thrusters.len(), run.thrusters.len());
                for key in [
                    "thrust_commanded_n",
                    "thrust_n",
                    "angle_commanded_rad",
                    "angle_rad",
                ] {
                    assert!(thrusters[0][key].is_number(), "{key}");
                }
                for key in [
                    "guidance_error_rad",
                    "cross_track_m",
                    "speed_m_s",
                    "desired_speed_m_s",
                ] {
                    assert!(value[key].is_number(), "{key}");
                }
            }
            "/tf" => {
                assert_eq!(value["parent_frame_id"], "map");
                assert_eq!(value["child_frame_id"], "vessel");
            }
            "/vessel/hull" => {
                let points = value["entities"][0]["lines"][0]["points"]
                    .as_array()
                    .unwrap();
                assert_eq!(points.len(), run.hull_m.len() + 1, "a closed outline");
            }
            _ => {}
        }
    }
    assert_eq!(counts["/map"], 1);
    assert_eq!(counts["/plan/path"], run.plans.len());
    for topic in ["/vessel/pose", "/tf", "/vessel/hull", "/follower/signals"] {
        assert_eq!(counts[topic], n, "{topic}");
    }
    // the last message is stamped with the last sample's time
    let last_s = run.samples.last().unwrap().t_s;
    assert_eq!(last_time, (last_s * 1e9).round() as u64);

    let mut again = Cursor::new(Vec::new());
    write_follow_mcap(&mut again, &grid, &run).unwrap();
    assert_eq!(again.into_inner(), bytes, "the same run, the same bytes");

    // the JSON: verdict and metrics first, every sample, no NaN turned into null
    let report: Value = serde_json::from_str(&FollowReport::new(&run).json()).unwrap();
    let verdict = serde_json::to_value(run.metrics.verdict()).unwrap();
    assert_eq!(report["verdict"], verdict);
    assert_eq!(report["metrics"]["arrived"], true);
    assert_eq!(report["non_finite_values"], 0);
    assert_eq!(report["samples"].as_array().unwrap().len(), n);
    assert!(
        report["samples"].as_array().unwrap().iter().all(|s| s
            .as_object()
            .unwrap()
            .values()
            .all(|v| !v.is_null())),
        "a sample holds no null"
    );

    let csv = follow_csv(&run);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 17 + 4 * run.thrusters.len());
    let name: String = run.thrusters[0]
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    assert!(
        header.contains(&format!("{name}_thrust_commanded_n").as_str()),
        "{header:?}"
    );
    assert_eq!(lines.clone().count(), n);
    assert!(lines.all(|l| l.split(',').count() == header.len()));

    let dir = std::env::temp_dir().join(format!("usv-follow-outputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("run.svg");
    let outputs = FollowOutputs {
        svg: Some(&svg),
        ..FollowOutputs::default()
    };
    outputs.refuse_existing(false).unwrap();
    write_follow_outputs(&run, &map, outputs).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("cross-track (m)"));
    assert!(
        text.matches("<polyline").count() >= 3,
        "plan, track, cross-track"
    );
    assert!(
        outputs.refuse_existing(false).is_err(),
        "not overwritten unasked"
    );
    outputs.refuse_existing(true).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
