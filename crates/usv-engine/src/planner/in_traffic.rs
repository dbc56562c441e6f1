//! Planning among traffic: the time-aware search (SIPP over the lattice) with the targets
//! as time-dependent obstacles and the COLREGs as soft costs.

use serde::Serialize;

use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::search::{Edge, SippConfig, SippSearch, TimeObstacles};

use super::{MapPose, PathStep, PlannedPath, Planner, default_goal_tolerance_m};
use crate::error::{Error, Field, Result};
use crate::options::{PlanOptions, validate_pose};
use crate::traffic::broad_phase::{FarTest, HullBound, MotionBound};
use crate::traffic::colregs::classify_with;
use crate::traffic::predict::{PredictedTarget, hull_capsule};
use crate::traffic::rules::{RuledMove, RuledTarget};
use crate::traffic::spacetime::{FramedTarget, OwnMotion, Swept, primitive_clear, rest_clear};
use crate::traffic::{ShipState, Traffic, TrafficError, TrafficOptions, TrafficProblem};
use usv_lattice::primitive::Pose;
use usv_lattice::search::{GoalQuery, HeuristicCache, Query};

/// One target as the plan saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetSeen {
    /// Its id.
    pub id: String,
    /// Its encounter with us at the start (`head_on`, `crossing_give_way`, ...).
    pub encounter: &'static str,
    /// The least distance between our hull and its hull along the plan's poses, as
    /// predicted (no uncertainty, no passing distance) (m).
    pub min_separation_m: f64,
    /// When that is (s from the start).
    pub min_separation_t_s: f64,
}

/// What a plan among traffic considered.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrafficSummary {
    /// The traffic clock at the plan's start (s).
    pub start_time_s: f64,
    /// Each target.
    pub targets: Vec<TargetSeen>,
    /// The least of the targets' separations (m; none without targets).
    pub min_separation_m: Option<f64>,
    /// Time spent waiting at rest (s).
    pub waited_s: f64,
    /// `Some(seconds)` when the search found no path and the plan starts with the straight
    /// braking fallback (see [`crate::BRAKING_STEP`]): how long it brakes (all such steps).
    pub braking_s: Option<f64>,
}

/// A plan among traffic and what it considered.
#[derive(Debug, Clone, PartialEq)]
pub struct TrafficPath {
    /// The path (its poses' `t_s` include the waits).
    pub path: PlannedPath,
    /// The traffic considered.
    pub traffic: TrafficSummary,
}

/// The targets as the search asks for them.
struct Moving<'a> {
    planner: &'a Planner,
    footprint: &'a Footprint,
    targets: Vec<RuledTarget<'a>>,
    options: &'a TrafficOptions,
    /// Per primitive: a circle (centre relative to the start point, radius) holding the
    /// hull all along it, for a quick far-away test.
    bounds: Vec<((f64, f64), f64)>,
    /// Per primitive: the move as the soft costs price it.
    moves: Vec<RuledMove>,
    /// Per primitive: the circle of the broad phase.
    hull_bounds: Vec<MotionBound>,
    /// The broad phase's circle at rest.
    rest_bound: HullBound,
    /// Per target (in order): its broad phase, if it has one.
    far: Vec<Option<FarTest>>,
}

/// A circle around every hull point along `poses` (the chord motion's bound of
/// [`crate::traffic::spacetime`], with a generous allowance for the arcs between poses).
fn primitive_bound(poses: &[usv_lattice::primitive::Pose], reach: f64) -> ((f64, f64), f64) {
    let n = poses.len();
    if n == 0 {
        return ((0.0, 0.0), reach);
    }
    let (lo, hi) = poses.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p.x_m), lo[1].min(p.y_m)],
                [hi[0].max(p.x_m), hi[1].max(p.y_m)],
            )
        },
    );
    let c = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
    let step = poses
        .windows(2)
        .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
        .fold(0.0, f64::max);
    let r = poses
        .iter()
        .map(|p| (p.x_m - c.0).hypot(p.y_m - c.1))
        .fold(0.0, f64::max);
    (c, r + reach + step + 1e-6)
}

