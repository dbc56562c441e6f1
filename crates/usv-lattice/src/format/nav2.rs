//! Nav2 Smac lattice-planner primitive files (JSON, as Nav2's
//! `lattice_primitives/generate_motion_primitives.py` writes them):
//!
//! ```json
//! { "version": 1.0, "date_generated": "2022-03-17",
//!   "lattice_metadata": { "motion_model": "ackermann", "turning_radius": 0.5,
//!       "grid_resolution": 0.05, "stopping_threshold": 5, "num_of_headings": 16,
//!       "heading_angles": [0.0, 0.4636476090008061, ...], "number_of_trajectories": 80 },
//!   "primitives": [ { "trajectory_id": 0, "start_angle_index": 0, "end_angle_index": 13,
//!       "left_turn": false, "trajectory_radius": 0.52586, "trajectory_length": 0.64852,
//!       "arc_length": 0.58221, "straight_length": 0.06631,
//!       "poses": [[0.04981, -0.00236, 6.18831988221979], ...] }, ... ] }
//! ```
//!
//! Poses are metres and radians in [0, 2π) relative to the start cell centre and do *not*
//! include the start pose; the last pose is the end cell. The key `number_of_headings` is
//! accepted for `num_of_headings`; unknown keys are ignored.
//!
//! [`nav2_to_primitive_set`] converts like the SBPL import: headings from `heading_angles`
//! (integer directions, e.g. Nav2's 16 non-uniform ones, or uniform), the start pose
//! prepended, headings continuous, the last pose snapped to the end cell (it must lie within
//! [`END_CELL_TOLERANCE`] of a cell centre), length = `trajectory_length`, cost = duration.

use std::path::Path;

use serde::Deserialize;

use super::FormatError;
use super::convert::{
    ImportOptions, RawPrimitive, build_set, infer_headings, nearest_winding, unwrap_from,
};
use crate::primitive::PrimitiveSet;

/// The last pose must lie this close (in cells) to a cell centre, which becomes the end cell.
pub const END_CELL_TOLERANCE: f64 = 0.05;

/// A Nav2 lattice file's metadata.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Nav2Metadata {
    /// `motion_model` (`"ackermann"`, `"diff"`, `"omni"`); read, not used by the import.
    #[serde(default)]
    pub motion_model: Option<String>,
    /// `turning_radius` (m) the file was generated with; read, not used by the import.
    #[serde(default)]
    pub turning_radius: Option<f64>,
    /// `grid_resolution`: the cell size, metres (> 0).
    pub grid_resolution: f64,
    /// `stopping_threshold`; read, not used by the import.
    #[serde(default)]
    pub stopping_threshold: Option<f64>,
    /// `num_of_headings` (also read as `number_of_headings`).
    #[serde(alias = "number_of_headings")]
    pub num_of_headings: usize,
    /// `heading_angles`: the angle of each heading index, radians.
    pub heading_angles: Vec<f64>,
    /// `number_of_trajectories`; checked against the primitives if present.
    #[serde(default)]
    pub number_of_trajectories: Option<usize>,
}

/// One Nav2 primitive.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Nav2Primitive {
    /// `trajectory_id`, if stated (errors name it).
    #[serde(default)]
    pub trajectory_id: Option<usize>,
    /// `start_angle_index`: index into the metadata's `heading_angles`.
    pub start_angle_index: usize,
    /// `end_angle_index`: index into the metadata's `heading_angles`.
    pub end_angle_index: usize,
    /// `left_turn`; read, not used by the import.
    #[serde(default)]
    pub left_turn: Option<bool>,
    /// `trajectory_radius` (m); read, not used by the import.
    #[serde(default)]
    pub trajectory_radius: Option<f64>,
    /// `trajectory_length`: the path length, metres (0 for a turn on the spot).
    pub trajectory_length: f64,
    /// `arc_length` (m); read, not used by the import.
    #[serde(default)]
    pub arc_length: Option<f64>,
    /// `straight_length` (m); read, not used by the import.
    #[serde(default)]
    pub straight_length: Option<f64>,
    /// `poses`: (x m, y m, θ rad) from the start cell, without the start pose.
    pub poses: Vec<[f64; 3]>,
}

/// A parsed and checked Nav2 lattice file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Nav2Lattice {
    /// `version` of the file layout, if stated.
    #[serde(default)]
    pub version: Option<f64>,
    /// `lattice_metadata`.
    pub lattice_metadata: Nav2Metadata,
    /// `primitives`, in file order.
    pub primitives: Vec<Nav2Primitive>,
}

