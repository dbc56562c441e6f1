//! The thesis' two path-following tests (its §4.2) at about 3 kn (1.54 m/s), for both
//! followers: [`LosFollower`] with its default settings and the thesis' trolley-steering
//! PID ([`TrolleyPidFollower`]), in the thesis' settings and scaled to the hull. Each run is
//! the full 6-DOF model stepped by RK4 at dt = 0.01 s with the follower called every step,
//! starting on the path at speed (the thesis' runs were at a constant speed).
//!
//! - (a) a sinusoid, amplitude 20 m, wavelength 300 m: the tightest bend has a radius of
//!   λ²/(4π² A) = 114 m and the path crosses its axis at 23°. At 1.54 m/s the model's
//!   tightest steady turn is ≈ 30 m (the turn table of `usv analyse`), so the bends ask
//!   about a quarter of it: a curve a 31 m vessel can follow, unlike one scaled to the
//!   thesis' handle. The thesis kept the deviation under 3 m.
//! - (b) a circle of radius 100 m: r = U/R = 0.015 rad/s, under a third of what the model
//!   sustains at that speed (0.05 rad/s). The thesis settled at about 5 m off it (its
//!   handle's length).

use std::sync::Arc;

use usv_dynamics::environment::EnvironmentSchedule;
use usv_dynamics::follower::{Follower, FollowerConfig, FollowerMode, LosConfig, TrolleyConfig};
use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
use usv_dynamics::simulate::rk4_step;
use usv_dynamics::{Model, State, Vessel};

/// The thesis' test speed, 3 kn (m/s).
const SPEED_M_S: f64 = 1.54;
const DT_S: f64 = 0.01;

/// Samples a curve given by arc-length-free parameter `x` → (north, east, heading,
/// curvature) every `step` of `x`, at the test speed (the time from the arc length).
fn path_of(
    xs: impl Iterator<Item = f64>,
    curve: impl Fn(f64) -> (f64, f64, f64, f64),
) -> ReferencePath {
    let mut points: Vec<PathPoint> = Vec::new();
    let mut s = 0.0;
    for x in xs {
        let (north_m, east_m, heading_rad, curvature_1_m) = curve(x);
        if let Some(last) = points.last() {
            s += (north_m - last.north_m).hypot(east_m - last.east_m);
        }
        points.push(PathPoint {
            north_m,
            east_m,
            heading_rad,
            curvature_1_m,
            speed_m_s: SPEED_M_S,
            t_s: s / SPEED_M_S,
        });
    }
    ReferencePath::new(points, 2.0).unwrap()
}

/// (a): east = A sin(2π north/λ), three wavelengths, sampled every 1.25 m of north (the
/// thesis lattice's spacing; 1.25–1.35 m of arc).
fn sinusoid(amplitude_m: f64, wavelength_m: f64) -> ReferencePath {
    let k = std::f64::consts::TAU / wavelength_m;
    let n = (3.0 * wavelength_m / 1.25) as usize;
    path_of((0..=n).map(|i| 1.25 * i as f64), |x| {
        let slope = amplitude_m * k * (k * x).cos();
        let second = -amplitude_m * k * k * (k * x).sin();
        // heading clockwise from north; curvature positive turning to starboard
        (
            x,
            amplitude_m * (k * x).sin(),
            slope.atan(),
            second / (1.0 + slope * slope).powf(1.5),
        )
    })
}

/// (b): a circle of radius R turning to starboard from heading north at the origin (its
/// centre R to the east), 1.5 laps, sampled every 1.25 m of arc.
fn circle(radius_m: f64) -> ReferencePath {
    let n = (1.5 * std::f64::consts::TAU * radius_m / 1.25) as usize;
    path_of((0..=n).map(|i| 1.25 * i as f64 / radius_m), |th| {
        (
            radius_m * th.sin(),
            radius_m * (1.0 - th.cos()),
            th,
            1.0 / radius_m,
        )
    })
}

/// What a run measured.
#[derive(Debug)]
struct Run {
    /// max |cross-track| after the transient (m).
    max_m: f64,
    /// RMS cross-track after the transient (m).
    rms_m: f64,
    /// Mean speed along the path after the transient (m/s).
    mean_speed_m_s: f64,
    /// The last |cross-track| (m).
    last_m: f64,
    /// Simulated time (s).
    t_s: f64,
    /// Every state and signal stayed finite.
    finite: bool,
}

