//! Heading sets: headings given by integer direction vectors, so that a straight move along a
//! heading lands exactly on a grid cell.

use serde::{Deserialize, Serialize};

/// An ordered set of headings, each the direction of an integer grid vector `(dx, dy)`
/// (map frame: x east, y north, heading counter-clockwise from east).
///
/// ```
/// use usv_lattice::lattice::HeadingSet;
/// let h = HeadingSet::nonuniform16();
/// assert_eq!(h.len(), 16);
/// assert!((h.angle_rad(1) - (1.0f64).atan2(2.0)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct HeadingSet {
    directions: Vec<[i32; 2]>,
    /// `Some(n)` for `n` uniformly spaced headings that integer vectors cannot represent
    /// exactly (see [`HeadingSet::uniform`]): angles are then `k·2π/n`, and `directions`
    /// hold integer approximations only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    uniform: Option<u32>,
}

impl HeadingSet {
    /// The thesis' 8 uniform headings: multiples of 45°.
    pub fn uniform8() -> Self {
        Self::from_first_octant(&[[1, 0]])
    }

    /// `n` uniformly spaced headings, `k·2π/n` counter-clockwise from east (as SBPL `.mprim`
    /// files with `numberofangles: n` use). For `n` = 4 or 8 this is the exact integer-vector
    /// set (`uniform(8) == uniform8()`); for other `n` the angles are exact but
    /// [`HeadingSet::direction`] returns only an integer approximation (the direction scaled
    /// to length ≈ 1000, reduced), so straight moves need not land on cells: check
    /// [`HeadingSet::is_integer_exact`]. Returns `None` for `n` = 0 or `n` > 65535.
    ///
    /// ```
    /// use usv_lattice::lattice::HeadingSet;
    /// assert_eq!(HeadingSet::uniform(8), Some(HeadingSet::uniform8()));
    /// let h = HeadingSet::uniform(16).unwrap();
    /// assert!((h.angle_rad(1) - std::f64::consts::PI / 8.0).abs() < 1e-15);
    /// assert!(!h.is_integer_exact());
    /// ```
    pub fn uniform(n: usize) -> Option<Self> {
        match n {
            0 => None,
            8 => Some(Self::uniform8()),
            4 => Some(Self {
                directions: vec![[1, 0], [0, 1], [-1, 0], [0, -1]],
                uniform: None,
            }),
            n if n > usize::from(u16::MAX) => None,
            n => {
                let directions = (0..n)
                    .map(|k| {
                        let a = uniform_angle(k, n);
                        let (x, y) = ((1000.0 * a.cos()).round(), (1000.0 * a.sin()).round());
                        let (x, y) = (x as i32, y as i32);
                        let g = gcd(x.unsigned_abs(), y.unsigned_abs()).max(1) as i32;
                        [x / g, y / g]
                    })
                    .collect();
                Some(Self {
                    directions,
                    uniform: Some(n as u32),
                })
            }
        }
    }

    /// True if every heading is exactly the direction of its integer vector (all sets except
    /// [`HeadingSet::uniform`] with `n` other than 4 or 8).
    pub fn is_integer_exact(&self) -> bool {
        self.uniform.is_none()
    }

    /// True if the headings are uniformly spaced (`k·2π/n`), exactly or by their vectors.
    pub fn is_uniform(&self) -> bool {
        let n = self.len();
        n > 0
            && (0..n)
                .all(|k| angle_difference(self.angle_rad(k), uniform_angle(k, n)).abs() < 1e-12)
    }

    /// 16 non-uniform headings from (1,0), (2,1), (1,1), (1,2) and their symmetric images
    /// (as Nav2's Smac lattice and SBPL's non-uniform sets use).
    pub fn nonuniform16() -> Self {
        Self::from_first_octant(&[[1, 0], [2, 1]])
    }

    /// 32 non-uniform headings from (1,0), (4,1), (2,1), (4,3), (1,1) and their images.
    pub fn nonuniform32() -> Self {
        Self::from_first_octant(&[[1, 0], [4, 1], [2, 1], [4, 3]])
    }

    /// Builds a set from explicit direction vectors, in the given order.
    /// Returns `None` if a vector is zero or two vectors point the same way.
    pub fn from_directions(directions: Vec<[i32; 2]>) -> Option<Self> {
        let set = Self {
            directions,
            uniform: None,
        };
        let n = set.len();
        for i in 0..n {
            let [x, y] = set.directions[i];
            if x == 0 && y == 0 {
                return None;
            }
            for j in 0..i {
                let [u, v] = set.directions[j];
                if x * v - y * u == 0 && x * u + y * v > 0 {
                    return None;
                }
            }
        }
        Some(set)
    }

