//! An encounter case as the suite reads it: a scenario file with its traffic inline, and
//! the truth a target may take instead of its prediction (a turn or a speed-up half-way).

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::encounters::compliance::Duty;
use crate::encounters::hull::target_outline;
use crate::encounters::metrics::ScoredTarget;
use crate::encounters::track::{Track, TrackPoint};
use crate::error::{Error, Result};
use crate::files::Scenario;
use crate::pose::MapPose;
use crate::traffic::colregs::classify;
use crate::traffic::{ShipState, TargetMotion, Traffic, Waypoint};

/// One case: where the own ship sails and the targets' true motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The case's name (the file stem, plus a deviation's label).
    pub name: String,
    /// The map file, resolved against the case file's folder.
    pub map_path: PathBuf,
    /// Start (map frame, at `start_speed_m_s` of the file, else at rest).
    pub start: MapPose,
    /// Goal (at `goal_speed_m_s`, else at rest).
    pub goal: MapPose,
    /// The targets' true motion.
    pub truth: Traffic,
}

/// A target that leaves its constant-velocity course at `at_s`: it turns by `turn_deg`
/// (compass sense, positive to starboard) and multiplies its speed by `speed_factor`.
#[derive(Debug, Clone, PartialEq)]
pub struct Deviation {
    /// The target's id.
    pub target_id: String,
    /// When (s).
    pub at_s: f64,
    /// Course change (degrees, positive to starboard).
    pub turn_deg: f64,
    /// Speed factor (1: unchanged).
    pub speed_factor: f64,
}

impl Deviation {
    /// A short label (`T1_turns_30_port`, `T1_speeds_up_x1.5`).
    pub fn label(&self) -> String {
        let mut parts = vec![self.target_id.clone()];
        if self.turn_deg != 0.0 {
            let side = if self.turn_deg > 0.0 { "stbd" } else { "port" };
            parts.push(format!("turns_{:.0}_{side}", self.turn_deg.abs()));
        }
        if self.speed_factor != 1.0 {
            parts.push(format!("speed_x{}", self.speed_factor));
        }
        parts.join("_")
    }
}

fn scenario_error(path: &Path, message: String) -> Error {
    Error::Scenario {
        path: path.to_path_buf(),
        message,
    }
}

impl Case {
    /// Parses a case file (see `scenarios/encounters/README.md`); `path` names it in errors
    /// and resolves its map.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let scenario = Scenario::parse(text, path)?;
        let value: Value =
            serde_json::from_str(text).map_err(|e| scenario_error(path, e.to_string()))?;
        let speed = |key: &str| -> Result<f64> {
            match value.get(key) {
                None => Ok(0.0),
                Some(v) => v
                    .as_f64()
                    .filter(|s| s.is_finite() && *s >= 0.0)
                    .ok_or_else(|| {
                        scenario_error(path, format!("`{key}` = {v}: must be a speed ≥ 0"))
                    }),
            }
        };
        let traffic = value.get("traffic").ok_or_else(|| {
            scenario_error(path, "no `traffic` key: not an encounter case".into())
        })?;
        let truth = Traffic::from_json_value(traffic, path)?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let mut start = scenario.start;
        start.speed_m_s = speed("start_speed_m_s")?;
        let mut goal = scenario.goal;
        goal.speed_m_s = speed("goal_speed_m_s")?;
        Ok(Self {
            name: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            map_path: folder.join(&scenario.map),
            start,
            goal,
            truth,
        })
    }

    /// Reads a case file.
    pub fn load(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|e| scenario_error(path, e.to_string()))?;
        Self::parse(&text, path)
    }

    /// Every `*.json` case in `dir`, by name.
    pub fn load_dir(dir: &Path) -> Result<Vec<Self>> {
        let entries = std::fs::read_dir(dir).map_err(|e| scenario_error(dir, e.to_string()))?;
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        if paths.is_empty() {
            return Err(scenario_error(
                dir,
                "no encounter case (*.json) in this folder".into(),
            ));
        }
        paths.iter().map(|p| Self::load(p)).collect()
    }

    /// The case with one target deviating from its course (its truth becomes a route;
    /// the planner keeps being given constant-velocity predictions).
    pub fn with_deviation(&self, d: &Deviation) -> Result<Self> {
        let mut case = self.clone();
        let target = case
            .truth
            .targets
            .iter_mut()
            .find(|t| t.id == d.target_id)
            .ok_or_else(|| {
                scenario_error(
                    Path::new(&self.name),
                    format!("no target `{}` to deviate", d.target_id),
                )
            })?;
        let s0 = target.state_at(0.0);
        let s1 = target.state_at(d.at_s);
        let course = s1.course_rad - d.turn_deg.to_radians();
        let speed = s1.speed_m_s * d.speed_factor;
        let later = d.at_s + 10_000.0;
        target.motion = TargetMotion::Route(vec![
            Waypoint {
                t_s: 0.0,
                x_m: s0.x_m,
                y_m: s0.y_m,
            },
            Waypoint {
                t_s: d.at_s,
                x_m: s1.x_m,
                y_m: s1.y_m,
            },
            Waypoint {
                t_s: later,
                x_m: s1.x_m + speed * course.cos() * 10_000.0,
                y_m: s1.y_m + speed * course.sin() * 10_000.0,
            },
        ]);
        case.truth = Traffic::new(case.truth.targets)?.with_options(case.truth.options)?;
        case.name = format!("{}+{}", self.name, d.label());
        Ok(case)
    }

    /// What the planner is told at `t_s`: every target at constant velocity from its true
    /// state then (a tracker's prediction).
    pub fn prediction_at(&self, t_s: f64) -> Traffic {
        self.truth.predicted_at(t_s)
    }

    /// The own ship's duty towards each target, from the geometry at the start.
    pub fn duties(&self) -> Vec<Duty> {
        let own = ShipState {
            x_m: self.start.x_m,
            y_m: self.start.y_m,
            course_rad: self.start.heading_rad,
            speed_m_s: self.start.speed_m_s,
        };
        self.truth
            .targets
            .iter()
            .map(|t| Duty::from(classify(&own, &t.state_at(0.0))))
            .collect()
    }

    /// The targets' true motion as tracks over `[0, t_end_s]` (sampled every second and at
    /// every route waypoint: exact for their piecewise-constant velocities).
    pub fn truth_tracks(&self, t_end_s: f64) -> Vec<ScoredTarget> {
        let duties = self.duties();
        self.truth
            .targets
            .iter()
            .zip(duties)
            .map(|(t, duty)| {
                let mut times: Vec<f64> = (0..=(t_end_s.max(0.0).ceil() as usize))
                    .map(|i| i as f64)
                    .collect();
                if let TargetMotion::Route(points) = &t.motion {
                    times.extend(
                        points
                            .iter()
                            .map(|p| p.t_s)
                            .filter(|&s| s > 0.0 && s < t_end_s),
                    );
                }
                times.sort_by(f64::total_cmp);
                times.dedup();
                let track = Track::new(
                    times
                        .into_iter()
                        .map(|s| {
                            let st = t.state_at(s);
                            TrackPoint {
                                t_s: s,
                                x_m: st.x_m,
                                y_m: st.y_m,
                                heading_rad: st.course_rad,
                                speed_m_s: st.speed_m_s,
                            }
                        })
                        .collect(),
                );
                ScoredTarget {
                    id: t.id.clone(),
                    duty,
                    track,
                    hull_m: target_outline(t.length_m, t.beam_m),
                }
            })
            .collect()
    }
}
