//! The encounter cases and metrics: the committed files against their generator, and each
//! metric and compliance penalty on hand-built trajectories (firing and not firing).

use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

use usv_engine::encounters::compliance::{self, Compliance};
use usv_engine::encounters::{
    Duty, GUNNERUS_OUTLINE_M, ScoredTarget, Track, TrackPoint, all_cases, evaluate, pair_geometry,
    safety_score, target_outline,
};

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/encounters")
}

#[test]
fn encounter_files_match_the_generator() {
    let dir = cases_dir();
    for case in all_cases() {
        let path = dir.join(format!("{}.json", case.name));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        assert_eq!(
            text,
            case.to_json_text(),
            "{path:?} differs from the generator"
        );
        // a case file is a scenario file: `usv plan` reads its map, start and goal
        let s = usv_engine::files::Scenario::parse(&text, &path).unwrap();
        assert_eq!(s.map, "open_water.yaml");
    }
    let map =
        usv_engine::lattice::map::OccupancyMap::load_ros_yaml(dir.join("open_water.yaml")).unwrap();
    assert_eq!(map, usv_engine::encounters::open_water_map().unwrap());
}

/// Sails from (x, y) with heading `h(t)` (map frame) and speed `v(t)` to `t_end`, sampled
/// every `dt` (Euler steps: the track is exactly its own linear interpolation).
fn sail(
    x: f64,
    y: f64,
    h: impl Fn(f64) -> f64,
    v: impl Fn(f64) -> f64,
    dt: f64,
    t_end: f64,
) -> Track {
    let (mut x, mut y) = (x, y);
    let mut points = Vec::new();
    let n = (t_end / dt).round() as usize;
    for i in 0..=n {
        let t = i as f64 * dt;
        points.push(TrackPoint {
            t_s: t,
            x_m: x,
            y_m: y,
            heading_rad: h(t),
            speed_m_s: v(t),
        });
        x += v(t) * h(t).cos() * dt;
        y += v(t) * h(t).sin() * dt;
    }
    Track::new(points)
}

const NORTH: f64 = FRAC_PI_2;
const V: f64 = 4.5;

/// North, with a dogleg of `turn_deg` (positive to starboard) between `t_a` and `t_b`.
fn own_dogleg(turn_deg: f64, t_a: f64, t_b: f64) -> Track {
    let turn = turn_deg.to_radians();
    sail(
        0.0,
        0.0,
        move |t| {
            if t >= t_a && t < t_b {
                NORTH - turn
            } else {
                NORTH
            }
        },
        |_| V,
        0.5,
        300.0,
    )
}

fn score_against(own: &Track, target: &Track, duty: Duty) -> Compliance {
    let hull = target_outline(31.25, 9.6);
    let g = pair_geometry(own, &GUNNERUS_OUTLINE_M, target, &hull, 0.0, 300.0);
    compliance::score(own, target, duty, &g, 0.0)
}

fn head_on_target() -> Track {
    sail(0.0, 1200.0, |_| -NORTH, |_| V, 0.5, 300.0)
}

#[test]
fn head_on_without_action_collides_bow_to_bow() {
    let own = own_dogleg(0.0, 0.0, 0.0);
    let target = head_on_target();
    let g = pair_geometry(
        &own,
        &GUNNERUS_OUTLINE_M,
        &target,
        &target_outline(31.25, 9.6),
        0.0,
        300.0,
    );
    assert!(g.cpa_m < 1e-6, "{g:?}");
    assert!((g.t_cpa_s - 1200.0 / 9.0).abs() < 1e-6);
    // the bow tips (15.6 m ahead of the own reference point, 15.625 m ahead of the
    // target's, its outline stretched to 31.25 m) meet 31.225 m before the centres
    let contact = g.contact_s.expect("a contact");
    assert!(
        (contact - (1200.0 - 31.225) / 9.0).abs() < 2e-3,
        "{contact}"
    );
    assert_eq!(g.min_hull_distance_m, 0.0);
}

