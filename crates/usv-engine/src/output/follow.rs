//! A closed-loop run's outputs: JSON (the report), CSV (the samples), SVG (map, plans, the
//! sailed track with the hull along it, and the cross-track error over time), MCAP
//! (Foxglove, see [`super::follow_mcap`]).

use std::fmt::Write as _;

use serde::Serialize;

use usv_dynamics::follower::FollowerMode;
use usv_lattice::map::OccupancyMap;

use super::follow_mcap::write_follow_mcap_among;
use super::map_panel::MapPanel;
use super::mcap::{GridLayer, occupancy_cells};
use super::plan::write;
use super::svg::{Anchor, Axes, Style, Svg, TextStyle};
use super::traffic::TrafficLayer;
use crate::error::{Error, Result};
use crate::follow::{FollowMetrics, FollowRun, FollowSample, FollowedPlan, ReplanEvent, Verdict};

/// What a run reports (the JSON output): its verdict and measures first, then the plans
/// it followed, the replanning attempts and the samples at the recording rate.
///
/// JSON has no NaN or infinity (serde writes them as `null`). A run's numbers are finite
/// (clearances are capped at the search range) unless the simulation diverged, so its
/// `null`s are the measures that do not apply (`arrival_time_s` of a vessel that did not
/// arrive, a failed replan's duration); `non_finite_values` counts the numbers of the
/// samples and metrics that were not finite and so became `null` (0 in a sound run).
#[derive(Debug, Clone, Serialize)]
pub struct FollowReport<'a> {
    /// How the run ended (`sound`, `collided`, `left_margin`, `not_arrived`).
    pub verdict: Verdict,
    /// How many numbers of the samples and metrics were NaN or infinite (written `null`).
    pub non_finite_values: usize,
    /// The measures.
    pub metrics: &'a FollowMetrics,
    /// The thrusters' names, in the order of the samples' per-thruster values.
    pub thrusters: &'a [String],
    /// The hull outline (BODY axes, x forward, y to port; m).
    pub hull_m: &'a [[f64; 2]],
    /// The first plan and every replan.
    pub plans: &'a [FollowedPlan],
    /// Every replanning attempt.
    pub replan_events: &'a [ReplanEvent],
    /// The samples.
    pub samples: &'a [FollowSample],
}

impl<'a> FollowReport<'a> {
    /// The report of `run`.
    pub fn new(run: &'a FollowRun) -> Self {
        Self {
            verdict: run.metrics.verdict(),
            non_finite_values: non_finite_values(run),
            metrics: &run.metrics,
            thrusters: &run.thrusters,
            hull_m: &run.hull_m,
            plans: &run.plans,
            replan_events: &run.replan_events,
            samples: &run.samples,
        }
    }

