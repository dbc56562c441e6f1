//! The lattice spec: everything primitive generation needs, as stated in a TOML file.
//!
//! ```toml
//! name = "thesis"
//! resolution_m = 1.0
//! headings = "uniform8"            # or "nonuniform16", "nonuniform32", "uniformN" (N uniform
//!                                  # angles k·2π/N, e.g. "uniform16"), or [[1,0], [2,1], ...]
//! heading_changes = [-4, -3, -2, -1, 0, 1, 2, 3, 4]   # end heading index − start index
//!
//! [[speeds]]
//! speed_m_s = 1.5
//! curvatures_1_m = [0.0]           # curvature levels at which primitives start and end
//! max_curvature_1_m = 0.2          # |κ| bound along the primitive at this speed
//! # max_curvature_rate_1_m2 = 0.05 # |dκ/ds| bound (omit for none)
//! max_accel_m_s2 = 0.2
//!
//! [generation]
//! knots = 10
//! length_factor = 2.0              # primitive length ≤ factor × Euclidean distance
//! max_ring = 12                    # largest L∞ ring searched for an end cell
//!
//! # [limits]                      # take the limits from a vessel's model instead (see
//! # vessel = "gunnerus"            # `lattice::limits`): every limit a level leaves out is
//! # fraction = 0.8                 # this fraction of what the model sustains at its speed
//!
//! [heuristic]
//! free_space_radius_cells = 24     # free-space cost-to-go table window (lattice cells; 0: none)
//!
//! [footprint]                      # body frame: x forward, y to port (left), metres
//! polygon_m = [[0.5, 0.0], [0.2, 0.3], [-0.5, 0.3], [-0.5, -0.3], [0.2, -0.3]]
//! margin_m = 0.0
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::HeadingSet;

/// A lattice spec could not be read or is inconsistent. Each variant names the field.
#[derive(Debug, Error)]
pub enum SpecError {
    /// The spec file could not be read.
    #[error("cannot read lattice spec {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system reported.
        source: std::io::Error,
    },
    /// The text is not TOML, or not the spec's shape (unknown key, wrong type, ...).
    #[error("lattice spec {path}: {message}")]
    Toml {
        /// The file (`<string>` for text).
        path: String,
        /// The TOML parser's message (with line and column).
        message: String,
    },
    /// A field's value is out of range or inconsistent with another field.
    #[error("lattice spec field `{field}` = {value}: {reason}")]
    InvalidField {
        /// The field, as a TOML path (e.g. `speeds[1].max_curvature_1_m`).
        field: String,
        /// Its value.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The vessel a spec's limits come from (or are checked against) cannot be loaded: an
    /// unknown preset, a missing file, a file that does not parse or an invalid model.
    #[error("lattice spec field `{field}` = {vessel:?}: {source}")]
    Vessel {
        /// The spec field that names the vessel (e.g. `limits.vessel`).
        field: String,
        /// The vessel as named (a preset or a file).
        vessel: String,
        /// Why it cannot be used.
        source: usv_dynamics::vessel::VesselError,
    },
}

pub(super) fn invalid(
    field: impl Into<String>,
    value: impl std::fmt::Debug,
    reason: &str,
) -> SpecError {
    SpecError::InvalidField {
        field: field.into(),
        value: format!("{value:?}"),
        reason: reason.into(),
    }
}

/// How the heading set is stated in a spec: a preset name or explicit vectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum HeadingsSpec {
    /// `"uniform8"`, `"nonuniform16"`, `"nonuniform32"` or `"uniformN"` (N uniform angles).
    Preset(String),
    /// Explicit integer direction vectors, counter-clockwise.
    Directions(Vec<[i32; 2]>),
}

/// One speed level of the lattice and the limits that hold at it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedLevel {
    /// Signed speed through the water (negative: reverse; 0: turning on the spot).
    pub speed_m_s: f64,
    /// Curvature levels a primitive may start or end with at this speed.
    #[serde(default = "zero_curvature")]
    pub curvatures_1_m: Vec<f64>,
    /// Bound on |κ| along a primitive at this speed.
    #[serde(default)]
    pub max_curvature_1_m: f64,
    /// Bound on |dκ/ds| along a primitive; `None` means unbounded.
    #[serde(default)]
    pub max_curvature_rate_1_m2: Option<f64>,
    /// Bound on |dv/dt| when changing to or from this speed.
    #[serde(default)]
    pub max_accel_m_s2: Option<f64>,
    /// Turn rate on the spot (only for speed 0).
    #[serde(default)]
    pub turn_rate_rad_s: Option<f64>,
    /// The fraction of the model's figures this level's limits take, in place of
    /// [`LimitsSpec::fraction`] (only with a `[limits]` section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits_fraction: Option<f64>,
}

