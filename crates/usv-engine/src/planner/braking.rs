//! The straight braking fallback of a plan among traffic.
//!
//! The shipped set changes speed between 2 and 4.5 m/s only on its diagonal end cells
//! (30, 30): a straight speed change at its 0.038 m/s² needs 215 m, 43 cells, beyond the
//! generator's 30 rings. So a vessel at cruise on a cardinal heading can slow down only after
//! a turn (125 m, 27.8 s) and a diagonal change (215 m, 66 s, 150 m sideways). When two
//! targets converge on it from abeam (Imazu 19 and 21) every such move runs into one of them
//! and the search finds no path. Braking straight ahead is then the seaman's answer.
//!
//! When the search among traffic finds no path from a start under way, the planner brakes
//! straight along the start heading to the next lower speed level, at the strongest average
//! deceleration the set's own speed changes between those levels ask for (so the path
//! follower is asked for nothing the set does not already ask), checks that manoeuvre
//! exactly against every target's hard region ([`crate::traffic::spacetime`], the same
//! sound test as the search's moves) and against the map (its swath), and plans on from its
//! end, at the later time. The plan is reported as such: its first step has the primitive
//! index [`BRAKING_STEP`] and the summary's `braking_s` says how long it brakes. It is not
//! optimal over the lattice with that move added, only a plan that keeps every hard
//! constraint.

use usv_lattice::primitive::Pose;
use usv_lattice::primitive::footprint::Footprint;
use usv_lattice::primitive::swath::swath;

use super::{MapPose, PathStep, Planner};
use crate::traffic::spacetime::{FramedTarget, OwnMotion, primitive_clear};

/// The primitive index of a path's straight braking step (no primitive of the set).
///
/// [`Planner::plan_in_traffic`] falls back to braking when its search finds no path from a
/// start under way: straight along the start heading to the next lower speed level, at the
/// strongest average deceleration of the set's own speed changes between those levels,
/// checked with the exact space-time test against every target and against the map, then
/// planning on from its end. Such a plan's first step has this index and its summary's
/// `braking_s` says how long it brakes; its expansions and planning time count every search
/// of the call.
///
/// ```
/// assert_eq!(usv_engine::BRAKING_STEP, u32::MAX);
/// ```
pub const BRAKING_STEP: u32 = u32::MAX;

/// Largest spacing of the braking manoeuvre's poses (m; the set's are ≤ a quarter cell).
const POSE_SPACING_M: f64 = 1.0;

/// A straight braking manoeuvre in the lattice frame.
pub(super) struct Braking {
    /// Its poses (lattice frame, `t_s` from its start).
    pub poses: Vec<Pose>,
    /// Its length (m).
    pub length_m: f64,
    /// Its duration (s).
    pub duration_s: f64,
}

impl Planner {
    /// The strongest average deceleration (m/s²) of the set's primitives from speed level
    /// `from` to `to` (a lower level), `None` when the set has none.
    fn set_deceleration(&self, from: f64, to: f64) -> Option<f64> {
        let speeds = &self.set.spec.speeds;
        self.set
            .primitives
            .iter()
            .filter(|p| {
                p.length_m > 0.0
                    && speeds.get(usize::from(p.start.speed)).map(|s| s.speed_m_s) == Some(from)
                    && speeds.get(usize::from(p.end.speed)).map(|s| s.speed_m_s) == Some(to)
            })
            .map(|p| (from * from - to * to) / (2.0 * p.length_m))
            .reduce(f64::max)
    }

    /// The straight braking manoeuvre from `start` (lattice frame, under way) to the next
    /// lower speed level, ending on a lattice point when one lies within 20 m beyond the
    /// braking distance (so that the plan from there starts where it ends), `None` when the
    /// start is not under way above the lowest level or the set has no such speed change.
    pub(super) fn braking_from(
        &self,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
        v0: f64,
    ) -> Option<Braking> {
        let levels: Vec<f64> = self.set.spec.speeds.iter().map(|s| s.speed_m_s).collect();
        // The level the start snaps to, and the next one below it (≥ 0: no reversing).
        let snapped = levels
            .iter()
            .copied()
            .min_by(|a, b| (a - v0).abs().total_cmp(&(b - v0).abs()))?;
        let v1 = levels
            .iter()
            .copied()
            .filter(|&v| v >= 0.0 && v < snapped)
            .reduce(f64::max)?;
        if !(v0.is_finite() && v0 > v1) {
            return None;
        }
        let a = self.set_deceleration(snapped, v1)?;
        let needed = (v0 * v0 - v1 * v1) / (2.0 * a);
        let (c, s) = (heading_rad.cos(), heading_rad.sin());
        let r = self.lattice.resolution_m();
        let on_lattice = |l: f64| {
            let (x, y) = (x_m + l * c, y_m + l * s);
            ((x / r).round() * r - x).hypot((y / r).round() * r - y) < 1e-3
        };
        let length_m = (0..=2000)
            .map(|k| needed + 0.01 * f64::from(k))
            .find(|&l| on_lattice(l))
            .unwrap_or(needed);
        // A longer stretch at the same speed change: a gentler deceleration.
        let a = (v0 * v0 - v1 * v1) / (2.0 * length_m);
        let duration_s = (v0 - v1) / a;
        let n = (length_m / POSE_SPACING_M).ceil().max(1.0) as usize;
        let poses = (0..=n)
            .map(|k| {
                let d = length_m * k as f64 / n as f64;
                let v = (v0 * v0 - 2.0 * a * d).max(v1 * v1).sqrt();
                let t = if k == n { duration_s } else { (v0 - v) / a };
                Pose {
                    x_m: x_m + d * c,
                    y_m: y_m + d * s,
                    heading_rad,
                    curvature_1_m: 0.0,
                    speed_m_s: if k == n { v1 } else { v },
                    t_s: t,
                }
            })
            .collect();
        Some(Braking {
            poses,
            length_m,
            duration_s,
        })
    }

    /// True when `braking` keeps clear of the map (its swath) and of every target's hard
    /// region (the exact space-time test) over its whole span.
    pub(super) fn braking_clear(
        &self,
        braking: &Braking,
        footprint: &Footprint,
        targets: &[FramedTarget<'_>],
    ) -> bool {
        let map = self.obstacles.map();
        let cells = swath(&braking.poses, footprint, map.resolution());
        if cells.iter().any(|&[i, j]| map.occupied(i, j)) {
            return false;
        }
        let own = OwnMotion {
            poses: &braking.poses,
            offset: (0.0, 0.0),
            depart_s: 0.0,
            footprint,
        };
        targets.iter().all(|t| primitive_clear(&own, t))
    }

    /// The braking manoeuvre's poses in the map frame and its step.
    pub(super) fn braking_in_map(
        &self,
        braking: &Braking,
        start: &MapPose,
    ) -> (Vec<Pose>, PathStep) {
        let poses = braking
            .poses
            .iter()
            .map(|q| {
                let (x, y, heading) = self.to_map(q.x_m, q.y_m, q.heading_rad);
                Pose {
                    x_m: x,
                    y_m: y,
                    heading_rad: heading,
                    ..*q
                }
            })
            .collect();
        let step = PathStep {
            primitive: BRAKING_STEP,
            start: *start,
            start_t_s: 0.0,
            duration_s: braking.duration_s,
            length_m: braking.length_m,
        };
        (poses, step)
    }
}
