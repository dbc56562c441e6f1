//! MCAP logs of a closed-loop run that Foxglove opens: the map, the plans, the vessel's
//! pose (as a pose and as the `map` → `vessel` transform), its hull and the follower's
//! signals, each at the run's sample times.
//!
//! | topic | schema | messages |
//! | --- | --- | --- |
//! | `/map` | `foxglove.Grid` | 1, at t = 0 |
//! | `/plan/path` | `foxglove.PosesInFrame` | one per plan followed, when it was taken |
//! | `/vessel/pose` | `foxglove.PoseInFrame` | one per sample |
//! | `/tf` | `foxglove.FrameTransform` | one per sample |
//! | `/vessel/hull` | `foxglove.SceneUpdate` | one per sample (red while touching) |
//! | `/follower/signals` | `usv.FollowerSignals` | one per sample |
//! | `/traffic/targets` | `foxglove.SceneUpdate` | a run among traffic only: the targets' hulls and hard regions at each sample passing another second, and at the last |
//!
//! Log and publish times are the sample times (ns from the run's start); the wall time of
//! the run is not logged, so the same run gives the same bytes.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use serde_json::{Value, json};

use super::follow::mode_name;
use super::mcap::{
    FRAME_ID, GRID_SCHEMA, GridLayer, Log, POSES_SCHEMA, SCENE_SCHEMA, grid_message, pose, time,
};
use super::traffic::{TARGETS_TOPIC, TrafficLayer, message_times};
use crate::follow::{FollowRun, FollowSample};

/// The vessel's frame in the transforms (child of [`FRAME_ID`]).
pub const VESSEL_FRAME_ID: &str = "vessel";

const POSE_SCHEMA: &str = r#"{"title":"foxglove.PoseInFrame","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"pose":{"type":"object"}}}"#;
const TRANSFORM_SCHEMA: &str = r#"{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"rotation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"#;

/// The name of the signals' schema.
pub const SIGNALS_SCHEMA_NAME: &str = "usv.FollowerSignals";

fn signals_schema() -> String {
    let number = json!({"type": "number"});
    let mut properties = serde_json::Map::new();
    properties.insert(
        "timestamp".into(),
        json!({"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}),
    );
    properties.insert(
        "mode".into(),
        json!({"type": "string", "enum": ["sailing", "pivoting", "holding"]}),
    );
    for key in SIGNAL_NUMBERS {
        properties.insert(key.into(), number.clone());
    }
    properties.insert("collision".into(), json!({"type": "boolean"}));
    properties.insert("saturated".into(), json!({"type": "boolean"}));
    let mut thruster = serde_json::Map::new();
    thruster.insert("name".into(), json!({"type": "string"}));
    for key in THRUSTER_NUMBERS {
        thruster.insert(key.into(), number.clone());
    }
    properties.insert(
        "thrusters".into(),
        json!({"type": "array", "items": {"type": "object", "properties": thruster}}),
    );
    json!({"title": SIGNALS_SCHEMA_NAME, "type": "object", "properties": properties}).to_string()
}

/// The numbers of a signals message, besides its thrusters'.
const SIGNAL_NUMBERS: [&str; 12] = [
    "t_s",
    "speed_m_s",
    "desired_speed_m_s",
    "yaw_rate_rad_s",
    "heading_rad",
    "desired_heading_rad",
    "cross_track_m",
    "along_track_m",
    "heading_error_rad",
    "guidance_error_rad",
    "crab_angle_rad",
    "clearance_m",
];

/// The numbers of one thruster in a signals message.
const THRUSTER_NUMBERS: [&str; 4] = [
    "thrust_commanded_n",
    "thrust_n",
    "angle_commanded_rad",
    "angle_rad",
];

fn signals_message(s: &FollowSample, thrusters: &[String]) -> Value {
    let per_thruster: Vec<Value> = thrusters
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let at = |v: &[f64]| v.get(i).copied().unwrap_or(f64::NAN);
            json!({
                "name": name,
                "thrust_commanded_n": at(&s.thrust_commanded_n),
                "thrust_n": at(&s.thrust_n),
                "angle_commanded_rad": at(&s.angle_commanded_rad),
                "angle_rad": at(&s.angle_rad),
            })
        })
        .collect();
    json!({
        "timestamp": time(s.t_s),
        "t_s": s.t_s,
        "mode": mode_name(s.mode),
        "speed_m_s": s.speed_m_s,
        "desired_speed_m_s": s.desired_speed_m_s,
        "yaw_rate_rad_s": s.yaw_rate_rad_s,
        "heading_rad": s.heading_rad,
        "desired_heading_rad": s.desired_heading_rad,
        "cross_track_m": s.cross_track_m,
        "along_track_m": s.along_track_m,
        "heading_error_rad": s.heading_error_rad,
        "guidance_error_rad": s.guidance_error_rad,
        "crab_angle_rad": s.crab_angle_rad,
        "clearance_m": s.clearance_m,
        "collision": s.collision,
        "saturated": s.saturated,
        "thrusters": per_thruster,
    })
}

