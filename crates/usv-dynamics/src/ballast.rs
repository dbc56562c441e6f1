//! Ballast g_0 (thesis eq. 2.27, Fossen 2021 eq. 4.47): water tanks of volume V_i at r_i
//! add the weights W_i = ρ g V_i.
//!
//! Eq. 2.27 writes g_0 = [0, 0, −ΣW_i, −Σ y_i W_i, Σ x_i W_i, 0]ᵀ (left-hand side sign, z
//! down). Here the weight W_i is applied along NED "down" rotated into BODY, so that for
//! small angles g_0 equals eq. 2.27 while trimmed or heeled equilibria stay consistent with
//! g(η) (the surge and sway components of buoyancy and ballast weight cancel).

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// A ballast tank.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallastTank {
    /// A label.
    pub name: String,
    /// Tank volume (m³).
    pub volume_m3: f64,
    /// Filling fraction, 0 (empty) to 1 (full).
    pub fill: f64,
    /// Centre of the water in the tank, BODY axes relative to CO (m).
    pub position_m: [f64; 3],
}

/// g_0 for a set of tanks at attitude R = R_zyx(φ, θ, ψ).
///
/// ```
/// use nalgebra::Matrix3;
/// use usv_dynamics::ballast::{ballast_force, BallastTank};
/// let t = BallastTank { name: "fwd".into(), volume_m3: 10.0, fill: 1.0, position_m: [5.0, 0.0, 1.0] };
/// let g0 = ballast_force(&[t], 1025.0, 9.81, &Matrix3::identity());
/// let w = 1025.0 * 9.81 * 10.0;
/// assert!((g0[2] + w).abs() < 1e-6 && (g0[4] - 5.0 * w).abs() < 1e-6); // eq. 2.27
/// ```
pub fn ballast_force(
    tanks: &[BallastTank],
    rho_kg_m3: f64,
    g_m_s2: f64,
    rotation: &Matrix3<f64>,
) -> Vector6<f64> {
    let down_body = rotation.transpose() * Vector3::new(0.0, 0.0, 1.0);
    let mut g0 = Vector6::zeros();
    for t in tanks {
        let w = rho_kg_m3 * g_m_s2 * t.volume_m3 * t.fill;
        let f = down_body * w;
        let r = Vector3::from(t.position_m);
        let m = r.cross(&f);
        // left-hand side sign: g_0 = −(force, moment) of the weight
        g0 -= Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }
    g0
}

/// The tanks of [`ballast_force`] lumped once: the total weight W = Σ W_i and its first
/// moment Σ W_i r_i, so that g_0 = −[W d; (Σ W_i r_i) × d] with d = Rᵀ (0, 0, 1) the NED
/// "down" in BODY. This is what the model evaluates at every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallastLoad {
    weight_n: f64,
    moment_n_m: Vector3<f64>,
}

impl BallastLoad {
    /// The lumped weight of `tanks`.
    pub fn new(tanks: &[BallastTank], rho_kg_m3: f64, g_m_s2: f64) -> Self {
        let mut load = Self {
            weight_n: 0.0,
            moment_n_m: Vector3::zeros(),
        };
        for t in tanks {
            let w = rho_kg_m3 * g_m_s2 * t.volume_m3 * t.fill;
            load.weight_n += w;
            load.moment_n_m += Vector3::from(t.position_m) * w;
        }
        load
    }

    /// g_0 for NED "down" in BODY axes `down_body` = Rᵀ (0, 0, 1), the last row of R_zyx;
    /// equal to [`ballast_force`] up to rounding.
    ///
    /// ```
    /// use nalgebra::{Matrix3, Vector3};
    /// use usv_dynamics::ballast::{ballast_force, BallastLoad, BallastTank};
    /// let t = [BallastTank { name: "fwd".into(), volume_m3: 10.0, fill: 1.0, position_m: [5.0, 0.0, 1.0] }];
    /// let g0 = BallastLoad::new(&t, 1025.0, 9.81).force(&Vector3::z());
    /// assert!((g0 - ballast_force(&t, 1025.0, 9.81, &Matrix3::identity())).norm() < 1e-9);
    /// ```
    #[inline]
    pub fn force(&self, down_body: &Vector3<f64>) -> Vector6<f64> {
        let f = down_body * self.weight_n;
        let m = self.moment_n_m.cross(down_body);
        // left-hand side sign: g_0 = −(force, moment) of the weight
        -Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::rotation_zyx;

    #[test]
    fn matches_eq_2_27_at_zero_attitude() {
        let tanks = vec![
            BallastTank {
                name: "a".into(),
                volume_m3: 4.0,
                fill: 0.5,
                position_m: [-3.0, 2.0, 0.5],
            },
            BallastTank {
                name: "b".into(),
                volume_m3: 6.0,
                fill: 1.0,
                position_m: [7.0, -1.0, 1.0],
            },
        ];
        let g0 = ballast_force(&tanks, 1000.0, 10.0, &Matrix3::identity());
        let (wa, wb) = (1000.0 * 10.0 * 2.0, 1000.0 * 10.0 * 6.0);
        let expect = Vector6::new(
            0.0,
            0.0,
            -(wa + wb),
            -(2.0 * wa - 1.0 * wb),
            -3.0 * wa + 7.0 * wb,
            0.0,
        );
        assert!((g0 - expect).norm() < 1e-6, "{g0} vs {expect}");
    }

    #[test]
    fn lumped_load_equals_the_sum_over_tanks() {
        let tanks: Vec<_> = [(4.0, 0.5, [-3.0, 2.0, 0.5]), (6.0, 1.0, [7.0, -1.0, 1.0])]
            .into_iter()
            .map(|(volume_m3, fill, position_m)| BallastTank {
                name: "t".into(),
                volume_m3,
                fill,
                position_m,
            })
            .collect();
        let load = BallastLoad::new(&tanks, 1025.0, 9.81);
        for (phi, theta, psi) in [(0.0, 0.0, 0.0), (0.2, -0.1, 1.0), (-0.4, 0.3, -2.5)] {
            let r = rotation_zyx(phi, theta, psi);
            let want = ballast_force(&tanks, 1025.0, 9.81, &r);
            let down = r.row(2).transpose();
            assert!((load.force(&down) - want).amax() <= 1e-12 * want.amax());
        }
    }

    #[test]
    fn weight_rotates_with_trim() {
        let t = [BallastTank {
            name: "a".into(),
            volume_m3: 1.0,
            fill: 1.0,
            position_m: [0.0, 0.0, 0.0],
        }];
        let g0 = ballast_force(&t, 1000.0, 10.0, &rotation_zyx(0.0, 0.1, 0.0));
        // bow up: the weight has a component towards the stern (−x) in BODY
        assert!((g0[0] - 1.0e4 * 0.1f64.sin()).abs() < 1e-9);
    }
}
