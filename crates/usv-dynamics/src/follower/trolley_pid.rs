//! The thesis' follower (its §4.1–4.2): trolley steering into a filtered PID that commands
//! the azimuth angle of the thrusters.
//!
//! While sailing a leg, each step:
//! 1. the trolley's handle finds its target on the path and gives the steering error β
//!    (positive: the target is to starboard; see [`crate::guidance::trolley`]);
//! 2. β is filtered by 1/(0.05 s² + 0.35 s + 1), fed to a PID (K_p 2.5, K_i 1.5, K_d 8.5,
//!    integrator ±π/4, output ±π/2), and its output filtered by 1/(0.005 s² + 0.35 s + 1):
//!    the azimuth angle δ, commanded to every thruster as α = −δ, since a positive azimuth
//!    pushes the stern to starboard and so turns the bow to port, away from a target to
//!    starboard;
//! 3. the thrust: the thesis sailed at a constant ~3 kn; here a speed controller (the same
//!    as [`LosFollower`](super::LosFollower)'s) follows the path's planned speed and
//!    schedule, u_ref = v(s) + k_s (s_sched(t) − s), bounded, and its surge force X is
//!    shared by the thrusters through their present azimuth, f = X/(n cos α), with cos α not
//!    taken below 0.5, and never below the thrust that holds the planned speed in calm
//!    water (the azimuths steer only with thrust; reverse thrust would turn the steering
//!    round). So the vessel slows down, when ahead of its schedule, by its drag only.
//!
//! Pivots (speed-0 legs) and the end of the path are held as by `LosFollower` (the shared
//! position hold with differential thrust).
//!
//! Two settings: [`TrolleyConfig::thesis`], the thesis' numbers exactly (a 4.5–5.0 m
//! handle), and [`TrolleyConfig::scaled`], the default, the handle scaled with the hull (see
//! its doc for why and what it measures).

use std::sync::Arc;

use crate::control::allocation::Allocation;
use crate::control::filter::SecondOrderLowPass;
use crate::control::heading::{HeadingAutopilot, HeadingReference};
use crate::control::pid::Pid;
use crate::control::speed::SpeedController;
use crate::follower::hold::{self, HoldTarget, PROJECTION_WINDOW_M, PivotClock, PositionHold};
use crate::follower::schedule::{Schedule, speed_along};
use crate::follower::{FollowError, Follower, FollowerMode, FollowerSignals};
use crate::frames::wrap_angle;
use crate::guidance::path::ReferencePath;
use crate::guidance::trolley::TrolleySteering;
use crate::model::{Command, Model, State};
use crate::thruster::ThrusterState;
use crate::vessel::Vessel;

/// The azimuth's cosine is not taken below this when the surge force is turned into
/// thrust: at larger angles the thrust would grow without bound, and with it the yaw moment.
const MIN_THRUST_COSINE: f64 = 0.5;

/// The gain of [`TrolleyConfig::scaled`]'s PID over the time-scaled thesis one.
const LOOP_GAIN: f64 = 2.0;

/// A second-order low-pass 1/(a s² + b s + 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    /// a (s²).
    pub a_s2: f64,
    /// b (s).
    pub b_s: f64,
}

