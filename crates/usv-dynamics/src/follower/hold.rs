//! What the followers share off the sailed legs: holding a position while the heading
//! follows the schedule (pivots, speed-0 legs) or stays put (the end of the path), and
//! the model-tuned heading loop it steers with.
//!
//! The hold is a PID on the position error in BODY axes, its forces bounded at a quarter of
//! the total thrust (sway at what the thrusters give in pure sway); the heading follows a
//! reference model through the heading autopilot, and the allocation produces surge, sway
//! and yaw, so that the azimuths turn the vessel with differential thrust. The integral
//! learns the force that wind and current need; at the end of the path, once that force is
//! more than the hull can push sideways, the bow turns into it (weathervaning, as a
//! vessel without a bow thruster keeps station) and the surge holds the position.

use crate::control::allocation::{Allocated, Allocation, Dofs};
use crate::control::heading::{HeadingAutopilot, HeadingReference};
use crate::control::speed::SpeedController;
use crate::follower::{FollowError, FollowerMode, FollowerSignals};
use crate::frames::wrap_angle;
use crate::guidance::path::{LegKind, Projection, ReferencePath};
use crate::model::{Model, State};

/// How far along the path, behind and ahead of its last closest point, a step looks for
/// the vessel's closest point (m): it moves a few centimetres a step, and a short window
/// keeps a path that passes near itself from capturing the vessel from its other pass (and
/// the projection cheap).
pub(crate) const PROJECTION_WINDOW_M: f64 = 10.0;

/// The steady turn rate the model reaches (rad/s): lattice paths ask at most this.
const MAX_REFERENCE_RATE_RAD_S: f64 = 0.08;

/// The thrust allocation for a follower of `model` on `path` stepped every `dt_s`: refuses
/// a step that is not > 0, and thrusters that cannot turn on the spot when the path pivots.
pub(crate) fn allocation_for(
    model: &Model,
    path: &ReferencePath,
    dt_s: f64,
) -> Result<Allocation, FollowError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(FollowError::InvalidSetting {
            field: "dt_s",
            value: dt_s,
            reason: "must be > 0",
        });
    }
    let allocation = Allocation::new(&model.vessel().thrusters)?;
    if path.legs().iter().any(|l| l.kind == LegKind::Pivot) {
        allocation.require_turn_on_the_spot()?;
    }
    Ok(allocation)
}

/// The heading reference model at natural frequency `frequency_rad_s`, starting at the vessel's heading and yaw rate.
pub(crate) fn heading_reference(frequency_rad_s: f64, state: &State) -> HeadingReference {
    HeadingReference {
        natural_frequency_rad_s: frequency_rad_s,
        damping_ratio: 1.0,
        max_rate_rad_s: MAX_REFERENCE_RATE_RAD_S,
        max_acceleration_rad_s2: 0.02,
        heading_rad: state.eta[5],
        rate_rad_s: state.nu[5],
        acceleration_rad_s2: 0.0,
    }
}

/// The heading autopilot tuned on `model`'s yaw dynamics at `bandwidth_rad_s`.
pub(crate) fn heading_autopilot(model: &Model, bandwidth_rad_s: f64) -> HeadingAutopilot {
    let m = model.mass_matrix();
    let damping = model.damping();
    // the quadratic yaw damping is left to the feedback: the gains are scheduled on the
    // identified yaw response, which holds what a steady turn needs
    HeadingAutopilot::tuned(m[(5, 5)], damping.linear[(5, 5)], 0.0, bandwidth_rad_s, 1.0)
}

/// The surge speed controller tuned on `model` at `bandwidth_rad_s`, its integral holding
/// up to half the total thrust.
pub(crate) fn speed_controller(model: &Model, bandwidth_rad_s: f64) -> SpeedController {
    let m = model.mass_matrix();
    let damping = model.damping();
    let loa = model.vessel().hull.length_overall_m;
    let air = -model.vessel().wind.force_relative(1.0, 0.0, loa)[0];
    SpeedController::tuned(
        m[(0, 0)],
        damping.linear[(0, 0)],
        damping.quadratic[0],
        air,
        bandwidth_rad_s,
        0.5 * model.max_total_thrust_n(),
    )
}

/// The deceleration a follower counts on when it approaches a stop (m/s²): a quarter of
/// what full astern on every thruster gives the hull with its added mass, leaving the rest
/// to steering (which keeps priority in the allocation) and to the thrusters' rate limits.
pub(crate) fn braking_m_s2(model: &Model) -> f64 {
    0.25 * model.max_total_thrust_n() / model.mass_matrix()[(0, 0)]
}

