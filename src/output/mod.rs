//! Writers of plans and analyses to files: JSON, CSV, SVG, MCAP.

pub mod mcap;
pub mod plan;

pub use plan::{PlanOutputs, PlanReport, write_plan_outputs};

use std::path::Path;

/// Nothing a user gave is overwritten unasked: refuses `path` if it exists and `replace` is
/// off; the message says how to ask (`how_to_replace`, e.g. "pass --force").
pub fn refuse_existing(path: &Path, replace: bool, how_to_replace: &str) -> Result<(), String> {
    if path.exists() && !replace {
        return Err(format!(
            "{} exists; {how_to_replace} to replace it",
            path.display()
        ));
    }
    Ok(())
}
