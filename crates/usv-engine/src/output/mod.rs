//! Writers of plans, closed-loop runs and analyses to files: JSON, CSV, SVG, MCAP.

pub mod analysis;
pub mod apf;
pub mod follow;
pub mod follow_mcap;
mod map_panel;
pub mod mcap;
pub mod plan;
pub mod svg;
pub mod traffic;

pub use follow::{FollowOutputs, FollowReport, write_follow_outputs, write_follow_outputs_among};
pub use plan::{PlanOutputs, PlanReport, write_plan_outputs, write_plan_outputs_among};
pub use traffic::{TrafficLayer, TrafficReport};

use std::path::Path;

use crate::error::{Error, Result};

/// Which files to write, each optional: a report as JSON, its rows as CSV, a picture
/// (SVG) and a Foxglove log (MCAP).
#[derive(Debug, Clone, Copy, Default)]
pub struct OutputFiles<'a> {
    /// The report as JSON.
    pub json: Option<&'a Path>,
    /// The rows (poses or samples) as CSV.
    pub csv: Option<&'a Path>,
    /// A picture.
    pub svg: Option<&'a Path>,
    /// A Foxglove log.
    pub mcap: Option<&'a Path>,
}

impl OutputFiles<'_> {
    /// The files asked for.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        [self.json, self.csv, self.svg, self.mcap]
            .into_iter()
            .flatten()
    }

    /// Refuses every output that exists unless `replace` (see [`refuse_existing`]).
    pub fn refuse_existing(&self, replace: bool) -> Result<()> {
        self.paths().try_for_each(|p| refuse_existing(p, replace))
    }
}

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
