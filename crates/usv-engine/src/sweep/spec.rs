//! The sweep file (TOML; documented in `docs/sweep-format.md`): what to run, before any
//! file it names is read. Unknown keys are refused, so a typo is an error, not a default.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A sweep file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// A name for the sweep (pictures and messages).
    #[serde(default = "default_name")]
    pub name: String,
    /// The seed of the random pairs (mixed with each map's name).
    #[serde(default)]
    pub seed: u64,
    /// The maps (at least one).
    #[serde(rename = "map")]
    pub maps: Vec<Source>,
    /// The primitive sets (default: the shipped gunnerus set).
    #[serde(rename = "primitives", default)]
    pub primitive_sets: Vec<Source>,
    /// The vessels that sail the plans (only with `[follow]`; default: gunnerus).
    #[serde(rename = "vessel", default)]
    pub vessels: Vec<Source>,
    /// Where starts and goals come from.
    #[serde(default)]
    pub scenarios: Scenarios,
    /// How each plan is searched.
    #[serde(default)]
    pub plan: PlanSettings,
    /// The grid of wind and current each plan is sailed in (only with `[follow]`).
    pub environment: Option<EnvironmentGrid>,
    /// Sail every plan with the closed loop (absent: plan only).
    pub follow: Option<FollowSettings>,
    /// Traffic cases: reserved for the encounter suites (see [`super::traffic`]).
    pub traffic: Option<toml::Value>,
    /// Which columns the table keeps.
    #[serde(default)]
    pub record: RecordSettings,
}

fn default_name() -> String {
    "sweep".into()
}

/// A map, primitive set or vessel: bundled by name, or a file (relative to the sweep file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// Its name in the table (default: the bundled name or the file's stem).
    pub name: Option<String>,
    /// A bundled map (`limfjord_crossing`, `harbour`, ...), set (`gunnerus`) or vessel
    /// preset (`gunnerus`, `gunnerus-2019`).
    pub bundled: Option<String>,
    /// A file.
    pub path: Option<PathBuf>,
    /// The cell size of a plain image map (m).
    pub resolution_m: Option<f64>,
}

impl Source {
    /// The name in the table, checked: letters, digits, `_`, `-`, `.` only (it is part of
    /// the run id).
    pub fn table_name(&self, what: &str, spec_path: &Path) -> Result<String> {
        let name = match (&self.name, &self.bundled, &self.path) {
            (Some(n), _, _) => n.clone(),
            (None, Some(b), None) => b.clone(),
            (None, None, Some(p)) => p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            (None, Some(_), Some(_)) | (None, None, None) => String::new(),
        };
        if self.bundled.is_some() == self.path.is_some() {
            return Err(spec_error(
                spec_path,
                format!("[[{what}]] `{name}`: give exactly one of `bundled` or `path`"),
            ));
        }
        let valid = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !valid {
            return Err(spec_error(
                spec_path,
                format!("[[{what}]] name `{name}`: use letters, digits, `_`, `-` and `.` only"),
            ));
        }
        Ok(name)
    }
}

/// Where starts and goals come from: explicit pairs, seeded random pairs, or both (on each
/// map the explicit pairs come first).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenarios {
    /// Explicit pairs.
    #[serde(default)]
    pub pairs: Vec<ExplicitPair>,
    /// Seeded random pairs on every map.
    pub random: Option<RandomPairs>,
}

/// One explicit start and goal, at rest: `[x_m, y_m, heading_deg]` in the map frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitPair {
    /// The map's name.
    pub map: String,
    /// `[x_m, y_m, heading_deg]`.
    pub start: [f64; 3],
    /// `[x_m, y_m, heading_deg]`.
    pub goal: [f64; 3],
}

/// Seeded random pairs ([`crate::compare::sample_pairs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomPairs {
    /// Pairs per map.
    pub pairs_per_map: usize,
    /// Start and goal at least this far from obstacles and the map's edge (m).
    #[serde(default = "default_clearance")]
    pub clearance_m: f64,
    /// Start and goal at least this far apart (m).
    #[serde(default = "default_separation")]
    pub separation_m: f64,
}

fn default_clearance() -> f64 {
    20.0
}
fn default_separation() -> f64 {
    150.0
}

/// The search of each plan. Only a budget of expansions keeps the table the same on a busy
/// machine: a time limit makes `found` depend on the machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSettings {
    /// Heuristic inflation ε ≥ 1.
    #[serde(default = "one")]
    pub epsilon: f64,
    /// Expansion budget per plan.
    #[serde(default = "default_expansions")]
    pub max_expansions: u64,
    /// Wall-time budget per plan (s); makes the table machine-dependent.
    pub time_limit_s: Option<f64>,
    /// Extra inflation of the obstacles (m).
    #[serde(default)]
    pub safety_margin_m: f64,
    /// Goal position tolerance (m; default: half a lattice cell diagonal).
    pub goal_tolerance_m: Option<f64>,
}

fn one() -> f64 {
    1.0
}
fn default_expansions() -> u64 {
    2_000_000
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            epsilon: 1.0,
            max_expansions: default_expansions(),
            time_limit_s: None,
            safety_margin_m: 0.0,
            goal_tolerance_m: None,
        }
    }
}

/// The grid of conditions: every wind speed × direction × current speed × direction (a
/// speed of 0 is taken once, at the first direction).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentGrid {
    /// Wind speeds (m/s).
    #[serde(default = "zero_list")]
    pub wind_m_s: Vec<f64>,
    /// Where the wind comes from (compass degrees, clockwise from the map's north).
    #[serde(default = "zero_list")]
    pub wind_from_deg: Vec<f64>,
    /// Current speeds (m/s).
    #[serde(default = "zero_list")]
    pub current_m_s: Vec<f64>,
    /// Where the current flows to (compass degrees).
    #[serde(default = "zero_list")]
    pub current_to_deg: Vec<f64>,
}

fn zero_list() -> Vec<f64> {
    vec![0.0]
}

/// How every plan is sailed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowSettings {
    /// Followers by name (`alos`, `ilos`, `alos-current`, `trolley-pid`, `trolley-pid-thesis`).
    #[serde(default = "default_controllers")]
    pub controllers: Vec<String>,
    /// Integration and control step (s).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// A run stops, not arrived, after this many planned durations plus 60 s.
    #[serde(default = "default_time_limit_factor")]
    pub time_limit_factor: f64,
    /// Arrived within this distance of the path's end (m).
    #[serde(default = "default_arrival")]
    pub arrival_radius_m: f64,
}

fn default_controllers() -> Vec<String> {
    vec!["alos".into()]
}
fn default_dt() -> f64 {
    0.01
}
fn default_time_limit_factor() -> f64 {
    2.0
}
fn default_arrival() -> f64 {
    3.0
}

/// What the table keeps.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordSettings {
    /// The columns (default: all; `run_id` and `error_kind` are always kept).
    pub columns: Option<Vec<String>>,
}

/// A sweep file's error.
pub(crate) fn spec_error(path: &Path, message: String) -> Error {
    Error::SweepFile {
        path: path.to_path_buf(),
        message,
    }
}

impl SweepSpec {
    /// Parses sweep TOML (`path` names it in errors).
    ///
    /// ```
    /// use usv_engine::sweep::SweepSpec;
    /// let s = SweepSpec::parse("[[map]]\nbundled = \"canal\"\n", "s.toml".as_ref()).unwrap();
    /// assert_eq!(s.maps.len(), 1);
    /// assert!(SweepSpec::parse("[[map]]\nbundeld = \"canal\"\n", "s.toml".as_ref()).is_err());
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::SweepFile {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}
