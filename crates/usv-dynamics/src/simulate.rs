//! Fixed-step RK4 simulation and trajectories.

use serde::Serialize;

use crate::environment::EnvironmentSchedule;
use crate::model::{Command, Model, State, StateTrig};
use crate::thruster::ThrusterState;

/// The default integration step (s).
pub const DEFAULT_DT_S: f64 = 0.01;

/// One classical RK4 step of length `dt_s` from time `t_s`; the command is held over the step
/// and the environment is sampled at each stage. Allocation-free.
///
/// ```
/// use usv_dynamics::{model::{Command, Model, State}, simulate::rk4_step, vessel::Vessel};
/// use usv_dynamics::environment::EnvironmentSchedule;
/// let model = Model::new(Vessel::gunnerus()).unwrap();
/// let env = EnvironmentSchedule::constant(Default::default());
/// let s = rk4_step(&model, 0.0, &State::default(), &Command::uniform(3e4, 0.0), &env, 0.01);
/// assert!(s.thrusters[0].thrust_n > 0.0);
/// ```
#[inline]
pub fn rk4_step(
    model: &Model,
    t_s: f64,
    s: &State,
    cmd: &Command,
    env: &EnvironmentSchedule,
    dt_s: f64,
) -> State {
    let n = model.thruster_count();
    let h2 = 0.5 * dt_s;
    // the environment's velocities (their sines and cosines) as the schedule worked them out
    let v0 = env.velocities_at(t_s);
    let v1 = env.velocities_at(t_s + h2);
    let v2 = env.velocities_at(t_s + dt_s);
    // the sines and cosines of the state's angles once per step, carried to the stages by the
    // angle-sum formulas (the stages are only h·rate ≈ 10⁻³ rad away)
    let t1 = StateTrig::new(s, n);
    let k1 = model.derivative_in(s, cmd, &v0, &t1);
    let s2 = s.add_scaled(&k1, h2, n);
    let k2 = model.derivative_in(&s2, cmd, &v1, &t1.advanced(&s2, &k1, h2, n));
    let s3 = s.add_scaled(&k2, h2, n);
    let k3 = model.derivative_in(&s3, cmd, &v1, &t1.advanced(&s3, &k2, h2, n));
    let s4 = s.add_scaled(&k3, dt_s, n);
    let k4 = model.derivative_in(&s4, cmd, &v2, &t1.advanced(&s4, &k3, dt_s, n));
    s.rk4_combine([&k1, &k2, &k3, &k4], dt_s, n)
}

/// One recorded sample of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    pub t_s: f64,
    /// η = (x, y, z, φ, θ, ψ), NED.
    pub eta: [f64; 6],
    /// ν = (u, v, w, p, q, r), BODY.
    pub nu: [f64; 6],
    /// The actual (lagged) thrust and azimuth of each thruster.
    pub thrusters: Vec<ThrusterState>,
}

/// A simulated trajectory.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Trajectory {
    pub samples: Vec<Sample>,
}

/// Options of [`simulate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Integration step (s).
    pub dt_s: f64,
    /// Record every n-th step (1 = every step; the first and last state are always kept).
    pub record_every: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            dt_s: DEFAULT_DT_S,
            record_every: 10,
        }
    }
}

fn sample(model: &Model, t_s: f64, s: &State) -> Sample {
    Sample {
        t_s,
        eta: s.eta.into(),
        nu: s.nu.into(),
        thrusters: s.thrusters[..model.thruster_count()].to_vec(),
    }
}

/// Simulates `duration_s` from `initial`; `controller(t, state)` gives the command for each
/// step (commanded values: the actuators follow with their lag and limits).
///
/// ```
/// use usv_dynamics::{model::{Command, Model, State}, simulate::{simulate, SimOptions}, vessel::Vessel};
/// use usv_dynamics::environment::EnvironmentSchedule;
/// let model = Model::new(Vessel::gunnerus()).unwrap();
/// let traj = simulate(&model, State::default(), 10.0, SimOptions::default(),
///     &EnvironmentSchedule::constant(Default::default()), |_, _| Command::uniform(3e4, 0.0));
/// assert!(traj.samples.last().unwrap().nu[0] > 0.1);
/// ```
pub fn simulate(
    model: &Model,
    initial: State,
    duration_s: f64,
    options: SimOptions,
    env: &EnvironmentSchedule,
    mut controller: impl FnMut(f64, &State) -> Command,
) -> Trajectory {
    let steps = (duration_s / options.dt_s).round().max(0.0) as usize;
    let every = options.record_every.max(1);
    let mut samples = Vec::with_capacity(steps / every + 2);
    let mut s = initial;
    samples.push(sample(model, 0.0, &s));
    for k in 0..steps {
        let t = k as f64 * options.dt_s;
        let cmd = controller(t, &s);
        s = rk4_step(model, t, &s, &cmd, env, options.dt_s);
        if (k + 1) % every == 0 || k + 1 == steps {
            samples.push(sample(model, (k + 1) as f64 * options.dt_s, &s));
        }
    }
    Trajectory { samples }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel::Vessel;

    #[test]
    fn pure_surge_moves_along_heading() {
        let model = Model::new(Vessel::gunnerus()).unwrap();
        for psi in [0.0, 0.7, 2.5, -1.9] {
            let mut s = State::default();
            s.eta[5] = psi;
            s.nu[0] = 2.0;
            let env = EnvironmentSchedule::constant(Default::default());
            // no thrust: the vessel coasts; it must coast along (cos ψ, sin ψ)
            let traj = simulate(&model, s, 5.0, SimOptions::default(), &env, |_, _| {
                Command::default()
            });
            let last = traj.samples.last().unwrap();
            let (dx, dy) = (last.eta[0], last.eta[1]);
            let d = dx.hypot(dy);
            assert!(d > 9.0, "{d}");
            assert!(
                (dx / d - psi.cos()).abs() < 1e-9 && (dy / d - psi.sin()).abs() < 1e-9,
                "ψ {psi}: {dx} {dy}"
            );
        }
    }
}
