//! Maps by extension: a ROS map_server YAML (`.yaml`, `.yml`) names its image, resolution
//! and origin; a plain PNG/PGM needs its cell size (origin at (0, 0)).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use usv_lattice::cancel::Cancel;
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
    load_map_cancellable(path, resolution_m, max_memory_mib, None)
}

/// As [`load_map_with`], stopping with [`Error::Cancelled`] (`reading the map`) once
/// `cancel` is raised by another thread: polled per MiB of the files read, per image row
/// decoded (the occupancy image and the cost image) and between the passes over the cells.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_engine::{Error, files::load_map_cancellable};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml");
/// let raised = AtomicBool::new(true);
/// let e = load_map_cancellable(path.as_ref(), None, None, Some(&raised)).unwrap_err();
/// assert!(matches!(e, Error::Cancelled { during: "reading the map" }), "{e}");
/// ```
pub fn load_map_cancellable(
    path: &Path,
    resolution_m: Option<f64>,
    max_memory_mib: Option<u64>,
    cancel: Option<&AtomicBool>,
) -> Result<OccupancyMap> {
    load_map_polling(path, resolution_m, max_memory_mib, Cancel::new(cancel))
}

/// As [`load_map_cancellable`], polling any [`Cancel`] (a flag, or a countdown that
/// cancels at a chosen poll).
pub(crate) fn load_map_polling(
    path: &Path,
    resolution_m: Option<f64>,
    max_memory_mib: Option<u64>,
    cancel: Cancel<'_>,
) -> Result<OccupancyMap> {
    let is_yaml = matches!(
        crate::files::extension(path).as_deref(),
        Some("yaml" | "yml")
    );
    match (is_yaml, resolution_m) {
        (true, _) => crate::memory_limit::map_within_polling(path, max_memory_mib, cancel, |o| {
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
            crate::memory_limit::map_within_polling(path, max_memory_mib, cancel, read)
        }
        (false, None) => Err(Error::MissingResolution {
            path: path.to_path_buf(),
        }),
    }
}
