//! Model analysis: the vessel's limits read off the simulated dynamic model, as the thesis
//! did, with the manoeuvring tests of the IMO standards (MSC.137(76), MSC/Circ.1053): top
//! speed, steady turning per speed, turning circle, 10°/10° zig-zag, acceleration and crash
//! stop. Every number comes from RK4 simulations of the full 6-DOF model.
//!
//! - **Top speed**: full thrust ahead from rest to steady state.
//! - **Steady turning**: a sweep of steady turns at full thrust with the azimuth stepped from
//!   0° to 90° (then, at 90°, the thrust lowered to 0), each run to steady state from the
//!   previous one. This traces the fastest sustained turn at each speed over ground v: at a
//!   given v, more thrust steered further gives more yaw moment, so full thrust is the
//!   limit. r_max(v) is read off this curve (the largest where it crosses v), the radius is
//!   v/r_max and κ_max(v) = r_max(v)/v. (Holding the straight-line thrust for v and steering
//!   to the largest angle instead would slow the vessel down, so the turn would not be at v.)
//! - **Turning circle** (35° azimuth from top speed): advance and transfer at 90° heading
//!   change, tactical diameter at 180°, measured from the steering order.
//! - **Zig-zag 10°/10°**: azimuth −10° (starboard turn); at 10° heading change reverse to
//!   +10°; the first overshoot is the heading beyond 10° when the yaw rate changes sign; then
//!   the same to port for the second overshoot.
//! - **Acceleration**: at rest with the thrusters already at full thrust (the largest u'),
//!   and from idle thrusters (time and distance to 90 % of top speed).
//! - **Crash stop**: full astern ordered at top speed (thrust rate limits apply); track reach
//!   until the vessel stops.
//! - **Curvature rate** for the lattice: from straight at v, step to the turn that realises
//!   r_max(v); dκ/ds ≤ max|ṙ|/v².
//!
//! The azimuth angle plays the role of the rudder angle in the IMO tests. The analysis runs
//! at dt = 0.05 s by default: the fastest mode of the Gunnerus models (the overdamped pitch,
//! λ ≈ −9.6 s⁻¹) then has |λ dt| ≈ 0.5, far inside RK4's stability region, and the
//! manoeuvring modes (time constants ≥ 1 s) are integrated to ~1e-7 per step; the tests
//! check that top speed and turn rates agree with dt = 0.01 s.

use serde::Serialize;

use crate::environment::{Environment, EnvironmentSchedule};
use crate::kinematic::{LatticeLimits, SpeedLimits};
use crate::model::{Command, Model, State};
use crate::simulate::rk4_step;
use crate::thruster::ThrusterState;
use crate::vessel::MAX_THRUSTERS;

mod on_the_spot;

pub use on_the_spot::{TurnOnTheSpot, turn_on_the_spot};

/// m/s per knot.
pub const M_S_PER_KNOT: f64 = 1852.0 / 3600.0;

/// Settings of [`analyse`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnalysisConfig {
    /// Integration step (s).
    pub dt_s: f64,
    /// Number of speeds in the turn table (0 to top speed, evenly spaced).
    pub speed_table_points: usize,
    /// Azimuth angle of the turning-circle test (rad); IMO uses the largest rudder angle,
    /// 35° for a conventional rudder.
    pub turning_circle_angle_rad: f64,
    /// Azimuth angle and heading change of the zig-zag test (rad).
    pub zigzag_angle_rad: f64,
    /// Longest simulated time of one run to steady state (s).
    pub max_run_s: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.05,
            speed_table_points: 11,
            turning_circle_angle_rad: 35f64.to_radians(),
            zigzag_angle_rad: 10f64.to_radians(),
            max_run_s: 4000.0,
        }
    }
}

/// One steady turn of the sweep: full thrust at an azimuth angle (then, at 90°, less thrust).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyTurn {
    pub azimuth_rad: f64,
    pub thrust_fraction: f64,
    pub speed_m_s: f64,
    pub turn_rate_rad_s: f64,
    /// Drift angle β = atan2(v, u) (rad).
    pub drift_angle_rad: f64,
    /// Whether the run reached steady state within the time limit.
    pub converged: bool,
}

