//! The model analysis, computed from simulations: checks against the physics and against
//! independent evaluations of the model.

use usv_dynamics::analysis::{AnalysisConfig, M_S_PER_KNOT, analyse};
use usv_dynamics::environment::Environment;
use usv_dynamics::kinematic::{Pose2, arc};
use usv_dynamics::model::{Model, State};
use usv_dynamics::vessel::Vessel;

#[test]
fn analysis_of_the_calibrated_gunnerus() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let a = analyse(&model, &AnalysisConfig::default());
    // calibrated top speed: 12.6 kn within 3 %
    assert!(
        (a.top_speed_kn - 12.6).abs() / 12.6 < 0.03,
        "{} kn",
        a.top_speed_kn
    );
    assert!((a.top_speed_m_s / M_S_PER_KNOT - a.top_speed_kn).abs() < 1e-9);

    // the turn table spans 0..top speed; turning needs speed: r_max(0) = 0 = r_max(top)
    let rows = &a.turn_rate;
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[0].speed_m_s, 0.0);
    assert!((rows[10].speed_m_s - a.top_speed_m_s).abs() < 1e-9);
    assert!(rows[0].max_turn_rate_rad_s.abs() < 1e-12 && rows[10].max_turn_rate_rad_s.abs() < 1e-9);
    for r in &rows[1..10] {
        assert!(r.max_turn_rate_rad_s > 0.01, "{r:?}");
        let radius = r.turn_radius_m.unwrap();
        assert!((radius * r.max_turn_rate_rad_s - r.speed_m_s).abs() < 1e-9);
    }
    assert!(
        a.steady_turns.iter().all(|t| t.converged),
        "every steady turn converged"
    );

    // turning circle: the heading passes 90° before 180°; the tactical diameter is close to
    // the steady diameter; the steady turn is one of the sweep's turns (35° azimuth lies
    // between the sweep's 30° and 40°)
    let tc = &a.turning_circle;
    assert!(tc.advance_m > 0.0 && tc.transfer_m > 0.0 && tc.tactical_diameter_m > tc.transfer_m);
    assert!(tc.time_to_90_deg_s < tc.time_to_180_deg_s);
    assert!((tc.tactical_diameter_m - tc.steady_diameter_m).abs() < 0.3 * tc.steady_diameter_m);
    let r30 = a
        .steady_turns
        .iter()
        .find(|t| (t.azimuth_rad.to_degrees() - 30.0).abs() < 1e-9)
        .unwrap();
    let r40 = a
        .steady_turns
        .iter()
        .find(|t| (t.azimuth_rad.to_degrees() - 40.0).abs() < 1e-9)
        .unwrap();
    let (lo, hi) = (
        r30.turn_rate_rad_s.min(r40.turn_rate_rad_s),
        r30.turn_rate_rad_s.max(r40.turn_rate_rad_s),
    );
    assert!(tc.steady_turn_rate_rad_s >= lo - 1e-4 && tc.steady_turn_rate_rad_s <= hi + 1e-4);

    // acceleration at rest with full thrust: F / (m + A11) (pure surge: M's first row is
    // m + A11 with no coupling in this preset)
    let m11 = model.mass_matrix()[(0, 0)];
    assert!(
        (a.acceleration.max_accel_m_s2 - model.max_total_thrust_n() / m11).abs()
            < 1e-3 * a.acceleration.max_accel_m_s2
    );
    assert!(a.acceleration.time_to_90_percent_s > 0.0);

    // crash stop: distance at least the coast-down at the largest deceleration (v²/2a)
    let st = &a.stopping;
    assert!(st.stopping_distance_m > a.top_speed_m_s.powi(2) / (2.0 * st.max_decel_m_s2));
    assert!(st.stopping_distance_m < a.top_speed_m_s * st.stopping_time_s);

    // zig-zag: overshoots are found and positive
    assert!(a.zigzag.first_overshoot_rad.unwrap() > 0.0);

    // lattice limits: κ = r/v, monotone table, accel limits positive below top speed
    let l = &a.lattice_limits;
    assert_eq!(l.per_speed.len(), rows.len());
    for (lim, row) in l.per_speed.iter().zip(rows).skip(1) {
        assert!((lim.max_curvature_1_m * lim.speed_m_s - row.max_turn_rate_rad_s).abs() < 1e-12);
    }
    assert!(
        l.per_speed[..10]
            .iter()
            .all(|p| p.max_accel_m_s2 > 0.0 && p.max_decel_m_s2 > 0.0)
    );
    assert!(
        l.is_feasible(3.0, 0.5 * l.max_curvature_at(3.0))
            && !l.is_feasible(3.0, 2.0 * l.max_curvature_at(3.0))
    );
    assert!(l.max_curvature_at(0.0) > 0.0, "κ at v → 0 is the limit r/v");
}