/// Settings of [`TrolleyPidFollower`]: [`TrolleyConfig::thesis`] or
/// [`TrolleyConfig::scaled`] (the default, for R/V Gunnerus' 31.25 m hull).
///
/// ```
/// use usv_dynamics::follower::TrolleyConfig;
/// let thesis = TrolleyConfig::thesis();
/// assert_eq!((thesis.handle_min_m, thesis.handle_max_m), (4.5, 5.0));
/// let scaled = TrolleyConfig::scaled(31.25);
/// assert!(scaled.handle_min_m > 30.0);
/// // the same structure: filters and clamps as the thesis', the PID retuned
/// assert_eq!(scaled.error_filter, thesis.error_filter);
/// assert_eq!(scaled.integral_limit_rad, thesis.integral_limit_rad);
/// assert!(scaled.kd > thesis.kd);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TrolleyConfig {
    /// Shortest handle d_min (m).
    pub handle_min_m: f64,
    /// Longest handle d_max (m).
    pub handle_max_m: f64,
    /// How far along the path beyond its last target the handle searches (m).
    pub search_ahead_m: f64,
    /// The filter on the steering error β.
    pub error_filter: LowPass,
    /// K_p (rad of azimuth per rad of β).
    pub kp: f64,
    /// K_i (1/s).
    pub ki: f64,
    /// K_d (s).
    pub kd: f64,
    /// |K_i ∫β| ≤ this (rad).
    pub integral_limit_rad: f64,
    /// |PID output| ≤ this (rad).
    pub output_limit_rad: f64,
    /// The filter on the PID's output.
    pub output_filter: LowPass,
    /// Bandwidth of the speed controller (rad/s).
    pub speed_bandwidth_rad_s: f64,
    /// Gain from the schedule's lead to the speed asked (1/s).
    pub schedule_gain_1_s: f64,
    /// Largest correction of the planned speed for the schedule (m/s).
    pub max_schedule_correction_m_s: f64,
    /// Bandwidth of the position hold on pivots and at the end (rad/s).
    pub hold_bandwidth_rad_s: f64,
    /// Bandwidth of the heading autopilot on pivots (rad/s).
    pub heading_bandwidth_rad_s: f64,
    /// Natural frequency of the heading reference model on pivots (rad/s).
    pub reference_frequency_rad_s: f64,
}

impl TrolleyConfig {
    /// The thesis' follower exactly: a 4.5–5.0 m handle, the filters
    /// 1/(0.05 s² + 0.35 s + 1) on β and 1/(0.005 s² + 0.35 s + 1) on the output, the PID
    /// K_p 2.5, K_i 1.5, K_d 8.5, integrator ±π/4, output ±π/2. Speed, schedule and hold
    /// as `LosFollower`'s defaults (the thesis held a constant speed and had no pivots).
    ///
    /// On the 31 m, 418 t Gunnerus model, whose azimuths turn at 10°/s, this handle is a
    /// sixth of the hull: see [`TrolleyConfig::scaled`].
    pub fn thesis() -> Self {
        let los = super::LosConfig::default();
        Self {
            handle_min_m: 4.5,
            handle_max_m: 5.0,
            search_ahead_m: 50.0,
            error_filter: LowPass {
                a_s2: 0.05,
                b_s: 0.35,
            },
            kp: 2.5,
            ki: 1.5,
            kd: 8.5,
            integral_limit_rad: std::f64::consts::FRAC_PI_4,
            output_limit_rad: std::f64::consts::FRAC_PI_2,
            output_filter: LowPass {
                a_s2: 0.005,
                b_s: 0.35,
            },
            speed_bandwidth_rad_s: los.speed_bandwidth_rad_s,
            schedule_gain_1_s: los.schedule_gain_1_s,
            max_schedule_correction_m_s: los.max_schedule_correction_m_s,
            hold_bandwidth_rad_s: los.hold_bandwidth_rad_s,
            heading_bandwidth_rad_s: los.heading_bandwidth_rad_s,
            reference_frequency_rad_s: los.reference_frequency_rad_s,
        }
    }

