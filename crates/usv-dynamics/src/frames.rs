//! Reference frames: the Euler-angle kinematics J_Θ(η) of the thesis' eq. 2.46–2.49
//! (Fossen 2021, ch. 2) and the NED ↔ ENU conversions.
//!
//! Conventions: NED (x north, y east, z down) for the dynamics; BODY axes x forward,
//! y starboard, z down; η = (x, y, z, φ, θ, ψ), ν = (u, v, w, p, q, r).
//! ENU is x east, y north, z up with a FLU body (x forward, y port, z up), as ROS' REP 103.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// R_zyx(φ, θ, ψ): the rotation BODY → NED (thesis eq. 2.47, Fossen 2021 eq. 2.18).
///
/// ```
/// use usv_dynamics::frames::rotation_zyx;
/// let r = rotation_zyx(0.0, 0.0, std::f64::consts::FRAC_PI_2);
/// let v = r * nalgebra::Vector3::new(1.0, 0.0, 0.0);
/// assert!((v.y - 1.0).abs() < 1e-12); // surge at heading 90° points east
/// ```
pub fn rotation_zyx(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    rotation_zyx_trig(&EulerTrig::new(phi, theta, psi))
}

/// The sines and cosines of (φ, θ, ψ), computed once per model evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerTrig {
    pub sphi: f64,
    pub cphi: f64,
    pub sth: f64,
    pub cth: f64,
    pub spsi: f64,
    pub cpsi: f64,
}

impl EulerTrig {
    #[inline]
    pub fn new(phi: f64, theta: f64, psi: f64) -> Self {
        Self::from_pairs(phi.sin_cos(), theta.sin_cos(), psi.sin_cos())
    }

    /// From the (sin, cos) pairs of roll, pitch and yaw, however they were worked out.
    #[inline]
    pub fn from_pairs(
        (sphi, cphi): (f64, f64),
        (sth, cth): (f64, f64),
        (spsi, cpsi): (f64, f64),
    ) -> Self {
        Self {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        }
    }
}

/// (sin(a + δ), cos(a + δ)) from (sin a, cos a), for the small step δ of an integrator
/// stage (RK4 evaluates at a + h·a', with h·a' ≈ 10⁻³ rad at dt = 0.01 s): the angle-sum
/// formulas, with sin δ and 1 − cos δ from their Taylor series. For |δ| ≤ 1/64 the first
/// omitted terms (δ⁹/9!, δ¹⁰/10!) are below 10⁻²⁰ relative, so this is sin and cos of a + δ
/// to rounding, at a fraction of the cost of `sin_cos`. Larger steps take `sin_cos` of
/// `a_plus_delta`, the angle itself.
///
/// ```
/// use usv_dynamics::frames::sin_cos_advanced;
/// let (a, d) = (2.0_f64, 1e-3);
/// let (s, c) = sin_cos_advanced(a.sin_cos(), d, a + d);
/// assert!((s - (a + d).sin()).abs() < 1e-15 && (c - (a + d).cos()).abs() < 1e-15);
/// ```
#[inline]
pub fn sin_cos_advanced((sa, ca): (f64, f64), delta: f64, a_plus_delta: f64) -> (f64, f64) {
    if delta.abs() > 1.0 / 64.0 {
        return a_plus_delta.sin_cos();
    }
    let d2 = delta * delta;
    let sin_d = delta * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
    // 1 − cos δ, so that the small corrections are added to sin a and cos a last
    let vers_d = d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40_320.0))));
    (
        sa + (ca * sin_d - sa * vers_d),
        ca - (sa * sin_d + ca * vers_d),
    )
}

impl EulerTrig {
    /// The sines and cosines of (φ + δφ, θ + δθ, ψ + δψ), see [`sin_cos_advanced`];
    /// `angles` are the advanced angles themselves.
    #[inline]
    pub fn advanced(&self, delta: [f64; 3], angles: [f64; 3]) -> Self {
        let (sphi, cphi) = sin_cos_advanced((self.sphi, self.cphi), delta[0], angles[0]);
        let (sth, cth) = sin_cos_advanced((self.sth, self.cth), delta[1], angles[1]);
        let (spsi, cpsi) = sin_cos_advanced((self.spsi, self.cpsi), delta[2], angles[2]);
        Self {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        }
    }
}

