#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod apf;
pub mod bundled;
pub mod compare;
pub mod cost;
pub mod depth_cost;
pub mod encounters;
pub mod error;
pub mod files;
pub mod follow;
#[cfg(feature = "fuzzing")]
pub mod fuzz_checks;
pub mod geo;
pub mod inspect;
pub mod memory_limit;
pub mod open_loop;
pub mod options;
pub mod output;
pub mod planner;
pub mod pose;
pub mod seaworthiness;
pub mod sweep;
pub mod traffic;
pub mod vessel;

pub use error::{Error, ErrorKind, Field, Result};
pub use options::{PlanOptions, PlannerOptions};
pub use planner::{
    BRAKING_STEP, MapPose, PathStep, PlannedPath, Planner, TargetSeen, TrafficPath, TrafficSummary,
    default_goal_tolerance_m,
};

pub use usv_dynamics as dynamics;
pub use usv_lattice as lattice;
