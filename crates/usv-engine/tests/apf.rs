//! The potential-field planner: the thesis' scene (stuck where the lattice planner finds a
//! path), collision freedom of its successful paths checked independently of it, the
//! turning limit of its kinematic variant, its outcomes, and its errors against the lattice
//! planner's.

use std::f64::consts::{FRAC_PI_2, PI};

use usv_engine::apf::{self, ApfOptions, ApfOutcome, ApfPath, PolygonScene, Steering};
use usv_engine::bundled::{self, BundledMap};
use usv_engine::compare::{self, CompareOptions, PlannerKind, sample_pairs};
use usv_engine::lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_engine::lattice::search::SearchError;
use usv_engine::{Error, ErrorKind, Field, MapPose, PlanOptions, Planner, PlannerOptions};

fn maps() -> Vec<BundledMap> {
    bundled::maps().unwrap()
}

fn map_named(name: &str) -> BundledMap {
    maps().into_iter().find(|m| m.name == name).unwrap()
}

fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
        .clamp(0.0, 1.0);
    (p[0] - a[0] - t * ab[0]).hypot(p[1] - a[1] - t * ab[1])
}

fn polygon_distance(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| point_segment_distance(p, poly[i], poly[(i + 1) % poly.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Even–odd point in polygon, written here so the check does not share the planner's code.
fn in_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Every 2 cm along every segment: inside the map and in a free cell.
fn assert_free_on_map(map: &OccupancyMap, path: &ApfPath, what: &str) {
    for (i, w) in path.points.windows(2).enumerate() {
        let n = 50;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = (
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            );
            let cell = map.cell_of_point(x, y);
            assert!(
                cell.is_some(),
                "{what}: segment {i} leaves the map at ({x}, {y})"
            );
            let (c, r) = cell.unwrap();
            assert_eq!(
                map.occupancy(c, r),
                Some(Occupancy::Free),
                "{what}: segment {i} crosses cell ({c}, {r})"
            );
        }
    }
}

#[test]
fn thesis_scene_field_is_stuck_near_the_concave_obstacle_and_the_lattice_finds_a_path() {
    let scene = PolygonScene::thesis();
    let (s, g) = PolygonScene::thesis_start_goal();
    // the thesis' image pixels (400, 350) → (300, 50) are (400, 150) → (300, 450) on the map
    assert_eq!((s, g), ([400.0, 150.0], [300.0, 450.0]));
    let start = MapPose::at_rest(s[0], s[1], FRAC_PI_2);
    let goal = MapPose::at_rest(g[0], g[1], FRAC_PI_2);
    let concave = &scene.polygons[2];
    assert_eq!(concave.len(), 11, "the third polygon is the concave one");
    let check_stuck = |path: &ApfPath, what: &str| {
        let ApfOutcome::Stuck {
            x_m,
            y_m,
            distance_to_goal_m,
        } = path.outcome
        else {
            panic!(
                "{what}: the field should be stuck, it ended {:?}",
                path.outcome
            );
        };
        let at = [x_m, y_m];
        let d_concave = polygon_distance(concave, at);
        assert!(
            d_concave < 25.0,
            "{what}: stuck {d_concave} m from the concave obstacle"
        );
        for (i, poly) in scene.polygons.iter().enumerate() {
            assert!(
                i == 2 || polygon_distance(poly, at) > d_concave,
                "{what}: nearer polygon {i}"
            );
        }
        // below the obstacle, between the start and it: the goal lies beyond it
        assert!(
            y_m < 302.0 && distance_to_goal_m > 100.0,
            "{what}: stuck at {at:?}"
        );
    };
    let on_polygons = apf::plan_on_polygons(&scene, &start, &goal, &ApfOptions::default()).unwrap();
    check_stuck(&on_polygons, "polygons");
    // the same on the bundled map drawn from the polygons (closest points from the
    // distance field's feature transform)
    let m = map_named("thesis_scene");
    let on_map = apf::plan_on_map(&m.map, &start, &goal, &ApfOptions::default()).unwrap();
    check_stuck(&on_map, "map");
    // the lattice planner finds a path from the same start; its goal is the scene's,
    // (310, 460): the thesis' goal is 16 m from an obstacle, too close for the 31 m hull
    let set = bundled::gunnerus_primitives().unwrap();
    let planner = Planner::new(m.map.clone(), set, &PlannerOptions::default()).unwrap();
    let plan = planner
        .plan(&start, &m.scenario.goal, &PlanOptions::default())
        .unwrap();
    let end = plan.poses.last().unwrap();
    assert!((end.x_m - 310.0).hypot(end.y_m - 460.0) < 4.0);
    assert!(plan.length_m > (310.0f64 - 400.0).hypot(460.0 - 150.0));
}

#[test]
fn field_paths_that_reach_the_goal_are_collision_free_for_a_point() {
    let mut reached = 0;
    for m in maps() {
        let pairs = sample_pairs(&m.map, 4, 3, 20.0, 150.0);
        for (i, p) in pairs.iter().enumerate() {
            for steering in [
                Steering::Holonomic,
                Steering::Kinematic {
                    kappa_max_rad_m: 0.05,
                },
            ] {
                let options = ApfOptions {
                    steering,
                    ..ApfOptions::default()
                };
                let path = apf::plan_on_map(&m.map, &p.start, &p.goal, &options).unwrap();
                if path.reached() {
                    reached += 1;
                    assert_free_on_map(&m.map, &path, &format!("{} pair {i} {steering:?}", m.name));
                    let end = path.points.last().unwrap();
                    assert!(
                        (end[0] - p.goal.x_m).hypot(end[1] - p.goal.y_m)
                            <= options.goal_tolerance_m
                    );
                }
            }
        }
    }
    assert!(
        reached >= 5,
        "only {reached} field paths reached their goal: the check says little"
    );
    // on the thesis' polygons, against the polygons themselves
    let scene = PolygonScene::thesis();
    let mut reached_polygons = 0;
    for (s, g) in [
        ([20.0, 20.0], [480.0, 480.0]),
        ([400.0, 150.0], [60.0, 60.0]),
        ([30.0, 480.0], [470.0, 300.0]),
        ([200.0, 30.0], [200.0, 470.0]),
    ] {
        let path = apf::plan_on_polygons(
            &scene,
            &MapPose::at_rest(s[0], s[1], 0.0),
            &MapPose::at_rest(g[0], g[1], 0.0),
            &ApfOptions::default(),
        )
        .unwrap();
        if !path.reached() {
            continue;
        }
        reached_polygons += 1;
        for w in path.points.windows(2) {
            for k in 0..=50 {
                let t = k as f64 / 50.0;
                let q = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ];
                assert!(
                    scene.polygons.iter().all(|poly| !in_polygon(poly, q)),
                    "{s:?} → {g:?}: {q:?} in an obstacle"
                );
                assert!((0.0..=500.0).contains(&q[0]) && (0.0..=500.0).contains(&q[1]));
            }
        }
    }
    assert!(
        reached_polygons >= 2,
        "only {reached_polygons} polygon paths reached"
    );
}

#[test]
fn the_kinematic_field_never_turns_tighter_than_kappa_max() {
    for m in maps() {
        for (i, p) in sample_pairs(&m.map, 3, 11, 20.0, 150.0).iter().enumerate() {
            for kappa in [0.0136, 0.1] {
                let options = ApfOptions::default().kinematic(kappa);
                let path = apf::plan_on_map(&m.map, &p.start, &p.goal, &options).unwrap();
                // the direction of each step from the points, and the start heading
                let mut dirs = vec![p.start.heading_rad];
                dirs.extend(
                    path.points
                        .windows(2)
                        .map(|w| (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0])),
                );
                for (k, d) in dirs.windows(2).enumerate() {
                    let mut turn = (d[1] - d[0]) % (2.0 * PI);
                    if turn > PI {
                        turn -= 2.0 * PI;
                    }
                    if turn < -PI {
                        turn += 2.0 * PI;
                    }
                    let curvature = turn.abs() / options.step_m;
                    assert!(
                        curvature <= kappa * (1.0 + 1e-9) + 1e-12,
                        "{} pair {i} κ {kappa}: step {k} turns at {curvature} 1/m",
                        m.name
                    );
                }
            }
        }
    }
}

