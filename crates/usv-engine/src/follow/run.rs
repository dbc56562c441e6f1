//! The closed loop: the 6-DOF model sails a plan under a follower, in wind and current,
//! recorded at a fixed rate and measured against the map.
//!
//! Each step of `dt` the follower reads the vessel's state and commands the thrusters, and
//! RK4 advances the model. Every recording interval the sample is stored with the exact
//! clearance between the hull outline and the map's obstacle cells; when the hull comes
//! closer than it can travel in one interval, the clearance is checked every step, so that
//! no contact falls between two samples.

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use usv_dynamics::environment::EnvironmentSchedule;
use usv_dynamics::follower::{Follower, FollowerMode};
use usv_dynamics::model::{Model, State};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::thruster::ThrusterState;
use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::map::{HullClearanceMap, HullOutline, OccupancyMap};
use usv_lattice::primitive::Pose;

use crate::error::{Error, Field, Result};
use crate::follow::metrics::FollowMetrics;
use crate::follow::options::{CANCEL_CHECK_STEPS, FollowOptions, MAX_RUN_S};
use crate::follow::reference::{reference_path, to_map, to_ned};
use crate::follow::replan::{ReplanEvent, Replanner};
use crate::pose::MapPose;

/// One recorded instant of a run (map frame: x east, y north, angles counter-clockwise from
/// east, except the thrusters' azimuths, which are in BODY axes, positive to starboard).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowSample {
    /// Time from the start (s).
    pub t_s: f64,
    /// East (m).
    pub x_m: f64,
    /// North (m).
    pub y_m: f64,
    /// Heading (rad).
    pub heading_rad: f64,
    /// Speed over ground (m/s).
    pub speed_m_s: f64,
    /// Yaw rate (rad/s, counter-clockwise).
    pub yaw_rate_rad_s: f64,
    /// Sailing, pivoting or holding.
    #[serde(with = "FollowerModeDef")]
    pub mode: FollowerMode,
    /// Signed distance from the path, positive to starboard (m).
    pub cross_track_m: f64,
    /// Scheduled minus actual position along the path (m; > 0: late).
    pub along_track_m: f64,
    /// Heading minus the path's direction (rad).
    pub heading_error_rad: f64,
    /// The follower's guidance error (rad; LOS angle or the trolley's β).
    pub guidance_error_rad: f64,
    /// The heading asked (rad).
    pub desired_heading_rad: f64,
    /// The speed asked (m/s).
    pub desired_speed_m_s: f64,
    /// The drift compensated (crab angle, rad; positive to port).
    pub crab_angle_rad: f64,
    /// Commanded thrust per thruster (N).
    pub thrust_commanded_n: Vec<f64>,
    /// Commanded azimuth per thruster (rad).
    pub angle_commanded_rad: Vec<f64>,
    /// Actual thrust per thruster (N).
    pub thrust_n: Vec<f64>,
    /// Actual azimuth per thruster (rad).
    pub angle_rad: Vec<f64>,
    /// Distance between the hull outline and the nearest obstacle cell (m, capped).
    pub clearance_m: f64,
    /// The hull touches an obstacle.
    pub collision: bool,
    /// A thruster was at a limit.
    pub saturated: bool,
}

/// [`FollowerMode`]'s serde form (the dynamics crate only serializes it), so that a run
/// can be read back (e.g. a pickled Python `FollowRun`).
#[derive(Serialize, Deserialize)]
#[serde(remote = "FollowerMode", rename_all = "snake_case")]
enum FollowerModeDef {
    Sailing,
    Pivoting,
    Holding,
}

/// A plan the run followed, from when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowedPlan {
    /// When the vessel started following it (s).
    pub from_t_s: f64,
    /// Its poses, `[x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s]` (map frame,
    /// `t_s` from its own start).
    pub poses: Vec<[f64; 6]>,
}

/// A closed-loop run: what was sailed, against which plans, and its measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowRun {
    /// The recorded samples.
    pub samples: Vec<FollowSample>,
    /// The first plan and every replan, in order.
    pub plans: Vec<FollowedPlan>,
    /// Every replanning attempt.
    pub replan_events: Vec<ReplanEvent>,
    /// The hull outline in BODY axes of the map frame (x forward, y to port; m).
    pub hull_m: Vec<[f64; 2]>,
    /// The thrusters' names.
    pub thrusters: Vec<String>,
    /// The measures.
    pub metrics: FollowMetrics,
}

/// What the loop needs besides the options.
pub(crate) struct Voyage<'a> {
    pub model: &'a Model,
    pub poses: &'a [Pose],
    pub map: &'a OccupancyMap,
    pub hull_m: &'a [[f64; 2]],
}

/// Contact and clearance (capped at the range) of the hull at one map-frame pose, on the
/// map prepared once, or on a map that changed during the run.
fn clearance_at(
    prepared: &HullClearanceMap<'_>,
    changed: Option<&OccupancyMap>,
    hull: &HullOutline,
    pose: &MapPose,
    range_m: f64,
) -> Result<(f64, bool)> {
    let (x, y, h) = (pose.x_m, pose.y_m, pose.heading_rad);
    let near = match changed {
        Some(map) => map.hull_clearance_at(hull, x, y, h, range_m)?,
        None => prepared.clearance_at(hull, x, y, h, range_m)?,
    };
    Ok((near.distance_m.min(range_m), near.collision))
}

