//! Vessel dynamics: the 6-DOF model of the thesis (its eq. 2.1 and 2.58, after Fossen),
//! R/V Gunnerus presets with the source of every number, fixed-step RK4 simulation, the
//! lattice's kinematic model and the model analysis that derives its limits.
//!
//! ```
//! use usv_dynamics::{model::{Command, Model, State}, simulate::{simulate, SimOptions}, vessel::Vessel};
//! use usv_dynamics::environment::EnvironmentSchedule;
//! let model = Model::new(Vessel::preset("gunnerus").unwrap()).unwrap();
//! let full = model.vessel().thrusters[0].max_thrust_n;
//! let traj = simulate(&model, State::default(), 30.0, SimOptions::default(),
//!     &EnvironmentSchedule::constant(Default::default()), |_, _| Command::uniform(full, 0.0));
//! assert!(traj.samples.last().unwrap().nu[0] > 1.0);
//! ```

pub mod analysis;
pub mod ballast;
pub mod control;
pub mod coriolis;
pub mod damping;
mod decoupled;
pub mod environment;
pub mod follower;
pub mod frames;
pub mod guidance;
pub mod kinematic;
pub mod model;
pub mod restoring;
pub mod rigid_body;
pub mod simulate;
pub mod thruster;
pub mod vessel;
pub mod wind;

/// The matrix library of the public API (η, ν are `nalgebra::Vector6<f64>`).
pub use nalgebra;

pub use analysis::{Analysis, AnalysisConfig, analyse};
pub use kinematic::LatticeLimits;
pub use model::{Command, Model, State};
pub use vessel::{Vessel, VesselError};
