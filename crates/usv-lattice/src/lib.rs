#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod cancel;
pub mod format;
pub mod generate;
pub mod lattice;
pub mod map;
pub mod primitive;
pub mod search;