/// Runs `config` on `path` from its start at the test speed for up to `duration_s` (or to
/// the end of the path), measuring after `transient_s`.
fn run(config: &FollowerConfig, path: &ReferencePath, transient_s: f64, duration_s: f64) -> Run {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let env = EnvironmentSchedule::constant(Default::default());
    let first = path.points()[0];
    let mut s = State::default();
    s.eta[0] = first.north_m;
    s.eta[1] = first.east_m;
    s.eta[5] = first.heading_rad;
    s.nu[0] = SPEED_M_S;
    // the thrust that holds the speed (surge damping), so that the run starts steady
    let d = model.damping();
    let resistance = d.linear[(0, 0)] * SPEED_M_S + d.quadratic[0] * SPEED_M_S * SPEED_M_S;
    for t in &mut s.thrusters[..model.thruster_count()] {
        t.thrust_n = resistance / model.thruster_count() as f64;
    }
    let mut follower: Box<dyn Follower> = config
        .build(&model, Arc::new(path.clone()), DT_S, &s)
        .unwrap();
    let (mut max_m, mut sum2, mut sum_u, mut count) = (0.0_f64, 0.0, 0.0, 0usize);
    let mut finite = true;
    let mut last_m = 0.0;
    let mut t = 0.0;
    let steps = (duration_s / DT_S) as usize;
    for k in 0..steps {
        t = k as f64 * DT_S;
        let cmd = follower.command(t, &s);
        s = rk4_step(&model, t, &s, &cmd, &env, DT_S);
        let sig = *follower.signals();
        finite &= s.eta.iter().chain(s.nu.iter()).all(|v| v.is_finite())
            && sig.cross_track_m.is_finite()
            && sig.guidance_error_rad.is_finite();
        if !finite || sig.mode != FollowerMode::Sailing {
            break;
        }
        last_m = sig.cross_track_m.abs();
        if t >= transient_s {
            max_m = max_m.max(last_m);
            sum2 += last_m * last_m;
            sum_u += sig.speed_m_s;
            count += 1;
        }
    }
    let n = count.max(1) as f64;
    Run {
        max_m,
        rms_m: (sum2 / n).sqrt(),
        mean_speed_m_s: sum_u / n,
        last_m,
        t_s: t,
        finite,
    }
}

/// The sinusoid's transient: the first 60 s (the run starts on the path at speed).
const SINE_TRANSIENT_S: f64 = 60.0;
/// The circle's: the first 200 s (a third of a lap), after which it has settled.
const CIRCLE_TRANSIENT_S: f64 = 200.0;
const DURATION_S: f64 = 600.0;

fn sine_run(config: &FollowerConfig, name: &str) -> Run {
    let r = run(config, &sinusoid(20.0, 300.0), SINE_TRANSIENT_S, DURATION_S);
    println!("{name}, sinusoid A 20 m, λ 300 m: {r:?}");
    r
}

fn circle_run(config: &FollowerConfig, name: &str) -> Run {
    let r = run(config, &circle(100.0), CIRCLE_TRANSIENT_S, DURATION_S);
    println!("{name}, circle R 100 m: {r:?}");
    r
}

/// Finite, sailed to the end of the run, at the thesis' speed.
fn assert_sailed(r: &Run) {
    assert!(r.finite, "{r:?}");
    assert!(r.t_s > DURATION_S - 1.0, "stopped early: {r:?}");
    assert!((r.mean_speed_m_s - SPEED_M_S).abs() < 0.05, "speed: {r:?}");
}

// Measured (max / RMS |cross-track| after the transient): LOS 0.82 / 0.53 m on the
// sinusoid, 0.40 / 0.12 m on the circle; the scaled trolley 1.94 / 1.20 m and
// 1.15 / 1.12 m; the thesis' trolley loses both paths (> 100 m).

#[test]
fn los_follows_the_sinusoid() {
    let r = sine_run(&FollowerConfig::Los(LosConfig::default()), "LOS");
    assert_sailed(&r);
    assert!(r.max_m <= 1.5 && r.rms_m <= 1.0, "{r:?}");
}

#[test]
fn los_settles_on_the_circle() {
    let r = circle_run(&FollowerConfig::Los(LosConfig::default()), "LOS");
    assert_sailed(&r);
    assert!(r.max_m <= 1.0 && r.last_m <= 0.5, "{r:?}");
}

#[test]
fn the_scaled_trolley_follows_the_sinusoid() {
    let r = sine_run(
        &FollowerConfig::TrolleyPid(TrolleyConfig::default()),
        "scaled trolley",
    );
    assert_sailed(&r);
    assert!(r.max_m <= 3.0 && r.rms_m <= 1.5, "{r:?}");
}

#[test]
fn the_scaled_trolley_settles_on_the_circle() {
    // the thesis settled about 5 m off (its handle's length); a hull-length handle settles
    // within about a metre: its steady corner cutting, d²/2R ≈ 5 m, is taken up by the
    // drift angle of the turn (the bow points inside the course) and the integrator
    let r = circle_run(
        &FollowerConfig::TrolleyPid(TrolleyConfig::default()),
        "scaled trolley",
    );
    assert_sailed(&r);
    assert!(r.max_m <= 2.0 && r.last_m <= 1.5, "{r:?}");
}

/// The thesis' numbers do not follow a 31 m, 418 t hull: the loop oscillates with growing
/// amplitude, and once the vessel is more than the handle (5 m) off the path the handle
/// finds no point, β = 0 and the vessel is lost (see `TrolleyConfig::scaled`). Asserted
/// as found, so that a change that makes it follow is noticed (and the docs updated).
#[test]
fn the_thesis_trolley_loses_a_31_m_hull() {
    let thesis = FollowerConfig::TrolleyPid(TrolleyConfig::thesis());
    for r in [
        sine_run(&thesis, "thesis trolley"),
        circle_run(&thesis, "thesis trolley"),
    ] {
        assert!(r.finite, "{r:?}");
        assert!(r.max_m > 5.0, "it follows now: {r:?}");
    }
}
