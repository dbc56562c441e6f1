//! The 6×6 matrices of a hull that is symmetric port and starboard (M_RB, M_A, D_L and M⁻¹
//! of both R/V Gunnerus presets): their longitudinal motions (surge, heave, pitch) and
//! lateral ones (sway, roll, yaw) do not couple, so each matrix is two 3×3 blocks and its
//! products with a vector take half the work (Fossen 2021, §6.5: the decoupled
//! longitudinal and lateral models).
//!
//! The blocks are found, not assumed: a matrix with any non-zero entry between the two
//! groups is multiplied whole. The two products give the same numbers, bit for bit: a
//! row's sum runs over its columns in the same order, and what the blocks leave out are
//! products with exact zeros.

use nalgebra::{Matrix6, Vector3, Vector6};

/// The longitudinal degrees of freedom: surge, heave, pitch.
const LONGITUDINAL: [usize; 3] = [0, 2, 4];
/// The lateral degrees of freedom: sway, roll, yaw.
const LATERAL: [usize; 3] = [1, 3, 5];

/// A 6×6 matrix ready to multiply vectors: two 3×3 blocks when the longitudinal and
/// lateral motions decouple, the whole matrix otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Matrix6Product {
    /// Rows (and columns) `LONGITUDINAL` and `LATERAL`, `[group][row][column]`.
    Decoupled([[[f64; 3]; 3]; 2]),
    /// Any other matrix.
    Dense(Matrix6<f64>),
}

impl Matrix6Product {
    /// Splits `m` into its blocks if every entry between the two groups is zero.
    pub(crate) fn new(m: &Matrix6<f64>) -> Self {
        let coupled = LONGITUDINAL.iter().any(|&i| {
            LATERAL
                .iter()
                .any(|&j| m[(i, j)] != 0.0 || m[(j, i)] != 0.0)
        });
        if coupled {
            return Self::Dense(*m);
        }
        let block = |dofs: [usize; 3]| dofs.map(|i| dofs.map(|j| m[(i, j)]));
        Self::Decoupled([block(LONGITUDINAL), block(LATERAL)])
    }

    /// Whether the matrix was split into its two blocks.
    #[cfg(test)]
    pub(crate) fn is_decoupled(&self) -> bool {
        matches!(self, Self::Decoupled(_))
    }

    /// M v.
    #[inline]
    pub(crate) fn mul(&self, v: &Vector6<f64>) -> Vector6<f64> {
        match self {
            Self::Decoupled(blocks) => {
                let mut out = Vector6::zeros();
                for (block, dofs) in blocks.iter().zip([LONGITUDINAL, LATERAL]) {
                    let x = dofs.map(|j| v[j]);
                    for (row, &i) in block.iter().zip(&dofs) {
                        out[i] = row[0] * x[0] + row[1] * x[1] + row[2] * x[2];
                    }
                }
                out
            }
            Self::Dense(m) => m * v,
        }
    }

    /// M [v; 0]: the first three columns of M times `v` (a linear velocity or its rate).
    #[inline]
    pub(crate) fn mul_linear(&self, v: &Vector3<f64>) -> Vector6<f64> {
        match self {
            Self::Decoupled([lon, lat]) => {
                // longitudinal rows see surge and heave (columns 0 and 2, the blocks' 0
                // and 1), lateral rows sway (column 1, the block's 0)
                let mut out = Vector6::zeros();
                for (row, &i) in lon.iter().zip(&LONGITUDINAL) {
                    out[i] = row[0] * v.x + row[1] * v.z;
                }
                for (row, &i) in lat.iter().zip(&LATERAL) {
                    out[i] = row[0] * v.y;
                }
                out
            }
            Self::Dense(m) => m.fixed_columns::<3>(0) * v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::vessel::Vessel;

    /// A few thousand pseudo-random numbers of all signs and magnitudes (xorshift).
    fn numbers(seed: u64) -> impl Iterator<Item = f64> {
        let mut s = seed;
        std::iter::from_fn(move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let unit = (s >> 11) as f64 / (1u64 << 53) as f64;
            Some((unit - 0.5) * 10f64.powi((s % 13) as i32 - 6))
        })
    }

    #[test]
    fn blocks_give_the_whole_products_bit_for_bit() {
        let v = Vessel::gunnerus();
        let model = Model::new(v.clone()).unwrap();
        let matrices = [
            *model.rigid_body_mass(),
            *model.added_mass(),
            model.damping().linear,
            *model.mass_matrix_inverse(),
            Vessel::gunnerus_2019().added_mass(),
            Vessel::gunnerus_2019().damping().linear,
        ];
        let mut x = numbers(7);
        for m in &matrices {
            let split = Matrix6Product::new(m);
            assert!(split.is_decoupled(), "{m}");
            for _ in 0..500 {
                let nu = Vector6::from_fn(|_, _| x.next().unwrap());
                let lin = Vector3::from_fn(|_, _| x.next().unwrap());
                assert_eq!(split.mul(&nu), m * nu);
                assert_eq!(split.mul_linear(&lin), m.fixed_columns::<3>(0) * lin);
            }
        }
    }

    #[test]
    fn a_coupled_matrix_is_multiplied_whole() {
        let mut m = Vessel::gunnerus().damping().linear;
        m[(0, 5)] = 1.0; // surge from yaw: not a symmetric hull
        let split = Matrix6Product::new(&m);
        assert!(!split.is_decoupled());
        let nu = Vector6::new(1.0, -2.0, 0.5, 0.1, -0.2, 0.3);
        assert_eq!(split.mul(&nu), m * nu);
        assert_eq!(split.mul(&nu)[0], m[(0, 0)] + 0.3);
    }
}
