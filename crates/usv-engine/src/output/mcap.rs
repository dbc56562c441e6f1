//! MCAP logs of a plan that Foxglove opens: the map as `foxglove.Grid`, the path as
//! `foxglove.PosesInFrame`, footprints along the path as `foxglove.SceneUpdate`.
//!
//! Messages are JSON-encoded with `jsonschema` schemas, which Foxglove decodes by schema
//! name; byte fields (the grid's cells) are base64 strings, as its JSON schemas declare.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use base64::Engine;
use serde_json::{Value, json};

use usv_lattice::map::{Occupancy, OccupancyMap};
use usv_lattice::primitive::Pose;

use super::traffic::{TARGETS_TOPIC, TrafficLayer, grid_times};

/// An occupancy grid to log: `cells` row by row from the bottom (south) row, 0 free to
/// 100 occupied, 255 unknown; `origin` = (x_m, y_m, yaw_rad) of the lower-left corner.
#[derive(Debug, Clone, Copy)]
pub struct GridLayer<'a> {
    /// Columns (cells west to east).
    pub width: usize,
    /// Rows (cells south to north).
    pub height: usize,
    /// Cell size (metres per cell, square cells).
    pub resolution_m: f64,
    /// Pose of the grid's lower-left corner in the map frame: `[x_m, y_m, yaw_rad]`.
    pub origin: [f64; 3],
    /// `width × height` occupancy values, row-major from the south-west corner: 0 free,
    /// 100 occupied, 255 unknown.
    pub cells: &'a [u8],
}

/// The frame all planning messages are in (map frame: x east, y north).
pub const FRAME_ID: &str = "map";

pub(crate) const GRID_SCHEMA: &str = r#"{"title":"foxglove.Grid","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"pose":{"type":"object"},"column_count":{"type":"integer"},"cell_size":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"}}},"row_stride":{"type":"integer"},"cell_stride":{"type":"integer"},"fields":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer"},"type":{"type":"integer"}}}},"data":{"type":"string","contentEncoding":"base64"}}}"#;
pub(crate) const POSES_SCHEMA: &str = r#"{"title":"foxglove.PosesInFrame","type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},"poses":{"type":"array","items":{"type":"object"}}}}"#;
pub(crate) const SCENE_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object"}}}}"#;

