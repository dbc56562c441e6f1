//! Plan files: the JSON `usv plan --json` writes ([`PlanReport`]), read back to be sailed.

use std::path::Path;

use usv_lattice::primitive::Pose;

use crate::error::{Error, Result};
use crate::output::PlanReport;
use crate::planner::PlannedPath;

fn plan_error(path: &Path, message: impl Into<String>) -> Error {
    Error::PlanFile {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

impl PlanReport {
    /// Parses a plan report; `path` names the file in errors ([`Error::PlanFile`]).
    ///
    /// ```
    /// use usv_engine::output::PlanReport;
    /// let e = PlanReport::parse("{\"found\": true", "p.json".as_ref()).unwrap_err();
    /// assert!(e.to_string().starts_with("plan file p.json:"));
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| plan_error(path, e.to_string()))
    }

    /// Reads a plan report file (the JSON `usv plan --json` writes).
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| plan_error(path, e.to_string()))?;
        Self::parse(&text, path)
    }

    /// The path the report holds, to be sailed: refused ([`Error::PlanFile`]) when the plan
    /// found none, or its poses are too few or not finite. `path` names the file.
    pub fn planned_path(&self, path: &Path) -> Result<PlannedPath> {
        if !self.found {
            return Err(plan_error(
                path,
                format!(
                    "the plan found no path ({}): nothing to sail",
                    self.error.as_deref().unwrap_or("no reason given")
                ),
            ));
        }
        if self.poses.len() < 2 {
            return Err(plan_error(
                path,
                format!("`poses` has {} poses, a path needs 2", self.poses.len()),
            ));
        }
        if let Some(i) = self
            .poses
            .iter()
            .position(|p| p.iter().any(|v| !v.is_finite()))
        {
            return Err(plan_error(
                path,
                format!("`poses[{i}]` = {:?}: must be finite", self.poses[i]),
            ));
        }
        let poses: Vec<Pose> = self.poses.iter().map(|&p| Pose::from_array(p)).collect();
        let last_t = poses.last().map_or(0.0, |p| p.t_s);
        Ok(PlannedPath {
            poses,
            steps: self.steps.clone(),
            cost: self.cost.unwrap_or(0.0),
            duration_s: self.duration_s.unwrap_or(last_t),
            length_m: self.length_m.unwrap_or(0.0),
            expansions: self.expansions.unwrap_or(0),
            planning_time_s: self.planning_time_s.unwrap_or(0.0),
            states_stored: self.states_stored.unwrap_or(0),
            search_memory_bytes: self.search_memory_bytes.unwrap_or(0),
            epsilon_bound: self.epsilon_bound.unwrap_or(1.0),
            start_snap_m: self.start_snap_m.unwrap_or([0.0; 2]),
            goal_snap_m: self.goal_snap_m.unwrap_or([0.0; 2]),
        })
    }
}

/// Reads the plan in a plan file, ready to sail (see [`PlanReport::planned_path`]).
pub fn load_plan(path: &Path) -> Result<(PlanReport, PlannedPath)> {
    let report = PlanReport::load(path)?;
    let plan = report.planned_path(path)?;
    Ok((report, plan))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::MapPose;

    #[test]
    fn a_report_round_trips_and_a_failed_plan_is_refused() {
        let path = Path::new("plan.json");
        let start = MapPose::at_rest(0.0, 0.0, 0.0);
        let failed = PlanReport::new(&Err(Error::OutputExists { path: "x".into() }), start, start);
        let back = PlanReport::parse(&failed.json(), path).unwrap();
        assert_eq!(back, failed);
        let e = back.planned_path(path).unwrap_err();
        assert!(matches!(e, Error::PlanFile { .. }), "{e}");
        assert!(e.to_string().contains("no path"), "{e}");
        let e = PlanReport::parse("[1, 2]", path).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::FileFormat);
    }
}