fn open_water(width: u32, height: u32, blocked: impl Fn(u32, u32) -> bool) -> OccupancyMap {
    let cells = (0..height)
        .flat_map(|r| (0..width).map(move |c| (c, r)))
        .map(|(c, r)| {
            if blocked(c, r) {
                Occupancy::Occupied
            } else {
                Occupancy::Free
            }
        })
        .collect();
    OccupancyMap::from_cells(width, height, 1.0, Origin::new(0.0, 0.0), cells).unwrap()
}

#[test]
fn each_outcome_is_reported_as_itself() {
    let empty = open_water(200, 200, |_, _| false);
    let (a, b) = (
        MapPose::at_rest(20.5, 100.5, 0.0),
        MapPose::at_rest(180.5, 100.5, 0.0),
    );
    let reached = apf::plan_on_map(&empty, &a, &b, &ApfOptions::default()).unwrap();
    assert_eq!(reached.outcome, ApfOutcome::Reached);
    assert!((reached.length_m - 160.0).abs() <= 1.0);
    let short = ApfOptions {
        max_steps: 50,
        ..ApfOptions::default()
    };
    let out = apf::plan_on_map(&empty, &a, &b, &short).unwrap();
    assert_eq!(out.steps(), 50);
    let ApfOutcome::OutOfSteps { distance_to_goal_m } = out.outcome else {
        panic!("{:?}", out.outcome)
    };
    assert!((distance_to_goal_m - 110.0).abs() < 1e-6);
    // a wall across the way: the holonomic field stops in front of it, stuck where the
    // repulsion (above 1 from 2.5 to 20.4 m) balances the pull
    let wall = open_water(200, 200, |c, r| {
        (100..104).contains(&c) && (40..160).contains(&r)
    });
    let stuck = apf::plan_on_map(&wall, &a, &b, &ApfOptions::default()).unwrap();
    let ApfOutcome::Stuck { x_m, y_m, .. } = stuck.outcome else {
        panic!("{:?}", stuck.outcome)
    };
    assert!(
        (75.0..90.0).contains(&x_m) && (y_m - 100.5).abs() < 5.0,
        "stuck at ({x_m}, {y_m})"
    );
    assert_free_on_map(&wall, &stuck, "wall");
    // a vessel that can hardly turn sails into it
    let stiff = ApfOptions::default().kinematic(1e-4);
    let hit = apf::plan_on_map(&wall, &a, &b, &stiff).unwrap();
    let ApfOutcome::Collided { x_m, off_map, .. } = hit.outcome else {
        panic!("{:?}", hit.outcome)
    };
    assert!(!off_map && (99.0..=101.0).contains(&x_m));
    assert_free_on_map(&wall, &hit, "the path before the contact");
    // and off the map, heading away from the goal
    let away = MapPose::at_rest(20.5, 100.5, PI);
    let off = apf::plan_on_map(&empty, &away, &b, &stiff).unwrap();
    assert!(
        matches!(off.outcome, ApfOutcome::Collided { off_map: true, .. }),
        "{:?}",
        off.outcome
    );
}