#[test]
fn a_contact_between_sparse_samples_is_found() {
    // own sampled every 30 s, the target only at its two ends; they cross at t = 100 s
    let own = sail(0.0, 0.0, |_| NORTH, |_| V, 30.0, 210.0);
    let target = Track::new(vec![
        TrackPoint {
            t_s: 0.0,
            x_m: -450.0,
            y_m: 450.0,
            heading_rad: 0.0,
            speed_m_s: V,
        },
        TrackPoint {
            t_s: 200.0,
            x_m: 450.0,
            y_m: 450.0,
            heading_rad: 0.0,
            speed_m_s: V,
        },
    ]);
    let g = pair_geometry(
        &own,
        &GUNNERUS_OUTLINE_M,
        &target,
        &target_outline(31.25, 9.6),
        0.0,
        210.0,
    );
    let t = g.contact_s.expect("the crossing between samples");
    assert!(t > 90.0 && t < 100.0, "{t}");
    // 200 m apart on parallel courses: no contact, the CPA is the offset
    let apart = sail(200.0, 0.0, |_| NORTH, |_| V, 30.0, 210.0);
    let g = pair_geometry(
        &own,
        &GUNNERUS_OUTLINE_M,
        &apart,
        &target_outline(31.25, 9.6),
        0.0,
        210.0,
    );
    assert!(g.contact_s.is_none());
    assert!((g.cpa_m - 200.0).abs() < 1e-9);
    assert!((g.min_hull_distance_m - 190.4).abs() < 1e-6, "{g:?}");
}

#[test]
fn safety_score_follows_its_ranges() {
    assert_eq!(safety_score(150.0), 1.0);
    assert_eq!(safety_score(100.0), 1.0);
    assert!((safety_score(90.0) - 0.8).abs() < 1e-12);
    assert!((safety_score(80.0) - 0.6).abs() < 1e-12);
    assert!((safety_score(50.0) - 0.3).abs() < 1e-12);
    assert_eq!(safety_score(10.0), 0.0);
}

#[test]
fn head_on_starboard_alteration_passes_port_to_port_unpenalised() {
    let c = score_against(
        &own_dogleg(35.0, 10.0, 80.0),
        &head_on_target(),
        Duty::HeadOn,
    );
    assert_eq!(c.non_starboard, 0.0);
    assert_eq!(c.not_apparent, 0.0);
    assert!(c.starboard_to_starboard < 1e-9, "{c:?}");
    assert_eq!(c.safety, 1.0);
    assert!((c.score - 1.0).abs() < 1e-9, "{c:?}");
}

#[test]
fn head_on_port_alteration_is_non_starboard_and_starboard_to_starboard() {
    let c = score_against(
        &own_dogleg(-35.0, 10.0, 80.0),
        &head_on_target(),
        Duty::HeadOn,
    );
    assert_eq!(c.non_starboard, 1.0);
    assert!(c.starboard_to_starboard > 0.99, "{c:?}");
    assert_eq!(c.score, 0.0);
}

#[test]
fn a_small_alteration_is_not_readily_apparent() {
    let c = score_against(
        &own_dogleg(10.0, 10.0, 80.0),
        &head_on_target(),
        Duty::HeadOn,
    );
    assert_eq!(c.non_starboard, 0.0);
    assert!((c.not_apparent - (1.0 - 10.0 / 30.0)).abs() < 1e-9, "{c:?}");
    assert!(c.score < 0.4 * (1.0 - c.not_apparent) + 1e-9);
    // a give-way vessel that does nothing and passes close fails to act
    let still = own_dogleg(0.0, 0.0, 0.0);
    let c = score_against(&still, &head_on_target(), Duty::GiveWay);
    assert_eq!(c.not_apparent, 1.0);
    assert_eq!(c.score, 0.0);
}

/// A target crossing from starboard on course 270 along y = 600, from x = `x0`.
fn crossing_from_starboard(x0: f64) -> Track {
    sail(x0, 600.0, |_| std::f64::consts::PI, |_| V, 0.5, 300.0)
}

