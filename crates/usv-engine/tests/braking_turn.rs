//! A crossing plan that once ran ashore when sailed: in a port turn that brakes to a pivot
//! (at about 200 s) the aft azimuths followed their force round to 166°, and when the
//! force crossed astern the allocation's nearest allowed direction was a 2.6 rad swing
//! away, with the thrust nil for 4 s while the hull drifted onto the shore (3.7 m off the
//! path, one contact). The allocation now keeps the pods within ±135° of ahead and meets a
//! force that swings aft with reverse thrust (checked against the old allocation on the
//! plan of that time, 274.8 s and 398.6 m, which then sailed 2.40 m off at most).
//!
//! The shipped set now turns at 35 % of the model's sustained curvature at 2 m/s (50 %
//! before), so the crossing's plan is 321.2 s and 400.0 m, with the same braking port turn
//! into the pivot; sailed, it must now stay inside the planning margin (3 m) as well.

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
    // the plan this test sails (the gentler set's): 321.2 s, 400.0 m
    assert!(
        (plan.duration_s - 321.24).abs() < 0.01 && (plan.length_m - 400.0).abs() < 0.1,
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
    // the hull kept clear of the shore by more than a metre (it touched it once), and the
    // vessel stayed inside the margin its plan was checked with (1.49 m off at most)
    assert!(m.min_clearance_m > 1.0, "{m:?}");
    assert!(!m.left_margin && m.cross_track_max_m <= m.margin_m, "{m:?}");
    assert!(m.cross_track_rms_m < 1.0, "{m:?}");
}
