//! The default follower: line-of-sight guidance with drift compensation (ALOS, or ILOS),
//! a heading autopilot with a reference model, a speed controller that keeps the plan's
//! schedule, and thrust allocation onto the vessel's azimuths.
//!
//! While sailing a leg, each step:
//! 1. projects the vessel onto the path (cross-track error y_e, the path's direction,
//!    curvature and planned speed there);
//! 2. LOS gives the desired heading; the path's turn rate U·κ a few seconds ahead (the
//!    azimuths' slew) is fed forward into the reference model, so that curves are steered
//!    without waiting for an error, and so is
//!    the drift angle a steady turn at that rate has (from the identified yaw response,
//!    [`crate::control::yaw_model`]): the hull's course leads its heading in a turn;
//! 3. the speed asked is the planned speed there plus a correction towards the schedule,
//!    u_ref = v(s) + k_s (s_sched(t) − s), bounded, so that the vessel arrives when planned;
//! 4. the autopilot's yaw moment and the speed controller's surge force are allocated with
//!    sway left free (the azimuths steer as a rudder does).
//!
//! On a pivot leg (speed 0) the vessel first comes to rest, then turns at the planned rate
//! (see `PivotClock`); there and at the end it holds its position with a PD on the
//! position error in BODY axes while the heading follows the schedule, and the allocation
//! produces surge, sway and yaw: the azimuths turn it with differential thrust.

use std::sync::Arc;

use crate::control::allocation::{Allocation, Dofs};
use crate::control::heading::{HeadingAutopilot, HeadingReference};
use crate::control::speed::SpeedController;
use crate::control::yaw_model::{SPEEDS_M_S, YawModel};
use crate::follower::hold::{self, HoldTarget, PROJECTION_WINDOW_M, PivotClock, PositionHold};
use crate::follower::schedule::{Schedule, speed_along};
use crate::follower::{FollowError, Follower, FollowerMode, FollowerSignals};
use crate::frames::wrap_angle;
use crate::guidance::los::{DriftCompensation, LineOfSight};
use crate::guidance::path::ReferencePath;
use crate::model::{Command, Model, State};

/// Where the crab angle (course minus heading) that the guidance steers off comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrabAngle {
    /// Measured from the velocity over ground (GNSS course and speed), β = atan2(v, u),
    /// low-pass filtered with this time constant (s): the guidance steers the course, and
    /// the drift law learns only what the measurement misses.
    Measured {
        /// The filter's time constant (s).
        filter_time_s: f64,
    },
    /// Only estimated by the drift law (ALOS' β̂ or ILOS' integral), from the cross-track
    /// error alone: Fossen's heading-only LOS.
    Estimated,
}

