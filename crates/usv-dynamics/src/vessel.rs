//! Vessel parameters: the numbers behind every term of the model, the presets (with the
//! source of each number) and TOML files with the same fields.
//!
//! Sources (copied into the presets below, see `shared/reference/` of the project):
//! - **\[thesis\]** Maad & Kaihøj (2020), *Navigation for Autonomous Surface Vessels*, AAU,
//!   hull table of R/V Gunnerus (2013 loading condition).
//! - **\[VERES\]** NTNU-MCS/MCSim_Models `GunnerusManModel/GunnerusMan_input(ABC).mat`
//!   (2016): ShipX/VERES data of the original hull in the MSS vessel format.
//! - **\[MCSim6\]** NTNU-MCS/MCSim_python `RVG_maneuvering/data/parV_RVG6DOF.pkl` and
//!   `RVGManModelParam6DOF.mat` (GunnerusL35, 2020): the lengthened 2019 hull.
//! - **\[MCSimA\]** NTNU-MCS/MCSim_python `parA_RVG.pkl`: the azimuth thrusters.
//! - **\[colav\]** NTNU-TTO/colav-simulator `RVGunnerusParams`: windage, thruster x position.
//! - **\[Blendermann\]** see [`crate::wind`].
//!
//! Numbers marked *calibrated* are fitted so that the model reproduces a published figure;
//! numbers marked *assumed* have no public source and are engineering guesses.

use std::path::Path;

use nalgebra::{Matrix6, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::ballast::BallastTank;
use crate::damping::Damping;
use crate::restoring::Restoring;
use crate::rigid_body::{inertia_from_radii, mass_matrix};
use crate::thruster::ThrusterParams;
use crate::wind::{BlendermannType, WindParams};

/// The most thrusters a vessel may have (the simulation state is a fixed-size array).
pub const MAX_THRUSTERS: usize = 8;

/// The preset names accepted by [`Vessel::preset`].
pub const PRESETS: [&str; 2] = ["gunnerus", "gunnerus-2019"];

/// Largest vessel TOML file [`Vessel::from_toml_file`] reads, bytes (a preset serialises to
/// about 3 KB).
pub const MAX_VESSEL_FILE_BYTES: u64 = 1 << 20;

/// An error in vessel data, naming the offending field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VesselError {
    #[error("cannot read vessel file {path}: {message}")]
    Io { path: String, message: String },
    #[error("vessel file is not valid TOML: {message}")]
    Parse { message: String },
    #[error("vessel file lacks the field `{field}`")]
    MissingField { field: String },
    #[error("vessel field `{field}` = {value}: {reason}")]
    InvalidField {
        field: String,
        value: f64,
        reason: &'static str,
    },
    #[error("vessel field `{field}` is not symmetric")]
    NotSymmetric { field: &'static str },
    #[error("vessel field `{field}` is not positive definite")]
    NotPositiveDefinite { field: &'static str },
    #[error("vessel has {count} thrusters, at most {max} are supported")]
    TooManyThrusters { count: usize, max: usize },
    #[error("unknown vessel preset `{name}` (known: {known})")]
    UnknownPreset { name: String, known: String },
    /// [`Vessel::load`]: the name is no preset and no vessel file exists there.
    #[error("vessel `{name}` is neither a preset ({known}) nor an existing TOML file")]
    UnknownVessel { name: String, known: String },
}

/// Main dimensions and form coefficients.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hull {
    pub length_overall_m: f64,
    pub length_pp_m: f64,
    pub beam_m: f64,
    pub draught_m: f64,
    pub block_coefficient: f64,
    pub waterplane_coefficient: f64,
}

/// Mass, centre of gravity and radii of gyration (about the CG).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassProperties {
    /// m (kg); the displaced volume is m/ρ (the vessel floats at η = 0 without ballast).
    pub mass_kg: f64,
    /// r_g: the CG relative to CO, BODY axes (m).
    pub cg_m: [f64; 3],
    /// r_44, r_55, r_66 (m).
    pub radii_of_gyration_m: [f64; 3],
}