/// [`rotation_zyx`] from precomputed sines and cosines.
#[inline]
pub fn rotation_zyx_trig(e: &EulerTrig) -> Matrix3<f64> {
    let EulerTrig {
        sphi,
        cphi,
        sth,
        cth,
        spsi,
        cpsi,
    } = *e;
    Matrix3::new(
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )
}

/// T_Θ(φ, θ): BODY angular velocity → Euler angle rates (thesis eq. 2.48). Singular at
/// θ = ±π/2, which a surface vessel never reaches.
pub fn t_theta(phi: f64, theta: f64) -> Matrix3<f64> {
    t_theta_trig(&EulerTrig::new(phi, theta, 0.0))
}

/// [`t_theta`] from precomputed sines and cosines.
#[inline]
pub fn t_theta_trig(e: &EulerTrig) -> Matrix3<f64> {
    let EulerTrig {
        sphi,
        cphi,
        sth,
        cth,
        ..
    } = *e;
    // one division instead of three: tan θ = sin θ / cos θ and the last row share 1/cos θ
    let inv_cth = 1.0 / cth;
    let tth = sth * inv_cth;
    Matrix3::new(
        1.0,
        sphi * tth,
        cphi * tth,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi * inv_cth,
        cphi * inv_cth,
    )
}

/// T_Θ⁻¹(φ, θ) in closed form (Fossen 2021 eq. 2.30).
pub fn t_theta_inverse(phi: f64, theta: f64) -> Matrix3<f64> {
    let (sphi, cphi) = phi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    Matrix3::new(
        1.0,
        0.0,
        -sth,
        0.0,
        cphi,
        cth * sphi,
        0.0,
        -sphi,
        cth * cphi,
    )
}

/// J_Θ(η) = diag(R_zyx, T_Θ): η' = J_Θ(η) ν (thesis eq. 2.46).
pub fn j_theta(eta: &Vector6<f64>) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&rotation_zyx(eta[3], eta[4], eta[5]));
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&t_theta(eta[3], eta[4]));
    j
}

/// J_Θ(η)⁻¹ = diag(R_zyxᵀ, T_Θ⁻¹).
pub fn j_theta_inverse(eta: &Vector6<f64>) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&rotation_zyx(eta[3], eta[4], eta[5]).transpose());
    j.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&t_theta_inverse(eta[3], eta[4]));
    j
}

/// Wraps an angle to (−π, π].
///
/// An angle already in range is returned as it is (exactly, and without the `fmod` that
/// was a twentieth of a closed-loop step; through `rem_euclid` a negative angle came back
/// rounded to the ulp of 2π).
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

/// NED position (north, east, down) → ENU position (east, north, up).
pub fn ned_to_enu_position(p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p.y, p.x, -p.z)
}

/// ENU position → NED position (the same swap, it is its own inverse).
pub fn enu_to_ned_position(p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p.y, p.x, -p.z)
}

/// NED heading ψ (clockwise from north) → ENU yaw (counter-clockwise from east): π/2 − ψ.
///
/// ```
/// use usv_dynamics::frames::ned_to_enu_heading;
/// assert!((ned_to_enu_heading(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// ```
pub fn ned_to_enu_heading(psi_ned: f64) -> f64 {
    wrap_angle(std::f64::consts::FRAC_PI_2 - psi_ned)
}

/// ENU yaw → NED heading.
pub fn enu_to_ned_heading(yaw_enu: f64) -> f64 {
    wrap_angle(std::f64::consts::FRAC_PI_2 - yaw_enu)
}

/// The axis swap between NED and ENU (and between FRD and FLU body axes).
fn swap_ned_enu() -> Matrix3<f64> {
    Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0)
}

fn frd_flu() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
}

/// Z-Y-X Euler angles (φ, θ, ψ) of a rotation matrix.
pub fn euler_zyx(r: &Matrix3<f64>) -> Vector3<f64> {
    let phi = r[(2, 1)].atan2(r[(2, 2)]);
    let theta = -r[(2, 0)].clamp(-1.0, 1.0).asin();
    let psi = r[(1, 0)].atan2(r[(0, 0)]);
    Vector3::new(phi, theta, psi)
}

/// A full NED pose η (FRD body) → ENU pose (x east, y north, z up, roll, pitch, yaw of a
/// FLU body): R_enu = P R_ned P_b with P the NED/ENU swap and P_b = diag(1, −1, −1).
pub fn ned_to_enu_pose(eta: &Vector6<f64>) -> Vector6<f64> {
    let p = ned_to_enu_position(&Vector3::new(eta[0], eta[1], eta[2]));
    let r = swap_ned_enu() * rotation_zyx(eta[3], eta[4], eta[5]) * frd_flu();
    let e = euler_zyx(&r);
    Vector6::new(p.x, p.y, p.z, e.x, e.y, e.z)
}

