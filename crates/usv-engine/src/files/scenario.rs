//! Scenario files (`maps/*.scenario.json`): a map's suggested start and goal, in the map
//! frame with headings in degrees (as the command line takes them).

use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::pose::MapPose;

/// A scenario: the map file it belongs to (relative to the scenario's folder), a start and
/// a goal at rest. Other keys of the file (descriptions, provenance) are ignored.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The map file, as the scenario names it.
    pub map: String,
    /// The start pose (map frame; heading in radians).
    pub start: MapPose,
    /// The goal pose.
    pub goal: MapPose,
}

#[derive(Deserialize)]
struct ScenarioFile {
    map: String,
    start: [f64; 3],
    goal: [f64; 3],
}

impl Scenario {
    /// Parses scenario JSON; `path` names the file in errors.
    ///
    /// ```
    /// use usv_engine::files::Scenario;
    /// let s = Scenario::parse(r#"{"map": "m.yaml", "start": [1, 2, 90], "goal": [3, 4, 0]}"#, "x.json".as_ref()).unwrap();
    /// assert!((s.start.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file: ScenarioFile = serde_json::from_str(text).map_err(|e| Error::Scenario {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let pose = |key: &str, [x, y, heading_deg]: [f64; 3]| {
            if [x, y, heading_deg].iter().all(|v| v.is_finite()) {
                Ok(MapPose::at_rest(x, y, heading_deg.to_radians()))
            } else {
                Err(Error::Scenario {
                    path: path.to_path_buf(),
                    message: format!("`{key}` = {:?}: must be finite", [x, y, heading_deg]),
                })
            }
        };
        Ok(Self {
            start: pose("start", file.start)?,
            goal: pose("goal", file.goal)?,
            map: file.map,
        })
    }

    /// Reads a scenario file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Scenario {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::parse(&text, path)
    }
}
