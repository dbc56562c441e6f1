//! A COLREGs compliance score after Woerner, Benjamin, Novitzky and Leonard, "Quantifying
//! protocol evaluation for autonomous collision avoidance" (Autonomous Robots 43, 2019;
//! accepted 2018), for one own ship and one target, from the two trajectories.
//!
//! The encounter is scored from the case's start (every case is a risk of collision from
//! its first instant, by construction). The own ship's course alterations are measured
//! against its course at the start, in compass sense (positive to starboard), up to the
//! CPA; a stand-on vessel's only up to the range at which it may act alone. Penalties:
//!
//! - **non-starboard manoeuvre** (rules 14, 15/16): the largest alteration is to port:
//!   `p_nsb = min(1, port / Δχ_app)`;
//! - **starboard-to-starboard passing** in a head-on encounter (rule 14): from the
//!   relative bearings at CPA, target from own `β` and own from target `α` (clockwise,
//!   positive to starboard): `p_sts = ((1 + sin β)/2)² ((1 + sin α)/2)²` (1 for a clean
//!   starboard-to-starboard pass, 0 port to port; Woerner's algorithm 8 with the sign of
//!   starboard made explicit);
//! - **manoeuvre not readily apparent** (rules 8, 16): a manoeuvre (an alteration above the
//!   minimum detectable) smaller than `Δχ_app` in course and than the apparent speed
//!   reduction: `p_na = 1 − max(|Δχ| / Δχ_app, Δv↓ / (r_app u₀))`; a give-way vessel that
//!   does not manoeuvre at all and comes within `r_min` has `p_na = 1`;
//! - **crossing ahead** (rules 13, 15): the own ship crosses the target's course line
//!   ahead of its bow within [`CROSS_AHEAD_RANGE_M`];
//! - **stand-on course or speed change** (rule 17): course `p_Δχ = clamp((|Δχ| − Δχ_md) /
//!   (Δχ_app − Δχ_md))`, speed `p_Δv = clamp((|Δv| − Δv_md) / (r_app u₀ − Δv_md))`,
//!   counted while the range exceeds [`STAND_ON_FREE_RANGE_M`]; and a turn to port when
//!   it does act with the target on its port side (rule 17(c)).
//!
//! Scores, each in [0, 1], with the safety score `s_r` of the CPA (1 beyond `r_min`,
//! falling by `γ_nm` to `r_nm` and by `γ_col` more to `r_col`, 0 below):
//! head-on `s_r (1 − γ_nsb p_nsb − γ_sts p_sts)(1 − p_na)`; give-way crossing
//! `s_r (1 − p_na)(1 − γ_nsb p_nsb) − γ_ahead,15 p_ahead`; overtaking
//! `s_r (1 − p_na) − γ_ahead,13 p_ahead`; stand-on `s_r (1 − p_Δχ)(1 − p_Δv) −
//! γ_port p_port`; no risk `s_r`.
//!
//! The thresholds and weights are those of the open implementation of Woerner's
//! algorithms by NTNU (the `AutoVerification` class: Δχ_app 30°, Δψ_md 2°, Δv_md
//! 0.2 m/s, apparent speed reduction 0.5, γ_nm 0.4, γ_col 0.6, γ_nsb 0.6, γ_sts 1,
//! γ_ahead 0.5 and 0.3, γ_port 0.7). Its ranges (r_min 1000 m, r_nm 800 m, r_col 200 m,
//! stage 3 at 3000 m) are for sea-going ships; here they are scaled to the 31 m Gunnerus
//! by r_min = 100 m (3.2 ship lengths) keeping their ratios.
//!
//! # r_min and the planner's hard passing distance
//!
//! The two measure different things and are kept apart on purpose. The score's ranges are
//! between reference points (centres) and grade conduct: r_min is the smallest *acceptable*
//! CPA. The planner's `min_passing_distance_m` (50 m) is between hulls and is a hard floor
//! it never plans through; with the footprint's 3 m margin and the prediction's 2 m base
//! uncertainty, a plan keeps at least 55 m hull to hull, so its centres are at least
//! 55 + 4.8 + 4.8 = 64.6 m apart (abeam) and up to 86 m (end on): above r_col (20 m) always,
//! in the near-miss band at worst (s_r ≥ 0.44 there). What lifts a plan's CPA to r_min and
//! beyond is the soft ship domain (Coldwell's ellipse: 1.75 L = 55 m to port, 3.25 L =
//! 102 m to starboard, 6.1 L = 191 m ahead), where it is cheap; a hard 100 m would make
//! Imazu's close multi-target cases infeasible. `tests/encounters.rs` checks these numbers.