impl Moving<'_> {
    fn offset(&self, col: i32, row: i32) -> (f64, f64) {
        let r = self.planner.lattice.resolution_m();
        (f64::from(col) * r, f64::from(row) * r)
    }
}

impl TimeObstacles for Moving<'_> {
    fn edge_clear(&self, col: i32, row: i32, edge: &Edge, depart_s: f64) -> bool {
        let p = &self.planner.set.primitives[edge.primitive as usize];
        let own = OwnMotion {
            poses: &p.poses,
            offset: self.offset(col, row),
            depart_s,
            footprint: self.footprint,
        };
        let ((cx, cy), radius) = self.bounds[edge.primitive as usize];
        let centre = (own.offset.0 + cx, own.offset.1 + cy);
        let end_s = depart_s + p.duration_s.max(p.poses.last().map_or(0.0, |q| q.t_s));
        let hb = &self.hull_bounds[edge.primitive as usize];
        let mut capsules = Vec::new();
        let mut hull = Vec::new();
        self.targets.iter().zip(&self.far).all(|(t, far)| {
            // Far by the broad phase implies clear by the exact test (broad_phase's doc).
            let near = match far {
                Some(f) => hb.near_pieces(f, own.offset, depart_s, end_s),
                None => u32::MAX,
            };
            if near == 0 {
                return true;
            }
            t.framed.capsules_over(depart_s, end_s, &mut capsules);
            if capsules
                .iter()
                .all(|c| c.distance_to_point(centre) > radius)
            {
                return true;
            }
            // A near piece's middle pose that overlaps the region at its instant: the move
            // collides, which the exact test (sound) answers too, after more work.
            for k in (0..hb.pieces.len()).filter(|&k| k < 32 && near & (1 << k) != 0) {
                let q = &p.poses[hb.middle_pose(k)];
                let (s, c) = q.heading_rad.sin_cos();
                let (x, y) = (own.offset.0 + q.x_m, own.offset.1 + q.y_m);
                hull.clear();
                hull.extend(
                    self.footprint
                        .vertices()
                        .iter()
                        .map(|&[u, v]| (x + c * u - s * v, y + s * u + c * v)),
                );
                if t.framed
                    .capsule_at(depart_s + q.t_s)
                    .signed_clearance(&hull)
                    < -1e-6
                {
                    return false;
                }
            }
            primitive_clear(&own, &t.framed)
        })
    }

    fn rest_clear(&self, col: i32, row: i32, local: u16, t0_s: f64, t1_s: f64) -> bool {
        let l = &self.planner.lattice;
        let heading = l
            .headings()
            .angle_rad(usize::from(l.local_state(local).heading));
        let at = self.offset(col, row);
        let rb = self.rest_bound;
        let centre = (at.0 + rb.centre.0, at.1 + rb.centre.1);
        self.targets.iter().zip(&self.far).all(|(t, far)| {
            far.is_some_and(|f| f.far(centre, rb.radius_m, t0_s, t1_s))
                || rest_clear(self.footprint, at, heading, t0_s, t1_s, &t.framed)
        })
    }

    fn edge_penalty(&self, col: i32, row: i32, edge: &Edge, depart_s: f64) -> f64 {
        self.moves[edge.primitive as usize].penalty(
            self.offset(col, row),
            depart_s,
            &self.targets,
            self.options,
        )
    }
}

