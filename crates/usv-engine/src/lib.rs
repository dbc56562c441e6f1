//! The usv engine: the library both faces (the `usv` command and the Python package) stand
//! on. It composes the vessel ([`usv_dynamics`]) and the lattice planner ([`usv_lattice`]):
//!
//! - [`Planner`]: plans on a map in map coordinates (metres, radians, the map's origin),
//!   with options validated once ([`PlannerOptions`], [`PlanOptions`]);
//! - [`files`]: primitive files, maps and scenarios by kind; [`bundled`]: the default
//!   scenario compiled in;
//! - [`output`]: plans and analyses as JSON, CSV, SVG and MCAP (Foxglove);
//! - [`vessel`]: vessels by name, and their model analysis;
//! - [`Error`]: one error type whose [`ErrorKind`] each face maps to one exit code and one
//!   exception.
//!
//! ```
//! use usv_engine::{PlanOptions, Planner, PlannerOptions, files};
//! let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
//! let map = files::load_map(format!("{root}/maps/canal.yaml").as_ref(), None).unwrap();
//! let set = files::read_file(format!("{root}/primitives/gunnerus.usvp").as_ref(), None).unwrap();
//! let scenario = files::Scenario::load(format!("{root}/maps/canal.scenario.json").as_ref()).unwrap();
//! let planner = Planner::new(map, set, &PlannerOptions::default()).unwrap();
//! let path = planner.plan(&scenario.start, &scenario.goal, &PlanOptions::default()).unwrap();
//! // Never shorter than the straight line between start and goal.
//! let (dx, dy) = (scenario.goal.x_m - scenario.start.x_m, scenario.goal.y_m - scenario.start.y_m);
//! assert!(path.length_m >= dx.hypot(dy) - 1.0);
//! ```

#![warn(missing_docs)]

pub mod bundled;
pub mod cost;
pub mod error;
pub mod files;
pub mod inspect;
pub mod options;
pub mod output;
pub mod planner;
pub mod vessel;

pub use error::{Error, ErrorKind, Field, Result};
pub use options::{PlanOptions, PlannerOptions};
pub use planner::{MapPose, PathStep, PlannedPath, Planner, default_goal_tolerance_m};

pub use usv_dynamics as dynamics;
pub use usv_lattice as lattice;
