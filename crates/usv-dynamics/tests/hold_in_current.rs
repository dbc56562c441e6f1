//! Holding the end of a path in wind and current that push the hull sideways harder than
//! R/V Gunnerus' two aft azimuths can push back (a 0.5 m/s current on the beam and a
//! 10 m/s wind on the quarter): the hold learns the force, turns the hull into it and
//! keeps the position with surge. Holding the planned heading instead drifts the hull
//! away at about the current's speed (75 m in 300 s, measured on the bundled crossing
//! before the weathervaning hold).

use std::sync::Arc;

use usv_dynamics::environment::{Current, Environment, EnvironmentSchedule, Wind};
use usv_dynamics::follower::{FollowerConfig, FollowerMode, LosConfig, TrolleyConfig};
use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::{Model, State, Vessel};

const DT_S: f64 = 0.01;

/// A 40 m leg due north at 0.5 m/s, stopping at its end (40 m north of the origin).
fn short_leg() -> ReferencePath {
    let points = (0..=40)
        .map(|i| {
            let s = f64::from(i);
            PathPoint {
                north_m: s,
                east_m: 0.0,
                heading_rad: 0.0,
                curvature_1_m: 0.0,
                speed_m_s: if i == 40 { 0.0 } else { 0.5 },
                t_s: s / 0.5,
            }
        })
        .collect();
    ReferencePath::new(points, 2.0).unwrap()
}

/// Starts at rest on the path's end and holds it for `duration_s`; the largest distance
/// from the end over the last `tail_s` and the last one (m).
fn hold(config: &FollowerConfig, duration_s: f64, tail_s: f64) -> (f64, f64) {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let env = EnvironmentSchedule::constant(Environment {
        // pushes east (the beam of a hull heading north) and from the south-west
        current: Current {
            speed_m_s: 0.5,
            direction_rad: std::f64::consts::FRAC_PI_2,
        },
        wind: Wind {
            speed_m_s: 10.0,
            direction_from_rad: 225f64.to_radians(),
        },
    });
    let path = short_leg();
    let end = path.end();
    let mut s = State::at_rest(model.equilibrium());
    s.eta[0] = end.north_m;
    s.eta[1] = end.east_m;
    let mut follower = config.build(&model, Arc::new(path), DT_S, &s).unwrap();
    let (mut worst_m, mut last_m) = (0.0_f64, 0.0);
    let steps = (duration_s / DT_S) as usize;
    for k in 0..steps {
        let t = k as f64 * DT_S;
        let cmd = follower.command(t, &s);
        s = rk4_step(&model, t, &s, &cmd, &env, DT_S);
        assert!(s.eta.iter().all(|v| v.is_finite()), "state at {t} s: {s:?}");
        last_m = (s.eta[0] - end.north_m).hypot(s.eta[1] - end.east_m);
        if t >= duration_s - tail_s {
            assert_eq!(follower.signals().mode, FollowerMode::Holding);
            worst_m = worst_m.max(last_m);
        }
    }
    (worst_m, last_m)
}

#[test]
fn both_followers_hold_the_end_bow_into_wind_and_current() {
    let loa = Vessel::gunnerus().hull.length_overall_m;
    for (name, config) in [
        ("LOS", FollowerConfig::Los(LosConfig::default())),
        (
            "trolley",
            FollowerConfig::TrolleyPid(TrolleyConfig::scaled(loa)),
        ),
    ] {
        let (worst_m, last_m) = hold(&config, 900.0, 300.0);
        println!("{name}: worst {worst_m:.2} m over the last 300 s, last {last_m:.2} m");
        // measured: LOS 12.8 m, trolley-PID 12.4 m (the bow's slow swing leaves the hull
        // oscillating ±10 m across it, a period of about 240 s)
        assert!(worst_m < 20.0, "{name}: {worst_m} m, last {last_m} m");
    }
}
