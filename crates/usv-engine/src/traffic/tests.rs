use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

use super::colregs::{Encounter, classify, cpa};
use super::domain::{DomainEllipse, DomainShape};
use super::predict::{PredictedTarget, Uncertainty};
use super::*;
use crate::ErrorKind;

fn parse(text: &str) -> crate::Result<Traffic> {
    Traffic::parse(text, Path::new("t.json"))
}

fn one(fields: &str) -> String {
    format!(r#"{{"targets": [{{"id": "T1", "length_m": 31.25, "beam_m": 9.6, {fields}}}]}}"#)
}

const CV: &str = r#""x_m": 1000, "y_m": 1800, "course_deg": 180, "speed_m_s": 4"#;

#[track_caller]
fn traffic_error(r: crate::Result<Traffic>) -> TrafficError {
    match r {
        Err(crate::Error::Traffic(e)) => e,
        other => panic!("expected a traffic error, got {other:?}"),
    }
}

#[test]
fn contract_example_parses_and_converts_compass_courses() {
    let text = r#"{
      "description": "optional free text",
      "targets": [
        {"id": "T1", "x_m": 1000.0, "y_m": 1800.0, "course_deg": 180.0, "speed_m_s": 4.0,
         "length_m": 31.25, "beam_m": 9.6},
        {"id": "T2", "length_m": 60.0, "beam_m": 12.0,
         "route": [{"t_s": 0.0, "x_m": 200.0, "y_m": 900.0},
                   {"t_s": 300.0, "x_m": 1400.0, "y_m": 900.0}]}
      ]
    }"#;
    let t = parse(text).unwrap();
    assert_eq!(t.ids(), ["T1", "T2"]);
    // Compass 180° (south) is −y.
    let s = t.targets[0].state_at(10.0);
    assert!((s.x_m - 1000.0).abs() < 1e-9 && (s.y_m - 1760.0).abs() < 1e-9);
    assert!((s.course_rad + FRAC_PI_2).abs() < 1e-12);
    // The route at 4 m/s east; halfway at 150 s; continuing after its end.
    let r = t.targets[1].state_at(150.0);
    assert!((r.x_m - 800.0).abs() < 1e-9 && (r.speed_m_s - 4.0).abs() < 1e-12);
    assert!(r.course_rad.abs() < 1e-12);
    let after = t.targets[1].state_at(400.0);
    assert!((after.x_m - 1800.0).abs() < 1e-9);
    let before = t.targets[1].state_at(-50.0);
    assert!((before.x_m - 0.0).abs() < 1e-9);
}

#[test]
fn compass_conversion_round_trips() {
    for deg in [0.0, 45.0, 90.0, 180.0, 270.0, 359.0] {
        let rad = compass_deg_to_map_rad(deg);
        assert!((map_rad_to_compass_deg(rad) - deg).abs() < 1e-9, "{deg}");
    }
    assert!((compass_deg_to_map_rad(90.0)).abs() < 1e-12); // east
}

#[test]
fn route_legs_turn_and_wait() {
    let target = Target {
        id: "R".into(),
        length_m: 10.0,
        beam_m: 3.0,
        motion: TargetMotion::Route(vec![
            Waypoint {
                t_s: 0.0,
                x_m: 0.0,
                y_m: 0.0,
            },
            Waypoint {
                t_s: 10.0,
                x_m: 0.0,
                y_m: 20.0,
            },
            Waypoint {
                t_s: 20.0,
                x_m: 0.0,
                y_m: 20.0,
            },
            Waypoint {
                t_s: 30.0,
                x_m: 30.0,
                y_m: 20.0,
            },
        ]),
    };
    Traffic::new(vec![target.clone()]).unwrap();
    let s = target.state_at(5.0);
    assert!((s.y_m - 10.0).abs() < 1e-12 && (s.course_rad - FRAC_PI_2).abs() < 1e-12);
    // Waiting: speed 0, keeps the previous course.
    let w = target.state_at(15.0);
    assert_eq!((w.x_m, w.y_m, w.speed_m_s), (0.0, 20.0, 0.0));
    assert!((w.course_rad - FRAC_PI_2).abs() < 1e-12);
    let e = target.state_at(25.0);
    assert!((e.x_m - 15.0).abs() < 1e-12 && (e.speed_m_s - 3.0).abs() < 1e-12);
    // Continuous at every waypoint.
    for t in [10.0, 20.0] {
        let (a, b) = (target.state_at(t - 1e-9), target.state_at(t));
        assert!((a.x_m - b.x_m).abs() < 1e-6 && (a.y_m - b.y_m).abs() < 1e-6);
    }
}

