//! Shortest paths with bounded curvature (Dubins 1957): all six words LSL, RSR, LSR, RSL,
//! RLR, LRL, in the closed form of Shkel & Lumelsky (2001).
//!
//! The Dubins distance is a lower bound on the length of any path with |κ| ≤ 1/R between
//! the two poses (headings taken modulo 2π), so the optimiser uses it as a valid cut and
//! its words as initial guesses.

use std::f64::consts::TAU;

/// Direction of one piece of a Dubins word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Turn {
    Left,
    Straight,
    Right,
}

impl Turn {
    /// Sign of the curvature.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Straight => 0.0,
            Turn::Right => -1.0,
        }
    }
}

/// One Dubins path: three pieces and their lengths in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DubinsPath {
    pub turns: [Turn; 3],
    pub lengths_m: [f64; 3],
    pub radius_m: f64,
}

impl DubinsPath {
    /// Total length.
    pub(crate) fn length(&self) -> f64 {
        self.lengths_m.iter().sum()
    }

    /// Signed total turning (left positive).
    pub(crate) fn turning(&self) -> f64 {
        self.turns
            .iter()
            .zip(self.lengths_m)
            .map(|(t, l)| t.sign() * l / self.radius_m)
            .sum()
    }

    /// `∫ κ ds` over `[s0, s1]` (clamped to the path).
    pub(crate) fn turning_between(&self, s0: f64, s1: f64) -> f64 {
        let mut acc = 0.0;
        let mut start = 0.0;
        for (t, l) in self.turns.iter().zip(self.lengths_m) {
            let lo = s0.max(start);
            let hi = s1.min(start + l);
            if hi > lo {
                acc += t.sign() * (hi - lo) / self.radius_m;
            }
            start += l;
        }
        acc
    }

    /// The same path with its turning made exactly `dtheta` (unwrapped) by adding full
    /// loops to one arc of the needed direction: one variant per such arc, none if the
    /// word has no arc turning that way (the end pose is unchanged, the length grows by
    /// 2πR per loop).
    pub(crate) fn with_turning(&self, dtheta: f64) -> Vec<DubinsPath> {
        let k = ((dtheta - self.turning()) / TAU).round();
        if k == 0.0 || !k.is_finite() || k.abs() > 16.0 {
            return if k == 0.0 { vec![*self] } else { Vec::new() };
        }
        let want = if k > 0.0 { Turn::Left } else { Turn::Right };
        (0..3)
            .filter(|&i| self.turns[i] == want)
            .map(|i| {
                let mut p = *self;
                p.lengths_m[i] += k.abs() * TAU * self.radius_m;
                p
            })
            .collect()
    }

    /// End pose of the path from `start` (exact; for tests).
    #[cfg(test)]
    pub(crate) fn end_pose(&self, start: [f64; 3]) -> [f64; 3] {
        let [mut x, mut y, mut th] = start;
        for (t, l) in self.turns.iter().zip(self.lengths_m) {
            let k = t.sign() / self.radius_m;
            if k == 0.0 {
                x += l * th.cos();
                y += l * th.sin();
            } else {
                let th1 = th + k * l;
                x += (th1.sin() - th.sin()) / k;
                y -= (th1.cos() - th.cos()) / k;
                th = th1;
            }
        }
        [x, y, th]
    }
}

/// Angle in [0, 2π); values within 1e-9 of 2π are rounding noise of a zero-length arc
/// (e.g. the exact arc end of a C word) and become 0, not a full loop.
fn mod2pi(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r >= TAU - 1e-9 { 0.0 } else { r }
}

