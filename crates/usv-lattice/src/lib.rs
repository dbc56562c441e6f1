#![doc = include_str!("../README.md")]

pub mod format;
pub mod lattice;
pub mod map;
pub mod primitive;
pub mod search;