impl Planner {
    /// Plans from `start` to `goal` among `traffic`, treated as its
    /// [`options`](Traffic::options) ask (passing distance, uncertainty, domain, COLREGs
    /// weights); the start is at `start_time_s` on the traffic clock. With no targets it is
    /// [`Planner::plan`], exactly.
    ///
    /// The search is SIPP over the lattice ([`usv_lattice::search::SippSearch`]): moves are
    /// checked against each target's predicted region with the sound space-time test
    /// ([`crate::traffic::spacetime`]), waits happen at rest, and the COLREGs and the ship
    /// domain add soft costs ([`crate::traffic::rules`]). Each encounter is classified at
    /// the start ([`crate::traffic::colregs`]) with our course the start heading when under
    /// way, else the bearing to the goal, at the set's top speed at least.
    ///
    /// When the search finds no path from a start under way, the plan brakes straight
    /// ahead first and plans on from there (see [`super::BRAKING_STEP`]), if that manoeuvre
    /// is clear; else the search's no-path error stands.
    ///
    /// A start inside a target's hard region is [`Error::StartInTargetRegion`]. The time
    /// budget of `options` is not applied to this search (its expansion budget and
    /// cancellation are).
    pub fn plan_in_traffic(
        &self,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
        options: &PlanOptions,
    ) -> Result<TrafficPath> {
        traffic.options.validate()?;
        if !(start_time_s.is_finite() && start_time_s.abs() <= crate::traffic::MAX_ABS_COORDINATE) {
            return Err(TrafficError::new(
                None,
                None,
                Some("start_time_s"),
                format!("{start_time_s} must be finite"),
                TrafficProblem::InvalidValue,
            )
            .into());
        }
        if traffic.is_empty() {
            return self.search_in_traffic(start, goal, traffic, start_time_s, options);
        }
        let started = std::time::Instant::now();
        match self.search_in_traffic(start, goal, traffic, start_time_s, options) {
            Err(e) if e.kind() == crate::ErrorKind::NoPath => self
                .brake_then_plan(start, goal, traffic, start_time_s, options)
                .map(|mut p| {
                    // the whole call: the search that found nothing, and the plan after
                    p.path.planning_time_s = started.elapsed().as_secs_f64();
                    p.path.expansions += e.expansions().unwrap_or(0);
                    p
                })
                .ok_or(e),
            other => other,
        }
    }

    /// The straight braking fallback (module `braking`): brake, then plan on from there
    /// (braking again if that finds no path). `None` when the manoeuvre does not exist, is
    /// not clear, or no plan follows it.
    fn brake_then_plan(
        &self,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
        options: &PlanOptions,
    ) -> Option<TrafficPath> {
        let footprint = Footprint::new(&self.set.spec.footprint).ok()?;
        let s = self.to_lattice(start);
        let braking = self.braking_from(s.x_m, s.y_m, s.heading_rad, start.speed_m_s)?;
        let targets = self.framed_targets(traffic, start_time_s);
        if !self.braking_clear(&braking, &footprint, &targets) {
            return None;
        }
        let (mut poses, step) = self.braking_in_map(&braking, start);
        let last = *braking.poses.last()?;
        let (x, y, heading) = self.to_map(last.x_m, last.y_m, last.heading_rad);
        let end = MapPose {
            x_m: x,
            y_m: y,
            heading_rad: heading,
            speed_m_s: last.speed_m_s,
        };
        let t_b = braking.duration_s;
        // The prediction is still the one made at the start: its uncertainty keeps growing
        // from there, not afresh from the end of the braking.
        let u = traffic.options.uncertainty;
        let later = Traffic {
            options: TrafficOptions {
                uncertainty: crate::traffic::predict::Uncertainty {
                    base_m: u.base_m + u.growth_m_per_s * t_b,
                    ..u
                },
                ..traffic.options.clone()
            },
            ..traffic.clone()
        };
        let next = self
            .plan_in_traffic(&end, goal, &later, start_time_s + t_b, options)
            .ok()?;
        let rest = next.path;
        poses.extend(rest.poses.iter().skip(1).map(|q| Pose {
            t_s: q.t_s + t_b,
            ..*q
        }));
        let mut steps = vec![step];
        steps.extend(rest.steps.iter().map(|st| PathStep {
            start_t_s: st.start_t_s + t_b,
            ..*st
        }));
        let seen = seen_targets(
            &footprint,
            &poses,
            traffic,
            start_time_s,
            &targets_encounters(&next.traffic),
        );
        let min_separation_m = seen.iter().map(|s| s.min_separation_m).reduce(f64::min);
        Some(TrafficPath {
            path: PlannedPath {
                duration_s: poses.last().map_or(0.0, |p| p.t_s),
                poses,
                steps,
                cost: t_b + rest.cost,
                length_m: braking.length_m + rest.length_m,
                start_snap_m: [0.0, 0.0],
                ..rest
            },
            traffic: TrafficSummary {
                start_time_s,
                targets: seen,
                min_separation_m,
                waited_s: next.traffic.waited_s,
                braking_s: Some(t_b + next.traffic.braking_s.unwrap_or(0.0)),
            },
        })
    }

