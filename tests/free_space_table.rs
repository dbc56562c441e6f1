//! The shipped sets carry their free-space heuristic table, the map planner uses it exactly
//! when it belongs to its lattice and cost model, and with it A* (ε = 1) finds paths of the
//! same cost as without it, expanding fewer states in total.

use usv_engine::cost::sbpl_costs;
use usv_engine::files as primitive_files;
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};
use usv_lattice::map::OccupancyMap;
use usv_lattice::primitive::PrimitiveSet;
use usv_lattice::search::CostModel;

mod support;
use support::{data, pose};

fn shipped(name: &str) -> PrimitiveSet {
    primitive_files::read_file(&data(&format!("primitives/{name}.usvp")), None).unwrap()
}

#[test]
fn the_shipped_sets_carry_a_table_the_planner_takes_only_for_its_own_costs() {
    for (name, map) in [("gunnerus", "canal"), ("thesis", "thesis_scene")] {
        let set = shipped(name);
        let table = set.free_space.clone().expect("shipped with a table");
        assert_eq!(
            u32::try_from(table.radius()).unwrap(),
            set.spec.heuristic.free_space_radius()
        );
        let map = OccupancyMap::load_ros_yaml(data(&format!("maps/{map}.yaml"))).unwrap();
        let planner = Planner::new(map.clone(), set.clone(), &PlannerOptions::default()).unwrap();
        assert!(planner.free_space_table().is_some(), "{name}");
        // SBPL's cost rule or a curvature penalty price the edges otherwise: no table.
        let sbpl = Planner::with_cost_model(map.clone(), set.clone(), 0.0, &sbpl_costs(&set, 2.0));
        assert!(sbpl.unwrap().free_space_table().is_none(), "{name}");
        let penalised = CostModel {
            curvature_weight: 10.0,
            ..CostModel::default()
        };
        let planner = Planner::with_cost_model(map.clone(), set.clone(), 0.0, &penalised).unwrap();
        assert!(planner.free_space_table().is_none(), "{name}");
        // A set whose primitives changed after generation: its table no longer fits.
        let mut edited = set.clone();
        edited.primitives[0].cost *= 1.5;
        let planner = Planner::new(map, edited, &PlannerOptions::default()).unwrap();
        assert!(planner.free_space_table().is_none(), "{name}");
    }
}

#[test]
fn the_table_keeps_plans_optimal_and_saves_expansions() {
    type Case = (&'static str, &'static str, Vec<(MapPose, MapPose)>);
    let cases: [Case; 2] = [
        (
            "thesis",
            "thesis_scene",
            vec![
                (pose(400.0, 150.0, 90.0), pose(300.0, 450.0, 90.0)),
                (pose(400.0, 150.0, 90.0), pose(300.0, 450.0, 270.0)),
                (pose(300.0, 450.0, 180.0), pose(400.0, 150.0, 0.0)),
                (pose(400.0, 150.0, 90.0), pose(420.0, 170.0, 225.0)),
            ],
        ),
        (
            "gunnerus",
            "limfjord_crossing",
            vec![
                (pose(300.0, 140.0, 90.0), pose(520.0, 560.0, 90.0)),
                (pose(300.0, 140.0, 90.0), pose(520.0, 560.0, 180.0)),
                (pose(300.0, 140.0, 90.0), pose(330.0, 200.0, 270.0)),
            ],
        ),
    ];
    for (name, map, queries) in cases {
        let with_set = shipped(name);
        let mut without_set = with_set.clone();
        without_set.free_space = None;
        let map = OccupancyMap::load_ros_yaml(data(&format!("maps/{map}.yaml"))).unwrap();
        let with = Planner::new(map.clone(), with_set, &PlannerOptions::default()).unwrap();
        let without = Planner::new(map, without_set, &PlannerOptions::default()).unwrap();
        assert!(with.free_space_table().is_some() && without.free_space_table().is_none());
        let (mut expanded_with, mut expanded_without) = (0, 0);
        for (start, goal) in &queries {
            // Zero goal tolerance: one goal state, so the table applies.
            let options = PlanOptions::default();
            let a = without.plan(start, goal, &options).unwrap();
            let b = with.plan(start, goal, &options).unwrap();
            assert!(
                (a.cost - b.cost).abs() <= 1e-9 * a.cost,
                "{name} {start:?} → {goal:?}: {} with the table, {} without",
                b.cost,
                a.cost
            );
            expanded_with += b.expansions;
            expanded_without += a.expansions;
        }
        assert!(
            expanded_with < expanded_without,
            "{name}: {expanded_with} expansions with the table, {expanded_without} without"
        );
    }
}
