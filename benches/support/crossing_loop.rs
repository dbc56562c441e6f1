//! The closed loop that `benches/closed_loop.rs` times and the engine's `closed_loop_steps`
//! example counts instructions of: the bundled crossing planned with its shipped set, the
//! Gunnerus at rest on the plan's first pose, 10 m/s wind from 4 rad and 0.5 m/s current
//! towards 1 rad.

use std::error::Error;
use std::sync::Arc;

use usv_engine::dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_engine::dynamics::model::{Model, State};
use usv_engine::dynamics::{Vessel, guidance::path::ReferencePath};
use usv_engine::follow::{reference_path_of, to_ned};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::{MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions, bundled};

/// Everything a closed-loop step needs, and the plan and planner it came from.
pub struct CrossingLoop {
    pub planner: Planner,
    pub plan: PlannedPath,
    pub map: OccupancyMap,
    pub goal: MapPose,
    pub model: Model,
    pub path: Arc<ReferencePath>,
    pub env: EnvironmentSchedule,
    pub start: State,
}

pub fn crossing_loop() -> Result<CrossingLoop, Box<dyn Error>> {
    let scenario = bundled::crossing()?;
    let map = scenario.map.clone();
    let planner = Planner::new(
        scenario.map,
        scenario.primitives,
        &PlannerOptions::default(),
    )?;
    let plan = planner.plan(&scenario.start, &scenario.goal, &PlanOptions::default())?;
    let model = Model::new(Vessel::gunnerus())?;
    let path = Arc::new(reference_path_of(&plan.poses, &map)?);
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
    Ok(CrossingLoop {
        planner,
        plan,
        map,
        goal: scenario.goal,
        model,
        path,
        env,
        start,
    })
}
