//! Hydrodynamic damping D(ν_r) = D_L + D_NL(ν_r) with ν_r = ν − ν_c the velocity relative
//! to the water (thesis eq. 2.21–2.25).
//!
//! The nonlinear part is the quadratic (cross-flow drag) form of the published R/V Gunnerus
//! manoeuvring models: D_NL(ν_r) = diag(d_1 |ν_r1|, …, d_6 |ν_r6|), so that e.g. the surge
//! resistance is X = −(d_L11 u_r + d_1 |u_r| u_r).

use nalgebra::{Matrix6, Vector6};

/// Linear plus quadratic damping.
#[derive(Debug, Clone, PartialEq)]
pub struct Damping {
    /// D_L (N, N·m per m/s, rad/s).
    pub linear: Matrix6<f64>,
    /// The quadratic coefficients d_i (N per (m/s)², N·m per (rad/s)²).
    pub quadratic: Vector6<f64>,
}

impl Damping {
    /// D(ν_r) as a matrix.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use usv_dynamics::damping::Damping;
    /// let d = Damping { linear: Matrix6::identity() * 10.0, quadratic: Vector6::repeat(2.0) };
    /// let nu = Vector6::new(3.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    /// assert_eq!(d.force(&nu)[0], 10.0 * 3.0 + 2.0 * 9.0);
    /// ```
    pub fn matrix(&self, nu_r: &Vector6<f64>) -> Matrix6<f64> {
        let mut d = self.linear;
        for i in 0..6 {
            d[(i, i)] += self.quadratic[i] * nu_r[i].abs();
        }
        d
    }

    /// D(ν_r) ν_r, the damping force (acts against the motion on the left-hand side).
    #[inline]
    pub fn force(&self, nu_r: &Vector6<f64>) -> Vector6<f64> {
        self.force_of_linear(nu_r, self.linear * nu_r)
    }

    /// [`Self::force`] from its linear part D_L ν_r, worked out by the caller (the model
    /// multiplies its decoupled blocks, see [`crate::decoupled`]).
    #[inline]
    pub(crate) fn force_of_linear(
        &self,
        nu_r: &Vector6<f64>,
        linear: Vector6<f64>,
    ) -> Vector6<f64> {
        let mut f = linear;
        for i in 0..6 {
            f[i] += self.quadratic[i] * nu_r[i].abs() * nu_r[i];
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_and_force_agree_and_dissipate() {
        let mut l = Matrix6::from_diagonal(&Vector6::new(1e3, 1.7e5, 6e6, 6.8e5, 7.6e8, 1e7));
        l[(1, 5)] = 1e4;
        l[(5, 1)] = 1e4;
        let d = Damping {
            linear: l,
            quadratic: Vector6::new(1604.7, 18889.0, 0.0, 0.0, 0.0, 2.9e8),
        };
        let nu = Vector6::new(4.0, -0.5, 0.01, 0.02, 0.0, -0.07);
        assert!((d.matrix(&nu) * nu - d.force(&nu)).norm() < 1e-9 * d.force(&nu).norm());
        assert!(nu.dot(&d.force(&nu)) > 0.0);
        // odd in ν
        assert!((d.force(&-nu) + d.force(&nu)).norm() < 1e-9);
    }
}