/// One row of the turn table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurnRateRow {
    pub speed_m_s: f64,
    pub max_turn_rate_rad_s: f64,
    /// v / r_max; `None` where r_max = 0 or v = 0.
    pub turn_radius_m: Option<f64>,
    /// The steady turn that realises it (interpolated on the sweep).
    pub azimuth_rad: f64,
    pub thrust_fraction: f64,
    pub drift_angle_rad: f64,
    /// False where the row is interpolated across the jump between the straight run at top
    /// speed and the gentlest steady turn of the sweep: a course-unstable vessel has no
    /// open-loop steady turn there (holding one needs feedback steering).
    pub open_loop_steady: bool,
}

/// The turning-circle test at full thrust from top speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurningCircle {
    pub approach_speed_m_s: f64,
    pub azimuth_rad: f64,
    /// Distance along the original course when the heading has changed by 90° (m).
    pub advance_m: f64,
    /// Lateral distance at 90° (m).
    pub transfer_m: f64,
    /// Lateral distance when the heading has changed by 180° (m).
    pub tactical_diameter_m: f64,
    pub time_to_90_deg_s: f64,
    pub time_to_180_deg_s: f64,
    pub steady_speed_m_s: f64,
    pub steady_turn_rate_rad_s: f64,
    /// 2 U / r in the steady turn (m).
    pub steady_diameter_m: f64,
}

/// The zig-zag test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZigZag {
    pub approach_speed_m_s: f64,
    pub angle_rad: f64,
    /// Time from the first order to the first heading-change check (s).
    pub time_to_first_reversal_s: Option<f64>,
    pub first_overshoot_rad: Option<f64>,
    pub second_overshoot_rad: Option<f64>,
}

/// Acceleration from rest at full thrust ahead.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Acceleration {
    /// The largest u' (m/s²), at rest with the thrusters already at full thrust.
    pub max_accel_m_s2: f64,
    /// From rest with idle thrusters (actuator lag and rate limits included) to 90 % of top
    /// speed (s) and the distance run (m).
    pub time_to_90_percent_s: f64,
    pub distance_to_90_percent_m: f64,
}

/// The crash stop: full ahead at top speed, then full astern.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stopping {
    pub initial_speed_m_s: f64,
    /// Track reach along the original course until the vessel stops (u = 0) (m).
    pub stopping_distance_m: f64,
    pub lateral_deviation_m: f64,
    pub stopping_time_s: f64,
    /// The largest deceleration (m/s², positive).
    pub max_decel_m_s2: f64,
}

/// Straight-line (course) stability at top speed: the eigenvalues of ∂ν'/∂ν, the linearised
/// velocity dynamics with pose and thrusters frozen. A positive real part means that the
/// vessel, left alone on a straight course, starts to turn by itself (it needs a controller).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CourseStability {
    /// The largest real part of the eigenvalues (1/s).
    pub max_real_eigenvalue_1_s: f64,
    /// All eigenvalues as (real, imaginary) (1/s).
    pub eigenvalues_1_s: Vec<(f64, f64)>,
    pub stable: bool,
}

/// The results of [`analyse`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    pub vessel: String,
    pub config: AnalysisConfig,
    pub top_speed_m_s: f64,
    pub top_speed_kn: f64,
    pub turn_rate: Vec<TurnRateRow>,
    /// The largest r_max over the table (rad/s).
    pub max_turn_rate_rad_s: f64,
    pub steady_turns: Vec<SteadyTurn>,
    pub turning_circle: TurningCircle,
    pub zigzag: ZigZag,
    pub acceleration: Acceleration,
    pub stopping: Stopping,
    /// Turning on the spot with differential thrust ([`turn_on_the_spot`]).
    pub turn_on_the_spot: TurnOnTheSpot,
    pub course_stability: CourseStability,
    pub lattice_limits: LatticeLimits,
}

