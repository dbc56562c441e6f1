//! The thesis' other planner: an artificial potential field (its section 5.1 and its code,
//! `APF test/APF_v2.py`), as a baseline for the lattice planner on the same maps.
//!
//! The field at a point is the sum of a repulsion from each obstacle's closest point,
//! `b·d·exp(−(d/a)²)` with d in pixels (b = 0.4, a = 14.4; [`ApfOptions`] scales pixels to
//! metres), and a unit attraction to the goal; the planner steps a fixed distance along
//! the normalised sum ([`Steering::Holonomic`]), or turns towards it by at most κ_max per
//! metre and steps forward ([`Steering::Kinematic`]). A point vessel: the field knows no
//! hull. Its descents end in one of four distinct [`ApfOutcome`]s.
//!
//! Start and goal are checked as the lattice planner checks them (the same typed errors:
//! off the map, in collision), for a point.
//!
//! ```
//! use usv_engine::apf::{self, ApfOptions, ApfOutcome, PolygonScene};
//! use usv_engine::MapPose;
//! // the thesis' scene, start and goal: its field gets stuck in the concave obstacle
//! let scene = PolygonScene::thesis();
//! let (s, g) = PolygonScene::thesis_start_goal();
//! let path = apf::plan_on_polygons(&scene, &MapPose::at_rest(s[0], s[1], 0.0),
//!     &MapPose::at_rest(g[0], g[1], 0.0), &ApfOptions::default()).unwrap();
//! assert!(matches!(path.outcome, ApfOutcome::Stuck { .. }));
//! ```

mod descend;
mod field;
mod options;
mod sail;

pub use descend::{ApfOutcome, ApfPath, descend, descend_cancellable};
pub use field::{Contact, FieldObstacles, MapField, PolygonScene, field_at};
pub use options::{
    ApfOptions, MAX_STEP_BUDGET, RANGE_WIDTHS, Steering, THESIS_GAIN, THESIS_MAX_STEPS,
    THESIS_WIDTH_PX,
};
pub use sail::{SailProfile, reference_poses};

use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::map::OccupancyMap;
use usv_lattice::search::{Endpoint, Obstacles, check_free, check_on_map};

use crate::error::{Error, Field, Result};
use crate::options::validate_pose;
use crate::pose::MapPose;

/// The map's cells as the search's start and goal checks read them.
struct Cells<'a>(&'a OccupancyMap);

impl Obstacles for Cells<'_> {
    fn width(&self) -> i32 {
        self.0.width() as i32
    }
    fn height(&self) -> i32 {
        self.0.height() as i32
    }
    fn resolution_m(&self) -> f64 {
        self.0.resolution()
    }
    fn occupied(&self, col: i32, row: i32) -> bool {
        self.0.occupied(col, row)
    }
    fn clearance_cells(&self, _col: i32, _row: i32) -> f64 {
        // Never read by the endpoint checks; 0 never overestimates.
        0.0
    }
}

/// The map cell of a point, unbounded (off-map cells included).
fn cell_of(map: &OccupancyMap, pose: &MapPose) -> [i64; 2] {
    let (gx, gy) = map.point_to_grid(pose.x_m, pose.y_m);
    let clamp = |v: f64| v.floor().clamp(-9.0e18, 9.0e18) as i64;
    [clamp(gx), clamp(gy)]
}

/// Checks a start or goal on `map` as the lattice planner does, for a point: finite, on the
/// map, in a free cell.
pub fn check_endpoint(map: &OccupancyMap, end: Endpoint, pose: &MapPose) -> Result<()> {
    let field = match end {
        Endpoint::Start => Field::Start,
        Endpoint::Goal => Field::Goal,
    };
    validate_pose(field, pose)?;
    let cells = Cells(map);
    let cell = cell_of(map, pose);
    check_on_map(&cells, end, cell)?;
    check_free(&cells, end, [cell[0] as i32, cell[1] as i32], &[[0, 0]])?;
    Ok(())
}

