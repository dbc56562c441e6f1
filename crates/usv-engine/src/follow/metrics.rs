//! What a run measured, and its verdict.

use serde::{Deserialize, Serialize};

/// The measures of one closed-loop run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowMetrics {
    /// The vessel reached the path's end (within the arrival radius).
    pub arrived: bool,
    /// When it arrived (s from the start), if it did.
    pub arrival_time_s: Option<f64>,
    /// When the plan said it would (s): the last path's start plus its duration.
    pub planned_arrival_s: f64,
    /// (arrival − planned) / planned, if it arrived.
    pub arrival_error: Option<f64>,
    /// Root mean square of the cross-track error over the run (m).
    pub cross_track_rms_m: f64,
    /// Largest |cross-track error| (m).
    pub cross_track_max_m: f64,
    /// Root mean square of heading − path direction while sailing (rad).
    pub heading_error_rms_rad: f64,
    /// Largest |heading − path direction| while sailing (rad).
    pub heading_error_max_rad: f64,
    /// Smallest distance between the hull outline and an obstacle cell (m; capped at the
    /// clearance range).
    pub min_clearance_m: f64,
    /// How many times the hull touched an obstacle (contacts, not samples).
    pub collisions: usize,
    /// The corridor the plan kept clear on each side (m).
    pub margin_m: f64,
    /// The largest cross-track error exceeded the margin.
    pub left_margin: bool,
    /// Fraction of control steps in which a thruster was at a limit (thrust, or the rate
    /// of thrust or azimuth).
    pub saturation_fraction: f64,
    /// Distance sailed over ground (m).
    pub sailed_length_m: f64,
    /// Replans done.
    pub replans: usize,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
}

/// How a run ended, worst first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The hull touched an obstacle.
    Collided,
    /// The vessel left the corridor the plan kept clear.
    LeftMargin,
    /// It did not reach the end in time.
    NotArrived,
    /// Arrived, inside the margin, without touching anything.
    Sound,
}

impl FollowMetrics {
    /// The verdict: collisions first, then the margin, then arrival.
    ///
    /// ```
    /// # use usv_engine::follow::{FollowMetrics, Verdict};
    /// # let mut m: FollowMetrics = serde_json::from_str(r#"{"arrived":true,"arrival_time_s":10.0,
    /// #  "planned_arrival_s":10.0,"arrival_error":0.0,"cross_track_rms_m":0.1,"cross_track_max_m":0.3,
    /// #  "heading_error_rms_rad":0.01,"heading_error_max_rad":0.02,"min_clearance_m":5.0,"collisions":0,
    /// #  "margin_m":2.0,"left_margin":false,"saturation_fraction":0.0,"sailed_length_m":20.0,"replans":0,
    /// #  "simulated_s":10.0,"wall_time_s":0.001}"#).unwrap();
    /// assert_eq!(m.verdict(), Verdict::Sound);
    /// m.collisions = 1;
    /// assert_eq!(m.verdict(), Verdict::Collided);
    /// ```
    pub fn verdict(&self) -> Verdict {
        if self.collisions > 0 {
            Verdict::Collided
        } else if self.left_margin {
            Verdict::LeftMargin
        } else if !self.arrived {
            Verdict::NotArrived
        } else {
            Verdict::Sound
        }
    }
}