/// Settings of [`LosFollower`]; the defaults are tuned for R/V Gunnerus and scale with the
/// hull length where they are distances.
#[derive(Debug, Clone, PartialEq)]
pub struct LosConfig {
    /// ALOS (default, γ = 4e-4 1/(m·s)), ILOS, or the current estimated in NED
    /// ([`DriftCompensation::Current`], the `alos-current` follower, γ_c = 1e-3 1/s²).
    /// The NED estimate keeps what it learnt through a turn, but over the seaworthiness
    /// suite's calm cases it passed 42 of 60 against ALOS' 44 (worst cross-track 5.9 m
    /// against 2.9 m): it takes the error a turn leaves for a current and carries it onto
    /// the next leg. In 0.5 m/s current the two were alike (mean RMS 24.5 and 24.8 m),
    /// both dominated by the hull's drift while slow or on the spot.
    pub drift: DriftCompensation,
    /// The crab angle only estimated (default) or measured from the course over ground.
    /// Measured, it destabilises turns: a hull steered by a side force aft slides at up to
    /// 30° in a tight turn, and steering off that slide asks for more turn (the seaworthiness
    /// suite's mean cross-track RMS 20.5 m measured against 9.7 m estimated).
    pub crab: CrabAngle,
    /// Shortest look-ahead, in hull lengths (default 2: the outer loop well below the
    /// heading loop, which the azimuths' 10°/s slew limits).
    pub lookahead_hull_lengths: f64,
    /// Look-ahead time T_Δ (s; default 12): Δ = max(Δ_min, T_Δ U).
    pub lookahead_time_s: f64,
    /// How far ahead the path's turn rate is fed forward (s at the present speed; default
    /// 4): the lag of the azimuths' slew and the hull's yaw response. Over the
    /// seaworthiness suite's calm cases 0 s gave a mean cross-track RMS of 2.1 m on the
    /// crossing's map, 4 s 0.9 m; 6 s turned too early.
    pub feed_forward_preview_s: f64,
    /// Bandwidth of the heading autopilot (rad/s; default 0.4).
    pub heading_bandwidth_rad_s: f64,
    /// Natural frequency of the heading reference model (rad/s; default 0.4).
    pub reference_frequency_rad_s: f64,
    /// Bandwidth of the speed controller (rad/s; default 0.25; 0.15 left the vessel late into the stops before pivots).
    pub speed_bandwidth_rad_s: f64,
    /// Gain from the schedule's lead to the speed asked (1/s; default 0.05).
    pub schedule_gain_1_s: f64,
    /// Largest correction of the planned speed for the schedule (m/s; default 0.5).
    pub max_schedule_correction_m_s: f64,
    /// Bandwidth of the position hold on the spot (rad/s; default 0.08).
    pub hold_bandwidth_rad_s: f64,
}

impl Default for LosConfig {
    fn default() -> Self {
        Self {
            drift: DriftCompensation::Adaptive { gain: 4e-4 },
            crab: CrabAngle::Estimated,
            lookahead_hull_lengths: 2.0,
            lookahead_time_s: 12.0,
            feed_forward_preview_s: 4.0,
            heading_bandwidth_rad_s: 0.4,
            reference_frequency_rad_s: 0.4,
            speed_bandwidth_rad_s: 0.25,
            schedule_gain_1_s: 0.05,
            max_schedule_correction_m_s: 0.5,
            hold_bandwidth_rad_s: 0.08,
        }
    }
}

impl LosConfig {
    fn validate(&self) -> Result<(), FollowError> {
        let gain = self.drift.gain();
        let crab_filter = match self.crab {
            CrabAngle::Measured { filter_time_s } => filter_time_s,
            CrabAngle::Estimated => 0.0,
        };
        for (field, value) in [
            ("drift_gain", gain),
            ("crab_filter_time_s", crab_filter),
            ("lookahead_hull_lengths", self.lookahead_hull_lengths),
            ("lookahead_time_s", self.lookahead_time_s),
            ("feed_forward_preview_s", self.feed_forward_preview_s),
            ("heading_bandwidth_rad_s", self.heading_bandwidth_rad_s),
            ("reference_frequency_rad_s", self.reference_frequency_rad_s),
            ("speed_bandwidth_rad_s", self.speed_bandwidth_rad_s),
            ("schedule_gain_1_s", self.schedule_gain_1_s),
            (
                "max_schedule_correction_m_s",
                self.max_schedule_correction_m_s,
            ),
            ("hold_bandwidth_rad_s", self.hold_bandwidth_rad_s),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(FollowError::InvalidSetting {
                    field,
                    value,
                    reason: "must be a finite number ≥ 0",
                });
            }
        }
        if self.lookahead_hull_lengths <= 0.0 {
            return Err(FollowError::InvalidSetting {
                field: "lookahead_hull_lengths",
                value: self.lookahead_hull_lengths,
                reason: "must be > 0",
            });
        }
        Ok(())
    }
}