#[test]
fn give_way_crossing_ahead_is_penalised_and_astern_is_not() {
    // keeping course, the own ship crosses the line 100 m ahead of the target's bow
    let ahead = score_against(
        &own_dogleg(0.0, 0.0, 0.0),
        &crossing_from_starboard(700.0),
        Duty::GiveWay,
    );
    assert_eq!(ahead.crossed_ahead, 1.0, "{ahead:?}");
    assert!(ahead.score <= 0.5 + 1e-12);
    // 60° to starboard for a minute: the target crosses ahead, the own ship passes astern
    let astern = score_against(
        &own_dogleg(60.0, 10.0, 70.0),
        &crossing_from_starboard(600.0),
        Duty::GiveWay,
    );
    assert_eq!(astern.crossed_ahead, 0.0, "{astern:?}");
    assert_eq!(astern.non_starboard, 0.0);
    assert_eq!(astern.not_apparent, 0.0);
    assert!((astern.score - 1.0).abs() < 1e-9, "{astern:?}");
}

/// A target from port on course 090 along y = 600 that passes 200 m astern of a steady own
/// ship.
fn crossing_from_port() -> Track {
    sail(-800.0, 600.0, |_| 0.0, |_| V, 0.5, 300.0)
}

#[test]
fn stand_on_keeping_course_and_speed_is_unpenalised() {
    let c = score_against(
        &own_dogleg(0.0, 0.0, 0.0),
        &crossing_from_port(),
        Duty::StandOnCrossing,
    );
    assert_eq!(
        (c.stand_on_course, c.stand_on_speed, c.stand_on_port_turn),
        (0.0, 0.0, 0.0)
    );
    assert!((c.score - 1.0).abs() < 1e-9, "{c:?}");
}

#[test]
fn stand_on_early_course_or_speed_change_is_penalised() {
    let c = score_against(
        &own_dogleg(20.0, 10.0, 40.0),
        &crossing_from_port(),
        Duty::StandOnCrossing,
    );
    assert!((c.stand_on_course - 18.0 / 28.0).abs() < 1e-9, "{c:?}");
    assert!(c.score < 0.5);
    let slow = sail(
        0.0,
        0.0,
        |_| NORTH,
        |t| if t >= 10.0 { 2.0 } else { V },
        0.5,
        300.0,
    );
    let c = score_against(&slow, &crossing_from_port(), Duty::StandOnCrossing);
    assert_eq!(c.stand_on_speed, 1.0, "{c:?}");
    assert_eq!(c.score, 0.0);
}

#[test]
fn stand_on_acting_late_is_free_but_not_to_port() {
    let target = crossing_from_port();
    let steady = own_dogleg(0.0, 0.0, 0.0);
    // when the range first falls below the stand-on free range
    let free = (0..600)
        .map(|i| i as f64 * 0.5)
        .find(|&t| {
            let (a, b) = (steady.at(t), target.at(t));
            (b.x_m - a.x_m).hypot(b.y_m - a.y_m) < compliance::STAND_ON_FREE_RANGE_M
        })
        .expect("the target comes within the free range");
    let late = score_against(
        &own_dogleg(40.0, free + 1.0, free + 30.0),
        &target,
        Duty::StandOnCrossing,
    );
    assert_eq!(
        (late.stand_on_course, late.stand_on_speed),
        (0.0, 0.0),
        "{late:?}"
    );
    assert_eq!(late.stand_on_port_turn, 0.0);
    let port = score_against(
        &own_dogleg(-40.0, free + 1.0, free + 30.0),
        &target,
        Duty::StandOnCrossing,
    );
    assert_eq!(port.stand_on_course, 0.0);
    assert_eq!(port.stand_on_port_turn, 1.0, "{port:?}");
    assert!(port.score <= 0.3 + 1e-9);
}

