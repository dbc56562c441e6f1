//! The assembled 6-DOF model (thesis eq. 2.1 and 2.58; Fossen 2021 eq. 10.1 with an
//! irrotational current):
//!
//! η' = J_Θ(η) ν,
//! M_RB ν' + C_RB(ν) ν + M_A ν_r' + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) + g_0 = τ + τ_wind,
//!
//! with ν_r = ν − ν_c and ν_c = [R_zyxᵀ v_c; 0]. For a current that is constant in NED,
//! ν_c' = [−ω × ν_c,1; 0], so M ν' = τ + τ_wind + M_A ν_c' − C_RB(ν)ν − C_A(ν_r)ν_r
//! − D(ν_r)ν_r − g(η) − g_0, and ν' follows with M⁻¹, computed once in [`Model::new`].
//! In calm water this is the thesis' eq. 2.58 with ν_r = ν.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::ballast::{BallastLoad, ballast_force};
use crate::coriolis::coriolis_force_of_momentum;
use crate::damping::Damping;
use crate::decoupled::Matrix6Product;
use crate::environment::{Environment, EnvironmentVelocities};
use crate::frames::{EulerTrig, rotation_zyx, rotation_zyx_trig, sin_cos_advanced, t_theta_trig};
use crate::restoring::Restoring;
use crate::thruster::ThrusterState;
use crate::vessel::{MAX_THRUSTERS, Vessel, VesselError};
use crate::wind::WindLoad;

/// The simulation state: pose η (NED), velocity ν (BODY) and the thruster states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    pub eta: Vector6<f64>,
    pub nu: Vector6<f64>,
    /// Only the first `vessel.thrusters.len()` entries are used.
    pub thrusters: [ThrusterState; MAX_THRUSTERS],
}

impl Default for State {
    fn default() -> Self {
        Self {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
            thrusters: [ThrusterState::default(); MAX_THRUSTERS],
        }
    }
}

impl State {
    /// At rest at pose η, thrusters idle.
    pub fn at_rest(eta: Vector6<f64>) -> Self {
        Self {
            eta,
            ..Self::default()
        }
    }

    /// self + h·d (d a derivative), for the first `n` thrusters.
    #[inline]
    pub fn add_scaled(&self, d: &State, h: f64, n: usize) -> State {
        let mut s = *self;
        s.eta += d.eta * h;
        s.nu += d.nu * h;
        for i in 0..n {
            s.thrusters[i].thrust_n += d.thrusters[i].thrust_n * h;
            s.thrusters[i].angle_rad += d.thrusters[i].angle_rad * h;
        }
        s
    }

    /// self + h·(k1 + 2 k2 + 2 k3 + k4)/6: the RK4 update in one pass.
    #[inline]
    pub fn rk4_combine(&self, k: [&State; 4], h: f64, n: usize) -> State {
        let w = h / 6.0;
        let mut s = *self;
        s.eta += (k[0].eta + (k[1].eta + k[2].eta) * 2.0 + k[3].eta) * w;
        s.nu += (k[0].nu + (k[1].nu + k[2].nu) * 2.0 + k[3].nu) * w;
        for i in 0..n {
            let d = |f: fn(&ThrusterState) -> f64| {
                f(&k[0].thrusters[i])
                    + 2.0 * (f(&k[1].thrusters[i]) + f(&k[2].thrusters[i]))
                    + f(&k[3].thrusters[i])
            };
            s.thrusters[i].thrust_n += w * d(|t| t.thrust_n);
            s.thrusters[i].angle_rad += w * d(|t| t.angle_rad);
        }
        s
    }

    /// Speed over ground in the horizontal plane, √(u² + v²) (m/s).
    pub fn speed_m_s(&self) -> f64 {
        self.nu[0].hypot(self.nu[1])
    }

    /// Velocity over ground in the horizontal plane (north, east; m/s): (u, v) turned by the
    /// heading (roll and pitch neglected, as a GNSS receiver's course and speed do).
    pub fn ground_velocity_ned(&self) -> (f64, f64) {
        let (s, c) = self.eta[5].sin_cos();
        let (u, v) = (self.nu[0], self.nu[1]);
        (u * c - v * s, u * s + v * c)
    }
}

