//! Input files by kind: primitive sets (`.usvp`, SBPL `.mprim`, Nav2 lattice JSON), maps
//! (ROS map_server YAML, or a plain PNG/PGM with a resolution) and scenarios (a map's
//! suggested start and goal).

pub mod map;
pub mod primitives;
pub mod scenario;

pub use map::load_map;
pub use primitives::{PrimitiveFileKind, read_file, read_file_as, write_file, write_file_as};
pub use scenario::Scenario;
