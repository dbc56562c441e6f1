//! The speed along a primitive: change speed at the acceleration limit, sail the rest at the
//! higher of the two speeds. For a given length this is the fastest profile that never
//! exceeds either end speed.

/// A speed profile over a primitive of `length_m` from `start_m_s` to `end_m_s` (same sign
/// or one of them zero), changing speed at `accel_m_s2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    start_m_s: f64,
    end_m_s: f64,
    accel_m_s2: f64,
    length_m: f64,
}

impl SpeedProfile {
    /// The profile, or `None` if the speed change needs more length than the primitive has
    /// (or no acceleration limit is given for a change of speed).
    pub fn new(
        start_m_s: f64,
        end_m_s: f64,
        accel_m_s2: Option<f64>,
        length_m: f64,
    ) -> Option<Self> {
        let (a, b) = (start_m_s.abs(), end_m_s.abs());
        let accel = if a == b { f64::INFINITY } else { accel_m_s2? };
        let profile = Self {
            start_m_s: a,
            end_m_s: b,
            accel_m_s2: accel,
            length_m,
        };
        (profile.change_length_m() <= length_m + 1e-12 && a.max(b) > 0.0).then_some(profile)
    }

    /// Distance a change from `start_m_s` to `end_m_s` takes at `accel_m_s2` (0 for none;
    /// infinite if the speed changes without an acceleration limit).
    pub fn change_length(start_m_s: f64, end_m_s: f64, accel_m_s2: Option<f64>) -> f64 {
        let (a, b) = (start_m_s.abs(), end_m_s.abs());
        match accel_m_s2 {
            _ if a == b => 0.0,
            Some(accel) => (a * a - b * b).abs() / (2.0 * accel),
            None => f64::INFINITY,
        }
    }

    /// Distance taken by the change of speed.
    pub fn change_length_m(&self) -> f64 {
        if self.accel_m_s2.is_infinite() {
            return 0.0;
        }
        (self.start_m_s.powi(2) - self.end_m_s.powi(2)).abs() / (2.0 * self.accel_m_s2)
    }

    /// Speed magnitude at arc length `s_m` (accelerating at the start, decelerating at the end).
    pub fn speed_at(&self, s_m: f64) -> f64 {
        let (v0, v1, a) = (self.start_m_s, self.end_m_s, self.accel_m_s2);
        let d = self.change_length_m();
        if v1 > v0 && s_m < d {
            (v0 * v0 + 2.0 * a * s_m).sqrt()
        } else if v0 > v1 && s_m > self.length_m - d {
            let to_go = (self.length_m - s_m).max(0.0);
            (v1 * v1 + 2.0 * a * to_go).sqrt()
        } else {
            v0.max(v1)
        }
    }

    /// Time to reach arc length `s_m`.
    pub fn time_at(&self, s_m: f64) -> f64 {
        let (v0, v1, a) = (self.start_m_s, self.end_m_s, self.accel_m_s2);
        let cruise = v0.max(v1);
        let d = self.change_length_m();
        if v1 > v0 {
            if s_m <= d {
                (self.speed_at(s_m) - v0) / a
            } else {
                (v1 - v0) / a + (s_m - d) / cruise
            }
        } else {
            let cruise_end = self.length_m - d;
            if s_m <= cruise_end {
                s_m / cruise
            } else {
                cruise_end / cruise + (v0 - self.speed_at(s_m)) / a
            }
        }
    }

    /// Time for the whole primitive.
    pub fn duration_s(&self) -> f64 {
        self.time_at(self.length_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_speed_and_changes() {
        let p = SpeedProfile::new(2.0, 2.0, None, 10.0).unwrap();
        assert_eq!(p.duration_s(), 5.0);
        // From rest to 2 m/s at 0.5 m/s²: 4 s over 4 m, then 6 m at 2 m/s.
        let p = SpeedProfile::new(0.0, 2.0, Some(0.5), 10.0).unwrap();
        assert!((p.duration_s() - 7.0).abs() < 1e-12);
        assert!((p.speed_at(4.0) - 2.0).abs() < 1e-12);
        // Stopping is the mirror image.
        let q = SpeedProfile::new(2.0, 0.0, Some(0.5), 10.0).unwrap();
        assert!((q.duration_s() - 7.0).abs() < 1e-12);
        assert!(q.speed_at(10.0).abs() < 1e-12);
        // Time is monotone.
        let mut last = -1.0;
        for i in 0..=100 {
            let t = q.time_at(f64::from(i) * 0.1);
            assert!(t > last);
            last = t;
        }
        assert!(SpeedProfile::new(0.0, 2.0, Some(0.5), 3.0).is_none());
        assert!(SpeedProfile::new(1.0, 2.0, None, 30.0).is_none());
    }
}