    /// Vectors of the first octant (from (1,0) up to but excluding (1,1)) mirrored into all
    /// eight octants, ordered counter-clockwise from east.
    fn from_first_octant(octant: &[[i32; 2]]) -> Self {
        let mut first_quadrant: Vec<[i32; 2]> = octant.to_vec();
        first_quadrant.push([1, 1]);
        // Mirror about the diagonal: (x, y) -> (y, x), excluding (1,0)->(0,1) which starts
        // the next quadrant, in counter-clockwise order.
        for &[x, y] in octant.iter().skip(1).rev() {
            first_quadrant.push([y, x]);
        }
        let mut directions = Vec::with_capacity(first_quadrant.len() * 4);
        for quarter in 0..4 {
            for &[x, y] in &first_quadrant {
                // Rotate by quarter × 90° counter-clockwise.
                let (x, y) = match quarter {
                    0 => (x, y),
                    1 => (-y, x),
                    2 => (-x, -y),
                    _ => (y, -x),
                };
                directions.push([x, y]);
            }
        }
        Self {
            directions,
            uniform: None,
        }
    }

    /// Number of headings.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// True if the set has no heading.
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The integer direction vector of heading `index` (an approximation for a
    /// [`HeadingSet::uniform`] set that is not [`HeadingSet::is_integer_exact`]).
    pub fn direction(&self, index: usize) -> [i32; 2] {
        self.directions[index]
    }

    /// All direction vectors, in index order.
    pub fn directions(&self) -> &[[i32; 2]] {
        &self.directions
    }

    /// The angle of heading `index` in radians, in (−π, π].
    pub fn angle_rad(&self, index: usize) -> f64 {
        if let Some(n) = self.uniform {
            assert!(index < n as usize, "heading index {index} out of range");
            let a = uniform_angle(index, n as usize);
            return if a > std::f64::consts::PI {
                a - std::f64::consts::TAU
            } else {
                a
            };
        }
        let [x, y] = self.directions[index];
        f64::from(y).atan2(f64::from(x))
    }

    /// The angle of heading `index` as SBPL's `DiscTheta2ContNew` computes it, in [0, 2π):
    /// `index · (2π / n)` for a uniform set, else [`Self::angle_rad`] moved into [0, 2π).
    pub fn sbpl_angle_rad(&self, index: usize) -> f64 {
        if let Some(n) = self.uniform {
            assert!(index < n as usize, "heading index {index} out of range");
            return index as f64 * (std::f64::consts::TAU / f64::from(n));
        }
        let a = self.angle_rad(index);
        if a < 0.0 {
            a + std::f64::consts::TAU
        } else {
            a
        }
    }

    /// The index of the heading nearest to `angle_rad` (any winding).
    pub fn nearest(&self, angle_rad: f64) -> usize {
        let mut best = (f64::INFINITY, 0);
        for i in 0..self.len() {
            let d = angle_difference(self.angle_rad(i), angle_rad).abs();
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
}

/// `k·2π/n` in [0, 2π).
fn uniform_angle(k: usize, n: usize) -> f64 {
    std::f64::consts::TAU * k as f64 / n as f64
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `a − b` wrapped into (−π, π].
pub fn angle_difference(a: f64, b: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut d = (a - b).rem_euclid(TAU);
    if d > PI {
        d -= TAU;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_counter_clockwise_and_distinct() {
        for set in [
            HeadingSet::uniform8(),
            HeadingSet::nonuniform16(),
            HeadingSet::nonuniform32(),
        ] {
            assert!(HeadingSet::from_directions(set.directions().to_vec()).is_some());
            assert_eq!(set.direction(0), [1, 0]);
            for i in 1..set.len() {
                let step = angle_difference(set.angle_rad(i), set.angle_rad(i - 1));
                assert!(
                    step > 0.0,
                    "heading {i} is not counter-clockwise of {}",
                    i - 1
                );
            }
            assert_eq!(set.nearest(set.angle_rad(3) + 1e-3), 3);
        }
        assert_eq!(
            HeadingSet::nonuniform16().directions()[..5],
            [[1, 0], [2, 1], [1, 1], [1, 2], [0, 1]]
        );
        assert_eq!(HeadingSet::nonuniform32().len(), 32);
    }

    #[test]
    fn uniform_sets() {
        assert_eq!(HeadingSet::uniform(8).unwrap(), HeadingSet::uniform8());
        assert!(HeadingSet::uniform8().is_uniform());
        assert!(!HeadingSet::nonuniform16().is_uniform());
        assert!(HeadingSet::uniform(0).is_none());
        for n in [1, 3, 4, 5, 16, 36, 72] {
            let h = HeadingSet::uniform(n).unwrap();
            assert_eq!(h.len(), n);
            assert!(h.is_uniform(), "{n}");
            for k in 0..n {
                let want = std::f64::consts::TAU * k as f64 / n as f64;
                assert!(angle_difference(h.angle_rad(k), want).abs() < 1e-12);
                assert!(h.angle_rad(k) > -std::f64::consts::PI - 1e-12);
                assert!(h.angle_rad(k) <= std::f64::consts::PI);
                let [x, y] = h.direction(k);
                let a = f64::from(y).atan2(f64::from(x));
                assert!(angle_difference(a, want).abs() < 2e-3);
                assert_eq!(h.nearest(want + 1e-4), k);
            }
        }
        let h = HeadingSet::uniform(16).unwrap();
        let json = serde_json::to_string(&h).unwrap();
        assert_eq!(serde_json::from_str::<HeadingSet>(&json).unwrap(), h);
    }
}