fn zero_curvature() -> Vec<f64> {
    vec![0.0]
}

/// Which speed changes primitives may make.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerationSpec {
    /// Curvature knots per primitive (the curvature is linear between knots).
    #[serde(default = "default_knots")]
    pub knots: usize,
    /// A primitive may be at most this factor times the Euclidean distance of its end cell.
    #[serde(default = "default_length_factor")]
    pub length_factor: f64,
    /// The largest L∞ ring (in cells) searched for an end cell.
    #[serde(default = "default_max_ring")]
    pub max_ring: u32,
    /// Largest change of speed index within one primitive (1: only to neighbouring levels).
    #[serde(default = "default_speed_step")]
    pub max_speed_step: usize,
    /// Hold the curvature at lattice states to the levels (continuous curvature along a
    /// path). `false` leaves the end curvatures of each primitive free, as SBPL's (x, y, θ)
    /// lattices and the thesis do: the curvature may jump where primitives join.
    #[serde(default = "default_true")]
    pub continuous_curvature: bool,
    /// Which feasible end cell a connection takes.
    #[serde(default)]
    pub end_cell: EndCellRule,
}

/// How generation picks the end cell of a connection among the feasible ones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndCellRule {
    /// The cheapest feasible cell within `max_ring` (rings are searched outward until no
    /// farther ring can hold a cheaper one). The thesis' set follows this rule.
    #[default]
    Cheapest,
    /// The cheapest feasible cell of the nearest L∞ ring that has one (Pivtoraiko's rule):
    /// shorter in cells, but it takes S-shaped detours where a farther cell is reached by a
    /// plain turn.
    NearestRing,
}

fn default_true() -> bool {
    true
}

fn default_knots() -> usize {
    10
}
fn default_length_factor() -> f64 {
    2.0
}
fn default_max_ring() -> u32 {
    12
}
fn default_speed_step() -> usize {
    1
}

impl Default for GenerationSpec {
    fn default() -> Self {
        Self {
            knots: default_knots(),
            length_factor: default_length_factor(),
            max_ring: default_max_ring(),
            max_speed_step: default_speed_step(),
            continuous_curvature: true,
            end_cell: EndCellRule::Cheapest,
        }
    }
}

/// Cost weights: cost = duration_s + curvature_weight · ∫κ² ds + reverse_weight · duration_s
/// (if reversing).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// Weight of the curvature integral ∫κ² ds (seconds per 1/m); 0: none.
    #[serde(default)]
    pub curvature_weight: f64,
    /// Extra cost per second spent reversing (a primitive at a negative speed level); 0:
    /// none.
    #[serde(default)]
    pub reverse_weight: f64,
}

/// The heuristic tables generated with the set and stored in its `.usvp` (`HEUR`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeuristicSpec {
    /// Window radius, in lattice cells, of the free-space cost-to-go table
    /// ([`crate::search::FreeSpaceTable`]) that generation computes and stores with the set:
    /// offsets up to this many lattice cells in x and in y from the goal are looked up.
    /// 0: no table. Absent: [`HeuristicSpec::DEFAULT_FREE_SPACE_RADIUS_CELLS`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_space_radius_cells: Option<u32>,
}

impl HeuristicSpec {
    /// The free-space table's radius when the spec does not name one (chosen on the bundled
    /// maps with the shipped sets, see the README).
    pub const DEFAULT_FREE_SPACE_RADIUS_CELLS: u32 = 24;
    /// Largest radius a spec may ask for (the table grows with its square).
    pub const MAX_FREE_SPACE_RADIUS_CELLS: u32 = 64;

    /// The radius generation uses (0: no table).
    pub fn free_space_radius(&self) -> u32 {
        self.free_space_radius_cells
            .unwrap_or(Self::DEFAULT_FREE_SPACE_RADIUS_CELLS)
    }

    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// The vessel outline in the body frame (x forward, y to port), about the reference point
/// that the lattice state places; `margin_m` is added all round.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootprintSpec {
    /// Outline vertices (x forward, y to port), metres; its convex hull is used.
    pub polygon_m: Vec<[f64; 2]>,
    /// Safety margin added all round, metres (≥ 0).
    #[serde(default)]
    pub margin_m: f64,
}