    /// The thesis' follower for a hull `hull_length_m` long: the handle scaled with the
    /// hull, the PID's time scale with the handle, the filters and clamps kept.
    ///
    /// - Handle: d_min = one hull length (as `LosFollower`'s shortest look-ahead), d_max in
    ///   the thesis' proportion 5.0/4.5; σ = d_min / 4.5 m (6.9 for Gunnerus).
    /// - PID: the thesis' controller slowed down by σ, C(σs) (K_i/σ, K_d·σ), since the
    ///   guidance loop it closes, whose rate is U/d, is σ times slower; and twice its gain
    ///   (K_p 5.0, K_i 0.43, K_d 118 s for Gunnerus), for a vessel that answers the azimuth
    ///   slowly: at 3 kn, holding the 100 m circle (0.015 rad/s) takes 0.87 rad (50°) of
    ///   azimuth, and the model turns at most 0.057 rad/s, a fifth of the thesis' model. The integrator (±π/4) and output (±π/2) clamps and both filters
    ///   are the thesis'; the output filter shapes the command for the azimuths, whose
    ///   10°/s and 1 s lag do not scale with the handle.
    ///
    /// Measured on the tests of `tests/follow_thesis.rs` (Gunnerus at 1.54 m/s, a sinusoid
    /// of 20 m amplitude and 300 m wavelength, a circle of 100 m; max |cross-track| after
    /// the transient):
    ///
    /// | setting | sinusoid | circle |
    /// |---|---|---|
    /// | the thesis' (4.5–5 m handle) | lost (> 100 m) | lost (> 100 m) |
    /// | handle 1 L, the thesis' PID | 5.5 m | 22.5 m, a limit cycle |
    /// | handle 1 L, PID time-scaled by σ | 5.2 m | 0.4 m |
    /// | handle 1 L, time-scaled, gain × 2 (this) | 1.9 m | 1.2 m |
    /// | handle 0.6 L, time-scaled, gain × 2 | 1.6 m | diverges on the circle |
    /// | handle 0.75 / 1.2 L, time-scaled, gain × 2 | 1.8 / 1.8 m | 0.1 / 2.5 m |
    ///
    /// With the thesis' handle the loop oscillates (period ≈ 40 s, growing) with the
    /// azimuths swinging to ±90°, until the vessel is more than d_max = 5 m off the path:
    /// then the handle finds no point, β = 0, the PID holds its integral and the vessel
    /// turns away for good. The guidance rate U/d = 0.34 rad/s of a 4.5 m handle is far
    /// beyond what the hull answers; a hull-length handle brings it to 0.05 rad/s.
    pub fn scaled(hull_length_m: f64) -> Self {
        let thesis = Self::thesis();
        let handle_min_m = hull_length_m;
        let sigma = handle_min_m / thesis.handle_min_m;
        Self {
            handle_min_m,
            handle_max_m: thesis.handle_max_m * sigma,
            search_ahead_m: 4.0 * hull_length_m,
            kp: LOOP_GAIN * thesis.kp,
            ki: LOOP_GAIN * thesis.ki / sigma,
            kd: LOOP_GAIN * thesis.kd * sigma,
            ..thesis
        }
    }

    fn validate(&self) -> Result<(), FollowError> {
        let invalid = |field, value, reason| {
            Err(FollowError::InvalidSetting {
                field,
                value,
                reason,
            })
        };
        for (field, value) in [
            ("handle_min_m", self.handle_min_m),
            ("handle_max_m", self.handle_max_m),
            ("search_ahead_m", self.search_ahead_m),
            ("error_filter.a_s2", self.error_filter.a_s2),
            ("error_filter.b_s", self.error_filter.b_s),
            ("output_filter.a_s2", self.output_filter.a_s2),
            ("output_filter.b_s", self.output_filter.b_s),
            ("output_limit_rad", self.output_limit_rad),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return invalid(field, value, "must be a finite number > 0");
            }
        }
        for (field, value) in [
            ("kp", self.kp),
            ("ki", self.ki),
            ("kd", self.kd),
            ("integral_limit_rad", self.integral_limit_rad),
            ("speed_bandwidth_rad_s", self.speed_bandwidth_rad_s),
            ("schedule_gain_1_s", self.schedule_gain_1_s),
            (
                "max_schedule_correction_m_s",
                self.max_schedule_correction_m_s,
            ),
            ("hold_bandwidth_rad_s", self.hold_bandwidth_rad_s),
            ("heading_bandwidth_rad_s", self.heading_bandwidth_rad_s),
            ("reference_frequency_rad_s", self.reference_frequency_rad_s),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return invalid(field, value, "must be a finite number ≥ 0");
            }
        }
        if self.handle_max_m < self.handle_min_m {
            return invalid("handle_max_m", self.handle_max_m, "must be ≥ handle_min_m");
        }
        Ok(())
    }
}

impl Default for TrolleyConfig {
    /// [`TrolleyConfig::scaled`] for R/V Gunnerus' hull (31.25 m).
    fn default() -> Self {
        Self::scaled(Vessel::gunnerus().hull.length_overall_m)
    }
}