fn hull_message(s: &FollowSample, hull_m: &[[f64; 2]]) -> Value {
    let (sin, cos) = s.heading_rad.sin_cos();
    let mut points: Vec<Value> = hull_m
        .iter()
        .map(|&[bx, by]| {
            json!({"x": s.x_m + cos * bx - sin * by, "y": s.y_m + sin * bx + cos * by, "z": 0.0})
        })
        .collect();
    if let Some(first) = points.first().cloned() {
        points.push(first);
    }
    let color = if s.collision {
        json!({"r": 0.9, "g": 0.1, "b": 0.1, "a": 1.0})
    } else {
        json!({"r": 0.1, "g": 0.4, "b": 0.9, "a": 1.0})
    };
    // one entity, replaced at every sample (same id); a line strip (type 0) closed by hand
    let entity = json!({
        "timestamp": time(s.t_s), "frame_id": FRAME_ID, "id": "hull",
        "lifetime": time(0.0), "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": [],
        "lines": [{"type": 0, "pose": pose(0.0, 0.0, 0.0), "thickness": 2.0, "scale_invariant": true,
                   "points": points, "color": color, "colors": [], "indices": []}],
    });
    json!({"deletions": [], "entities": [entity]})
}

/// Writes the log of `run` on `grid` (see the module's table). Deterministic: the same run
/// gives the same bytes.
pub fn write_follow_mcap<W: Write + Seek>(
    out: W,
    grid: &GridLayer<'_>,
    run: &FollowRun,
) -> Result<(), mcap::McapError> {
    write_follow_mcap_among(out, grid, run, None)
}

/// [`write_follow_mcap`] of a run among `traffic`: the targets too, on
/// [`TARGETS_TOPIC`] (see the module's table). Without it, the bytes of
/// [`write_follow_mcap`].
pub fn write_follow_mcap_among<W: Write + Seek>(
    out: W,
    grid: &GridLayer<'_>,
    run: &FollowRun,
    traffic: Option<&TrafficLayer>,
) -> Result<(), mcap::McapError> {
    let writer = mcap::Writer::with_options(out, mcap::WriteOptions::new().library("usv"))?;
    let mut log = Log {
        writer,
        sequence: 0,
    };
    let no_meta = BTreeMap::new();
    let w = &mut log.writer;
    let grid_schema = w.add_schema("foxglove.Grid", "jsonschema", GRID_SCHEMA.as_bytes())?;
    let poses_schema = w.add_schema(
        "foxglove.PosesInFrame",
        "jsonschema",
        POSES_SCHEMA.as_bytes(),
    )?;
    let pose_schema = w.add_schema("foxglove.PoseInFrame", "jsonschema", POSE_SCHEMA.as_bytes())?;
    let tf_schema = w.add_schema(
        "foxglove.FrameTransform",
        "jsonschema",
        TRANSFORM_SCHEMA.as_bytes(),
    )?;
    let scene_schema = w.add_schema(
        "foxglove.SceneUpdate",
        "jsonschema",
        SCENE_SCHEMA.as_bytes(),
    )?;
    let signals_schema_id = w.add_schema(
        SIGNALS_SCHEMA_NAME,
        "jsonschema",
        signals_schema().as_bytes(),
    )?;
    let map_channel = w.add_channel(grid_schema, "/map", "json", &no_meta)?;
    let path_channel = w.add_channel(poses_schema, "/plan/path", "json", &no_meta)?;
    let pose_channel = w.add_channel(pose_schema, "/vessel/pose", "json", &no_meta)?;
    let tf_channel = w.add_channel(tf_schema, "/tf", "json", &no_meta)?;
    let hull_channel = w.add_channel(scene_schema, "/vessel/hull", "json", &no_meta)?;
    let signals_channel =
        w.add_channel(signals_schema_id, "/follower/signals", "json", &no_meta)?;
    let targets = match traffic {
        Some(layer) => Some((
            layer,
            w.add_channel(scene_schema, TARGETS_TOPIC, "json", &no_meta)?,
        )),
        None => None,
    };
    let mut target_times = match targets {
        Some(_) => message_times(run.samples.iter().map(|s| s.t_s)),
        None => Vec::new(),
    }
    .into_iter()
    .peekable();

    log.write(map_channel, 0.0, &grid_message(grid))?;
    let plan_message = |from_t_s: f64, poses: &[[f64; 6]]| {
        let poses: Vec<Value> = poses.iter().map(|p| pose(p[0], p[1], p[2])).collect();
        json!({"timestamp": time(from_t_s), "frame_id": FRAME_ID, "poses": poses})
    };
    // every message in time order: a plan when its time comes, among the samples
    let mut plans = run.plans.iter().peekable();
    for s in &run.samples {
        while let Some(p) = plans.next_if(|p| p.from_t_s <= s.t_s + 1e-9) {
            log.write(
                path_channel,
                p.from_t_s,
                &plan_message(p.from_t_s, &p.poses),
            )?;
        }
        let half = s.heading_rad / 2.0;
        log.write(
            pose_channel,
            s.t_s,
            &json!({"timestamp": time(s.t_s), "frame_id": FRAME_ID,
                    "pose": pose(s.x_m, s.y_m, s.heading_rad)}),
        )?;
        log.write(
            tf_channel,
            s.t_s,
            &json!({"timestamp": time(s.t_s), "parent_frame_id": FRAME_ID,
                    "child_frame_id": VESSEL_FRAME_ID,
                    "translation": {"x": s.x_m, "y": s.y_m, "z": 0.0},
                    "rotation": {"x": 0.0, "y": 0.0, "z": half.sin(), "w": half.cos()}}),
        )?;
        log.write(hull_channel, s.t_s, &hull_message(s, &run.hull_m))?;
        log.write(signals_channel, s.t_s, &signals_message(s, &run.thrusters))?;
        if let Some((layer, channel)) = targets {
            while let Some(t) = target_times.next_if(|t| *t <= s.t_s + 1e-9) {
                log.write(channel, t, &layer.scene_update(t))?;
            }
        }
    }
    for p in plans {
        log.write(
            path_channel,
            p.from_t_s,
            &plan_message(p.from_t_s, &p.poses),
        )?;
    }
    log.writer.finish()?;
    Ok(())
}
