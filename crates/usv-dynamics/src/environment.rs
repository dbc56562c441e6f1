//! The environment: an irrotational ocean current and a wind, constant or scheduled.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A uniform, irrotational current in NED.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Current {
    /// Current speed V_c (m/s).
    pub speed_m_s: f64,
    /// The direction the current flows *towards*, β_c, clockwise from north (rad).
    pub direction_rad: f64,
}

impl Current {
    /// The current velocity in NED.
    pub fn velocity_ned(&self) -> Vector3<f64> {
        let (s, c) = self.direction_rad.sin_cos();
        Vector3::new(self.speed_m_s * c, self.speed_m_s * s, 0.0)
    }

    /// ν_c: the current's linear velocity in BODY, Rᵀ v_c (the angular part is zero).
    pub fn velocity_body(&self, rotation: &Matrix3<f64>) -> Vector3<f64> {
        rotation.transpose() * self.velocity_ned()
    }
}

/// A uniform wind.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// True wind speed V_w (m/s), at the height of the windage data (10 m).
    pub speed_m_s: f64,
    /// The direction the wind comes *from*, clockwise from north (rad; meteorological).
    pub direction_from_rad: f64,
}

impl Wind {
    /// The wind (air) velocity in NED.
    pub fn velocity_ned(&self) -> Vector3<f64> {
        let (s, c) = self.direction_from_rad.sin_cos();
        Vector3::new(-self.speed_m_s * c, -self.speed_m_s * s, 0.0)
    }
}

/// Current and wind at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    #[serde(default)]
    pub current: Current,
    #[serde(default)]
    pub wind: Wind,
}

/// The current and wind velocities of an [`Environment`] in NED. They depend on the
/// environment only, so [`crate::simulate::rk4_step`] works out their sines and cosines once
/// per environment rather than in each of its four model evaluations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EnvironmentVelocities {
    /// v_c, `None` without current (so that calm water skips the current terms).
    pub current_ned: Option<Vector3<f64>>,
    /// The air velocity, `None` without wind.
    pub wind_ned: Option<Vector3<f64>>,
}

impl Environment {
    /// The current and wind velocities in NED.
    #[inline]
    pub(crate) fn velocities(&self) -> EnvironmentVelocities {
        EnvironmentVelocities {
            current_ned: (self.current.speed_m_s != 0.0).then(|| self.current.velocity_ned()),
            wind_ned: (self.wind.speed_m_s != 0.0).then(|| self.wind.velocity_ned()),
        }
    }

    /// Calm water, no wind.
    pub const CALM: Environment = Environment {
        current: Current {
            speed_m_s: 0.0,
            direction_rad: 0.0,
        },
        wind: Wind {
            speed_m_s: 0.0,
            direction_from_rad: 0.0,
        },
    };
}

/// A piecewise-constant schedule of environments: `segments[i].1` holds from time
/// `segments[i].0` (s) until the next segment starts. Before the first start the first
/// environment holds.
///
/// ```
/// use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule};
/// let gust = Environment { current: Current { speed_m_s: 1.0, direction_rad: 0.0 }, ..Environment::CALM };
/// let s = EnvironmentSchedule::new(vec![(0.0, Environment::CALM), (60.0, gust)]);
/// assert_eq!(s.at(30.0).current.speed_m_s, 0.0);
/// assert_eq!(s.at(90.0).current.speed_m_s, 1.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ScheduleSegments")]
pub struct EnvironmentSchedule {
    segments: Vec<(f64, Environment)>,
    /// Each segment's velocities, worked out once (their sines and cosines were two of the
    /// seven `sin_cos` calls of a closed-loop step).
    #[serde(skip)]
    velocities: Vec<EnvironmentVelocities>,
}

/// What a schedule is written as: its segments.
#[derive(Deserialize)]
struct ScheduleSegments {
    segments: Vec<(f64, Environment)>,
}

impl From<ScheduleSegments> for EnvironmentSchedule {
    fn from(s: ScheduleSegments) -> Self {
        Self::new(s.segments)
    }
}

impl EnvironmentSchedule {
    /// A schedule; segments are sorted by start time (an empty list means calm).
    pub fn new(mut segments: Vec<(f64, Environment)>) -> Self {
        segments.sort_by(|a, b| a.0.total_cmp(&b.0));
        let velocities = segments.iter().map(|(_, e)| e.velocities()).collect();
        Self {
            segments,
            velocities,
        }
    }

    /// The same environment all the time.
    pub fn constant(env: Environment) -> Self {
        Self::new(vec![(0.0, env)])
    }

    /// The velocities of [`Self::at`]`(t_s)`, worked out when the schedule was made.
    #[inline]
    pub(crate) fn velocities_at(&self, t_s: f64) -> EnvironmentVelocities {
        if self.segments.is_empty() {
            return Environment::CALM.velocities();
        }
        let i = self.segments.partition_point(|s| s.0 <= t_s);
        self.velocities[i.saturating_sub(1)]
    }

    /// The environment at time `t_s` (no allocation: a binary search).
    #[inline]
    pub fn at(&self, t_s: f64) -> Environment {
        if self.segments.is_empty() {
            return Environment::CALM;
        }
        let i = self.segments.partition_point(|s| s.0 <= t_s);
        self.segments[i.saturating_sub(1)].1
    }
}

impl From<Environment> for EnvironmentSchedule {
    fn from(env: Environment) -> Self {
        Self::constant(env)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::rotation_zyx;

    #[test]
    fn current_in_body_axes() {
        let c = Current {
            speed_m_s: 1.0,
            direction_rad: std::f64::consts::FRAC_PI_2,
        }; // to the east
        let r = rotation_zyx(0.0, 0.0, std::f64::consts::FRAC_PI_2); // heading east
        let b = c.velocity_body(&r);
        assert!((b.x - 1.0).abs() < 1e-12 && b.y.abs() < 1e-12);
    }

    #[test]
    fn velocities_are_those_of_the_environment_at_each_time() {
        let gust = Environment {
            wind: Wind {
                speed_m_s: 12.0,
                direction_from_rad: 2.0,
            },
            ..Environment::CALM
        };
        let s = EnvironmentSchedule::new(vec![(60.0, gust), (0.0, Environment::CALM)]);
        for t in [-1.0, 0.0, 30.0, 60.0, 90.0] {
            assert_eq!(s.velocities_at(t), s.at(t).velocities(), "t {t}");
        }
        assert!(s.velocities_at(90.0).wind_ned.is_some());
        // written and read back, the schedule works its velocities out again
        let back: EnvironmentSchedule = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        let empty = EnvironmentSchedule::new(Vec::new());
        assert_eq!(empty.velocities_at(5.0), Environment::CALM.velocities());
    }

    #[test]
    fn wind_from_north_blows_south() {
        let w = Wind {
            speed_m_s: 10.0,
            direction_from_rad: 0.0,
        };
        assert!((w.velocity_ned().x + 10.0).abs() < 1e-12);
    }
}
