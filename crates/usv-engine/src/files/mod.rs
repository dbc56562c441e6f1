//! Input files by kind: primitive sets (`.usvp`, SBPL `.mprim`, Nav2 lattice JSON), maps
//! (ROS map_server YAML, or a plain PNG/PGM with a resolution), scenarios (a map's
//! suggested start and goal) and plans (the JSON `usv plan` writes, to be sailed).

pub mod map;
pub mod plan;
pub mod primitives;
pub mod scenario;

pub use map::load_map;
pub use plan::load_plan;
pub use primitives::{PrimitiveFileKind, read_file, read_file_as, write_file, write_file_as};
pub use scenario::Scenario;
