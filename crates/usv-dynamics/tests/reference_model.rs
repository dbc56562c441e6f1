//! The model as simulated equals a straightforward reference formulation of the equations of
//! motion, written here from the public building blocks the way the thesis writes them:
//! C(ν) and D(ν_r) formed as matrices, J_Θ(η) as a 6×6 matrix, the relative wind angle from
//! atan2 and its sine and cosine from sin/cos, g_0 summed tank by tank, and the environment's
//! trigonometry evaluated at every call. The model's evaluation only reorders the arithmetic
//! (precomputed constants, vectors instead of matrices, trigonometry shared), so the two must
//! agree to floating-point rounding: 1e-12 relative to the size of the terms being summed.

use nalgebra::Vector6;
use proptest::prelude::*;
use usv_dynamics::ballast::{BallastTank, ballast_force};
use usv_dynamics::coriolis::coriolis_matrix;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::frames::{j_theta, rotation_zyx};
use usv_dynamics::model::{Command, Forces, Model, State};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::thruster::ThrusterState;
use usv_dynamics::vessel::Vessel;
use usv_dynamics::wind::{BlendermannType, WindParams};

const TOL: f64 = 1e-12;

/// Every force term, straight from the thesis' equations (see the module comment).
fn reference_forces(model: &Model, s: &State, env: &Environment) -> Forces {
    let v = model.vessel();
    let (eta, nu) = (&s.eta, &s.nu);
    let r = rotation_zyx(eta[3], eta[4], eta[5]);
    let (nu_r, current_inertia) = if env.current.speed_m_s != 0.0 {
        let vc = env.current.velocity_body(&r);
        let omega = nu.fixed_rows::<3>(3).into_owned();
        let vc_dot = -omega.cross(&vc);
        (
            nu - Vector6::new(vc.x, vc.y, vc.z, 0.0, 0.0, 0.0),
            v.added_mass() * Vector6::new(vc_dot.x, vc_dot.y, vc_dot.z, 0.0, 0.0, 0.0),
        )
    } else {
        (*nu, Vector6::zeros())
    };
    let thrust = v
        .thrusters
        .iter()
        .zip(s.thrusters.iter())
        .map(|(p, st)| p.force(st))
        .sum();
    let vw = r.transpose() * env.wind.velocity_ned();
    let (gamma, speed) = WindParams::relative_wind(nu[0], nu[1], vw.x, vw.y);
    let h = &v.hydrostatics;
    Forces {
        thrust,
        wind: v.wind.force(gamma, speed, v.hull.length_overall_m),
        current_inertia,
        coriolis_rigid_body: coriolis_matrix(&v.rigid_body_mass(), nu) * nu,
        coriolis_added_mass: coriolis_matrix(&v.added_mass(), &nu_r) * nu_r,
        damping: v.damping().matrix(&nu_r) * nu_r,
        restoring: v.restoring().force(eta),
        ballast: ballast_force(&v.ballast_tanks, h.water_density_kg_m3, h.gravity_m_s2, &r),
    }
}

fn terms(f: &Forces) -> [Vector6<f64>; 8] {
    [
        f.thrust,
        f.wind,
        f.current_inertia,
        f.coriolis_rigid_body,
        f.coriolis_added_mass,
        f.damping,
        f.restoring,
        f.ballast,
    ]
}

/// The reference derivative, and for each component of it the size of what was summed
/// (|M⁻¹| Σ|terms| for ν', |J_Θ| |ν| for η'): the scale that rounding is relative to.
fn reference_derivative(
    model: &Model,
    s: &State,
    cmd: &Command,
    env: &Environment,
) -> (State, State) {
    let f = reference_forces(model, s, env);
    let m_inv = model.mass_matrix_inverse();
    let j = j_theta(&s.eta);
    let mut d = State {
        eta: j * s.nu,
        nu: m_inv * f.total(),
        ..State::default()
    };
    let abs_terms: Vector6<f64> = terms(&f).iter().map(|t| t.abs()).sum();
    let mut scale = State {
        eta: j.abs() * s.nu.abs(),
        nu: m_inv.abs() * abs_terms,
        ..State::default()
    };
    for (i, p) in model.vessel().thrusters.iter().enumerate() {
        d.thrusters[i] = p.rates(&s.thrusters[i], &cmd.thrusters[i]);
        scale.thrusters[i] = ThrusterState {
            thrust_n: d.thrusters[i].thrust_n.abs(),
            angle_rad: d.thrusters[i].angle_rad.abs(),
        };
    }
    (d, scale)
}

