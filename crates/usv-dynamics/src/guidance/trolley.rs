//! Trolley steering (the thesis' §4.1): the vessel is pulled along the path by a handle,
//! like a trolley by its shaft.
//!
//! The handle's origin is the vessel's reference point (CO); its direction a_h is the
//! heading. Walking forward along the path from the point found in the last step, the
//! target is the first path point at a distance in [d_min, d_max] from the handle's
//! origin that is not behind the vessel (the unsigned angle α between a_h and
//! a_a = target − origin at most 90°). The steering error is
//!
//! β = α · sign(det[a_h a_a]),
//!
//! and β = 0 when no such point is found.
//!
//! # Signs in NED
//!
//! With vectors written (north, east), det[a_h a_a] = h_n a_e − h_e a_n is positive when
//! a_a lies clockwise of a_h seen from above (x north, y east: the rotation from x to y is
//! clockwise in NED). So **β > 0 when the target is to starboard**, the same sign
//! convention as the heading (clockwise from north) and the cross-track error; turning to
//! starboard (r > 0) reduces it. Computed as β = atan2(det, a_h · a_a), which is α with the
//! sign of the determinant.
//!
//! # Dense path points
//!
//! A planned path is sampled every metre or so (1.25 m on the thesis' lattice), while the
//! thesis' handle window is only 0.5 m wide (4.5–5.0 m): a sample inside it would often not
//! exist, and the target would jump sample by sample. The search therefore works on the
//! continuous path, the straight chords between samples (as [`ReferencePath::project`]
//! does): on each chord p(f) = a + f (b − a), f ∈ [0, 1], the squared distance to the
//! origin is a quadratic in f and "not behind" is linear in f, so the first f that
//! satisfies all three conditions is found in closed form. The target then moves
//! continuously along the path (in steady following it sits at d_min, where the forward
//! walk first leaves the inner circle).

use crate::guidance::path::ReferencePath;

/// Where the handle points on the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrolleyTarget {
    /// The chord (its first sample) that the target is on.
    pub segment: usize,
    /// The fraction of that chord (0 at its first sample).
    pub fraction: f64,
    /// Its arc length from the path's start (m).
    pub s_m: f64,
    /// North (m).
    pub north_m: f64,
    /// East (m).
    pub east_m: f64,
    /// Its distance from the handle's origin (m).
    pub distance_m: f64,
    /// The steering error β (rad; positive: the target is to starboard).
    pub beta_rad: f64,
}

/// The trolley's handle and where it last found the path (see the module doc).
///
/// ```
/// use usv_dynamics::guidance::path::{PathPoint, ReferencePath};
/// use usv_dynamics::guidance::trolley::TrolleySteering;
/// // a path heading north, sampled every 1.25 m
/// let p = |i: usize| PathPoint { north_m: 1.25 * i as f64, speed_m_s: 1.5, t_s: i as f64, ..PathPoint::default() };
/// let path = ReferencePath::new((0..40).map(p).collect(), 2.0).unwrap();
/// let mut handle = TrolleySteering::new(4.5, 5.0, 50.0);
/// // 2 m to port of the path, heading north: the path is to starboard, β > 0
/// let target = handle.steer(&path, 0, 10.0, -2.0, 0.0).unwrap();
/// assert!((target.distance_m - 4.5).abs() < 1e-9);
/// assert!((target.beta_rad - (2.0_f64 / 4.5).asin()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrolleySteering {
    /// d_min (m).
    pub handle_min_m: f64,
    /// d_max (m).
    pub handle_max_m: f64,
    /// How far along the path beyond the last target the walk goes (m): a bound on the
    /// work per step, and what keeps a path that passes near itself from capturing the
    /// handle on a later pass when the vessel is off the path.
    pub search_ahead_m: f64,
    /// Where the walk starts: the last target (chord, fraction).
    cursor: (usize, f64),
}

impl TrolleySteering {
    /// A handle of `handle_min_m`..`handle_max_m`, searching `search_ahead_m` ahead, from the
    /// path's start.
    pub fn new(handle_min_m: f64, handle_max_m: f64, search_ahead_m: f64) -> Self {
        Self {
            handle_min_m,
            handle_max_m,
            search_ahead_m,
            cursor: (0, 0.0),
        }
    }