/// The eigenvalues of ∂ν'/∂ν at state `s` under command `cmd` (calm water).
pub fn course_stability(model: &Model, s: &State, cmd: &Command) -> CourseStability {
    let f0 = model.derivative(s, cmd, &Environment::CALM).nu;
    let mut jac = nalgebra::Matrix6::zeros();
    for j in 0..6 {
        let h = 1e-6 * (1.0 + s.nu[j].abs());
        let mut sp = *s;
        sp.nu[j] += h;
        let fp = model.derivative(&sp, cmd, &Environment::CALM).nu;
        jac.set_column(j, &((fp - f0) / h));
    }
    let ev = jac.complex_eigenvalues();
    let mut eigenvalues_1_s: Vec<(f64, f64)> = ev.iter().map(|c| (c.re, c.im)).collect();
    eigenvalues_1_s.sort_by(|a, b| b.0.total_cmp(&a.0));
    let max_re = eigenvalues_1_s.first().map_or(0.0, |e| e.0);
    CourseStability {
        max_real_eigenvalue_1_s: max_re,
        eigenvalues_1_s,
        stable: max_re < 0.0,
    }
}

/// A constant-command simulation helper (calm water).
struct Runner<'a> {
    model: &'a Model,
    env: EnvironmentSchedule,
    dt: f64,
}

impl<'a> Runner<'a> {
    fn new(model: &'a Model, config: &AnalysisConfig) -> Self {
        Self {
            model,
            env: EnvironmentSchedule::constant(Environment::CALM),
            dt: config.dt_s,
        }
    }

    fn step(&self, t: f64, s: &State, cmd: &Command) -> State {
        rk4_step(self.model, t, s, cmd, &self.env, self.dt)
    }

    /// Runs to steady state: speed and yaw rate change by less than the tolerances over the
    /// last 10 s. Returns the state and whether it converged.
    fn steady(&self, mut s: State, cmd: &Command, max_s: f64) -> (State, bool) {
        let per_s = (1.0 / self.dt).round() as usize;
        let mut history: Vec<(f64, f64, f64)> = Vec::new();
        let mut t = 0.0;
        let seconds = max_s.ceil() as usize;
        for k in 0..seconds {
            for _ in 0..per_s {
                s = self.step(t, &s, cmd);
                t += self.dt;
            }
            history.push((s.nu[0], s.nu[1], s.nu[5]));
            if k >= 20 {
                let (u0, v0, r0) = history[k - 10];
                let (u1, v1, r1) = history[k];
                if (u1 - u0).abs() < 1e-4 && (v1 - v0).abs() < 1e-4 && (r1 - r0).abs() < 1e-6 {
                    return (s, true);
                }
            }
        }
        (s, false)
    }
}

fn full_thrusters(model: &Model, fraction: f64, angle: f64) -> [ThrusterState; MAX_THRUSTERS] {
    let mut th = [ThrusterState::default(); MAX_THRUSTERS];
    for (i, p) in model.vessel().thrusters.iter().enumerate() {
        th[i] = ThrusterState {
            thrust_n: fraction * p.max_thrust_n,
            angle_rad: angle,
        };
    }
    th
}

fn command(model: &Model, fraction: f64, angle: f64) -> Command {
    Command {
        thrusters: full_thrusters(model, fraction, angle),
    }
}

fn reverse_command(model: &Model) -> Command {
    let mut c = Command::default();
    for (i, p) in model.vessel().thrusters.iter().enumerate() {
        c.thrusters[i] = ThrusterState {
            thrust_n: p.min_thrust_n,
            angle_rad: 0.0,
        };
    }
    c
}

fn lerp(a: f64, b: f64, w: f64) -> f64 {
    a + w * (b - a)
}

/// Heading change relative to `psi0` with the vessel's unwrapped ψ.
fn heading_change(s: &State, psi0: f64) -> f64 {
    s.eta[5] - psi0
}

/// Position relative to the start in the frame of the original course: (along, across).
fn course_frame(s: &State, start: &State) -> (f64, f64) {
    let (dx, dy) = (s.eta[0] - start.eta[0], s.eta[1] - start.eta[1]);
    let (sp, cp) = start.eta[5].sin_cos();
    (dx * cp + dy * sp, -dx * sp + dy * cp)
}

