//! The vessel's yaw response to a steering moment, identified from the 6-DOF model: a
//! first-order Nomoto model m ṙ + d r = N per speed (Fossen 2021, §7.2), for the heading
//! autopilot's gains and feed-forward.
//!
//! Steering with the azimuths is a side force aft, which yaws the hull and makes it drift
//! sideways; the drift (the hull's sway-yaw coupling, Munk moment included) lowers the
//! moment a steady turn needs far below the bare yaw damping d_66 r (five times for
//! R/V Gunnerus at 4.5 m/s). So the model is linearised in sway and yaw about sailing
//! straight at speed u, A = ∂(v̇, ṙ)/∂(v, r) by central differences of the model's
//! derivative, with the input b = ∂(v̇, ṙ)/∂N of an aft side force (what the allocation
//! uses to steer). The steady turn gives K = r/N = −[A⁻¹ b]_r, so d = 1/K; the slow
//! eigenvalue λ of A gives the time constant T = −1/λ, so m = T/K; and the steady turn's
//! sway v/r = [A⁻¹ b]_v / [A⁻¹ b]_r gives the drift angle a curve asks for.

use nalgebra::{Matrix2, Vector2};

use crate::environment::Environment;
use crate::model::{Model, State};
use crate::thruster::ThrusterState;

/// m ṙ + d r = N at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawResponse {
    /// Surge speed (m/s).
    pub speed_m_s: f64,
    /// Effective yaw inertia m = T/K (kg·m²).
    pub inertia_kg_m2: f64,
    /// Effective yaw damping d = 1/K (N·m·s; negative for a course-unstable hull).
    pub damping_n_m_s: f64,
    /// Sway per yaw rate in a steady turn, v/r (m): the hull turning at r drifts sideways
    /// at v, so its course leads its heading by the drift angle atan(v/u).
    pub sway_per_yaw_rate_m: f64,
}

/// The speeds a follower identifies its vessel's yaw response at (m/s).
pub const SPEEDS_M_S: [f64; 7] = [0.5, 1.0, 2.0, 3.0, 4.5, 6.0, 7.5];

/// The yaw responses of a vessel over a range of speeds, interpolated between them.
#[derive(Debug, Clone, PartialEq)]
pub struct YawModel {
    responses: Vec<YawResponse>,
}

impl YawModel {
    /// Identifies the response at each of `speeds_m_s` (ascending, > 0).
    ///
    /// ```
    /// use usv_dynamics::{control::yaw_model::YawModel, Model, Vessel};
    /// let model = Model::new(Vessel::gunnerus()).unwrap();
    /// let yaw = YawModel::identify(&model, &[2.0, 4.5]);
    /// // the drifting hull needs less moment to turn than d_66 alone says, and at cruise
    /// // speed, sailing straight, it is course-unstable (d < 0)
    /// assert!(yaw.at(2.0).damping_n_m_s < model.damping().linear[(5, 5)]);
    /// assert!(yaw.at(4.5).damping_n_m_s < 0.0);
    /// ```
    pub fn identify(model: &Model, speeds_m_s: &[f64]) -> Self {
        Self {
            responses: speeds_m_s.iter().map(|&u| identify_at(model, u)).collect(),
        }
    }

    /// The response at `speed_m_s`, interpolated linearly, held beyond the ends.
    pub fn at(&self, speed_m_s: f64) -> YawResponse {
        let r = &self.responses;
        let i = r.partition_point(|x| x.speed_m_s <= speed_m_s);
        if i == 0 {
            return YawResponse { speed_m_s, ..r[0] };
        }
        if i >= r.len() {
            return YawResponse {
                speed_m_s,
                ..r[r.len() - 1]
            };
        }
        let (a, b) = (&r[i - 1], &r[i]);
        let f = (speed_m_s - a.speed_m_s) / (b.speed_m_s - a.speed_m_s);
        YawResponse {
            speed_m_s,
            inertia_kg_m2: a.inertia_kg_m2 + f * (b.inertia_kg_m2 - a.inertia_kg_m2),
            damping_n_m_s: a.damping_n_m_s + f * (b.damping_n_m_s - a.damping_n_m_s),
            sway_per_yaw_rate_m: a.sway_per_yaw_rate_m
                + f * (b.sway_per_yaw_rate_m - a.sway_per_yaw_rate_m),
        }
    }
}

fn identify_at(model: &Model, u: f64) -> YawResponse {
    let n = model.thruster_count();
    let mut s = State::at_rest(model.equilibrium());
    s.nu[0] = u;
    // thrust that holds the speed, straight ahead
    let resistance = -model.forces(&s, &Environment::CALM).total()[0];
    let per = resistance / n as f64;
    for t in s.thrusters.iter_mut().take(n) {
        *t = ThrusterState {
            thrust_n: per,
            angle_rad: 0.0,
        };
    }
    let cmd = crate::model::Command {
        thrusters: s.thrusters,
    };
    let rates = |s: &State| {
        let d = model.derivative(s, &cmd, &Environment::CALM);
        Vector2::new(d.nu[1], d.nu[5])
    };
    let (hv, hr) = (1e-3, 1e-4);
    let column = |k: usize, h: f64| {
        let (mut p, mut m) = (s, s);
        p.nu[k] += h;
        m.nu[k] -= h;
        (rates(&p) - rates(&m)) / (2.0 * h)
    };
    let a = Matrix2::from_columns(&[column(1, hv), column(5, hr)]);
    // input: a small side force F aft on every thruster, per unit of the moment it makes
    let side_n = 100.0;
    let (mut p, mut m) = (s, s);
    let mut moment = 0.0;
    for (i, th) in model.vessel().thrusters.iter().enumerate() {
        let f = (side_n / per.abs().max(1.0)).atan();
        p.thrusters[i].angle_rad = -f;
        m.thrusters[i].angle_rad = f;
        let push = th.force(&p.thrusters[i]) - th.force(&m.thrusters[i]);
        moment += push[5];
    }
    let b = (rates(&p) - rates(&m)) / moment;
    let steady = a.try_inverse().map(|inv| -(inv * b)).unwrap_or(b);
    let gain = steady[1];
    let eig = a.complex_eigenvalues();
    let slow = eig
        .iter()
        .map(|l| l.re)
        .filter(|re| *re != 0.0)
        .fold(f64::NEG_INFINITY, f64::max);
    // a course-unstable hull has λ > 0: T < 0 with K < 0, so m = T/K stays positive
    let time_constant = if slow != 0.0 && slow.is_finite() {
        -1.0 / slow
    } else {
        10.0 * gain.signum()
    };
    YawResponse {
        speed_m_s: u,
        inertia_kg_m2: time_constant / gain,
        damping_n_m_s: 1.0 / gain,
        sway_per_yaw_rate_m: steady[0] / gain,
    }
}