#[test]
fn bad_input_gets_the_lattice_planners_errors() {
    let m = map_named("limfjord_crossing");
    let set = bundled::gunnerus_primitives().unwrap();
    let planner = Planner::new(m.map.clone(), set, &PlannerOptions::default()).unwrap();
    let good = m.scenario.start;
    let cases = [
        (
            "start on land",
            MapPose::at_rest(300.0, 5.0, 0.0),
            m.scenario.goal,
        ),
        ("goal on land", good, MapPose::at_rest(300.0, 695.0, 0.0)),
        (
            "start off the map",
            MapPose::at_rest(-50.0, 300.0, 0.0),
            m.scenario.goal,
        ),
        (
            "goal off the map",
            good,
            MapPose::at_rest(300.0, 900.0, 0.0),
        ),
        (
            "NaN start",
            MapPose::at_rest(f64::NAN, 300.0, 0.0),
            m.scenario.goal,
        ),
        (
            "infinite goal",
            good,
            MapPose::at_rest(300.0, f64::INFINITY, 0.0),
        ),
    ];
    fn variant(e: &Error) -> String {
        match e {
            Error::Search(s) => format!("{:?}", std::mem::discriminant(s)),
            Error::InvalidValue { field, .. } => format!("{field:?}"),
            other => format!("{other}"),
        }
    }
    for (what, s, g) in cases {
        let lattice = planner.plan(&s, &g, &PlanOptions::default()).unwrap_err();
        let field = apf::plan_on_map(&m.map, &s, &g, &ApfOptions::default()).unwrap_err();
        assert_eq!(field.kind(), lattice.kind(), "{what}: {field} / {lattice}");
        assert_eq!(
            variant(&field),
            variant(&lattice),
            "{what}: {field} / {lattice}"
        );
        assert_eq!(field.kind(), ErrorKind::InvalidInput);
    }
    let on_land = apf::plan_on_map(
        &m.map,
        &MapPose::at_rest(300.0, 5.0, 0.0),
        &good,
        &ApfOptions::default(),
    );
    assert!(matches!(
        on_land,
        Err(Error::Search(SearchError::StartInCollision {
            cell: [300, 5]
        }))
    ));
    // NaN and nonsense parameters, each naming its field
    for (options, field) in [
        (
            ApfOptions {
                step_m: f64::NAN,
                ..ApfOptions::default()
            },
            Field::ApfStep,
        ),
        (
            ApfOptions {
                gain: -1.0,
                ..ApfOptions::default()
            },
            Field::RepulsionGain,
        ),
        (
            ApfOptions {
                width_px: 0.0,
                ..ApfOptions::default()
            },
            Field::RepulsionWidth,
        ),
        (
            ApfOptions {
                metres_per_pixel: f64::INFINITY,
                ..ApfOptions::default()
            },
            Field::MetresPerPixel,
        ),
        (
            ApfOptions {
                goal_tolerance_m: f64::NAN,
                ..ApfOptions::default()
            },
            Field::GoalTolerance,
        ),
        (
            ApfOptions {
                max_steps: 0,
                ..ApfOptions::default()
            },
            Field::MaxSteps,
        ),
        (ApfOptions::default().kinematic(f64::NAN), Field::KappaMax),
    ] {
        let e = apf::plan_on_map(&m.map, &good, &m.scenario.goal, &options).unwrap_err();
        assert!(
            matches!(e, Error::InvalidValue { field: f, .. } if f == field),
            "{field:?}: {e}"
        );
    }
    // the polygon scene refuses the same way
    let scene = PolygonScene::thesis();
    let inside = MapPose::at_rest(300.0, 270.0, 0.0);
    let e = apf::plan_on_polygons(
        &scene,
        &inside,
        &MapPose::at_rest(300.0, 450.0, 0.0),
        &ApfOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Search(SearchError::StartInCollision { .. })),
        "{e}"
    );
    let e = apf::plan_on_polygons(
        &scene,
        &MapPose::at_rest(400.0, 150.0, 0.0),
        &MapPose::at_rest(600.0, 450.0, 0.0),
        &ApfOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Search(SearchError::GoalOffMap { .. })),
        "{e}"
    );
}