#[test]
fn steady_turn_of_the_dynamic_model_is_a_kinematic_arc() {
    // a steady turn of the 6-DOF model moves the vessel along the kinematic model's arc
    // (with the course angle ψ + β in place of the heading)
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let f = model.vessel().thrusters[0].max_thrust_n;
    let cmd = usv_dynamics::Command::uniform(f, -40f64.to_radians());
    let env = usv_dynamics::environment::EnvironmentSchedule::constant(Environment::CALM);
    let mut s = State {
        nu: nalgebra::Vector6::new(3.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        ..State::default()
    };
    for t in s.thrusters.iter_mut() {
        *t = cmd.thrusters[0];
    }
    let dt = 0.05;
    for k in 0..12_000 {
        s = usv_dynamics::simulate::rk4_step(&model, k as f64 * dt, &s, &cmd, &env, dt);
    }
    let (v, r) = (s.speed_m_s(), s.nu[5]);
    let course = s.eta[5] + s.nu[1].atan2(s.nu[0]);
    let start = Pose2 {
        x_m: s.eta[0],
        y_m: s.eta[1],
        heading_rad: course,
    };
    let mut e = s;
    for k in 0..400 {
        e = usv_dynamics::simulate::rk4_step(&model, k as f64 * dt, &e, &cmd, &env, dt);
    }
    let p = arc(&start, r / v, v * 20.0);
    assert!(
        (p.x_m - e.eta[0]).hypot(p.y_m - e.eta[1]) < 0.05,
        "{p:?} vs {:?}",
        (e.eta[0], e.eta[1])
    );
}

#[test]
fn analysis_at_dt_0_05_matches_dt_0_01() {
    // the analysis runs at dt = 0.05 s for speed; its numbers must not depend on it
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let coarse = analyse(&model, &AnalysisConfig::default());
    let fine = analyse(
        &model,
        &AnalysisConfig {
            dt_s: 0.01,
            ..AnalysisConfig::default()
        },
    );
    assert!((coarse.top_speed_m_s - fine.top_speed_m_s).abs() < 1e-4);
    for (a, b) in coarse.turn_rate.iter().zip(&fine.turn_rate) {
        assert!(
            (a.max_turn_rate_rad_s - b.max_turn_rate_rad_s).abs() < 2e-4,
            "{a:?} vs {b:?}"
        );
    }
    let (a, b) = (&coarse.turning_circle, &fine.turning_circle);
    assert!(
        (a.tactical_diameter_m - b.tactical_diameter_m).abs() < 0.5,
        "{} vs {}",
        a.tactical_diameter_m,
        b.tactical_diameter_m
    );
    assert!((coarse.stopping.stopping_distance_m - fine.stopping.stopping_distance_m).abs() < 0.5);
}

#[test]
fn lattice_limits_alone_equal_the_full_analysis() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let config = AnalysisConfig::default();
    let full = analyse(&model, &config);
    let alone = usv_dynamics::analysis::lattice_limits(&model, &config);
    assert_eq!(alone, full.lattice_limits);
    assert_eq!(
        alone.turn_on_the_spot_rad_s,
        full.turn_on_the_spot.turn_rate_rad_s
    );
}

#[test]
fn turn_on_the_spot_matches_a_plain_simulation() {
    // independently: port azimuth full ahead, starboard full astern, 20 simulated minutes
    // (the computation `examples/turn_on_the_spot.rs` did before it moved into the library)
    use usv_dynamics::environment::EnvironmentSchedule;
    use usv_dynamics::simulate::{SimOptions, simulate};
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let f = model.vessel().thrusters[0].max_thrust_n;
    let mut command = usv_dynamics::Command::uniform(f, 0.0);
    command.thrusters[1].thrust_n = -f;
    let trajectory = simulate(
        &model,
        State::at_rest(model.equilibrium()),
        1200.0,
        SimOptions {
            dt_s: 0.05,
            record_every: 100,
        },
        &EnvironmentSchedule::constant(Environment::CALM),
        |_, _| command,
    );
    let r = trajectory.samples.last().unwrap().nu[5];
    let t = usv_dynamics::analysis::turn_on_the_spot(&model, &AnalysisConfig::default());
    assert!(t.converged && r > 0.0, "a starboard turn: {r}");
    assert!((t.turn_rate_rad_s - r).abs() < 1e-5, "{t:?} vs {r}");
    assert_eq!(t.thrust_n, f);
    assert!((t.turn_rate_rad_s - 0.0141).abs() < 5e-4);
}

#[test]
fn interpolated_limits_between_table_rows() {
    let model = Model::new(Vessel::gunnerus()).unwrap();
    let l = usv_dynamics::analysis::lattice_limits(&model, &AnalysisConfig::default());
    let (a, b) = (&l.per_speed[3], &l.per_speed[4]);
    let v = 0.25 * a.speed_m_s + 0.75 * b.speed_m_s;
    let mix = |x: f64, y: f64| 0.25 * x + 0.75 * y;
    let close = |x: f64, y: f64| (x - y).abs() < 1e-12 * y.abs().max(1.0);
    assert!(close(
        l.max_accel_at(v),
        mix(a.max_accel_m_s2, b.max_accel_m_s2)
    ));
    assert!(close(
        l.max_decel_at(v),
        mix(a.max_decel_m_s2, b.max_decel_m_s2)
    ));
    assert!(close(
        l.max_curvature_rate_at(v).unwrap(),
        mix(
            a.max_curvature_rate_1_m2.unwrap(),
            b.max_curvature_rate_1_m2.unwrap()
        )
    ));
    // below the first row with a rate: that row's value; above the top speed: none
    let first = l.per_speed[1].max_curvature_rate_1_m2.unwrap();
    assert_eq!(l.max_curvature_rate_at(0.1), Some(first));
    assert_eq!(l.max_curvature_rate_at(l.top_speed_m_s + 0.1), None);
}
