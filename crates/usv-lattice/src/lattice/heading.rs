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
}

impl HeadingSet {
    /// The thesis' 8 uniform headings: multiples of 45°.
    pub fn uniform8() -> Self {
        Self::from_first_octant(&[[1, 0]])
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
        let set = Self { directions };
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
        Self { directions }
    }

    /// Number of headings.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// True if the set has no heading.
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The integer direction vector of heading `index`.
    pub fn direction(&self, index: usize) -> [i32; 2] {
        self.directions[index]
    }

    /// All direction vectors, in index order.
    pub fn directions(&self) -> &[[i32; 2]] {
        &self.directions
    }

    /// The angle of heading `index` in radians, in (−π, π].
    pub fn angle_rad(&self, index: usize) -> f64 {
        let [x, y] = self.directions[index];
        f64::from(y).atan2(f64::from(x))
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
}
