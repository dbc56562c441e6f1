//! Writers of plans, closed-loop runs and analyses to files: JSON, CSV, SVG, MCAP.

pub mod analysis;
pub mod follow;
pub mod follow_mcap;
pub mod mcap;
pub mod plan;
pub mod svg;

pub use follow::{FollowOutputs, FollowReport, write_follow_outputs};
pub use plan::{PlanOutputs, PlanReport, write_plan_outputs};

use std::path::Path;

use crate::error::{Error, Result};

/// Nothing a user gave is overwritten unasked: refuses `path` if it exists and `replace` is
/// off ([`Error::OutputExists`]; each face says how to ask).
pub fn refuse_existing(path: &Path, replace: bool) -> Result<()> {
    if path.exists() && !replace {
        return Err(Error::OutputExists {
            path: path.to_path_buf(),
        });
    }
    Ok(())
}
