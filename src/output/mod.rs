//! Writers of plans and analyses to files: JSON, CSV, SVG, MCAP.

pub mod mcap;
