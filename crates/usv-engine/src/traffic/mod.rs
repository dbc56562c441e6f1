//! Other vessels: the traffic the planner shares the water with.
//!
//! A [`Traffic`] holds [`Target`]s, each a hull (`length_m` × `beam_m`) on a motion: a
//! constant velocity or a timed route ([`TargetMotion`]). [`Target::state_at`] is the
//! file's motion itself (ground truth); the prediction the planner uses, with its
//! uncertainty growing with the horizon, is [`predict`]; the ship domain (the soft region
//! a prudent mariner keeps out of) is [`domain`]; the COLREGs encounter classification is
//! [`colregs`]. The file format is `docs/traffic-format.md`; [`Traffic::parse`] reads it.
//!
//! Frames: map frame (x east, y north, metres); every angle here is map-frame radians,
//! counter-clockwise from east. Files give a target's course over ground in compass
//! degrees (clockwise from north, the direction it moves towards), converted once when
//! parsed. Time `t_s = 0` is the moment the own ship is at the plan's start.
//!
//! ```
//! use usv_engine::traffic::{Target, TargetMotion, Traffic};
//! let t = Target {
//!     id: "T1".into(), length_m: 31.25, beam_m: 9.6,
//!     motion: TargetMotion::ConstantVelocity {
//!         x_m: 0.0, y_m: 100.0, course_rad: -std::f64::consts::FRAC_PI_2, speed_m_s: 2.0 },
//! };
//! let traffic = Traffic::new(vec![t]).unwrap();
//! let s = traffic.targets[0].state_at(10.0);
//! assert!((s.y_m - 80.0).abs() < 1e-9);
//! ```

pub mod broad_phase;
pub mod colregs;
pub mod domain;
mod error;
pub mod geometry;
mod options;
mod parse;
pub mod predict;
pub mod rules;
pub mod spacetime;
mod write;

use std::path::Path;

pub use error::{TrafficError, TrafficProblem};
pub use options::{TrafficOptions, check_plan_options};

use crate::Result;

/// The most targets one traffic input may hold (far above any encounter studied; it keeps a
/// hostile file from making the search crawl).
pub const MAX_TARGETS: usize = 256;
/// The most waypoints one route may hold.
pub const MAX_WAYPOINTS: usize = 10_000;
/// The largest target length or beam accepted (m): larger is a unit error.
pub const MAX_SIZE_M: f64 = 1_000.0;
/// The largest target speed accepted (m/s; about 97 kn).
pub const MAX_SPEED_M_S: f64 = 50.0;
/// The largest |coordinate| or |time| accepted (m, s).
pub const MAX_ABS_COORDINATE: f64 = 1.0e7;

/// A vessel's kinematic state at one time, in the map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipState {
    /// East (m).
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
    /// Course over ground, counter-clockwise from east (rad).
    pub course_rad: f64,
    /// Speed over ground (m/s).
    pub speed_m_s: f64,
}

impl ShipState {
    /// The velocity (east, north) in m/s.
    pub fn velocity(&self) -> (f64, f64) {
        (
            self.speed_m_s * self.course_rad.cos(),
            self.speed_m_s * self.course_rad.sin(),
        )
    }
}

/// A timed point of a route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// When the target is there (s, on the traffic clock).
    pub t_s: f64,
    /// East (m).
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
}

/// How a target moves.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetMotion {
    /// Straight on at a constant velocity from `(x_m, y_m)` at `t_s = 0`.
    ConstantVelocity {
        /// East at t = 0 (m).
        x_m: f64,
        /// North at t = 0 (m).
        y_m: f64,
        /// Course over ground, counter-clockwise from east (rad).
        course_rad: f64,
        /// Speed over ground (m/s).
        speed_m_s: f64,
    },
    /// Straight legs between timed waypoints (at least two, strictly increasing times).
    /// Before the first waypoint the target is on the first leg's line at that leg's
    /// velocity; after the last it continues the last leg's velocity (so the motion is
    /// defined, continuous and piecewise constant-velocity at every time).
    Route(Vec<Waypoint>),
}