    /// Each target's prediction in the lattice frame.
    fn framed_targets<'a>(&self, traffic: &'a Traffic, start_time_s: f64) -> Vec<FramedTarget<'a>> {
        let yaw = self.obstacles.map().origin().yaw_rad;
        let o = self.to_lattice(&MapPose::at_rest(0.0, 0.0, 0.0));
        let traffic_options = &traffic.options;
        traffic
            .targets
            .iter()
            .map(|target| {
                FramedTarget::new(
                    PredictedTarget {
                        target,
                        start_time_s,
                        clearance_m: traffic_options.min_passing_distance_m,
                        uncertainty: traffic_options.uncertainty,
                    },
                    (-o.x_m, -o.y_m),
                    yaw,
                )
            })
            .collect()
    }

    /// The search among traffic itself (no fallback).
    fn search_in_traffic(
        &self,
        start: &MapPose,
        goal: &MapPose,
        traffic: &Traffic,
        start_time_s: f64,
        options: &PlanOptions,
    ) -> Result<TrafficPath> {
        let traffic_options = &traffic.options;
        if traffic.is_empty() {
            let path = self.plan(start, goal, options)?;
            return Ok(TrafficPath {
                path,
                traffic: TrafficSummary {
                    start_time_s,
                    targets: Vec::new(),
                    min_separation_m: None,
                    waited_s: 0.0,
                    braking_s: None,
                },
            });
        }
        options.validate()?;
        validate_pose(Field::Start, start)?;
        validate_pose(Field::Goal, goal)?;
        let footprint = Footprint::new(&self.set.spec.footprint)?;
        let map = self.obstacles.map();
        let yaw = map.origin().yaw_rad;
        // The lattice frame is the map frame rotated by the map's yaw and shifted.
        let o = self.to_lattice(&MapPose::at_rest(0.0, 0.0, 0.0));
        let shift = (-o.x_m, -o.y_m);
        let top_speed = self.lattice.speeds().iter().copied().fold(0.0, f64::max);
        let own = ShipState {
            x_m: start.x_m,
            y_m: start.y_m,
            course_rad: if start.speed_m_s > 0.0 {
                start.heading_rad
            } else {
                (goal.y_m - start.y_m).atan2(goal.x_m - start.x_m)
            },
            speed_m_s: start.speed_m_s.max(top_speed),
        };
        let targets: Vec<RuledTarget<'_>> = traffic
            .targets
            .iter()
            .map(|target| {
                let predicted = PredictedTarget {
                    target,
                    start_time_s,
                    clearance_m: traffic_options.min_passing_distance_m,
                    uncertainty: traffic_options.uncertainty,
                };
                RuledTarget {
                    framed: FramedTarget::new(predicted, shift, yaw),
                    encounter: classify_with(
                        &own,
                        &target.state_at(start_time_s),
                        &traffic_options.risk,
                    ),
                }
            })
            .collect();
        // The start's hull against each region at t = 0.
        let s = self.to_lattice(start);
        let hull: Vec<(f64, f64)> = footprint
            .placed(s.x_m, s.y_m, s.heading_rad)
            .iter()
            .map(|v| (v[0], v[1]))
            .collect();
        for t in &targets {
            if t.framed.capsule_at(0.0).signed_clearance(&hull) <= 0.0 {
                return Err(Error::StartInTargetRegion {
                    target: t.framed.target.target.id.clone(),
                    clearance_m: traffic_options.min_passing_distance_m,
                });
            }
        }
        let reach = footprint.reach_m();
        let moving = Moving {
            planner: self,
            footprint: &footprint,
            options: traffic_options,
            bounds: self
                .set
                .primitives
                .iter()
                .map(|p| primitive_bound(&p.poses, reach))
                .collect(),
            moves: self
                .set
                .primitives
                .iter()
                .map(|p| RuledMove::of(&p.poses))
                .collect(),
            hull_bounds: self
                .set
                .primitives
                .iter()
                .map(|p| MotionBound::of(&p.poses, &footprint))
                .collect(),
            rest_bound: HullBound::at_rest(&footprint),
            far: targets.iter().map(|t| FarTest::of(&t.framed)).collect(),
            targets,
        };
        let query = Query {
            start: s,
            goal: GoalQuery {
                pose: self.to_lattice(goal),
                position_tolerance_m: options
                    .goal_tolerance_m
                    .unwrap_or_else(|| default_goal_tolerance_m(&self.set)),
                heading_tolerance_rad: options.goal_heading_tolerance_rad,
            },
        };
        let config = SippConfig {
            wait_step_s: traffic_options.wait_step_s,
            max_wait_s: traffic_options.max_wait_s,
            max_expansions: options.max_expansions,
            cancel: options.cancel.clone(),
            use_table: true,
            exact_under_way: traffic_options.exact_under_way,
        };
        let search = SippSearch::new(&self.lattice, &self.obstacles, self.free_space.as_deref());
        let timed = match self.cache.try_lock() {
            Ok(mut cache) => search.plan(&query, &config, &moving, &mut cache)?,
            Err(_) => search.plan(&query, &config, &moving, &mut HeuristicCache::new(1))?,
        };
        let mut path = self.path_of(&timed.plan, start, goal);
        path.poses = timed
            .samples(&self.set)
            .iter()
            .map(|q| {
                let (x, y, heading) = self.to_map(q.x_m, q.y_m, q.heading_rad);
                usv_lattice::primitive::Pose {
                    x_m: x,
                    y_m: y,
                    heading_rad: heading,
                    ..*q
                }
            })
            .collect();
        let mut waited = 0.0;
        let mut clock = 0.0;
        for (step, &d) in path.steps.iter_mut().zip(&timed.departures_s) {
            waited += d - clock;
            step.start_t_s = d;
            clock = d + step.duration_s;
        }
        path.duration_s = path.poses.last().map_or(0.0, |p| p.t_s);
        let encounters: Vec<&'static str> =
            moving.targets.iter().map(|t| t.encounter.name()).collect();
        let seen = seen_targets(&footprint, &path.poses, traffic, start_time_s, &encounters);
        let min_separation_m = seen.iter().map(|s| s.min_separation_m).reduce(f64::min);
        Ok(TrafficPath {
            path,
            traffic: TrafficSummary {
                start_time_s,
                targets: seen,
                min_separation_m,
                waited_s: waited,
                braking_s: None,
            },
        })
    }
}