/// Line-of-sight path following (see the module doc).
pub struct LosFollower {
    path: Arc<ReferencePath>,
    /// When the path's schedule started (s).
    t0_s: f64,
    dt_s: f64,
    leg: usize,
    hint: usize,
    los: LineOfSight,
    /// The measured crab angle, filtered (rad).
    crab_rad: f64,
    reference: HeadingReference,
    autopilot: HeadingAutopilot,
    yaw: YawModel,
    speed: SpeedController,
    allocation: Allocation,
    config: LosConfig,
    /// The position hold on pivots and at the end.
    position_hold: PositionHold,
    /// Keeps the plan's schedule while sailing.
    schedule: Schedule,
    /// When the present pivot's turn started.
    pivot_clock: PivotClock,
    signals: FollowerSignals,
}

impl LosFollower {
    /// A follower for `model`, stepped every `dt_s`, on `path` from time 0.
    pub fn new(
        model: &Model,
        path: Arc<ReferencePath>,
        config: &LosConfig,
        dt_s: f64,
        state: &State,
    ) -> Result<Self, FollowError> {
        config.validate()?;
        let allocation = hold::allocation_for(model, &path, dt_s)?;
        let position_hold = PositionHold::new(model, &allocation, config.hold_bandwidth_rad_s);
        let loa = model.vessel().hull.length_overall_m;
        let mut follower = Self {
            t0_s: 0.0,
            dt_s,
            leg: 0,
            hint: 0,
            crab_rad: 0.0,
            los: LineOfSight::new(
                config.lookahead_hull_lengths * loa,
                config.lookahead_time_s,
                config.drift,
            ),
            reference: hold::heading_reference(config.reference_frequency_rad_s, state),
            autopilot: hold::heading_autopilot(model, config.heading_bandwidth_rad_s),
            speed: hold::speed_controller(model, config.speed_bandwidth_rad_s),
            yaw: YawModel::identify(model, &SPEEDS_M_S),
            allocation,
            config: config.clone(),
            position_hold,
            schedule: Schedule::new(
                model,
                config.schedule_gain_1_s,
                config.max_schedule_correction_m_s,
            ),
            pivot_clock: PivotClock::default(),
            signals: FollowerSignals::default(),
            path,
        };
        follower.restart(0.0, state);
        Ok(follower)
    }

    /// Starts the path's schedule at `t_s` from its first leg (the drift learnt so far is
    /// kept: the wind and current have not changed).
    fn restart(&mut self, t_s: f64, state: &State) {
        self.t0_s = t_s;
        self.leg = 0;
        self.pivot_clock = PivotClock::default();
        self.position_hold.restart();
        self.hint = 0;
        self.reference.reset(state.eta[5], state.nu[5]);
        self.autopilot.integral = 0.0;
        // the first projection searches the whole first leg: the vessel may start anywhere
        let first = self.path.legs()[0];
        let p = self
            .path
            .project(0, state.eta[0], state.eta[1], first.first, f64::INFINITY);
        self.hint = p.segment;
    }

