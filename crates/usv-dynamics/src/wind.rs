//! Wind loads with Blendermann's (1994) coefficients (thesis eq. 2.34–2.45).
//!
//! Source of the table: W. Blendermann (1994), "Parameter identification of wind loads on
//! ships", J. Wind Eng. Ind. Aerodyn. 51, 339–351, as tabulated in T. I. Fossen (2021),
//! *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Table 10.x
//! (ch. 10.1.2), and in the MSS toolbox (`blendermann94.m`); the drilling vessel's ranges
//! (CD_l_AF(0) 0.70–1.00, CD_l_AF(π) 0.75–1.10) are replaced by their midpoints, as MSS does.
//!
//! With the relative wind angle γ (0 = wind from ahead) and speed V_rw:
//! CD_l = CD_l_AF(γ) A_Fw / A_Lw, CD_l_AF = CD_l_AF(0) for |γ| ≤ π/2 and CD_l_AF(π)
//! otherwise; den = 1 − δ/2 (1 − CD_l/CD_t) sin² 2γ;
//! CX = −CD_l (A_Lw/A_Fw) cos γ / den, CY = CD_t sin γ / den, CK = κ (s_H/H_m) CY,
//! CN = [s_L/L_oa − 0.18 (|γ| − π/2)] CY, with H_m = A_Lw/L_oa; and
//! τ_wind = q [CX A_Fw, CY A_Lw, 0, CK A_Lw H_m, 0, CN A_Lw L_oa], q = ρ_a V_rw²/2.
//! (The |γ| in CN keeps the yaw moment odd in γ; the table's formula is written for γ ∈ [0, π].)

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// Blendermann's 17 vessel types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BlendermannType {
    CarCarrier,
    CargoVesselLoaded,
    CargoVesselContainerOnDeck,
    ContainerShipLoaded,
    Destroyer,
    DivingSupportVessel,
    DrillingVessel,
    Ferry,
    FishingVessel,
    LiquefiedNaturalGasTanker,
    OffshoreSupplyVessel,
    PassengerLiner,
    ResearchVessel,
    SpeedBoat,
    TankerLoaded,
    TankerInBallast,
    Tender,
}

/// One row of Blendermann's table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BlendermannCoefficients {
    /// Transverse drag coefficient CD_t.
    pub cd_t: f64,
    /// Longitudinal drag coefficient CD_l_AF(0), wind from ahead.
    pub cd_l_af_bow: f64,
    /// Longitudinal drag coefficient CD_l_AF(π), wind from astern.
    pub cd_l_af_stern: f64,
    /// Cross-force parameter δ.
    pub delta: f64,
    /// Rolling-moment factor κ (CD_k).
    pub kappa: f64,
}

impl BlendermannType {
    /// All 17 types, in the table's order.
    pub const ALL: [BlendermannType; 17] = [
        Self::CarCarrier,
        Self::CargoVesselLoaded,
        Self::CargoVesselContainerOnDeck,
        Self::ContainerShipLoaded,
        Self::Destroyer,
        Self::DivingSupportVessel,
        Self::DrillingVessel,
        Self::Ferry,
        Self::FishingVessel,
        Self::LiquefiedNaturalGasTanker,
        Self::OffshoreSupplyVessel,
        Self::PassengerLiner,
        Self::ResearchVessel,
        Self::SpeedBoat,
        Self::TankerLoaded,
        Self::TankerInBallast,
        Self::Tender,
    ];