/// Another vessel.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Its name, unique within a [`Traffic`].
    pub id: String,
    /// Length over all (m).
    pub length_m: f64,
    /// Beam (m).
    pub beam_m: f64,
    /// How it moves.
    pub motion: TargetMotion,
}

impl Target {
    /// Where the target is at `t_s` (the motion as given: no uncertainty).
    ///
    /// A route leg of zero length (the target waits) keeps the course of the nearest
    /// moving leg before it, else after it, else east.
    pub fn state_at(&self, t_s: f64) -> ShipState {
        match &self.motion {
            TargetMotion::ConstantVelocity {
                x_m,
                y_m,
                course_rad,
                speed_m_s,
            } => ShipState {
                x_m: x_m + speed_m_s * course_rad.cos() * t_s,
                y_m: y_m + speed_m_s * course_rad.sin() * t_s,
                course_rad: *course_rad,
                speed_m_s: *speed_m_s,
            },
            TargetMotion::Route(points) => route_state(points, t_s),
        }
    }
}

/// The leg index in force at `t_s`: the last leg whose start is at or before it (the first
/// leg before the route's start, the last after its end).
fn leg_at(points: &[Waypoint], t_s: f64) -> usize {
    let legs = points.len() - 1;
    // partition_point: the first waypoint strictly after t_s.
    let after = points.partition_point(|p| p.t_s <= t_s);
    after.saturating_sub(1).min(legs - 1)
}

fn leg_velocity(points: &[Waypoint], leg: usize) -> (f64, f64) {
    let (a, b) = (points[leg], points[leg + 1]);
    let dt = b.t_s - a.t_s;
    ((b.x_m - a.x_m) / dt, (b.y_m - a.y_m) / dt)
}

fn route_state(points: &[Waypoint], t_s: f64) -> ShipState {
    let leg = leg_at(points, t_s);
    let (vx, vy) = leg_velocity(points, leg);
    let a = points[leg];
    let dt = t_s - a.t_s;
    let speed = vx.hypot(vy);
    let course_rad = if speed > 0.0 {
        vy.atan2(vx)
    } else {
        let legs = points.len() - 1;
        (0..leg)
            .rev()
            .chain(leg + 1..legs)
            .map(|l| leg_velocity(points, l))
            .find(|(x, y)| x.hypot(*y) > 0.0)
            .map_or(0.0, |(x, y)| y.atan2(x))
    };
    ShipState {
        x_m: a.x_m + vx * dt,
        y_m: a.y_m + vy * dt,
        course_rad,
        speed_m_s: speed,
    }
}

/// The targets of one plan, and how the planner treats them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Traffic {
    /// The targets, in the order given.
    pub targets: Vec<Target>,
    /// How the planner treats them: passing distance, prediction uncertainty, ship domain,
    /// COLREGs weights (the file's `options`, else the defaults). Every plan among this
    /// traffic uses these.
    pub options: TrafficOptions,
}

impl Traffic {
    /// Validates targets: unique non-empty ids, finite positive sizes, finite speeds ≥ 0,
    /// finite positions and courses, routes of ≥ 2 waypoints with strictly increasing times.
    /// The error names the target and field.
    ///
    /// ```
    /// use usv_engine::traffic::{Target, TargetMotion, Traffic};
    /// let t = Target { id: "A".into(), length_m: 0.0, beam_m: 5.0,
    ///     motion: TargetMotion::ConstantVelocity { x_m: 0.0, y_m: 0.0, course_rad: 0.0, speed_m_s: 1.0 } };
    /// let e = Traffic::new(vec![t]).unwrap_err();
    /// assert!(e.to_string().contains("`A`") && e.to_string().contains("length_m"));
    /// ```
    pub fn new(targets: Vec<Target>) -> Result<Traffic> {
        error::validate(&targets, None)?;
        Ok(Traffic {
            targets,
            options: TrafficOptions::default(),
        })
    }

