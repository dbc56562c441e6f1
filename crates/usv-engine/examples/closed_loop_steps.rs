//! Steps the closed loop of `cargo bench --bench closed_loop` (`follower_step/*`: the
//! bundled crossing's plan, 10 m/s wind and 0.5 m/s current, dt = 0.01 s) a given number of
//! times, for an instruction count: the steps run in `run_steps`, which callgrind can be
//! told to count alone.
//!
//! ```sh
//! cargo build --release -p usv-engine --example closed_loop_steps
//! valgrind --tool=callgrind --toggle-collect='*run_steps*' \
//!     target/release/examples/closed_loop_steps 20000 alos
//! ```
//!
//! The instructions per step are the collected total over the steps (the follower's set-up
//! and the plan are not counted).

use std::hint::black_box;
use std::sync::Arc;

use usv_engine::dynamics::environment::EnvironmentSchedule;
use usv_engine::dynamics::follower::{Follower, FollowerConfig, TrolleyConfig};
use usv_engine::dynamics::model::{Model, State};
use usv_engine::dynamics::simulate::{DEFAULT_DT_S, rk4_step};

// The bench reads the planner and the plan too.
#[allow(dead_code)]
#[path = "../../../benches/support/crossing_loop.rs"]
mod crossing_loop;

use crossing_loop::{CrossingLoop, crossing_loop};

/// `steps` closed-loop steps from `start`; returns the last state.
#[inline(never)]
fn run_steps(
    model: &Model,
    follower: &mut dyn Follower,
    env: &EnvironmentSchedule,
    start: State,
    steps: u64,
) -> State {
    let mut s = start;
    for k in 0..steps {
        let t = k as f64 * DEFAULT_DT_S;
        let cmd = follower.command(t, black_box(&s));
        s = rk4_step(model, t, &s, &cmd, env, DEFAULT_DT_S);
    }
    s
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).map_or(Ok(20_000), |a| a.parse())?;
    let controller = args.get(2).map_or("alos", String::as_str);
    let CrossingLoop {
        model,
        path,
        env,
        start,
        ..
    } = crossing_loop()?;
    let config = match controller {
        "alos" => FollowerConfig::default(),
        "trolley-pid" => {
            FollowerConfig::TrolleyPid(TrolleyConfig::scaled(model.vessel().hull.length_overall_m))
        }
        other => return Err(format!("controller {other:?}: alos or trolley-pid").into()),
    };
    let mut follower = config.build(&model, Arc::clone(&path), DEFAULT_DT_S, &start)?;
    let end = run_steps(&model, follower.as_mut(), &env, start, steps);
    println!(
        "{steps} steps ({controller}): ended at north {:.3} m, east {:.3} m, heading {:.6} rad",
        end.eta[0], end.eta[1], end.eta[5]
    );
    Ok(())
}
