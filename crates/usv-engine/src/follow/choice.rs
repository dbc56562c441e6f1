//! What both faces take from a user to set up a run: a follower by name, and wind and
//! current as compass directions in degrees.

use usv_dynamics::environment::{Current, Environment, Wind};
use usv_dynamics::follower::{FollowerConfig, LosConfig, TrolleyConfig};
use usv_dynamics::guidance::los::DriftCompensation;
use usv_dynamics::vessel::Vessel;

use crate::error::{Error, Field, Result};

/// The weight κ of the integral under ILOS (`ilos`).
pub const ILOS_GAIN: f64 = 0.5;

/// The gain γ_c (1/s²) of the current estimated in NED (`alos-current`).
pub const CURRENT_GAIN: f64 = 1e-3;

/// A follower by the name the faces take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum FollowerChoice {
    /// `alos`: line of sight with the adaptive crab-angle estimate (the default).
    #[default]
    Alos,
    /// `ilos`: line of sight with an integral of the cross-track error ([`ILOS_GAIN`]).
    Ilos,
    /// `alos-current`: line of sight with the drift learnt as a current in NED
    /// ([`CURRENT_GAIN`]), kept through turns.
    AlosCurrent,
    /// `trolley-pid`: the thesis' trolley steering and PID, scaled to the vessel's hull.
    TrolleyPid,
    /// `trolley-pid-thesis`: the same with the thesis' own gains (its 4.5 m model boat).
    TrolleyPidThesis,
}

impl FollowerChoice {
    /// Every choice, the default first.
    pub const ALL: [Self; 5] = [
        Self::Alos,
        Self::Ilos,
        Self::AlosCurrent,
        Self::TrolleyPid,
        Self::TrolleyPidThesis,
    ];

    /// The names, as one string for messages.
    pub const NAMES: &'static str = "alos, ilos, alos-current, trolley-pid, trolley-pid-thesis";

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Alos => "alos",
            Self::Ilos => "ilos",
            Self::AlosCurrent => "alos-current",
            Self::TrolleyPid => "trolley-pid",
            Self::TrolleyPidThesis => "trolley-pid-thesis",
        }
    }

    /// The choice a name means (case-insensitive; `_` for `-` too), else
    /// [`Error::InvalidValue`] on [`Field::Follower`].
    ///
    /// ```
    /// use usv_engine::follow::FollowerChoice;
    /// assert_eq!(FollowerChoice::from_name("trolley_pid").unwrap(), FollowerChoice::TrolleyPid);
    /// assert!(FollowerChoice::from_name("pid").is_err());
    /// ```
    pub fn from_name(name: &str) -> Result<Self> {
        let wanted = name.trim().to_ascii_lowercase().replace('_', "-");
        Self::ALL
            .into_iter()
            .find(|c| c.name() == wanted)
            .ok_or_else(|| Error::InvalidValue {
                field: Field::Follower,
                value: name.to_string(),
                reason: "must be one of alos, ilos, alos-current, trolley-pid, trolley-pid-thesis",
            })
    }

    /// The follower's settings for `vessel` (the trolley's scale is its hull length).
    pub fn config(self, vessel: &Vessel) -> FollowerConfig {
        match self {
            Self::Alos => FollowerConfig::Los(LosConfig::default()),
            Self::Ilos => FollowerConfig::Los(LosConfig {
                drift: DriftCompensation::Integral { gain: ILOS_GAIN },
                ..LosConfig::default()
            }),
            Self::AlosCurrent => FollowerConfig::Los(LosConfig {
                drift: DriftCompensation::Current { gain: CURRENT_GAIN },
                ..LosConfig::default()
            }),
            Self::TrolleyPid => {
                FollowerConfig::TrolleyPid(TrolleyConfig::scaled(vessel.hull.length_overall_m))
            }
            Self::TrolleyPidThesis => FollowerConfig::TrolleyPid(TrolleyConfig::thesis()),
        }
    }
}

/// A wind of `speed_m_s` blowing *from* `from_deg`, a compass direction in degrees
/// (clockwise from the map's north, its y axis). Checked with the run's options
/// ([`super::FollowOptions::validate`]).
///
/// ```
/// let w = usv_engine::follow::wind_from_compass(10.0, 90.0);
/// assert!((w.direction_from_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn wind_from_compass(speed_m_s: f64, from_deg: f64) -> Wind {
    Wind {
        speed_m_s,
        direction_from_rad: from_deg.to_radians(),
    }
}

/// A current of `speed_m_s` flowing *towards* `towards_deg`, a compass direction in
/// degrees (clockwise from the map's north).
pub fn current_from_compass(speed_m_s: f64, towards_deg: f64) -> Current {
    Current {
        speed_m_s,
        direction_rad: towards_deg.to_radians(),
    }
}

/// Wind and current from `(speed_m_s, compass_deg)` pairs: the wind's direction is where it
/// comes from, the current's where it flows; `None` is none.
pub fn environment_from_compass(
    wind: Option<(f64, f64)>,
    current: Option<(f64, f64)>,
) -> Environment {
    let mut e = Environment::CALM;
    if let Some((speed, from)) = wind {
        e.wind = wind_from_compass(speed, from);
    }
    if let Some((speed, towards)) = current {
        e.current = current_from_compass(speed, towards);
    }
    e
}