    /// The report as pretty-printed JSON (the `--json` output of `usv follow`).
    pub fn json(&self) -> String {
        // numbers, strings and arrays only: serialising cannot fail
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The numbers of `run`'s samples and metrics that are NaN or infinite.
pub fn non_finite_values(run: &FollowRun) -> usize {
    let bad = |v: &f64| !v.is_finite();
    let m = &run.metrics;
    let metrics = [
        m.arrival_time_s.unwrap_or(0.0),
        m.planned_arrival_s,
        m.arrival_error.unwrap_or(0.0),
        m.cross_track_rms_m,
        m.cross_track_max_m,
        m.heading_error_rms_rad,
        m.heading_error_max_rad,
        m.min_clearance_m,
        m.margin_m,
        m.saturation_fraction,
        m.sailed_length_m,
        m.simulated_s,
        m.wall_time_s,
    ];
    let samples: usize = run
        .samples
        .iter()
        .map(|s| {
            let scalars = [
                s.t_s,
                s.x_m,
                s.y_m,
                s.heading_rad,
                s.speed_m_s,
                s.yaw_rate_rad_s,
                s.cross_track_m,
                s.along_track_m,
                s.heading_error_rad,
                s.guidance_error_rad,
                s.desired_heading_rad,
                s.desired_speed_m_s,
                s.crab_angle_rad,
                s.clearance_m,
            ];
            scalars.iter().filter(|v| bad(v)).count()
                + [
                    &s.thrust_commanded_n,
                    &s.angle_commanded_rad,
                    &s.thrust_n,
                    &s.angle_rad,
                ]
                .iter()
                .map(|v| v.iter().filter(|v| bad(v)).count())
                .sum::<usize>()
        })
        .sum();
    metrics.iter().filter(|v| bad(v)).count() + samples
}

/// The name of a follower mode, as the JSON, CSV and MCAP spell it.
pub fn mode_name(mode: FollowerMode) -> &'static str {
    match mode {
        FollowerMode::Sailing => "sailing",
        FollowerMode::Pivoting => "pivoting",
        FollowerMode::Holding => "holding",
    }
}

/// A thruster's name as a CSV column prefix: letters, digits and `_`.
fn column_name(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// The samples of `run` as CSV with a header line: one row per sample; per thruster its
/// commanded and actual thrust (N) and azimuth (rad), the columns prefixed with its name.
pub fn follow_csv(run: &FollowRun) -> String {
    let mut s = String::from(
        "t_s,x_m,y_m,heading_rad,speed_m_s,yaw_rate_rad_s,mode,cross_track_m,along_track_m,\
         heading_error_rad,guidance_error_rad,desired_heading_rad,desired_speed_m_s,crab_angle_rad",
    );
    for name in &run.thrusters {
        let n = column_name(name);
        let _ = write!(
            s,
            ",{n}_thrust_commanded_n,{n}_thrust_n,{n}_angle_commanded_rad,{n}_angle_rad"
        );
    }
    s.push_str(",clearance_m,collision,saturated\n");
    for p in &run.samples {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.t_s,
            p.x_m,
            p.y_m,
            p.heading_rad,
            p.speed_m_s,
            p.yaw_rate_rad_s,
            mode_name(p.mode),
            p.cross_track_m,
            p.along_track_m,
            p.heading_error_rad,
            p.guidance_error_rad,
            p.desired_heading_rad,
            p.desired_speed_m_s,
            p.crab_angle_rad
        );
        for i in 0..run.thrusters.len() {
            let at = |v: &[f64]| v.get(i).copied().unwrap_or(f64::NAN);
            let _ = write!(
                s,
                ",{},{},{},{}",
                at(&p.thrust_commanded_n),
                at(&p.thrust_n),
                at(&p.angle_commanded_rad),
                at(&p.angle_rad)
            );
        }
        let _ = writeln!(
            s,
            ",{},{},{}",
            p.clearance_m, p.collision as u8, p.saturated as u8
        );
    }
    s
}

/// The files to write of a run: its report as JSON, the samples as CSV, a picture (map,
/// plans, the sailed track, the cross-track error), a Foxglove log.
pub type FollowOutputs<'a> = super::OutputFiles<'a>;

/// Writes the requested outputs of `run`, sailed on `map`.
pub fn write_follow_outputs(
    run: &FollowRun,
    map: &OccupancyMap,
    outputs: FollowOutputs<'_>,
) -> Result<()> {
    write_follow_outputs_among(run, map, None, outputs)
}

/// [`write_follow_outputs`] of a run among `traffic`: its log has the targets (see
/// [`super::follow_mcap`]).
pub fn write_follow_outputs_among(
    run: &FollowRun,
    map: &OccupancyMap,
    traffic: Option<&TrafficLayer>,
    outputs: FollowOutputs<'_>,
) -> Result<()> {
    if let Some(path) = outputs.json {
        write(path, FollowReport::new(run).json().as_bytes())?;
    }
    if let Some(path) = outputs.csv {
        write(path, follow_csv(run).as_bytes())?;
    }
    if let Some(path) = outputs.svg {
        write(path, follow_svg(run, map)?.as_bytes())?;
    }
    if let Some(path) = outputs.mcap {
        let cells = occupancy_cells(map);
        let grid = GridLayer::of(map, &cells);
        let cannot_write = |source| Error::Write {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(cannot_write)?;
        write_follow_mcap_among(std::io::BufWriter::new(file), &grid, run, traffic)
            .map_err(|e| cannot_write(std::io::Error::other(e)))?;
    }
    Ok(())
}

/// Seconds between two hull outlines along the sailed track in the picture.
pub const HULL_EVERY_S: f64 = 20.0;

fn verdict_words(v: Verdict) -> &'static str {
    match v {
        Verdict::Sound => "arrived, inside the margin, no contact",
        Verdict::Collided => "COLLIDED",
        Verdict::LeftMargin => "LEFT THE MARGIN",
        Verdict::NotArrived => "DID NOT ARRIVE",
    }
}

/// The map with the plans (red, replans orange), the sailed track (blue) with the hull
/// every [`HULL_EVERY_S`] and at every contact (red), and below it the cross-track error
/// over time between the margin lines (±`metrics.margin_m`).
pub fn follow_svg(run: &FollowRun, map: &OccupancyMap) -> Result<String> {
    let panel = MapPanel::of(map);
    let ((w_px, h_px), margin, axes) = (panel.size_px, panel.margin_px, panel.axes);
    let plot_h = 220.0;
    let width = (w_px + 2.0 * margin).max(600.0);
    let height = h_px + 2.0 * margin + plot_h + 80.0;
    let mut svg = Svg::new(width, height);
    panel.draw_map(&mut svg, map)?;
    for (i, plan) in run.plans.iter().enumerate() {
        let path: Vec<(f64, f64)> = plan.poses.iter().map(|p| (p[0], p[1])).collect();
        let style = if i == 0 {
            Style::stroke("#c0392b", 2.0)
        } else {
            Style::dashed("#e67e22", 2.0, "6 3")
        };
        svg.polyline(&axes.map(&path), &style);
    }
    let placed = |s: &FollowSample| -> Vec<(f64, f64)> {
        let (sin, cos) = s.heading_rad.sin_cos();
        run.hull_m
            .iter()
            .map(|&[bx, by]| (s.x_m + cos * bx - sin * by, s.y_m + sin * bx + cos * by))
            .collect()
    };
    let mut next_t = 0.0;
    for (i, s) in run.samples.iter().enumerate() {
        if s.t_s + 1e-9 >= next_t || i + 1 == run.samples.len() {
            svg.polygon(&axes.map(&placed(s)), &Style::stroke("#1f618d", 1.0));
            next_t = s.t_s + HULL_EVERY_S;
        }
    }
    let track: Vec<(f64, f64)> = run.samples.iter().map(|s| (s.x_m, s.y_m)).collect();
    svg.polyline(&axes.map(&track), &Style::stroke("#2471a3", 2.0));
    for s in run.samples.iter().filter(|s| s.collision) {
        svg.polygon(
            &axes.map(&placed(s)),
            &Style::filled("rgba(231,76,60,0.5)", "#e74c3c", 1.5),
        );
        let (x, y) = axes.to_px(s.x_m, s.y_m);
        svg.circle(x, y, 4.0, &Style::filled("#e74c3c", "black", 1.0));
    }
    if let (Some(first), Some(last)) = (run.samples.first(), run.samples.last()) {
        for (s, colour, label) in [(first, "#229954", "start"), (last, "#d68910", "end")] {
            let (x, y) = axes.to_px(s.x_m, s.y_m);
            svg.circle(x, y, 5.0, &Style::filled(colour, "black", 1.0));
            svg.text(x + 8.0, y - 8.0, label, &TextStyle::new(13.0));
        }
    }
    axes.draw(&mut svg, "x east (m)", "y north (m)");
    let m = &run.metrics;
    let title = format!(
        "sailed: {} — {:.1} s (planned {:.1} s), cross-track rms {:.2} m, max {:.2} m, \
         min clearance {:.1} m, {} contact(s), {} replan(s)",
        verdict_words(m.verdict()),
        m.simulated_s,
        m.planned_arrival_s,
        m.cross_track_rms_m,
        m.cross_track_max_m,
        m.min_clearance_m,
        m.collisions,
        m.replans
    );
    svg.text(margin, 30.0, &title, &TextStyle::new(13.0));

    // the cross-track error over time, between the margin lines
    let top = h_px + 2.0 * margin + 20.0;
    let t_end = run.samples.last().map_or(1.0, |s| s.t_s).max(1.0);
    let y_lim = (m.cross_track_max_m.max(m.margin_m) * 1.2).max(0.5);
    let plot = Axes::new(
        (margin, top, w_px.max(width - 2.0 * margin), plot_h),
        (0.0, t_end),
        (-y_lim, y_lim),
    );
    plot.draw(&mut svg, "t (s)", "cross-track (m)");
    for sign in [-1.0, 1.0] {
        let (x0, y) = plot.to_px(0.0, sign * m.margin_m);
        let (x1, _) = plot.to_px(t_end, sign * m.margin_m);
        svg.line(x0, y, x1, y, &Style::dashed("#d62728", 1.5, "6 4"));
    }
    let (x1, y) = plot.to_px(t_end, m.margin_m);
    svg.text(
        x1 - 4.0,
        y - 6.0,
        &format!("margin ±{:.1} m", m.margin_m),
        &TextStyle::new(11.0).anchor(Anchor::End).color("#d62728"),
    );
    let xte: Vec<(f64, f64)> = run
        .samples
        .iter()
        .map(|s| (s.t_s, s.cross_track_m.clamp(-y_lim, y_lim)))
        .collect();
    svg.polyline(&plot.map(&xte), &Style::stroke("#1f77b4", 1.5));
    for e in &run.replan_events {
        let (x, y0) = plot.to_px(e.t_s, -y_lim);
        let (_, y1) = plot.to_px(e.t_s, y_lim);
        let colour = if e.found { "#e67e22" } else { "#7f8c8d" };
        svg.line(x, y0, x, y1, &Style::dashed(colour, 1.0, "2 3"));
    }
    Ok(svg.finish())
}
