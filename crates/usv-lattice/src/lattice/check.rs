//! The check of a spec's limits against a vessel's model (`usv primitives check`): for each
//! speed level and limit, the spec's value, the model's sustained figure
//! ([`ModelFigures`]) and their ratio; a limit above the model's figure is flagged.

use std::fmt;
use std::path::Path;

use serde::Serialize;
use usv_dynamics::kinematic::LatticeLimits;
use usv_dynamics::vessel::Vessel;

use super::LatticeSpec;
use super::limits::{ModelFigures, load_vessel, model_limits};
use super::spec::SpecError;

/// The vessel a check uses when neither the caller nor the spec's `[limits]` names one.
pub const DEFAULT_VESSEL: &str = "gunnerus";

/// A quantity a speed level bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// The level's speed against the model's top speed (moving levels).
    Speed,
    /// The turn rate on the spot (speed 0).
    TurnRate,
    /// κ_max (moving levels).
    Curvature,
    /// The |dκ/ds| bound (moving levels).
    CurvatureRate,
    /// The |dv/dt| bound (only when the spec has more than one level to change between).
    Accel,
}

impl Limit {
    /// The field of a speed level that states it.
    pub fn field(self) -> &'static str {
        match self {
            Self::Speed => "speed_m_s",
            Self::TurnRate => "turn_rate_rad_s",
            Self::Curvature => "max_curvature_1_m",
            Self::CurvatureRate => "max_curvature_rate_1_m2",
            Self::Accel => "max_accel_m_s2",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Speed => "speed (m/s)",
            Self::TurnRate => "turn rate (rad/s)",
            Self::Curvature => "curvature (1/m)",
            Self::CurvatureRate => "dκ/ds (1/m²)",
            Self::Accel => "acceleration (m/s²)",
        }
    }
}

/// One limit of one level against the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitCheck {
    /// The speed level's index in the spec.
    pub level: usize,
    /// The level's speed (m/s).
    pub speed_m_s: f64,
    /// Which limit.
    pub limit: Limit,
    /// The spec's field, e.g. `speeds[1].max_curvature_1_m`.
    pub field: String,
    /// The spec's value; `None`: unbounded (the field is left out).
    pub spec: Option<f64>,
    /// The model's sustained figure; `None` where the analysis does not reach (astern).
    pub model: Option<f64>,
    /// spec / model; `None` when either is missing or the model's figure is 0.
    pub ratio: Option<f64>,
    /// Whether the spec's value is above the model's figure (an unbounded limit is, and so
    /// is any value where the model sustains nothing).
    pub exceeds: bool,
}

/// The check of every limit of a spec ([`LatticeSpec::check_limits`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitsCheck {
    /// The spec's name.
    pub spec: String,
    /// The vessel whose model the limits were checked against.
    pub vessel: String,
    /// The model's top speed (m/s).
    pub top_speed_m_s: f64,
    /// Per level, per limit, in the spec's level order.
    pub checks: Vec<LimitCheck>,
}

impl LimitsCheck {
    /// Whether some limit exceeds the model.
    pub fn exceeds(&self) -> bool {
        self.checks.iter().any(|c| c.exceeds)
    }

    /// The limits that exceed the model.
    pub fn exceeding(&self) -> impl Iterator<Item = &LimitCheck> {
        self.checks.iter().filter(|c| c.exceeds)
    }
}

/// Relative slack so that a limit resolved at fraction 1 (equal to the figure up to
/// rounding) is within.
const TOLERANCE: f64 = 1e-9;

fn compare(
    level: usize,
    speed_m_s: f64,
    limit: Limit,
    spec: Option<f64>,
    model: Option<f64>,
) -> LimitCheck {
    let ratio = match (spec, model) {
        (Some(s), Some(m)) if m > 0.0 => Some(s / m),
        _ => None,
    };
    let exceeds = match (spec, model) {
        (_, None) => false,
        (None, Some(_)) => true,
        (Some(s), Some(m)) => s > m * (1.0 + TOLERANCE),
    };
    LimitCheck {
        level,
        speed_m_s,
        limit,
        field: format!("speeds[{level}].{}", limit.field()),
        spec,
        model,
        ratio,
        exceeds,
    }
}

