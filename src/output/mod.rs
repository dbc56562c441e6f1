//! Writers of plans and analyses to files: JSON, CSV, SVG, MCAP.

pub mod mcap;
pub mod plan;

pub use plan::{PlanOutputs, PlanReport, write_plan_outputs};