/// The sines and cosines of every angle in a state: the Euler angles (φ, θ, ψ) and the
/// thruster azimuths α_i. RK4 works them out once per step and carries them to its stages
/// with [`Self::advanced`] (see [`crate::simulate::rk4_step`]): the sine and cosine calls are
/// most of the cost of an evaluation otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StateTrig {
    pub euler: EulerTrig,
    /// (sin α_i, cos α_i) of the first `n` thrusters.
    pub azimuth: [(f64, f64); MAX_THRUSTERS],
}

impl StateTrig {
    /// The sines and cosines of state `s` with `n` thrusters.
    #[inline]
    pub fn new(s: &State, n: usize) -> Self {
        let mut azimuth = [(0.0, 1.0); MAX_THRUSTERS];
        for i in 0..n {
            let a = s.thrusters[i].angle_rad;
            // thrusters are mostly commanded alike (Command::uniform) and then sit at the same
            // azimuth: one sin_cos per distinct angle
            azimuth[i] = if i > 0 && a == s.thrusters[i - 1].angle_rad {
                azimuth[i - 1]
            } else {
                a.sin_cos()
            };
        }
        Self {
            euler: EulerTrig::from_pairs(
                small_sin_cos(s.eta[3]),
                small_sin_cos(s.eta[4]),
                s.eta[5].sin_cos(),
            ),
            azimuth,
        }
    }

    /// The sines and cosines at the stage `stage` = `base.add_scaled(d, h, n)`, from these
    /// (those of `base`) by the angle-sum formulas ([`sin_cos_advanced`]).
    #[inline]
    pub fn advanced(&self, stage: &State, d: &State, h: f64, n: usize) -> Self {
        let euler = self.euler.advanced(
            [d.eta[3] * h, d.eta[4] * h, d.eta[5] * h],
            [stage.eta[3], stage.eta[4], stage.eta[5]],
        );
        let mut azimuth = self.azimuth;
        for i in 0..n {
            let (rate, at_stage) = (d.thrusters[i].angle_rad, stage.thrusters[i].angle_rad);
            // thrusters commanded alike sit at the same azimuth and turn at the same rate:
            // the same numbers as the previous one's (as in `new`)
            azimuth[i] = if i > 0
                && at_stage == stage.thrusters[i - 1].angle_rad
                && rate == d.thrusters[i - 1].angle_rad
                && self.azimuth[i] == self.azimuth[i - 1]
            {
                azimuth[i - 1]
            } else {
                sin_cos_advanced(self.azimuth[i], rate * h, at_stage)
            };
        }
        Self { euler, azimuth }
    }
}

/// (sin a, cos a) of an angle that is mostly small, as roll and pitch are: within ±1/64 rad
/// from the Taylor series of [`sin_cos_advanced`] about 0 (sin and cos to rounding, at a
/// fraction of the cost of `sin_cos`), `sin_cos` beyond.
#[inline]
fn small_sin_cos(a: f64) -> (f64, f64) {
    sin_cos_advanced((0.0, 1.0), a, a)
}

/// The commanded thrust and azimuth of every thruster.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    pub thrusters: [ThrusterState; MAX_THRUSTERS],
}

impl Command {
    /// All thrusters at the same thrust and angle.
    ///
    /// ```
    /// let c = usv_dynamics::model::Command::uniform(1000.0, 0.1);
    /// assert_eq!(c.thrusters[1].thrust_n, 1000.0);
    /// ```
    pub fn uniform(thrust_n: f64, angle_rad: f64) -> Self {
        Self {
            thrusters: [ThrusterState {
                thrust_n,
                angle_rad,
            }; MAX_THRUSTERS],
        }
    }
}