/// What the lattice limits need of the analysis: the straight run to top speed (and the
/// acceleration curve on the way), the steady-turn sweep and its turn table, the limits per
/// speed and the turn on the spot. [`analyse`] runs this and then the IMO manoeuvres from
/// its top-speed state; [`lattice_limits`] runs only this (a spec that takes its limits from
/// the model needs no more, and loading it stays fast).
struct LimitsRun {
    top_state: State,
    max_accel: f64,
    sweep: Vec<SteadyTurn>,
    turn_rate: Vec<TurnRateRow>,
    max_turn_rate: f64,
    on_the_spot: TurnOnTheSpot,
    limits: LatticeLimits,
}

fn limits_run(model: &Model, config: &AnalysisConfig, runner: &Runner<'_>) -> LimitsRun {
    let dt = config.dt_s;

    // --- top speed and the acceleration curve: from rest, thrusters pre-set to full ahead.
    let full = command(model, 1.0, 0.0);
    let mut s = State {
        thrusters: full_thrusters(model, 1.0, 0.0),
        ..State::default()
    };
    let mut accel_curve: Vec<(f64, f64)> = Vec::new(); // (u, u')
    let mut max_accel: f64 = 0.0;
    let mut t = 0.0;
    for _ in 0..((60.0 / dt) as usize) {
        let d = model.derivative(&s, &full, &Environment::CALM);
        max_accel = max_accel.max(d.nu[0]);
        accel_curve.push((s.nu[0], d.nu[0]));
        s = runner.step(t, &s, &full);
        t += dt;
    }
    let (top_state, _) = runner.steady(s, &full, config.max_run_s);
    // continue the curve to the top (sampled from a fresh run is not needed: u' → 0 there)
    accel_curve.push((top_state.nu[0], 0.0));
    let top_speed = top_state.speed_m_s();

    // --- the steady-turn sweep: full thrust at growing azimuth, then less thrust at 90°
    let mut sweep = vec![SteadyTurn {
        azimuth_rad: 0.0,
        thrust_fraction: 1.0,
        speed_m_s: top_speed,
        turn_rate_rad_s: top_state.nu[5].abs(),
        drift_angle_rad: 0.0,
        converged: true,
    }];
    let mut s = top_state;
    let angles_deg = [
        1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0,
    ];
    let mut plan: Vec<(f64, f64)> = angles_deg
        .iter()
        .map(|a: &f64| (a.to_radians(), 1.0))
        .collect();
    for f in [0.7, 0.5, 0.35, 0.25, 0.15, 0.1, 0.05] {
        plan.push((90f64.to_radians(), f));
    }
    for (angle, fraction) in plan {
        // negative azimuth: a starboard turn (r > 0)
        let (st, converged) = runner.steady(s, &command(model, fraction, -angle), config.max_run_s);
        s = st;
        sweep.push(SteadyTurn {
            azimuth_rad: angle,
            thrust_fraction: fraction,
            speed_m_s: s.speed_m_s(),
            turn_rate_rad_s: s.nu[5].abs(),
            drift_angle_rad: s.nu[1].atan2(s.nu[0]),
            converged,
        });
    }
    // κ at v → 0: the ratio r/U of the gentlest low-speed turn
    let last = *sweep.last().expect("sweep is never empty");
    let kappa_at_rest = if last.speed_m_s > 1e-9 {
        last.turn_rate_rad_s / last.speed_m_s
    } else {
        0.0
    };
    sweep.push(SteadyTurn {
        azimuth_rad: 90f64.to_radians(),
        thrust_fraction: 0.0,
        speed_m_s: 0.0,
        turn_rate_rad_s: 0.0,
        drift_angle_rad: last.drift_angle_rad,
        converged: true,
    });

    // --- the turn table: r_max(v) on the sweep's polyline (the largest crossing)
    let n = config.speed_table_points.max(2);
    let mut turn_rate = Vec::with_capacity(n);
    for k in 0..n {
        let v = top_speed * k as f64 / (n - 1) as f64;
        let mut best: Option<TurnRateRow> = None;
        for (seg, w) in sweep.windows(2).enumerate() {
            let (a, b) = (&w[0], &w[1]);
            let gap = seg == 0 && (a.speed_m_s - b.speed_m_s).abs() > 0.02 * top_speed;
            let (lo, hi) = (a.speed_m_s.min(b.speed_m_s), a.speed_m_s.max(b.speed_m_s));
            if v < lo - 1e-12 || v > hi + 1e-12 {
                continue;
            }
            let x = if (b.speed_m_s - a.speed_m_s).abs() < 1e-12 {
                0.0
            } else {
                (v - a.speed_m_s) / (b.speed_m_s - a.speed_m_s)
            };
            let clean = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
            let r = clean(lerp(a.turn_rate_rad_s, b.turn_rate_rad_s, x));
            if best.is_none_or(|bst| r > bst.max_turn_rate_rad_s) {
                best = Some(TurnRateRow {
                    speed_m_s: v,
                    max_turn_rate_rad_s: r,
                    turn_radius_m: (r > 1e-9 && v > 0.0).then(|| v / r),
                    azimuth_rad: clean(lerp(a.azimuth_rad, b.azimuth_rad, x)),
                    thrust_fraction: clean(lerp(a.thrust_fraction, b.thrust_fraction, x)),
                    drift_angle_rad: clean(lerp(a.drift_angle_rad, b.drift_angle_rad, x)),
                    open_loop_steady: !gap || !(1e-9..=1.0 - 1e-9).contains(&x),
                });
            }
        }
        turn_rate.push(best.unwrap_or(TurnRateRow {
            speed_m_s: v,
            max_turn_rate_rad_s: 0.0,
            turn_radius_m: None,
            azimuth_rad: 0.0,
            thrust_fraction: 0.0,
            drift_angle_rad: 0.0,
            open_loop_steady: true,
        }));
    }
    let max_turn_rate = turn_rate
        .iter()
        .map(|r| r.max_turn_rate_rad_s)
        .fold(0.0, f64::max);

    // --- deceleration curve: at top speed with the thrusters already at full astern
    let decel_curve: Vec<(f64, f64)> = {
        let cmd = reverse_command(model);
        let mut s = top_state;
        s.thrusters = cmd.thrusters;
        let mut out = Vec::new();
        let mut t = 0.0;
        while s.nu[0] > 0.0 && t < config.max_run_s {
            let d = model.derivative(&s, &cmd, &Environment::CALM);
            out.push((s.nu[0], -d.nu[0]));
            s = runner.step(t, &s, &cmd);
            t += dt;
        }
        out.push((0.0, out.last().map_or(0.0, |p| p.1)));
        out.reverse(); // ascending speed
        out
    };

    // --- curvature-rate bound: at each speed, straight and steady, step to the turn that
    // realises r_max(v) and take the largest yaw acceleration
    let mut per_speed = Vec::with_capacity(turn_rate.len());
    for row in &turn_rate {
        let v = row.speed_m_s;
        let curvature_rate = if v > 1e-9 {
            // thrust that holds v straight ahead: the model's surge resistance at u = v
            let probe = State {
                nu: nalgebra::Vector6::new(v, 0.0, 0.0, 0.0, 0.0, 0.0),
                ..State::default()
            };
            let f = model.forces(&probe, &Environment::CALM);
            let hold = ((f.damping[0] - f.wind[0]) / model.max_total_thrust_n()).clamp(0.0, 1.0);
            let mut s = State {
                thrusters: full_thrusters(model, hold, 0.0),
                ..probe
            };
            let cmd = command(model, row.thrust_fraction.max(hold), -row.azimuth_rad);
            let mut t = 0.0;
            let mut max_rdot: f64 = 0.0;
            while t < 60.0 {
                let prev = s;
                s = runner.step(t, &s, &cmd);
                t += dt;
                max_rdot = max_rdot.max(((s.nu[5] - prev.nu[5]) / dt).abs());
            }
            Some(max_rdot / (v * v))
        } else {
            None
        };
        let kappa = if v > 1e-9 {
            row.max_turn_rate_rad_s / v
        } else {
            kappa_at_rest
        };
        per_speed.push(SpeedLimits {
            speed_m_s: v,
            max_turn_rate_rad_s: row.max_turn_rate_rad_s,
            max_curvature_1_m: kappa,
            max_curvature_rate_1_m2: curvature_rate,
            max_accel_m_s2: interpolate_curve(&accel_curve, v).max(0.0),
            max_decel_m_s2: interpolate_curve(&decel_curve, v).max(0.0),
        });
    }

    let on_the_spot = turn_on_the_spot(model, config);
    LimitsRun {
        top_state,
        max_accel,
        sweep,
        turn_rate,
        max_turn_rate,
        on_the_spot,
        limits: LatticeLimits {
            vessel: model.vessel().name.clone(),
            top_speed_m_s: top_speed,
            per_speed,
            turn_on_the_spot_rad_s: on_the_spot.turn_rate_rad_s,
        },
    }
}