    fn sail(&mut self, t_path: f64, state: &State) -> Command {
        // borrowed, not cloned: an `Arc` clone is two atomic operations a step
        let path = &*self.path;
        let leg = path.legs()[self.leg];
        let (n, e, psi, r) = (state.eta[0], state.eta[1], state.eta[5], state.nu[5]);
        let p = path.project_near(self.leg, n, e, self.hint, PROJECTION_WINDOW_M);
        self.hint = p.segment;
        let along = speed_along(state, &p);
        let c = &self.config;
        let (u_ref, lead) = self.schedule.speed_reference(path, &leg, t_path, &p);
        let a_ref = p.acceleration_m_s2;
        let u = along.max(0.0);
        if let CrabAngle::Measured { filter_time_s } = c.crab {
            let measured = if state.nu[0] > 0.3 {
                state.nu[1].atan2(state.nu[0])
            } else {
                0.0
            };
            let k = (self.dt_s / filter_time_s.max(self.dt_s)).min(1.0);
            self.crab_rad += k * (measured - self.crab_rad);
        }
        // LOS on the course: the heading is the course asked minus the crab angle
        // at low speed the measured crab angle is large and swings (the current may be as
        // fast as the vessel): fade it in between 1 and 2 m/s, bounded at 30°
        let crab = self.crab_rad.clamp(-0.5, 0.5) * (u - 1.0).clamp(0.0, 1.0);
        // the turn rate fed forward is the path's a few seconds ahead: the azimuths slew at
        // 10°/s, so a turn steered when the curve is reached is steered late
        let preview_m = u * c.feed_forward_preview_s;
        let r_ff = u * path.curvature_at(self.leg, p.s_m + preview_m);
        let response = self.yaw.at(u);
        // a hull turning at r_ff drifts sideways: its course leads its heading by the
        // steady turn's drift angle, so the heading asked lags the path by as much
        let drift = if u > 0.3 {
            (response.sway_per_yaw_rate_m * r_ff).atan2(u)
        } else {
            0.0
        };
        let (psi_d, los_angle) = self.los.desired_heading_and_angle(
            p.tangent_rad - crab - drift,
            p.cross_track_m,
            u,
            self.dt_s,
        );
        self.autopilot.retune(
            response.inertia_kg_m2,
            response.damping_n_m_s,
            self.config.heading_bandwidth_rad_s,
            1.0,
        );
        self.reference.update(psi_d, r_ff, self.dt_s);
        let moment = self.autopilot.moment(psi, r, &self.reference, self.dt_s);
        let surge = self.speed.force(along, u_ref, a_ref, self.dt_s);
        let out = self
            .allocation
            .allocate([surge, 0.0, moment], Dofs::SurgeYaw, state);
        self.signals = FollowerSignals {
            mode: FollowerMode::Sailing,
            leg: self.leg,
            s_m: p.s_m,
            cross_track_m: p.cross_track_m,
            along_track_m: lead,
            heading_error_rad: wrap_angle(psi - p.tangent_rad),
            guidance_error_rad: los_angle,
            desired_heading_rad: psi_d,
            desired_speed_m_s: u_ref,
            speed_m_s: along,
            crab_angle_rad: crab + self.los.crab_angle_rad(u),
            saturated: out.saturated,
        };
        // the leg ends when the vessel is within half a metre of its end along the path
        if p.s_m >= path.s_at_point(leg.last) - 0.5 {
            self.next_leg(state);
        }
        out.command
    }

    /// Holds `target`'s position and tracks its heading.
    fn hold(&mut self, target: &HoldTarget, state: &State) -> Command {
        let out = self.position_hold.command(
            target,
            &mut self.reference,
            &mut self.autopilot,
            &self.allocation,
            state,
            self.dt_s,
        );
        let (n, e) = (state.eta[0], state.eta[1]);
        let p = self
            .path
            .project_near(self.leg, n, e, self.hint, PROJECTION_WINDOW_M);
        let crab = self.los.crab_angle_rad(0.0);
        self.signals = target.signals(self.leg, &p, state, &out, crab);
        out.command
    }

    fn next_leg(&mut self, state: &State) {
        if let Some((leg, mode)) = hold::next_leg(&self.path, self.leg) {
            self.leg = leg;
            self.hint = self.path.legs()[self.leg].first;
            self.reference.reset(state.eta[5], state.nu[5]);
            self.signals.mode = mode;
        } else {
            self.signals.mode = FollowerMode::Holding;
        }
    }
}

impl Follower for LosFollower {
    fn command(&mut self, t_s: f64, state: &State) -> Command {
        let t_path = t_s - self.t0_s;
        let Some(target) = HoldTarget::of(
            &self.path,
            self.signals.mode,
            self.leg,
            t_path,
            &mut self.pivot_clock,
            state,
        ) else {
            return self.sail(t_path, state);
        };
        let cmd = self.hold(&target, state);
        if target.done(state) {
            self.next_leg(state);
        }
        cmd
    }

    fn signals(&self) -> &FollowerSignals {
        &self.signals
    }

    fn path(&self) -> &ReferencePath {
        &self.path
    }

    fn replace_path(&mut self, path: Arc<ReferencePath>, t_s: f64, state: &State) {
        self.path = path;
        self.signals.mode = hold::mode_of(&self.path, 0);
        self.restart(t_s, state);
    }
}