/// The encounters of a summary's targets, in order.
fn targets_encounters(summary: &TrafficSummary) -> Vec<&'static str> {
    summary.targets.iter().map(|t| t.encounter).collect()
}

/// Each target's least hull-to-hull distance along `poses` as predicted (no uncertainty,
/// no passing distance), with the encounter named in `encounters` (in order).
fn seen_targets(
    footprint: &Footprint,
    poses: &[usv_lattice::primitive::Pose],
    traffic: &Traffic,
    start_time_s: f64,
    encounters: &[&'static str],
) -> Vec<TargetSeen> {
    traffic
        .targets
        .iter()
        .zip(encounters)
        .map(|(target, &encounter)| {
            let (mut best, mut at) = (f64::INFINITY, 0.0);
            for q in poses {
                let ours: Vec<(f64, f64)> = footprint
                    .placed(q.x_m, q.y_m, q.heading_rad)
                    .iter()
                    .map(|v| (v[0], v[1]))
                    .collect();
                let theirs = target.state_at(start_time_s + q.t_s);
                let d = hull_capsule(target.length_m, target.beam_m, &theirs, 0.0)
                    .distance_to_polygon(&ours);
                if d < best {
                    (best, at) = (d, q.t_s);
                }
            }
            TargetSeen {
                id: target.id.clone(),
                encounter,
                min_separation_m: best,
                min_separation_t_s: at,
            }
        })
        .collect()
}