/// The lattice limits of `model` alone: the part of [`analyse`] they need (top speed,
/// acceleration, the steady-turn sweep, curvature rates and the turn on the spot), without
/// the turning circle, zig-zag, crash stop and course stability. Equal to
/// `analyse(model, config).lattice_limits`.
///
/// ```no_run
/// use usv_dynamics::{analysis::{lattice_limits, AnalysisConfig}, model::Model, vessel::Vessel};
/// let l = lattice_limits(&Model::new(Vessel::gunnerus()).unwrap(), &AnalysisConfig::default());
/// assert!(l.max_curvature_at(2.0) > 0.02 && l.turn_on_the_spot_rad_s > 0.01);
/// ```
pub fn lattice_limits(model: &Model, config: &AnalysisConfig) -> LatticeLimits {
    limits_run(model, config, &Runner::new(model, config)).limits
}

/// Runs the full model analysis of `model` (calm water).
///
/// ```no_run
/// use usv_dynamics::{analysis::{analyse, AnalysisConfig}, model::Model, vessel::Vessel};
/// let a = analyse(&Model::new(Vessel::gunnerus()).unwrap(), &AnalysisConfig::default());
/// assert!((a.top_speed_kn - 12.6).abs() < 0.4);
/// ```
pub fn analyse(model: &Model, config: &AnalysisConfig) -> Analysis {
    let runner = Runner::new(model, config);
    let dt = config.dt_s;
    let LimitsRun {
        top_state,
        max_accel,
        sweep,
        turn_rate,
        max_turn_rate,
        on_the_spot,
        limits,
    } = limits_run(model, config, &runner);
    let top_speed = limits.top_speed_m_s;
    let full = command(model, 1.0, 0.0);

    // --- from rest with idle thrusters: time and distance to 90 % of top speed
    let mut s = State::default();
    let mut t = 0.0;
    while s.nu[0] < 0.9 * top_speed && t < config.max_run_s {
        s = runner.step(t, &s, &full);
        t += dt;
    }
    let acceleration = Acceleration {
        max_accel_m_s2: max_accel,
        time_to_90_percent_s: t,
        distance_to_90_percent_m: s.eta[0],
    };

    // --- turning circle from top speed
    let turning_circle = {
        let cmd = command(model, 1.0, -config.turning_circle_angle_rad);
        let start = top_state;
        let mut s = start;
        let mut t = 0.0;
        let (mut advance, mut transfer, mut tactical, mut t90, mut t180) =
            (f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN);
        while t < config.max_run_s {
            let prev = s;
            s = runner.step(t, &s, &cmd);
            t += dt;
            let (h0, h1) = (
                heading_change(&prev, start.eta[5]),
                heading_change(&s, start.eta[5]),
            );
            for (target, slot_a, slot_b, slot_t) in [
                (
                    std::f64::consts::FRAC_PI_2,
                    &mut advance,
                    Some(&mut transfer),
                    &mut t90,
                ),
                (std::f64::consts::PI, &mut tactical, None, &mut t180),
            ] {
                if h0 < target && h1 >= target {
                    let w = (target - h0) / (h1 - h0);
                    let (a0, c0) = course_frame(&prev, &start);
                    let (a1, c1) = course_frame(&s, &start);
                    if let Some(tr) = slot_b {
                        *slot_a = lerp(a0, a1, w);
                        *tr = lerp(c0, c1, w).abs();
                    } else {
                        *slot_a = lerp(c0, c1, w).abs();
                    }
                    *slot_t = t - dt + w * dt;
                }
            }
            if h1 >= std::f64::consts::PI {
                break;
            }
        }
        let (steady, _) = runner.steady(s, &cmd, config.max_run_s);
        let u = steady.speed_m_s();
        let r = steady.nu[5].abs();
        TurningCircle {
            approach_speed_m_s: top_speed,
            azimuth_rad: config.turning_circle_angle_rad,
            advance_m: advance,
            transfer_m: transfer,
            tactical_diameter_m: tactical,
            time_to_90_deg_s: t90,
            time_to_180_deg_s: t180,
            steady_speed_m_s: u,
            steady_turn_rate_rad_s: r,
            steady_diameter_m: if r > 1e-12 {
                2.0 * u / r
            } else {
                f64::INFINITY
            },
        }
    };

    // --- zig-zag from top speed: first to starboard (negative azimuth)
    let zigzag = {
        let a = config.zigzag_angle_rad;
        let start = top_state;
        let mut s = start;
        let mut t = 0.0;
        let mut phase = 0;
        let mut angle = -a;
        let (mut extreme, mut first, mut second, mut t_rev) = (0.0f64, None, None, None);
        while t < config.max_run_s.min(1200.0) && second.is_none() {
            s = runner.step(t, &s, &command(model, 1.0, angle));
            t += dt;
            let h = heading_change(&s, start.eta[5]);
            match phase {
                0 if h >= a => {
                    phase = 1;
                    angle = a;
                    extreme = h;
                    t_rev = Some(t);
                }
                1 => {
                    extreme = extreme.max(h);
                    if first.is_none() && s.nu[5] <= 0.0 {
                        first = Some(extreme - a);
                    }
                    if h <= -a {
                        phase = 2;
                        angle = -a;
                        extreme = h;
                    }
                }
                2 => {
                    extreme = extreme.min(h);
                    if s.nu[5] >= 0.0 {
                        second = Some(-a - extreme);
                    }
                }
                _ => {}
            }
        }
        ZigZag {
            approach_speed_m_s: top_speed,
            angle_rad: a,
            time_to_first_reversal_s: t_rev,
            first_overshoot_rad: first,
            second_overshoot_rad: second,
        }
    };

    // --- crash stop from top speed (command full astern; the actuators ramp down)
    let stopping = {
        let cmd = reverse_command(model);
        let start = top_state;
        let mut s = start;
        let mut t = 0.0;
        let mut max_decel: f64 = 0.0;
        while s.nu[0] > 0.0 && t < config.max_run_s {
            let prev = s;
            s = runner.step(t, &s, &cmd);
            t += dt;
            max_decel = max_decel.max(-(s.nu[0] - prev.nu[0]) / dt);
        }
        let (along, across) = course_frame(&s, &start);
        Stopping {
            initial_speed_m_s: top_speed,
            stopping_distance_m: along,
            lateral_deviation_m: across.abs(),
            stopping_time_s: t,
            max_decel_m_s2: max_decel,
        }
    };

    Analysis {
        vessel: model.vessel().name.clone(),
        config: *config,
        top_speed_m_s: top_speed,
        top_speed_kn: top_speed / M_S_PER_KNOT,
        turn_rate,
        max_turn_rate_rad_s: max_turn_rate,
        steady_turns: sweep,
        turning_circle,
        zigzag,
        acceleration,
        stopping,
        turn_on_the_spot: on_the_spot,
        course_stability: course_stability(model, &top_state, &full),
        lattice_limits: limits,
    }
}

/// Linear interpolation in a curve of (x, y) with x ascending (clamped at the ends).
fn interpolate_curve(curve: &[(f64, f64)], x: f64) -> f64 {
    if curve.is_empty() {
        return 0.0;
    }
    let i = curve.partition_point(|p| p.0 < x);
    if i == 0 {
        return curve[0].1;
    }
    if i >= curve.len() {
        return curve[curve.len() - 1].1;
    }
    let (a, b) = (curve[i - 1], curve[i]);
    if (b.0 - a.0).abs() < 1e-15 {
        return b.1;
    }
    lerp(a.1, b.1, (x - a.0) / (b.0 - a.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_interpolation() {
        let c = [(0.0, 1.0), (1.0, 3.0), (2.0, 3.0)];
        assert_eq!(interpolate_curve(&c, 0.5), 2.0);
        assert_eq!(interpolate_curve(&c, -1.0), 1.0);
        assert_eq!(interpolate_curve(&c, 5.0), 3.0);
    }
}
