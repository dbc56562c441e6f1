//! The targets of a run in its logs and pictures: each target's hull where it is and the
//! hard region the planner kept out of (its hull capsule inflated by the minimum passing
//! distance and the prediction's uncertainty), as `foxglove.SceneUpdate` messages over time
//! and as SVG tracks; and what a plan among traffic reports about them (the JSON).

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::mcap::{FRAME_ID, pose, time};
use super::svg::{Axes, Style, Svg, TextStyle};
use crate::planner::TrafficSummary;
use crate::traffic::predict::{Capsule, PredictedTarget, Uncertainty, hull_capsule};
use crate::traffic::{Target, Traffic, TrafficOptions};

/// The topic of the targets in a log.
pub const TARGETS_TOPIC: &str = "/traffic/targets";

/// Seconds between two target messages in a log (and along the tracks of a picture, the
/// hull every [`super::follow::HULL_EVERY_S`]).
pub const TARGETS_EVERY_S: f64 = 1.0;

/// One target in a plan's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetReport {
    /// Its id.
    pub id: String,
    /// Its encounter with us at the start (`head_on`, `crossing_give_way`, ...).
    pub encounter: String,
    /// The least hull-to-hull distance along the plan's poses, as predicted (m).
    pub min_separation_m: f64,
    /// When (s from the start).
    pub min_separation_t_s: f64,
}

/// What a plan among traffic reports (the `traffic` of `usv plan --traffic`'s JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrafficReport {
    /// The traffic clock at the plan's start (s).
    pub start_time_s: f64,
    /// The hard minimum passing distance the plan kept (m).
    pub min_passing_distance_m: f64,
    /// The least of the targets' separations (m; none without targets).
    pub min_separation_m: Option<f64>,
    /// Time spent waiting at rest (s).
    pub waited_s: f64,
    /// How long the plan brakes straight ahead first when the search found no path (the
    /// braking fallback, `usv_engine::planner` `braking`; none for a plan the search found).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub braking_s: Option<f64>,
    /// Each target, in the traffic's order.
    pub targets: Vec<TargetReport>,
}

impl TrafficReport {
    /// The report of a plan's [`TrafficSummary`] under `options`.
    pub fn new(summary: &TrafficSummary, options: &TrafficOptions) -> Self {
        Self {
            start_time_s: summary.start_time_s,
            min_passing_distance_m: options.min_passing_distance_m,
            min_separation_m: summary.min_separation_m,
            waited_s: summary.waited_s,
            braking_s: summary.braking_s,
            targets: summary
                .targets
                .iter()
                .map(|t| TargetReport {
                    id: t.id.clone(),
                    encounter: t.encounter.to_string(),
                    min_separation_m: t.min_separation_m,
                    min_separation_t_s: t.min_separation_t_s,
                })
                .collect(),
        }
    }
}

/// The targets of a run: where they truly are, and the predictions the plans were made
/// with (each from the time its plan was made), for the logs and pictures.
///
/// ```
/// use usv_engine::output::traffic::TrafficLayer;
/// use usv_engine::traffic::Traffic;
/// let traffic = Traffic::parse(r#"{"targets": [{"id": "T1", "x_m": 0, "y_m": 0,
///     "course_deg": 90, "speed_m_s": 2, "length_m": 30, "beam_m": 10}]}"#, "t.json".as_ref()).unwrap();
/// let layer = TrafficLayer::planned(&traffic, 0.0);
/// // east at 2 m/s; the region's radius: half the beam + 50 m + 2 m + 0.05 m/s · 10 s
/// let region = &layer.regions_at(10.0)[0];
/// assert!((region.a.0 - 5.0).abs() < 1e-9 && (region.radius_m - 57.5).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TrafficLayer {
    /// The targets' motion (their hulls are drawn there), on the traffic clock.
    pub truth: Traffic,
    /// The predictions planned with: `(t_s, traffic)`, the log time each was made at (in
    /// increasing order; before the first, the first is used).
    pub predictions: Vec<(f64, Traffic)>,
    /// The traffic clock at log time 0 (s).
    pub start_time_s: f64,
    /// The minimum passing distance (m).
    pub clearance_m: f64,
    /// The prediction's uncertainty.
    pub uncertainty: Uncertainty,
}

