//! Turning on the spot: the thrusters on either side of the centreline push in opposite
//! directions with equal thrust, which gives a yaw moment and (for a symmetric layout) no
//! net force. The lattice's speed-0 level turns at the steady yaw rate this reaches.

use serde::Serialize;

use super::{AnalysisConfig, Runner};
use crate::model::{Command, Model, State};
use crate::thruster::ThrusterState;

/// The steady turn on the spot of [`turn_on_the_spot`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurnOnTheSpot {
    /// The thrust of every off-centre thruster (N): ahead on the port side, astern on the
    /// starboard side. The largest that every one of them gives both ways, so that the
    /// two sides balance.
    pub thrust_n: f64,
    /// The steady yaw rate (rad/s); 0 when no thruster sits off the centreline or none can
    /// push astern.
    pub turn_rate_rad_s: f64,
    /// The steady speed of the reference point over ground (m/s): how much the vessel drifts
    /// while it turns (an unbalanced layout or the hull's asymmetry fore and aft).
    pub drift_speed_m_s: f64,
    /// Whether the run reached steady state within [`AnalysisConfig::max_run_s`].
    pub converged: bool,
}

/// Thrusters closer to the centreline than this (m) take no part: they would only push.
const CENTRELINE_M: f64 = 1e-6;

/// The steady turn on the spot of `model` in calm water: from rest at the hydrostatic
/// equilibrium, port thrusters ahead and starboard thrusters astern (a turn to starboard),
/// all at the same thrust, azimuths at 0, run to steady state.
///
/// ```no_run
/// use usv_dynamics::{analysis::{turn_on_the_spot, AnalysisConfig}, model::Model, vessel::Vessel};
/// let t = turn_on_the_spot(&Model::new(Vessel::gunnerus()).unwrap(), &AnalysisConfig::default());
/// assert!((t.turn_rate_rad_s - 0.0141).abs() < 5e-4);
/// ```
pub fn turn_on_the_spot(model: &Model, config: &AnalysisConfig) -> TurnOnTheSpot {
    let thrusters = &model.vessel().thrusters;
    let off_centre = || {
        thrusters
            .iter()
            .filter(|p| p.position_m[1].abs() > CENTRELINE_M)
    };
    let thrust_n = off_centre()
        .map(|p| p.max_thrust_n.min(-p.min_thrust_n))
        .reduce(f64::min)
        .unwrap_or(0.0)
        .max(0.0);
    if thrust_n == 0.0 {
        return TurnOnTheSpot {
            thrust_n,
            turn_rate_rad_s: 0.0,
            drift_speed_m_s: 0.0,
            converged: true,
        };
    }
    let mut command = Command::default();
    for (slot, p) in command.thrusters.iter_mut().zip(thrusters) {
        // y is to starboard: port (y < 0) ahead, starboard astern gives N > 0 (starboard).
        let sign = if p.position_m[1] < -CENTRELINE_M {
            1.0
        } else if p.position_m[1] > CENTRELINE_M {
            -1.0
        } else {
            0.0
        };
        *slot = ThrusterState {
            thrust_n: sign * thrust_n,
            angle_rad: 0.0,
        };
    }
    let runner = Runner::new(model, config);
    let start = State::at_rest(model.equilibrium());
    let (steady, converged) = runner.steady(start, &command, config.max_run_s);
    TurnOnTheSpot {
        thrust_n,
        turn_rate_rad_s: steady.nu[5].abs(),
        drift_speed_m_s: steady.speed_m_s(),
        converged,
    }
}
