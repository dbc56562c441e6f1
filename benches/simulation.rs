//! Simulation speed of the full 6-DOF model: one RK4 step (4 evaluations of every term:
//! rigid-body and added-mass Coriolis, damping, restoring, ballast, thrusters, wind, current)
//! and a 100 s run at the default dt = 0.01 s. Target: ≤ 0.8 µs per step (0.7 µs aimed for),
//! so that the closed loop with guidance and control (≈ 0.1–0.2 µs) stays within 1 µs per
//! step, i.e. ≥ 10 000× real time on one core.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use usv_dynamics::ballast::BallastTank;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::nalgebra::Vector6;
use usv_dynamics::simulate::{DEFAULT_DT_S, rk4_step};
use usv_dynamics::vessel::Vessel;

fn setup() -> (Model, State, Command, EnvironmentSchedule) {
    let mut vessel = Vessel::gunnerus();
    // one ballast tank so that g_0 is evaluated as well
    vessel.ballast_tanks.push(BallastTank {
        name: "fore peak".into(),
        volume_m3: 10.0,
        fill: 0.5,
        position_m: [11.0, 0.0, 1.2],
    });
    let model = Model::new(vessel).expect("valid preset");
    let mut s = State::at_rest(Vector6::new(0.0, 0.0, 0.02, 0.01, -0.003, 0.3));
    s.nu = Vector6::new(5.0, -0.4, 0.01, 0.02, 0.005, 0.04);
    let f = model.vessel().thrusters[0].max_thrust_n;
    for t in s.thrusters.iter_mut().take(model.thruster_count()) {
        t.thrust_n = 0.8 * f;
        t.angle_rad = -0.2;
    }
    let cmd = Command::uniform(f, -0.3);
    let env = EnvironmentSchedule::constant(Environment {
        current: Current {
            speed_m_s: 0.5,
            direction_rad: 1.0,
        },
        wind: Wind {
            speed_m_s: 10.0,
            direction_from_rad: 2.0,
        },
    });
    (model, s, cmd, env)
}

fn bench(c: &mut Criterion) {
    let (model, s, cmd, env) = setup();
    let mut g = c.benchmark_group("simulation");
    g.measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(1));
    g.bench_function("rk4_step_6dof", |b| {
        let mut st = s;
        let mut t = 0.0;
        b.iter(|| {
            st = rk4_step(
                black_box(&model),
                t,
                black_box(&st),
                black_box(&cmd),
                &env,
                DEFAULT_DT_S,
            );
            t += DEFAULT_DT_S;
            if st.eta[0] > 1e4 {
                st = s;
            }
        });
    });
    g.bench_function("derivative_6dof", |b| {
        let e = env.at(0.0);
        b.iter(|| model.derivative(black_box(&s), black_box(&cmd), black_box(&e)));
    });
    let steps = (100.0 / DEFAULT_DT_S) as u64;
    g.throughput(Throughput::Elements(steps));
    g.sample_size(20);
    g.bench_function("simulate_100s_dt_0.01", |b| {
        b.iter(|| {
            let mut st = s;
            for k in 0..steps {
                st = rk4_step(
                    &model,
                    k as f64 * DEFAULT_DT_S,
                    &st,
                    &cmd,
                    &env,
                    DEFAULT_DT_S,
                );
            }
            black_box(st)
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
