//! A plan's outputs: JSON (the report), CSV (the dense poses), SVG (map, path, footprints),
//! MCAP (Foxglove).

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use usv_lattice::lattice::spec::FootprintSpec;
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::footprint::Footprint;

use super::map_panel::MapPanel;
use super::mcap::{GridLayer, occupancy_cells, write_plan_mcap_among};
use super::svg::{Style, Svg, TextStyle};
use super::traffic::{TrafficLayer, TrafficReport, draw_targets};
use usv_lattice::search::{Budget, SearchError};

use crate::error::{Error, Result};
use crate::planner::{MapPose, PathStep, PlannedPath, TrafficPath};
use crate::traffic::TrafficOptions;

/// What a plan run reports (the JSON output): the path if one was found, else the error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    /// Whether a path was found.
    pub found: bool,
    /// Why planning failed (the error's message); `None` when a path was found.
    pub error: Option<String>,
    /// The start as requested (map frame).
    pub start: MapPose,
    /// The goal as requested (map frame).
    pub goal: MapPose,
    /// Search cost of the path, the sum of its edge costs (seconds under time costs; under
    /// SBPL's rule, its integer units: ms × the action cost multiplier); `None` without a
    /// path.
    pub cost: Option<f64>,
    /// Time to sail the path (s): the time of its last sample; `None` without a path.
    pub duration_s: Option<f64>,
    /// Length of the path (m): the sum of its primitives' lengths; `None` without a path.
    pub length_m: Option<f64>,
    /// States the search expanded; also reported when a search ran and failed (no path,
    /// budget exhausted, cancelled), `None` when it did not run.
    pub expansions: Option<u64>,
    /// Wall time of the search (s); `None` without a path.
    pub planning_time_s: Option<f64>,
    /// States the search stored; `None` without a path.
    pub states_stored: Option<usize>,
    /// Memory the search's structures held (bytes); without a path, `None` unless the
    /// memory budget stopped it: then what it held, the 2D heuristic's distances included.
    pub search_memory_bytes: Option<usize>,
    /// Proven suboptimality bound: `cost ≤ epsilon_bound × optimal cost` (1: optimal);
    /// `None` without a path.
    pub epsilon_bound: Option<f64>,
    /// Path's first sample − requested start, `[east, north]` (m); `None` without a path.
    pub start_snap_m: Option<[f64; 2]>,
    /// Path's last sample − requested goal, `[east, north]` (m); `None` without a path.
    pub goal_snap_m: Option<[f64; 2]>,
    /// The path's primitives in order (empty without a path).
    pub steps: Vec<PathStep>,
    /// The path's dense samples (map frame), each
    /// `[x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s]` (`t_s` from the start);
    /// empty without a path.
    pub poses: Vec<[f64; 6]>,
    /// A plan among traffic: the targets it saw, their encounters, separations and the
    /// time waited (absent from a static plan's report).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traffic: Option<TrafficReport>,
}

impl PlanReport {
    /// The report of a planning result.
    pub fn new(result: &Result<PlannedPath>, start: MapPose, goal: MapPose) -> Self {
        match result {
            Ok(p) => Self {
                found: true,
                error: None,
                start,
                goal,
                cost: Some(p.cost),
                duration_s: Some(p.duration_s),
                length_m: Some(p.length_m),
                expansions: Some(p.expansions),
                planning_time_s: Some(p.planning_time_s),
                states_stored: Some(p.states_stored),
                search_memory_bytes: Some(p.search_memory_bytes),
                epsilon_bound: Some(p.epsilon_bound),
                start_snap_m: Some(p.start_snap_m),
                goal_snap_m: Some(p.goal_snap_m),
                steps: p.steps.clone(),
                poses: p.poses.iter().map(|q| q.to_array()).collect(),
                traffic: None,
            },
            Err(e) => Self::failed(e, start, goal),
        }
    }

    /// The report of a failed plan.
    fn failed(e: &Error, start: MapPose, goal: MapPose) -> Self {
        Self {
            found: false,
            error: Some(e.to_string()),
            start,
            goal,
            cost: None,
            duration_s: None,
            length_m: None,
            expansions: e.expansions(),
            // A search stopped by its budget says how long it ran.
            planning_time_s: match e {
                Error::Search(SearchError::BudgetExhausted { elapsed_s, .. }) => Some(*elapsed_s),
                _ => None,
            },
            states_stored: match e {
                Error::Search(SearchError::BudgetExhausted { states_stored, .. }) => {
                    Some(*states_stored)
                }
                _ => None,
            },
            // A search stopped by its memory budget says what it held.
            search_memory_bytes: match e {
                Error::Search(SearchError::BudgetExhausted {
                    budget: Budget::Memory { held_bytes, .. },
                    ..
                }) => Some(*held_bytes),
                _ => None,
            },
            epsilon_bound: None,
            start_snap_m: None,
            goal_snap_m: None,
            steps: Vec::new(),
            poses: Vec::new(),
            traffic: None,
        }
    }

    /// The report of a planning result among traffic (a found plan's report carries its
    /// [`TrafficReport`]).
    pub fn in_traffic(
        result: &Result<TrafficPath>,
        start: MapPose,
        goal: MapPose,
        options: &TrafficOptions,
    ) -> Self {
        match result {
            Ok(p) => Self {
                traffic: Some(TrafficReport::new(&p.traffic, options)),
                ..Self::new(&Ok(p.path.clone()), start, goal)
            },
            Err(e) => Self::failed(e, start, goal),
        }
    }

