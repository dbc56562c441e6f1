//! The potential field's settings, validated once for both faces.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Field, Result};
use crate::options::non_negative;

/// The thesis' repulsion gain b: the repulsion is b·d·exp(−(d/a)²) with d in pixels
/// (`APF test/APF_v2.py`: `b = 0.4`).
pub const THESIS_GAIN: f64 = 0.4;
/// The thesis' repulsion width a in pixels (`a = 1.44*10`).
pub const THESIS_WIDTH_PX: f64 = 14.4;
/// The thesis' step budget (`for i in xrange(1000)`), for its 500-pixel scene.
pub const THESIS_MAX_STEPS: usize = 1000;
/// Repulsion beyond this many widths is dropped: at 6 widths it is below 1e-13 of the
/// attraction (0.4 · 86.4 · e^−36), so the field is the thesis' to rounding.
pub const RANGE_WIDTHS: f64 = 6.0;
/// The largest step budget accepted (keeps a run's memory bounded).
pub const MAX_STEP_BUDGET: usize = 10_000_000;

/// How the vessel follows the field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Steering {
    /// Step along the field's direction, whatever it is (the thesis' planner).
    Holonomic,
    /// Turn towards the field's direction by at most `kappa_max_rad_m · step` per step,
    /// then step forward (the thesis' variant for a vehicle with a turning limit).
    Kinematic {
        /// The largest curvature (1/m).
        kappa_max_rad_m: f64,
    },
}

/// The potential field and how it is descended.
///
/// The repulsion of an obstacle at distance d (pixels, d = metres / `metres_per_pixel`)
/// from its closest point is `gain · d · exp(−(d / width_px)²)`, pointing away from it; the
/// attraction is a unit vector to the goal; each step moves `step_m` along the normalised
/// sum. The defaults are the thesis' constants at 1 m per pixel (its scene and the bundled
/// maps are 1 m per cell).
///
/// ```
/// use usv_engine::apf::ApfOptions;
/// assert!(ApfOptions::default().validate().is_ok());
/// let bad = ApfOptions { step_m: f64::NAN, ..ApfOptions::default() };
/// assert!(bad.validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApfOptions {
    /// b of the repulsion (per pixel).
    pub gain: f64,
    /// a of the repulsion (pixels).
    pub width_px: f64,
    /// The scale of the thesis' pixels (m).
    pub metres_per_pixel: f64,
    /// The step (m; the thesis': one pixel).
    pub step_m: f64,
    /// Reached within this distance of the goal (m).
    pub goal_tolerance_m: f64,
    /// Give up after this many steps.
    pub max_steps: usize,
    /// Stuck when the distance to the goal has not fallen by `stuck_progress_m` below its
    /// best in this many steps (a local minimum: the thesis' field oscillates in it).
    pub stuck_window: usize,
    /// The progress towards the goal that counts (m).
    pub stuck_progress_m: f64,
    /// Holonomic or with a turning limit.
    pub steering: Steering,
}

impl Default for ApfOptions {
    fn default() -> Self {
        Self {
            gain: THESIS_GAIN,
            width_px: THESIS_WIDTH_PX,
            metres_per_pixel: 1.0,
            step_m: 1.0,
            goal_tolerance_m: 1.0,
            max_steps: 10_000,
            stuck_window: 200,
            stuck_progress_m: 1.0,
            steering: Steering::Holonomic,
        }
    }
}

impl ApfOptions {
    /// The same field with a turning limit of `kappa_max_rad_m`.
    pub fn kinematic(self, kappa_max_rad_m: f64) -> Self {
        Self {
            steering: Steering::Kinematic { kappa_max_rad_m },
            ..self
        }
    }

    /// Checks every value: finite, positive where zero means nothing, counts at least 1.
    pub fn validate(&self) -> Result<()> {
        positive(Field::RepulsionWidth, self.width_px)?;
        non_negative(Field::RepulsionGain, self.gain)?;
        positive(Field::MetresPerPixel, self.metres_per_pixel)?;
        positive(Field::ApfStep, self.step_m)?;
        non_negative(Field::GoalTolerance, self.goal_tolerance_m)?;
        non_negative(Field::StuckProgress, self.stuck_progress_m)?;
        count(Field::MaxSteps, self.max_steps, MAX_STEP_BUDGET)?;
        count(Field::StuckWindow, self.stuck_window, MAX_STEP_BUDGET)?;
        if let Steering::Kinematic { kappa_max_rad_m } = self.steering {
            positive(Field::KappaMax, kappa_max_rad_m)?;
        }
        Ok(())
    }

    /// How far the repulsion reaches (m): [`RANGE_WIDTHS`] widths.
    pub fn range_m(&self) -> f64 {
        RANGE_WIDTHS * self.width_px * self.metres_per_pixel
    }

    /// The repulsion's magnitude at `distance_m` from an obstacle's closest point (the
    /// attraction is 1).
    ///
    /// ```
    /// use usv_engine::apf::ApfOptions;
    /// let o = ApfOptions::default();
    /// // the thesis' field peaks at d = a/√2 ≈ 10.18 px with 0.4 · 10.18 · e^−½ ≈ 2.47
    /// let peak = o.repulsion(14.4 / 2f64.sqrt());
    /// assert!((peak - 2.4698).abs() < 1e-3);
    /// assert!(o.repulsion(0.0) == 0.0 && o.repulsion(100.0) < 1e-18);
    /// ```
    pub fn repulsion(&self, distance_m: f64) -> f64 {
        let d_px = distance_m / self.metres_per_pixel;
        self.gain * d_px * (-(d_px / self.width_px).powi(2)).exp()
    }
}

fn positive(field: Field, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            field,
            value: value.to_string(),
            reason: "must be finite and > 0",
        })
    }
}

fn count(field: Field, value: usize, max: usize) -> Result<()> {
    if (1..=max).contains(&value) {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            field,
            value: value.to_string(),
            reason: "must be at least 1 and at most 10 000 000",
        })
    }
}