impl TrafficLayer {
    /// The layer of one plan among `traffic` (its truth is its prediction), the plan's
    /// start at `start_time_s` on the traffic clock.
    pub fn planned(traffic: &Traffic, start_time_s: f64) -> Self {
        Self {
            truth: traffic.clone(),
            predictions: vec![(0.0, traffic.clone())],
            start_time_s,
            clearance_m: traffic.options.min_passing_distance_m,
            uncertainty: traffic.options.uncertainty,
        }
    }

    /// The layer of a closed-loop run among `truth` (clock 0 at the run's start), each of
    /// its plans made with the prediction from the targets' state when its schedule starts.
    pub fn sailed(truth: &Traffic, run: &crate::follow::FollowRun) -> Self {
        let (clearance_m, uncertainty) = (
            truth.options.min_passing_distance_m,
            truth.options.uncertainty,
        );
        Self {
            truth: truth.clone(),
            predictions: run
                .plans
                .iter()
                .map(|p| (p.from_t_s, truth.predicted_at(p.from_t_s)))
                .collect(),
            start_time_s: 0.0,
            clearance_m,
            uncertainty,
        }
    }

    /// The prediction in force at log time `t_s` and when it was made.
    fn prediction_at(&self, t_s: f64) -> (f64, &Traffic) {
        let i = self
            .predictions
            .partition_point(|(from, _)| *from <= t_s + 1e-9)
            .saturating_sub(1);
        match self.predictions.get(i) {
            Some((from, traffic)) => (*from, traffic),
            None => (0.0, &self.truth),
        }
    }

    /// Each target's true hull at log time `t_s` (no inflation), in the truth's order.
    pub fn hulls_at(&self, t_s: f64) -> Vec<Capsule> {
        self.truth
            .targets
            .iter()
            .map(|t| {
                hull_capsule(
                    t.length_m,
                    t.beam_m,
                    &t.state_at(self.start_time_s + t_s),
                    0.0,
                )
            })
            .collect()
    }

    /// Each predicted target's hard region at log time `t_s` (hull, passing distance and
    /// the uncertainty at the horizon since its prediction was made), in its order.
    pub fn regions_at(&self, t_s: f64) -> Vec<Capsule> {
        let (from, traffic) = self.prediction_at(t_s);
        traffic
            .targets
            .iter()
            .map(|target| {
                PredictedTarget {
                    target,
                    start_time_s: self.start_time_s + from,
                    clearance_m: self.clearance_m,
                    uncertainty: self.uncertainty,
                }
                .region_at(t_s - from)
            })
            .collect()
    }

    /// The targets at log time `t_s` as one `foxglove.SceneUpdate`: per target an entity
    /// (`target-<id>`, replaced by the next message) with its hull outline, its region's
    /// outline and its id.
    pub fn scene_update(&self, t_s: f64) -> Value {
        let regions = self.regions_at(t_s);
        let entities: Vec<Value> = self
            .truth
            .targets
            .iter()
            .zip(self.hulls_at(t_s))
            .map(|(target, hull)| {
                let region = self
                    .prediction_at(t_s)
                    .1
                    .targets
                    .iter()
                    .position(|p| p.id == target.id)
                    .map(|i| regions[i]);
                entity(target, t_s, &hull, region.as_ref(), self.start_time_s)
            })
            .collect();
        json!({"deletions": [], "entities": entities})
    }
}

/// The outline of a target's hull (the rectangle on its course) at `t_s` on its clock.
fn hull_outline(target: &Target, clock_s: f64) -> Vec<(f64, f64)> {
    let s = target.state_at(clock_s);
    let (sin, cos) = s.course_rad.sin_cos();
    let (l, b) = (0.5 * target.length_m, 0.5 * target.beam_m);
    [(l, b), (-l, b), (-l, -b), (l, -b)]
        .iter()
        .map(|&(x, y)| (s.x_m + cos * x - sin * y, s.y_m + sin * x + cos * y))
        .collect()
}

/// A capsule's outline: two half circles of 12 segments joined by its sides.
pub fn capsule_outline(c: &Capsule) -> Vec<(f64, f64)> {
    let axis = (c.b.1 - c.a.1).atan2(c.b.0 - c.a.0);
    let arc = |centre: (f64, f64), from: f64| {
        (0..=12).map(move |k| {
            let a = from + std::f64::consts::PI * f64::from(k) / 12.0;
            (
                centre.0 + c.radius_m * a.cos(),
                centre.1 + c.radius_m * a.sin(),
            )
        })
    };
    let half = std::f64::consts::FRAC_PI_2;
    arc(c.b, axis - half).chain(arc(c.a, axis + half)).collect()
}

