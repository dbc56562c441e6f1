//! Control: what turns a desired heading and speed into thruster commands.
//!
//! - [`heading`]: a heading reference model and an autopilot (PID with yaw-rate feedback and
//!   model feed-forward);
//! - [`speed`]: a surge speed controller (resistance feed-forward plus PI);
//! - [`yaw_model`]: the vessel's yaw response per speed, identified from the 6-DOF model;
//! - [`allocation`]: generalised forces onto azimuth thrusters with their limits;
//! - [`filter`]: a second-order low-pass 1/(a s² + b s + 1), exact for a fixed step (ZOH);
//! - [`pid`]: a discrete PID with a clamped integrator and output.

pub mod allocation;
pub mod filter;
pub mod heading;
pub mod pid;
pub mod speed;
pub mod yaw_model;