fn flat(s: &State) -> Vec<f64> {
    let mut v: Vec<f64> = s.eta.iter().chain(s.nu.iter()).copied().collect();
    for t in &s.thrusters {
        v.extend([t.thrust_n, t.angle_rad]);
    }
    v
}

fn assert_close(what: &str, got: &[f64], want: &[f64], scale: &[f64]) {
    for (i, ((g, w), s)) in got.iter().zip(want).zip(scale).enumerate() {
        assert!(
            (g - w).abs() <= TOL * s.abs() + f64::MIN_POSITIVE,
            "{what}[{i}]: {g:e} vs reference {w:e} (scale {s:e})"
        );
    }
}

fn vessel(preset: usize, wind_type: usize, tanks: &[(f64, f64, f64, f64)]) -> Vessel {
    let mut v = if preset == 0 {
        Vessel::gunnerus()
    } else {
        Vessel::gunnerus_2019()
    };
    v.wind.vessel_type = BlendermannType::ALL[wind_type];
    for (k, &(fill, x, y, z)) in tanks.iter().enumerate() {
        v.ballast_tanks.push(BallastTank {
            name: format!("tank {k}"),
            volume_m3: 5.0 + 3.0 * k as f64,
            fill,
            position_m: [x, y, z],
        });
    }
    v
}

/// 0 often: no current, no wind, or a velocity component exactly zero are paths of their own.
fn or_zero(r: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => r]
}

fn state_strategy() -> impl Strategy<Value = State> {
    (
        prop::array::uniform6(-1.0..1.0f64),
        (
            or_zero(-8.0..8.0),
            or_zero(-3.0..3.0),
            or_zero(-0.5..0.5),
            or_zero(-0.3..0.3),
            or_zero(-0.2..0.2),
            or_zero(-0.3..0.3),
        ),
        prop::array::uniform8((-4e4..4e4f64, -3.2..3.2f64)),
    )
        .prop_map(|(e, (u, v, w, p, q, r), th)| {
            let mut s = State::at_rest(Vector6::new(
                500.0 * e[0],
                500.0 * e[1],
                0.5 * e[2],
                0.6 * e[3],
                0.3 * e[4],
                4.0 * e[5],
            ));
            s.nu = Vector6::new(u, v, w, p, q, r);
            for (t, (f, a)) in s.thrusters.iter_mut().zip(th) {
                *t = ThrusterState {
                    thrust_n: f,
                    angle_rad: a,
                };
            }
            s
        })
}

fn command_strategy() -> impl Strategy<Value = Command> {
    prop::array::uniform8((-6e4..6e4f64, -4.0..4.0f64)).prop_map(|th| {
        let mut c = Command::default();
        for (t, (f, a)) in c.thrusters.iter_mut().zip(th) {
            *t = ThrusterState {
                thrust_n: f,
                angle_rad: a,
            };
        }
        c
    })
}

fn environment_strategy() -> impl Strategy<Value = Environment> {
    (
        or_zero(0.0..2.0),
        -7.0..7.0f64,
        or_zero(0.0..25.0),
        -7.0..7.0f64,
    )
        .prop_map(|(vc, dc, vw, dw)| Environment {
            current: Current {
                speed_m_s: vc,
                direction_rad: dc,
            },
            wind: Wind {
                speed_m_s: vw,
                direction_from_rad: dw,
            },
        })
}

