//! Input files by kind: primitive sets (`.usvp`, SBPL `.mprim`, Nav2 lattice JSON), maps
//! (ROS map_server YAML, or a plain PNG/PGM with a resolution), scenarios (a map's
//! suggested start and goal), plans (the JSON `usv plan` writes, to be sailed) and SBPL
//! problems (an environment `.cfg` with its `.mprim`).

pub mod map;
pub mod plan;
pub mod primitives;
pub mod sbpl_env;
pub mod scenario;

pub use map::{load_map, load_map_cancellable, load_map_with};
pub use plan::load_plan;
pub use primitives::{
    PrimitiveFileKind, read_file, read_file_as, read_file_cancellable, write_file, write_file_as,
};
pub use sbpl_env::SbplProblem;
pub use scenario::Scenario;

/// A path's extension in lower case (`None` without one, or if it is not UTF-8): what the
/// readers and writers choose a file's kind by.
pub fn extension(path: &std::path::Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}
