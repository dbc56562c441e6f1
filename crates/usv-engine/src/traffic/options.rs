//! How the planner treats traffic: the hard minimum passing distance, the prediction's
//! uncertainty, the ship domain, the COLREGs weights, the waiting grid and the search's
//! exactness under way.

use super::colregs::RiskThresholds;
use super::domain::DomainShape;
use super::error::{TrafficError, TrafficProblem};
use super::predict::Uncertainty;

/// Traffic options (every weight in seconds of plan cost, the unit of the lattice's time
/// costs, so a weight reads as "seconds of detour worth avoiding this").
#[derive(Debug, Clone, PartialEq)]
pub struct TrafficOptions {
    /// Hard: the least distance kept between our hull and a target's (m). Default 50 m
    /// (about 1.6 Gunnerus lengths: a close-quarters limit at harbour-approach speeds).
    pub min_passing_distance_m: f64,
    /// The prediction's uncertainty, added to the hard region (default 2 m + 0.05 m/s).
    pub uncertainty: Uncertainty,
    /// The soft ship domain (default Coldwell's head-on domain).
    pub domain: DomainShape,
    /// Soft: cost per second spent inside a target's domain, at its centre; it falls to 0
    /// at the boundary as `1 − ρ²` (ρ the ellipse's normalised radius). Default 2.
    pub domain_weight: f64,
    /// Rules 15/16 and 13: as give-way or overtaking vessel, cost per second spent ahead of
    /// the target's bow (within its domain's width, ahead of its centre, within
    /// `rules_range_m`): do not cross ahead. Default 10.
    pub cross_ahead_weight: f64,
    /// Rule 14: in a head-on encounter, cost per second spent on the target's starboard
    /// side within `rules_range_m` (port-to-port passing costs nothing). Default 10.
    pub head_on_starboard_weight: f64,
    /// Rules 14–16: as give-way vessel (head-on, crossing give-way, overtaking), cost per
    /// radian of course altered to port within `rules_range_m`. Default 60.
    pub port_turn_weight: f64,
    /// Rule 17: as stand-on vessel (crossing stand-on, being overtaken), cost per radian of
    /// course change and per m/s of speed change within `rules_range_m`. Default 60.
    pub stand_on_weight: f64,
    /// Rule 17(a)(ii): within this range (m, centre to centre) the stand-on vessel's course
    /// and speed changes are free (the prediction has the give-way vessel not acting, so it
    /// has failed to by then), except a crossing stand-on vessel's turn to port (rule
    /// 17(c), priced by `port_turn_weight`). Default 300 m, the compliance score's
    /// `STAND_ON_FREE_RANGE_M` (Woerner's stage 3 scaled to the Gunnerus).
    pub stand_on_free_range_m: f64,
    /// The range within which the rules' costs apply (m, centre to centre). Default 600 m.
    pub rules_range_m: f64,
    /// When an encounter has a risk of collision at all (classification).
    pub risk: RiskThresholds,
    /// The search's wait grid (s): at rest, the vessel departs at arrival or at multiples of
    /// it. Default 5 s.
    pub wait_step_s: f64,
    /// The longest wait at one state (s). Default 300 s.
    pub max_wait_s: f64,
    /// Key states under way by their exact arrival time, as a time-expanded search does:
    /// the time-optimal plan always (`usv_lattice::search::SippSearch`'s module doc), for
    /// up to tens of times the expansions. Default off: SIPP's earliest arrival per state
    /// under way, which gave the same cost on every Imazu case checked
    /// (`cargo bench --bench traffic`).
    pub exact_under_way: bool,
}

