//! Coriolis and centripetal matrices C_RB(ν) and C_A(ν_r) (thesis eq. 2.18 and 2.20).
//!
//! Both use the skew-symmetric parametrisation of Fossen (2021, Theorem 3.2 and eq. 6.43):
//! for a symmetric mass matrix M = [[M11, M12], [M21, M22]],
//! C(ν) = [[0, −S(M11 ν1 + M12 ν2)], [−S(M11 ν1 + M12 ν2), −S(M21 ν1 + M22 ν2)]].
//! Its top-left block is zero and νᵀ C(ν) ν = 0, so C does no work. For the added mass this
//! is the thesis' eq. 2.20; for M_RB (with r_g) it is the parametrisation of eq. 2.18 that
//! is independent of the choice of origin.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::rigid_body::skew;

/// C(ν) for a symmetric mass matrix `m` (use M_RB for C_RB, M_A for C_A).
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use usv_dynamics::coriolis::coriolis_matrix;
/// let m = Matrix6::from_diagonal(&Vector6::new(2.0, 3.0, 4.0, 1.0, 1.5, 2.5));
/// let nu = Vector6::new(1.0, 0.2, 0.0, 0.0, 0.0, 0.1);
/// let c = coriolis_matrix(&m, &nu);
/// assert!((nu.dot(&(c * nu))).abs() < 1e-12); // no work
/// assert_eq!(c.fixed_view::<3, 3>(0, 0).norm(), 0.0); // top-left block zero
/// ```
pub fn coriolis_matrix(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let p = m * nu;
    let s1 = skew(&Vector3::new(p[0], p[1], p[2]));
    let s2 = skew(&Vector3::new(p[3], p[4], p[5]));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-s2));
    c
}

/// C(ν) ν without forming the matrix: with p = M ν,
/// C(ν) ν = [ν2 × p1; ν1 × p1 + ν2 × p2]. This is what the simulation evaluates.
#[inline]
pub fn coriolis_force(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    coriolis_force_of_momentum(nu, &(m * nu))
}

/// [`coriolis_force`] from the momentum p = M ν, worked out by the caller (the model
/// multiplies its decoupled blocks, see [`crate::decoupled`]).
#[inline]
pub(crate) fn coriolis_force_of_momentum(nu: &Vector6<f64>, p: &Vector6<f64>) -> Vector6<f64> {
    let p1 = Vector3::new(p[0], p[1], p[2]);
    let p2 = Vector3::new(p[3], p[4], p[5]);
    let v1 = Vector3::new(nu[0], nu[1], nu[2]);
    let v2 = Vector3::new(nu[3], nu[4], nu[5]);
    let f = v2.cross(&p1);
    let t = v1.cross(&p1) + v2.cross(&p2);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid_body::{inertia_from_radii, mass_matrix};

    #[test]
    fn fast_form_equals_matrix_form_and_does_no_work() {
        let m = mass_matrix(
            4.18e5,
            &Vector3::new(-1.9, 0.0, 0.3),
            &inertia_from_radii(4.18e5, &Vector3::new(3.84, 7.225, 7.225)),
        );
        let nu = Vector6::new(5.0, -0.4, 0.05, 0.02, -0.01, 0.08);
        let c = coriolis_matrix(&m, &nu);
        assert!((c * nu - coriolis_force(&m, &nu)).norm() < 1e-6 * (c * nu).norm());
        assert!(nu.dot(&(c * nu)).abs() < 1e-6);
        // skew-symmetric
        assert!((c + c.transpose()).norm() < 1e-9 * c.norm());
    }

    #[test]
    fn rigid_body_centripetal_force_in_a_turn() {
        // Pure mass m at CO, surge u and yaw r: the centripetal force in sway is m u r.
        let m = mass_matrix(
            1000.0,
            &Vector3::zeros(),
            &inertia_from_radii(1000.0, &Vector3::new(1.0, 1.0, 1.0)),
        );
        let nu = Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.5);
        let f = coriolis_force(&m, &nu);
        assert!((f[1] - 1000.0 * 2.0 * 0.5).abs() < 1e-9);
    }
}
