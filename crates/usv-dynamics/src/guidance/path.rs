//! The path a follower sees: planned poses joined into a continuous path in NED, with arc
//! length, heading, curvature, speed and time, split into legs that are sailed (the vessel
//! moves along them) and pivots (it turns on the spot, speed 0).
//!
//! Between two samples the path is the straight chord (the planner samples every metre or
//! so, so the chord is within millimetres of the primitive's arc); heading, curvature, speed
//! and time are interpolated linearly. The cross-track error is Fossen's y_e: the signed
//! distance from the path, positive to starboard of the path's direction.

use thiserror::Error;

use crate::frames::wrap_angle;

/// Two samples closer than this (m) are at the same place: a pivot if the heading turns.
const SAME_PLACE_M: f64 = 1e-6;

/// One sample of a path, in NED.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathPoint {
    /// North (m).
    pub north_m: f64,
    /// East (m).
    pub east_m: f64,
    /// Heading, clockwise from north (rad).
    pub heading_rad: f64,
    /// Curvature, positive turning to starboard (1/m).
    pub curvature_1_m: f64,
    /// Planned speed over ground (m/s).
    pub speed_m_s: f64,
    /// Planned time from the path's start (s).
    pub t_s: f64,
}

/// A path that cannot be followed, naming the sample.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathError {
    /// Fewer than two samples.
    #[error("a path needs at least two poses, it has {count}")]
    TooShort {
        /// How many it has.
        count: usize,
    },
    /// A value that is NaN or infinite, or a negative speed.
    #[error("path pose {index}: {field} = {value} is not a finite{non_negative} number")]
    InvalidValue {
        /// Which sample.
        index: usize,
        /// Which value.
        field: &'static str,
        /// What it is.
        value: f64,
        /// " non-negative" where that is required.
        non_negative: &'static str,
    },
    /// Time runs backwards.
    #[error("path pose {index}: time {t_s} s is before the previous pose's {previous_s} s")]
    TimeBackwards {
        /// Which sample.
        index: usize,
        /// Its time.
        t_s: f64,
        /// The previous sample's time.
        previous_s: f64,
    },
    /// Two consecutive samples too far apart to be one path.
    #[error(
        "path poses {index} and {next} are {gap_m:.1} m apart (at most {max_m} m): not one path"
    )]
    Gap {
        /// The first sample.
        index: usize,
        /// The next.
        next: usize,
        /// Their distance (m).
        gap_m: f64,
        /// The largest gap accepted (m).
        max_m: f64,
    },
}

/// What a leg of the path asks of the vessel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegKind {
    /// Sail along the samples.
    Sail,
    /// Stand still and turn to the leg's last heading.
    Pivot,
}

/// A run of samples `first..=last` of one kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    /// Sail or pivot.
    pub kind: LegKind,
    /// Its first sample.
    pub first: usize,
    /// Its last sample.
    pub last: usize,
    /// The highest planned speed on it (m/s).
    pub top_speed_m_s: f64,
}

/// Where a position is relative to a leg of the path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Projection {
    /// The segment (its first sample) of the closest point.
    pub segment: usize,
    /// Arc length of the closest point from the path's start (m).
    pub s_m: f64,
    /// Signed distance from the path, positive to starboard (m).
    pub cross_track_m: f64,
    /// The path's direction at the closest point, clockwise from north (rad).
    pub tangent_rad: f64,
    /// Its sine and cosine (worked out once per segment, with the path).
    pub tangent_sin_cos: (f64, f64),
    /// Curvature there (1/m, positive to starboard).
    pub curvature_1_m: f64,
    /// Planned speed there (m/s).
    pub speed_m_s: f64,
    /// The planned acceleration there (m/s²): the segment's Δv/Δt.
    pub acceleration_m_s2: f64,
    /// Planned time there (s).
    pub t_s: f64,
}