fn loop_line(points: &[(f64, f64)], color: Value, thickness: f64) -> Value {
    let points: Vec<Value> = points
        .iter()
        .map(|&(x, y)| json!({"x": x, "y": y, "z": 0.0}))
        .collect();
    // type 1: a line loop
    json!({"type": 1, "pose": pose(0.0, 0.0, 0.0), "thickness": thickness, "scale_invariant": true,
           "points": points, "color": color, "colors": [], "indices": []})
}

fn entity(
    target: &Target,
    t_s: f64,
    hull: &Capsule,
    region: Option<&Capsule>,
    start_time_s: f64,
) -> Value {
    let mut lines = vec![loop_line(
        &hull_outline(target, start_time_s + t_s),
        json!({"r": 0.85, "g": 0.35, "b": 0.0, "a": 1.0}),
        2.0,
    )];
    if let Some(region) = region {
        lines.push(loop_line(
            &capsule_outline(region),
            json!({"r": 0.85, "g": 0.1, "b": 0.1, "a": 0.6}),
            1.0,
        ));
    }
    let centre = (0.5 * (hull.a.0 + hull.b.0), 0.5 * (hull.a.1 + hull.b.1));
    json!({
        "timestamp": time(t_s), "frame_id": FRAME_ID, "id": format!("target-{}", target.id),
        "lifetime": time(0.0), "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "models": [],
        "texts": [{"pose": pose(centre.0, centre.1, 0.0), "billboard": true, "font_size": 14.0,
                   "scale_invariant": true, "color": {"r": 0.0, "g": 0.0, "b": 0.0, "a": 1.0},
                   "text": target.id}],
        "lines": lines,
    })
}

/// The times of a log's target messages over `times` (the samples' times, increasing):
/// each time that passes another [`TARGETS_EVERY_S`], and the last.
pub fn message_times(times: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out = Vec::new();
    let mut next_s = f64::NEG_INFINITY;
    let mut last = None;
    for t in times {
        if t + 1e-9 >= next_s {
            out.push(t);
            next_s = t + TARGETS_EVERY_S;
            last = None;
        } else {
            last = Some(t);
        }
    }
    out.extend(last);
    out
}

/// The times of a plan log's target messages: every [`TARGETS_EVERY_S`] from `t0_s`, and
/// `t1_s` (the path's last pose) if that grid misses it.
///
/// ```
/// use usv_engine::output::traffic::grid_times;
/// assert_eq!(grid_times(5.0, 7.5), vec![5.0, 6.0, 7.0, 7.5]);
/// assert_eq!(grid_times(0.0, 2.0), vec![0.0, 1.0, 2.0]);
/// ```
pub fn grid_times(t0_s: f64, t1_s: f64) -> Vec<f64> {
    let n = ((t1_s - t0_s).max(0.0) / TARGETS_EVERY_S + 1e-9).floor() as usize;
    let mut out: Vec<f64> = (0..=n).map(|k| t0_s + k as f64 * TARGETS_EVERY_S).collect();
    if out.last().is_some_and(|&t| t1_s > t + 1e-9) {
        out.push(t1_s);
    }
    out
}

