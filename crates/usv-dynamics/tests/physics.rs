//! Physics tests of the assembled 6-DOF model: each asserts a law or a prediction that an
//! error in a term would break.

use nalgebra::{Matrix3, Vector6};
use usv_dynamics::ballast::BallastTank;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::thruster::ThrusterState;
use usv_dynamics::vessel::Vessel;

fn calm() -> EnvironmentSchedule {
    EnvironmentSchedule::constant(Environment::CALM)
}

fn run(
    model: &Model,
    mut s: State,
    cmd: &Command,
    env: &EnvironmentSchedule,
    dt: f64,
    seconds: f64,
) -> State {
    let n = (seconds / dt).round() as usize;
    for k in 0..n {
        s = rk4_step(model, k as f64 * dt, &s, cmd, env, dt);
    }
    s
}

fn assert_stays(model: &Model, eq: Vector6<f64>) {
    let s = run(
        model,
        State::at_rest(eq),
        &Command::default(),
        &calm(),
        0.01,
        3600.0,
    );
    for i in 0..3 {
        assert!(
            (s.eta[i] - eq[i]).abs() < 1e-3,
            "position {i} drifted: {} vs {}",
            s.eta[i],
            eq[i]
        );
        assert!(
            (s.eta[i + 3] - eq[i + 3]).abs() < 1e-4,
            "angle {i} drifted: {} vs {}",
            s.eta[i + 3],
            eq[i + 3]
        );
    }
}

#[test]
fn at_rest_the_vessel_stays_at_its_hydrostatic_equilibrium_for_an_hour() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    assert_eq!(model.equilibrium(), Vector6::zeros());
    assert_stays(&model, Vector6::zeros());
    // with a ballast tank forward the equilibrium sinks and trims by the bow; starting there
    // the vessel must stay (η = 0 is then not an equilibrium)
    let mut v = Vessel::gunnerus();
    v.ballast_tanks.push(BallastTank {
        name: "fore peak".into(),
        volume_m3: 15.0,
        fill: 0.8,
        position_m: [11.0, 0.0, 1.2],
    });
    let model = Model::new(v).unwrap();
    let eq = model.equilibrium();
    assert!(eq[2] > 0.04 && eq[4] < -1e-3, "{eq}");
    assert_stays(&model, eq);
    let moved = run(
        &model,
        State::at_rest(Vector6::zeros()),
        &Command::default(),
        &calm(),
        0.01,
        60.0,
    );
    assert!(
        (moved.eta[2] - eq[2]).abs() < 0.2 * eq[2],
        "from η = 0 it settles to the equilibrium"
    );
}

#[test]
fn free_decay_never_gains_mechanical_energy() {
    // Kinetic energy alone trades with the restoring potential (heave, roll, pitch), so the
    // conserved-or-decaying quantity is E = ½ νᵀ M ν + U(η). C_RB and C_A do no work,
    // D(ν_r) is dissipative and the air drag opposes the motion.
    for vessel in [Vessel::gunnerus(), Vessel::gunnerus_2019()] {
        let name = vessel.name.clone();
        let mut v = vessel;
        if name == "gunnerus-2019" {
            // the published linear damping of the lengthened hull is not symmetric (its
            // sway/yaw lift terms can feed energy): test the dissipative part
            for i in 0..6 {
                for j in 0..6 {
                    if i != j {
                        v.hydrodynamics.linear_damping[i][j] = 0.0;
                    }
                }
            }
        }
        let model = Model::new(v).unwrap();
        let mut s = State::at_rest(Vector6::new(0.0, 0.0, 0.05, 0.03, 0.004, 0.0));
        s.nu = Vector6::new(4.0, 0.6, 0.05, 0.04, 0.01, 0.06);
        let energy =
            |s: &State| model.kinetic_energy(&s.nu) + model.restoring().potential_energy(&s.eta);
        let e0 = energy(&s);
        let mut e_prev = e0;
        let env = calm();
        let dt = 0.01;
        for k in 0..30_000 {
            s = rk4_step(&model, k as f64 * dt, &s, &Command::default(), &env, dt);
            let e = energy(&s);
            assert!(
                e <= e_prev + 1e-9 * e0,
                "{name}: energy rose at step {k}: {e_prev} → {e}"
            );
            e_prev = e;
        }
        assert!(
            e_prev < 0.5 * e0,
            "{name}: damping removed energy: {e_prev} of {e0}"
        );
    }
}