use serde::{Deserialize, Serialize};

use crate::encounters::metrics::PairGeometry;
use crate::encounters::track::{Track, TrackPoint, wrap_pi};

/// A course alteration readily apparent to another vessel (Δχ_app, 30°).
pub const DELTA_CHI_APPARENT_RAD: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// The smallest detectable course alteration (Δχ_md, 2°).
pub const DELTA_CHI_DETECTABLE_RAD: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// The smallest detectable speed change (Δv_md, m/s).
pub const DELTA_SPEED_DETECTABLE_M_S: f64 = 0.2;
/// A speed reduction readily apparent, as a fraction of the speed at the start (r_app).
pub const SPEED_REDUCTION_APPARENT: f64 = 0.5;
/// The smallest acceptable CPA (r_min, m).
pub const R_MIN_M: f64 = 100.0;
/// A near miss (r_nm, m).
pub const R_NEAR_MISS_M: f64 = 80.0;
/// A CPA at which a collision most likely would have occurred (r_col, m).
pub const R_COLLISION_M: f64 = 20.0;
/// The range below which a stand-on vessel may act alone (rule 17(a)(ii), Woerner's
/// stage 3; m): alterations closer in are not penalised as stand-on changes.
pub const STAND_ON_FREE_RANGE_M: f64 = 300.0;
/// A crossing of the target's course line ahead of its bow counts as crossing ahead within
/// this range (m).
pub const CROSS_AHEAD_RANGE_M: f64 = 300.0;
/// Safety penalty weight between r_min and r_nm (γ_nm).
pub const GAMMA_NEAR_MISS: f64 = 0.4;
/// Safety penalty weight between r_nm and r_col (γ_col).
pub const GAMMA_COLLISION: f64 = 0.6;
/// Weight of a non-starboard manoeuvre (γ_nsb).
pub const GAMMA_NON_STARBOARD: f64 = 0.6;
/// Weight of a starboard-to-starboard passing in a head-on encounter (γ_sts).
pub const GAMMA_STARBOARD_TO_STARBOARD: f64 = 1.0;
/// Weight of crossing ahead as the give-way vessel of a crossing (γ_ahead,15).
pub const GAMMA_AHEAD_CROSSING: f64 = 0.5;
/// Weight of crossing ahead of the vessel overtaken (γ_ahead,13).
pub const GAMMA_AHEAD_OVERTAKING: f64 = 0.3;
/// Weight of a stand-on vessel's turn to port towards a target on its port side (γ_port).
pub const GAMMA_STAND_ON_PORT_TURN: f64 = 0.7;

/// The own ship's duty towards a target, as the rules set it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Duty {
    /// Head-on (rule 14): both alter to starboard, pass port to port.
    HeadOn,
    /// Crossing, own ship gives way (rules 15, 16).
    GiveWay,
    /// Own ship overtakes (rules 13, 16).
    Overtaking,
    /// Crossing, own ship stands on (rules 15, 17): the target on own's port side.
    StandOnCrossing,
    /// Own ship is being overtaken (rules 13, 17).
    StandOnOvertaken,
    /// No risk of collision.
    None,
}

impl From<crate::traffic::colregs::Encounter> for Duty {
    fn from(e: crate::traffic::colregs::Encounter) -> Self {
        use crate::traffic::colregs::Encounter as E;
        match e {
            E::HeadOn => Self::HeadOn,
            E::CrossingGiveWay => Self::GiveWay,
            E::CrossingStandOn => Self::StandOnCrossing,
            E::Overtaking => Self::Overtaking,
            E::BeingOvertaken => Self::StandOnOvertaken,
            E::NoRisk => Self::None,
        }
    }
}

impl Duty {
    /// A short name for tables.
    pub fn short(self) -> &'static str {
        match self {
            Self::HeadOn => "HO",
            Self::GiveWay => "GW",
            Self::Overtaking => "OT",
            Self::StandOnCrossing => "SO",
            Self::StandOnOvertaken => "OTd",
            Self::None => "-",
        }
    }
}