/// Parses and checks a Nav2 lattice JSON file.
pub fn read_nav2_json(text: &str) -> Result<Nav2Lattice, FormatError> {
    let lattice: Nav2Lattice = serde_json::from_str(text).map_err(|e| FormatError::Json {
        format: "Nav2 lattice",
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let bad = |primitive: Option<usize>, message: String| FormatError::Invalid {
        format: "Nav2 lattice",
        primitive,
        message,
    };
    let m = &lattice.lattice_metadata;
    if !(m.grid_resolution.is_finite() && m.grid_resolution > 0.0) {
        return Err(bad(
            None,
            format!(
                "grid_resolution {} must be finite and > 0",
                m.grid_resolution
            ),
        ));
    }
    if m.num_of_headings == 0 || m.num_of_headings > usize::from(u16::MAX) {
        return Err(bad(
            None,
            format!("num_of_headings {} must be 1 to 65535", m.num_of_headings),
        ));
    }
    if m.heading_angles.len() != m.num_of_headings {
        return Err(bad(
            None,
            format!(
                "num_of_headings {} but {} heading_angles",
                m.num_of_headings,
                m.heading_angles.len()
            ),
        ));
    }
    if let Some(a) = m.heading_angles.iter().find(|a| !a.is_finite()) {
        return Err(bad(None, format!("heading angle {a} is not finite")));
    }
    if let Some(n) = m.number_of_trajectories
        && n != lattice.primitives.len()
    {
        return Err(bad(
            None,
            format!(
                "number_of_trajectories {n} but {} primitives",
                lattice.primitives.len()
            ),
        ));
    }
    let limit = 32767.0 * m.grid_resolution;
    for (k, p) in lattice.primitives.iter().enumerate() {
        let id = Some(p.trajectory_id.unwrap_or(k));
        for (name, idx) in [
            ("start_angle_index", p.start_angle_index),
            ("end_angle_index", p.end_angle_index),
        ] {
            if idx >= m.num_of_headings {
                return Err(bad(
                    id,
                    format!("{name} {idx} ≥ num_of_headings {}", m.num_of_headings),
                ));
            }
        }
        if !(p.trajectory_length.is_finite() && p.trajectory_length >= 0.0) {
            return Err(bad(
                id,
                format!(
                    "trajectory_length {} must be finite and ≥ 0",
                    p.trajectory_length
                ),
            ));
        }
        if p.poses.is_empty() {
            return Err(bad(id, "no poses".into()));
        }
        for q in &p.poses {
            if q.iter().any(|v| !v.is_finite()) || q[0].abs() > limit || q[1].abs() > limit {
                return Err(bad(id, format!("pose {q:?} is not finite or too far")));
            }
        }
        // Nav2 writes no end cell: the last pose is it (to the file's 5 decimals).
        let last = p.poses[p.poses.len() - 1];
        let r = m.grid_resolution;
        let (ex, ey) = ((last[0] / r).round(), (last[1] / r).round());
        let tol = END_CELL_TOLERANCE * r;
        if (last[0] - ex * r).abs() > tol || (last[1] - ey * r).abs() > tol {
            return Err(bad(
                id,
                format!("last pose {last:?} is not on a cell centre (±{END_CELL_TOLERANCE} cell)"),
            ));
        }
    }
    Ok(lattice)
}

/// Reads a Nav2 lattice JSON file from disk.
pub fn read_nav2_json_file(path: &Path) -> Result<Nav2Lattice, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|e| FormatError::io(path, e))?;
    read_nav2_json(&text).map_err(|e| e.in_file(path))
}

/// Converts a Nav2 lattice into a primitive set (see the module doc).
pub fn nav2_to_primitive_set(
    lattice: &Nav2Lattice,
    opts: &ImportOptions,
) -> Result<PrimitiveSet, FormatError> {
    let m = &lattice.lattice_metadata;
    let r = m.grid_resolution;
    let angles: Vec<Option<f64>> = m.heading_angles.iter().map(|&a| Some(a)).collect();
    let headings = infer_headings(&angles).map_err(|message| FormatError::Invalid {
        format: "Nav2 lattice",
        primitive: None,
        message,
    })?;
    let hs = &headings.1;
    let mut raws = Vec::with_capacity(lattice.primitives.len());
    for (k, p) in lattice.primitives.iter().enumerate() {
        let id = p.trajectory_id.unwrap_or(k);
        let start = hs.angle_rad(p.start_angle_index);
        let mut xyz = Vec::with_capacity(p.poses.len() + 1);
        xyz.push([0.0, 0.0, start]);
        xyz.extend(p.poses.iter().copied());
        let thetas: Vec<f64> = xyz.iter().map(|q| q[2]).collect();
        let mut cont = unwrap_from(start, &thetas);
        let last = cont.len() - 1;
        let target = nearest_winding(hs.angle_rad(p.end_angle_index), cont[last]);
        if (cont[last] - target).abs() > super::mprim::HEADING_TOLERANCE_RAD {
            return Err(FormatError::Invalid {
                format: "Nav2 lattice",
                primitive: Some(id),
                message: format!(
                    "last pose heading {} rad is not end angle {}",
                    thetas[last], p.end_angle_index
                ),
            });
        }
        cont[last] = target;
        let lp = xyz[last];
        let (dx, dy) = ((lp[0] / r).round() as i32, (lp[1] / r).round() as i32);
        let mut poses: Vec<[f64; 3]> = xyz
            .iter()
            .zip(&cont)
            .map(|(q, &t)| [q[0], q[1], t])
            .collect();
        poses[last] = [f64::from(dx) * r, f64::from(dy) * r, target];
        raws.push(RawPrimitive {
            start_heading: p.start_angle_index,
            end_heading: p.end_angle_index,
            dx,
            dy,
            poses,
            length_m: Some(p.trajectory_length),
            cost_multiplier: 1,
            id,
        });
    }
    build_set("Nav2 lattice", r, headings, raws, opts)
}