impl Default for TrafficOptions {
    fn default() -> Self {
        Self {
            min_passing_distance_m: 50.0,
            uncertainty: Uncertainty::default(),
            domain: DomainShape::default(),
            domain_weight: 2.0,
            cross_ahead_weight: 10.0,
            head_on_starboard_weight: 10.0,
            port_turn_weight: 60.0,
            stand_on_weight: 60.0,
            stand_on_free_range_m: crate::encounters::compliance::STAND_ON_FREE_RANGE_M,
            rules_range_m: 600.0,
            risk: RiskThresholds::default(),
            wait_step_s: 5.0,
            max_wait_s: 300.0,
            exact_under_way: false,
        }
    }
}

impl TrafficOptions {
    /// The traffic file's `options` object (docs/traffic-format.md) from a value an API
    /// built (Python's dicts): any of the fields by name, the others at their defaults, the
    /// non-finite numbers as the strings `"NaN"`, `"inf"`, `"-inf"` (refused as invalid
    /// values). Errors name `options.<field>`.
    ///
    /// ```
    /// use usv_engine::traffic::TrafficOptions;
    /// let v = serde_json::json!({"port_turn_weight": 30, "domain": {"ahead_l": 7}});
    /// let o = TrafficOptions::from_api_value(&v).unwrap();
    /// assert_eq!((o.port_turn_weight, o.domain.ahead_l), (30.0, 7.0));
    /// assert_eq!(TrafficOptions::from_api_value(&o.to_json_value()).unwrap(), o);
    /// let e = TrafficOptions::from_api_value(&serde_json::json!({"port_turn": 1})).unwrap_err();
    /// assert!(e.to_string().contains("options.port_turn"));
    /// ```
    pub fn from_api_value(value: &serde_json::Value) -> crate::Result<Self> {
        super::parse::parse_api_options(value)
    }

    /// The options as the traffic file's `options` object, every field written.
    pub fn to_json_value(&self) -> serde_json::Value {
        super::write::options_value(self)
    }

    /// Checks every number: finite and ≥ 0 (the wait grid > 0, the domain's reaches > 0).
    ///
    /// ```
    /// use usv_engine::traffic::TrafficOptions;
    /// assert!(TrafficOptions::default().validate().is_ok());
    /// let bad = TrafficOptions { min_passing_distance_m: f64::NAN, ..TrafficOptions::default() };
    /// assert!(bad.validate().unwrap_err().to_string().contains("min_passing_distance_m"));
    /// ```
    pub fn validate(&self) -> crate::Result<()> {
        let d = &self.domain;
        let positive = [
            ("wait_step_s", self.wait_step_s),
            ("max_wait_s", self.max_wait_s),
            ("domain.ahead_l", d.ahead_l),
            ("domain.astern_l", d.astern_l),
            ("domain.starboard_l", d.starboard_l),
            ("domain.port_l", d.port_l),
        ];
        let non_negative = [
            ("min_passing_distance_m", self.min_passing_distance_m),
            ("uncertainty.base_m", self.uncertainty.base_m),
            (
                "uncertainty.growth_m_per_s",
                self.uncertainty.growth_m_per_s,
            ),
            ("domain_weight", self.domain_weight),
            ("cross_ahead_weight", self.cross_ahead_weight),
            ("head_on_starboard_weight", self.head_on_starboard_weight),
            ("port_turn_weight", self.port_turn_weight),
            ("stand_on_weight", self.stand_on_weight),
            ("stand_on_free_range_m", self.stand_on_free_range_m),
            ("rules_range_m", self.rules_range_m),
            ("risk.dcpa_m", self.risk.dcpa_m),
            ("risk.tcpa_s", self.risk.tcpa_s),
        ];
        let bad = |field: &str, v: f64, what: &str| -> crate::Error {
            TrafficError::new(
                None,
                None,
                Some(field),
                format!("{v} must be {what}"),
                TrafficProblem::InvalidValue,
            )
            .into()
        };
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0 && v <= 1e6) {
                return Err(bad(field, v, "finite, > 0 and ≤ 1e6"));
            }
        }
        for (field, v) in non_negative {
            if !(v.is_finite() && (0.0..=1e9).contains(&v)) {
                return Err(bad(field, v, "finite, ≥ 0 and ≤ 1e9"));
            }
        }
        if self.max_wait_s / self.wait_step_s > 10_000.0 {
            return Err(bad(
                "max_wait_s",
                self.max_wait_s,
                "at most 10 000 wait steps (raise wait_step_s)",
            ));
        }
        Ok(())
    }
}