    /// The table row (Blendermann 1994 via Fossen 2021 Table 10.x).
    ///
    /// ```
    /// use usv_dynamics::wind::BlendermannType;
    /// let c = BlendermannType::ResearchVessel.coefficients();
    /// assert_eq!((c.cd_t, c.cd_l_af_bow, c.cd_l_af_stern, c.delta, c.kappa), (0.85, 0.55, 0.65, 0.60, 1.4));
    /// ```
    pub fn coefficients(self) -> BlendermannCoefficients {
        let (cd_t, bow, stern, delta, kappa) = match self {
            Self::CarCarrier => (0.95, 0.55, 0.60, 0.80, 1.2),
            Self::CargoVesselLoaded => (0.85, 0.65, 0.55, 0.40, 1.7),
            Self::CargoVesselContainerOnDeck => (0.85, 0.55, 0.50, 0.40, 1.4),
            Self::ContainerShipLoaded => (0.90, 0.55, 0.55, 0.40, 1.4),
            Self::Destroyer => (0.85, 0.60, 0.65, 0.65, 1.1),
            Self::DivingSupportVessel => (0.90, 0.60, 0.80, 0.55, 1.7),
            Self::DrillingVessel => (1.00, 0.85, 0.925, 0.10, 1.7),
            Self::Ferry => (0.90, 0.45, 0.50, 0.80, 1.1),
            Self::FishingVessel => (0.95, 0.70, 0.70, 0.40, 1.1),
            Self::LiquefiedNaturalGasTanker => (0.70, 0.60, 0.65, 0.50, 1.1),
            Self::OffshoreSupplyVessel => (0.90, 0.55, 0.80, 0.55, 1.2),
            Self::PassengerLiner => (0.90, 0.40, 0.40, 0.80, 1.2),
            Self::ResearchVessel => (0.85, 0.55, 0.65, 0.60, 1.4),
            Self::SpeedBoat => (0.90, 0.55, 0.60, 0.60, 1.1),
            Self::TankerLoaded => (0.70, 0.90, 0.55, 0.40, 3.1),
            Self::TankerInBallast => (0.70, 0.75, 0.55, 0.40, 2.2),
            Self::Tender => (0.85, 0.55, 0.55, 0.65, 1.1),
        };
        BlendermannCoefficients {
            cd_t,
            cd_l_af_bow: bow,
            cd_l_af_stern: stern,
            delta,
            kappa,
        }
    }

    /// The preset name (kebab-case), as in vessel files.
    pub fn name(self) -> &'static str {
        match self {
            Self::CarCarrier => "car-carrier",
            Self::CargoVesselLoaded => "cargo-vessel-loaded",
            Self::CargoVesselContainerOnDeck => "cargo-vessel-container-on-deck",
            Self::ContainerShipLoaded => "container-ship-loaded",
            Self::Destroyer => "destroyer",
            Self::DivingSupportVessel => "diving-support-vessel",
            Self::DrillingVessel => "drilling-vessel",
            Self::Ferry => "ferry",
            Self::FishingVessel => "fishing-vessel",
            Self::LiquefiedNaturalGasTanker => "liquefied-natural-gas-tanker",
            Self::OffshoreSupplyVessel => "offshore-supply-vessel",
            Self::PassengerLiner => "passenger-liner",
            Self::ResearchVessel => "research-vessel",
            Self::SpeedBoat => "speed-boat",
            Self::TankerLoaded => "tanker-loaded",
            Self::TankerInBallast => "tanker-in-ballast",
            Self::Tender => "tender",
        }
    }
}

/// The vessel's windage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindParams {
    /// Blendermann vessel type.
    pub vessel_type: BlendermannType,
    /// Frontal projected area A_Fw (m²).
    pub frontal_area_m2: f64,
    /// Lateral projected area A_Lw (m²).
    pub lateral_area_m2: f64,
    /// s_H: height of the centroid of A_Lw above the waterline (m).
    pub lateral_centroid_height_m: f64,
    /// s_L: longitudinal position of the centroid of A_Lw, forward of CO (m).
    pub lateral_centroid_x_m: f64,
    /// Air density ρ_a (kg/m³).
    pub air_density_kg_m3: f64,
}

/// Wind coefficients (CX, CY, CK, CN) at relative wind angle γ (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindCoefficients {
    pub cx: f64,
    pub cy: f64,
    pub ck: f64,
    pub cn: f64,
}

impl WindParams {
    /// Blendermann's coefficients at relative wind angle `gamma_rad` (0 = from ahead,
    /// π/2 = from port, −π/2 = from starboard; see [`Self::relative_wind`]), for overall
    /// length `loa_m`.
    ///
    /// ```
    /// use usv_dynamics::wind::{BlendermannType, WindParams};
    /// let w = WindParams { vessel_type: BlendermannType::Ferry, frontal_area_m2: 100.0,
    ///     lateral_area_m2: 400.0, lateral_centroid_height_m: 5.0, lateral_centroid_x_m: 0.0,
    ///     air_density_kg_m3: 1.225 };
    /// let c = w.coefficients(std::f64::consts::FRAC_PI_2, 30.0);
    /// assert!((c.cy - 0.90).abs() < 1e-12); // CD_t at beam wind
    /// ```
    pub fn coefficients(&self, gamma_rad: f64, loa_m: f64) -> WindCoefficients {
        let (sg, cg) = gamma_rad.sin_cos();
        self.coefficients_trig(gamma_rad, sg, cg, loa_m)
    }

