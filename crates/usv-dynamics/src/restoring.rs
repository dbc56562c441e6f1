//! Hydrostatic restoring g(η) of a surface vessel (thesis eq. 2.26, Fossen 2021 eq. 4.37):
//!
//! g(η) = [ −ρg ∫₀ᶻ A_wp(ζ)dζ · sin θ,
//!           ρg ∫₀ᶻ A_wp(ζ)dζ · cos θ sin φ,
//!           ρg ∫₀ᶻ A_wp(ζ)dζ · cos θ cos φ,
//!           ρg ∇ GM_T sin φ cos θ cos φ,
//!           ρg ∇ GM_L sin θ cos θ cos φ,
//!           0 ],
//!
//! with z the heave (down) from the equilibrium waterline and A_wp(ζ) = A_wp + a ζ (a = 0:
//! wall-sided), so that ∫₀ᶻ A_wp(ζ)dζ = A_wp z + a z²/2.

use nalgebra::Vector6;

/// The hydrostatic data behind g(η).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restoring {
    /// ρ g (N/m³).
    pub rho_g: f64,
    /// Displaced volume ∇ (m³).
    pub volume_m3: f64,
    /// Waterplane area A_wp at the equilibrium waterline (m²).
    pub waterplane_area_m2: f64,
    /// dA_wp/dz (m²/m, z down): positive when the hull flares out below the waterline.
    pub waterplane_area_rate_m2_m: f64,
    /// Transverse metacentric height (m).
    pub gm_t_m: f64,
    /// Longitudinal metacentric height (m).
    pub gm_l_m: f64,
}

impl Restoring {
    /// ∫₀ᶻ A_wp(ζ) dζ (m³).
    #[inline]
    pub fn waterplane_integral(&self, z_m: f64) -> f64 {
        self.waterplane_area_m2 * z_m + 0.5 * self.waterplane_area_rate_m2_m * z_m * z_m
    }

    /// g(η).
    ///
    /// ```
    /// use nalgebra::Vector6;
    /// use usv_dynamics::restoring::Restoring;
    /// let r = Restoring { rho_g: 1025.0 * 9.81, volume_m3: 400.0, waterplane_area_m2: 230.0,
    ///     waterplane_area_rate_m2_m: 0.0, gm_t_m: 2.6, gm_l_m: 31.0 };
    /// let g = r.force(&Vector6::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0));
    /// assert!((g[2] - 1025.0 * 9.81 * 230.0 * 0.1).abs() < 1e-6); // pushes back up
    /// ```
    #[inline]
    pub fn force(&self, eta: &Vector6<f64>) -> Vector6<f64> {
        let (sphi, cphi) = eta[3].sin_cos();
        let (sth, cth) = eta[4].sin_cos();
        self.force_trig(eta[2], sphi, cphi, sth, cth)
    }

    /// g(η) from the heave and precomputed sines and cosines of φ and θ.
    #[inline]
    pub fn force_trig(&self, z_m: f64, sphi: f64, cphi: f64, sth: f64, cth: f64) -> Vector6<f64> {
        let heave = self.rho_g * self.waterplane_integral(z_m);
        let disp = self.rho_g * self.volume_m3;
        Vector6::new(
            -heave * sth,
            heave * cth * sphi,
            heave * cth * cphi,
            disp * self.gm_t_m * sphi * cth * cphi,
            disp * self.gm_l_m * sth * cth * cphi,
            0.0,
        )
    }

    /// The linearised restoring matrix G = ∂g/∂η at η = 0:
    /// diag(0, 0, ρg A_wp, ρg∇ GM_T, ρg∇ GM_L, 0).
    pub fn linear_matrix(&self) -> nalgebra::Matrix6<f64> {
        let disp = self.rho_g * self.volume_m3;
        nalgebra::Matrix6::from_diagonal(&Vector6::new(
            0.0,
            0.0,
            self.rho_g * self.waterplane_area_m2,
            disp * self.gm_t_m,
            disp * self.gm_l_m,
            0.0,
        ))
    }

    /// The potential energy of the small-angle restoring field (J):
    /// ρg(A_wp z²/2 + a z³/6) + ρg∇(GM_T φ² + GM_L θ²)/2 (use for energy checks).
    pub fn potential_energy(&self, eta: &Vector6<f64>) -> f64 {
        let z = eta[2];
        let disp = self.rho_g * self.volume_m3;
        self.rho_g
            * (0.5 * self.waterplane_area_m2 * z * z
                + self.waterplane_area_rate_m2_m * z * z * z / 6.0)
            + 0.5 * disp * (self.gm_t_m * eta[3] * eta[3] + self.gm_l_m * eta[4] * eta[4])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r() -> Restoring {
        Restoring {
            rho_g: 1025.0 * 9.81,
            volume_m3: 407.8,
            waterplane_area_m2: 232.2,
            waterplane_area_rate_m2_m: 10.0,
            gm_t_m: 2.663,
            gm_l_m: 31.545,
        }
    }

    #[test]
    fn zero_at_equilibrium_and_linearisation_matches() {
        let r = r();
        assert_eq!(r.force(&Vector6::zeros()), Vector6::zeros());
        let g = r.linear_matrix();
        for i in 2..5 {
            let mut e = Vector6::zeros();
            e[i] = 1e-6;
            let num = (r.force(&e) - r.force(&-e)) / 2e-6;
            assert!((num[i] - g[(i, i)]).abs() < 1e-6 * g[(i, i)], "dof {i}");
        }
    }

    #[test]
    fn waterplane_integral_is_exact_for_linear_area() {
        let r = r();
        // ∫₀^0.5 (232.2 + 10 ζ) dζ = 116.1 + 1.25
        assert!((r.waterplane_integral(0.5) - 117.35).abs() < 1e-12);
    }

    #[test]
    fn restoring_is_gradient_of_potential_for_small_motions() {
        let r = r();
        let eta = Vector6::new(0.0, 0.0, 0.02, 0.01, -0.005, 0.0);
        for i in 2..5 {
            let mut e = eta;
            e[i] += 1e-7;
            let mut m = eta;
            m[i] -= 1e-7;
            let grad = (r.potential_energy(&e) - r.potential_energy(&m)) / 2e-7;
            assert!(
                (grad - r.force(&eta)[i]).abs() < 1e-3 * r.force(&eta)[i].abs(),
                "dof {i}"
            );
        }
    }
}