/// What to hold: a position and a heading turning at a rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HoldTarget {
    /// Pivoting or holding.
    pub(crate) mode: FollowerMode,
    /// The position (north, east; m).
    pub(crate) position: (f64, f64),
    /// The heading to track (rad).
    pub(crate) heading_rad: f64,
    /// Its rate (rad/s).
    pub(crate) rate_rad_s: f64,
    /// The heading that ends the pivot, when the pivot's schedule ends it and where that
    /// schedule is now (s on the pivot's clock); `None` at the end of the path (held for
    /// ever) and while the vessel still comes to rest at a pivot.
    until: Option<(f64, f64, f64)>,
}

impl HoldTarget {
    /// At the end of the path: its last pose.
    pub(crate) fn end(path: &ReferencePath) -> Self {
        let end = path.end();
        Self {
            mode: FollowerMode::Holding,
            position: (end.north_m, end.east_m),
            heading_rad: end.heading_rad,
            rate_rad_s: 0.0,
            until: None,
        }
    }

    /// On pivot leg `leg` at time `t_pivot` on the pivot's own clock (see [`PivotClock`]):
    /// follow the planned turn, never ahead of the pivot's end heading; `None` while the
    /// vessel still comes to rest there: hold the heading it arrived on.
    pub(crate) fn pivot(path: &ReferencePath, leg: usize, t_pivot: Option<f64>) -> Self {
        let leg = path.legs()[leg];
        let at = path.points()[leg.first];
        let last = path.points()[leg.last];
        let t = t_pivot.unwrap_or(at.t_s).max(at.t_s);
        let scheduled = if t < last.t_s {
            path.scheduled_heading(t)
        } else {
            last.heading_rad
        };
        let rate = if t_pivot.is_some() && t < last.t_s && last.t_s > at.t_s {
            wrap_angle(last.heading_rad - at.heading_rad) / (last.t_s - at.t_s)
        } else {
            0.0
        };
        Self {
            mode: FollowerMode::Pivoting,
            position: (at.north_m, at.east_m),
            heading_rad: scheduled,
            rate_rad_s: rate,
            until: t_pivot.map(|t| (last.heading_rad, last.t_s, t)),
        }
    }

    /// The hold for the follower's present mode and leg, or `None` while sailing.
    pub(crate) fn of(
        path: &ReferencePath,
        mode: FollowerMode,
        leg: usize,
        t_path: f64,
        clock: &mut PivotClock,
        state: &State,
    ) -> Option<Self> {
        if mode == FollowerMode::Holding {
            return Some(Self::end(path));
        }
        match path.legs()[leg].kind {
            LegKind::Sail => None,
            LegKind::Pivot => Some(Self::pivot(path, leg, clock.time(path, leg, t_path, state))),
        }
    }

    /// Whether the pivot is over: at its end heading within 1°, hardly turning, and its
    /// scheduled time has come. Never at the end of the path.
    pub(crate) fn done(&self, state: &State) -> bool {
        self.until.is_some_and(|(heading, t_end, t_now)| {
            wrap_angle(state.eta[5] - heading).abs() < 1f64.to_radians()
                && state.nu[5].abs() < 0.002
                && t_now >= t_end
        })
    }

    /// The signals of a hold step at projection `p` on leg `leg`.
    pub(crate) fn signals(
        &self,
        leg: usize,
        p: &Projection,
        state: &State,
        out: &Allocated,
        crab_angle_rad: f64,
    ) -> FollowerSignals {
        FollowerSignals {
            mode: self.mode,
            leg,
            s_m: p.s_m,
            cross_track_m: p.cross_track_m,
            along_track_m: 0.0,
            heading_error_rad: wrap_angle(state.eta[5] - self.heading_rad),
            guidance_error_rad: 0.0,
            desired_heading_rad: self.heading_rad,
            desired_speed_m_s: 0.0,
            speed_m_s: state.speed_m_s(),
            crab_angle_rad,
            saturated: out.saturated,
        }
    }
}

/// Below this speed over ground (m/s) a vessel is at rest at a pivot and starts its turn.
const AT_REST_M_S: f64 = 0.15;

