//! Encounters: the Imazu problems and the canonical single encounters as scenario files
//! with traffic ([`cases`]), and what a trajectory among targets measured — hull contact,
//! closest point of approach and a COLREGs compliance score after Woerner et al.
//! ([`metrics`], [`compliance`]).
//!
//! ```
//! use usv_engine::encounters::{Duty, ScoredTarget, Track, TrackPoint, evaluate, target_outline, GUNNERUS_OUTLINE_M};
//! // own ship north at 4.5 m/s from (0, 0); a target 200 m east on a parallel course
//! let line = |x: f64, v: f64| Track::new((0..=100).map(|i| TrackPoint {
//!     t_s: i as f64, x_m: x, y_m: v * i as f64, heading_rad: std::f64::consts::FRAC_PI_2, speed_m_s: v,
//! }).collect());
//! let target = ScoredTarget { id: "T1".into(), duty: Duty::None, track: line(200.0, 4.5),
//!     hull_m: target_outline(31.25, 9.6) };
//! let m = evaluate(&line(0.0, 4.5), &GUNNERUS_OUTLINE_M, &[target], 0.0, 100.0);
//! assert_eq!(m.collisions, 0);
//! assert!((m.min_cpa_m - 200.0).abs() < 1e-9);
//! assert_eq!(m.compliance_score, 1.0);
//! ```

pub mod case;
pub mod cases;
pub mod compliance;
pub mod hull;
pub mod metrics;
pub mod report;
pub mod suite;
pub mod track;

pub use case::{Case, Deviation};
pub use cases::{
    CaseSpec, TargetSpec, all_cases, canonical_cases, imazu_cases, open_water_map, write_cases,
};
pub use compliance::{Compliance, Duty, safety_score, score};
pub use hull::{GUNNERUS_OUTLINE_M, hull_distance, overlap, placed, target_outline};
pub use metrics::{
    EncounterMetrics, PairGeometry, ScoredTarget, TargetMetrics, evaluate, pair_geometry,
};
pub use report::{csv, markdown, run_dir};
pub use suite::{
    AmongTraffic, CasePlanner, CaseResult, ClosedLoopResult, IgnoreTraffic, SailedAmong,
    SuiteOptions, run_case, run_suite, sail_among, sail_case, standard_deviations,
};
pub use track::{Track, TrackPoint, wrap_pi};
