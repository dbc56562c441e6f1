//! The canonical encounters: the plan the COLREGs costs make cheapest is the compliant one,
//! checked on the geometry of the returned plan; and no traffic is the static plan exactly.

use std::f64::consts::FRAC_PI_2;

use usv_engine::bundled::gunnerus_primitives;
use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_engine::traffic::{Target, TargetMotion, Traffic, TrafficOptions, compass_deg_to_map_rad};
use usv_engine::{Error, MapPose, PlanOptions, Planner, PlannerOptions, TrafficPath};

fn open_water(w: u32, h: u32) -> Planner {
    let map = OccupancyMap::from_cells(
        w,
        h,
        1.0,
        Origin::new(0.0, 0.0),
        vec![Occupancy::Free; (w * h) as usize],
    )
    .unwrap();
    Planner::new(
        map,
        gunnerus_primitives().unwrap(),
        &PlannerOptions::default(),
    )
    .unwrap()
}

fn cv(id: &str, x: f64, y: f64, compass_deg: f64, v: f64) -> Target {
    Target {
        id: id.into(),
        length_m: 31.25,
        beam_m: 9.6,
        motion: TargetMotion::ConstantVelocity {
            x_m: x,
            y_m: y,
            course_rad: compass_deg_to_map_rad(compass_deg),
            speed_m_s: v,
        },
    }
}

/// North from (350, 100) to (350, 800), under way at 4.5 m/s.
fn plan_north(planner: &Planner, targets: Vec<Target>) -> TrafficPath {
    let start = MapPose {
        x_m: 350.0,
        y_m: 100.0,
        heading_rad: FRAC_PI_2,
        speed_m_s: 4.5,
    };
    let goal = MapPose {
        x_m: 350.0,
        y_m: 800.0,
        heading_rad: FRAC_PI_2,
        speed_m_s: 4.5,
    };
    planner
        .plan_in_traffic(
            &start,
            &goal,
            &Traffic::new(targets).unwrap(),
            0.0,
            &PlanOptions::default(),
        )
        .unwrap()
}

/// Our pose and the target's state at each of the plan's poses.
fn track(path: &TrafficPath, target: &Target) -> Vec<((f64, f64), (f64, f64))> {
    path.path
        .poses
        .iter()
        .map(|p| {
            let s = target.state_at(p.t_s);
            ((p.x_m, p.y_m), (s.x_m, s.y_m))
        })
        .collect()
}

fn assert_clear(path: &TrafficPath) {
    let d = TrafficOptions::default().min_passing_distance_m;
    for t in &path.traffic.targets {
        assert!(
            t.min_separation_m >= d,
            "{} passed at {} m (< {d} m)",
            t.id,
            t.min_separation_m
        );
    }
}

#[test]
fn head_on_passes_port_to_port() {
    let planner = open_water(700, 900);
    let target = cv("H", 350.0, 800.0, 180.0, 4.0);
    let path = plan_north(&planner, vec![target.clone()]);
    assert_eq!(path.traffic.targets[0].encounter, "head_on");
    assert_clear(&path);
    // Abeam (same northing), we are east of the southbound target: each has the other to
    // port.
    let abeam = track(&path, &target)
        .into_iter()
        .min_by(|a, b| (a.0.1 - a.1.1).abs().total_cmp(&(b.0.1 - b.1.1).abs()))
        .unwrap();
    assert!(
        abeam.0.0 > abeam.1.0 + 40.0,
        "abeam at {abeam:?}: not port to port"
    );
    // And we altered to starboard first: the first course change is clockwise.
    let first_turn = path
        .path
        .poses
        .windows(2)
        .map(|w| w[1].heading_rad - w[0].heading_rad)
        .find(|d| d.abs() > 1e-6)
        .unwrap();
    assert!(
        first_turn < 0.0,
        "first alteration is to port ({first_turn} rad)"
    );
}

#[test]
fn crossing_give_way_passes_astern() {
    let planner = open_water(700, 900);
    // From our starboard (east), westbound, at our track when we would be.
    let target = cv("C", 750.0, 450.0, 270.0, 4.0);
    let path = plan_north(&planner, vec![target.clone()]);
    assert_eq!(path.traffic.targets[0].encounter, "crossing_give_way");
    assert_clear(&path);
    // Where we cross its track (northing 450), it is already west of us: we pass astern.
    let crossing = track(&path, &target)
        .into_iter()
        .find(|(ours, _)| ours.1 >= 450.0)
        .unwrap();
    assert!(
        crossing.1.0 < crossing.0.0,
        "crossed its track ahead of it: {crossing:?}"
    );
    // We did not alter to port (west, across its bow) at any time.
    assert!(
        path.path.poses.iter().all(|p| p.x_m >= 350.0 - 5.0),
        "altered to port of the track"
    );
}

#[test]
fn overtaking_keeps_clear() {
    let planner = open_water(700, 900);
    let target = cv("O", 350.0, 330.0, 0.0, 1.5);
    let path = plan_north(&planner, vec![target.clone()]);
    assert_eq!(path.traffic.targets[0].encounter, "overtaking");
    assert_clear(&path);
    // We got past it: at the end we are ahead of it.
    let (ours, theirs) = *track(&path, &target).last().unwrap();
    assert!(ours.1 > theirs.1 + 100.0);
}

#[test]
fn no_traffic_is_the_static_plan_exactly() {
    let planner = open_water(300, 300);
    let start = MapPose::at_rest(50.0, 50.0, 0.0);
    let goal = MapPose::at_rest(250.0, 200.0, FRAC_PI_2);
    let options = PlanOptions::default();
    let plain = planner.plan(&start, &goal, &options).unwrap();
    let in_traffic = planner
        .plan_in_traffic(&start, &goal, &Traffic::default(), 0.0, &options)
        .unwrap();
    let strip = |mut p: usv_engine::PlannedPath| {
        p.planning_time_s = 0.0;
        p
    };
    assert_eq!(strip(plain), strip(in_traffic.path));
    assert!(in_traffic.traffic.targets.is_empty() && in_traffic.traffic.min_separation_m.is_none());
}

#[test]
fn start_inside_a_target_region_is_reported() {
    let planner = open_water(300, 300);
    let start = MapPose::at_rest(100.0, 100.0, 0.0);
    let goal = MapPose::at_rest(250.0, 250.0, 0.0);
    let traffic = Traffic::new(vec![cv("Near", 130.0, 100.0, 0.0, 2.0)]).unwrap();
    let e = planner
        .plan_in_traffic(&start, &goal, &traffic, 0.0, &PlanOptions::default())
        .unwrap_err();
    assert!(
        matches!(&e, Error::StartInTargetRegion { target, .. } if target == "Near"),
        "{e}"
    );
    assert_eq!(e.kind(), usv_engine::ErrorKind::InvalidInput);
}