/// The longest a pivot's turn waits for the vessel to come to rest (s past its planned
/// start): in a current the hold may never bring the speed over ground that low.
const MAX_PIVOT_WAIT_S: f64 = 30.0;

/// A pivot's own clock. Its planned turn starts once the vessel has come to rest at the
/// pivot, not at the planned time: a vessel that arrives late or still moving first stops,
/// then turns at the planned rate. Turning on schedule instead asks it to brake and to catch
/// up the turn at once, with more than differential thrust 2.7 m off the centre line gives:
/// the thrusters saturate and the hull slides off the pivot (21 m on one seaworthiness case).
/// The lag is made up on the next sailed leg, whose speed keeps the path's schedule.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PivotClock {
    /// The pivot leg whose turn has started, and how late it started (s).
    started: Option<(usize, f64)>,
}

impl PivotClock {
    /// The time on pivot leg `leg`'s clock at `t_path` on the path's, or `None` while the
    /// vessel still comes to rest there.
    fn time(
        &mut self,
        path: &ReferencePath,
        leg: usize,
        t_path: f64,
        state: &State,
    ) -> Option<f64> {
        match self.started {
            Some((started, delay_s)) if started == leg => Some(t_path - delay_s),
            _ => {
                let t_start = path.points()[path.legs()[leg].first].t_s;
                let delay_s = (t_path - t_start).max(0.0);
                let at_rest = state.speed_m_s() < AT_REST_M_S;
                (at_rest || delay_s > MAX_PIVOT_WAIT_S).then(|| {
                    self.started = Some((leg, delay_s));
                    t_path - delay_s
                })
            }
        }
    }
}

/// The integral's time constant in units of the PD's period, 1/ω: Fossen's rule of thumb
/// for a PID's integral, K_i = K_p ω / 10.
const INTEGRAL_PERIODS: f64 = 10.0;

/// The hold's integral learns only while the hull closes in on its point slower than
/// this (m/s).
const CLOSING_M_S: f64 = 0.1;

/// At the end of the path the bow turns into the force the integral has learnt once it
/// exceeds this fraction of the sway the hold may ask.
const WEATHERVANE_FRACTION: f64 = 0.5;

/// The position hold: a PID at a bandwidth on the surge and sway masses, and the
/// disturbance force it has learnt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PositionHold {
    /// Surge and sway mass with added mass (kg).
    mass_kg: [f64; 2],
    /// Σ f_max of the thrusters (N).
    max_thrust_n: f64,
    /// The largest sway force the hold asks (N): half of what the thrusters give in pure
    /// sway, the rest of their differential thrust left to the pivot's yaw moment. Asking
    /// more (a quarter of the total thrust, before) saturated the yaw on pivots of R/V
    /// Gunnerus, whose side force comes from two azimuths aft: the hull slid off the pivot
    /// by up to 23 m on the seaworthiness suite, 8 m at most with this limit.
    max_sway_n: f64,
    /// Bandwidth of the PD (rad/s).
    bandwidth_rad_s: f64,
    /// The integral of the position error in NED (north, east; m·s), bounded so that its
    /// force stays within the surge limit.
    integral_m_s: [f64; 2],
    /// The heading the bow has turned into at the end of the path, once it has (rad).
    weathervane_rad: Option<f64>,
}

impl PositionHold {
    /// The hold for `model` at `bandwidth_rad_s`.
    pub(crate) fn new(model: &Model, allocation: &Allocation, bandwidth_rad_s: f64) -> Self {
        let m = model.mass_matrix();
        Self {
            mass_kg: [m[(0, 0)], m[(1, 1)]],
            max_thrust_n: model.max_total_thrust_n(),
            max_sway_n: 0.5 * allocation.max_pure_force(1),
            bandwidth_rad_s,
            integral_m_s: [0.0; 2],
            weathervane_rad: None,
        }
    }

    /// A new path: its end is held anew; the learnt disturbance stays, as the wind and
    /// current do.
    pub(crate) fn restart(&mut self) {
        self.weathervane_rad = None;
    }