/// Draws each target's track over `[0, duration_s]` (log time) on `svg`: its path (dashed),
/// its hull every `every_s`, its hard region at `region_t_s` if given, and its id at the
/// start, all clipped to the plot's rectangle (the map: a target sails on off it).
pub fn draw_targets(
    svg: &mut Svg,
    axes: &Axes,
    layer: &TrafficLayer,
    duration_s: f64,
    every_s: f64,
    region_t_s: Option<f64>,
) {
    let steps = (duration_s.max(0.0) / every_s).floor() as usize;
    let colour = "#d35400";
    svg.begin_clip(axes.rect);
    for target in &layer.truth.targets {
        let track: Vec<(f64, f64)> = (0..=steps.max(1) * 4)
            .map(|k| {
                let t = duration_s.max(0.0) * k as f64 / (steps.max(1) * 4) as f64;
                let s = target.state_at(layer.start_time_s + t);
                (s.x_m, s.y_m)
            })
            .collect();
        svg.polyline(&axes.map(&track), &Style::dashed(colour, 1.5, "6 4"));
        for k in 0..=steps {
            let outline = hull_outline(target, layer.start_time_s + k as f64 * every_s);
            svg.polygon(&axes.map(&outline), &Style::stroke(colour, 1.0));
        }
        let s = target.state_at(layer.start_time_s);
        let (x, y) = axes.to_px(s.x_m, s.y_m);
        svg.text(
            x + 8.0,
            y + 16.0,
            &target.id,
            &TextStyle::new(12.0).color(colour),
        );
    }
    if let Some(t) = region_t_s {
        for region in layer.regions_at(t) {
            svg.polygon(
                &axes.map(&capsule_outline(&region)),
                &Style::dashed("#c0392b", 1.0, "3 3"),
            );
        }
    }
    svg.end_group();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traffic::TargetMotion;

    fn layer() -> TrafficLayer {
        let t = Target {
            id: "T".into(),
            length_m: 30.0,
            beam_m: 10.0,
            motion: TargetMotion::ConstantVelocity {
                x_m: 0.0,
                y_m: 0.0,
                course_rad: 0.0,
                speed_m_s: 2.0,
            },
        };
        TrafficLayer::planned(&Traffic::new(vec![t]).unwrap(), 0.0)
    }

    /// A target that sails off the map is drawn inside a group clipped to the plot's
    /// rectangle: every one of its shapes, nothing of it outside the group.
    #[test]
    fn target_tracks_are_clipped_to_the_plot() {
        let rect = (40.0, 20.0, 200.0, 100.0);
        let axes = Axes::new(rect, (0.0, 100.0), (-25.0, 25.0));
        let mut svg = Svg::new(300.0, 150.0);
        // 2 m/s east for 200 s: 400 m, off the 100 m plot
        draw_targets(&mut svg, &axes, &layer(), 200.0, 20.0, Some(100.0));
        let text = svg.finish();
        let open = text
            .find(r#"<g clip-path="url(#clip0)">"#)
            .expect("clipped group");
        let close = text.rfind("</g>").expect("closed");
        assert!(text.contains(
            r#"<clipPath id="clip0"><rect x="40.00" y="20.00" width="200.00" height="100.00"/></clipPath>"#
        ));
        let shapes: Vec<usize> = ["<polyline", "<polygon", "<text"]
            .iter()
            .flat_map(|tag| text.match_indices(tag).map(|(i, _)| i))
            .collect();
        // the track, 11 hulls, one region and the id
        assert_eq!(shapes.len(), 14, "{text}");
        assert!(shapes.iter().all(|&i| i > open && i < close));
        // the track does reach beyond the plot: the clip is what keeps it in
        let track = &text[text.find("<polyline points=\"").unwrap() + 18..];
        let last_x = track[..track.find('"').unwrap()]
            .split(' ')
            .filter_map(|p| p.split(',').next()?.parse::<f64>().ok())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(last_x > rect.0 + rect.2, "{last_x}");
    }

    #[test]
    fn capsule_outline_lies_on_the_capsule() {
        let c = layer().regions_at(5.0)[0];
        let outline = capsule_outline(&c);
        assert_eq!(outline.len(), 26);
        for p in outline {
            let d = crate::traffic::geometry::point_segment_distance(p, c.a, c.b);
            assert!((d - c.radius_m).abs() < 1e-9, "{p:?} at {d}");
        }
    }

    #[test]
    fn a_later_prediction_takes_over_with_its_own_horizon() {
        let mut l = layer();
        // a second prediction made at t = 10 s, the target then standing at (100, 0)
        let mut moved = l.truth.clone();
        moved.targets[0].motion = TargetMotion::ConstantVelocity {
            x_m: 100.0,
            y_m: 0.0,
            course_rad: 0.0,
            speed_m_s: 0.0,
        };
        l.predictions.push((10.0, moved));
        let before = l.regions_at(9.0)[0];
        let after = l.regions_at(12.0)[0];
        assert!((before.a.0 - (18.0 - 15.0)).abs() < 1e-9);
        assert!((after.a.0 - 85.0).abs() < 1e-9);
        // the uncertainty restarts at the prediction: 5 + 50 + 2 + 0.05 · 2
        assert!((after.radius_m - 57.1).abs() < 1e-9);
        // the hull stays the truth's
        assert!((l.hulls_at(12.0)[0].a.0 - 9.0).abs() < 1e-9);
    }

    #[test]
    fn message_times_every_second_and_the_last() {
        let times: Vec<f64> = (0..=25).map(|i| f64::from(i) * 0.1).collect();
        assert_eq!(message_times(times), vec![0.0, 1.0, 2.0, 2.5]);
        assert_eq!(message_times([0.0, 1.0]), vec![0.0, 1.0]);
    }
}