#[test]
fn bad_values_name_target_and_field() {
    let cases: &[(&str, &str)] = &[
        (
            r#""x_m": 0, "y_m": 0, "course_deg": 0, "speed_m_s": -1"#,
            "speed_m_s",
        ),
        (
            r#""x_m": 0, "y_m": 0, "course_deg": 0, "speed_m_s": 1e9"#,
            "speed_m_s",
        ),
        (
            r#""x_m": 1e300, "y_m": 0, "course_deg": 0, "speed_m_s": 1"#,
            "x_m",
        ),
    ];
    for (fields, field) in cases {
        let e = traffic_error(parse(&one(fields)));
        assert_eq!(e.target.as_deref(), Some("T1"), "{fields}");
        assert_eq!(e.field.as_deref(), Some(*field), "{fields}");
        assert_eq!(e.problem, TrafficProblem::InvalidValue);
        assert_eq!(crate::Error::Traffic(e).kind(), ErrorKind::InvalidInput);
    }
    let zero = r#"{"targets": [{"id": "Z", "length_m": 0, "beam_m": 9.6, "x_m": 0, "y_m": 0, "course_deg": 0, "speed_m_s": 1}]}"#;
    let e = traffic_error(parse(zero));
    assert_eq!(
        (e.target.as_deref(), e.field.as_deref()),
        (Some("Z"), Some("length_m"))
    );
    let backwards = r#"{"targets": [{"id": "B", "length_m": 10, "beam_m": 3, "route": [
        {"t_s": 0, "x_m": 0, "y_m": 0}, {"t_s": 10, "x_m": 10, "y_m": 0}, {"t_s": 5, "x_m": 20, "y_m": 0}]}]}"#;
    let e = traffic_error(parse(backwards));
    assert_eq!(
        (e.target.as_deref(), e.field.as_deref()),
        (Some("B"), Some("route[2].t_s"))
    );
    assert!(e.to_string().contains("t.json"), "{e}");
    let short = r#"{"targets": [{"id": "S", "length_m": 10, "beam_m": 3, "route": [{"t_s": 0, "x_m": 0, "y_m": 0}]}]}"#;
    assert_eq!(traffic_error(parse(short)).field.as_deref(), Some("route"));
    let dup = format!(
        r#"{{"targets": [{{"id": "D", "length_m": 10, "beam_m": 3, {CV}}}, {{"id": "D", "length_m": 10, "beam_m": 3, {CV}}}]}}"#
    );
    let e = traffic_error(parse(&dup));
    assert_eq!(
        (e.target.as_deref(), e.field.as_deref()),
        (Some("D"), Some("id"))
    );
    assert!(e.reason.contains("duplicate"));
}

#[test]
fn nan_from_the_api_is_refused() {
    let t = Target {
        id: "N".into(),
        length_m: 10.0,
        beam_m: 3.0,
        motion: TargetMotion::ConstantVelocity {
            x_m: 0.0,
            y_m: 0.0,
            course_rad: 0.0,
            speed_m_s: f64::NAN,
        },
    };
    let e = traffic_error(Traffic::new(vec![t]));
    assert_eq!(
        (e.target.as_deref(), e.field.as_deref()),
        (Some("N"), Some("speed_m_s"))
    );
    assert!(e.path.is_none());
}

