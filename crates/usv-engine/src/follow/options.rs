//! The settings of a closed-loop run, validated once for both faces.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use usv_dynamics::environment::Environment;
use usv_dynamics::follower::FollowerConfig;
use usv_dynamics::simulate::DEFAULT_DT_S;

use crate::error::{Error, Field, Result};
use crate::follow::replan::ReplanOptions;
use crate::options::{finite, non_negative};

/// The shortest step a run takes (s).
pub const MIN_DT_S: f64 = 1e-4;

/// The largest time limit, in planned durations.
pub const MAX_TIME_LIMIT_FACTOR: f64 = 100.0;

/// The longest a run may simulate (s, about 28 h): a longer plan or time limit is refused,
/// not simulated for days.
pub const MAX_RUN_S: f64 = 100_000.0;

/// How to sail a plan.
#[derive(Debug, Clone)]
pub struct FollowOptions {
    /// The follower and its settings (default: LOS with ALOS).
    pub follower: FollowerConfig,
    /// Wind and current (default: calm). Directions are compass directions in the map's
    /// frame (clockwise from the map's y axis, north): the wind blows *from*, the current
    /// flows *towards* its direction.
    pub environment: Environment,
    /// Integration and control step (s; default 0.01).
    pub dt_s: f64,
    /// Interval between recorded samples (s; default 0.1).
    pub record_interval_s: f64,
    /// The vessel has arrived when its reference point is this close to the path's end
    /// after following it to the end (m; default 3).
    pub arrival_radius_m: f64,
    /// The run stops, not arrived, after this many times the planned duration plus 60 s
    /// (default 2).
    pub time_limit_factor: f64,
    /// The corridor the plan keeps clear on each side of the path: the footprint's margin
    /// plus the planner's safety margin (m). Leaving it (|cross-track| above it) is
    /// reported.
    pub margin_m: f64,
    /// Clearances above this are reported as this (m; default 50): the exact distance is
    /// searched only this far.
    pub clearance_range_m: f64,
    /// Replanning, if any.
    pub replan: Option<ReplanOptions>,
    /// Raised by another thread (Ctrl-C, `KeyboardInterrupt`) to stop the run with the
    /// cancelled error; polled every [`CANCEL_CHECK_STEPS`] steps.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// Steps of a closed-loop run between two polls of its cancellation flag (≈ 0.5 ms of
/// simulation on the bundled crossing).
pub const CANCEL_CHECK_STEPS: u64 = 256;

/// The strongest wind a run takes (m/s).
pub const MAX_WIND_M_S: f64 = 150.0;
/// The strongest current a run takes (m/s).
pub const MAX_CURRENT_M_S: f64 = 20.0;

impl Default for FollowOptions {
    fn default() -> Self {
        Self {
            follower: FollowerConfig::default(),
            environment: Environment::CALM,
            dt_s: DEFAULT_DT_S,
            record_interval_s: 0.1,
            arrival_radius_m: 3.0,
            time_limit_factor: 2.0,
            margin_m: 2.0,
            clearance_range_m: 50.0,
            replan: None,
            cancel: None,
        }
    }
}

impl FollowOptions {
    /// Checks every value.
    ///
    /// ```
    /// use usv_engine::follow::FollowOptions;
    /// let mut o = FollowOptions::default();
    /// o.environment.wind.speed_m_s = -1.0;
    /// assert!(o.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        check_environment(&self.environment)?;
        check_step(self.dt_s)?;
        non_negative(Field::RecordInterval, self.record_interval_s)?;
        if !(f64::MIN_POSITIVE..=10.0).contains(&self.record_interval_s) {
            return Err(Error::InvalidValue {
                field: Field::RecordInterval,
                value: self.record_interval_s.to_string(),
                reason: "must be > 0 and at most 10 s",
            });
        }
        non_negative(Field::ArrivalRadius, self.arrival_radius_m)?;
        non_negative(Field::SafetyMargin, self.margin_m)?;
        non_negative(Field::ClearanceRange, self.clearance_range_m)?;
        non_negative(Field::FollowTimeLimit, self.time_limit_factor)?;
        if self.time_limit_factor > MAX_TIME_LIMIT_FACTOR {
            return Err(Error::InvalidValue {
                field: Field::FollowTimeLimit,
                value: self.time_limit_factor.to_string(),
                reason: "must be at most 100 planned durations",
            });
        }
        if let Some(r) = &self.replan {
            r.validate()?;
        }
        Ok(())
    }
}

/// Checks a steady wind and current: speeds finite, ≥ 0 and below what the sea knows,
/// directions finite (every run of the model, open or closed loop, takes its environment
/// through here).
pub(crate) fn check_environment(env: &Environment) -> Result<()> {
    non_negative(Field::Wind, env.wind.speed_m_s)?;
    finite(Field::Wind, env.wind.direction_from_rad)?;
    non_negative(Field::Current, env.current.speed_m_s)?;
    finite(Field::Current, env.current.direction_rad)?;
    // Above any wind or current at sea (gusts of about 113 m/s and tidal races of about
    // 8 m/s are the strongest measured), and far from where the model's forces (∝ speed²)
    // overflow: a 1e300 m/s wind made the run's poses NaN instead of an error naming it.
    for (field, speed, max, reason) in [
        (
            Field::Wind,
            env.wind.speed_m_s,
            MAX_WIND_M_S,
            "must be at most 150 m/s",
        ),
        (
            Field::Current,
            env.current.speed_m_s,
            MAX_CURRENT_M_S,
            "must be at most 20 m/s",
        ),
    ] {
        if speed > max {
            return Err(Error::InvalidValue {
                field,
                value: speed.to_string(),
                reason,
            });
        }
    }
    Ok(())
}

/// Checks an integration step: from 0.0001 s (a smaller one would take hours of wall time
/// per simulated minute) to 1 s.
pub(crate) fn check_step(dt_s: f64) -> Result<()> {
    non_negative(Field::FollowStep, dt_s)?;
    if !(MIN_DT_S..=1.0).contains(&dt_s) {
        return Err(Error::InvalidValue {
            field: Field::FollowStep,
            value: dt_s.to_string(),
            reason: "must be from 0.0001 to 1 s",
        });
    }
    Ok(())
}