#[test]
fn without_damping_coriolis_does_no_work() {
    // Remove every dissipative term (D, air drag): then ½ νᵀ M ν changes only by the work of
    // the restoring forces, d/dt(½ νᵀ M ν) = −ν·g(η), because C_RB(ν) and C_A(ν) are
    // skew-symmetric. (Fossen's g(η) is not exactly a gradient in Euler coordinates while
    // the vessel yaws, so its work is integrated here rather than taken from a potential.)
    for vessel in [Vessel::gunnerus(), Vessel::gunnerus_2019()] {
        let mut v = vessel;
        v.hydrodynamics.linear_damping = [[0.0; 6]; 6];
        v.hydrodynamics.quadratic_damping = [0.0; 6];
        v.wind.air_density_kg_m3 = 0.0;
        let name = v.name.clone();
        let model = Model::new(v).unwrap();
        let mut s = State::at_rest(Vector6::new(0.0, 0.0, 0.05, 0.03, 0.005, 0.0));
        s.nu = Vector6::new(4.0, 0.6, 0.05, 0.02, 0.01, 0.06);
        let power = |s: &State| s.nu.dot(&model.forces(s, &Environment::CALM).restoring);
        let e0 = model.kinetic_energy(&s.nu);
        let env = calm();
        let dt = 0.01;
        let (mut work, mut p0, mut worst) = (0.0, power(&s), 0.0f64);
        for k in 0..6_000 {
            s = rk4_step(&model, k as f64 * dt, &s, &Command::default(), &env, dt);
            let p1 = power(&s);
            work += 0.5 * dt * (p0 + p1);
            p0 = p1;
            worst = worst.max((model.kinetic_energy(&s.nu) + work - e0).abs() / e0);
        }
        eprintln!("{name}: energy balance error {worst:.2e}");
        assert!(worst < 5e-6, "{name}: energy balance error {worst:.2e}");
        assert!(s.eta[5].abs() > 0.5, "{name}: the vessel did turn");
    }
}

#[test]
fn roll_decay_has_the_predicted_natural_period() {
    for vessel in [Vessel::gunnerus(), Vessel::gunnerus_2019()] {
        let model = Model::new(vessel.clone()).unwrap();
        // prediction: M ẍ + G x = 0 with surge, sway and yaw free (no stiffness); eliminate
        // them: M̃ = M_ss − M_sf M_ff⁻¹ M_fs over (heave, roll, pitch); roll decouples.
        let m = model.mass_matrix();
        let free = [0usize, 1, 5];
        let mff = Matrix3::from_fn(|i, j| m[(free[i], free[j])]);
        let mf4 = nalgebra::Vector3::from_fn(|i, _| m[(free[i], 3)]);
        let m44 = m[(3, 3)] - (mf4.transpose() * mff.try_inverse().unwrap() * mf4)[(0, 0)];
        let g44 = model.restoring().linear_matrix()[(3, 3)];
        let predicted = 2.0 * std::f64::consts::PI * (m44 / g44).sqrt();

        let mut s = State::at_rest(Vector6::new(0.0, 0.0, 0.0, 0.02, 0.0, 0.0));
        let env = calm();
        let dt = 0.01;
        let mut crossings = Vec::new();
        let mut t = 0.0;
        while t < 8.0 * predicted {
            let prev = s;
            s = rk4_step(&model, t, &s, &Command::default(), &env, dt);
            t += dt;
            if prev.eta[3] < 0.0 && s.eta[3] >= 0.0 {
                crossings.push(t - dt + dt * (-prev.eta[3]) / (s.eta[3] - prev.eta[3]));
            }
        }
        assert!(
            crossings.len() >= 4,
            "{}: roll must oscillate: {crossings:?}",
            vessel.name
        );
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let err = (period - predicted).abs() / predicted;
        eprintln!(
            "{}: roll period {period:.4} s, predicted {predicted:.4} s ({:.2} %)",
            vessel.name,
            100.0 * err
        );
        assert!(
            err < 0.05,
            "{}: roll period {period:.3} s vs predicted {predicted:.3} s",
            vessel.name
        );
    }
}