#[test]
fn malformed_files_are_file_format_errors() {
    for (text, field) in [
        ("{not json", None),
        (r#"{"targets": 3}"#, Some("targets")),
        (r#"{"targts": []}"#, Some("targts")),
        (
            &one(&format!(r#"{CV}, "speed_kn": 3"#)) as &str,
            Some("speed_kn"),
        ),
        (
            &one(r#""x_m": 0, "y_m": 0, "course_deg": 0"#),
            Some("speed_m_s"),
        ),
        (
            &one(r#""x_m": "0", "y_m": 0, "course_deg": 0, "speed_m_s": 1"#),
            Some("x_m"),
        ),
        (
            &one(&format!(
                r#"{CV}, "route": [{{"t_s": 0, "x_m": 0, "y_m": 0}}, {{"t_s": 1, "x_m": 0, "y_m": 0}}]"#
            )),
            Some("x_m"),
        ),
        (
            &one(
                r#""route": [{"t_s": 0, "x_m": 0, "y_m": 0, "z": 1}, {"t_s": 1, "x_m": 0, "y_m": 0}]"#,
            ),
            Some("route[0].z"),
        ),
    ] {
        let e = traffic_error(parse(text));
        assert_eq!(e.field.as_deref(), field, "{text}");
        assert_ne!(e.problem, TrafficProblem::InvalidValue, "{text}");
        assert_eq!(crate::Error::Traffic(e).kind(), ErrorKind::FileFormat);
    }
    let e = traffic_error(parse(&one(&format!(r#"{CV}, "speed_kn": 3"#))));
    assert_eq!(e.target.as_deref(), Some("T1"));
    let missing = traffic_error(Traffic::load(Path::new("no/such/traffic.json")));
    assert_eq!(missing.problem, TrafficProblem::Unparsable);
}

#[test]
fn empty_traffic_is_empty() {
    let t = parse(r#"{"targets": []}"#).unwrap();
    assert!(t.is_empty());
}

#[test]
fn uncertainty_grows_with_the_horizon() {
    let target = parse(&one(CV)).unwrap().targets.remove(0);
    let p = PredictedTarget {
        target: &target,
        start_time_s: 100.0,
        clearance_m: 10.0,
        uncertainty: Uncertainty::default(),
    };
    let r0 = p.region_at(0.0);
    let r1 = p.region_at(300.0);
    assert!(r1.radius_m > r0.radius_m + 10.0);
    assert_eq!(r0.radius_m, 4.8 + 10.0 + Uncertainty::default().base_m);
    // The prediction starts at the traffic clock's 100 s.
    let c = ((r0.a.0 + r0.b.0) / 2.0, (r0.a.1 + r0.b.1) / 2.0);
    assert!((c.1 - (1800.0 - 400.0)).abs() < 1e-9);
}

#[test]
fn coldwell_domain_is_larger_ahead_and_to_starboard() {
    let shape = DomainShape::COLDWELL;
    for course in [0.0, 0.7, FRAC_PI_2, 2.5, PI, -1.0] {
        let s = ShipState {
            x_m: 50.0,
            y_m: -20.0,
            course_rad: course,
            speed_m_s: 3.0,
        };
        let d = DomainEllipse::of(&shape, 20.0, &s);
        let at = |along: f64, starboard: f64| {
            let (c, sn) = (course.cos(), course.sin());
            (
                s.x_m + along * c + starboard * sn,
                s.y_m + along * sn - starboard * c,
            )
        };
        // The boundary is where the source says, in lengths (along the ellipse's axis,
        // 0.75 L to starboard of the centre line).
        for (p, expected) in [
            (at(6.1 * 20.0, 0.75 * 20.0), 1.0),
            (at(-3.9 * 20.0, 0.75 * 20.0), 1.0),
        ] {
            assert!((d.normalised_radius(p) - expected).abs() < 1e-9, "{course}");
        }
        // Across at the ellipse's centre (1.1 L ahead): 3.25 L starboard, 1.75 L port.
        assert!((d.normalised_radius(at(1.1 * 20.0, 3.25 * 20.0)) - 1.0).abs() < 1e-9);
        assert!((d.normalised_radius(at(1.1 * 20.0, -1.75 * 20.0)) - 1.0).abs() < 1e-9);
        assert!(d.contains(at(100.0, 0.0)) && !d.contains(at(-100.0, 0.0)));
        assert!(d.contains(at(0.0, 50.0)) && !d.contains(at(0.0, -50.0)));
    }
}

fn ship(x: f64, y: f64, compass_deg: f64, v: f64) -> ShipState {
    ShipState {
        x_m: x,
        y_m: y,
        course_rad: compass_deg_to_map_rad(compass_deg),
        speed_m_s: v,
    }
}

#[test]
fn encounters_are_classified_by_the_stated_thresholds() {
    let own = ship(0.0, 0.0, 0.0, 4.0); // heading north
    // Head-on: reciprocal, dead ahead; still head-on 12° off reciprocal, not at 14°.
    assert_eq!(
        classify(&own, &ship(0.0, 1500.0, 180.0, 4.0)),
        Encounter::HeadOn
    );
    assert_eq!(
        classify(&own, &ship(10.0, 1500.0, 192.0, 4.0)),
        Encounter::HeadOn
    );
    assert_ne!(
        classify(&own, &ship(0.0, 1500.0, 194.0, 4.0)),
        Encounter::HeadOn
    );
    // Crossing from starboard (east) heading west: we give way; from port: stand on.
    assert_eq!(
        classify(&own, &ship(1000.0, 1000.0, 270.0, 4.0)),
        Encounter::CrossingGiveWay
    );
    assert_eq!(
        classify(&own, &ship(-1000.0, 1000.0, 90.0, 4.0)),
        Encounter::CrossingStandOn
    );
    // Overtaking a slower target ahead; being overtaken by a faster one astern.
    assert_eq!(
        classify(&own, &ship(0.0, 400.0, 0.0, 1.0)),
        Encounter::Overtaking
    );
    assert_eq!(
        classify(&own, &ship(0.0, -400.0, 0.0, 7.0)),
        Encounter::BeingOvertaken
    );
    // Rule 13's boundary: a target 22.5° abaft our beam on the right (bearing 112.5° to
    // starboard) that comes up on us. Just inside the sector: being overtaken; just outside:
    // crossing.
    let come_from = |bearing_deg: f64| {
        let b = compass_deg_to_map_rad(bearing_deg);
        let (x, y) = (800.0 * b.cos(), 800.0 * b.sin());
        // Aim at where we will be in 200 s, so there is a risk of collision.
        let aim = (0.0 - x, 800.0 - y);
        let v = aim.0.hypot(aim.1) / 200.0;
        ShipState {
            x_m: x,
            y_m: y,
            course_rad: aim.1.atan2(aim.0),
            speed_m_s: v,
        }
    };
    assert_eq!(classify(&own, &come_from(113.5)), Encounter::BeingOvertaken);
    assert_eq!(
        classify(&own, &come_from(111.5)),
        Encounter::CrossingGiveWay
    );
    // Opening, or passing far: no risk.
    assert_eq!(
        classify(&own, &ship(0.0, -1500.0, 180.0, 4.0)),
        Encounter::NoRisk
    );
    assert_eq!(
        classify(&own, &ship(2000.0, 1500.0, 180.0, 4.0)),
        Encounter::NoRisk
    );
    let (d, t) = cpa(&own, &ship(0.0, 1000.0, 180.0, 4.0));
    assert!(d.abs() < 1e-9 && (t - 125.0).abs() < 1e-9);
}

fn with_options(options: &str) -> String {
    format!(
        r#"{{"targets": [{{"id": "T1", "length_m": 31.25, "beam_m": 9.6, {CV}}}], "options": {options}}}"#
    )
}

#[test]
fn options_override_the_named_fields_and_keep_the_other_defaults() {
    let t = parse(&with_options(
        r#"{"min_passing_distance_m": 80, "port_turn_weight": 0, "exact_under_way": true,
            "domain": {"ahead_l": 8}, "uncertainty": {"growth_m_per_s": 0.1},
            "risk": {"tcpa_s": 600}}"#,
    ))
    .unwrap();
    let expected = TrafficOptions {
        min_passing_distance_m: 80.0,
        port_turn_weight: 0.0,
        exact_under_way: true,
        domain: DomainShape {
            ahead_l: 8.0,
            ..DomainShape::default()
        },
        uncertainty: Uncertainty {
            growth_m_per_s: 0.1,
            ..Uncertainty::default()
        },
        risk: colregs::RiskThresholds {
            tcpa_s: 600.0,
            ..colregs::RiskThresholds::default()
        },
        ..TrafficOptions::default()
    };
    assert_eq!(t.options, expected);
    // no options: the defaults, and none written back (the file's bytes as before)
    let plain = parse(&one(CV)).unwrap();
    assert_eq!(plain.options, TrafficOptions::default());
    assert!(!plain.to_json().contains("options"));
}

#[test]
fn options_written_read_back_equal() {
    let t = parse(&with_options(
        r#"{"stand_on_weight": 15.5, "wait_step_s": 2.5, "domain": {"port_l": 2}}"#,
    ))
    .unwrap();
    let again = parse(&t.to_json()).unwrap();
    assert_eq!(again.options, t.options);
    // a shifted clock and a prediction keep them
    assert_eq!(t.from_clock(30.0).unwrap().options, t.options);
    assert_eq!(t.predicted_at(30.0).options, t.options);
}

#[test]
fn bad_options_name_the_field() {
    for (options, field, kind) in [
        (
            r#"{"port_turn_wieght": 1}"#,
            "options.port_turn_wieght",
            ErrorKind::FileFormat,
        ),
        (
            r#"{"domain": {"bow_l": 1}}"#,
            "options.domain.bow_l",
            ErrorKind::FileFormat,
        ),
        (r#"{"domain": 3}"#, "options.domain", ErrorKind::FileFormat),
        (
            r#"{"stand_on_weight": "x"}"#,
            "options.stand_on_weight",
            ErrorKind::FileFormat,
        ),
        (
            r#"{"exact_under_way": 1}"#,
            "options.exact_under_way",
            ErrorKind::FileFormat,
        ),
        (r#"[1]"#, "options", ErrorKind::FileFormat),
        (
            r#"{"port_turn_weight": -1}"#,
            "options.port_turn_weight",
            ErrorKind::InvalidInput,
        ),
        (
            r#"{"wait_step_s": 0}"#,
            "options.wait_step_s",
            ErrorKind::InvalidInput,
        ),
        (
            r#"{"uncertainty": {"base_m": 1e12}}"#,
            "options.uncertainty.base_m",
            ErrorKind::InvalidInput,
        ),
    ] {
        let e = parse(&with_options(options)).unwrap_err();
        assert_eq!(e.kind(), kind, "{options}: {e}");
        let t = traffic_error(Err(e));
        assert_eq!(t.field.as_deref(), Some(field), "{options}");
        assert_eq!(t.path.as_deref(), Some(Path::new("t.json")), "{options}");
    }
    // from an API: NaN as a string is an invalid value, naming the field
    let v = serde_json::json!({"targets": [], "options": {"domain_weight": "NaN"}});
    let e = traffic_error(Traffic::from_api_value(&v));
    assert_eq!(e.problem, TrafficProblem::InvalidValue);
    assert_eq!(e.field.as_deref(), Some("options.domain_weight"));
}