fn tanks_strategy() -> impl Strategy<Value = Vec<(f64, f64, f64, f64)>> {
    prop::collection::vec(
        (0.0..1.0f64, -14.0..14.0f64, -4.0..4.0f64, 0.0..3.0f64),
        0..3,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn forces_and_derivative_equal_the_reference(
        preset in 0..2usize,
        wind_type in 0..BlendermannType::ALL.len(),
        tanks in tanks_strategy(),
        s in state_strategy(),
        cmd in command_strategy(),
        env in environment_strategy(),
    ) {
        let model = Model::new(vessel(preset, wind_type, &tanks)).unwrap();
        let f = model.forces(&s, &env);
        let f_ref = reference_forces(&model, &s, &env);
        let names = ["thrust", "wind", "current_inertia", "coriolis_rigid_body",
            "coriolis_added_mass", "damping", "restoring", "ballast"];
        for ((name, t), t_ref) in names.iter().zip(terms(&f)).zip(terms(&f_ref)) {
            let scale = vec![t_ref.amax(); 6];
            assert_close(name, t.as_slice(), t_ref.as_slice(), &scale);
        }
        let d = model.derivative(&s, &cmd, &env);
        let (d_ref, scale) = reference_derivative(&model, &s, &cmd, &env);
        assert_close("derivative", &flat(&d), &flat(&d_ref), &flat(&scale));
    }

    #[test]
    fn rk4_step_equals_the_reference_rk4(
        tanks in tanks_strategy(),
        s in state_strategy(),
        cmd in command_strategy(),
        env in environment_strategy(),
        env2 in environment_strategy(),
        change in 0..3usize,
        dt in prop_oneof![3 => Just(0.01), 1 => Just(0.1), 1 => Just(0.25)],
    ) {
        let model = Model::new(vessel(0, 12, &tanks)).unwrap();
        let n = model.thruster_count();
        // the environment changes at the start, in the middle or at the end of the step
        let t_change = [0.0, 0.5 * dt, dt][change];
        let schedule = EnvironmentSchedule::new(vec![(0.0, env), (t_change, env2)]);
        let got = rk4_step(&model, 0.0, &s, &cmd, &schedule, dt);
        let stage = |s: &State, t: f64| reference_derivative(&model, s, &cmd, &schedule.at(t));
        let (k1, c1) = stage(&s, 0.0);
        let (k2, c2) = stage(&s.add_scaled(&k1, 0.5 * dt, n), 0.5 * dt);
        let (k3, c3) = stage(&s.add_scaled(&k2, 0.5 * dt, n), 0.5 * dt);
        let (k4, c4) = stage(&s.add_scaled(&k3, dt, n), dt);
        let want = s.rk4_combine([&k1, &k2, &k3, &k4], dt, n);
        // rounding relative to the state and to the increments that were summed; the stages
        // start from slightly different states, so the increments' own sensitivity
        // (≈ dt ∂f/∂x) adds a little: 10× the derivative's tolerance covers it.
        let increments = State::default().rk4_combine([&c1, &c2, &c3, &c4], 10.0 * dt, n);
        let scale: Vec<f64> = flat(&s)
            .iter()
            .zip(flat(&increments))
            .map(|(x, c)| x.abs() + c)
            .collect();
        assert_close("rk4 step", &flat(&got), &flat(&want), &scale);
    }
}

#[test]
fn the_reference_matches_at_the_bench_state_and_in_calm_water_at_rest() {
    let model = Model::new(vessel(0, 12, &[(0.5, 11.0, 0.0, 1.2)])).unwrap();
    let mut s = State::at_rest(Vector6::new(0.0, 0.0, 0.02, 0.01, -0.003, 0.3));
    s.nu = Vector6::new(5.0, -0.4, 0.01, 0.02, 0.005, 0.04);
    let cmd = Command::uniform(3e4, -0.3);
    for env in [
        Environment::CALM,
        Environment {
            current: Current {
                speed_m_s: 0.5,
                direction_rad: 1.0,
            },
            wind: Wind {
                speed_m_s: 10.0,
                direction_from_rad: 2.0,
            },
        },
    ] {
        let d = model.derivative(&s, &cmd, &env);
        let (d_ref, scale) = reference_derivative(&model, &s, &cmd, &env);
        assert_close("derivative", &flat(&d), &flat(&d_ref), &flat(&scale));
    }
    // at rest in calm water nothing acts but the ballast, exactly
    let calm = Model::new(Vessel::gunnerus()).unwrap();
    let f = calm.forces(&State::default(), &Environment::CALM);
    assert_eq!(f.total(), Vector6::zeros());
}