/// The generalised forces of one evaluation, each as it appears in the equation of motion
/// (left-hand side terms with their own sign: M ν' = thrust + wind + current − the rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    pub thrust: Vector6<f64>,
    pub wind: Vector6<f64>,
    /// M_A ν_c'.
    pub current_inertia: Vector6<f64>,
    pub coriolis_rigid_body: Vector6<f64>,
    pub coriolis_added_mass: Vector6<f64>,
    pub damping: Vector6<f64>,
    pub restoring: Vector6<f64>,
    pub ballast: Vector6<f64>,
}

impl Forces {
    /// The right-hand side M ν'.
    #[inline]
    pub fn total(&self) -> Vector6<f64> {
        self.thrust + self.wind + self.current_inertia
            - self.coriolis_rigid_body
            - self.coriolis_added_mass
            - self.damping
            - self.restoring
            - self.ballast
    }
}

/// The matrices of the model as its evaluation multiplies them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Products {
    m_rb: Matrix6Product,
    m_a: Matrix6Product,
    d_l: Matrix6Product,
    m_inv: Matrix6Product,
}

/// A vessel ready to simulate: validated parameters and precomputed matrices.
///
/// ```
/// use usv_dynamics::{model::{Command, Model, State}, vessel::Vessel, environment::Environment};
/// let model = Model::new(Vessel::gunnerus()).unwrap();
/// let d = model.derivative(&State::default(), &Command::default(), &Environment::CALM);
/// assert_eq!(d.nu, nalgebra::Vector6::zeros()); // at rest in calm water nothing moves
/// ```
#[derive(Debug, Clone)]
pub struct Model {
    vessel: Vessel,
    m_rb: Matrix6<f64>,
    m_a: Matrix6<f64>,
    m_inv: Matrix6<f64>,
    /// M_RB, M_A, D_L and M⁻¹ as evaluated: two 3×3 blocks each on a hull symmetric port
    /// and starboard (see [`crate::decoupled`]).
    products: Products,
    damping: Damping,
    restoring: Restoring,
    wind: WindLoad,
    /// The ballast tanks lumped into one weight, `None` without tanks.
    ballast: Option<BallastLoad>,
    n_thrusters: usize,
}

impl Model {
    /// Validates the vessel and precomputes M, M⁻¹ and the force models (everything in them
    /// that does not depend on the state).
    pub fn new(vessel: Vessel) -> Result<Self, VesselError> {
        vessel.validate()?;
        let m_rb = vessel.rigid_body_mass();
        let m_a = vessel.added_mass();
        let m_inv = (m_rb + m_a)
            .cholesky()
            .ok_or(VesselError::NotPositiveDefinite {
                field: "mass_matrix",
            })?
            .inverse();
        let h = &vessel.hydrostatics;
        let ballast = (!vessel.ballast_tanks.is_empty()).then(|| {
            BallastLoad::new(&vessel.ballast_tanks, h.water_density_kg_m3, h.gravity_m_s2)
        });
        let damping = vessel.damping();
        Ok(Self {
            products: Products {
                m_rb: Matrix6Product::new(&m_rb),
                m_a: Matrix6Product::new(&m_a),
                d_l: Matrix6Product::new(&damping.linear),
                m_inv: Matrix6Product::new(&m_inv),
            },
            damping,
            restoring: vessel.restoring(),
            wind: WindLoad::new(&vessel.wind, vessel.hull.length_overall_m),
            ballast,
            n_thrusters: vessel.thrusters.len(),
            m_rb,
            m_a,
            m_inv,
            vessel,
        })
    }

    pub fn vessel(&self) -> &Vessel {
        &self.vessel
    }

    /// Number of thrusters.
    pub fn thruster_count(&self) -> usize {
        self.n_thrusters
    }

    /// M_RB.
    pub fn rigid_body_mass(&self) -> &Matrix6<f64> {
        &self.m_rb
    }

    /// M_A.
    pub fn added_mass(&self) -> &Matrix6<f64> {
        &self.m_a
    }

