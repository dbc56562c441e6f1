//! Descending the field: fixed steps along it (holonomic) or towards it within a turning
//! limit (kinematic), until the goal, a local minimum, an obstacle or the step budget.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use usv_dynamics::frames::wrap_angle;
use usv_lattice::cancel::{Cancel, Cancelled};

use super::field::{FieldObstacles, field_at};
use super::options::{ApfOptions, Steering};

/// How a descent ended. Each is distinct: only [`ApfOutcome::Reached`] is a path to the goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum ApfOutcome {
    /// Within the goal tolerance.
    Reached,
    /// A local minimum: no progress towards the goal over the stuck window (or a field
    /// that vanishes). The position is the mean of the window's points, where the field
    /// oscillates.
    Stuck {
        /// East (m).
        x_m: f64,
        /// North (m).
        y_m: f64,
        /// From there to the goal (m).
        distance_to_goal_m: f64,
    },
    /// The next step would have crossed an obstacle or left the map; the path ends before it.
    Collided {
        /// East (m) of the contact.
        x_m: f64,
        /// North (m).
        y_m: f64,
        /// It left the map (or the scene's rectangle) rather than hit an obstacle.
        off_map: bool,
    },
    /// The step budget ran out while still making progress.
    OutOfSteps {
        /// From the last point to the goal (m).
        distance_to_goal_m: f64,
    },
}

impl ApfOutcome {
    /// Its name, as the JSON and the comparison table write it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Reached => "reached",
            Self::Stuck { .. } => "stuck",
            Self::Collided { .. } => "collided",
            Self::OutOfSteps { .. } => "out_of_steps",
        }
    }
}

/// A descent of the field: its points from the start, and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApfPath {
    /// How it ended.
    pub outcome: ApfOutcome,
    /// The points `[x_m, y_m]` (map frame), the start first, one per step.
    pub points: Vec<[f64; 2]>,
    /// The heading at each point (rad, counter-clockwise from east): the direction of the
    /// step that reached it (the start's: the start heading when kinematic, else the first
    /// step's direction).
    pub headings_rad: Vec<f64>,
    /// Its length (m): steps × step.
    pub length_m: f64,
    /// Wall time of the descent (s).
    pub planning_time_s: f64,
    /// The goal aimed at `[x_m, y_m]`.
    pub goal: [f64; 2],
}

impl ApfPath {
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    /// Whether it reached the goal.
    pub fn reached(&self) -> bool {
        self.outcome == ApfOutcome::Reached
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Descends the field of `obstacles` from `start` (`[x, y]`, heading in radians) to `goal`
/// (the options are assumed valid: see [`ApfOptions::validate`]).
pub fn descend<O: FieldObstacles + ?Sized>(
    obstacles: &O,
    start: [f64; 2],
    start_heading_rad: f64,
    goal: [f64; 2],
    options: &ApfOptions,
) -> ApfPath {
    let path = descend_cancellable(
        obstacles,
        start,
        start_heading_rad,
        goal,
        options,
        Cancel::NEVER,
    );
    match path {
        Ok(path) => path,
        Err(Cancelled) => unreachable!("cancelled without a flag"),
    }
}

/// As [`descend`], stopping with [`Cancelled`] once `cancel` is raised (polled once a
/// step: a step is one evaluation of the field).
pub fn descend_cancellable<O: FieldObstacles + ?Sized>(
    obstacles: &O,
    start: [f64; 2],
    start_heading_rad: f64,
    goal: [f64; 2],
    options: &ApfOptions,
    cancel: Cancel<'_>,
) -> Result<ApfPath, Cancelled> {
    let started = Instant::now();
    let range_m = options.range_m();
    let step = options.step_m;
    let mut points = vec![start];
    let mut headings = vec![start_heading_rad];
    let mut closest = Vec::new();
    let mut p = start;
    let mut heading = start_heading_rad;
    let mut best = distance(p, goal);
    let mut since_progress = 0usize;
    let finish = |outcome, points: Vec<[f64; 2]>, mut headings: Vec<f64>| {
        if let (Steering::Holonomic, Some(&h1)) = (options.steering, headings.get(1)) {
            headings[0] = h1;
        }
        ApfPath {
            outcome,
            length_m: (points.len() - 1) as f64 * step,
            points,
            headings_rad: headings,
            planning_time_s: started.elapsed().as_secs_f64(),
            goal,
        }
    };
    for _ in 0..options.max_steps {
        cancel.check()?;
        if distance(p, goal) <= options.goal_tolerance_m {
            return Ok(finish(ApfOutcome::Reached, points, headings));
        }
        obstacles.closest_points(p[0], p[1], range_m, &mut closest);
        let f = field_at(options, p, goal, &closest);
        let strength = f[0].hypot(f[1]);
        // a vanishing (or NaN) field has no direction: an exact minimum
        if strength.is_nan() || strength <= 1e-12 {
            let outcome = ApfOutcome::Stuck {
                x_m: p[0],
                y_m: p[1],
                distance_to_goal_m: distance(p, goal),
            };
            return Ok(finish(outcome, points, headings));
        }
        let wanted = f[1].atan2(f[0]);
        heading = match options.steering {
            Steering::Holonomic => wanted,
            Steering::Kinematic { kappa_max_rad_m } => {
                let turn = kappa_max_rad_m * step;
                wrap_angle(heading + wrap_angle(wanted - heading).clamp(-turn, turn))
            }
        };
        let q = [p[0] + step * heading.cos(), p[1] + step * heading.sin()];
        if let Some(c) = obstacles.contact(p, q) {
            let outcome = ApfOutcome::Collided {
                x_m: c.x_m,
                y_m: c.y_m,
                off_map: c.off_map,
            };
            return Ok(finish(outcome, points, headings));
        }
        points.push(q);
        headings.push(heading);
        p = q;
        let d = distance(p, goal);
        if d < best - options.stuck_progress_m {
            best = d;
            since_progress = 0;
        } else {
            since_progress += 1;
            if since_progress >= options.stuck_window && d > options.goal_tolerance_m {
                let window = &points[points.len() - options.stuck_window..];
                let n = window.len() as f64;
                let x_m = window.iter().map(|q| q[0]).sum::<f64>() / n;
                let y_m = window.iter().map(|q| q[1]).sum::<f64>() / n;
                let outcome = ApfOutcome::Stuck {
                    x_m,
                    y_m,
                    distance_to_goal_m: distance([x_m, y_m], goal),
                };
                return Ok(finish(outcome, points, headings));
            }
        }
    }
    let outcome = if distance(p, goal) <= options.goal_tolerance_m {
        ApfOutcome::Reached
    } else {
        ApfOutcome::OutOfSteps {
            distance_to_goal_m: distance(p, goal),
        }
    };
    Ok(finish(outcome, points, headings))
}
