//! Limits from the model: a spec's `[limits]` section takes every speed level's limits from
//! a vessel's dynamic model at a stated fraction of what the model sustains, so that they
//! are not copied by hand from `usv analyse`.
//!
//! ```toml
//! [limits]
//! vessel = "gunnerus"        # a preset, or a vessel TOML file relative to the spec file
//! fraction = 0.8             # of the model's figures, 0 < fraction ≤ 1
//!
//! [[speeds]]
//! speed_m_s = 0.0            # turn_rate_rad_s and max_accel_m_s2 from the model
//!
//! [[speeds]]
//! speed_m_s = 2.0
//! limits_fraction = 0.9      # this level at 90 % instead
//!
//! [[speeds]]
//! speed_m_s = 4.5
//! max_accel_m_s2 = 0.05      # a limit stated explicitly is kept as it is
//! ```
//!
//! Resolving (loading the spec, or [`LatticeSpec::resolve_limits_from`]) fills each limit a
//! level leaves out with fraction × the model's figure at the level's speed
//! ([`ModelFigures::at`]): κ_max(v), dκ/ds and the acceleration from the analysis table
//! ([`LatticeLimits`], interpolated between its speeds), and at speed 0 the turn rate on the
//! spot. The resolved numbers are written into the levels, so the spec a generated set
//! stores (`.usvp`) holds them: loading it again finds nothing to fill and neither loads the
//! vessel nor runs the analysis; `[limits]` stays as the record of where they came from.
//! A `max_curvature_1_m` of 0 counts as left out (a moving level needs one > 0).

use std::path::Path;

use serde::Serialize;
use usv_dynamics::analysis::{AnalysisConfig, lattice_limits};
use usv_dynamics::kinematic::LatticeLimits;
use usv_dynamics::model::Model;
use usv_dynamics::vessel::Vessel;

use super::LatticeSpec;
use super::spec::{LimitsSpec, SpecError, SpeedLevel, invalid};

/// What the model sustains at one speed: the figures a level's limits are a fraction of, and
/// that `usv primitives check` compares them with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelFigures {
    /// The steady turn rate on the spot (rad/s); only at speed 0.
    pub turn_rate_rad_s: Option<f64>,
    /// κ_max(v) (1/m); not at speed 0.
    pub max_curvature_1_m: Option<f64>,
    /// The |dκ/ds| bound (1/m²); not at speed 0.
    pub max_curvature_rate_1_m2: Option<f64>,
    /// The smaller of the largest acceleration and deceleration at v (m/s²): a level's
    /// `max_accel_m_s2` bounds |dv/dt| both ways.
    pub max_accel_m_s2: f64,
}

impl ModelFigures {
    /// The figures at speed `speed_m_s`, or `None` where the analysis does not reach: astern
    /// (it analyses headway only) and above the top speed.
    ///
    /// ```no_run
    /// use usv_dynamics::{analysis::{lattice_limits, AnalysisConfig}, model::Model, vessel::Vessel};
    /// use usv_lattice::lattice::limits::ModelFigures;
    /// let l = lattice_limits(&Model::new(Vessel::gunnerus()).unwrap(), &AnalysisConfig::default());
    /// let at_2 = ModelFigures::at(&l, 2.0).unwrap();
    /// assert_eq!(at_2.max_curvature_1_m, Some(l.max_curvature_at(2.0)));
    /// assert!(ModelFigures::at(&l, -1.0).is_none());
    /// ```
    pub fn at(limits: &LatticeLimits, speed_m_s: f64) -> Option<Self> {
        if !(0.0..=limits.top_speed_m_s).contains(&speed_m_s) {
            return None;
        }
        let moving = speed_m_s != 0.0;
        Some(Self {
            turn_rate_rad_s: (!moving).then_some(limits.turn_on_the_spot_rad_s),
            max_curvature_1_m: moving.then(|| limits.max_curvature_at(speed_m_s)),
            max_curvature_rate_1_m2: if moving {
                limits.max_curvature_rate_at(speed_m_s)
            } else {
                None
            },
            max_accel_m_s2: limits
                .max_accel_at(speed_m_s)
                .min(limits.max_decel_at(speed_m_s)),
        })
    }
}