    /// M = M_RB + M_A.
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.m_rb + self.m_a
    }

    /// M⁻¹.
    pub fn mass_matrix_inverse(&self) -> &Matrix6<f64> {
        &self.m_inv
    }

    /// The restoring model.
    pub fn restoring(&self) -> &Restoring {
        &self.restoring
    }

    /// The damping model.
    pub fn damping(&self) -> &Damping {
        &self.damping
    }

    /// Total full-ahead thrust Σ f_max (N).
    pub fn max_total_thrust_n(&self) -> f64 {
        self.vessel.thrusters.iter().map(|t| t.max_thrust_n).sum()
    }

    /// Kinetic energy ½ νᵀ M ν (J).
    pub fn kinetic_energy(&self, nu: &Vector6<f64>) -> f64 {
        0.5 * nu.dot(&(self.mass_matrix() * nu))
    }

    /// Every force term at state `s` (for inspection; [`Self::derivative`] uses the same).
    #[inline]
    pub fn forces(&self, s: &State, env: &Environment) -> Forces {
        let trig = StateTrig::new(s, self.n_thrusters);
        let r = rotation_zyx_trig(&trig.euler);
        self.forces_with_rotation(s, &env.velocities(), &trig, &r)
    }

    #[inline]
    fn forces_with_rotation(
        &self,
        s: &State,
        env: &EnvironmentVelocities,
        trig: &StateTrig,
        r: &Matrix3<f64>,
    ) -> Forces {
        let nu = &s.nu;
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        // current: ν_c = [Rᵀ v_c; 0] and its derivative for a current fixed in NED
        let (nu_r, current_inertia) = match env.current_ned {
            Some(vc_ned) => {
                let vc = r.tr_mul(&vc_ned);
                let vc_dot = -omega.cross(&vc);
                let nu_c = Vector6::new(vc.x, vc.y, vc.z, 0.0, 0.0, 0.0);
                // M_A ν_c' with ν_c' = [v_c'; 0]: only the first three columns of M_A act
                (nu - nu_c, self.products.m_a.mul_linear(&vc_dot))
            }
            None => (*nu, Vector6::zeros()),
        };
        let mut thrust = Vector6::zeros();
        for ((p, st), azimuth) in self
            .vessel
            .thrusters
            .iter()
            .zip(&s.thrusters)
            .zip(&trig.azimuth)
        {
            thrust += p.force_trig(st.thrust_n, *azimuth);
        }
        // the air drag of the vessel's own motion acts without wind as well
        let vw = env.wind_ned.map_or_else(Vector3::zeros, |w| r.tr_mul(&w));
        let wind = self.wind.force(nu[0] - vw.x, nu[1] - vw.y);
        // NED "down" in BODY, Rᵀ (0, 0, 1): the last row of R
        let ballast = self.ballast.map_or_else(Vector6::zeros, |b| {
            b.force(&Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]))
        });
        Forces {
            thrust,
            wind,
            current_inertia,
            coriolis_rigid_body: coriolis_force_of_momentum(nu, &self.products.m_rb.mul(nu)),
            coriolis_added_mass: coriolis_force_of_momentum(&nu_r, &self.products.m_a.mul(&nu_r)),
            damping: self
                .damping
                .force_of_linear(&nu_r, self.products.d_l.mul(&nu_r)),
            restoring: self.restoring.force_trig(
                s.eta[2],
                trig.euler.sphi,
                trig.euler.cphi,
                trig.euler.sth,
                trig.euler.cth,
            ),
            ballast,
        }
    }

    /// The state derivative (η', ν', thruster rates) for command `cmd`.
    #[inline]
    pub fn derivative(&self, s: &State, cmd: &Command, env: &Environment) -> State {
        let trig = StateTrig::new(s, self.n_thrusters);
        self.derivative_in(s, cmd, &env.velocities(), &trig)
    }

    /// [`Self::derivative`] with the environment's velocities and the state's sines and
    /// cosines worked out beforehand (once per RK4 step, see [`crate::simulate::rk4_step`]).
    /// `trig` must be that of `s`.
    #[inline]
    pub(crate) fn derivative_in(
        &self,
        s: &State,
        cmd: &Command,
        env: &EnvironmentVelocities,
        trig: &StateTrig,
    ) -> State {
        let r = rotation_zyx_trig(&trig.euler);
        let t = t_theta_trig(&trig.euler);
        let lin = r * Vector3::new(s.nu[0], s.nu[1], s.nu[2]);
        let ang = t * Vector3::new(s.nu[3], s.nu[4], s.nu[5]);
        let forces = self.forces_with_rotation(s, env, trig, &r);
        let mut d = State {
            eta: Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z),
            nu: self.products.m_inv.mul(&forces.total()),
            thrusters: [ThrusterState::default(); MAX_THRUSTERS],
        };
        for (i, p) in self.vessel.thrusters.iter().enumerate() {
            d.thrusters[i] = p.rates(&s.thrusters[i], &cmd.thrusters[i]);
        }
        d
    }

    /// The hydrostatic equilibrium η_eq (heave, heel, trim) where g(η) + g_0 = 0, by Newton's
    /// method; η = 0 without ballast.
    pub fn equilibrium(&self) -> Vector6<f64> {
        let h = &self.vessel.hydrostatics;
        let residual = |x: &Vector3<f64>| {
            let eta = Vector6::new(0.0, 0.0, x[0], x[1], x[2], 0.0);
            let r = rotation_zyx(x[1], x[2], 0.0);
            let g = self.restoring.force(&eta)
                + ballast_force(
                    &self.vessel.ballast_tanks,
                    h.water_density_kg_m3,
                    h.gravity_m_s2,
                    &r,
                );
            Vector3::new(g[2], g[3], g[4])
        };
        let mut x = Vector3::zeros();
        for _ in 0..50 {
            let f = residual(&x);
            let mut jac = Matrix3::zeros();
            for j in 0..3 {
                let mut xp = x;
                xp[j] += 1e-7;
                jac.set_column(j, &((residual(&xp) - f) / 1e-7));
            }
            let Some(step) = jac.lu().solve(&f) else {
                break;
            };
            x -= step;
            if step.norm() < 1e-14 {
                break;
            }
        }
        Vector6::new(0.0, 0.0, x[0], x[1], x[2], 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ballast::BallastTank;

    #[test]
    fn forces_terms_vanish_at_rest_and_inverse_is_inverse() {
        let m = Model::new(Vessel::gunnerus()).unwrap();
        assert!((m.mass_matrix() * m.mass_matrix_inverse() - Matrix6::identity()).norm() < 1e-9);
        let f = m.forces(&State::default(), &Environment::CALM);
        assert_eq!(f.total(), Vector6::zeros());
    }

    #[test]
    fn ballast_equilibrium_balances_weight() {
        let mut v = Vessel::gunnerus();
        v.ballast_tanks.push(BallastTank {
            name: "fwd".into(),
            volume_m3: 20.0,
            fill: 1.0,
            position_m: [8.0, 0.0, 1.5],
        });
        let m = Model::new(v).unwrap();
        let eq = m.equilibrium();
        // sinkage ≈ W/(ρ g A_wp) = 20/232.2 m, bow down (θ < 0)
        assert!((eq[2] - 20.0 / 232.217_28).abs() < 1e-3, "{eq}");
        assert!(eq[4] < -1e-3 && eq[3].abs() < 1e-12);
        let mut s = State::at_rest(eq);
        s.eta = eq;
        let f = m.forces(&s, &Environment::CALM).total();
        assert!(f.norm() < 1e-6, "{f}");
    }

    #[test]
    fn current_only_moves_the_water_not_the_vessel_at_first() {
        // A vessel at rest in a current feels damping towards the current.
        let m = Model::new(Vessel::gunnerus()).unwrap();
        let env = Environment {
            current: crate::environment::Current {
                speed_m_s: 1.0,
                direction_rad: 0.0,
            },
            ..Environment::CALM
        };
        let d = m.derivative(&State::default(), &Command::default(), &env);
        assert!(
            d.nu[0] > 0.0,
            "the current drags the vessel north: {}",
            d.nu
        );
    }
}