pub(crate) fn time(t_s: f64) -> Value {
    let ns = (t_s.max(0.0) * 1e9).round() as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

pub(crate) fn pose(x: f64, y: f64, yaw: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": 0.0},
           "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()}})
}

/// The grid as a `foxglove.Grid` message at t = 0.
pub(crate) fn grid_message(grid: &GridLayer<'_>) -> Value {
    // UINT8 is type 1 in foxglove.NumericType; Foxglove reads rows from the grid's origin.
    json!({
        "timestamp": time(0.0), "frame_id": FRAME_ID,
        "pose": pose(grid.origin[0], grid.origin[1], grid.origin[2]),
        "column_count": grid.width,
        "cell_size": {"x": grid.resolution_m, "y": grid.resolution_m},
        "row_stride": grid.width, "cell_stride": 1,
        "fields": [{"name": "occupancy", "offset": 0, "type": 1}],
        "data": base64::engine::general_purpose::STANDARD.encode(grid.cells),
    })
}

/// A map's cells as grid values: 0 free, 100 occupied, 255 unknown.
pub fn occupancy_cells(map: &OccupancyMap) -> Vec<u8> {
    map.cells()
        .iter()
        .map(|c| match c {
            Occupancy::Free => 0,
            Occupancy::Occupied => 100,
            Occupancy::Unknown => 255,
        })
        .collect()
}

impl<'a> GridLayer<'a> {
    /// The layer of `map` over its `cells` (from [`occupancy_cells`]).
    pub fn of(map: &OccupancyMap, cells: &'a [u8]) -> Self {
        let origin = map.origin();
        Self {
            width: map.width() as usize,
            height: map.height() as usize,
            resolution_m: map.resolution(),
            origin: [origin.x_m, origin.y_m, origin.yaw_rad],
            cells,
        }
    }
}

/// Writes a plan log: one grid message at t = 0, the whole path at t = 0, and the footprint
/// outline at every pose whose time passes another `footprint_every_s`, stamped with its
/// time along the path. Deterministic: the same inputs give the same bytes.
pub fn write_plan_mcap<W: Write + Seek>(
    out: W,
    grid: &GridLayer<'_>,
    poses: &[Pose],
    footprint_m: &[[f64; 2]],
    footprint_every_s: f64,
) -> Result<(), mcap::McapError> {
    write_plan_mcap_among(out, grid, poses, footprint_m, footprint_every_s, None)
}

/// [`write_plan_mcap`] of a plan among traffic: with `traffic`, the targets too on
/// [`TARGETS_TOPIC`] (`foxglove.SceneUpdate`: each target's hull and hard region, every
/// [`super::traffic::TARGETS_EVERY_S`] from the path's first pose and at its last, see
/// [`grid_times`]), every message in time order. Without it, the bytes of [`write_plan_mcap`].
pub fn write_plan_mcap_among<W: Write + Seek>(
    out: W,
    grid: &GridLayer<'_>,
    poses: &[Pose],
    footprint_m: &[[f64; 2]],
    footprint_every_s: f64,
    traffic: Option<&TrafficLayer>,
) -> Result<(), mcap::McapError> {
    let mut writer = mcap::Writer::with_options(out, mcap::WriteOptions::new().library("usv"))?;
    let no_meta = BTreeMap::new();
    let grid_schema = writer.add_schema("foxglove.Grid", "jsonschema", GRID_SCHEMA.as_bytes())?;
    let poses_schema = writer.add_schema(
        "foxglove.PosesInFrame",
        "jsonschema",
        POSES_SCHEMA.as_bytes(),
    )?;
    let scene_schema = writer.add_schema(
        "foxglove.SceneUpdate",
        "jsonschema",
        SCENE_SCHEMA.as_bytes(),
    )?;
    let grid_channel = writer.add_channel(grid_schema, "/map", "json", &no_meta)?;
    let path_channel = writer.add_channel(poses_schema, "/plan/path", "json", &no_meta)?;
    let footprint_channel =
        writer.add_channel(scene_schema, "/plan/footprints", "json", &no_meta)?;
    let targets_channel = match traffic {
        Some(_) => Some(writer.add_channel(scene_schema, TARGETS_TOPIC, "json", &no_meta)?),
        None => None,
    };
    let mut log = Log {
        writer,
        sequence: 0,
    };
    log.write(grid_channel, 0.0, &grid_message(grid))?;

    let path_poses: Vec<Value> = poses
        .iter()
        .map(|p| pose(p.x_m, p.y_m, p.heading_rad))
        .collect();
    log.write(
        path_channel,
        0.0,
        &json!({"timestamp": time(0.0), "frame_id": FRAME_ID, "poses": path_poses}),
    )?;

    // the targets' times, merged in time order with the footprints' (targets first at a tie)
    let targets = traffic.zip(targets_channel);
    let mut target_times = match (targets, poses.first(), poses.last()) {
        (Some(_), Some(first), Some(last)) => grid_times(first.t_s, last.t_s),
        _ => Vec::new(),
    }
    .into_iter()
    .peekable();
    let mut next_s = 0.0;
    for (i, p) in poses.iter().enumerate() {
        if p.t_s + 1e-9 < next_s && i + 1 != poses.len() {
            continue;
        }
        if let Some((layer, channel)) = targets {
            while let Some(t) = target_times.next_if(|t| *t <= p.t_s + 1e-9) {
                log.write(channel, t, &layer.scene_update(t))?;
            }
        }
        next_s = p.t_s + footprint_every_s;
        let (s, c) = p.heading_rad.sin_cos();
        let points: Vec<Value> = footprint_m
            .iter()
            .map(|&[bx, by]| json!({"x": p.x_m + c * bx - s * by, "y": p.y_m + s * bx + c * by, "z": 0.0}))
            .collect();
        let entity = json!({
            "timestamp": time(p.t_s), "frame_id": FRAME_ID, "id": format!("footprint-{i}"),
            "lifetime": time(0.0), "frame_locked": false, "metadata": [],
            "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": [],
            "lines": [{"type": 1, "pose": pose(0.0, 0.0, 0.0), "thickness": 2.0, "scale_invariant": true,
                       "points": points, "color": {"r": 0.1, "g": 0.4, "b": 0.9, "a": 1.0}, "colors": [], "indices": []}],
        });
        log.write(
            footprint_channel,
            p.t_s,
            &json!({"deletions": [], "entities": [entity]}),
        )?;
    }
    if let Some((layer, channel)) = targets {
        for t in target_times {
            log.write(channel, t, &layer.scene_update(t))?;
        }
    }
    log.writer.finish()?;
    Ok(())
}

/// A log being written: the writer and the messages' sequence number.
pub(super) struct Log<W: Write + Seek> {
    pub(super) writer: mcap::Writer<W>,
    pub(super) sequence: u32,
}

impl<W: Write + Seek> Log<W> {
    /// Writes `message` on `channel_id` at `t_s` (seconds from the run's start).
    pub(super) fn write(
        &mut self,
        channel_id: u16,
        t_s: f64,
        message: &Value,
    ) -> Result<(), mcap::McapError> {
        let ns = (t_s.max(0.0) * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, message.to_string().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    #[test]
    fn log_reads_back_with_every_channel_and_message() {
        let cells = vec![0u8, 100, 0, 255, 0, 0];
        let grid = GridLayer {
            width: 3,
            height: 2,
            resolution_m: 2.0,
            origin: [-1.0, -2.0, 0.0],
            cells: &cells,
        };
        let poses: Vec<Pose> = (0..11)
            .map(|i| Pose {
                x_m: f64::from(i),
                y_m: 0.0,
                heading_rad: 0.0,
                curvature_1_m: 0.0,
                speed_m_s: 1.0,
                t_s: f64::from(i),
            })
            .collect();
        let square = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]];
        let mut bytes = Cursor::new(Vec::new());
        write_plan_mcap(&mut bytes, &grid, &poses, &square, 5.0).unwrap();
        let bytes = bytes.into_inner();
        let mut topics = BTreeMap::<String, usize>::new();
        for message in mcap::MessageStream::new(&bytes).unwrap() {
            let message = message.unwrap();
            *topics.entry(message.channel.topic.clone()).or_default() += 1;
            let value: Value = serde_json::from_slice(&message.data).unwrap();
            if message.channel.topic == "/map" {
                let data = base64::engine::general_purpose::STANDARD
                    .decode(value["data"].as_str().unwrap())
                    .unwrap();
                assert_eq!(data, cells);
                assert_eq!(
                    message.channel.schema.as_ref().unwrap().name,
                    "foxglove.Grid"
                );
            }
        }
        // Footprints at t = 0, 5, 10.
        assert_eq!(topics["/map"], 1);
        assert_eq!(topics["/plan/path"], 1);
        assert_eq!(topics["/plan/footprints"], 3);
        let mut again = Cursor::new(Vec::new());
        write_plan_mcap(&mut again, &grid, &poses, &square, 5.0).unwrap();
        assert_eq!(again.into_inner(), bytes, "same inputs, same bytes");
    }
}
