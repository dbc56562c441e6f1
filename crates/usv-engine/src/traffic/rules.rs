//! The COLREGs costs of one move (rules 13–17), which make the compliant plan the cheapest:
//!
//! - give-way vessel (crossing give-way, overtaking): time spent ahead of the target's bow
//!   costs ([`TrafficOptions::cross_ahead_weight`]): pass astern;
//! - head-on: time on the target's starboard side costs
//!   ([`TrafficOptions::head_on_starboard_weight`]): pass port to port;
//! - give-way and head-on: course altered to port costs
//!   ([`TrafficOptions::port_turn_weight`]): alter to starboard;
//! - stand-on vessel (crossing stand-on, being overtaken): any course or speed change costs
//!   ([`TrafficOptions::stand_on_weight`]): keep course and speed, until the other vessel is
//!   seen not to act (rule 17(a)(ii)): the prediction is that it never does, so within
//!   [`TrafficOptions::stand_on_free_range_m`] (300 m, the compliance score's stage 3) a
//!   change is free, except, crossing, a turn to port (rule 17(c), the port-turn weight);
//! - every target: time in its ship domain costs ([`TrafficOptions::domain_weight`]), so a
//!   plan that acts early and wide (readily apparent, rule 8) is cheaper than one that
//!   shaves the domain; the lattice's heading step (22.5° for the shipped set) makes every
//!   alteration a large one.
//!
//! The rules' costs apply within [`TrafficOptions::rules_range_m`] of the target and while the
//! range closes (our velocity against its: once it opens, the encounter is past, and a
//! return to the original course is no port turn to avoid); the domain's apply everywhere.
//! All are ≥ 0, so the static heuristic stays admissible.

use usv_lattice::primitive::Pose;

use super::TrafficOptions;
use super::colregs::Encounter;
use super::geometry::{Point, norm};
use super::spacetime::FramedTarget;

/// A target with its encounter (classified once, at the plan's start).
#[derive(Debug, Clone, Copy)]
pub struct RuledTarget<'a> {
    /// The target, in the search's frame.
    pub framed: FramedTarget<'a>,
    /// Its encounter with us.
    pub encounter: Encounter,
}

/// One instant of a move as the rules see it: our reference point and our velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MoveSample {
    x_m: f64,
    y_m: f64,
    t_s: f64,
    velocity: Point,
}

/// A primitive as the rules price it: its poses about a second apart (and its last), its
/// course and speed change, and a circle holding its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct RuledMove {
    samples: Vec<MoveSample>,
    turn_rad: f64,
    speed_change_m_s: f64,
    centre: Point,
    radius_m: f64,
}

impl RuledMove {
    /// The move along `poses` (relative to its start lattice point).
    pub fn of(poses: &[Pose]) -> Self {
        let mut samples: Vec<MoveSample> = Vec::new();
        let sample = |p: &Pose| MoveSample {
            x_m: p.x_m,
            y_m: p.y_m,
            t_s: p.t_s,
            velocity: (
                p.speed_m_s * p.heading_rad.cos(),
                p.speed_m_s * p.heading_rad.sin(),
            ),
        };
        for p in poses {
            if samples.last().is_none_or(|q| p.t_s - q.t_s >= 1.0) {
                samples.push(sample(p));
            }
        }
        if let (Some(last), Some(kept)) = (poses.last(), samples.last())
            && last.t_s > kept.t_s
        {
            samples.push(sample(last));
        }
        let (turn_rad, speed_change_m_s) = match (poses.first(), poses.last()) {
            (Some(a), Some(b)) => (b.heading_rad - a.heading_rad, b.speed_m_s - a.speed_m_s),
            _ => (0.0, 0.0),
        };
        let n = samples.len().max(1) as f64;
        let centre = (
            samples.iter().map(|q| q.x_m).sum::<f64>() / n,
            samples.iter().map(|q| q.y_m).sum::<f64>() / n,
        );
        let radius_m = samples
            .iter()
            .map(|q| norm(q.x_m - centre.0, q.y_m - centre.1))
            .fold(0.0, f64::max);
        Self {
            samples,
            turn_rad,
            speed_change_m_s,
            centre,
            radius_m,
        }
    }

