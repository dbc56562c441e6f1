//! The rigid-body mass matrix M_RB about the body origin CO (thesis eq. 2.16,
//! Fossen 2021 eq. 3.44), with the centre of gravity at r_g.

use nalgebra::{Matrix3, Matrix6, Vector3};

/// The skew-symmetric cross-product matrix: S(a) b = a × b.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// M_RB = [[m I, −m S(r_g)], [m S(r_g), I_o]] with I_o = I_g − m S(r_g)² (parallel axes).
///
/// `inertia_cg` is the inertia dyadic about the centre of gravity, `r_g` the CG in BODY axes
/// relative to CO.
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// let m = usv_dynamics::rigid_body::mass_matrix(1000.0, &Vector3::new(1.0, 0.0, 0.0),
///     &Matrix3::from_diagonal_element(10.0));
/// assert_eq!(m[(1, 5)], 1000.0);      // m x_g couples sway and yaw
/// assert_eq!(m[(5, 5)], 10.0 + 1000.0); // I_z + m x_g²
/// ```
pub fn mass_matrix(mass_kg: f64, r_g: &Vector3<f64>, inertia_cg: &Matrix3<f64>) -> Matrix6<f64> {
    let s = skew(r_g);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass_kg));
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mass_kg * s));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(mass_kg * s));
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia_cg - mass_kg * s * s));
    m
}

/// The inertia dyadic about the CG from radii of gyration (principal axes along BODY).
pub fn inertia_from_radii(mass_kg: f64, radii_m: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(
        mass_kg * radii_m.x * radii_m.x,
        mass_kg * radii_m.y * radii_m.y,
        mass_kg * radii_m.z * radii_m.z,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_matrix_is_symmetric_and_matches_parallel_axis() {
        let r_g = Vector3::new(-1.9, 0.1, 0.6);
        let ig = inertia_from_radii(4.0e5, &Vector3::new(3.8, 7.2, 7.2));
        let m = mass_matrix(4.0e5, &r_g, &ig);
        assert!((m - m.transpose()).norm() < 1e-6);
        // I_x about CO = I_xg + m (y_g² + z_g²)
        let ix = ig[(0, 0)] + 4.0e5 * (0.1f64.powi(2) + 0.6f64.powi(2));
        assert!((m[(3, 3)] - ix).abs() < 1e-6);
        assert!(m.cholesky().is_some());
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 4.0, -1.0);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-14);
    }
}