    /// Holds `target`'s position and tracks its heading through `reference` and
    /// `autopilot`, allocated on all three horizontal degrees of freedom.
    pub(crate) fn command(
        &mut self,
        target: &HoldTarget,
        reference: &mut HeadingReference,
        autopilot: &mut HeadingAutopilot,
        allocation: &Allocation,
        state: &State,
        dt_s: f64,
    ) -> Allocated {
        let (n, e, psi) = (state.eta[0], state.eta[1], state.eta[5]);
        let (s, c) = psi.sin_cos();
        let (dn, de) = (target.position.0 - n, target.position.1 - e);
        let w = self.bandwidth_rad_s;
        let limit = 0.25 * self.max_thrust_n;
        // the integral's force per m·s, on the heavier of the two masses (the bound holds
        // whichever way the hull points)
        let ki = self.mass_kg[0].max(self.mass_kg[1]) * w.powi(3) / INTEGRAL_PERIODS;
        let z_max = limit / ki;
        // learnt at the end of the path only (on a pivot the hull slides off its point
        // while it turns, and the wound-up integral threw it further on the next leg), and
        // only while the hull does not close in on its point: an approach is the PD's work,
        // and integrating it made the hull overshoot and weathervane in calm water
        let (vn, ve) = (
            state.nu[0] * c - state.nu[1] * s,
            state.nu[0] * s + state.nu[1] * c,
        );
        let distance_m = dn.hypot(de);
        let closing_m_s = if distance_m > 0.0 {
            (dn * vn + de * ve) / distance_m
        } else {
            0.0
        };
        let [zn, ze] = &mut self.integral_m_s;
        if target.mode == FollowerMode::Holding && closing_m_s < CLOSING_M_S {
            *zn += dn * dt_s;
            *ze += de * dt_s;
        }
        let norm = zn.hypot(*ze);
        if norm > z_max {
            (*zn, *ze) = (*zn * z_max / norm, *ze * z_max / norm);
        }
        let (zn, ze) = (*zn, *ze);
        // position error, velocity and integral in BODY axes
        let ex = dn * c + de * s;
        let ey = -dn * s + de * c;
        let zx = zn * c + ze * s;
        let zy = -zn * s + ze * c;
        let pid = |m: f64, err: f64, vel: f64, z: f64| {
            m * (w * w * err - 2.0 * w * vel + w.powi(3) / INTEGRAL_PERIODS * z)
        };
        let x = pid(self.mass_kg[0], ex, state.nu[0], zx).clamp(-limit, limit);
        let y = pid(self.mass_kg[1], ey, state.nu[1], zy).clamp(-self.max_sway_n, self.max_sway_n);
        // the force wind and current need, learnt by the integral: once it is beyond what
        // the hull pushes sideways and the hull drifts off, the end of the path is held
        // bow into it, and surge holds the position. The integral alone sets the bow: it
        // turns slowly, and it also learns the error across the bow that sway no longer
        // corrects. Steering by the PD's share too, or by the stern when nearer, made the
        // bow chase the error round the point and the hull go astern under rudder (a
        // limit cycle of 100 m).
        if target.mode == FollowerMode::Holding
            && (self.weathervane_rad.is_some()
                || (closing_m_s < 0.0
                    && ki * zn.hypot(ze) > WEATHERVANE_FRACTION * self.max_sway_n))
        {
            self.weathervane_rad = Some(ze.atan2(zn));
        }
        let heading_rad = match (target.mode, self.weathervane_rad) {
            (FollowerMode::Holding, Some(into)) => into,
            _ => target.heading_rad,
        };
        reference.update(heading_rad, target.rate_rad_s, dt_s);
        let moment = autopilot.moment(psi, state.nu[5], reference, dt_s);
        if target.mode == FollowerMode::Holding && self.weathervane_rad.is_some() {
            // along the force the azimuths steer as a rudder does (sway left free): their
            // side force 15 m aft turns the hull, where differential thrust 2.7 m off the
            // centre line could not hold it against the wind
            return allocation.allocate([x, 0.0, moment], Dofs::SurgeYaw, state);
        }
        allocation.allocate([x, y, moment], Dofs::SurgeSwayYaw, state)
    }
}

/// The leg after `leg`, or `None` after the last; and the mode it starts in.
pub(crate) fn next_leg(path: &ReferencePath, leg: usize) -> Option<(usize, FollowerMode)> {
    (leg + 1 < path.legs().len()).then(|| (leg + 1, mode_of(path, leg + 1)))
}

/// The mode that leg `leg` of `path` is followed in.
pub(crate) fn mode_of(path: &ReferencePath, leg: usize) -> FollowerMode {
    match path.legs()[leg].kind {
        LegKind::Sail => FollowerMode::Sailing,
        LegKind::Pivot => FollowerMode::Pivoting,
    }
}
