//! The lattice: where states may lie (grid cells, headings, curvature and speed levels).

pub mod heading;
pub mod spec;

pub use heading::HeadingSet;
pub use spec::{EndCellRule, LatticeSpec, SpeedLevel};