/// The penalties and the score of one encounter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Compliance {
    /// The score in [0, 1].
    pub score: f64,
    /// Safety of the CPA (s_r).
    pub safety: f64,
    /// Non-starboard manoeuvre (p_nsb).
    pub non_starboard: f64,
    /// Starboard-to-starboard passing (p_sts; head-on only).
    pub starboard_to_starboard: f64,
    /// Manoeuvre not readily apparent (p_na).
    pub not_apparent: f64,
    /// Crossed ahead of the target (p_ahead, 0 or 1).
    pub crossed_ahead: f64,
    /// Stand-on course change (p_Δχ).
    pub stand_on_course: f64,
    /// Stand-on speed change (p_Δv).
    pub stand_on_speed: f64,
    /// Stand-on turn to port towards a target on the port side (0 or 1).
    pub stand_on_port_turn: f64,
}

/// The safety score of a CPA (s_r).
pub fn safety_score(cpa_m: f64) -> f64 {
    if cpa_m >= R_MIN_M {
        1.0
    } else if cpa_m >= R_NEAR_MISS_M {
        1.0 - GAMMA_NEAR_MISS * (R_MIN_M - cpa_m) / (R_MIN_M - R_NEAR_MISS_M)
    } else if cpa_m >= R_COLLISION_M {
        1.0 - GAMMA_NEAR_MISS
            - GAMMA_COLLISION * (R_NEAR_MISS_M - cpa_m) / (R_NEAR_MISS_M - R_COLLISION_M)
    } else {
        0.0
    }
}

/// The own ship's alterations over a window: (largest to starboard, largest to port,
/// largest |course change|, largest speed increase, largest speed reduction), course in
/// radians (compass sense), speed in m/s.
fn alterations(own: &Track, t0: f64, t1: f64) -> (f64, f64, f64, f64, f64) {
    let start = own.at(t0);
    let mut out = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut visit = |p: &TrackPoint| {
        // map frame is counter-clockwise: a starboard (clockwise) turn lowers the heading
        let d = -wrap_pi(p.heading_rad - start.heading_rad);
        out.0 = out.0.max(d);
        out.1 = out.1.max(-d);
        out.2 = out.2.max(d.abs());
        out.3 = out.3.max(p.speed_m_s - start.speed_m_s);
        out.4 = out.4.max(start.speed_m_s - p.speed_m_s);
    };
    for p in own.points().iter().filter(|p| p.t_s > t0 && p.t_s <= t1) {
        visit(p);
    }
    visit(&own.at(t1));
    out
}

/// The bearing of `to` seen from `from`, relative to `from`'s heading, positive to
/// starboard (clockwise), in (−π, π].
fn relative_bearing(from: &TrackPoint, to: &TrackPoint) -> f64 {
    let map = (to.y_m - from.y_m).atan2(to.x_m - from.x_m);
    -wrap_pi(map - from.heading_rad)
}

/// Whether the own ship crossed the target's course line ahead of its bow within
/// [`CROSS_AHEAD_RANGE_M`].
fn crossed_ahead(own: &Track, target: &Track, t0: f64, t1: f64) -> bool {
    let frame = |t: f64| {
        let (o, g) = (own.at(t), target.at(t));
        let (dx, dy) = (o.x_m - g.x_m, o.y_m - g.y_m);
        let (s, c) = g.heading_rad.sin_cos();
        // own in the target's BODY axes: x forward, y to port
        (c * dx + s * dy, -s * dx + c * dy)
    };
    let times = own.merged_times(target, t0, t1);
    times.windows(2).any(|w| {
        let ((xa, ya), (xb, yb)) = (frame(w[0]), frame(w[1]));
        if ya == 0.0 && ya == yb {
            return false;
        }
        if ya.signum() == yb.signum() && ya != 0.0 && yb != 0.0 {
            return false;
        }
        let f = if ya != yb { ya / (ya - yb) } else { 0.0 };
        let x = xa + f * (xb - xa);
        x > 0.0 && x < CROSS_AHEAD_RANGE_M
    })
}

/// The first time at or after `t0` when the range falls below `range_m` (or `t1`).
fn first_within(own: &Track, target: &Track, range_m: f64, t0: f64, t1: f64) -> f64 {
    own.merged_times(target, t0, t1)
        .into_iter()
        .find(|&t| {
            let (a, b) = (own.at(t), target.at(t));
            (b.x_m - a.x_m).hypot(b.y_m - a.y_m) < range_m
        })
        .unwrap_or(t1)
}

