//! Closed loop among moving targets: periodic replanning is stitched onto the plan in
//! force (a vessel that starts at rest still leaves, and arrives about when planned), and
//! a plan sailed among a crossing target, replanned from the target's state every period,
//! passes it clear of its hull.

use std::f64::consts::FRAC_PI_2;

use usv_engine::bundled::gunnerus_primitives;
use usv_engine::dynamics::{Model, Vessel};
use usv_engine::encounters::{AmongTraffic, Case, SuiteOptions, sail_among};
use usv_engine::follow::{FollowOptions, ReplanOptions, ReplanReason};

mod support;
use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_engine::{MapPose, PlanOptions, Planner, PlannerOptions};

fn open_water(side: u32) -> OccupancyMap {
    OccupancyMap::from_cells(
        side,
        side,
        1.0,
        Origin::new(0.0, 0.0),
        vec![Occupancy::Free; (side * side) as usize],
    )
    .unwrap()
}

fn north(x: f64, y: f64, speed_m_s: f64) -> MapPose {
    MapPose {
        x_m: x,
        y_m: y,
        heading_rad: FRAC_PI_2,
        speed_m_s,
    }
}

fn model() -> Model {
    Model::new(Vessel::gunnerus()).unwrap()
}

/// From rest to rest, replanning every 5 s: each replan starts on the plan's own lattice
/// states, so the vessel accelerates as planned instead of restarting from its measured
/// speed snapped to a speed level (from rest: 0, so it never left).
#[test]
fn periodic_replans_from_rest_are_stitched_and_the_vessel_arrives_on_time() {
    let map = open_water(300);
    let planner = Planner::new(
        map.clone(),
        gunnerus_primitives().unwrap(),
        &PlannerOptions::default(),
    )
    .unwrap();
    let (start, goal) = (north(150.0, 30.0, 0.0), north(150.0, 270.0, 0.0));
    let plan = planner
        .plan(&start, &goal, &PlanOptions::default())
        .unwrap();
    let options = FollowOptions {
        replan: Some(ReplanOptions {
            period_s: Some(5.0),
            ..ReplanOptions::default()
        }),
        ..FollowOptions::default()
    };
    let run = support::sail(&planner, &map, &plan, goal, &options).unwrap();
    let m = &run.metrics;
    assert!(m.arrived, "{m:?}");
    assert_eq!(m.collisions, 0);
    let periodic = run
        .replan_events
        .iter()
        .filter(|e| e.reason == ReplanReason::Periodic && e.found)
        .count();
    assert!(periodic >= 10, "{:?}", run.replan_events);
    // on open water the replans find the plan again: the arrival is the planned one
    let arrival = m.arrival_time_s.unwrap();
    assert!(
        (arrival - plan.duration_s).abs() < 0.1 * plan.duration_s,
        "arrived at {arrival} s, planned {} s",
        plan.duration_s
    );
    assert!(m.cross_track_max_m < 1.0, "{m:?}");
    // every stitched plan starts where the one before it was at the time: the schedule
    // does not jump back to rest
    for p in &run.plans[1..] {
        let first = p.poses[0];
        let before = run.plans[0]
            .poses
            .iter()
            .min_by(|a, b| {
                let d = |q: &[f64; 6]| (q[0] - first[0]).hypot(q[1] - first[1]);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert!(
            (first[4] - before[4]).abs() < 0.2,
            "a replan at {} s starts at {} m/s where the plan had {} m/s",
            p.from_t_s,
            first[4],
            before[4]
        );
    }
}

/// The suite's crossing in which we give way (a target from starboard), sailed in closed
/// loop with the suite's replanning (every 5 s, the target predicted from its state then):
/// no contact, and the hulls stay apart by most of the planner's passing distance.
#[test]
fn a_crossing_target_is_passed_clear_in_closed_loop() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/encounters");
    let case = Case::load(&dir.join("crossing_give_way.json")).unwrap();
    let map = OccupancyMap::load_ros_yaml(&case.map_path).unwrap();
    let planner = Planner::new(
        map.clone(),
        gunnerus_primitives().unwrap(),
        &PlannerOptions::default(),
    )
    .unwrap();
    let among = AmongTraffic::default();
    let options = SuiteOptions {
        closed_loop: true,
        ..SuiteOptions::default()
    };
    let plan = planner
        .plan_in_traffic(
            &case.start,
            &case.goal,
            &case.prediction_at(0.0),
            0.0,
            &PlanOptions::default(),
        )
        .unwrap()
        .path;
    let sailed = sail_among(&case, &planner, &among, &model(), &map, &options, &plan).unwrap();
    let r = &sailed.result;
    assert!(sailed.run.metrics.arrived, "{:?}", sailed.run.metrics);
    assert_eq!(sailed.run.metrics.collisions, 0);
    assert_eq!(r.collisions, 0, "{r:?}");
    assert!(r.replans >= 20, "{r:?}");
    let hulls = r.metrics.min_hull_distance_m;
    let kept = case.truth.options.min_passing_distance_m;
    assert!(
        hulls > 0.8 * kept,
        "hulls {hulls} m apart, planned ≥ {kept} m"
    );
}
