//! Control: what turns a desired heading and speed into thruster commands.
//!
//! - [`heading`]: a heading reference model and an autopilot (PID with yaw-rate feedback and
//!   model feed-forward);
//! - [`speed`]: a surge speed controller (resistance feed-forward plus PI);
//! - [`allocation`]: generalised forces onto azimuth thrusters with their limits.

pub mod allocation;
pub mod heading;
pub mod speed;
