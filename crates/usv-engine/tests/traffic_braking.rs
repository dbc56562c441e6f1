//! The straight braking fallback: Imazu 19 and 21 (two targets converging from abeam on
//! either side) have no lattice plan from cruise on a cardinal heading; the planner brakes
//! straight ahead first, and the whole plan keeps the hard passing distance from every
//! target at every instant, checked here independently of the planner's own test.

use std::path::PathBuf;

use usv_engine::encounters::{Case, Track, TrackPoint, hull_distance, placed, target_outline};
use usv_engine::traffic::TrafficOptions;
use usv_engine::{BRAKING_STEP, PlanOptions, Planner, PlannerOptions, TrafficPath};

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/encounters")
}

fn planner() -> Planner {
    Planner::new(
        usv_engine::encounters::open_water_map().unwrap(),
        usv_engine::bundled::gunnerus_primitives().unwrap(),
        &PlannerOptions::default(),
    )
    .unwrap()
}

fn plan_case(planner: &Planner, name: &str) -> (Case, TrafficPath) {
    let case = Case::load(&cases_dir().join(format!("{name}.json"))).unwrap();
    let path = planner
        .plan_in_traffic(
            &case.start,
            &case.goal,
            &case.prediction_at(0.0),
            0.0,
            &PlanOptions::default(),
        )
        .unwrap();
    (case, path)
}

/// The least over the plan of the hull-to-hull distance between our hull (without the
/// footprint's margin) and every target's true motion, less `growth_m_per_s · t` (the
/// prediction's uncertainty growth from the start), sampled every 0.05 s (relative speeds
/// here are below 9 m/s: under 0.5 m between samples).
fn least_distance_m(
    planner: &Planner,
    case: &Case,
    path: &TrafficPath,
    growth_m_per_s: f64,
) -> f64 {
    let ours: Vec<[f64; 2]> = planner.primitive_set().spec.footprint.polygon_m.clone();
    let own = Track::from_poses(&path.path.poses, 0.0);
    let (t0, t1) = own.span_s();
    let mut least = f64::INFINITY;
    let steps = ((t1 - t0) / 0.05).ceil() as usize;
    for k in 0..=steps {
        let t = (t0 + 0.05 * k as f64).min(t1);
        let us = placed(&ours, &own.at(t));
        for target in &case.truth.targets {
            let s = target.state_at(t);
            let at = TrackPoint {
                t_s: t,
                x_m: s.x_m,
                y_m: s.y_m,
                heading_rad: s.course_rad,
                speed_m_s: s.speed_m_s,
            };
            let theirs = placed(&target_outline(target.length_m, target.beam_m), &at);
            least = least.min(hull_distance(&us, &theirs) - growth_m_per_s * t);
        }
    }
    least
}

#[test]
fn imazu_19_and_21_brake_straight_first_and_keep_the_hard_distance() {
    let planner = planner();
    let hard_m = TrafficOptions::default().min_passing_distance_m;
    for name in ["imazu_19", "imazu_21"] {
        let (case, path) = plan_case(&planner, name);
        // the fallback, reported as such: the first step brakes, the summary says how long
        let first = path.path.steps[0];
        assert_eq!(first.primitive, BRAKING_STEP, "{name}");
        let braking_s = path.traffic.braking_s.expect("reported");
        assert!((braking_s - first.duration_s).abs() < 1e-9, "{name}");
        // straight along the start heading, from cruise to 2 m/s, no harder than the set's
        // own 4.5 → 2 m/s changes (0.038 m/s² at the level's limit)
        let braking: Vec<_> = path
            .path
            .poses
            .iter()
            .take_while(|p| p.t_s <= first.duration_s)
            .collect();
        assert!(
            braking
                .iter()
                .all(|p| (p.heading_rad - case.start.heading_rad).abs() < 1e-9)
        );
        assert!(
            braking
                .iter()
                .all(|p| (p.x_m - case.start.x_m).abs() < 1e-9)
        );
        assert!(braking.windows(2).all(|w| w[1].speed_m_s <= w[0].speed_m_s));
        let last = braking.last().unwrap();
        assert_eq!((braking[0].speed_m_s, last.speed_m_s), (4.5, 2.0));
        let decel = (4.5f64.powi(2) - 2.0f64.powi(2)) / (2.0 * first.length_m);
        assert!(decel <= 0.038, "{name}: {decel}");
        // the whole plan, sampled against the targets' true motion: the hard distance (the
        // plan also kept the footprint's margin and the prediction's uncertainty)
        let least = least_distance_m(&planner, &case, &path, 0.0);
        assert!(least >= hard_m, "{name}: {least} m");
        // and what the plan kept: the footprint's margin and the uncertainty (2 m + 0.05 m/s
        // from the start, also after the braking: the prediction is the start's)
        let u = TrafficOptions::default().uncertainty;
        let margin_m = usv_engine::bundled::gunnerus_primitives()
            .unwrap()
            .spec
            .footprint
            .margin_m;
        let kept = least_distance_m(&planner, &case, &path, u.growth_m_per_s);
        assert!(
            kept >= hard_m + margin_m + u.base_m - 0.1,
            "{name}: {kept} m"
        );
        // and it reaches the goal gate at cruise
        let end = path.path.poses.last().unwrap();
        assert!(
            (end.x_m - case.goal.x_m).hypot(end.y_m - case.goal.y_m) < 4.0,
            "{name}"
        );
        assert_eq!(end.speed_m_s, 4.5);
    }
}

#[test]
fn a_case_the_search_solves_does_not_brake() {
    let planner = planner();
    let (case, path) = plan_case(&planner, "imazu_03");
    assert!(path.traffic.braking_s.is_none());
    assert!(path.path.steps.iter().all(|s| s.primitive != BRAKING_STEP));
    assert!(least_distance_m(&planner, &case, &path, 0.0) >= 50.0);
}
