//! A potential-field path's outputs: JSON (the report) and SVG (map, path, where it ended).

use serde::{Deserialize, Serialize};

use usv_lattice::map::OccupancyMap;

use super::map_panel::MapPanel;
use super::svg::{Style, Svg, TextStyle};
use crate::apf::{ApfOptions, ApfOutcome, ApfPath};
use crate::error::Result;
use crate::pose::MapPose;

/// What `usv apf --json` writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApfReport {
    /// `reached`, `stuck`, `collided` or `out_of_steps`.
    pub outcome: String,
    /// The outcome with its position (`x_m`, `y_m`) or distance left.
    pub detail: ApfOutcome,
    /// The start as requested.
    pub start: MapPose,
    /// The goal as requested.
    pub goal: MapPose,
    /// Steps taken.
    pub steps: usize,
    /// Length of the path (m).
    pub length_m: f64,
    /// Wall time (s).
    pub planning_time_s: f64,
    /// The field's settings.
    pub options: ApfOptions,
    /// The points `[x_m, y_m, heading_rad]`, the start first.
    pub points: Vec<[f64; 3]>,
}

impl ApfReport {
    /// The report of a descent.
    pub fn new(path: &ApfPath, start: MapPose, goal: MapPose, options: &ApfOptions) -> Self {
        Self {
            outcome: path.outcome.name().to_string(),
            detail: path.outcome,
            start,
            goal,
            steps: path.steps(),
            length_m: path.length_m,
            planning_time_s: path.planning_time_s,
            options: options.clone(),
            points: path
                .points
                .iter()
                .zip(&path.headings_rad)
                .map(|(p, h)| [p[0], p[1], *h])
                .collect(),
        }
    }

    /// Pretty-printed JSON.
    pub fn json(&self) -> String {
        // numbers, strings and arrays only: serialising cannot fail
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The map, the field's path, start and goal, and where it ended.
pub fn apf_svg(report: &ApfReport, map: &OccupancyMap) -> Result<String> {
    let panel = MapPanel::of(map);
    let ((w_px, h_px), margin, axes) = (panel.size_px, panel.margin_px, panel.axes);
    let mut svg = Svg::new(w_px + 2.0 * margin, h_px + 2.0 * margin);
    panel.draw_map(&mut svg, map)?;
    let path: Vec<(f64, f64)> = report.points.iter().map(|p| (p[0], p[1])).collect();
    svg.polyline(&axes.map(&path), &Style::stroke("#c0392b", 2.0));
    for (pose, colour, label) in [
        (report.start, "#229954", "start"),
        (report.goal, "#d68910", "goal"),
    ] {
        let (x, y) = axes.to_px(pose.x_m, pose.y_m);
        svg.circle(x, y, 5.0, &Style::filled(colour, "black", 1.0));
        svg.text(x + 8.0, y - 8.0, label, &TextStyle::new(13.0));
    }
    let end = match report.detail {
        ApfOutcome::Stuck { x_m, y_m, .. } | ApfOutcome::Collided { x_m, y_m, .. } => {
            Some((x_m, y_m))
        }
        _ => None,
    };
    if let Some((x, y)) = end {
        let (x, y) = axes.to_px(x, y);
        svg.line(
            x - 7.0,
            y - 7.0,
            x + 7.0,
            y + 7.0,
            &Style::stroke("#c0392b", 3.0),
        );
        svg.line(
            x - 7.0,
            y + 7.0,
            x + 7.0,
            y - 7.0,
            &Style::stroke("#c0392b", 3.0),
        );
    }
    axes.draw(&mut svg, "x east (m)", "y north (m)");
    let title = format!(
        "potential field: {} after {} steps ({:.1} m)",
        report.outcome.replace('_', " "),
        report.steps,
        report.length_m
    );
    svg.text(margin, 30.0, &title, &TextStyle::new(15.0));
    Ok(svg.finish())
}

/// Writes `text` to `path` (an output: refused unasked if it exists, see
/// [`super::refuse_existing`], which the caller checks first).
pub fn write_text(path: &std::path::Path, text: &str) -> Result<()> {
    super::plan::write(path, text.as_bytes())
}