    /// The report as pretty-printed JSON (the `--json` output).
    pub fn json(&self) -> String {
        // A report holds only numbers, strings and arrays: serialising cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The dense poses as CSV with a header line.
    pub fn csv(&self) -> String {
        let mut s = String::from("x_m,y_m,heading_rad,curvature_1_m,speed_m_s,t_s\n");
        for p in &self.poses {
            let _ = writeln!(s, "{},{},{},{},{},{}", p[0], p[1], p[2], p[3], p[4], p[5]);
        }
        s
    }
}

/// The files to write of a plan: its report as JSON, the dense poses as CSV, a picture
/// (map, path, footprints), a Foxglove log.
pub type PlanOutputs<'a> = super::OutputFiles<'a>;

pub(crate) fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| Error::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes the requested outputs of a plan run on `map` (the inflated map planned on).
pub fn write_plan_outputs(
    report: &PlanReport,
    map: &OccupancyMap,
    footprint: &FootprintSpec,
    outputs: PlanOutputs<'_>,
) -> Result<()> {
    write_plan_outputs_among(report, map, footprint, None, outputs)
}

/// [`write_plan_outputs`] of a plan among `traffic`: the picture draws the targets'
/// tracks, the log has them on [`super::traffic::TARGETS_TOPIC`].
pub fn write_plan_outputs_among(
    report: &PlanReport,
    map: &OccupancyMap,
    footprint: &FootprintSpec,
    traffic: Option<&TrafficLayer>,
    outputs: PlanOutputs<'_>,
) -> Result<()> {
    let footprint = Footprint::new(footprint)?;
    if let Some(path) = outputs.json {
        write(path, report.json().as_bytes())?;
    }
    if let Some(path) = outputs.csv {
        write(path, report.csv().as_bytes())?;
    }
    if let Some(path) = outputs.svg {
        write(
            path,
            plan_svg_among(report, map, &footprint, traffic)?.as_bytes(),
        )?;
    }
    if let Some(path) = outputs.mcap {
        let cells = occupancy_cells(map);
        let grid = GridLayer::of(map, &cells);
        let poses: Vec<_> = report
            .poses
            .iter()
            .map(|&p| usv_lattice::primitive::Pose::from_array(p))
            .collect();
        let cannot_write = |source| Error::Write {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(cannot_write)?;
        write_plan_mcap_among(
            std::io::BufWriter::new(file),
            &grid,
            &poses,
            footprint.vertices(),
            10.0,
            traffic,
        )
        .map_err(|e| cannot_write(std::io::Error::other(e)))?;
    }
    Ok(())
}

/// The map (as an embedded image), the path, the footprint every 20 s, start and goal.
pub fn plan_svg(report: &PlanReport, map: &OccupancyMap, footprint: &Footprint) -> Result<String> {
    plan_svg_among(report, map, footprint, None)
}

/// [`plan_svg`] with the targets of `traffic`: each one's track over the plan (dashed),
/// its hull every 20 s, its id, and the hard regions at the closest approach.
pub fn plan_svg_among(
    report: &PlanReport,
    map: &OccupancyMap,
    footprint: &Footprint,
    traffic: Option<&TrafficLayer>,
) -> Result<String> {
    let panel = MapPanel::of(map);
    let ((w_px, h_px), margin, axes) = (panel.size_px, panel.margin_px, panel.axes);
    let mut svg = Svg::new(w_px + 2.0 * margin, h_px + 2.0 * margin);
    panel.draw_map(&mut svg, map)?;
    let outline = Style::stroke("#1f618d", 1.0);
    let mut next_t = 0.0;
    for p in &report.poses {
        if p[5] + 1e-9 >= next_t {
            let placed: Vec<(f64, f64)> = footprint
                .placed(p[0], p[1], p[2])
                .iter()
                .map(|v| (v[0], v[1]))
                .collect();
            svg.polygon(&axes.map(&placed), &outline);
            next_t = p[5] + 20.0;
        }
    }
    if let Some(layer) = traffic {
        let duration = report.poses.last().map_or(0.0, |p| p[5]);
        let closest = report
            .traffic
            .as_ref()
            .and_then(|t| {
                t.targets
                    .iter()
                    .min_by(|a, b| a.min_separation_m.total_cmp(&b.min_separation_m))
            })
            .map(|t| t.min_separation_t_s);
        draw_targets(&mut svg, &axes, layer, duration, 20.0, closest);
    }
    let path: Vec<(f64, f64)> = report.poses.iter().map(|p| (p[0], p[1])).collect();
    svg.polyline(&axes.map(&path), &Style::stroke("#c0392b", 2.0));
    for (pose, colour, label) in [
        (report.start, "#229954", "start"),
        (report.goal, "#d68910", "goal"),
    ] {
        let (x, y) = axes.to_px(pose.x_m, pose.y_m);
        svg.circle(x, y, 5.0, &Style::filled(colour, "black", 1.0));
        let (hx, hy) = axes.to_px(
            pose.x_m + 25.0 * pose.heading_rad.cos(),
            pose.y_m + 25.0 * pose.heading_rad.sin(),
        );
        svg.line(x, y, hx, hy, &Style::stroke(colour, 2.0));
        svg.text(x + 8.0, y - 8.0, label, &TextStyle::new(13.0));
    }
    axes.draw(&mut svg, "x east (m)", "y north (m)");
    let title = match (
        report.found,
        report.duration_s,
        report.length_m,
        &report.error,
    ) {
        (true, Some(t), Some(l), _) => format!(
            "path: {t:.1} s, {l:.1} m, {} expansions",
            report.expansions.unwrap_or(0)
        ),
        (_, _, _, Some(e)) => format!("no path: {e}"),
        _ => "no path".into(),
    };
    svg.text(margin, 30.0, &title, &TextStyle::new(15.0));
    Ok(svg.finish())
}