/// Descends the field of `map`'s obstacles from `start` to `goal` (map frame; the start
/// heading matters only with a turning limit).
///
/// ```
/// use usv_engine::apf::{self, ApfOptions};
/// use usv_engine::{bundled, ErrorKind, MapPose};
/// let map = bundled::crossing().unwrap().map;
/// let start = MapPose::at_rest(300.0, 140.0, 1.57);
/// let in_land = MapPose::at_rest(300.0, 5.0, 0.0);
/// let err = apf::plan_on_map(&map, &start, &in_land, &ApfOptions::default()).unwrap_err();
/// assert_eq!(err.kind(), ErrorKind::InvalidInput); // goal in collision, as `usv plan` says
/// ```
pub fn plan_on_map(
    map: &OccupancyMap,
    start: &MapPose,
    goal: &MapPose,
    options: &ApfOptions,
) -> Result<ApfPath> {
    plan_on_map_cancellable(map, start, goal, options, Cancel::NEVER)
}

/// The phase named when the potential field planner is cancelled.
const DESCENDING: &str = "descending the potential field";

fn cancelled(_: Cancelled) -> Error {
    Error::Cancelled { during: DESCENDING }
}

/// As [`plan_on_map`], stopping with [`Error::Cancelled`] (`descending the potential
/// field`) once `cancel` is raised (by another thread: Ctrl-C; [`Cancel::new`] of a flag):
/// polled once per row while the obstacles are prepared and once a step of the descent.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_engine::apf::{self, ApfOptions};
/// use usv_engine::lattice::cancel::Cancel;
/// use usv_engine::{bundled, ErrorKind, MapPose};
/// let map = bundled::crossing().unwrap().map;
/// let (start, goal) = (MapPose::at_rest(300.0, 140.0, 1.57), MapPose::at_rest(300.0, 400.0, 1.57));
/// let raised = AtomicBool::new(true);
/// let e = apf::plan_on_map_cancellable(&map, &start, &goal, &ApfOptions::default(),
///     Cancel::new(Some(&raised))).unwrap_err();
/// assert_eq!(e.kind(), ErrorKind::Cancelled);
/// ```
pub fn plan_on_map_cancellable(
    map: &OccupancyMap,
    start: &MapPose,
    goal: &MapPose,
    options: &ApfOptions,
    cancel: Cancel<'_>,
) -> Result<ApfPath> {
    options.validate()?;
    check_endpoint(map, Endpoint::Start, start)?;
    check_endpoint(map, Endpoint::Goal, goal)?;
    let field = MapField::new_cancellable(map, options.range_m(), cancel).map_err(cancelled)?;
    descend_cancellable(
        &field,
        [start.x_m, start.y_m],
        start.heading_rad,
        [goal.x_m, goal.y_m],
        options,
        cancel,
    )
    .map_err(cancelled)
}

/// Descends the field of a polygon scene (the thesis' own obstacles). A start or goal off
/// the scene or inside a polygon gets the errors the map planners give (its cell: the 1 m
/// cell from the scene's lower-left corner).
pub fn plan_on_polygons(
    scene: &PolygonScene,
    start: &MapPose,
    goal: &MapPose,
    options: &ApfOptions,
) -> Result<ApfPath> {
    plan_on_polygons_cancellable(scene, start, goal, options, Cancel::NEVER)
}

/// As [`plan_on_polygons`], cancellable as [`plan_on_map_cancellable`] is (once a step).
pub fn plan_on_polygons_cancellable(
    scene: &PolygonScene,
    start: &MapPose,
    goal: &MapPose,
    options: &ApfOptions,
    cancel: Cancel<'_>,
) -> Result<ApfPath> {
    options.validate()?;
    for (end, field, pose) in [
        (Endpoint::Start, Field::Start, start),
        (Endpoint::Goal, Field::Goal, goal),
    ] {
        validate_pose(field, pose)?;
        let [x0, y0, x1, y1] = scene.bounds_m;
        let cell = [
            (pose.x_m - x0).floor().clamp(-9.0e18, 9.0e18) as i64,
            (pose.y_m - y0).floor().clamp(-9.0e18, 9.0e18) as i64,
        ];
        let (width, height) = ((x1 - x0).ceil() as i32, (y1 - y0).ceil() as i32);
        let inside = pose.x_m >= x0 && pose.x_m <= x1 && pose.y_m >= y0 && pose.y_m <= y1;
        if !inside {
            return Err(end.off_map(cell, width, height).into());
        }
        if scene.contains([pose.x_m, pose.y_m]) {
            let cell = [cell[0] as i32, cell[1] as i32];
            return Err(end.in_collision(cell).into());
        }
    }
    descend_cancellable(
        scene,
        [start.x_m, start.y_m],
        start.heading_rad,
        [goal.x_m, goal.y_m],
        options,
        cancel,
    )
    .map_err(cancelled)
}