/// The TOML section `[limits]`: the vessel whose model the levels' limits come from, and at
/// which fraction of its figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// A vessel preset name (`usv_dynamics::vessel::PRESETS`) or a vessel TOML file, relative
    /// to the spec file's folder.
    pub vessel: String,
    /// The fraction of the model's sustained figures the limits take (0 < fraction ≤ 1): less
    /// than 1 leaves the path follower authority to correct.
    pub fraction: f64,
}

/// A full lattice spec (see the module doc for the TOML form).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Name of the set (informative; written into the `.usvp` spec).
    pub name: String,
    /// Lattice cell size, metres: lattice points are the centres of cells this large.
    pub resolution_m: f64,
    /// The cell size of the swaths: the resolution of the maps the set plans on. The lattice
    /// resolution must be a whole multiple of it. Default: the lattice resolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swath_resolution_m: Option<f64>,
    /// The heading set.
    pub headings: HeadingsSpec,
    /// Allowed end-heading index offsets relative to the start heading.
    pub heading_changes: Vec<i32>,
    /// The speed levels (TOML array `[[speeds]]`); primitives' speed indices refer to it.
    pub speeds: Vec<SpeedLevel>,
    /// Where the levels' limits come from (TOML section `[limits]`): a vessel's model at a
    /// fraction. Loading resolves it: the levels then hold the numbers, and this stays as the
    /// record of where they came from (see [`super::limits`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsSpec>,
    /// How primitives are generated (TOML section `[generation]`).
    #[serde(default)]
    pub generation: GenerationSpec,
    /// Cost weights folded into each primitive's cost (TOML section `[cost]`).
    #[serde(default)]
    pub cost: CostSpec,
    /// Heuristic tables to store with the set (TOML section `[heuristic]`).
    #[serde(default, skip_serializing_if = "HeuristicSpec::is_default")]
    pub heuristic: HeuristicSpec,
    /// The vessel outline the swaths are computed with (TOML section `[footprint]`).
    pub footprint: FootprintSpec,
}

impl LatticeSpec {
    /// Reads a spec from a TOML file, resolves its `[limits]` (a vessel file named there is
    /// relative to the spec file's folder) and validates it.
    pub fn from_toml_file(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let mut spec = Self::parse(&text).map_err(|e| match e {
            SpecError::Toml { message, .. } => SpecError::Toml {
                path: path.display().to_string(),
                message,
            },
            other => other,
        })?;
        spec.resolve_limits(path.parent().unwrap_or(Path::new("")))?;
        spec.validate()?;
        Ok(spec)
    }