    /// Starts the next walk at sample `index` (a new leg or path).
    pub fn reset(&mut self, index: usize) {
        self.cursor = (index, 0.0);
    }

    /// The target for the vessel at (`north_m`, `east_m`) heading `heading_rad`, on leg
    /// `leg` of `path`; `None` (β = 0) when no point of the leg within the search is in the
    /// handle's range ahead. A target found becomes the next walk's start.
    pub fn steer(
        &mut self,
        path: &ReferencePath,
        leg: usize,
        north_m: f64,
        east_m: f64,
        heading_rad: f64,
    ) -> Option<TrolleyTarget> {
        let leg = path.legs()[leg.min(path.legs().len() - 1)];
        let pts = path.points();
        let (first, mut f0) = self.cursor;
        let first = if (leg.first..leg.last).contains(&first) {
            first
        } else {
            f0 = 0.0;
            leg.first
        };
        let s_start = path.s_at_point(first);
        let (hs, hc) = heading_rad.sin_cos();
        let (r_min2, r_max2) = (self.handle_min_m.powi(2), self.handle_max_m.powi(2));
        for i in first..leg.last {
            if path.s_at_point(i) - s_start > self.search_ahead_m {
                break;
            }
            let (a, b) = (&pts[i], &pts[i + 1]);
            // p(f) − origin = w + f d
            let w = (a.north_m - north_m, a.east_m - east_m);
            let d = (b.north_m - a.north_m, b.east_m - a.east_m);
            let lo = if i == first { f0 } else { 0.0 };
            if let Some(f) = first_in_range(w, d, (hc, hs), r_min2, r_max2, lo) {
                let (dn, de) = (w.0 + f * d.0, w.1 + f * d.1);
                self.cursor = (i, f);
                let (s0, s1) = (path.s_at_point(i), path.s_at_point(i + 1));
                return Some(TrolleyTarget {
                    segment: i,
                    fraction: f,
                    s_m: s0 + f * (s1 - s0),
                    north_m: north_m + dn,
                    east_m: east_m + de,
                    distance_m: dn.hypot(de),
                    beta_rad: steering_error(heading_rad, dn, de),
                });
            }
        }
        None
    }
}

/// β (rad) for the handle pointing along `heading_rad` and the target at (`dn`, `de`) from
/// its origin (north, east): α·sign(det[a_h a_a]), positive to starboard.
///
/// ```
/// use usv_dynamics::guidance::trolley::steering_error;
/// // heading north, the target north-east: 45° to starboard
/// assert!((steering_error(0.0, 1.0, 1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
/// // heading east, the same target: 45° to port
/// assert!((steering_error(std::f64::consts::FRAC_PI_2, 1.0, 1.0) + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
/// ```
pub fn steering_error(heading_rad: f64, dn: f64, de: f64) -> f64 {
    let (hs, hc) = heading_rad.sin_cos();
    let det = hc * de - hs * dn;
    let dot = hc * dn + hs * de;
    det.atan2(dot)
}