/// Trolley steering with a filtered PID on the azimuth (see the module doc).
pub struct TrolleyPidFollower {
    path: Arc<ReferencePath>,
    /// When the path's schedule started (s).
    t0_s: f64,
    dt_s: f64,
    leg: usize,
    /// The segment of the last projection.
    hint: usize,
    steering: TrolleySteering,
    /// No step of this leg has been sailed yet: the error filter starts at the first β.
    fresh_leg: bool,
    error_filter: SecondOrderLowPass,
    pid: Pid,
    output_filter: SecondOrderLowPass,
    speed: SpeedController,
    /// The largest thrust of each thruster (N).
    max_thrust_n: Vec<f64>,
    reference: HeadingReference,
    autopilot: HeadingAutopilot,
    allocation: Allocation,
    position_hold: PositionHold,
    /// Keeps the plan's schedule while sailing.
    schedule: Schedule,
    /// When the present pivot's turn started.
    pivot_clock: PivotClock,
    config: TrolleyConfig,
    signals: FollowerSignals,
}

impl TrolleyPidFollower {
    /// A follower for `model`, stepped every `dt_s`, on `path` from time 0.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use usv_dynamics::follower::{Follower, TrolleyConfig, TrolleyPidFollower};
    /// use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
    /// use usv_dynamics::{Model, State, Vessel};
    /// let model = Model::new(Vessel::gunnerus()).unwrap();
    /// let p = |i: usize| PathPoint { north_m: i as f64, speed_m_s: 1.5, t_s: i as f64 / 1.5, ..PathPoint::default() };
    /// let path = Arc::new(ReferencePath::new((0..200).map(p).collect(), 2.0).unwrap());
    /// let state = State::default();
    /// let mut f = TrolleyPidFollower::new(&model, path, &TrolleyConfig::default(), 0.01, &state).unwrap();
    /// let cmd = f.command(0.0, &state);
    /// assert!(cmd.thrusters[0].thrust_n > 0.0 && f.signals().guidance_error_rad == 0.0);
    /// ```
    pub fn new(
        model: &Model,
        path: Arc<ReferencePath>,
        config: &TrolleyConfig,
        dt_s: f64,
        state: &State,
    ) -> Result<Self, FollowError> {
        config.validate()?;
        let allocation = hold::allocation_for(model, &path, dt_s)?;
        let position_hold = PositionHold::new(model, &allocation, config.hold_bandwidth_rad_s);
        // validated above: the filters exist
        let filter = |f: LowPass, field| {
            SecondOrderLowPass::new(f.a_s2, f.b_s, dt_s).ok_or(FollowError::InvalidSetting {
                field,
                value: f.a_s2,
                reason: "not a stable filter",
            })
        };
        let mut follower = Self {
            t0_s: 0.0,
            dt_s,
            leg: 0,
            hint: 0,
            steering: TrolleySteering::new(
                config.handle_min_m,
                config.handle_max_m,
                config.search_ahead_m,
            ),
            fresh_leg: true,
            error_filter: filter(config.error_filter, "error_filter")?,
            pid: Pid::new(
                config.kp,
                config.ki,
                config.kd,
                config.integral_limit_rad,
                config.output_limit_rad,
            ),
            output_filter: filter(config.output_filter, "output_filter")?,
            speed: hold::speed_controller(model, config.speed_bandwidth_rad_s),
            max_thrust_n: model
                .vessel()
                .thrusters
                .iter()
                .map(|t| t.max_thrust_n)
                .collect(),
            reference: hold::heading_reference(config.reference_frequency_rad_s, state),
            autopilot: hold::heading_autopilot(model, config.heading_bandwidth_rad_s),
            allocation,
            position_hold,
            schedule: Schedule::new(
                model,
                config.schedule_gain_1_s,
                config.max_schedule_correction_m_s,
            ),
            pivot_clock: PivotClock::default(),
            config: config.clone(),
            signals: FollowerSignals::default(),
            path,
        };
        follower.restart(0.0, state);
        Ok(follower)
    }