/// The lattice limits of a vessel: [`lattice_limits`] with the default analysis settings
/// (about 0.2 s of simulation for the Gunnerus presets).
pub fn model_limits(vessel: &Vessel, field: &str) -> Result<LatticeLimits, SpecError> {
    let model = Model::new(vessel.clone()).map_err(|source| SpecError::Vessel {
        field: field.into(),
        vessel: vessel.name.clone(),
        source,
    })?;
    Ok(lattice_limits(&model, &AnalysisConfig::default()))
}

/// Loads the vessel `name` (a preset, else a file relative to `base_dir`); errors name
/// `field`.
pub fn load_vessel(name: &str, base_dir: &Path, field: &str) -> Result<Vessel, SpecError> {
    let path;
    let name_or_path = if usv_dynamics::vessel::PRESETS.contains(&name) {
        name
    } else {
        path = base_dir.join(name);
        path.to_str().unwrap_or(name)
    };
    Vessel::load(name_or_path).map_err(|source| SpecError::Vessel {
        field: field.into(),
        vessel: name.into(),
        source,
    })
}

fn check_fraction(field: String, f: f64) -> Result<(), SpecError> {
    if f.is_finite() && f > 0.0 && f <= 1.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            f,
            "must be a fraction of the model's figures, > 0 and ≤ 1",
        ))
    }
}

/// Whether a level leaves out a limit that `[limits]` fills.
fn lacks_limits(level: &SpeedLevel) -> bool {
    if level.speed_m_s == 0.0 {
        level.turn_rate_rad_s.is_none() || level.max_accel_m_s2.is_none()
    } else {
        level.max_curvature_1_m == 0.0
            || level.max_curvature_rate_1_m2.is_none()
            || level.max_accel_m_s2.is_none()
    }
}

impl LatticeSpec {
    /// Resolves `[limits]`: loads the vessel it names (a file relative to `base_dir`), runs
    /// the part of the model analysis the limits need and fills every limit a level leaves
    /// out ([`LatticeSpec::resolve_limits_from`]). Does nothing without `[limits]` or when
    /// every level states all its limits (a stored, already resolved spec). Loading a spec
    /// from TOML calls this.
    pub fn resolve_limits(&mut self, base_dir: &Path) -> Result<(), SpecError> {
        self.resolve_limits_with(|limits| {
            let vessel = load_vessel(&limits.vessel, base_dir, "limits.vessel")?;
            model_limits(&vessel, "limits.vessel")
        })
    }

    /// As [`LatticeSpec::resolve_limits`], with the model's figures for `[limits]` from
    /// `limits_of` (called at most once, and only when some level leaves out a limit) in
    /// place of loading the vessel and running its analysis: e.g. figures computed once for
    /// many specs, or a loader that refuses files.
    pub fn resolve_limits_with(
        &mut self,
        limits_of: impl FnOnce(&LimitsSpec) -> Result<LatticeLimits, SpecError>,
    ) -> Result<(), SpecError> {
        let Some(limits) = self.limits.clone() else {
            return Ok(());
        };
        self.validate_limits()?;
        if !self.speeds.iter().any(lacks_limits) {
            return Ok(());
        }
        self.resolve_limits_from(&limits_of(&limits)?)
    }