fn force_balance_speed(model: &Model) -> f64 {
    // the speed at which full thrust equals hull + air resistance (bisection on the model's
    // own force terms at pure surge)
    let thrust = model.max_total_thrust_n();
    let resistance = |u: f64| {
        let s = State {
            nu: Vector6::new(u, 0.0, 0.0, 0.0, 0.0, 0.0),
            ..State::default()
        };
        let f = model.forces(&s, &Environment::CALM);
        f.damping[0] - f.wind[0]
    };
    let (mut lo, mut hi) = (0.0, 50.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if resistance(mid) < thrust {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

#[test]
fn full_thrust_converges_to_the_top_speed() {
    for vessel in [Vessel::gunnerus(), Vessel::gunnerus_2019()] {
        let model = Model::new(vessel.clone()).unwrap();
        let n = model.thruster_count();
        let mut cmd = Command::default();
        for (i, p) in vessel.thrusters.iter().enumerate() {
            cmd.thrusters[i] = ThrusterState {
                thrust_n: 2.0 * p.max_thrust_n,
                angle_rad: 0.0,
            }; // clamped
        }
        let s = run(&model, State::default(), &cmd, &calm(), 0.01, 900.0);
        assert!(
            s.thrusters[..n]
                .iter()
                .all(|t| (t.thrust_n - vessel.thrusters[0].max_thrust_n).abs() < 1e-6)
        );
        let expect = force_balance_speed(&model);
        assert!(
            (s.nu[0] - expect).abs() / expect < 2e-3,
            "{}: {} vs {expect}",
            vessel.name,
            s.nu[0]
        );
        assert!(
            s.nu[1].abs() < 1e-9 && s.nu[5].abs() < 1e-9,
            "straight ahead stays straight"
        );
        if vessel.name == "gunnerus" {
            let kn = s.nu[0] / (1852.0 / 3600.0);
            assert!(
                (kn - 12.6).abs() / 12.6 < 0.03,
                "calibrated top speed {kn} kn"
            );
        }
    }
}

/// The end state of a smooth manoeuvre (a steady turn at 20° azimuth steered to 28°)
/// integrated with step `dt`.
fn manoeuvre(model: &Model, start: &State, dt: f64) -> (State, bool) {
    let f = model.vessel().thrusters[0].max_thrust_n;
    let cmd = Command::uniform(f, -28f64.to_radians());
    let env = calm();
    let mut s = *start;
    let mut signs_kept = true;
    let n = (30.0 / dt).round() as usize;
    for k in 0..n {
        s = rk4_step(model, k as f64 * dt, &s, &cmd, &env, dt);
        signs_kept &= s.nu[0] > 0.0 && s.nu[1] < 0.0 && s.nu[5] > 0.0;
    }
    (s, signs_kept)
}

#[test]
fn rk4_converges_at_fourth_order() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let f = model.vessel().thrusters[0].max_thrust_n;
    // a steady starboard turn at 20° azimuth as the start
    let mut start = State {
        nu: Vector6::new(4.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ..State::default()
    };
    for t in start.thrusters.iter_mut() {
        *t = ThrusterState {
            thrust_n: f,
            angle_rad: -20f64.to_radians(),
        };
    }
    let start = run(
        &model,
        start,
        &Command::uniform(f, -20f64.to_radians()),
        &calm(),
        0.01,
        300.0,
    );
    let (reference, ok) = manoeuvre(&model, &start, 0.1 / 16.0);
    // the manoeuvre must stay smooth: |v|v and |r|r never cross zero, the azimuth slews
    // below its rate limit (8°/s < 10°/s)
    assert!(
        ok,
        "the test manoeuvre crossed a kink of the quadratic damping"
    );
    let err = |dt: f64| {
        let (s, _) = manoeuvre(&model, &start, dt);
        (s.eta - reference.eta).fixed_rows::<2>(0).norm()
    };
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    let (r1, r2) = (e1 / e2, e2 / e3);
    eprintln!("RK4 errors {e1:.3e} {e2:.3e} {e3:.3e}, ratios {r1:.2} {r2:.2}");
    assert!(e1 > 1e-9, "the error must be measurable: {e1}");
    assert!(
        (12.0..20.0).contains(&r1) && (12.0..20.0).contains(&r2),
        "error ratios {r1:.2}, {r2:.2} (errors {e1:.3e} {e2:.3e} {e3:.3e})"
    );
}

#[test]
fn a_vessel_left_in_a_current_drifts_with_it() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    // heading north, current 0.5 m/s towards the east: the vessel ends up moving east with
    // the water (ν_r → 0), so the damping no longer acts
    let env = EnvironmentSchedule::constant(Environment {
        current: Current {
            speed_m_s: 0.5,
            direction_rad: std::f64::consts::FRAC_PI_2,
        },
        ..Environment::CALM
    });
    let s = run(
        &model,
        State::default(),
        &Command::default(),
        &env,
        0.05,
        300.0,
    );
    let ned =
        usv_dynamics::frames::rotation_zyx(s.eta[3], s.eta[4], s.eta[5]) * s.nu.fixed_rows::<3>(0);
    assert!(
        (ned.y - 0.5).abs() < 0.01 && ned.x.abs() < 0.01,
        "NED velocity {ned}"
    );
}

#[test]
fn a_beam_wind_pushes_the_vessel_downwind_and_heels_it() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    // heading north, wind from the west (blowing east, i.e. to starboard)
    let env = EnvironmentSchedule::constant(Environment {
        wind: Wind {
            speed_m_s: 15.0,
            direction_from_rad: -std::f64::consts::FRAC_PI_2,
        },
        ..Environment::CALM
    });
    let s = run(
        &model,
        State::default(),
        &Command::default(),
        &env,
        0.05,
        60.0,
    );
    assert!(s.eta[1] > 1.0, "moves east: {}", s.eta[1]);
    assert!(s.nu[1] > 0.0);
    // heel: the wind acts above the waterline towards starboard → starboard down (φ > 0)
    // in the mean (roll oscillates around it)
    let mut mean = 0.0;
    let mut st = s;
    for k in 0..2000 {
        st = rk4_step(
            &model,
            60.0 + k as f64 * 0.01,
            &st,
            &Command::default(),
            &env,
            0.01,
        );
        mean += st.eta[3] / 2000.0;
    }
    assert!(mean > 0.0, "mean heel {mean}");
}

#[test]
fn scheduled_environment_switches_on_time() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let env = EnvironmentSchedule::new(vec![
        (0.0, Environment::CALM),
        (
            30.0,
            Environment {
                current: Current {
                    speed_m_s: 1.0,
                    direction_rad: 0.0,
                },
                ..Environment::CALM
            },
        ),
    ]);
    let s = run(
        &model,
        State::default(),
        &Command::default(),
        &env,
        0.05,
        30.0,
    );
    assert_eq!(s.eta[0], 0.0, "calm before 30 s");
    let s = run(
        &model,
        State::default(),
        &Command::default(),
        &env,
        0.05,
        60.0,
    );
    assert!(s.eta[0] > 0.5, "drifts north after 30 s: {}", s.eta[0]);
}