    /// [`Self::coefficients`] with sin γ and cos γ given.
    #[inline]
    fn coefficients_trig(&self, gamma_rad: f64, sg: f64, cg: f64, loa_m: f64) -> WindCoefficients {
        let b = self.vessel_type.coefficients();
        let g_abs = gamma_rad.abs();
        let cd_l_af = if g_abs <= std::f64::consts::FRAC_PI_2 {
            b.cd_l_af_bow
        } else {
            b.cd_l_af_stern
        };
        let cd_l = cd_l_af * self.frontal_area_m2 / self.lateral_area_m2;
        let s2 = 2.0 * sg * cg;
        let den = 1.0 - 0.5 * b.delta * (1.0 - cd_l / b.cd_t) * s2 * s2;
        let cx = -cd_l * (self.lateral_area_m2 / self.frontal_area_m2) * cg / den;
        let cy = b.cd_t * sg / den;
        let h_m = self.lateral_area_m2 / loa_m;
        let ck = b.kappa * (self.lateral_centroid_height_m / h_m) * cy;
        let cn =
            (self.lateral_centroid_x_m / loa_m - 0.18 * (g_abs - std::f64::consts::FRAC_PI_2)) * cy;
        WindCoefficients { cx, cy, ck, cn }
    }

    /// The relative wind (γ_rw, V_rw) from the vessel's velocity over ground in BODY (u, v)
    /// and the wind velocity in BODY (u_w, v_w): u_rw = u − u_w, v_rw = v − v_w,
    /// γ_rw = −atan2(v_rw, u_rw) (Fossen 2021 eq. 10.7–10.9), so γ = 0 is a head wind,
    /// γ = π/2 a wind from port (it pushes to starboard) and γ = −π/2 one from starboard.
    #[inline]
    pub fn relative_wind(u: f64, v: f64, u_w: f64, v_w: f64) -> (f64, f64) {
        let (ur, vr) = (u - u_w, v - v_w);
        (-vr.atan2(ur), (ur * ur + vr * vr).sqrt())
    }

    /// τ_wind in BODY for relative wind angle γ and speed V_rw.
    #[inline]
    pub fn force(&self, gamma_rad: f64, speed_m_s: f64, loa_m: f64) -> Vector6<f64> {
        if speed_m_s == 0.0 {
            return Vector6::zeros();
        }
        let (sg, cg) = gamma_rad.sin_cos();
        self.force_trig(gamma_rad, sg, cg, speed_m_s, loa_m)
    }

    /// τ_wind from the relative wind in BODY, (u_rw, v_rw) = vessel − air velocity
    /// (see [`Self::relative_wind`]); sin γ and cos γ come from the components directly.
    #[inline]
    pub fn force_relative(&self, u_rw: f64, v_rw: f64, loa_m: f64) -> Vector6<f64> {
        let speed = (u_rw * u_rw + v_rw * v_rw).sqrt();
        if speed == 0.0 {
            return Vector6::zeros();
        }
        let gamma = -v_rw.atan2(u_rw);
        self.force_trig(gamma, -v_rw / speed, u_rw / speed, speed, loa_m)
    }

    #[inline]
    fn force_trig(
        &self,
        gamma_rad: f64,
        sg: f64,
        cg: f64,
        speed_m_s: f64,
        loa_m: f64,
    ) -> Vector6<f64> {
        let c = self.coefficients_trig(gamma_rad, sg, cg, loa_m);
        let q = 0.5 * self.air_density_kg_m3 * speed_m_s * speed_m_s;
        let h_m = self.lateral_area_m2 / loa_m;
        Vector6::new(
            q * c.cx * self.frontal_area_m2,
            q * c.cy * self.lateral_area_m2,
            0.0,
            q * c.ck * self.lateral_area_m2 * h_m,
            0.0,
            q * c.cn * self.lateral_area_m2 * loa_m,
        )
    }
}

