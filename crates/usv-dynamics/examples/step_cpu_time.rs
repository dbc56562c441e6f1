//! RK4 step cost measured in CPU time of this thread (from /proc/thread-self/schedstat), so
//! that a busy machine does not inflate it: `cargo run --release -p usv-dynamics --example
//! step_cpu_time`. The criterion bench (`cargo bench --bench simulation`) measures wall time.

use usv_dynamics::ballast::BallastTank;
use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::nalgebra::Vector6;
use usv_dynamics::simulate::{DEFAULT_DT_S, rk4_step};
use usv_dynamics::vessel::Vessel;

fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() {
    let mut vessel = Vessel::gunnerus();
    vessel.ballast_tanks.push(BallastTank {
        name: "fore peak".into(),
        volume_m3: 10.0,
        fill: 0.5,
        position_m: [11.0, 0.0, 1.2],
    });
    let model = Model::new(vessel).expect("valid");
    let mut s0 = State::at_rest(Vector6::new(0.0, 0.0, 0.02, 0.01, -0.003, 0.3));
    s0.nu = Vector6::new(5.0, -0.4, 0.01, 0.02, 0.005, 0.04);
    let f = model.vessel().thrusters[0].max_thrust_n;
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
    let steps = 2_000_000u64;
    for (label, env) in [
        ("all terms (current, wind, ballast)", env),
        (
            "calm water",
            EnvironmentSchedule::constant(Environment::CALM),
        ),
    ] {
        let mut s = s0;
        let (c0, w0) = (cpu_ns(), std::time::Instant::now());
        for k in 0..steps {
            s = rk4_step(
                &model,
                k as f64 * DEFAULT_DT_S,
                &s,
                &cmd,
                &env,
                DEFAULT_DT_S,
            );
        }
        let wall = w0.elapsed().as_nanos() as f64 / steps as f64;
        let cpu = cpu_ns().zip(c0).map(|(a, b)| (a - b) as f64 / steps as f64);
        std::hint::black_box(s);
        match cpu {
            Some(c) => println!(
                "{label}: {c:.0} ns CPU per RK4 step ({:.0}× real time at dt = 0.01 s), {wall:.0} ns wall",
                DEFAULT_DT_S * 1e9 / c
            ),
            None => println!("{label}: {wall:.0} ns wall per RK4 step"),
        }
    }
}