#[test]
fn evaluate_sums_collisions_and_takes_the_closest_target() {
    let own = own_dogleg(0.0, 0.0, 0.0);
    let hull = target_outline(31.25, 9.6);
    let targets = vec![
        ScoredTarget {
            id: "far".into(),
            duty: Duty::None,
            track: sail(300.0, 0.0, |_| NORTH, |_| V, 0.5, 300.0),
            hull_m: hull.clone(),
        },
        ScoredTarget {
            id: "head-on".into(),
            duty: Duty::HeadOn,
            track: head_on_target(),
            hull_m: hull,
        },
    ];
    let m = evaluate(&own, &GUNNERUS_OUTLINE_M, &targets, 0.0, 300.0);
    assert_eq!(m.collisions, 1);
    assert!(m.min_cpa_m < 1e-6);
    assert!((m.time_to_cpa_s - 1200.0 / 9.0).abs() < 1e-6);
    assert_eq!(m.targets[0].compliance.score, 1.0);
    // the head-on target: no action, collision → 0; the mean of 1 and 0
    assert!((m.compliance_score - 0.5).abs() < 1e-12, "{m:?}");
}

/// The planner's hard passing distance (hull to hull) against the score's ranges (centre to
/// centre; the module doc of `compliance`): a plan at the hard limit is never scored a
/// collision, and r_min is reachable without touching the hard limit.
#[test]
fn the_hard_passing_distance_lies_between_r_col_and_r_min() {
    use usv_engine::encounters::compliance::{R_COLLISION_M, R_MIN_M, R_NEAR_MISS_M};
    let set = usv_engine::bundled::gunnerus_primitives().unwrap();
    let fp = &set.spec.footprint;
    let half_beam = fp.polygon_m.iter().map(|v| v[1].abs()).fold(0.0, f64::max);
    let half_length = fp.polygon_m.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
    let options = usv_engine::traffic::TrafficOptions::default();
    // what a plan keeps between hulls at least: the hard distance, the footprint's margin
    // and the prediction's base uncertainty
    let kept = options.min_passing_distance_m + fp.margin_m + options.uncertainty.base_m;
    assert!((kept - 55.0).abs() < 1e-9);
    // its centres: abeam (the least) and end on (the most), Gunnerus-sized targets
    let (abeam, end_on) = (kept + 2.0 * half_beam, kept + 2.0 * half_length);
    assert!((abeam - 64.6).abs() < 1e-9 && (end_on - 86.2).abs() < 1e-9);
    assert!(abeam > R_COLLISION_M && end_on < R_MIN_M && abeam < R_NEAR_MISS_M);
    assert!(safety_score(abeam) > 0.43 && safety_score(end_on) < 1.0);
    // two hulls abeam with centres r_min apart keep more than the hard distance
    assert!(R_MIN_M - 2.0 * half_beam > kept);
}

mod suite {
    use super::*;
    use usv_engine::dynamics::{Model, Vessel};
    use usv_engine::encounters::{Case, Deviation, IgnoreTraffic, SuiteOptions, run_case};
    use usv_engine::{Planner, PlannerOptions};

    fn planner() -> Planner {
        let map = usv_engine::encounters::open_water_map().unwrap();
        Planner::new(
            map,
            usv_engine::bundled::gunnerus_primitives().unwrap(),
            &PlannerOptions::default(),
        )
        .unwrap()
    }

    #[test]
    fn cases_load_with_speeds_duties_and_truth() {
        let case = Case::load(&cases_dir().join("imazu_01.json")).unwrap();
        assert_eq!((case.start.speed_m_s, case.goal.speed_m_s), (4.5, 4.5));
        assert_eq!(case.duties(), vec![Duty::HeadOn]);
        let crossing = Case::load(&cases_dir().join("imazu_02.json")).unwrap();
        assert_eq!(crossing.duties(), vec![Duty::GiveWay]);
        let stand_on = Case::load(&cases_dir().join("crossing_stand_on.json")).unwrap();
        assert_eq!(stand_on.duties(), vec![Duty::StandOnCrossing]);
        let all = Case::load_dir(&cases_dir()).unwrap();
        assert_eq!(all.len(), 27);
        // a file without traffic is no case
        let e = Case::parse(
            r#"{"map": "m.yaml", "start": [0, 0, 0], "goal": [1, 1, 0]}"#,
            "x.json".as_ref(),
        );
        assert!(e.unwrap_err().to_string().contains("traffic"));
    }