#[test]
fn a_sampled_comparison_is_consistent_and_deterministic() {
    let all = maps();
    let sample: Vec<BundledMap> = all
        .into_iter()
        .filter(|m| m.name == "thesis_scene" || m.name == "cluttered")
        .collect();
    let set = bundled::gunnerus_primitives().unwrap();
    let options = CompareOptions {
        pairs_per_map: 2,
        ..CompareOptions::default()
    };
    let c = compare::compare(&sample, &set, &options, |_| {}).unwrap();
    assert_eq!(c.results.len(), 4);
    for r in &c.results {
        assert_eq!(r.attempts.len(), 3);
        assert_eq!(r.attempts[0].planner, PlannerKind::Lattice);
        for a in &r.attempts {
            assert_eq!(a.reached, a.outcome == "reached", "{a:?}");
            assert_eq!(a.length_m.is_some(), a.reached);
            // every path that reached its goal was sailed, and only those
            assert_eq!(
                a.sailed.is_some(),
                a.reached,
                "{} {:?}: {:?}",
                r.map,
                a.planner,
                a.outcome
            );
            assert_eq!(a.stuck_at.is_some(), a.outcome == "stuck");
        }
    }
    let table = c.markdown();
    for row in [
        "| `thesis_scene` | lattice |",
        "| `cluttered` | APF |",
        "| **all** | APF, κ-limited |",
    ] {
        assert!(table.contains(row), "{row} missing from\n{table}");
    }
    // the same pairs and outcomes again (timings aside), without sailing
    let quick = CompareOptions {
        follow: false,
        ..options
    };
    let (a, b) = (
        compare::compare(&sample, &set, &quick, |_| {}).unwrap(),
        compare::compare(&sample, &set, &quick, |_| {}).unwrap(),
    );
    let strip = |c: &compare::Comparison| -> Vec<_> {
        c.results
            .iter()
            .flat_map(|r| {
                r.attempts
                    .iter()
                    .map(|a| (r.pair, a.outcome.clone(), a.length_m, a.points.clone()))
            })
            .collect()
    };
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(
        strip(&a)
            .iter()
            .map(|x| (x.0, x.1.clone(), x.2))
            .collect::<Vec<_>>(),
        strip(&c)
            .iter()
            .map(|x| (x.0, x.1.clone(), x.2))
            .collect::<Vec<_>>()
    );
}
