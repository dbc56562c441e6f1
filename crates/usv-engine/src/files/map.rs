//! Maps by extension: a ROS map_server YAML (`.yaml`, `.yml`) names its image, resolution
//! and origin; a plain PNG/PGM needs its cell size (origin at (0, 0)).

use std::path::Path;

use usv_lattice::map::{Interpretation, LoadOptions, MapError, OccupancyMap, Origin};

use crate::error::{Error, Field, Result};

/// Loads a map: ROS YAML by extension, else an image that needs `resolution_m`.
///
/// ```
/// let map = usv_engine::files::load_map(
///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml").as_ref(), None).unwrap();
/// assert_eq!(map.resolution(), 1.0);
/// ```
pub fn load_map(path: &Path, resolution_m: Option<f64>) -> Result<OccupancyMap> {
    load_map_with(path, resolution_m, None)
}

/// As [`load_map`], refusing a map whose decoded size is over `max_memory_mib` (from its
/// image header, before its cells are allocated; see [`crate::memory_limit`]).
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml");
/// let err = usv_engine::files::load_map_with(path.as_ref(), None, Some(1)).unwrap_err();
/// assert_eq!(err.kind(), usv_engine::ErrorKind::BudgetExhausted);
/// ```
pub fn load_map_with(
    path: &Path,
    resolution_m: Option<f64>,
    max_memory_mib: Option<u64>,
) -> Result<OccupancyMap> {
    let is_yaml = matches!(
        crate::files::extension(path).as_deref(),
        Some("yaml" | "yml")
    );
    match (is_yaml, resolution_m) {
        (true, _) => crate::memory_limit::map_within(path, max_memory_mib, |o| {
            OccupancyMap::load_ros_yaml_with(path, o)
        }),
        (false, Some(r)) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::InvalidValue {
                    field: Field::MapResolution,
                    value: r.to_string(),
                    reason: "must be finite and > 0",
                });
            }
            let read = |o: &LoadOptions| -> std::result::Result<_, MapError> {
                let plain = Interpretation::default();
                OccupancyMap::from_image_with(path, r, Origin::new(0.0, 0.0), &plain, o)
            };
            crate::memory_limit::map_within(path, max_memory_mib, read)
        }
        (false, None) => Err(Error::MissingResolution {
            path: path.to_path_buf(),
        }),
    }
}