    /// Parses a spec from TOML text, resolves its `[limits]` (a vessel file named there is
    /// relative to the current directory) and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, SpecError> {
        let mut spec = Self::parse(text)?;
        spec.resolve_limits(Path::new(""))?;
        spec.validate()?;
        Ok(spec)
    }

    /// Parses a spec from TOML text, resolves its `[limits]` with the figures `limits_of`
    /// gives ([`LatticeSpec::resolve_limits_with`]: nothing is loaded from disk) and
    /// validates it.
    pub fn from_toml_str_with(
        text: &str,
        limits_of: impl FnOnce(&LimitsSpec) -> Result<usv_dynamics::kinematic::LatticeLimits, SpecError>,
    ) -> Result<Self, SpecError> {
        let mut spec = Self::parse(text)?;
        spec.resolve_limits_with(limits_of)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Parses and validates a spec as a primitive file stores it (the `.usvp` `SPEC`
    /// section): already resolved, so `[limits]` is never resolved here. A stored spec that
    /// leaves a limit out is refused ([`SpecError::InvalidField`] naming `limits`) rather
    /// than loading the vessel it names: a file from elsewhere must not make the reader open
    /// other files (a vessel path such as `/dev/zero`) or run the model analysis.
    pub fn from_stored_toml_str(text: &str) -> Result<Self, SpecError> {
        let spec = Self::parse(text)?;
        spec.validate()?;
        Ok(spec)
    }

    fn parse(text: &str) -> Result<Self, SpecError> {
        toml::from_str(text).map_err(|e| SpecError::Toml {
            path: "<string>".into(),
            message: e.to_string(),
        })
    }

    /// The spec as TOML text.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a validated spec always serialises")
    }

    /// The cell size of the swaths (see [`LatticeSpec::swath_resolution_m`]).
    pub fn swath_cell_size_m(&self) -> f64 {
        self.swath_resolution_m.unwrap_or(self.resolution_m)
    }

    /// How many swath cells make one lattice cell (validated to be a whole number ≥ 1).
    pub fn swath_cells_per_lattice_cell(&self) -> i32 {
        (self.resolution_m / self.swath_cell_size_m()).round() as i32
    }

    /// The heading set the spec names.
    pub fn heading_set(&self) -> Result<HeadingSet, SpecError> {
        match &self.headings {
            HeadingsSpec::Preset(name) => match name.as_str() {
                "uniform8" => Ok(HeadingSet::uniform8()),
                "nonuniform16" => Ok(HeadingSet::nonuniform16()),
                "nonuniform32" => Ok(HeadingSet::nonuniform32()),
                // "uniformN": N uniformly spaced headings (SBPL files with N angles).
                other => other
                    .strip_prefix("uniform")
                    .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
                    .and_then(|n| n.parse::<usize>().ok())
                    .and_then(HeadingSet::uniform)
                    .ok_or_else(|| {
                        invalid(
                            "headings",
                            name,
                            "expected uniform8, nonuniform16, nonuniform32, uniformN \
                             (N from 1 to 65535) or a list of [dx, dy]",
                        )
                    }),
            },
            HeadingsSpec::Directions(d) => HeadingSet::from_directions(d.clone())
                .ok_or_else(|| invalid("headings", d, "directions must be non-zero and distinct")),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SpecError> {
        let finite_pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(field, v, "must be finite and > 0"))
            }
        };
        finite_pos("resolution_m", self.resolution_m)?;
        self.validate_limits()?;
        if let Some(limits) = self.limits.as_ref().filter(|_| self.limits_unresolved()) {
            return Err(invalid(
                "limits",
                &limits.vessel,
                "not resolved: some level leaves out a limit (LatticeSpec::resolve_limits fills it)",
            ));
        }
        if self.heuristic.free_space_radius() > HeuristicSpec::MAX_FREE_SPACE_RADIUS_CELLS {
            return Err(invalid(
                "heuristic.free_space_radius_cells",
                self.heuristic.free_space_radius(),
                "must be at most 64",
            ));
        }
        let headings = self.heading_set()?;
        if self.heading_changes.is_empty() {
            return Err(invalid(
                "heading_changes",
                &self.heading_changes,
                "must not be empty",
            ));
        }
        let n = headings.len() as i32;
        for &c in &self.heading_changes {
            if c.abs() > n / 2 {
                return Err(invalid(
                    "heading_changes",
                    c,
                    "must be within ± half the heading count",
                ));
            }
        }
        if self.speeds.is_empty() {
            return Err(invalid(
                "speeds",
                "[]",
                "at least one speed level is needed",
            ));
        }
        for (i, s) in self.speeds.iter().enumerate() {
            let f = |name: &str| format!("speeds[{i}].{name}");
            if !s.speed_m_s.is_finite() {
                return Err(invalid(f("speed_m_s"), s.speed_m_s, "must be finite"));
            }
            if s.speed_m_s == 0.0 {
                match s.turn_rate_rad_s {
                    Some(r) if r.is_finite() && r > 0.0 => {}
                    other => {
                        return Err(invalid(
                            f("turn_rate_rad_s"),
                            other,
                            "speed 0 (turning on the spot) needs a turn rate > 0",
                        ));
                    }
                }
            } else {
                finite_pos(&f("max_curvature_1_m"), s.max_curvature_1_m)?;
            }
            if s.curvatures_1_m.is_empty() {
                return Err(invalid(
                    f("curvatures_1_m"),
                    &s.curvatures_1_m,
                    "must not be empty",
                ));
            }
            for &k in &s.curvatures_1_m {
                if !k.is_finite()
                    || (s.speed_m_s != 0.0 && k.abs() > s.max_curvature_1_m)
                    || (s.speed_m_s == 0.0 && k != 0.0)
                {
                    return Err(invalid(
                        f("curvatures_1_m"),
                        k,
                        "each level must be finite, within ±max_curvature_1_m (and 0 at speed 0)",
                    ));
                }
            }
            if let Some(r) = s.max_curvature_rate_1_m2 {
                finite_pos(&f("max_curvature_rate_1_m2"), r)?;
            }
            if let Some(a) = s.max_accel_m_s2 {
                finite_pos(&f("max_accel_m_s2"), a)?;
            }
            for j in 0..i {
                if self.speeds[j].speed_m_s == s.speed_m_s {
                    return Err(invalid(
                        f("speed_m_s"),
                        s.speed_m_s,
                        "speed levels must be distinct",
                    ));
                }
            }
        }
        let g = &self.generation;
        if !(2..=64).contains(&g.knots) {
            return Err(invalid(
                "generation.knots",
                g.knots,
                "must be between 2 and 64",
            ));
        }
        if !(g.length_factor.is_finite() && g.length_factor >= 1.0) {
            return Err(invalid(
                "generation.length_factor",
                g.length_factor,
                "must be finite and ≥ 1",
            ));
        }
        if !(1..=200).contains(&g.max_ring) {
            return Err(invalid(
                "generation.max_ring",
                g.max_ring,
                "must be between 1 and 200",
            ));
        }
        for (field, v) in [
            ("cost.curvature_weight", self.cost.curvature_weight),
            ("cost.reverse_weight", self.cost.reverse_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, v, "must be finite and ≥ 0"));
            }
        }
        let fp = &self.footprint;
        if fp.polygon_m.len() < 3 {
            return Err(invalid(
                "footprint.polygon_m",
                &fp.polygon_m,
                "needs at least 3 vertices",
            ));
        }
        if fp.polygon_m.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid(
                "footprint.polygon_m",
                &fp.polygon_m,
                "vertices must be finite",
            ));
        }
        if !(fp.margin_m.is_finite() && fp.margin_m >= 0.0) {
            return Err(invalid(
                "footprint.margin_m",
                fp.margin_m,
                "must be finite and ≥ 0",
            ));
        }
        if let Some(r) = self.swath_resolution_m {
            finite_pos("swath_resolution_m", r)?;
            let k = self.resolution_m / r;
            if k.round() < 1.0 || (k - k.round()).abs() > 1e-9 * k {
                return Err(invalid(
                    "swath_resolution_m",
                    r,
                    "the lattice resolution must be a whole multiple of it",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const THESIS_LIKE: &str = r#"
name = "t"
resolution_m = 1.0
headings = "uniform8"
heading_changes = [-1, 0, 1]
[[speeds]]
speed_m_s = 1.5
max_curvature_1_m = 0.2
[footprint]
polygon_m = [[0.5, 0.0], [-0.5, 0.3], [-0.5, -0.3]]
"#;

    #[test]
    fn parses_with_defaults_and_round_trips() {
        let spec = LatticeSpec::from_toml_str(THESIS_LIKE).unwrap();
        assert_eq!(spec.generation.knots, 10);
        assert_eq!(spec.speeds[0].curvatures_1_m, vec![0.0]);
        assert_eq!(spec.heading_set().unwrap().len(), 8);
        let again = LatticeSpec::from_toml_str(&spec.to_toml_string()).unwrap();
        assert_eq!(spec, again);
    }

    #[test]
    fn bad_fields_are_named() {
        let cases = [
            ("resolution_m = 1.0", "resolution_m = -1.0", "resolution_m"),
            ("\"uniform8\"", "\"hexagonal\"", "headings"),
            (
                "max_curvature_1_m = 0.2",
                "max_curvature_1_m = nan",
                "speeds[0].max_curvature_1_m",
            ),
            (
                "heading_changes = [-1, 0, 1]",
                "heading_changes = [9]",
                "heading_changes",
            ),
        ];
        for (from, to, field) in cases {
            let text = THESIS_LIKE.replace(from, to);
            match LatticeSpec::from_toml_str(&text) {
                Err(SpecError::InvalidField { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{to}: expected an error naming {field}, got {other:?}"),
            }
        }
        let sixteen = THESIS_LIKE.replace("\"uniform8\"", "\"uniform16\"");
        let spec = LatticeSpec::from_toml_str(&sixteen).unwrap();
        assert_eq!(
            spec.heading_set().unwrap(),
            HeadingSet::uniform(16).unwrap()
        );
        for bad in [
            "\"uniform\"",
            "\"uniform0\"",
            "\"uniform-3\"",
            "\"uniform+3\"",
        ] {
            let text = THESIS_LIKE.replace("\"uniform8\"", bad);
            assert!(LatticeSpec::from_toml_str(&text).is_err(), "{bad}");
        }
        assert!(matches!(
            LatticeSpec::from_toml_str("name = 3"),
            Err(SpecError::Toml { .. })
        ));
    }
}