    /// Fills every limit a level leaves out with its fraction (the level's
    /// `limits_fraction`, else `[limits].fraction`) of the model's figure at the level's
    /// speed ([`ModelFigures::at`]); stated limits stay. Errors name the level's field: a
    /// speed the analysis does not cover (astern, above the top speed) with a limit left
    /// out, or a figure the model does not reach (no turn at that speed). Without `[limits]`
    /// nothing is filled.
    ///
    /// ```no_run
    /// use usv_dynamics::vessel::Vessel;
    /// use usv_lattice::lattice::{LatticeSpec, limits::model_limits};
    /// let text = std::fs::read_to_string("primitives/gunnerus.toml").unwrap();
    /// let spec = LatticeSpec::from_toml_str(&text).unwrap(); // resolved on loading
    /// let model = model_limits(&Vessel::gunnerus(), "vessel").unwrap();
    /// let f = spec.limits.as_ref().unwrap().fraction;
    /// let kappa = spec.speeds[1].max_curvature_1_m;
    /// assert!((kappa - f * model.max_curvature_at(spec.speeds[1].speed_m_s)).abs() < 1e-12);
    /// ```
    pub fn resolve_limits_from(&mut self, model: &LatticeLimits) -> Result<(), SpecError> {
        let Some(limits) = &self.limits else {
            return Ok(());
        };
        self.validate_limits()?;
        let default_fraction = limits.fraction;
        for (i, level) in self.speeds.iter_mut().enumerate() {
            if !lacks_limits(level) {
                continue;
            }
            let field = |name: &str| format!("speeds[{i}].{name}");
            let Some(figures) = ModelFigures::at(model, level.speed_m_s) else {
                return Err(invalid(
                    field("speed_m_s"),
                    level.speed_m_s,
                    &format!(
                        "the model's figures cover 0 to its top speed {:.3} m/s ahead: \
                         state this level's limits",
                        model.top_speed_m_s
                    ),
                ));
            };
            let f = level.limits_fraction.unwrap_or(default_fraction);
            let positive = |name: &str, figure: Option<f64>| match figure {
                Some(x) if x > 0.0 => Ok(f * x),
                _ => Err(invalid(
                    field(name),
                    figure,
                    "the model sustains none at this speed: state it or drop the level",
                )),
            };
            if level.max_accel_m_s2.is_none() {
                level.max_accel_m_s2 =
                    Some(positive("max_accel_m_s2", Some(figures.max_accel_m_s2))?);
            }
            if level.speed_m_s == 0.0 {
                if level.turn_rate_rad_s.is_none() {
                    level.turn_rate_rad_s =
                        Some(positive("turn_rate_rad_s", figures.turn_rate_rad_s)?);
                }
                continue;
            }
            if level.max_curvature_1_m == 0.0 {
                level.max_curvature_1_m = positive("max_curvature_1_m", figures.max_curvature_1_m)?;
            }
            if level.max_curvature_rate_1_m2.is_none() {
                level.max_curvature_rate_1_m2 = Some(positive(
                    "max_curvature_rate_1_m2",
                    figures.max_curvature_rate_1_m2,
                )?);
            }
        }
        Ok(())
    }

    /// Resolves `[limits]` with `vessel` in place of the vessel it names.
    pub fn resolve_limits_with_vessel(&mut self, vessel: &Vessel) -> Result<(), SpecError> {
        if self.limits.is_none() {
            return Ok(());
        }
        self.validate_limits()?;
        self.resolve_limits_from(&model_limits(vessel, "limits.vessel")?)
    }

    /// The `[limits]` fields and the levels' `limits_fraction`; part of
    /// [`LatticeSpec::validate`], which also rejects a spec whose `[limits]` is not resolved.
    pub(super) fn validate_limits(&self) -> Result<(), SpecError> {
        if let Some(limits) = &self.limits {
            check_fraction("limits.fraction".into(), limits.fraction)?;
            if limits.vessel.is_empty() {
                return Err(invalid(
                    "limits.vessel",
                    &limits.vessel,
                    "must name a vessel preset or file",
                ));
            }
        }
        for (i, level) in self.speeds.iter().enumerate() {
            if let Some(f) = level.limits_fraction {
                let field = format!("speeds[{i}].limits_fraction");
                if self.limits.is_none() {
                    return Err(invalid(field, f, "needs a [limits] section"));
                }
                check_fraction(field, f)?;
            }
        }
        Ok(())
    }

    /// Whether some level still leaves out a limit `[limits]` would fill.
    pub fn limits_unresolved(&self) -> bool {
        self.limits.is_some() && self.speeds.iter().any(lacks_limits)
    }
}
