use usv_engine::dynamics::environment::{Current, Environment, Wind};
use usv_engine::dynamics::{Model, Vessel};
use usv_engine::{PlanOptions, Planner, PlannerOptions, bundled, follow};

fn main() {
    let scenario = bundled::crossing().unwrap();
    let map = scenario.map.clone();
    let planner =
        Planner::new(scenario.map, scenario.primitives, &PlannerOptions::default()).unwrap();
    let plan = planner
        .plan(&scenario.start, &scenario.goal, &PlanOptions::default())
        .unwrap();
    let model = Model::new(Vessel::gunnerus()).unwrap();
    {
        let hull = usv_engine::lattice::map::HullOutline::new(&planner.primitive_set().spec.footprint.polygon_m).unwrap();
        let mut worst = (f64::INFINITY, 0.0, 0.0, 0.0);
        for p in &plan.poses {
            let c = map.hull_clearance_at(&hull, p.x_m, p.y_m, p.heading_rad, 50.0).unwrap();
            if c.distance_m < worst.0 { worst = (c.distance_m, p.x_m, p.y_m, p.t_s); }
        }
        println!("plan's own min clearance {:.2} at ({:.1},{:.1}) t {:.1}", worst.0, worst.1, worst.2, worst.3);
    }
    for (name, env) in [
        ("calm", Environment::CALM),
        (
            "windy",
            Environment {
                wind: Wind {
                    speed_m_s: 10.0,
                    direction_from_rad: 4.0,
                },
                current: Current {
                    speed_m_s: 0.5,
                    direction_rad: 1.0,
                },
            },
        ),
    ] {
        let options = follow::FollowOptions {
            environment: env,
            ..Default::default()
        };
        let run = follow::sail_planned(
            &model,
            &planner,
            &PlannerOptions::default(),
            &PlanOptions::default(),
            &plan,
            scenario.goal,
            &map,
            &options,
        )
        .unwrap();
        let m = &run.metrics;
        println!(
            "{name}: arrived {} at {:?} planned {:.1} err {:?} xte rms {:.2} max {:.2} hdg rms {:.3} clr {:.1} coll {} sat {:.3} wall {:.3}s sim {:.0}s",
            m.arrived, m.arrival_time_s, m.planned_arrival_s, m.arrival_error, m.cross_track_rms_m, m.cross_track_max_m,
            m.heading_error_rms_rad, m.min_clearance_m, m.collisions, m.saturation_fraction, m.wall_time_s, m.simulated_s
        );
        if let Some(s) = run.samples.iter().find(|s| s.collision) {
            println!("  first contact t {:.1} at ({:.1}, {:.1}) hdg {:.2} xte {:.2} mode {:?}", s.t_s, s.x_m, s.y_m, s.heading_rad, s.cross_track_m, s.mode);
        }
        if std::env::args().any(|a| a == "-v") {
            for s in run.samples.iter().step_by(20).take(60) {
                println!("  t {:6.1} mode {:?} xte {:6.2} along {:6.2} hdg_err {:6.3} dh {:6.3} r {:6.4} u {:5.2} crab {:6.3} guid {:6.3} thr {:?} ang {:?}",
                    s.t_s, s.mode, s.cross_track_m, s.along_track_m, s.heading_error_rad, s.desired_heading_rad - s.heading_rad, s.yaw_rate_rad_s, s.speed_m_s, s.crab_angle_rad, s.guidance_error_rad,
                    s.thrust_n.iter().map(|x| (x/1000.0).round()).collect::<Vec<_>>(), s.angle_rad.iter().map(|x| (x*100.0).round()/100.0).collect::<Vec<_>>());
            }
        }
    }
}
