//! Set-up the engine's tests share: the bundled crossing ready to plan on, and sailing a
//! plan with default replanning options and the Gunnerus model.

#![allow(dead_code)] // each test file uses a part

use usv_engine::dynamics::{Model, Vessel};
use usv_engine::follow::{self, FollowOptions, FollowRun};
use usv_engine::lattice::map::OccupancyMap;
use usv_engine::{MapPose, PlanOptions, PlannedPath, Planner, PlannerOptions, bundled};

/// The bundled Limfjord crossing: its planner (default options), the map as given, and
/// the scenario's start and goal.
pub struct Crossing {
    pub planner: Planner,
    pub map: OccupancyMap,
    pub start: MapPose,
    pub goal: MapPose,
}

pub fn crossing() -> Crossing {
    let scenario = bundled::crossing().unwrap();
    let map = scenario.map.clone();
    let planner = Planner::new(
        scenario.map,
        scenario.primitives,
        &PlannerOptions::default(),
    )
    .unwrap();
    Crossing {
        planner,
        map,
        start: scenario.start,
        goal: scenario.goal,
    }
}

/// Sails `plan` (made by `planner` towards `goal`) on `map` with the Gunnerus model.
pub fn sail(
    planner: &Planner,
    map: &OccupancyMap,
    plan: &PlannedPath,
    goal: MapPose,
    options: &FollowOptions,
) -> usv_engine::Result<FollowRun> {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    follow::sail_planned(
        &model,
        planner,
        &PlannerOptions::default(),
        &PlanOptions::default(),
        plan,
        goal,
        map,
        options,
    )
}
