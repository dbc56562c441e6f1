//! The eight symmetries of the square grid (the dihedral group D4), used to make every
//! primitive of a start heading from a canonical one.
//!
//! A symmetry first mirrors across the x axis (if `mirror`), then rotates by
//! `quarter_turns` × 90° counter-clockwise. Both steps map integer cells to integer cells
//! exactly, so an image of a primitive ends exactly on the lattice when its original does.

use std::f64::consts::FRAC_PI_2;

/// One of the eight grid symmetries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridSymmetry {
    /// Mirror across the x axis first (y → −y).
    pub mirror: bool,
    /// Then rotate by this many quarter turns counter-clockwise (taken modulo 4).
    pub quarter_turns: u8,
}

impl GridSymmetry {
    /// The identity.
    pub const IDENTITY: Self = Self {
        mirror: false,
        quarter_turns: 0,
    };

    /// All eight, in a fixed order: rotations first, then mirrored rotations.
    pub fn all() -> [Self; 8] {
        let mut out = [Self::IDENTITY; 8];
        for (i, s) in out.iter_mut().enumerate() {
            *s = Self {
                mirror: i >= 4,
                quarter_turns: (i % 4) as u8,
            };
        }
        out
    }

    /// Maps an integer cell offset.
    pub fn apply_cell(self, [x, y]: [i32; 2]) -> [i32; 2] {
        let y = if self.mirror { -y } else { y };
        match self.quarter_turns % 4 {
            0 => [x, y],
            1 => [-y, x],
            2 => [-x, -y],
            _ => [y, -x],
        }
    }

    /// Maps a point in metres (exactly: only negations and swaps).
    pub fn apply_point(self, x: f64, y: f64) -> (f64, f64) {
        let y = if self.mirror { -y } else { y };
        match self.quarter_turns % 4 {
            0 => (x, y),
            1 => (-y, x),
            2 => (-x, -y),
            _ => (y, -x),
        }
    }

    /// Maps a heading angle.
    pub fn apply_heading(self, heading_rad: f64) -> f64 {
        let h = if self.mirror {
            -heading_rad
        } else {
            heading_rad
        };
        h + f64::from(self.quarter_turns) * FRAC_PI_2
    }

    /// Maps a signed curvature (a mirror turns left into right).
    pub fn apply_curvature(self, curvature_1_m: f64) -> f64 {
        if self.mirror {
            -curvature_1_m
        } else {
            curvature_1_m
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_points_and_headings_agree() {
        for s in GridSymmetry::all() {
            for cell in [[1, 0], [2, 1], [-3, 5]] {
                let [cx, cy] = s.apply_cell(cell);
                let (px, py) = s.apply_point(f64::from(cell[0]), f64::from(cell[1]));
                assert_eq!((f64::from(cx), f64::from(cy)), (px, py));
                let h = s.apply_heading(f64::from(cell[1]).atan2(f64::from(cell[0])));
                let expected = f64::from(cy).atan2(f64::from(cx));
                assert!(crate::lattice::heading::angle_difference(h, expected).abs() < 1e-12);
            }
        }
    }
}
