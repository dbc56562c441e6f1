//! Cancellation outside the search: reading a set, preparing a planner (lattice index,
//! inflation, distance field) and sailing stop with the cancelled error when the flag is
//! raised, and give the uncancelled answer when it is not. Behaviour only, never timing.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use usv_engine::files::{read_file, read_file_cancellable};
use usv_engine::follow::FollowOptions;
use usv_engine::lattice::cancel::{Cancel, Cancelled};
use usv_engine::lattice::map::{DistanceField, Outside};
use usv_engine::lattice::search::{LatticeGraph, MapObstacles, SearchError};
use usv_engine::{Error, ErrorKind, PlanOptions, Planner, PlannerOptions, bundled};

mod support;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn raised() -> AtomicBool {
    AtomicBool::new(true)
}

#[test]
fn reading_a_set_is_cancelled_when_raised_and_unchanged_when_not() {
    let path = data("primitives/thesis.usvp");
    let e = read_file_cancellable(&path, None, Some(&raised())).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Cancelled, "{e}");
    let lowered = AtomicBool::new(false);
    let read = read_file_cancellable(&path, None, Some(&lowered)).unwrap();
    assert_eq!(read, read_file(&path, None).unwrap());
}

#[test]
fn the_usvp_reader_polls_inside_the_file() {
    let bytes = std::fs::read(data("primitives/thesis.usvp")).unwrap();
    let e = usv_engine::lattice::format::read_usvp_contents_cancellable(
        &bytes,
        Cancel::new(Some(&raised())),
    )
    .unwrap_err();
    assert!(e.is_cancelled(), "{e}");
    assert!(
        usv_engine::lattice::format::read_usvp_contents_cancellable(&bytes, Cancel::NEVER).is_ok()
    );
}

#[test]
fn each_step_of_preparing_a_planner_is_cancelled_when_raised() {
    let s = bundled::crossing().unwrap();
    let flag = raised();
    let cancel = Cancel::new(Some(&flag));
    assert_eq!(
        DistanceField::new_cancellable(&s.map, Outside::Free, cancel).unwrap_err(),
        Cancelled
    );
    assert!(MapObstacles::new_cancellable(s.map.clone(), cancel).is_err());
    assert_eq!(
        s.map
            .inflate_clearance_cancellable(2.0, cancel)
            .unwrap_err(),
        Cancelled
    );
    let costs = usv_engine::cost::cost_model(&s.primitives, None, Default::default()).unwrap();
    let swath_m = s.primitives.spec.swath_cell_size_m();
    assert!(matches!(
        LatticeGraph::with_swath_resolution_cancellable(&s.primitives, &costs, swath_m, cancel),
        Err(SearchError::Cancelled { expansions: 0 })
    ));
    // Not raised: the same field and map as the plain calls.
    assert_eq!(
        DistanceField::new_cancellable(&s.map, Outside::Free, Cancel::NEVER).unwrap(),
        DistanceField::new(&s.map, Outside::Free)
    );
    assert_eq!(
        s.map
            .inflate_clearance_cancellable(2.0, Cancel::NEVER)
            .unwrap(),
        s.map.inflate_clearance(2.0)
    );
}

#[test]
fn a_planner_is_cancelled_when_raised_and_plans_as_before_when_not() {
    let s = bundled::crossing().unwrap();
    for margin_m in [0.0, 2.0] {
        let options = PlannerOptions {
            safety_margin_m: margin_m,
            ..PlannerOptions::default()
        };
        let Err(e) = Planner::new_cancellable(
            s.map.clone(),
            s.primitives.clone(),
            &options,
            Some(&raised()),
        ) else {
            panic!("a raised flag did not cancel the planner")
        };
        assert!(
            matches!(
                e,
                Error::Cancelled {
                    during: "preparing the planner"
                }
            ),
            "{e}"
        );
        assert_eq!(e.kind(), ErrorKind::Cancelled);
    }
    let lowered = AtomicBool::new(false);
    let planner = Planner::new_cancellable(
        s.map.clone(),
        s.primitives.clone(),
        &PlannerOptions::default(),
        Some(&lowered),
    )
    .unwrap();
    let plain = Planner::new(
        s.map.clone(),
        s.primitives.clone(),
        &PlannerOptions::default(),
    )
    .unwrap();
    assert_eq!(planner.map(), plain.map());
    let a = planner
        .plan(&s.start, &s.goal, &PlanOptions::default())
        .unwrap();
    let b = plain
        .plan(&s.start, &s.goal, &PlanOptions::default())
        .unwrap();
    assert_eq!((a.cost, a.steps.len()), (b.cost, b.steps.len()));
}

#[test]
fn a_flag_raised_by_another_thread_gives_the_cancelled_error_or_the_full_answer() {
    // However the raise falls against the preparation, the result is either cancelled or
    // the planner an unraised flag gives: never a half-prepared one.
    let s = bundled::crossing().unwrap();
    let plain = Planner::new(
        s.map.clone(),
        s.primitives.clone(),
        &PlannerOptions::default(),
    )
    .unwrap();
    for _ in 0..3 {
        let flag = Arc::new(AtomicBool::new(false));
        let raiser = {
            let flag = flag.clone();
            std::thread::spawn(move || flag.store(true, Ordering::Relaxed))
        };
        let r = Planner::new_cancellable(
            s.map.clone(),
            s.primitives.clone(),
            &PlannerOptions::default(),
            Some(&flag),
        );
        raiser.join().unwrap();
        match r {
            Ok(p) => assert_eq!(p.map(), plain.map()),
            Err(e) => assert_eq!(e.kind(), ErrorKind::Cancelled, "{e}"),
        }
    }
}

#[test]
fn a_sail_is_cancelled_when_raised_and_arrives_when_not() {
    let c = support::crossing();
    let plan = c
        .planner
        .plan(&c.start, &c.goal, &PlanOptions::default())
        .unwrap();
    let sail = |cancel: bool| {
        let options = FollowOptions {
            cancel: Some(Arc::new(AtomicBool::new(cancel))),
            ..FollowOptions::default()
        };
        support::sail(&c.planner, &c.map, &plan, c.goal, &options)
    };
    let Err(e) = sail(true) else {
        panic!("a raised flag did not cancel the sail")
    };
    assert!(matches!(e, Error::Cancelled { during: "sailing" }), "{e}");
    assert_eq!(e.kind(), ErrorKind::Cancelled);
    assert!(sail(false).unwrap().metrics.arrived);
}