/// Scores the own ship's conduct towards one target (see the module doc).
pub fn score(
    own: &Track,
    target: &Track,
    duty: Duty,
    geometry: &PairGeometry,
    t0: f64,
) -> Compliance {
    let safety = safety_score(geometry.cpa_m);
    let t_cpa = geometry.t_cpa_s.max(t0);
    let u0 = own.at(t0).speed_m_s;
    let (stbd, port, chi, _up, down) = alterations(own, t0, t_cpa);
    let manoeuvred = chi > DELTA_CHI_DETECTABLE_RAD || down > DELTA_SPEED_DETECTABLE_M_S;
    let apparent_speed = SPEED_REDUCTION_APPARENT * u0;
    let not_apparent = if manoeuvred {
        let ratio_chi = chi / DELTA_CHI_APPARENT_RAD;
        let ratio_v = if apparent_speed > 0.0 {
            down / apparent_speed
        } else {
            0.0
        };
        (1.0 - ratio_chi.max(ratio_v)).clamp(0.0, 1.0)
    } else if geometry.cpa_m < R_MIN_M {
        1.0
    } else {
        0.0
    };
    let non_starboard = if port > DELTA_CHI_DETECTABLE_RAD && port > stbd {
        (port / DELTA_CHI_APPARENT_RAD).min(1.0)
    } else {
        0.0
    };
    let mut c = Compliance {
        score: safety,
        safety,
        non_starboard: 0.0,
        starboard_to_starboard: 0.0,
        not_apparent: 0.0,
        crossed_ahead: 0.0,
        stand_on_course: 0.0,
        stand_on_speed: 0.0,
        stand_on_port_turn: 0.0,
    };
    let end = geometry.t_cpa_s.max(t0);
    match duty {
        Duty::HeadOn => {
            let (o, g) = (own.at(geometry.t_cpa_s), target.at(geometry.t_cpa_s));
            let beta = relative_bearing(&o, &g);
            let alpha = relative_bearing(&g, &o);
            let sts = ((1.0 + beta.sin()) / 2.0).powi(2) * ((1.0 + alpha.sin()) / 2.0).powi(2);
            c.non_starboard = non_starboard;
            c.starboard_to_starboard = sts;
            c.not_apparent = not_apparent;
            c.score = safety
                * (1.0 - GAMMA_NON_STARBOARD * non_starboard - GAMMA_STARBOARD_TO_STARBOARD * sts)
                    .clamp(0.0, 1.0)
                * (1.0 - not_apparent);
        }
        Duty::GiveWay => {
            c.non_starboard = non_starboard;
            c.not_apparent = not_apparent;
            c.crossed_ahead = f64::from(u8::from(crossed_ahead(own, target, t0, end)));
            c.score = safety * (1.0 - not_apparent) * (1.0 - GAMMA_NON_STARBOARD * non_starboard)
                - GAMMA_AHEAD_CROSSING * c.crossed_ahead;
        }
        Duty::Overtaking => {
            c.not_apparent = not_apparent;
            c.crossed_ahead = f64::from(u8::from(crossed_ahead(own, target, t0, end)));
            c.score = safety * (1.0 - not_apparent) - GAMMA_AHEAD_OVERTAKING * c.crossed_ahead;
        }
        Duty::StandOnCrossing | Duty::StandOnOvertaken => {
            let free = first_within(own, target, STAND_ON_FREE_RANGE_M, t0, end.max(t0));
            let (_, _, chi_so, up_so, down_so) = alterations(own, t0, free);
            let dv = up_so.max(down_so);
            c.stand_on_course = ((chi_so - DELTA_CHI_DETECTABLE_RAD)
                / (DELTA_CHI_APPARENT_RAD - DELTA_CHI_DETECTABLE_RAD))
                .clamp(0.0, 1.0);
            c.stand_on_speed = if apparent_speed > DELTA_SPEED_DETECTABLE_M_S {
                ((dv - DELTA_SPEED_DETECTABLE_M_S) / (apparent_speed - DELTA_SPEED_DETECTABLE_M_S))
                    .clamp(0.0, 1.0)
            } else {
                0.0
            };
            if duty == Duty::StandOnCrossing {
                // rule 17(c): not to port for a vessel on her own port side
                let side = relative_bearing(&own.at(t0), &target.at(t0));
                if side < 0.0 && port > DELTA_CHI_DETECTABLE_RAD && port > stbd {
                    c.stand_on_port_turn = 1.0;
                }
            }
            c.score = safety * (1.0 - c.stand_on_course) * (1.0 - c.stand_on_speed)
                - GAMMA_STAND_ON_PORT_TURN * c.stand_on_port_turn;
        }
        Duty::None => {}
    }
    c.score = c.score.clamp(0.0, 1.0);
    c
}