/// The smallest f in [lo, 1] with r_min² ≤ |w + f d|² ≤ r_max² and (w + f d)·h ≥ 0.
fn first_in_range(
    w: (f64, f64),
    d: (f64, f64),
    h: (f64, f64),
    r_min2: f64,
    r_max2: f64,
    lo: f64,
) -> Option<f64> {
    let dd = d.0 * d.0 + d.1 * d.1;
    if dd <= 0.0 {
        // a chord of no length: its sample is also the next chord's start
        return None;
    }
    let wd = w.0 * d.0 + w.1 * d.1;
    let ww = w.0 * w.0 + w.1 * w.1;
    // |w + f d|² = dd f² + 2 wd f + ww ≤ r²  ⇔  f in [f_c − h_r, f_c + h_r]
    let f_c = -wd / dd;
    let half = |r2: f64| {
        let q = wd * wd - dd * (ww - r2);
        (q >= 0.0).then(|| q.sqrt() / dd)
    };
    let outer = half(r_max2)?;
    let (mut lo, mut hi) = (lo.max(f_c - outer), (f_c + outer).min(1.0));
    // not behind: (w + f d)·h = wh + f dh ≥ 0
    let (wh, dh) = (w.0 * h.0 + w.1 * h.1, d.0 * h.0 + d.1 * h.1);
    if dh > 0.0 {
        lo = lo.max(-wh / dh);
    } else if dh < 0.0 {
        hi = hi.min(-wh / dh);
    } else if wh < 0.0 {
        return None;
    }
    if lo > hi {
        return None;
    }
    // outside the inner circle: not in (f_c − h_in, f_c + h_in)
    match half(r_min2) {
        Some(inner) if lo > f_c - inner && lo < f_c + inner => {
            let f = f_c + inner;
            (f <= hi).then_some(f)
        }
        _ => Some(lo),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::path::PathPoint;

    fn straight_north(step_m: f64, n: usize) -> ReferencePath {
        let p = |i: usize| PathPoint {
            north_m: step_m * i as f64,
            speed_m_s: 1.5,
            t_s: i as f64,
            ..PathPoint::default()
        };
        ReferencePath::new((0..n).map(p).collect(), 2.0).unwrap()
    }

    #[test]
    fn beta_is_positive_to_starboard_in_ned() {
        // heading north: east is starboard
        assert!(steering_error(0.0, 5.0, 1.0) > 0.0);
        assert!(steering_error(0.0, 5.0, -1.0) < 0.0);
        // heading west (ψ = −90°): north is starboard
        assert!(steering_error(-std::f64::consts::FRAC_PI_2, 1.0, -5.0) > 0.0);
        // dead astern: ±π, never chosen as a target
        assert!((steering_error(0.0, -5.0, 0.0).abs() - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn finds_a_point_between_sparse_samples() {
        // samples 1.25 m apart, the window 0.5 m wide: the target is between samples
        let path = straight_north(1.25, 40);
        let mut h = TrolleySteering::new(4.5, 5.0, 50.0);
        for k in 0..200 {
            let n = 0.1 * k as f64;
            let t = h.steer(&path, 0, n, 0.3, 0.0).unwrap();
            // in steady following the target sits where the walk leaves the inner circle
            assert!((t.distance_m - 4.5).abs() < 1e-9, "{t:?}");
            assert!(t.north_m > n, "ahead: {t:?}");
            assert!(t.beta_rad < 0.0, "the path is to port: {t:?}");
        }
    }

    #[test]
    fn skips_points_behind_and_reports_none_off_the_path() {
        let path = straight_north(1.25, 40);
        let mut h = TrolleySteering::new(4.5, 5.0, 50.0);
        // walking from the path's start, the first points in range (north 15–15.5) are
        // behind the vessel at north 20 heading north: skipped for the one ahead
        let t = h.steer(&path, 0, 20.0, 0.0, 0.0).unwrap();
        assert!(
            (t.north_m - 24.5).abs() < 1e-9 && t.beta_rad.abs() < 1e-12,
            "{t:?}"
        );
        // heading south, the same walk takes the first of them: ahead now
        let mut h = TrolleySteering::new(4.5, 5.0, 50.0);
        let t = h.steer(&path, 0, 20.0, 0.0, std::f64::consts::PI).unwrap();
        assert!(
            (t.north_m - 15.0).abs() < 1e-9 && t.beta_rad.abs() < 1e-9,
            "{t:?}"
        );
        let mut h = TrolleySteering::new(4.5, 5.0, 50.0);
        // 10 m off the path: nothing within 5 m
        assert!(h.steer(&path, 0, 20.0, 10.0, 0.0).is_none());
        // 4.8 m off, heading north: the first point in range is the one abeam-ahead
        let t = h.steer(&path, 0, 20.0, 4.8, 0.0).unwrap();
        assert!(
            t.north_m >= 20.0 - 1e-9 && t.distance_m <= 5.0 + 1e-9,
            "{t:?}"
        );
    }

    #[test]
    fn walks_forward_only() {
        let path = straight_north(1.25, 40);
        let mut h = TrolleySteering::new(4.5, 5.0, 50.0);
        let t = h.steer(&path, 0, 20.0, 0.0, 0.0).unwrap();
        assert!((t.north_m - 24.5).abs() < 1e-9);
        // the vessel falls back 10 m: the handle does not walk back
        let back = h.steer(&path, 0, 10.0, 0.0, 0.0);
        assert!(back.is_none(), "{back:?}");
        // ahead again
        let t = h.steer(&path, 0, 21.0, 0.0, 0.0).unwrap();
        assert!((t.north_m - 25.5).abs() < 1e-9);
    }
}
