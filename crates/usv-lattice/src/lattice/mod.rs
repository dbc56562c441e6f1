//! The lattice: where states may lie (grid cells, headings, curvature and speed levels).

pub mod check;
pub mod heading;
pub mod limits;
pub mod spec;

pub use check::{Limit, LimitCheck, LimitsCheck};
pub use heading::HeadingSet;
pub use spec::LimitsSpec;
pub use spec::{EndCellRule, LatticeSpec, SpecError, SpeedLevel};