    /// The same targets, treated with `options` (validated: the error names the field).
    ///
    /// ```
    /// use usv_engine::traffic::{Traffic, TrafficOptions};
    /// let wide = TrafficOptions { min_passing_distance_m: 200.0, ..TrafficOptions::default() };
    /// let traffic = Traffic::default().with_options(wide).unwrap();
    /// assert_eq!(traffic.options.min_passing_distance_m, 200.0);
    /// let bad = TrafficOptions { port_turn_weight: -1.0, ..TrafficOptions::default() };
    /// assert!(Traffic::default().with_options(bad).unwrap_err().to_string().contains("port_turn_weight"));
    /// ```
    pub fn with_options(self, options: TrafficOptions) -> Result<Traffic> {
        options.validate()?;
        Ok(Traffic { options, ..self })
    }

    /// Parses a traffic file's text (`path` only names it in errors).
    ///
    /// ```
    /// use usv_engine::traffic::Traffic;
    /// let text = r#"{"targets": [{"id": "T1", "x_m": 10, "y_m": 0, "course_deg": 0,
    ///     "speed_m_s": 3, "length_m": 31.25, "beam_m": 9.6}]}"#;
    /// let traffic = Traffic::parse(text, "traffic.json".as_ref()).unwrap();
    /// // Compass 0° (north) is +y in the map frame.
    /// assert!((traffic.targets[0].state_at(1.0).y_m - 3.0).abs() < 1e-9);
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Traffic> {
        parse::parse_text(text, Some(path))
    }

    /// Reads the traffic object of a parsed JSON value (the `"traffic"` of an encounter
    /// case file, or a Python dict); `path` names its file in errors.
    pub fn from_json_value(value: &serde_json::Value, path: &Path) -> Result<Traffic> {
        parse::parse_value(value, Some(path))
    }

    /// Like [`Traffic::from_json_value`] for a value that comes from no file.
    pub fn from_json_value_unnamed(value: &serde_json::Value) -> Result<Traffic> {
        parse::parse_value(value, None)
    }

    /// Like [`Traffic::from_json_value_unnamed`] for a value built by an API (Python's
    /// dicts), whose non-finite numbers are the strings `"NaN"`, `"inf"` and `"-inf"`
    /// (JSON has no such numbers): they are refused as invalid values naming the target
    /// and field, not as a malformed file.
    ///
    /// ```
    /// use usv_engine::traffic::Traffic;
    /// let v = serde_json::json!({"targets": [{"id": "A", "x_m": 0, "y_m": 0, "course_deg": 0,
    ///     "speed_m_s": "NaN", "length_m": 30, "beam_m": 10}]});
    /// let e = Traffic::from_api_value(&v).unwrap_err();
    /// assert_eq!(e.kind(), usv_engine::ErrorKind::InvalidInput);
    /// assert!(e.to_string().contains("`A`") && e.to_string().contains("speed_m_s"));
    /// ```
    pub fn from_api_value(value: &serde_json::Value) -> Result<Traffic> {
        parse::parse_api_value(value)
    }

    /// Loads a traffic file (JSON, at most 16 MiB).
    pub fn load(path: &Path) -> Result<Traffic> {
        parse::load(path)
    }

    /// True when there is no target (planning then is the static plan, exactly).
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// What a tracker predicts at `t_s`: every target at constant velocity from its state
    /// then (on the same clock).
    pub fn predicted_at(&self, t_s: f64) -> Traffic {
        Traffic {
            targets: self
                .targets
                .iter()
                .map(|t| {
                    let s = t.state_at(t_s);
                    let (vx, vy) = s.velocity();
                    Target {
                        motion: TargetMotion::ConstantVelocity {
                            x_m: s.x_m - vx * t_s,
                            y_m: s.y_m - vy * t_s,
                            course_rad: s.course_rad,
                            speed_m_s: s.speed_m_s,
                        },
                        ..t.clone()
                    }
                })
                .collect(),
            options: self.options.clone(),
        }
    }