    /// Starts the path's schedule at `t_s` from its first leg; the handle's walk starts at
    /// the vessel's closest point of that leg (it may start anywhere along it).
    fn restart(&mut self, t_s: f64, state: &State) {
        self.t0_s = t_s;
        self.leg = 0;
        self.pivot_clock = PivotClock::default();
        self.position_hold.restart();
        let first = self.path.legs()[0];
        let p = self
            .path
            .project(0, state.eta[0], state.eta[1], first.first, f64::INFINITY);
        self.start_leg(0, p.segment, state);
        self.signals.mode = hold::mode_of(&self.path, 0);
    }

    /// Enters leg `leg` with the handle's walk and the projection starting at sample
    /// `from`: the steering restarts (a pivot has used the azimuths otherwise), the PID and
    /// the output filter from rest, the error filter from the leg's first β.
    fn start_leg(&mut self, leg: usize, from: usize, state: &State) {
        self.leg = leg;
        self.hint = from;
        self.steering.reset(from);
        self.fresh_leg = true;
        self.pid.reset();
        self.output_filter.reset(0.0);
        self.reference.reset(state.eta[5], state.nu[5]);
        self.autopilot.integral = 0.0;
    }

    fn sail(&mut self, t_path: f64, state: &State) -> Command {
        // borrowed, not cloned: an `Arc` clone is two atomic operations a step
        let path = &*self.path;
        let leg = path.legs()[self.leg];
        let (n, e, psi) = (state.eta[0], state.eta[1], state.eta[5]);
        let p = path.project_near(self.leg, n, e, self.hint, PROJECTION_WINDOW_M);
        self.hint = p.segment;
        // steering: β → filter → PID → filter → azimuth
        let beta = self
            .steering
            .steer(path, self.leg, n, e, psi)
            .map_or(0.0, |t| t.beta_rad);
        if self.fresh_leg {
            // as if β had always been there: a filter starting from 0 would ramp, and the
            // PID's derivative would kick on that ramp
            self.error_filter.reset(beta);
            self.fresh_leg = false;
        }
        let pid_out = self.pid.update(self.error_filter.update(beta), self.dt_s);
        let delta = self.output_filter.update(pid_out);
        let along = speed_along(state, &p);
        let c = &self.config;
        let (u_ref, lead) = self.schedule.speed_reference(path, &leg, t_path, &p);
        let surge = self
            .speed
            .force(along, u_ref, p.acceleration_m_s2, self.dt_s);
        let count = self.max_thrust_n.len() as f64;
        let share = surge / count;
        // never less than the thrust that holds the planned speed: the azimuths steer only
        // with thrust, and a speed controller that brakes (ahead of the schedule, say after
        // a start from rest) would leave the vessel without steering; reverse thrust would
        // turn the steering round. Measured from rest on the sinusoid: with no floor the
        // vessel is lost (83 m), with half of it 26 m, with all of it 9.5 m, settling.
        let floor = self.speed.resistance_n(p.speed_m_s) / count;
        let mut command = Command::default();
        let mut saturated = pid_out.abs() >= c.output_limit_rad;
        for (i, &max) in self.max_thrust_n.iter().enumerate() {
            let cos = state.thrusters[i].angle_rad.cos().max(MIN_THRUST_COSINE);
            let thrust = share / cos;
            saturated |= thrust > max;
            command.thrusters[i] = ThrusterState {
                thrust_n: thrust.max(floor).min(max),
                angle_rad: -delta,
            };
        }
        self.signals = FollowerSignals {
            mode: FollowerMode::Sailing,
            leg: self.leg,
            s_m: p.s_m,
            cross_track_m: p.cross_track_m,
            along_track_m: lead,
            heading_error_rad: wrap_angle(psi - p.tangent_rad),
            guidance_error_rad: beta,
            desired_heading_rad: wrap_angle(psi + beta),
            desired_speed_m_s: u_ref,
            speed_m_s: along,
            crab_angle_rad: 0.0,
            saturated,
        };
        // the leg ends when the vessel is within half a metre of its end along the path
        if p.s_m >= path.s_at_point(leg.last) - 0.5 {
            self.next_leg(state);
        }
        command
    }