/// [`WindParams::force_relative`] with everything that does not depend on the relative wind
/// worked out once: the table row, the area ratios and the lever arms. This is what the model
/// evaluates at every step; it is the same formula, rearranged with CD_l A_Lw = CD_l_AF A_Fw
/// and CK A_Lw H_m = κ s_H CY A_Lw:
///
/// X = −q CD_l_AF A_Fw cos γ / den, Y = q CD_t A_Lw sin γ / den, K = κ s_H Y,
/// N = [s_L − 0.18 L_oa (|γ| − π/2)] Y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindLoad {
    /// ρ_a / 2.
    half_air_density: f64,
    /// CD_l_AF A_Fw for wind from ahead (|γ| ≤ π/2) and from astern.
    longitudinal: [f64; 2],
    /// δ/2 (1 − CD_l/CD_t) for wind from ahead and from astern: den = 1 − this · sin² 2γ.
    cross_flow: [f64; 2],
    /// CD_t A_Lw.
    transverse: f64,
    /// κ s_H, the roll arm of Y.
    roll_arm_m: f64,
    /// s_L, the yaw arm of Y at beam wind.
    yaw_arm_m: f64,
    /// 0.18 L_oa: how far the yaw arm moves aft per radian of |γ| − π/2.
    yaw_arm_slope_m: f64,
}

impl WindLoad {
    /// The precomputed load of `params` on a hull of overall length `loa_m`.
    pub fn new(params: &WindParams, loa_m: f64) -> Self {
        let b = params.vessel_type.coefficients();
        let side = |cd_l_af: f64| {
            let cd_l = cd_l_af * params.frontal_area_m2 / params.lateral_area_m2;
            (
                cd_l_af * params.frontal_area_m2,
                0.5 * b.delta * (1.0 - cd_l / b.cd_t),
            )
        };
        let (bow, stern) = (side(b.cd_l_af_bow), side(b.cd_l_af_stern));
        Self {
            half_air_density: 0.5 * params.air_density_kg_m3,
            longitudinal: [bow.0, stern.0],
            cross_flow: [bow.1, stern.1],
            transverse: b.cd_t * params.lateral_area_m2,
            roll_arm_m: b.kappa * params.lateral_centroid_height_m,
            yaw_arm_m: params.lateral_centroid_x_m,
            yaw_arm_slope_m: 0.18 * loa_m,
        }
    }