/// Whether any thruster is at its thrust limit or rate-limited towards its command.
fn actuators_saturated(model: &Model, state: &State, command: &[ThrusterState]) -> bool {
    model
        .vessel()
        .thrusters
        .iter()
        .zip(state.thrusters.iter().zip(command))
        .any(|(p, (s, c))| {
            let fc = c.thrust_n.clamp(p.min_thrust_n, p.max_thrust_n);
            let ac = c.angle_rad.clamp(p.min_angle_rad, p.max_angle_rad);
            c.thrust_n != fc
                || ((fc - s.thrust_n) / p.thrust_time_constant_s).abs() > p.thrust_rate_n_s
                || ((ac - s.angle_rad) / p.angle_time_constant_s).abs() > p.angle_rate_rad_s
        })
}

/// The vessel at rest (or at the plan's first speed) at the plan's first pose, floating
/// at its equilibrium.
fn initial_state(model: &Model, first: &Pose) -> State {
    let (n, e, psi) = to_ned(first.x_m, first.y_m, first.heading_rad);
    let mut eta = model.equilibrium();
    eta[0] = n;
    eta[1] = e;
    eta[5] = psi;
    let mut s = State::at_rest(eta);
    s.nu[0] = first.speed_m_s.max(0.0);
    s
}

/// Sails `voyage` (see [`crate::follow`]).
pub(crate) fn run(
    voyage: &Voyage<'_>,
    options: &FollowOptions,
    mut replanner: Option<&mut Replanner<'_>>,
) -> Result<FollowRun> {
    options.validate()?;
    let started = Instant::now();
    let model = voyage.model;
    // a replan after a map change sails on the changed map
    let mut changed_map: Option<Arc<OccupancyMap>> = None;
    let map = voyage.map;
    let path = Arc::new(reference_path(voyage.poses, map)?);
    let first = voyage.poses[0];
    let mut state = initial_state(model, &first);
    let dt = options.dt_s;
    let mut follower: Box<dyn Follower> =
        options
            .follower
            .build(model, Arc::clone(&path), dt, &state)?;
    let environment = EnvironmentSchedule::constant(options.environment);
    let n_thrusters = model.thruster_count();
    let record_every = ((options.record_interval_s / dt).round() as u64).max(1);
    let mut planned_start_s = 0.0;
    let mut planned_duration_s = path.duration_s();
    let mut end = path.end();
    let mut deadline_s = options.time_limit_factor * planned_duration_s + 60.0;
    if deadline_s > MAX_RUN_S {
        return Err(Error::InvalidValue {
            field: Field::FollowTimeLimit,
            value: format!("{deadline_s} s"),
            reason: "a run simulates at most 100 000 s (the plan's duration times the time \
                     limit factor, plus 60 s)",
        });
    }
    let mut plans = vec![FollowedPlan {
        from_t_s: 0.0,
        poses: voyage.poses.iter().map(|p| p.to_array()).collect(),
    }];
    // room for the planned duration; a late vessel grows the vector
    let expected = (planned_duration_s + 60.0) / options.record_interval_s;
    let mut samples = Vec::with_capacity((expected as usize).min(1 << 20) + 2);
    let hull = HullOutline::new(voyage.hull_m)?;
    let cancel = Cancel::new(options.cancel.as_deref());
    let cancelled = |_: Cancelled| Error::Cancelled { during: "sailing" };
    let prepared = HullClearanceMap::new_cancellable(map, cancel).map_err(cancelled)?;
    let (mut saturated_steps, mut steps) = (0_u64, 0_u64);
    let (mut collisions, mut touching) = (0_usize, false);
    let mut min_clearance = options.clearance_range_m;
    let mut clearance = options.clearance_range_m;
    let mut arrival_s = None;
    let mut sailed_m = 0.0;
    let mut last_position = (state.eta[0], state.eta[1]);
    let mut k: u64 = 0;
    loop {
        if k.is_multiple_of(CANCEL_CHECK_STEPS) {
            cancel.check().map_err(cancelled)?;
        }
        let t = k as f64 * dt;
        if let Some(r) = replanner.as_deref_mut() {
            let (new_map, new_path) = r.step(t, &state, follower.signals())?;
            if new_map.is_some() {
                changed_map = new_map;
                // the clearance is measured anew on the changed map
                clearance = 0.0;
            }
            if let Some((new_path, poses, starts_s)) = new_path {
                let new_path = Arc::new(new_path);
                planned_start_s = starts_s;
                planned_duration_s = new_path.duration_s();
                end = new_path.end();
                // a replan gives the new path its own time, within the run's longest
                deadline_s = deadline_s
                    .max(t + options.time_limit_factor * planned_duration_s + 60.0)
                    .min(MAX_RUN_S);
                follower.replace_path(Arc::clone(&new_path), starts_s, &state);
                plans.push(FollowedPlan {
                    from_t_s: starts_s,
                    poses,
                });
            }
        }
        let command = follower.command(t, &state);
        let signals = *follower.signals();
        steps += 1;
        if signals.saturated
            || actuators_saturated(model, &state, &command.thrusters[..n_thrusters])
        {
            saturated_steps += 1;
        }
        let record = k.is_multiple_of(record_every);
        let speed = state.speed_m_s();
        // near an obstacle, check every step: a contact must not fall between samples
        let close = clearance < speed * options.record_interval_s + 0.5;
        let map_pose = to_map(state.eta[0], state.eta[1], state.eta[5]);
        if record || close {
            let (c, contact) = clearance_at(
                &prepared,
                changed_map.as_deref(),
                &hull,
                &map_pose,
                options.clearance_range_m,
            )?;
            clearance = c;
            min_clearance = min_clearance.min(c);
            if contact && !touching {
                collisions += 1;
            }
            touching = contact;
        }
        let distance_to_end = (state.eta[0] - end.north_m).hypot(state.eta[1] - end.east_m);
        let arrived = follower.is_holding() && distance_to_end <= options.arrival_radius_m;
        if record || arrived {
            samples.push(FollowSample {
                t_s: t,
                x_m: map_pose.x_m,
                y_m: map_pose.y_m,
                heading_rad: map_pose.heading_rad,
                speed_m_s: speed,
                yaw_rate_rad_s: -state.nu[5],
                mode: signals.mode,
                cross_track_m: signals.cross_track_m,
                along_track_m: signals.along_track_m,
                heading_error_rad: -signals.heading_error_rad,
                guidance_error_rad: signals.guidance_error_rad,
                desired_heading_rad: to_map(0.0, 0.0, signals.desired_heading_rad).heading_rad,
                desired_speed_m_s: signals.desired_speed_m_s,
                crab_angle_rad: signals.crab_angle_rad,
                thrust_commanded_n: command.thrusters[..n_thrusters]
                    .iter()
                    .map(|c| c.thrust_n)
                    .collect(),
                angle_commanded_rad: command.thrusters[..n_thrusters]
                    .iter()
                    .map(|c| c.angle_rad)
                    .collect(),
                thrust_n: state.thrusters[..n_thrusters]
                    .iter()
                    .map(|c| c.thrust_n)
                    .collect(),
                angle_rad: state.thrusters[..n_thrusters]
                    .iter()
                    .map(|c| c.angle_rad)
                    .collect(),
                clearance_m: clearance,
                collision: touching,
                saturated: signals.saturated,
            });
        }
        if arrived {
            arrival_s = Some(t);
            break;
        }
        if t >= deadline_s {
            break;
        }
        state = rk4_step(model, t, &state, &command, &environment, dt);
        let position = (state.eta[0], state.eta[1]);
        sailed_m += (position.0 - last_position.0).hypot(position.1 - last_position.1);
        last_position = position;
        k += 1;
    }
    let planned_arrival_s = planned_start_s + planned_duration_s;
    let sailing: Vec<&FollowSample> = samples
        .iter()
        .filter(|s| s.mode == FollowerMode::Sailing)
        .collect();
    let rms = |xs: &mut dyn Iterator<Item = f64>| -> (f64, f64) {
        let (mut sum, mut max, mut n) = (0.0, 0.0_f64, 0_usize);
        for x in xs {
            sum += x * x;
            max = max.max(x.abs());
            n += 1;
        }
        (if n > 0 { (sum / n as f64).sqrt() } else { 0.0 }, max)
    };
    let (cross_track_rms_m, cross_track_max_m) = rms(&mut samples.iter().map(|s| s.cross_track_m));
    let (heading_error_rms_rad, heading_error_max_rad) =
        rms(&mut sailing.iter().map(|s| s.heading_error_rad));
    let replans = plans.len() - 1;
    let metrics = FollowMetrics {
        arrived: arrival_s.is_some(),
        arrival_time_s: arrival_s,
        planned_arrival_s,
        arrival_error: arrival_s
            .map(|a| (a - planned_arrival_s) / planned_arrival_s.max(f64::MIN_POSITIVE)),
        cross_track_rms_m,
        cross_track_max_m,
        heading_error_rms_rad,
        heading_error_max_rad,
        min_clearance_m: min_clearance,
        collisions,
        margin_m: options.margin_m,
        left_margin: cross_track_max_m > options.margin_m,
        saturation_fraction: saturated_steps as f64 / steps.max(1) as f64,
        sailed_length_m: sailed_m,
        replans,
        simulated_s: samples.last().map_or(0.0, |s| s.t_s),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    Ok(FollowRun {
        samples,
        plans,
        replan_events: replanner.map(|r| r.events()).unwrap_or_default(),
        hull_m: voyage.hull_m.to_vec(),
        thrusters: model
            .vessel()
            .thrusters
            .iter()
            .map(|t| t.name.clone())
            .collect(),
        metrics,
    })
}