    /// Holds `target`'s position and tracks its heading (pivots, the end).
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
        self.signals = target.signals(self.leg, &p, state, &out, 0.0);
        out.command
    }

    fn next_leg(&mut self, state: &State) {
        match hold::next_leg(&self.path, self.leg) {
            Some((leg, mode)) => {
                let from = self.path.legs()[leg].first;
                self.start_leg(leg, from, state);
                self.signals.mode = mode;
            }
            None => self.signals.mode = FollowerMode::Holding,
        }
    }
}

impl Follower for TrolleyPidFollower {
    fn command(&mut self, t_s: f64, state: &State) -> Command {
        let t_path = t_s - self.t0_s;
        match HoldTarget::of(
            &self.path,
            self.signals.mode,
            self.leg,
            t_path,
            &mut self.pivot_clock,
            state,
        ) {
            None => self.sail(t_path, state),
            Some(target) => {
                let cmd = self.hold(&target, state);
                if target.done(state) {
                    self.next_leg(state);
                }
                cmd
            }
        }
    }

    fn signals(&self) -> &FollowerSignals {
        &self.signals
    }

    fn path(&self) -> &ReferencePath {
        &self.path
    }

    fn replace_path(&mut self, path: Arc<ReferencePath>, t_s: f64, state: &State) {
        self.path = path;
        self.restart(t_s, state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_bad_settings() {
        let model = Model::new(Vessel::gunnerus()).unwrap();
        let p = |i: usize| crate::guidance::path::PathPoint {
            north_m: i as f64,
            speed_m_s: 1.5,
            t_s: i as f64,
            ..Default::default()
        };
        let path = Arc::new(ReferencePath::new((0..10).map(p).collect(), 2.0).unwrap());
        let s = State::default();
        let build = |c: &TrolleyConfig| TrolleyPidFollower::new(&model, path.clone(), c, 0.01, &s);
        assert!(build(&TrolleyConfig::thesis()).is_ok());
        let c = TrolleyConfig {
            handle_max_m: 4.0,
            ..TrolleyConfig::thesis()
        };
        assert!(matches!(
            build(&c),
            Err(FollowError::InvalidSetting {
                field: "handle_max_m",
                ..
            })
        ));
        let c = TrolleyConfig {
            error_filter: LowPass {
                a_s2: 0.05,
                b_s: 0.0,
            },
            ..TrolleyConfig::default()
        };
        assert!(matches!(
            build(&c),
            Err(FollowError::InvalidSetting {
                field: "error_filter.b_s",
                ..
            })
        ));
        let c = TrolleyConfig {
            kd: f64::NAN,
            ..TrolleyConfig::default()
        };
        assert!(matches!(
            build(&c),
            Err(FollowError::InvalidSetting { field: "kd", .. })
        ));
    }

    /// A target to starboard must turn the bow to starboard: the azimuths go negative.
    #[test]
    fn steers_towards_the_target() {
        let model = Model::new(Vessel::gunnerus()).unwrap();
        // a path heading north-east from the vessel heading north: the path is to starboard
        let h = std::f64::consts::FRAC_PI_4;
        let p = |i: usize| crate::guidance::path::PathPoint {
            north_m: i as f64 * h.cos(),
            east_m: i as f64 * h.sin(),
            heading_rad: h,
            speed_m_s: 1.5,
            t_s: i as f64 / 1.5,
            ..Default::default()
        };
        let path = Arc::new(ReferencePath::new((0..200).map(p).collect(), 2.0).unwrap());
        let s = State::default();
        let mut f =
            TrolleyPidFollower::new(&model, path, &TrolleyConfig::thesis(), 0.01, &s).unwrap();
        let mut cmd = Command::default();
        for k in 0..100 {
            cmd = f.command(k as f64 * 0.01, &s);
        }
        assert!(f.signals().guidance_error_rad > 0.5, "{:?}", f.signals());
        assert!(cmd.thrusters[0].angle_rad < -0.1 && cmd.thrusters[1].angle_rad < -0.1);
    }
}
