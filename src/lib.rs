//! `usv`: the glue between the library crates and the outside world (files, CLI).
//!
//! The engine lives in [`usv_dynamics`] (the vessel) and [`usv_lattice`] (primitives, maps,
//! search). This crate adds the command line and the output writers.

pub mod cli;
pub mod inspect;
pub mod output;
pub mod planning;
pub mod primitive_files;
pub mod svg;

pub use usv_dynamics as dynamics;
pub use usv_lattice as lattice;