    #[test]
    fn a_deviating_target_leaves_its_prediction() {
        let case = Case::load(&cases_dir().join("imazu_01.json")).unwrap();
        let d = Deviation {
            target_id: "T1".into(),
            at_s: 60.0,
            turn_deg: -30.0,
            speed_factor: 1.0,
        };
        let dev = case.with_deviation(&d).unwrap();
        assert_eq!(dev.name, "imazu_01+T1_turns_30_port");
        let (a, b) = (
            case.truth.targets[0].state_at(50.0),
            dev.truth.targets[0].state_at(50.0),
        );
        assert!((a.x_m - b.x_m).hypot(a.y_m - b.y_m) < 1e-9);
        // after the turn: the truth differs from the prediction made before it
        let before = dev.prediction_at(30.0).targets[0].state_at(100.0);
        let truth = dev.truth.targets[0].state_at(100.0);
        let off = (before.x_m - truth.x_m).hypot(before.y_m - truth.y_m);
        assert!(
            (off - 2.0 * 4.5 * 40.0 * (15f64).to_radians().sin()).abs() < 1e-6,
            "{off}"
        );
        // a prediction made after the turn follows it
        let after = dev.prediction_at(80.0).targets[0].state_at(100.0);
        assert!((after.x_m - truth.x_m).hypot(after.y_m - truth.y_m) < 1e-9);
        assert!(
            case.with_deviation(&Deviation {
                target_id: "T9".into(),
                ..d
            })
            .is_err()
        );
    }

    /// A case's traffic may carry its own options: the suite's plans, predictions and
    /// deviations keep them.
    #[test]
    fn a_cases_traffic_options_stay_with_it() {
        let path = cases_dir().join("imazu_01.json");
        let mut value: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        value["traffic"]["options"] = serde_json::json!({"min_passing_distance_m": 150});
        let case = Case::parse(&value.to_string(), &path).unwrap();
        assert_eq!(case.truth.options.min_passing_distance_m, 150.0);
        assert_eq!(case.prediction_at(40.0).options, case.truth.options);
        let d = Deviation {
            target_id: "T1".into(),
            at_s: 60.0,
            turn_deg: -30.0,
            speed_factor: 1.0,
        };
        assert_eq!(
            case.with_deviation(&d).unwrap().truth.options,
            case.truth.options
        );
        value["traffic"]["options"] = serde_json::json!({"min_passing_distance_m": -1});
        let e = Case::parse(&value.to_string(), &path).unwrap_err();
        assert!(
            e.to_string().contains("options.min_passing_distance_m"),
            "{e}"
        );
    }

    /// The blind baseline runs into the head-on target, in plan and in closed loop: the
    /// suite measures what it must.
    #[test]
    fn the_blind_baseline_collides_head_on_in_plan_and_closed_loop() {
        let case = Case::load(&cases_dir().join("imazu_01.json")).unwrap();
        let planner = planner();
        let model = Model::new(Vessel::gunnerus()).unwrap();
        let options = SuiteOptions {
            closed_loop: true,
            replan_period_s: 20.0,
            ..SuiteOptions::default()
        };
        let row = run_case(&case, &planner, &IgnoreTraffic::default(), &model, &options).unwrap();
        assert!(row.found);
        assert_eq!(row.collisions, 1);
        assert!(row.min_cpa_m < 1.0, "{}", row.min_cpa_m);
        assert!(
            (row.time_to_cpa_s - 133.3).abs() < 1.0,
            "{}",
            row.time_to_cpa_s
        );
        assert!(row.overhead.abs() < 1e-12);
        assert_eq!(row.compliance_score, 0.0);
        let cl = row.closed_loop.unwrap();
        assert_eq!(cl.collisions, 1);
        assert!(cl.replans >= 5, "{cl:?}");
    }
}