    /// τ_wind from the relative wind in BODY, (u_rw, v_rw) = vessel − air velocity: equal to
    /// [`WindParams::force_relative`] up to rounding.
    ///
    /// ```
    /// use usv_dynamics::vessel::Vessel;
    /// use usv_dynamics::wind::WindLoad;
    /// let v = Vessel::gunnerus();
    /// let load = WindLoad::new(&v.wind, v.hull.length_overall_m);
    /// let (a, b) = (load.force(3.0, -1.5), v.wind.force_relative(3.0, -1.5, v.hull.length_overall_m));
    /// assert!((a - b).norm() < 1e-12 * b.norm());
    /// ```
    #[inline]
    pub fn force(&self, u_rw: f64, v_rw: f64) -> Vector6<f64> {
        let speed_sq = u_rw * u_rw + v_rw * v_rw;
        if speed_sq == 0.0 {
            return Vector6::zeros();
        }
        let speed = speed_sq.sqrt();
        // γ = −atan2(v_rw, u_rw): sin γ and cos γ from the components, |γ| (the yaw arm is
        // linear in the angle itself) from atan2
        let inv_speed = 1.0 / speed;
        let (sg, cg) = (-v_rw * inv_speed, u_rw * inv_speed);
        let g_abs = v_rw.atan2(u_rw).abs();
        let side = usize::from(g_abs > std::f64::consts::FRAC_PI_2);
        let s2 = 2.0 * sg * cg;
        let den = 1.0 - self.cross_flow[side] * s2 * s2;
        // q / den, q = ρ_a V_rw² / 2
        let q_den = self.half_air_density * speed_sq / den;
        let x = -q_den * self.longitudinal[side] * cg;
        let y = q_den * self.transverse * sg;
        let yaw_arm = self.yaw_arm_m - self.yaw_arm_slope_m * (g_abs - std::f64::consts::FRAC_PI_2);
        Vector6::new(x, y, 0.0, self.roll_arm_m * y, 0.0, yaw_arm * y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn params(t: BlendermannType) -> WindParams {
        WindParams {
            vessel_type: t,
            frontal_area_m2: 115.2,
            lateral_area_m2: 375.0,
            lateral_centroid_height_m: 6.0,
            lateral_centroid_x_m: 0.0,
            air_density_kg_m3: 1.225,
        }
    }

    #[test]
    fn coefficients_reproduce_the_table_at_0_half_pi_and_pi() {
        for t in [
            BlendermannType::ResearchVessel,
            BlendermannType::Ferry,
            BlendermannType::TankerLoaded,
            BlendermannType::CarCarrier,
            BlendermannType::DrillingVessel,
        ] {
            let w = params(t);
            let b = t.coefficients();
            let c0 = w.coefficients(0.0, 31.25);
            assert!((c0.cx + b.cd_l_af_bow).abs() < 1e-12, "{t:?} CX(0)");
            assert!(c0.cy.abs() < 1e-12);
            let c90 = w.coefficients(FRAC_PI_2, 31.25);
            assert!((c90.cy - b.cd_t).abs() < 1e-12, "{t:?} CY(π/2)");
            assert!(c90.cx.abs() < 1e-12);
            let c180 = w.coefficients(PI, 31.25);
            assert!((c180.cx - b.cd_l_af_stern).abs() < 1e-12, "{t:?} CX(π)");
        }
    }

    #[test]
    fn all_17_types_are_distinct_names() {
        let mut names: Vec<_> = BlendermannType::ALL.iter().map(|t| t.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 17);
        for t in BlendermannType::ALL {
            let s = serde_json_like(t);
            assert_eq!(s, t.name());
        }
    }

    fn serde_json_like(t: BlendermannType) -> String {
        #[derive(Serialize)]
        struct W {
            t: BlendermannType,
        }
        let s = toml::to_string(&W { t }).unwrap();
        s.trim()
            .trim_start_matches("t = ")
            .trim_matches('"')
            .to_string()
    }

    #[test]
    fn force_from_relative_components_equals_force_from_angle() {
        let w = params(BlendermannType::Ferry);
        for (u, v) in [(3.0, 0.5), (-2.0, 1.0), (0.5, -4.0), (-1.0, -1.0)] {
            let (g, s) = WindParams::relative_wind(u, v, 0.0, 0.0);
            assert!((w.force(g, s, 31.25) - w.force_relative(u, v, 31.25)).norm() < 1e-9);
        }
    }

    #[test]
    fn precomputed_load_equals_the_table_formula() {
        for t in BlendermannType::ALL {
            let mut w = params(t);
            w.lateral_centroid_x_m = -1.3;
            let load = WindLoad::new(&w, 31.25);
            let mut k = 0.37_f64;
            for _ in 0..200 {
                // a cheap deterministic spread of relative winds over all directions
                k = (k * 997.0 + 0.123).fract();
                let (u, v) = (20.0 * (k - 0.5), 15.0 * ((k * 7.0).fract() - 0.5));
                let want = w.force_relative(u, v, 31.25);
                assert!(
                    (load.force(u, v) - want).amax() <= 1e-12 * want.amax(),
                    "{t:?} ({u}, {v})"
                );
            }
            for (u, v) in [(0.0, 0.0), (3.0, 0.0), (-3.0, 0.0), (0.0, 2.0), (0.0, -2.0)] {
                let want = w.force_relative(u, v, 31.25);
                assert!((load.force(u, v) - want).amax() <= 1e-12 * want.amax());
            }
        }
    }

    #[test]
    fn forces_are_odd_in_gamma_and_head_wind_pushes_back() {
        let w = params(BlendermannType::ResearchVessel);
        let f = w.force(0.6, 10.0, 31.25);
        let g = w.force(-0.6, 10.0, 31.25);
        assert!(
            (f[0] - g[0]).abs() < 1e-9 && (f[1] + g[1]).abs() < 1e-9 && (f[5] + g[5]).abs() < 1e-6
        );
        // vessel making 5 m/s into still air: head wind, force astern
        let (gamma, v) = WindParams::relative_wind(5.0, 0.0, 0.0, 0.0);
        assert_eq!(gamma, 0.0);
        assert!(w.force(gamma, v, 31.25)[0] < 0.0);
        // vessel drifting to starboard: the wind force pushes to port
        let (gamma, v) = WindParams::relative_wind(0.0, 1.0, 0.0, 0.0);
        assert!(w.force(gamma, v, 31.25)[1] < 0.0);
    }
}