/// Planned poses as a continuous path.
///
/// ```
/// use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
/// let p = |n: f64, t: f64| PathPoint { north_m: n, speed_m_s: 2.0, t_s: t, ..PathPoint::default() };
/// let path = ReferencePath::new(vec![p(0.0, 0.0), p(10.0, 5.0), p(20.0, 10.0)], 10.0).unwrap();
/// assert_eq!(path.length_m(), 20.0);
/// let at = path.project(0, 12.0, 3.0, 0, 50.0);
/// assert!((at.s_m - 12.0).abs() < 1e-12 && (at.cross_track_m - 3.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePath {
    points: Vec<PathPoint>,
    /// Arc length at each sample (m).
    s_m: Vec<f64>,
    /// Direction of each segment `i → i + 1` (rad; for a pivot, the heading there).
    chord_rad: Vec<f64>,
    /// (sin, cos) of each `chord_rad`: the projection of every control step needs them.
    chord_sin_cos: Vec<(f64, f64)>,
    legs: Vec<Leg>,
}

impl ReferencePath {
    /// Joins `points` into a path; consecutive samples more than `max_gap_m` apart are
    /// refused (they are not one planned path).
    pub fn new(points: Vec<PathPoint>, max_gap_m: f64) -> Result<Self, PathError> {
        if points.len() < 2 {
            return Err(PathError::TooShort {
                count: points.len(),
            });
        }
        for (i, p) in points.iter().enumerate() {
            for (field, value, non_negative) in [
                ("north_m", p.north_m, false),
                ("east_m", p.east_m, false),
                ("heading_rad", p.heading_rad, false),
                ("curvature_1_m", p.curvature_1_m, false),
                ("speed_m_s", p.speed_m_s, true),
                ("t_s", p.t_s, false),
            ] {
                if !value.is_finite() || (non_negative && value < 0.0) {
                    return Err(PathError::InvalidValue {
                        index: i,
                        field,
                        value,
                        non_negative: if non_negative { " non-negative" } else { "" },
                    });
                }
            }
        }
        let mut s_m = Vec::with_capacity(points.len());
        let mut chord_rad = Vec::with_capacity(points.len());
        s_m.push(0.0);
        let mut segment_kinds = Vec::with_capacity(points.len());
        for (i, w) in points.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if b.t_s < a.t_s {
                return Err(PathError::TimeBackwards {
                    index: i + 1,
                    t_s: b.t_s,
                    previous_s: a.t_s,
                });
            }
            let d = (b.north_m - a.north_m).hypot(b.east_m - a.east_m);
            if d > max_gap_m {
                return Err(PathError::Gap {
                    index: i,
                    next: i + 1,
                    gap_m: d,
                    max_m: max_gap_m,
                });
            }
            s_m.push(s_m[i] + d);
            if d < SAME_PLACE_M {
                chord_rad.push(b.heading_rad);
                let turns = wrap_angle(b.heading_rad - a.heading_rad).abs() > 1e-9;
                segment_kinds.push(turns.then_some(LegKind::Pivot));
            } else {
                chord_rad.push((b.east_m - a.east_m).atan2(b.north_m - a.north_m));
                segment_kinds.push(Some(LegKind::Sail));
            }
        }
        chord_rad.push(*chord_rad.last().unwrap_or(&points[0].heading_rad));
        Ok(Self {
            legs: legs_of(&segment_kinds)
                .into_iter()
                .map(|leg| Leg {
                    top_speed_m_s: points[leg.first..=leg.last]
                        .iter()
                        .fold(0.0, |m, q| m.max(q.speed_m_s)),
                    ..leg
                })
                .collect(),
            points,
            s_m,
            chord_sin_cos: chord_rad.iter().map(|c| c.sin_cos()).collect(),
            chord_rad,
        })
    }

    /// The samples.
    pub fn points(&self) -> &[PathPoint] {
        &self.points
    }

    /// The legs in order (at least one).
    pub fn legs(&self) -> &[Leg] {
        &self.legs
    }

    /// Arc length of sample `i` (m).
    pub fn s_at_point(&self, i: usize) -> f64 {
        self.s_m[i]
    }

    /// Total length (m).
    pub fn length_m(&self) -> f64 {
        self.s_m.last().copied().unwrap_or(0.0)
    }

    /// Planned duration (s): the last sample's time.
    pub fn duration_s(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.t_s)
    }

    /// The final sample.
    pub fn end(&self) -> PathPoint {
        self.points[self.points.len() - 1]
    }

    /// The leg that the schedule is in at time `t_s` (the last one after the end).
    pub fn leg_at_time(&self, t_s: f64) -> usize {
        self.legs
            .iter()
            .position(|l| self.points[l.last].t_s > t_s)
            .unwrap_or(self.legs.len() - 1)
    }

    /// Where the schedule is at time `t_s`: arc length (m), interpolated in time between
    /// samples, clamped to the path.
    pub fn scheduled_s(&self, t_s: f64) -> f64 {
        let i = self.points.partition_point(|p| p.t_s <= t_s);
        if i == 0 {
            return 0.0;
        }
        if i >= self.points.len() {
            return self.length_m();
        }
        let (a, b) = (&self.points[i - 1], &self.points[i]);
        let dt = b.t_s - a.t_s;
        let f = if dt > 0.0 { (t_s - a.t_s) / dt } else { 1.0 };
        self.s_m[i - 1] + f * (self.s_m[i] - self.s_m[i - 1])
    }

    /// The path's curvature (1/m) at arc length `s_m` on leg `leg`, interpolated between
    /// samples and clamped to the leg's ends.
    pub fn curvature_at(&self, leg: usize, s_m: f64) -> f64 {
        let leg = self.legs[leg.min(self.legs.len() - 1)];
        let s = &self.s_m[leg.first..=leg.last];
        let i = s.partition_point(|&x| x <= s_m).clamp(1, s.len() - 1);
        let (a, b) = (&self.points[leg.first + i - 1], &self.points[leg.first + i]);
        let ds = s[i] - s[i - 1];
        let f = if ds > 0.0 {
            ((s_m - s[i - 1]) / ds).clamp(0.0, 1.0)
        } else {
            1.0
        };
        a.curvature_1_m + f * (b.curvature_1_m - a.curvature_1_m)
    }

    /// The scheduled heading at time `t_s` (a pivot turns at the planned rate).
    pub fn scheduled_heading(&self, t_s: f64) -> f64 {
        let i = self.points.partition_point(|p| p.t_s <= t_s);
        if i == 0 {
            return self.points[0].heading_rad;
        }
        if i >= self.points.len() {
            return self.end().heading_rad;
        }
        let (a, b) = (&self.points[i - 1], &self.points[i]);
        let dt = b.t_s - a.t_s;
        let f = if dt > 0.0 { (t_s - a.t_s) / dt } else { 1.0 };
        a.heading_rad + f * wrap_angle(b.heading_rad - a.heading_rad)
    }

    /// The closest point to (north, east) on leg `leg`, searching the segments from
    /// `window_m` behind sample `hint` to `window_m` ahead of it (so that a path passing
    /// near itself does not capture the vessel from its other pass).
    pub fn project(
        &self,
        leg: usize,
        north_m: f64,
        east_m: f64,
        hint: usize,
        window_m: f64,
    ) -> Projection {
        let leg = self.legs[leg.min(self.legs.len() - 1)];
        let hint = hint.clamp(leg.first, leg.last);
        let s_hint = self.s_m[hint];
        let mut lo = hint;
        while lo > leg.first && s_hint - self.s_m[lo] < window_m {
            lo -= 1;
        }
        let mut hi = hint;
        while hi < leg.last && self.s_m[hi] - s_hint < window_m {
            hi += 1;
        }
        // segments i → i + 1 of the leg: i in first..last
        let lo = lo.min(leg.last - 1);
        let hi = hi.clamp(lo + 1, leg.last);
        let mut best = (f64::INFINITY, lo, 0.0);
        for i in lo..hi {
            let (d2, f) = self.segment_distance2(i, north_m, east_m);
            if d2 < best.0 {
                best = (d2, i, f);
            }
        }
        let (_, i, f) = best;
        self.projection_on(i, f, north_m, east_m)
    }

    /// The closest point to (north, east) on leg `leg` near sample `hint`: from the segment
    /// at `hint`, walks along the leg, segment by segment, while the distance falls, never
    /// past `window_m` of arc from `hint`. A few segments a step where [`Self::project`]
    /// scans the whole window; the same point wherever the distance to the path has a
    /// single minimum within the window (a leg that does not turn back on itself within
    /// it: lattice paths bend at radii of tens of metres, the window is 10 m). For a
    /// follower that projects every step from the last closest point.
    ///
    /// ```
    /// use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
    /// let p = |n: f64| PathPoint { north_m: n, speed_m_s: 2.0, t_s: n / 2.0, ..PathPoint::default() };
    /// let path = ReferencePath::new((0..=40).map(|i| p(i as f64)).collect(), 2.0).unwrap();
    /// let near = path.project_near(0, 12.3, 1.0, 10, 10.0);
    /// assert_eq!(near, path.project(0, 12.3, 1.0, 10, 10.0));
    /// assert!((near.s_m - 12.3).abs() < 1e-12 && near.segment == 12);
    /// ```
    pub fn project_near(
        &self,
        leg: usize,
        north_m: f64,
        east_m: f64,
        hint: usize,
        window_m: f64,
    ) -> Projection {
        let leg = self.legs[leg.min(self.legs.len() - 1)];
        // segments i → i + 1 of the leg: i in first..last
        let start = hint.clamp(leg.first, leg.last - 1);
        let s_hint = self.s_m[start];
        let (mut d2, mut f) = self.segment_distance2(start, north_m, east_m);
        let mut i = start;
        // ahead first (the vessel moves on), strictly closer only: of equal distances the
        // window scan keeps the first segment
        while i + 1 < leg.last && self.s_m[i + 1] - s_hint < window_m {
            let (d2_next, f_next) = self.segment_distance2(i + 1, north_m, east_m);
            if d2_next >= d2 {
                break;
            }
            (i, d2, f) = (i + 1, d2_next, f_next);
        }
        if i == start {
            // behind, ties included (an earlier segment as close is the scan's choice)
            while i > leg.first && s_hint - self.s_m[i] < window_m {
                let (d2_prev, f_prev) = self.segment_distance2(i - 1, north_m, east_m);
                if d2_prev > d2 {
                    break;
                }
                (i, d2, f) = (i - 1, d2_prev, f_prev);
            }
        }
        self.projection_on(i, f, north_m, east_m)
    }

    /// The squared distance from (north, east) to segment `i` → `i + 1` and the fraction of
    /// the segment where its closest point is.
    #[inline]
    fn segment_distance2(&self, i: usize, north_m: f64, east_m: f64) -> (f64, f64) {
        let (a, b) = (&self.points[i], &self.points[i + 1]);
        let (dn, de) = (b.north_m - a.north_m, b.east_m - a.east_m);
        let len2 = dn * dn + de * de;
        let f = if len2 > 0.0 {
            (((north_m - a.north_m) * dn + (east_m - a.east_m) * de) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d2 = (north_m - a.north_m - f * dn).powi(2) + (east_m - a.east_m - f * de).powi(2);
        (d2, f)
    }

    /// The projection at fraction `f` of segment `i` of (north, east).
    #[inline]
    fn projection_on(&self, i: usize, f: f64, north_m: f64, east_m: f64) -> Projection {
        let (a, b) = (&self.points[i], &self.points[i + 1]);
        let tangent = self.chord_rad[i];
        let (st, ct) = self.chord_sin_cos[i];
        let lerp = |x: f64, y: f64| x + f * (y - x);
        Projection {
            segment: i,
            s_m: lerp(self.s_m[i], self.s_m[i + 1]),
            cross_track_m: -(north_m - a.north_m) * st + (east_m - a.east_m) * ct,
            tangent_rad: tangent,
            tangent_sin_cos: (st, ct),
            curvature_1_m: lerp(a.curvature_1_m, b.curvature_1_m),
            speed_m_s: lerp(a.speed_m_s, b.speed_m_s),
            acceleration_m_s2: match b.t_s - a.t_s {
                dt if dt > 0.0 => (b.speed_m_s - a.speed_m_s) / dt,
                _ => 0.0,
            },
            t_s: lerp(a.t_s, b.t_s),
        }
    }
}

/// Groups segment kinds into legs; a segment that neither moves nor turns (`None`) joins
/// the leg it sits in.
fn legs_of(kinds: &[Option<LegKind>]) -> Vec<Leg> {
    let mut legs: Vec<Leg> = Vec::new();
    for (i, k) in kinds.iter().enumerate() {
        match (legs.last_mut(), k) {
            (Some(leg), None) => leg.last = i + 1,
            (Some(leg), Some(k)) if leg.kind == *k => leg.last = i + 1,
            (_, k) => legs.push(Leg {
                kind: k.unwrap_or(LegKind::Sail),
                first: i,
                last: i + 1,
                top_speed_m_s: 0.0,
            }),
        }
    }
    legs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(n: f64, e: f64, h: f64, v: f64, t: f64) -> PathPoint {
        PathPoint {
            north_m: n,
            east_m: e,
            heading_rad: h,
            curvature_1_m: 0.0,
            speed_m_s: v,
            t_s: t,
        }
    }

    #[test]
    fn pivots_are_their_own_legs() {
        let path = ReferencePath::new(
            vec![
                at(0.0, 0.0, 0.0, 0.0, 0.0),
                at(10.0, 0.0, 0.0, 0.0, 5.0),
                at(10.0, 0.0, 0.5, 0.0, 15.0),
                at(10.0, 0.0, 1.0, 0.0, 25.0),
                at(10.0 + 0.5f64.cos() * 0.0, 5.0, 1.0, 1.0, 30.0),
            ],
            10.0,
        )
        .unwrap();
        let kinds: Vec<_> = path
            .legs()
            .iter()
            .map(|l| (l.kind, l.first, l.last))
            .collect();
        assert_eq!(
            kinds,
            vec![
                (LegKind::Sail, 0, 1),
                (LegKind::Pivot, 1, 3),
                (LegKind::Sail, 3, 4)
            ]
        );
        assert_eq!(path.leg_at_time(20.0), 1);
        assert!((path.scheduled_heading(20.0) - 0.75).abs() < 1e-12);
        assert_eq!(path.scheduled_s(20.0), 10.0);
    }

    #[test]
    fn cross_track_is_positive_to_starboard() {
        // heading east (ψ = 90°): starboard is south
        let e = std::f64::consts::FRAC_PI_2;
        let path = ReferencePath::new(
            vec![at(0.0, 0.0, e, 1.0, 0.0), at(0.0, 10.0, e, 1.0, 10.0)],
            20.0,
        )
        .unwrap();
        let p = path.project(0, -2.0, 4.0, 0, 50.0);
        assert!((p.cross_track_m - 2.0).abs() < 1e-12, "{p:?}");
        assert!((p.s_m - 4.0).abs() < 1e-12 && (p.t_s - 4.0).abs() < 1e-12);
    }

    #[test]
    fn bad_paths_name_the_pose() {
        let good = at(0.0, 0.0, 0.0, 1.0, 0.0);
        assert!(matches!(
            ReferencePath::new(vec![good], 5.0),
            Err(PathError::TooShort { count: 1 })
        ));
        let mut nan = at(1.0, 0.0, 0.0, 1.0, 1.0);
        nan.east_m = f64::NAN;
        assert!(matches!(
            ReferencePath::new(vec![good, nan], 5.0),
            Err(PathError::InvalidValue {
                index: 1,
                field: "east_m",
                ..
            })
        ));
        assert!(matches!(
            ReferencePath::new(vec![good, at(100.0, 0.0, 0.0, 1.0, 1.0)], 5.0),
            Err(PathError::Gap { index: 0, .. })
        ));
        assert!(matches!(
            ReferencePath::new(vec![good, at(1.0, 0.0, 0.0, 1.0, -1.0)], 5.0),
            Err(PathError::TimeBackwards { index: 1, .. })
        ));
    }

    #[test]
    fn the_window_keeps_the_vessel_on_its_own_pass() {
        // out east along y = 0, back west along y = 8 (a hairpin): near the first pass the
        // vessel must not jump to the return pass, though it is closer
        let east = std::f64::consts::FRAC_PI_2;
        let mut pts: Vec<PathPoint> = (0..=100)
            .map(|i| at(0.0, i as f64, east, 1.0, i as f64))
            .collect();
        pts.extend((0..=100).map(|i| at(8.0, 100.0 - i as f64, -east, 1.0, 110.0 + i as f64)));
        pts.insert(101, at(4.0, 100.0, 0.0, 1.0, 105.0));
        let path = ReferencePath::new(pts, 5.0).unwrap();
        let p = path.project(0, 5.0, 50.0, 50, 20.0);
        assert!((p.s_m - 50.0).abs() < 1e-9, "{p:?}");
        let p = path.project(0, 5.0, 50.0, 0, 1e9);
        assert!(
            p.s_m > 150.0,
            "without a window the return pass is nearer: {p:?}"
        );
    }
}