/// An ENU pose (FLU body) → NED pose η (FRD body); the inverse of [`ned_to_enu_pose`].
pub fn enu_to_ned_pose(pose: &Vector6<f64>) -> Vector6<f64> {
    let p = enu_to_ned_position(&Vector3::new(pose[0], pose[1], pose[2]));
    let r = swap_ned_enu() * rotation_zyx(pose[3], pose[4], pose[5]) * frd_flu();
    let e = euler_zyx(&r);
    Vector6::new(p.x, p.y, p.z, e.x, e.y, e.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn etas() -> Vec<Vector6<f64>> {
        vec![
            Vector6::new(1.0, 2.0, 0.3, 0.1, -0.2, 0.7),
            Vector6::new(-5.0, 0.0, -0.1, -0.3, 0.25, -2.9),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 3.0),
        ]
    }

    #[test]
    fn j_times_inverse_is_identity() {
        for eta in etas() {
            let p = j_theta(&eta) * j_theta_inverse(&eta);
            assert!((p - Matrix6::identity()).norm() < 1e-12, "{p}");
            let numeric = j_theta(&eta).try_inverse().unwrap();
            assert!((numeric - j_theta_inverse(&eta)).norm() < 1e-10);
        }
    }

    #[test]
    fn advanced_sines_and_cosines_equal_sin_cos_to_rounding() {
        let mut k = 0.61_f64;
        for _ in 0..20_000 {
            k = (k * 997.0 + 0.123).fract();
            let a = 40.0 * (k - 0.5);
            let d = ((k * 13.0).fract() - 0.5) * 2.0 / 64.0 * 1.2; // both sides of 1/64
            let (s, c) = sin_cos_advanced(a.sin_cos(), d, a + d);
            let (s_ref, c_ref) = (a + d).sin_cos();
            // sin a, cos a and a + δ are each rounded: a few units of 1e-16, plus the
            // rounding of the angle a + δ itself (|a| ulp)
            let tol = 1e-15 + 2.0 * f64::EPSILON * a.abs();
            assert!(
                (s - s_ref).abs() < tol && (c - c_ref).abs() < tol,
                "{a} + {d}"
            );
        }
    }

    #[test]
    fn rotation_is_orthonormal() {
        let r = rotation_zyx(0.3, -0.4, 2.0);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        let e = euler_zyx(&r);
        assert!((e - Vector3::new(0.3, -0.4, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn ned_enu_round_trip() {
        for eta in etas() {
            let back = enu_to_ned_pose(&ned_to_enu_pose(&eta));
            for i in 0..6 {
                let d = if i >= 3 {
                    wrap_angle(back[i] - eta[i])
                } else {
                    back[i] - eta[i]
                };
                assert!(d.abs() < 1e-12, "component {i}: {} vs {}", back[i], eta[i]);
            }
        }
        // Heading north in NED is yaw π/2 in ENU; east (ψ = π/2) is yaw 0.
        let enu = ned_to_enu_pose(&Vector6::new(
            10.0,
            3.0,
            1.0,
            0.0,
            0.0,
            std::f64::consts::FRAC_PI_2,
        ));
        assert!(
            (enu[0] - 3.0).abs() < 1e-12
                && (enu[1] - 10.0).abs() < 1e-12
                && (enu[2] + 1.0).abs() < 1e-12
        );
        assert!(enu[5].abs() < 1e-12);
        assert!((enu_to_ned_heading(ned_to_enu_heading(1.2)) - 1.2).abs() < 1e-12);
    }

    #[test]
    fn heel_to_starboard_is_negative_enu_roll_of_flu_body() {
        // NED roll φ > 0 puts the starboard side down; in FLU (y to port) that is roll > 0
        // about the forward axis as well (same x axis), so roll keeps its sign.
        let enu = ned_to_enu_pose(&Vector6::new(0.0, 0.0, 0.0, 0.2, 0.0, 0.0));
        assert!((enu[3] - 0.2).abs() < 1e-12);
        // Pitch bow-up (θ > 0 in NED/FRD) is negative pitch about FLU's y (port) axis.
        let enu = ned_to_enu_pose(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.1, 0.0));
        assert!((enu[4] + 0.1).abs() < 1e-12);
    }
}