/// All Dubins words that exist between the poses (at most six), unsorted, in a fixed order.
pub(crate) fn dubins_paths(start: [f64; 3], end: [f64; 3], radius_m: f64) -> Vec<DubinsPath> {
    use Turn::{Left as L, Right as R, Straight as S};
    let dx = end[0] - start[0];
    let dy = end[1] - start[1];
    let dist = dx.hypot(dy);
    let d = dist / radius_m;
    let phi = if dist > 0.0 { dy.atan2(dx) } else { 0.0 };
    let a = mod2pi(start[2] - phi);
    let b = mod2pi(end[2] - phi);
    let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
    let cab = (a - b).cos();
    let mut out = Vec::with_capacity(6);
    // Words whose straight piece (or middle arc) degenerates sit on the boundary of
    // existence; allow rounding there.
    let eps = 1e-10;
    let mut push = |turns: [Turn; 3], t: f64, p: f64, q: f64| {
        // LSL/RSR with a vanishing straight piece: the direction of that piece (an atan2 of
        // two rounding errors) is arbitrary, so t and q are each off by the same angle;
        // only t + q is meaningful. Merge the two arcs.
        let (t, q) = if turns[0] == turns[2] && turns[1] == S && p < 1e-7 {
            (mod2pi(t + q), 0.0)
        } else {
            (t, q)
        };
        if t.is_finite() && p.is_finite() && q.is_finite() && p >= 0.0 {
            out.push(DubinsPath {
                turns,
                lengths_m: [t * radius_m, p * radius_m, q * radius_m],
                radius_m,
            });
        }
    };
    // LSL
    let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
    if p2 >= -eps {
        let tmp = (cb - ca).atan2(d + sa - sb);
        push(
            [L, S, L],
            mod2pi(tmp - a),
            p2.max(0.0).sqrt(),
            mod2pi(b - tmp),
        );
    }
    // RSR
    let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
    if p2 >= -eps {
        let tmp = (ca - cb).atan2(d - sa + sb);
        push(
            [R, S, R],
            mod2pi(a - tmp),
            p2.max(0.0).sqrt(),
            mod2pi(tmp - b),
        );
    }
    // LSR
    let p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
    if p2 >= -eps {
        let p = p2.max(0.0).sqrt();
        let tmp = (-ca - cb).atan2(d + sa + sb) - (-2.0f64).atan2(p);
        push([L, S, R], mod2pi(tmp - a), p, mod2pi(tmp - b));
    }
    // RSL
    let p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
    if p2 >= -eps {
        let p = p2.max(0.0).sqrt();
        let tmp = (ca + cb).atan2(d - sa - sb) - 2.0f64.atan2(p);
        push([R, S, L], mod2pi(a - tmp), p, mod2pi(b - tmp));
    }
    // RLR
    let c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
    if c.abs() <= 1.0 + eps {
        let c = c.clamp(-1.0, 1.0);
        let ph = (ca - cb).atan2(d - sa + sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(a - ph + p / 2.0);
        push([R, L, R], t, p, mod2pi(a - b - t + p));
    }
    // LRL
    let c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
    if c.abs() <= 1.0 + eps {
        let c = c.clamp(-1.0, 1.0);
        let ph = (ca - cb).atan2(d + sa - sb);
        let p = mod2pi(TAU - c.acos());
        let t = mod2pi(-a - ph + p / 2.0);
        push([L, R, L], t, p, mod2pi(b - a - t + p));
    }
    out
}

/// The shortest Dubins distance between two poses `[x, y, heading]` with minimum turning
/// radius `min_radius_m` (headings modulo 2π). Returns `f64::INFINITY` for a radius that
/// is not finite and positive, or for non-finite poses.
///
/// ```
/// use usv_lattice::primitive::optimise::dubins_length;
/// // A quarter circle of radius 5 m.
/// let l = dubins_length([0.0, 0.0, 0.0], [5.0, 5.0, std::f64::consts::FRAC_PI_2], 5.0);
/// assert!((l - 2.5 * std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn dubins_length(start: [f64; 3], end: [f64; 3], min_radius_m: f64) -> f64 {
    if !(min_radius_m.is_finite() && min_radius_m > 0.0)
        || start.iter().chain(&end).any(|v| !v.is_finite())
    {
        return f64::INFINITY;
    }
    dubins_paths(start, end, min_radius_m)
        .iter()
        .map(DubinsPath::length)
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn wrap(a: f64) -> f64 {
        (a + PI).rem_euclid(TAU) - PI
    }

    #[test]
    fn every_word_reaches_the_goal() {
        let r = 5.0;
        let mut count = 0;
        for ix in -6..=6 {
            for iy in -6..=6 {
                for ih in 0..8 {
                    let end = [ix as f64 * 2.0, iy as f64 * 1.5, ih as f64 * PI / 4.0];
                    let start = [0.3, -0.2, 0.4];
                    for p in dubins_paths(start, end, r) {
                        let e = p.end_pose(start);
                        assert!(
                            (e[0] - end[0]).abs() < 1e-9 && (e[1] - end[1]).abs() < 1e-9,
                            "{p:?} to {end:?} ends at {e:?}"
                        );
                        assert!(wrap(e[2] - end[2]).abs() < 1e-9);
                        assert!((wrap(p.turning() - (end[2] - start[2]))).abs() < 1e-9);
                        count += 1;
                    }
                }
            }
        }
        assert!(count > 13 * 13 * 8 * 4);
    }

    #[test]
    fn loops_fix_the_turning_and_keep_the_end() {
        let start = [0.0, 0.0, 0.0];
        let end = [0.0, 10.0, PI];
        for dtheta in [PI, -PI, 3.0 * PI] {
            let mut found = 0;
            for w in dubins_paths(start, end, 5.0) {
                for p in w.with_turning(dtheta) {
                    assert!((p.turning() - dtheta).abs() < 1e-9);
                    let e = p.end_pose(start);
                    assert!((e[0] - end[0]).abs() < 1e-9 && (e[1] - end[1]).abs() < 1e-9);
                    found += 1;
                }
            }
            assert!(found >= 2, "{dtheta}");
        }
    }

    #[test]
    fn known_lengths() {
        let l = dubins_length([0.0, 0.0, 0.0], [10.0, 0.0, 0.0], 5.0);
        assert!((l - 10.0).abs() < 1e-12);
        let l = dubins_length([0.0, 0.0, 0.0], [0.0, 10.0, PI], 5.0);
        assert!((l - 5.0 * PI).abs() < 1e-12);
        // Turning around on the spot's circle: a full loop is not needed (length 0).
        let l = dubins_length([1.0, 2.0, 0.5], [1.0, 2.0, 0.5 + TAU], 5.0);
        assert!(l.abs() < 1e-12);
        assert_eq!(
            dubins_length([0.0; 3], [1.0, 0.0, 0.0], -1.0),
            f64::INFINITY
        );
    }
}
