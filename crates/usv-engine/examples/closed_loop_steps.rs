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

use usv_engine::dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_engine::dynamics::follower::{Follower, FollowerConfig, TrolleyConfig};
use usv_engine::dynamics::model::{Model, State};
use usv_engine::dynamics::simulate::{DEFAULT_DT_S, rk4_step};
use usv_engine::dynamics::{Vessel, guidance::path::ReferencePath};
use usv_engine::follow::{reference_path_of, to_ned};
use usv_engine::{PlanOptions, Planner, PlannerOptions, bundled};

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
    let scenario = bundled::crossing()?;
    let map = scenario.map.clone();
    let planner = Planner::new(
        scenario.map,
        scenario.primitives,
        &PlannerOptions::default(),
    )?;
    let plan = planner.plan(&scenario.start, &scenario.goal, &PlanOptions::default())?;
    let model = Model::new(Vessel::gunnerus())?;
    let path: Arc<ReferencePath> = Arc::new(reference_path_of(&plan.poses, &map)?);
    let env = EnvironmentSchedule::constant(Environment {
        wind: Wind {
            speed_m_s: 10.0,
            direction_from_rad: 4.0,
        },
        current: Current {
            speed_m_s: 0.5,
            direction_rad: 1.0,
        },
    });
    let first = plan.poses[0];
    let (n, e, psi) = to_ned(first.x_m, first.y_m, first.heading_rad);
    let mut start = State::at_rest(model.equilibrium());
    start.eta[0] = n;
    start.eta[1] = e;
    start.eta[5] = psi;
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