impl LatticeSpec {
    /// Checks every level's limits against the model's figures `model` (from
    /// [`usv_dynamics::analysis::lattice_limits`]). Speed 0 is checked for its turn rate on
    /// the spot, moving levels for their speed, curvature and dκ/ds, and every level for its
    /// acceleration when the spec has levels to change between. Astern levels are listed
    /// without a model figure (the analysis covers headway only) and are not flagged.
    pub fn check_limits(&self, model: &LatticeLimits) -> LimitsCheck {
        let mut checks = Vec::new();
        let accel_used = self.speeds.len() > 1;
        for (i, level) in self.speeds.iter().enumerate() {
            let v = level.speed_m_s;
            let figures = ModelFigures::at(model, v);
            let mut push = |limit, spec, model| checks.push(compare(i, v, limit, spec, model));
            if v == 0.0 {
                push(
                    Limit::TurnRate,
                    level.turn_rate_rad_s,
                    figures.and_then(|f| f.turn_rate_rad_s),
                );
            } else {
                let ahead = v > 0.0;
                push(
                    Limit::Speed,
                    Some(v.abs()),
                    ahead.then_some(model.top_speed_m_s),
                );
                push(
                    Limit::Curvature,
                    Some(level.max_curvature_1_m),
                    // above the top speed the model sustains no turn at all
                    ahead.then(|| figures.and_then(|f| f.max_curvature_1_m).unwrap_or(0.0)),
                );
                push(
                    Limit::CurvatureRate,
                    level.max_curvature_rate_1_m2,
                    ahead.then(|| {
                        figures
                            .and_then(|f| f.max_curvature_rate_1_m2)
                            .unwrap_or(0.0)
                    }),
                );
            }
            if accel_used {
                push(
                    Limit::Accel,
                    level.max_accel_m_s2,
                    (v >= 0.0).then(|| figures.map_or(0.0, |f| f.max_accel_m_s2)),
                );
            }
        }
        LimitsCheck {
            spec: self.name.clone(),
            vessel: model.vessel.clone(),
            top_speed_m_s: model.top_speed_m_s,
            checks,
        }
    }

    /// Checks the limits against `vessel`'s model (see [`LatticeSpec::check_limits`]).
    pub fn check_limits_against(&self, vessel: &Vessel) -> Result<LimitsCheck, SpecError> {
        Ok(self.check_limits(&model_limits(vessel, "vessel")?))
    }

    /// The vessel to check the spec against: `vessel` if given (a preset or a file relative
    /// to the current directory), else the one its `[limits]` names (a file relative to
    /// `base_dir`, the spec file's folder), else [`DEFAULT_VESSEL`].
    ///
    /// ```
    /// use usv_lattice::lattice::LatticeSpec;
    /// let spec = LatticeSpec::from_toml_str(r#"
    ///     name = "s"
    ///     resolution_m = 5.0
    ///     headings = "uniform8"
    ///     heading_changes = [0]
    ///     [[speeds]]
    ///     speed_m_s = 2.0
    ///     max_curvature_1_m = 0.02
    ///     [footprint]
    ///     polygon_m = [[1.0, 0.0], [-1.0, 0.5], [-1.0, -0.5]]
    /// "#).unwrap();
    /// let vessel = spec.check_vessel(None, "".as_ref()).unwrap();
    /// assert_eq!(vessel.name, "gunnerus");
    /// let check = spec.check_limits_against(&vessel).unwrap();
    /// assert!(check.exceeds()); // dκ/ds is left unbounded
    /// assert!(spec.check_vessel(Some("dinghy"), "".as_ref()).is_err());
    /// ```
    pub fn check_vessel(&self, vessel: Option<&str>, base_dir: &Path) -> Result<Vessel, SpecError> {
        match (vessel, &self.limits) {
            (Some(name), _) => load_vessel(name, Path::new(""), "vessel"),
            (None, Some(limits)) => load_vessel(&limits.vessel, base_dir, "limits.vessel"),
            (None, None) => load_vessel(DEFAULT_VESSEL, base_dir, "vessel"),
        }
    }
}

/// Four significant digits: the limits span 0.0001 (dκ/ds) to 10 (speed).
fn number(x: Option<f64>, none: &str) -> String {
    match x {
        None => none.to_string(),
        Some(x) if x == 0.0 || !x.is_finite() => format!("{x}"),
        Some(x) => {
            let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.decimals$}")
        }
    }
}

impl fmt::Display for LimitsCheck {
    /// The table `usv primitives check` prints.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "Limits of `{}` against the model of `{}` (top speed {:.3} m/s)",
            self.spec, self.vessel, self.top_speed_m_s
        )?;
        writeln!(
            f,
            "  {:>5} {:>11}  {:<20} {:>10} {:>10} {:>8}",
            "level", "speed (m/s)", "limit", "spec", "model", "ratio"
        )?;
        for c in &self.checks {
            writeln!(
                f,
                "  {:>5} {:>11.3}  {:<20} {:>10} {:>10} {:>8}{}",
                c.level,
                c.speed_m_s,
                c.limit.label(),
                number(c.spec, "unbounded"),
                number(c.model, "n/a"),
                c.ratio
                    .map_or_else(|| "-".to_string(), |r| format!("{:.1} %", 100.0 * r)),
                if c.exceeds { "  EXCEEDS" } else { "" }
            )?;
        }
        let exceeding: Vec<&str> = self.exceeding().map(|c| c.field.as_str()).collect();
        if exceeding.is_empty() {
            writeln!(f, "Every limit is within the model.")
        } else {
            writeln!(
                f,
                "{} limit(s) exceed the model: {}",
                exceeding.len(),
                exceeding.join(", ")
            )
        }
    }
}