    /// The soft cost (s) of sailing this move from the lattice point at `offset`, departing
    /// at `depart_s`, among `targets`.
    pub fn penalty(
        &self,
        offset: Point,
        depart_s: f64,
        targets: &[RuledTarget<'_>],
        options: &TrafficOptions,
    ) -> f64 {
        let Some(first) = self.samples.first() else {
            return 0.0;
        };
        let span_s = self.samples.last().map_or(0.0, |q| q.t_s - first.t_s);
        let range2 = options.rules_range_m * options.rules_range_m;
        let mut cost = 0.0;
        for rt in targets {
            let target = rt.framed.target.target;
            let length = target.length_m;
            let at_depart = rt.framed.placed(depart_s).state;
            // The nearest any sample can come to the target during the move.
            let nearest = norm(
                offset.0 + self.centre.0 - at_depart.x_m,
                offset.1 + self.centre.1 - at_depart.y_m,
            ) - self.radius_m
                - rt.framed.target.max_speed_m_s() * span_s;
            let in_rules_range = nearest <= options.rules_range_m;
            if !in_rules_range && nearest > options.domain.reach_m(length) {
                continue;
            }
            // Beyond this (squared, padded far above rounding) a sample is outside the
            // domain: its ellipse is not evaluated (it would add nothing).
            let domain2 = (options.domain.bounding_radius_m(length) * (1.0 + 1e-9)).powi(2);
            for (k, q) in self.samples.iter().enumerate() {
                let placed = rt.framed.placed(depart_s + q.t_s);
                let s = placed.state;
                let (dx, dy) = (q.x_m + offset.0 - s.x_m, q.y_m + offset.1 - s.y_m);
                let d2 = dx * dx + dy * dy;
                let in_domain_reach = d2 < domain2;
                let in_range = in_rules_range && d2 <= range2;
                if !in_domain_reach && !in_range {
                    continue;
                }
                let (c, sn) = placed.course;
                let along = dx * c + dy * sn;
                // Positive to the target's port.
                let across = -dx * sn + dy * c;
                let dt = if k == 0 {
                    0.0
                } else {
                    q.t_s - self.samples[k - 1].t_s
                };
                if in_domain_reach {
                    let rho = options.domain.normalised_radius(length, along, across);
                    if rho < 1.0 {
                        cost += options.domain_weight * dt * (1.0 - rho * rho);
                    }
                }
                if !in_range {
                    continue;
                }
                let (tvx, tvy) = (s.speed_m_s * c, s.speed_m_s * sn);
                let closing = dx * (q.velocity.0 - tvx) + dy * (q.velocity.1 - tvy) < 0.0;
                if !closing {
                    continue;
                }
                if k == 0 {
                    cost += match rt.encounter {
                        // Counter-clockwise is to port.
                        Encounter::HeadOn | Encounter::CrossingGiveWay | Encounter::Overtaking => {
                            options.port_turn_weight * self.turn_rad.max(0.0)
                        }
                        // Rule 17(a)(i): keep course and speed, until the give-way vessel
                        // is seen not to act (17(a)(ii)); the prediction is that it does
                        // not, so inside `stand_on_free_range_m` a change is free, but for a
                        // crossing not to port towards it (17(c): it is on our port side).
                        Encounter::CrossingStandOn | Encounter::BeingOvertaken
                            if d2 > options.stand_on_free_range_m.powi(2) =>
                        {
                            options.stand_on_weight
                                * (self.turn_rad.abs() + self.speed_change_m_s.abs())
                        }
                        Encounter::CrossingStandOn => {
                            options.port_turn_weight * self.turn_rad.max(0.0)
                        }
                        Encounter::BeingOvertaken => 0.0,
                        Encounter::NoRisk => 0.0,
                    };
                }
                match rt.encounter {
                    Encounter::CrossingGiveWay | Encounter::Overtaking => {
                        let half_width =
                            0.5 * (options.domain.starboard_l + options.domain.port_l) * length;
                        if along > 0.0 && across.abs() < half_width {
                            cost += options.cross_ahead_weight * dt;
                        }
                    }
                    Encounter::HeadOn if across < 0.0 => {
                        cost += options.head_on_starboard_weight * dt;
                    }
                    _ => {}
                }
            }
        }
        cost
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use super::*;
    use crate::traffic::predict::{PredictedTarget, Uncertainty};
    use crate::traffic::{Target, TargetMotion};

    /// Ten seconds northwards at 4 m/s from the origin, the heading turning by `turn_rad`.
    fn turning(turn_rad: f64) -> RuledMove {
        let (mut x, mut y) = (0.0, 0.0);
        let poses: Vec<Pose> = (0..=10)
            .map(|k| {
                let heading = FRAC_PI_2 + turn_rad * f64::from(k) / 10.0;
                let pose = Pose::from_array([x, y, heading, 0.0, 4.0, f64::from(k)]);
                (x, y) = (x + 4.0 * heading.cos(), y + 4.0 * heading.sin());
                pose
            })
            .collect();
        RuledMove::of(&poses)
    }

    /// A southbound target a metre west of our track, at `y_m`.
    fn southbound(y_m: f64) -> Target {
        Target {
            id: "T".into(),
            length_m: 30.0,
            beam_m: 10.0,
            motion: TargetMotion::ConstantVelocity {
                x_m: -1.0,
                y_m,
                course_rad: -FRAC_PI_2,
                speed_m_s: 4.0,
            },
        }
    }

    fn penalty(m: &RuledMove, target: &Target, encounter: Encounter) -> f64 {
        penalty_with(m, target, encounter, &TrafficOptions::default())
    }

    fn penalty_with(
        m: &RuledMove,
        target: &Target,
        encounter: Encounter,
        options: &TrafficOptions,
    ) -> f64 {
        let framed = FramedTarget::new(
            PredictedTarget {
                target,
                start_time_s: 0.0,
                clearance_m: 0.0,
                uncertainty: Uncertainty::default(),
            },
            (0.0, 0.0),
            0.0,
        );
        let targets = [RuledTarget { framed, encounter }];
        m.penalty((0.0, 0.0), 0.0, &targets, options)
    }

    /// Rule 17: the stand-on vessel keeps course and speed while the range closes beyond
    /// `stand_on_free_range_m`; closer in (the give-way vessel, predicted not to act, has
    /// failed to) it may act, but a crossing stand-on vessel not to port.
    #[test]
    fn a_stand_on_change_costs_until_the_free_range_and_a_port_turn_always() {
        // only the rules: no domain cost
        let o = TrafficOptions {
            domain_weight: 0.0,
            ..TrafficOptions::default()
        };
        let (port, starboard, straight) = (turning(0.4), turning(-0.4), turning(0.0));
        for encounter in [Encounter::CrossingStandOn, Encounter::BeingOvertaken] {
            // 450 m and closing: inside the rules' range, beyond the free range
            let mid = southbound(450.0);
            let want = o.stand_on_weight * 0.4;
            for turn in [&port, &starboard] {
                let p = penalty_with(turn, &mid, encounter, &o);
                assert!((p - want).abs() < 1e-9, "{encounter:?}: {p}");
            }
            assert_eq!(penalty_with(&straight, &mid, encounter, &o), 0.0);
            // 200 m: the give-way vessel has not acted; a starboard turn is free
            let close = southbound(200.0);
            assert_eq!(penalty_with(&starboard, &close, encounter, &o), 0.0);
            let p = penalty_with(&port, &close, encounter, &o);
            if encounter == Encounter::CrossingStandOn {
                assert!((p - o.port_turn_weight * 0.4).abs() < 1e-9, "{p}");
            } else {
                assert_eq!(p, 0.0);
            }
        }
        // the free range is an option: at 0 every change within the rules' range costs
        let strict = TrafficOptions {
            stand_on_free_range_m: 0.0,
            ..o.clone()
        };
        let p = penalty_with(
            &starboard,
            &southbound(200.0),
            Encounter::BeingOvertaken,
            &strict,
        );
        assert!((p - strict.stand_on_weight * 0.4).abs() < 1e-9, "{p}");
    }

    #[test]
    fn a_port_turn_costs_while_the_range_closes_and_not_once_it_opens() {
        let o = TrafficOptions::default();
        let (port, starboard) = (turning(0.4), turning(-0.4));
        // Head-on, 500 m ahead and closing: the port turn pays its weight and, for the
        // seconds it puts us west of the target (its starboard side), the head-on weight;
        // the starboard turn nothing (its port side, outside its domain).
        let ahead = southbound(500.0);
        let p = penalty(&port, &ahead, Encounter::HeadOn);
        let turn = o.port_turn_weight * 0.4;
        assert!(
            p > turn && p <= turn + o.head_on_starboard_weight * 10.0 + 1e-9,
            "{p}"
        );
        assert_eq!(penalty(&starboard, &ahead, Encounter::HeadOn), 0.0);
        // Passed: 200 m astern and opening: the same port turn (back to the old course) is
        // free.
        let astern = southbound(-200.0);
        assert_eq!(penalty(&port, &astern, Encounter::HeadOn), 0.0);
        // Beyond the rules' range and every domain: nothing, whatever the encounter.
        let far = southbound(5000.0);
        assert_eq!(penalty(&port, &far, Encounter::CrossingStandOn), 0.0);
    }
}
