//! Path followers: guidance and control together, from the vessel's state and a path to
//! thruster commands, one control step at a time.
//!
//! - [`los`]: [`LosFollower`], line-of-sight guidance (ALOS, or ILOS) into a heading
//!   autopilot with a reference model, a speed controller that keeps the plan's schedule,
//!   and thrust allocation; turns on the spot with differential thrust. The default.
//! - [`trolley_pid`]: [`TrolleyPidFollower`], the thesis' follower: trolley steering into a
//!   filtered PID that commands the azimuth angle; the thrust from the same speed controller.
//!
//! Both hold pivots (speed-0 legs) and the end of the path the same way (a position hold
//! with differential thrust, in a module of their own).
//!
//! A follower is built for one model, one control step and one path, and can be given a
//! new path mid-run (replanning): the new path's schedule starts when it is given.

use std::sync::Arc;

use serde::Serialize;
use thiserror::Error;

use crate::control::allocation::AllocationError;
use crate::guidance::path::ReferencePath;
use crate::model::{Command, Model, State};

mod hold;
pub mod los;
mod schedule;
pub mod trolley_pid;

pub use los::{CrabAngle, LosConfig, LosFollower};
pub use trolley_pid::{LowPass, TrolleyConfig, TrolleyPidFollower};

/// What a follower is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FollowerMode {
    /// Sailing a leg of the path.
    #[default]
    Sailing,
    /// Turning on the spot.
    Pivoting,
    /// At the end of the path, holding position.
    Holding,
}

/// What a follower saw and asked in its last step (for logs and metrics).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FollowerSignals {
    /// Sailing, pivoting or holding.
    pub mode: FollowerMode,
    /// The leg of the path it follows.
    pub leg: usize,
    /// Arc length of the vessel's closest point on the path (m).
    pub s_m: f64,
    /// Signed distance from the path, positive to starboard (m).
    pub cross_track_m: f64,
    /// Where the schedule is minus where the vessel is, along the path (m; > 0: late).
    pub along_track_m: f64,
    /// Heading minus the path's direction (rad).
    pub heading_error_rad: f64,
    /// The guidance's error signal (rad): the line-of-sight angle atan(y_e/Δ), or the
    /// trolley's steering error β.
    pub guidance_error_rad: f64,
    /// The heading asked (rad, clockwise from north).
    pub desired_heading_rad: f64,
    /// The speed asked (m/s).
    pub desired_speed_m_s: f64,
    /// Speed over ground along the path (m/s).
    pub speed_m_s: f64,
    /// The drift the guidance compensates (rad): ALOS' β̂ or its ILOS equivalent.
    pub crab_angle_rad: f64,
    /// A thruster hit its limit in this step.
    pub saturated: bool,
}

/// A follower that cannot be built for this vessel or path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FollowError {
    /// The thrusters cannot produce what the follower needs.
    #[error(transparent)]
    Allocation(#[from] AllocationError),
    /// A setting out of range.
    #[error("follower setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Which setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
}

/// A path follower, stepped at a fixed control rate.
pub trait Follower: Send {
    /// The thruster command for the vessel in `state` at time `t_s` (s since the run
    /// started); called once per control step.
    fn command(&mut self, t_s: f64, state: &State) -> Command;

    /// What the last step saw and asked.
    fn signals(&self) -> &FollowerSignals;

    /// The path it follows.
    fn path(&self) -> &ReferencePath;

    /// Follows `path` from now on; its schedule starts at `t_s`.
    fn replace_path(&mut self, path: Arc<ReferencePath>, t_s: f64, state: &State);

    /// At the end of the path, holding position.
    fn is_holding(&self) -> bool {
        self.signals().mode == FollowerMode::Holding
    }
}

/// Which follower to build, with its settings.
#[derive(Debug, Clone, PartialEq)]
pub enum FollowerConfig {
    /// [`LosFollower`].
    Los(LosConfig),
    /// [`TrolleyPidFollower`].
    TrolleyPid(TrolleyConfig),
}

impl Default for FollowerConfig {
    fn default() -> Self {
        Self::Los(LosConfig::default())
    }
}

impl FollowerConfig {
    /// The follower for `model`, stepped every `dt_s`, starting on `path` at time 0.
    pub fn build(
        &self,
        model: &Model,
        path: Arc<ReferencePath>,
        dt_s: f64,
        state: &State,
    ) -> Result<Box<dyn Follower>, FollowError> {
        Ok(match self {
            Self::Los(c) => Box::new(LosFollower::new(model, path, c, dt_s, state)?),
            Self::TrolleyPid(c) => Box::new(TrolleyPidFollower::new(model, path, c, dt_s, state)?),
        })
    }
}