    /// The traffic file's JSON text (docs/traffic-format.md), which [`Traffic::parse`] reads
    /// back (courses go through compass degrees: equal to within rounding).
    ///
    /// ```
    /// use usv_engine::traffic::Traffic;
    /// let text = r#"{"targets": [{"id": "T1", "x_m": 10, "y_m": 0, "course_deg": 45,
    ///     "speed_m_s": 3, "length_m": 31.25, "beam_m": 9.6}]}"#;
    /// let traffic = Traffic::parse(text, "t.json".as_ref()).unwrap();
    /// let again = Traffic::parse(&traffic.to_json(), "again.json".as_ref()).unwrap();
    /// let (a, b) = (traffic.targets[0].state_at(100.0), again.targets[0].state_at(100.0));
    /// assert!((a.x_m - b.x_m).abs() < 1e-9 && (a.y_m - b.y_m).abs() < 1e-9);
    /// ```
    pub fn to_json(&self) -> String {
        write::to_value(self).to_string()
    }

    /// The target ids, in order.
    pub fn ids(&self) -> Vec<&str> {
        self.targets.iter().map(|t| t.id.as_str()).collect()
    }

    /// The same motion on a clock that reads 0 at `t0_s` of this one (a run that starts at
    /// `t0_s` on the traffic file's clock sees the targets there at its time 0). A `t0_s`
    /// that is not finite, or beyond the coordinates' range, is an invalid value.
    ///
    /// ```
    /// use usv_engine::traffic::Traffic;
    /// let text = r#"{"targets": [{"id": "T1", "x_m": 0, "y_m": 0, "course_deg": 90,
    ///     "speed_m_s": 2, "length_m": 30, "beam_m": 10}]}"#;
    /// let traffic = Traffic::parse(text, "t.json".as_ref()).unwrap();
    /// let later = traffic.from_clock(10.0).unwrap();
    /// assert!(traffic.from_clock(f64::NAN).is_err());
    /// assert!((later.targets[0].state_at(0.0).x_m - 20.0).abs() < 1e-9);
    /// assert!((later.targets[0].state_at(5.0).x_m - traffic.targets[0].state_at(15.0).x_m).abs() < 1e-9);
    /// ```
    pub fn from_clock(&self, t0_s: f64) -> Result<Traffic> {
        if !(t0_s.is_finite() && t0_s.abs() <= MAX_ABS_COORDINATE) {
            return Err(crate::Error::InvalidValue {
                field: crate::Field::TrafficStartTime,
                value: t0_s.to_string(),
                reason: "must be a finite time on the traffic's clock",
            });
        }
        let shifted = |t: &Target| {
            let motion = match &t.motion {
                TargetMotion::ConstantVelocity {
                    course_rad,
                    speed_m_s,
                    ..
                } => {
                    let s = t.state_at(t0_s);
                    TargetMotion::ConstantVelocity {
                        x_m: s.x_m,
                        y_m: s.y_m,
                        course_rad: *course_rad,
                        speed_m_s: *speed_m_s,
                    }
                }
                TargetMotion::Route(points) => TargetMotion::Route(
                    points
                        .iter()
                        .map(|p| Waypoint {
                            t_s: p.t_s - t0_s,
                            ..*p
                        })
                        .collect(),
                ),
            };
            Target {
                motion,
                ..t.clone()
            }
        };
        Ok(Traffic {
            targets: self.targets.iter().map(shifted).collect(),
            options: self.options.clone(),
        })
    }
}

/// Compass degrees (clockwise from north) to map-frame radians (counter-clockwise from east).
pub fn compass_deg_to_map_rad(course_deg: f64) -> f64 {
    let rad = (90.0 - course_deg).to_radians();
    rad.sin().atan2(rad.cos())
}

/// Map-frame radians to compass degrees in [0, 360).
pub fn map_rad_to_compass_deg(course_rad: f64) -> f64 {
    (90.0 - course_rad.to_degrees()).rem_euclid(360.0)
}

#[cfg(test)]
mod tests;