/// Added mass and damping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrodynamics {
    /// M_A, 6×6 (kg, kg·m, kg·m²), symmetric, rows in DOF order.
    pub added_mass: [[f64; 6]; 6],
    /// D_L, 6×6.
    pub linear_damping: [[f64; 6]; 6],
    /// The quadratic damping coefficients d_i of D_NL = diag(d_i |ν_r,i|).
    pub quadratic_damping: [f64; 6],
}

/// Water and hydrostatic data of g(η).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hydrostatics {
    pub water_density_kg_m3: f64,
    pub gravity_m_s2: f64,
    pub waterplane_area_m2: f64,
    /// dA_wp/dz (m²/m, z down); 0 for a wall-sided hull.
    pub waterplane_area_rate_m2_m: f64,
    pub gm_t_m: f64,
    pub gm_l_m: f64,
}

/// Everything the 6-DOF model needs to know about a vessel.
///
/// ```
/// use usv_dynamics::vessel::Vessel;
/// let v = Vessel::preset("gunnerus").unwrap();
/// let toml = v.to_toml_string();
/// assert_eq!(Vessel::from_toml_str(&toml).unwrap(), v);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vessel {
    pub name: String,
    pub description: String,
    pub hull: Hull,
    pub mass: MassProperties,
    pub hydrodynamics: Hydrodynamics,
    pub hydrostatics: Hydrostatics,
    #[serde(default)]
    pub ballast_tanks: Vec<BallastTank>,
    pub thrusters: Vec<ThrusterParams>,
    pub wind: WindParams,
}

