//! Path followers by name, as the faces spell them (`usv follow --controller`, Python's
//! `controller=`).

use thiserror::Error;

use usv_dynamics::follower::{FollowerConfig, LosConfig, TrolleyConfig};
use usv_dynamics::guidance::los::DriftCompensation;

/// The follower names [`follower_by_name`] understands, the default first.
pub const FOLLOWER_NAMES: [&str; 4] = ["alos", "ilos", "trolley-pid", "trolley-pid-thesis"];

/// The gain κ of ILOS (the integral's weight) when chosen by name.
pub const ILOS_GAIN: f64 = 0.5;

/// A follower name that is not one of [`FOLLOWER_NAMES`].
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown follower {name:?} (expected one of: alos, ilos, trolley-pid, trolley-pid-thesis)")]
pub struct UnknownFollower {
    /// The name as given.
    pub name: String,
}

/// The follower called `name`, with its default settings:
///
/// - `alos`: line of sight with the adaptive crab-angle estimate (the default follower);
/// - `ilos`: line of sight with the integral of the cross-track error (κ = [`ILOS_GAIN`]);
/// - `trolley-pid`: the thesis' trolley steering and PID, scaled to `hull_length_m`;
/// - `trolley-pid-thesis`: the same with the thesis' own gains (a 4.5 m model boat).
///
/// Names are matched without regard to case, `_` standing for `-`.
///
/// ```
/// use usv_engine::follower_name::follower_by_name;
/// use usv_engine::dynamics::follower::FollowerConfig;
/// assert_eq!(follower_by_name("alos", 31.25).unwrap(), FollowerConfig::default());
/// assert!(matches!(follower_by_name("Trolley_PID", 31.25), Ok(FollowerConfig::TrolleyPid(_))));
/// assert!(follower_by_name("pure-pursuit", 31.25).is_err());
/// ```
pub fn follower_by_name(name: &str, hull_length_m: f64) -> Result<FollowerConfig, UnknownFollower> {
    let key = name.trim().to_ascii_lowercase().replace('_', "-");
    Ok(match key.as_str() {
        "alos" => FollowerConfig::Los(LosConfig::default()),
        "ilos" => FollowerConfig::Los(LosConfig {
            drift: DriftCompensation::Integral { gain: ILOS_GAIN },
            ..LosConfig::default()
        }),
        "trolley-pid" => FollowerConfig::TrolleyPid(TrolleyConfig::scaled(hull_length_m)),
        "trolley-pid-thesis" => FollowerConfig::TrolleyPid(TrolleyConfig::thesis()),
        _ => {
            return Err(UnknownFollower {
                name: name.to_string(),
            });
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_understood() {
        for name in FOLLOWER_NAMES {
            follower_by_name(name, 31.25).unwrap();
        }
        assert!(matches!(
            follower_by_name("ilos", 31.25),
            Ok(FollowerConfig::Los(LosConfig {
                drift: DriftCompensation::Integral { .. },
                ..
            }))
        ));
        let e = follower_by_name("los", 31.25).unwrap_err();
        assert!(e.to_string().contains("\"los\""), "{e}");
    }
}