/// A number of the options in the traffic file's `options` object (docs/traffic-format.md):
/// its key, and its field (one table for the reader and the writer).
pub(super) type OptionNumber = (&'static str, fn(&mut TrafficOptions) -> &mut f64);

/// The options' top-level numbers.
pub(super) const JSON_NUMBERS: &[OptionNumber] = &[
    ("min_passing_distance_m", |o| &mut o.min_passing_distance_m),
    ("domain_weight", |o| &mut o.domain_weight),
    ("cross_ahead_weight", |o| &mut o.cross_ahead_weight),
    ("head_on_starboard_weight", |o| {
        &mut o.head_on_starboard_weight
    }),
    ("port_turn_weight", |o| &mut o.port_turn_weight),
    ("stand_on_weight", |o| &mut o.stand_on_weight),
    ("stand_on_free_range_m", |o| &mut o.stand_on_free_range_m),
    ("rules_range_m", |o| &mut o.rules_range_m),
    ("wait_step_s", |o| &mut o.wait_step_s),
    ("max_wait_s", |o| &mut o.max_wait_s),
];

/// The options' nested objects and their numbers.
pub(super) const JSON_GROUPS: &[(&str, &[OptionNumber])] = &[
    (
        "uncertainty",
        &[
            ("base_m", |o| &mut o.uncertainty.base_m),
            ("growth_m_per_s", |o| &mut o.uncertainty.growth_m_per_s),
        ],
    ),
    (
        "domain",
        &[
            ("ahead_l", |o| &mut o.domain.ahead_l),
            ("astern_l", |o| &mut o.domain.astern_l),
            ("starboard_l", |o| &mut o.domain.starboard_l),
            ("port_l", |o| &mut o.domain.port_l),
        ],
    ),
    (
        "risk",
        &[
            ("dcpa_m", |o| &mut o.risk.dcpa_m),
            ("tcpa_s", |o| &mut o.risk.tcpa_s),
        ],
    ),
];

/// Refuses the search options a plan among traffic does not apply (so that no face lets
/// them pass silently): a time limit, a stored-state or memory budget (its expansion budget
/// and cancellation apply), the heuristic inflation ε ≠ 1 and the anytime search (the
/// safe-interval search is optimal over its intervals, not inflated).
///
/// ```
/// use usv_engine::PlanOptions;
/// use usv_engine::traffic::check_plan_options;
/// assert!(check_plan_options(&PlanOptions::default()).is_ok());
/// let timed = PlanOptions { time_limit_s: Some(1.0), ..PlanOptions::default() };
/// assert!(check_plan_options(&timed).unwrap_err().to_string().contains("time limit"));
/// ```
pub fn check_plan_options(options: &crate::PlanOptions) -> crate::Result<()> {
    use crate::{Error, Field};
    if let Some(t) = options.time_limit_s {
        return Err(Error::InvalidValue {
            field: Field::TimeLimit,
            value: t.to_string(),
            reason: "not applied by the search among traffic (use the expansion budget)",
        });
    }
    if options.epsilon != 1.0 || options.anytime {
        return Err(Error::InvalidValue {
            field: Field::Epsilon,
            value: options.epsilon.to_string(),
            reason: "the search among traffic is not inflated nor anytime: ε must be 1",
        });
    }
    for (field, budget) in [
        (Field::MaxStates, options.max_states),
        (Field::MaxMemory, options.max_memory_mib),
    ] {
        if let Some(b) = budget {
            return Err(Error::InvalidValue {
                field,
                value: b.to_string(),
                reason: "not applied by the search among traffic (use the expansion budget)",
            });
        }
    }
    Ok(())
}