fn symmetrise(a: [[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut s = a;
    for i in 0..6 {
        for j in 0..6 {
            s[i][j] = 0.5 * (a[i][j] + a[j][i]);
        }
    }
    s
}

fn diag(d: [f64; 6]) -> [[f64; 6]; 6] {
    let mut m = [[0.0; 6]; 6];
    for i in 0..6 {
        m[i][i] = d[i];
    }
    m
}

/// Full-ahead thrust per thruster, *calibrated*: 2 f = hull resistance + air resistance at
/// u = 12.6 kn = 6.482 m/s (real R/V Gunnerus' top speed, \[colav\] `U_max`), with the surge
/// damping below (976.810113 · 6.482 + 1604.736067 · 6.482² = 73 756.8 N) and Blendermann's
/// head-wind drag in still air (½ · 1.225 · 6.482² · 0.55 · 115.2 = 1 630.5 N):
/// (73 756.8 + 1 630.5)/2 = 37 693.7 N.
const GUNNERUS_MAX_THRUST_N: f64 = 37_693.7;

/// Quadratic damping diag(d_i) of the lengthened hull, [MCSim6] Du11, dvv (sway), Dr66 (VERES
/// has no quadratic terms), used by both presets.
const MCSIM6_QUADRATIC_DAMPING: [f64; 6] = [
    1_604.736_067,
    18_889.081_114,
    0.0,
    0.0,
    0.0,
    292_341_867.060_526,
];

fn gunnerus_thrusters(x_m: f64) -> Vec<ThrusterParams> {
    [("port", -2.7), ("starboard", 2.7)]
        .into_iter()
        .map(|(name, y)| ThrusterParams {
            name: name.to_string(),
            // x: see the presets; y ±2.7 m [MCSimA rt1/rt2]; z 2.2 m below the reference
            // point [MCSimA lists −2.2 m in its own sign convention; the pods sit below the
            // hull, so +2.2 m in z-down axes].
            position_m: [x_m, y, 2.2],
            max_thrust_n: GUNNERUS_MAX_THRUST_N,
            // assumed: reverse thrust as large as forward (an azimuth can also turn 180°)
            min_thrust_n: -GUNNERUS_MAX_THRUST_N,
            // assumed: 0 → full in 5 s (MCSimA gives 10 rpm/s, colav 1/3 of full range per s)
            thrust_rate_n_s: GUNNERUS_MAX_THRUST_N / 5.0,
            // [MCSimA] Trevs = 1 s
            thrust_time_constant_s: 1.0,
            // assumed: full 360° azimuth, no wrap-around (the command is clamped)
            min_angle_rad: -std::f64::consts::PI,
            max_angle_rad: std::f64::consts::PI,
            // [MCSimA] dazi_max = 10°/s
            angle_rate_rad_s: 0.174_532_925_199_432_95,
            // [MCSimA] Tazi = 1 s
            angle_time_constant_s: 1.0,
        })
        .collect()
}

impl Vessel {
    /// A preset by name (see [`PRESETS`]).
    pub fn preset(name: &str) -> Result<Self, VesselError> {
        match name {
            "gunnerus" => Ok(Self::gunnerus()),
            "gunnerus-2019" => Ok(Self::gunnerus_2019()),
            _ => Err(VesselError::UnknownPreset {
                name: name.to_string(),
                known: PRESETS.join(", "),
            }),
        }
    }

    /// R/V Gunnerus, original hull (before the 2019 lengthening), in the thesis' loading
    /// condition; the default vessel. This is also the thesis' own condition, so there is no
    /// separate `thesis` preset.
    pub fn gunnerus() -> Self {
        Self {
            name: "gunnerus".into(),
            description: "R/V Gunnerus, original hull (L_pp 28.9 m), thesis loading condition; \
                          thrust calibrated to 12.6 kn"
                .into(),
            hull: Hull {
                length_overall_m: 31.25,       // [thesis]
                length_pp_m: 28.9,             // [thesis], [VERES] Lpp
                beam_m: 9.6,                   // [thesis], [VERES] B
                draught_m: 2.7,                // [thesis]
                block_coefficient: 0.56,       // [thesis]
                waterplane_coefficient: 0.837, // [thesis]
            },
            mass: MassProperties {
                mass_kg: 418_000.0, // [thesis] Δ = 418 t
                // [VERES] ABC_man.r_g = (−1.946845, 0, 0) about midships on the waterline
                cg_m: [-1.946_845, 0.0, 0.0],
                radii_of_gyration_m: [3.84, 7.225, 7.225], // [thesis]
            },
            hydrodynamics: Hydrodynamics {
                // [VERES] ABC_man.MA (infinite-frequency added mass, computed by VERES for its
                // own heavier loading, ∇ 726 m³), symmetrised as (A + Aᵀ)/2: the published
                // cross terms are A24 −112 499 / A42 −127 970, A26 −5 137 / A62 −25 069,
                // A35 2 048 006 / A53 1 558 785, A46 36 392 / A64 569 776.
                added_mass: symmetrise([
                    [78_960.912488, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [
                        0.0,
                        316_648.383988,
                        0.0,
                        -112_498.932097,
                        0.0,
                        -5_136.510017,
                    ],
                    [0.0, 0.0, 1_107_343.220695, 0.0, 2_048_006.118163, 0.0],
                    [0.0, -127_969.91, 0.0, 1_626_837.581806, 0.0, 36_392.208397],
                    [0.0, 0.0, 1_558_784.8, 0.0, 56_813_852.598355, 0.0],
                    [0.0, -25_068.98, 0.0, 569_776.12, 0.0, 17_547_208.006821],
                ]),
                linear_damping: diag([
                    // surge: [MCSim6] Dl11 (lengthened hull, carried over). [VERES] Bv11 =
                    // 44 181 N·s/m would need 2 × 177 kN at 12.6 kn, far beyond 2 × 500 kW.
                    976.810_113,
                    177_174.862,     // sway: [VERES] Bv22 (viscous)
                    6_072_789.0,     // heave: [MCSim6] Dl33 ([VERES] gives none)
                    685_536.402_495, // roll: [VERES] Bv44
                    764_672_800.0,   // pitch: [MCSim6] Dl55 ([VERES] gives none)
                    10_258_708.0,    // yaw: [VERES] Bv66
                ]),
                quadratic_damping: MCSIM6_QUADRATIC_DAMPING,
            },
            hydrostatics: Hydrostatics {
                water_density_kg_m3: 1025.0, // [VERES] rho
                gravity_m_s2: 9.81,          // [VERES] g
                // derived: C_WP L_pp B = 0.837 · 28.9 · 9.6 ([VERES] G33 gives 242.6 m² for its
                // deeper loading)
                waterplane_area_m2: 232.217_28,
                waterplane_area_rate_m2_m: 0.0, // assumed wall-sided
                gm_t_m: 2.663,                  // [thesis]
                gm_l_m: 31.545,                 // [thesis]
            },
            ballast_tanks: Vec::new(),
            // x = −15.56 m [colav] r_t (31.25 m hull)
            thrusters: gunnerus_thrusters(-15.560_009_7),
            wind: WindParams {
                vessel_type: BlendermannType::ResearchVessel, // [colav]
                frontal_area_m2: 115.2,                       // [colav] A_Fw
                lateral_area_m2: 375.0,                       // [colav] A_Lw
                // assumed: half the mean height A_Lw/L_oa = 12 m
                lateral_centroid_height_m: 6.0,
                lateral_centroid_x_m: 0.0, // [colav] s_L
                air_density_kg_m3: 1.225,  // [colav] rho_air
            },
        }
    }

    /// R/V Gunnerus after the 2019 lengthening (L_pp 33.9 m), \[MCSim6\] data; reference point
    /// on the waterline above the centre of buoyancy.
    pub fn gunnerus_2019() -> Self {
        Self {
            name: "gunnerus-2019".into(),
            description: "R/V Gunnerus, lengthened 2019 hull (L_pp 33.9 m), MCSim_python data; \
                          thrusters as the calibrated original"
                .into(),
            hull: Hull {
                length_overall_m: 36.25, // derived: 31.25 m + the 5.0 m added to L_pp
                length_pp_m: 33.900_002, // [MCSim6] Lpp
                beam_m: 9.600_000_4,     // [MCSim6] Bm
                draught_m: 2.786,        // [MCSim6] Tm
                // derived: ∇/(L_pp B T) with ∇ = m/ρ = 560.1 m³
                block_coefficient: 0.617_78,
                // derived: A_wp/(L_pp B)
                waterplane_coefficient: 0.866_67,
            },
            mass: MassProperties {
                mass_kg: 574_127.69, // [MCSim6] Mrb11
                // [MCSim6] Mrb15 = m z_g = 346 773.12 → z_g = 0.604 m; x_g = 0 (above CB)
                cg_m: [0.0, 0.0, 0.604],
                // [MCSim6] I_x = 5 167 149, I_y = 41 237 084, I_z = 41 237 080 kg·m² about CG
                radii_of_gyration_m: [3.0, 8.475, 8.475],
            },
            hydrodynamics: Hydrodynamics {
                // [MCSim6] Ma, symmetrised: published A26 −473 278 / A62 −571 162, A46 553 307
                // / A64 −2 171 289 (the other pairs are symmetric)
                added_mass: symmetrise([
                    [26_599.247217, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [0.0, 132_619.44, 0.0, 564_375.38, 0.0, -473_277.78],
                    [0.0, 0.0, 872_679.62, 0.0, -2_198_016.5, 0.0],
                    [0.0, 564_375.38, 0.0, 2_565_647.8, 0.0, 553_306.75],
                    [0.0, 0.0, -2_198_016.5, 0.0, 35_787_048.0, 0.0],
                    [0.0, -571_162.06, 0.0, -2_171_288.8, 0.0, 13_320_142.0],
                ]),
                // [MCSim6] Dl as published (a linear manoeuvring model at 5.14 m/s: its
                // non-symmetric sway/yaw terms carry the hull's lift)
                linear_damping: [
                    [976.810113, 0.0, 0.0, 0.0, 0.0, 0.0],
                    [0.0, 4_870.213_4, 0.0, 190_637.72, 0.0, -2_447_775.5],
                    [0.0, 0.0, 6_072_789.0, 0.0, 10_238_966.0, 0.0],
                    [0.0, 190_637.72, 0.0, 1_724_962.88, 0.0, -4_166_472.5],
                    [0.0, 0.0, -144_433.25, 0.0, 764_672_800.0, 0.0],
                    [0.0, 2_296_763.5, 0.0, 1_671_448.5, 0.0, 1_400_905.5],
                ],
                quadratic_damping: MCSIM6_QUADRATIC_DAMPING,
            },
            hydrostatics: Hydrostatics {
                water_density_kg_m3: 1025.0,
                gravity_m_s2: 9.81,
                // derived: [MCSim6] C33 = ρ g A_wp = 2 836 081.5 N/m
                waterplane_area_m2: 282.049_82,
                waterplane_area_rate_m2_m: 0.0, // assumed wall-sided
                gm_t_m: 2.304,                  // [MCSim6] GM_T
                gm_l_m: 39.015,                 // [MCSim6] GM_L
            },
            ballast_tanks: Vec::new(),
            // x = −16.34 m [MCSimA] rt
            thrusters: gunnerus_thrusters(-16.339_992),
            wind: WindParams {
                vessel_type: BlendermannType::ResearchVessel,
                frontal_area_m2: 115.2, // assumed unchanged by the lengthening
                // assumed: [colav] 375 m² scaled with L_pp (33.9/28.9)
                lateral_area_m2: 439.88,
                lateral_centroid_height_m: 6.0, // assumed, as `gunnerus`
                lateral_centroid_x_m: 0.0,
                air_density_kg_m3: 1.225,
            },
        }
    }

    /// Parses a vessel TOML (the fields of a serialised preset) and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, VesselError> {
        let v: Vessel = toml::from_str(text).map_err(|e| {
            let message = e.message().to_string();
            match message
                .strip_prefix("missing field `")
                .and_then(|r| r.split('`').next())
            {
                Some(field) => VesselError::MissingField {
                    field: field.to_string(),
                },
                None => VesselError::Parse {
                    message: e.to_string(),
                },
            }
        })?;
        v.validate()?;
        Ok(v)
    }

    /// A preset by name, else a vessel TOML file at that path: the one way the CLI, the
    /// Python package and lattice specs name a vessel. A name that is no preset, whose file
    /// does not exist and that does not end in `.toml` is [`VesselError::UnknownVessel`];
    /// a `.toml` path that does not exist is [`VesselError::Io`].
    ///
    /// ```
    /// use usv_dynamics::vessel::{Vessel, VesselError};
    /// assert_eq!(Vessel::load("gunnerus").unwrap(), Vessel::gunnerus());
    /// assert!(matches!(Vessel::load("dinghy"), Err(VesselError::UnknownVessel { .. })));
    /// ```
    pub fn load(preset_or_path: &str) -> Result<Self, VesselError> {
        if PRESETS.contains(&preset_or_path) {
            return Self::preset(preset_or_path);
        }
        let path = Path::new(preset_or_path);
        if path.exists() || preset_or_path.ends_with(".toml") {
            return Self::from_toml_file(path);
        }
        Err(VesselError::UnknownVessel {
            name: preset_or_path.to_string(),
            known: PRESETS.join(", "),
        })
    }

    /// Reads and validates a vessel TOML file (at most [`MAX_VESSEL_FILE_BYTES`]: a larger
    /// one, or one that never ends such as `/dev/zero`, is [`VesselError::Io`]).
    pub fn from_toml_file(path: &Path) -> Result<Self, VesselError> {
        use std::io::Read;
        let io = |message: String| VesselError::Io {
            path: path.display().to_string(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
        let mut bytes = Vec::new();
        file.take(MAX_VESSEL_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| io(e.to_string()))?;
        if bytes.len() as u64 > MAX_VESSEL_FILE_BYTES {
            return Err(io(format!(
                "larger than {MAX_VESSEL_FILE_BYTES} bytes (a vessel file is a few KB)"
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| io(format!("not UTF-8: {e}")))?;
        Self::from_toml_str(&text)
    }

    /// The vessel as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a vessel always serialises")
    }

    /// M_RB about CO.
    pub fn rigid_body_mass(&self) -> Matrix6<f64> {
        let m = self.mass.mass_kg;
        let ig = inertia_from_radii(m, &Vector3::from(self.mass.radii_of_gyration_m));
        mass_matrix(m, &Vector3::from(self.mass.cg_m), &ig)
    }

    /// M_A.
    pub fn added_mass(&self) -> Matrix6<f64> {
        Matrix6::from_fn(|i, j| self.hydrodynamics.added_mass[i][j])
    }

    /// M = M_RB + M_A.
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.rigid_body_mass() + self.added_mass()
    }

    /// D_L and the quadratic coefficients.
    pub fn damping(&self) -> Damping {
        Damping {
            linear: Matrix6::from_fn(|i, j| self.hydrodynamics.linear_damping[i][j]),
            quadratic: Vector6::from(self.hydrodynamics.quadratic_damping),
        }
    }

    /// The displaced volume ∇ = m/ρ (m³).
    pub fn displaced_volume_m3(&self) -> f64 {
        self.mass.mass_kg / self.hydrostatics.water_density_kg_m3
    }

    /// The restoring model g(η).
    pub fn restoring(&self) -> Restoring {
        let h = &self.hydrostatics;
        Restoring {
            rho_g: h.water_density_kg_m3 * h.gravity_m_s2,
            volume_m3: self.displaced_volume_m3(),
            waterplane_area_m2: h.waterplane_area_m2,
            waterplane_area_rate_m2_m: h.waterplane_area_rate_m2_m,
            gm_t_m: h.gm_t_m,
            gm_l_m: h.gm_l_m,
        }
    }

    /// Checks every number: finite, in range; M_A symmetric, M symmetric positive definite.
    pub fn validate(&self) -> Result<(), VesselError> {
        fn finite(field: &str, v: f64) -> Result<(), VesselError> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(VesselError::InvalidField {
                    field: field.to_string(),
                    value: v,
                    reason: "not a finite number",
                })
            }
        }
        fn positive(field: &str, v: f64) -> Result<(), VesselError> {
            finite(field, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(VesselError::InvalidField {
                    field: field.to_string(),
                    value: v,
                    reason: "must be positive",
                })
            }
        }
        fn non_negative(field: &str, v: f64) -> Result<(), VesselError> {
            finite(field, v)?;
            if v >= 0.0 {
                Ok(())
            } else {
                Err(VesselError::InvalidField {
                    field: field.to_string(),
                    value: v,
                    reason: "must not be negative",
                })
            }
        }
        let h = &self.hull;
        positive("hull.length_overall_m", h.length_overall_m)?;
        positive("hull.length_pp_m", h.length_pp_m)?;
        positive("hull.beam_m", h.beam_m)?;
        positive("hull.draught_m", h.draught_m)?;
        positive("hull.block_coefficient", h.block_coefficient)?;
        positive("hull.waterplane_coefficient", h.waterplane_coefficient)?;
        positive("mass.mass_kg", self.mass.mass_kg)?;
        for (i, v) in self.mass.cg_m.iter().enumerate() {
            finite(&format!("mass.cg_m[{i}]"), *v)?;
        }
        for (i, v) in self.mass.radii_of_gyration_m.iter().enumerate() {
            positive(&format!("mass.radii_of_gyration_m[{i}]"), *v)?;
        }
        let hd = &self.hydrodynamics;
        for i in 0..6 {
            for j in 0..6 {
                finite(
                    &format!("hydrodynamics.added_mass[{i}][{j}]"),
                    hd.added_mass[i][j],
                )?;
                finite(
                    &format!("hydrodynamics.linear_damping[{i}][{j}]"),
                    hd.linear_damping[i][j],
                )?;
            }
            non_negative(
                &format!("hydrodynamics.linear_damping[{i}][{i}]"),
                hd.linear_damping[i][i],
            )?;
            non_negative(
                &format!("hydrodynamics.quadratic_damping[{i}]"),
                hd.quadratic_damping[i],
            )?;
        }
        let hs = &self.hydrostatics;
        positive("hydrostatics.water_density_kg_m3", hs.water_density_kg_m3)?;
        positive("hydrostatics.gravity_m_s2", hs.gravity_m_s2)?;
        positive("hydrostatics.waterplane_area_m2", hs.waterplane_area_m2)?;
        finite(
            "hydrostatics.waterplane_area_rate_m2_m",
            hs.waterplane_area_rate_m2_m,
        )?;
        positive("hydrostatics.gm_t_m", hs.gm_t_m)?;
        positive("hydrostatics.gm_l_m", hs.gm_l_m)?;
        for (k, t) in self.ballast_tanks.iter().enumerate() {
            non_negative(&format!("ballast_tanks[{k}].volume_m3"), t.volume_m3)?;
            non_negative(&format!("ballast_tanks[{k}].fill"), t.fill)?;
            if t.fill > 1.0 {
                return Err(VesselError::InvalidField {
                    field: format!("ballast_tanks[{k}].fill"),
                    value: t.fill,
                    reason: "must be at most 1",
                });
            }
            for (i, v) in t.position_m.iter().enumerate() {
                finite(&format!("ballast_tanks[{k}].position_m[{i}]"), *v)?;
            }
        }
        if self.thrusters.len() > MAX_THRUSTERS {
            return Err(VesselError::TooManyThrusters {
                count: self.thrusters.len(),
                max: MAX_THRUSTERS,
            });
        }
        for (k, t) in self.thrusters.iter().enumerate() {
            let f = |name: &str| format!("thrusters[{k}].{name}");
            for (i, v) in t.position_m.iter().enumerate() {
                finite(&format!("thrusters[{k}].position_m[{i}]"), *v)?;
            }
            positive(&f("max_thrust_n"), t.max_thrust_n)?;
            finite(&f("min_thrust_n"), t.min_thrust_n)?;
            if t.min_thrust_n > 0.0 {
                return Err(VesselError::InvalidField {
                    field: f("min_thrust_n"),
                    value: t.min_thrust_n,
                    reason: "must be at most 0",
                });
            }
            positive(&f("thrust_rate_n_s"), t.thrust_rate_n_s)?;
            positive(&f("thrust_time_constant_s"), t.thrust_time_constant_s)?;
            finite(&f("min_angle_rad"), t.min_angle_rad)?;
            finite(&f("max_angle_rad"), t.max_angle_rad)?;
            if t.max_angle_rad < t.min_angle_rad {
                return Err(VesselError::InvalidField {
                    field: f("max_angle_rad"),
                    value: t.max_angle_rad,
                    reason: "must not be below min_angle_rad",
                });
            }
            positive(&f("angle_rate_rad_s"), t.angle_rate_rad_s)?;
            positive(&f("angle_time_constant_s"), t.angle_time_constant_s)?;
        }
        let w = &self.wind;
        positive("wind.frontal_area_m2", w.frontal_area_m2)?;
        positive("wind.lateral_area_m2", w.lateral_area_m2)?;
        finite(
            "wind.lateral_centroid_height_m",
            w.lateral_centroid_height_m,
        )?;
        finite("wind.lateral_centroid_x_m", w.lateral_centroid_x_m)?;
        non_negative("wind.air_density_kg_m3", w.air_density_kg_m3)?;

        let ma = self.added_mass();
        let scale = ma.abs().max().max(1.0);
        if (ma - ma.transpose()).abs().max() > 1e-9 * scale {
            return Err(VesselError::NotSymmetric {
                field: "hydrodynamics.added_mass",
            });
        }
        let m = self.mass_matrix();
        if m.cholesky().is_none() {
            return Err(VesselError::NotPositiveDefinite {
                field: "mass_matrix",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: a vessel file was read whole, so a path that never ends (`/dev/zero`,
    /// reachable from a lattice spec's `[limits] vessel = ...`) grew the process until it
    /// was killed. Now it is read up to the cap, and refused.
    #[test]
    fn an_endless_or_huge_vessel_file_is_refused_at_the_cap() {
        let endless = Path::new("/dev/zero");
        if endless.exists() {
            match Vessel::from_toml_file(endless) {
                Err(VesselError::Io { message, .. }) => {
                    assert!(message.contains("larger than"), "{message}")
                }
                other => panic!("expected an I/O error at the cap, got {other:?}"),
            }
        }
        let dir = std::env::temp_dir().join(format!("usv-vessel-cap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("padded.toml");
        let mut text = Vessel::gunnerus().to_toml_string();
        std::fs::write(&path, &text).unwrap();
        assert_eq!(Vessel::from_toml_file(&path).unwrap(), Vessel::gunnerus());
        text.push_str(&"#".repeat(MAX_VESSEL_FILE_BYTES as usize));
        std::fs::write(&path, &text).unwrap();
        assert!(matches!(
            Vessel::from_toml_file(&path),
            Err(VesselError::Io { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn presets_validate_and_round_trip_through_toml() {
        for name in PRESETS {
            let v = Vessel::preset(name).unwrap();
            v.validate().unwrap();
            assert_eq!(
                Vessel::from_toml_str(&v.to_toml_string()).unwrap(),
                v,
                "{name}"
            );
        }
        assert!(matches!(
            Vessel::preset("nope"),
            Err(VesselError::UnknownPreset { .. })
        ));
    }

    #[test]
    fn shipped_example_file_equals_the_preset() {
        let text = include_str!("../vessels/gunnerus.toml");
        assert_eq!(Vessel::from_toml_str(text).unwrap(), Vessel::gunnerus());
    }

    #[test]
    fn mass_matrix_of_gunnerus() {
        let v = Vessel::gunnerus();
        let m = v.rigid_body_mass();
        assert_eq!(m[(0, 0)], 418_000.0);
        // I_z about CO = m (r_66² + x_g²)
        let iz = 418_000.0 * (7.225f64.powi(2) + 1.946_845f64.powi(2));
        assert!((m[(5, 5)] - iz).abs() < 1e-3);
        assert!((m[(1, 5)] - 418_000.0 * -1.946_845).abs() < 1e-6);
        let ma = v.added_mass();
        assert!((ma[(1, 3)] - 0.5 * (-112_498.932097 - 127_969.91)).abs() < 1e-6);
    }

    fn bad(edit: impl Fn(&mut toml::Table)) -> VesselError {
        let mut t: toml::Table = toml::from_str(&Vessel::gunnerus().to_toml_string()).unwrap();
        edit(&mut t);
        Vessel::from_toml_str(&toml::to_string(&t).unwrap()).unwrap_err()
    }

    fn table<'a>(t: &'a mut toml::Table, key: &str) -> &'a mut toml::Table {
        t.get_mut(key).unwrap().as_table_mut().unwrap()
    }

    #[test]
    fn bad_files_name_the_field() {
        let e = bad(|t| {
            table(t, "mass").remove("mass_kg");
        });
        assert_eq!(
            e,
            VesselError::MissingField {
                field: "mass_kg".into()
            }
        );
        let e = bad(|t| {
            table(t, "mass").insert("mass_kg".into(), toml::Value::Float(-5.0));
        });
        assert!(
            matches!(&e, VesselError::InvalidField { field, value, .. } if field == "mass.mass_kg" && *value == -5.0),
            "{e}"
        );
        let e = bad(|t| {
            table(t, "hull").insert("beam_m".into(), toml::Value::Float(f64::NAN));
        });
        assert!(
            matches!(&e, VesselError::InvalidField { field, .. } if field == "hull.beam_m"),
            "{e}"
        );
        // a non-symmetric added mass
        let e = bad(|t| {
            let hd = table(t, "hydrodynamics");
            let rows = hd.get_mut("added_mass").unwrap().as_array_mut().unwrap();
            rows[1].as_array_mut().unwrap()[5] = toml::Value::Float(1e6);
        });
        assert_eq!(
            e,
            VesselError::NotSymmetric {
                field: "hydrodynamics.added_mass"
            }
        );
        // symmetric but not positive definite: a huge negative sway added mass
        let e = bad(|t| {
            let hd = table(t, "hydrodynamics");
            let rows = hd.get_mut("added_mass").unwrap().as_array_mut().unwrap();
            rows[1].as_array_mut().unwrap()[1] = toml::Value::Float(-1e7);
        });
        assert_eq!(
            e,
            VesselError::NotPositiveDefinite {
                field: "mass_matrix"
            }
        );
        let e = bad(|t| {
            let th = t.get_mut("thrusters").unwrap().as_array_mut().unwrap();
            th[1]
                .as_table_mut()
                .unwrap()
                .insert("thrust_rate_n_s".into(), toml::Value::Float(0.0));
        });
        assert!(
            matches!(&e, VesselError::InvalidField { field, .. } if field == "thrusters[1].thrust_rate_n_s"),
            "{e}"
        );
        assert!(matches!(
            Vessel::from_toml_str("name = "),
            Err(VesselError::Parse { .. })
        ));
        assert!(e.to_string().contains("thrusters[1].thrust_rate_n_s"));
    }
}
