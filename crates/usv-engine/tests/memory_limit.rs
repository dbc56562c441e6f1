//! The memory budget (`max_memory_mib`): maps and sets over it are refused when read, with
//! a typed error naming the file and both sizes; the search stops with the budget error
//! before it holds more; a budget with room for the search changes nothing.

use std::path::{Path, PathBuf};

use usv_engine::files::{SbplProblem, load_map, load_map_with, read_file};
use usv_engine::lattice::format::{SbplFootprint, read_sbpl_env_file, sbpl_env_to_string};
use usv_engine::lattice::search::{Budget, SearchError};
use usv_engine::memory_limit::{MIB, check_primitive_set, map_bytes, primitive_set_bytes};
use usv_engine::{Error, ErrorKind, Field, MapPose, PlanOptions, Planner, PlannerOptions};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn pose(x_m: f64, y_m: f64, heading_deg: f64) -> MapPose {
    MapPose {
        x_m,
        y_m,
        heading_rad: heading_deg.to_radians(),
        speed_m_s: 0.0,
    }
}

#[test]
fn a_map_larger_decoded_than_the_budget_is_refused_naming_file_and_sizes() {
    let path = data("maps/canal.yaml");
    let map = load_map(&path, None).unwrap();
    let needed = map_bytes(u64::from(map.width()), u64::from(map.height()));
    let mib = needed / MIB; // just under what it needs
    match load_map_with(&path, None, Some(mib)) {
        Err(e @ Error::OverMemoryLimit { .. }) => {
            let Error::OverMemoryLimit {
                path: p,
                needed_bytes,
                limit_mib,
                ..
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(p, &path);
            assert_eq!(*needed_bytes, needed);
            assert_eq!(*limit_mib, mib);
            assert_eq!(e.kind(), ErrorKind::BudgetExhausted);
            let text = e.to_string();
            assert!(
                text.contains("canal.png") && text.contains(&needed.to_string()),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
    // One MiB more is room: the same map.
    let within = load_map_with(&path, None, Some(mib + 1)).unwrap();
    assert_eq!(within, map);
    // A plain image, refused the same way.
    let image = data("maps/canal.png");
    assert!(matches!(
        load_map_with(&image, Some(1.0), Some(mib)),
        Err(Error::OverMemoryLimit { .. })
    ));
}

#[test]
fn a_primitive_set_larger_decoded_than_the_budget_is_refused() {
    let path = data("primitives/gunnerus.usvp");
    let set = read_file(&path, None).unwrap();
    let needed = primitive_set_bytes(&set);
    assert!(needed > MIB, "{needed}");
    let mib = needed / MIB;
    match check_primitive_set(&path, &set, Some(mib)) {
        Err(Error::OverMemoryLimit {
            path: p,
            needed_bytes,
            ..
        }) => {
            assert_eq!(p, path);
            assert_eq!(needed_bytes, needed);
        }
        other => panic!("{other:?}"),
    }
    check_primitive_set(&path, &set, Some(mib + 1)).unwrap();
}

#[test]
fn a_memory_budget_of_zero_or_past_the_address_space_is_invalid() {
    for mib in [0, u64::MAX] {
        let options = PlanOptions {
            max_memory_mib: Some(mib),
            ..PlanOptions::default()
        };
        match options.validate() {
            Err(Error::InvalidValue { field, .. }) => assert_eq!(field, Field::MaxMemory),
            other => panic!("{mib}: {other:?}"),
        }
    }
}

#[test]
fn the_search_stops_with_the_budget_error_before_holding_more() {
    let map = load_map(&data("maps/canal.yaml"), None).unwrap();
    let set = read_file(&data("primitives/thesis.usvp"), None).unwrap();
    let planner = Planner::new(map, set, &PlannerOptions::default()).unwrap();
    let (start, goal) = (pose(120.0, 100.0, 10.9), pose(880.0, 150.0, 32.0));
    let full = planner
        .plan(&start, &goal, &PlanOptions::default())
        .unwrap();
    // What the unbounded search held, in MiB, rounded down: too little for it.
    let mib = (full.search_memory_bytes as u64 / MIB).max(1);
    let options = PlanOptions {
        max_memory_mib: Some(mib),
        ..PlanOptions::default()
    };
    match planner.plan(&start, &goal, &options) {
        Err(Error::Search(SearchError::BudgetExhausted {
            budget:
                Budget::Memory {
                    limit_bytes,
                    held_bytes,
                },
            expansions,
            ..
        })) => {
            assert_eq!(limit_bytes as u64, mib * MIB);
            assert!(expansions > 0 && expansions < full.expansions);
            assert!(held_bytes <= limit_bytes, "{held_bytes} > {limit_bytes}");
        }
        other => panic!("{other:?}"),
    }
    // Room for the search and every growth: the same path.
    let roomy = PlanOptions {
        max_memory_mib: Some(4 * mib + 16),
        ..PlanOptions::default()
    };
    let same = planner.plan(&start, &goal, &roomy).unwrap();
    assert_eq!(same.poses, full.poses);
    assert!(same.search_memory_bytes as u64 <= (4 * mib + 16) * MIB);
}

#[test]
fn an_sbpl_environment_whose_grid_is_over_the_budget_is_refused_before_its_map_is_made() {
    // sbpl_env1's settings on a 400 × 400 free grid: 1.2 MiB decoded, over a 1 MiB limit.
    let lattice_data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../usv-lattice/tests/data");
    let mut env = read_sbpl_env_file(&lattice_data.join("sbpl_env1.cfg")).unwrap();
    env.width = 400;
    env.height = 400;
    env.cells = vec![0; 400 * 400];
    let dir = std::env::temp_dir().join(format!("usv-sbpl-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("big.cfg");
    std::fs::write(&cfg, sbpl_env_to_string(&env)).unwrap();
    let mprim = lattice_data.join("sbpl_pr2.mprim");
    let needed = map_bytes(400, 400);
    assert!(needed > MIB && needed < 64 * MIB);
    match SbplProblem::load_with(&cfg, &mprim, SbplFootprint::Point, Some(1)) {
        Err(Error::OverMemoryLimit {
            path,
            needed_bytes,
            limit_mib: 1,
            ..
        }) => assert_eq!((path, needed_bytes), (cfg.clone(), needed)),
        other => panic!(
            "expected OverMemoryLimit, got {:?}",
            other.map(|p| p.env.width)
        ),
    }
    // Room for it: the same problem as without a limit.
    let within = SbplProblem::load_with(&cfg, &mprim, SbplFootprint::Point, Some(64)).unwrap();
    let plain = SbplProblem::load(&cfg, &mprim, SbplFootprint::Point).unwrap();
    assert_eq!(
        (within.map.width(), within.set),
        (plain.map.width(), plain.set)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
