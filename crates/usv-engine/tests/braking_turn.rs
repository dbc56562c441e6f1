//! A crossing plan that once ran ashore when sailed: in a port turn that brakes to a pivot
//! (at about 200 s) the aft azimuths followed their force round to 166°, and when the
//! force crossed astern the allocation's nearest allowed direction was a 2.6 rad swing
//! away, with the thrust nil for 4 s while the hull drifted onto the shore (3.7 m off the
//! path, one contact). The allocation now keeps the pods within ±135° of ahead and meets a
//! force that swings aft with reverse thrust.

use usv_engine::follow::FollowOptions;
use usv_engine::{MapPose, PlanOptions};

mod support;

#[test]
fn the_braking_turn_of_the_crossing_is_sailed_without_contact() {
    let crossing = support::crossing();
    let planner = &crossing.planner;
    // `usv plan --start 263.5,609.5,-105 --goal 169.5,265.5,-105` on the bundled crossing
    let heading = (-105f64).to_radians();
    let start = MapPose::at_rest(263.5, 609.5, heading);
    let goal = MapPose::at_rest(169.5, 265.5, heading);
    let plan = planner
        .plan(&start, &goal, &PlanOptions::default())
        .unwrap();
    // the plan that collided: 274.8 s, 398.6 m
    assert!(
        (plan.duration_s - 274.77).abs() < 0.01 && (plan.length_m - 398.6).abs() < 0.1,
        "{} s, {} m",
        plan.duration_s,
        plan.length_m
    );
    let run = support::sail(
        planner,
        &crossing.map,
        &plan,
        goal,
        &FollowOptions::default(),
    )
    .unwrap();
    let m = &run.metrics;
    assert!(m.arrived, "{m:?}");
    assert_eq!(m.collisions, 0, "{m:?}");
    // the hull kept clear of the shore by more than a metre (it touched it before), and the
    // largest excursion is the S-bend's at about 80 s (2.4 m), not the braking turn's 3.7 m
    assert!(m.min_clearance_m > 1.0, "{m:?}");
    assert!(m.cross_track_max_m < 3.0, "{m:?}");
    assert!(m.cross_track_rms_m < 1.5, "{m:?}");
}
