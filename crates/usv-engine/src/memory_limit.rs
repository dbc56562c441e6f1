//! The memory budget (`--max-memory-mib N`, `max_memory_mib=N`): the search stops with the
//! budget error before it could hold more than N MiB (see
//! [`SearchConfig::max_memory_bytes`](usv_lattice::search::SearchConfig::max_memory_bytes)),
//! and a map or primitive set whose decoded size is over N MiB is refused when it is read,
//! with [`Error::OverMemoryLimit`] naming the file and both sizes. A map is refused from its
//! image header, before its cells are allocated.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use usv_lattice::cancel::Cancel;
use usv_lattice::map::{LoadOptions, MapError, OccupancyMap};
use usv_lattice::primitive::{Pose, Primitive, PrimitiveSet};

use crate::error::{Error, Field, Result};

/// Bytes in a MiB.
pub const MIB: u64 = 1 << 20;

/// Bytes a map cell takes once decoded and prepared for planning, at most: its class and
/// blocked mask (1 byte each), the ROS value and cost layers (1 byte each) and the f32
/// distance field (4 bytes).
pub const MAP_BYTES_PER_CELL: u64 = 8;

/// A memory budget given in MiB, as bytes: at least 1 MiB, and addressable.
///
/// ```
/// use usv_engine::memory_limit::limit_bytes;
/// assert_eq!(limit_bytes(3).unwrap(), 3 << 20);
/// assert!(limit_bytes(0).is_err());
/// assert!(limit_bytes(u64::MAX).is_err());
/// ```
pub fn limit_bytes(mib: u64) -> Result<usize> {
    let invalid = |reason| Error::InvalidValue {
        field: Field::MaxMemory,
        value: mib.to_string(),
        reason,
    };
    if mib == 0 {
        return Err(invalid("must be ≥ 1 MiB"));
    }
    mib.checked_mul(MIB)
        .and_then(|b| usize::try_from(b).ok())
        .ok_or_else(|| invalid("too large for this machine's addresses"))
}

/// The decoded size of a `width × height` map (see [`MAP_BYTES_PER_CELL`]).
pub fn map_bytes(width: u64, height: u64) -> u64 {
    width
        .saturating_mul(height)
        .saturating_mul(MAP_BYTES_PER_CELL)
}

/// The decoded size of a primitive set: its primitives, their poses and swaths, and its
/// free-space table.
pub fn primitive_set_bytes(set: &PrimitiveSet) -> u64 {
    let primitives: usize = set
        .primitives
        .iter()
        .map(|p| {
            size_of::<Primitive>()
                + p.poses.capacity() * size_of::<Pose>()
                + p.swath.capacity() * size_of::<[i32; 2]>()
                + p.curvature_knots_1_m.capacity() * size_of::<f64>()
        })
        .sum();
    let table = set.free_space.as_ref().map_or(0, |t| t.size_bytes());
    (primitives + table) as u64
}

/// Reads a map with `read`, refusing one over `max_memory_mib`: `read` gets load options
/// whose cell limit is what the budget allows, so the image reader refuses it from its
/// header; the decoded map is checked again (a cost image may be larger).
///
/// ```
/// use usv_engine::memory_limit::map_within;
/// use usv_engine::lattice::map::{LoadOptions, OccupancyMap};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml");
/// let read = |o: &LoadOptions<'_>| OccupancyMap::load_ros_yaml_with(path, o);
/// assert!(map_within(path.as_ref(), Some(64), read).is_ok());
/// let err = map_within(path.as_ref(), Some(1), read).unwrap_err();
/// assert!(err.to_string().contains("memory limit"), "{err}");
/// ```
pub fn map_within(
    path: &Path,
    max_memory_mib: Option<u64>,
    read: impl FnOnce(&LoadOptions) -> std::result::Result<OccupancyMap, MapError>,
) -> Result<OccupancyMap> {
    map_within_cancellable(path, max_memory_mib, None, read)
}

/// As [`map_within`], the load options carrying `cancel`: raised by another thread, the
/// reading stops with [`Error::Cancelled`] (`reading the map`).
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_engine::memory_limit::map_within_cancellable;
/// use usv_engine::lattice::map::{LoadOptions, OccupancyMap};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml");
/// let read = |o: &LoadOptions<'_>| OccupancyMap::load_ros_yaml_with(path, o);
/// let raised = AtomicBool::new(true);
/// let err = map_within_cancellable(path.as_ref(), None, Some(&raised), read).unwrap_err();
/// assert_eq!(err.kind(), usv_engine::ErrorKind::Cancelled);
/// ```
pub fn map_within_cancellable(
    path: &Path,
    max_memory_mib: Option<u64>,
    cancel: Option<&AtomicBool>,
    read: impl FnOnce(&LoadOptions) -> std::result::Result<OccupancyMap, MapError>,
) -> Result<OccupancyMap> {
    map_within_polling(path, max_memory_mib, Cancel::new(cancel), read)
}

/// As [`map_within_cancellable`], polling any [`Cancel`].
pub(crate) fn map_within_polling(
    path: &Path,
    max_memory_mib: Option<u64>,
    cancel: Cancel<'_>,
    read: impl FnOnce(&LoadOptions) -> std::result::Result<OccupancyMap, MapError>,
) -> Result<OccupancyMap> {
    let defaults = LoadOptions {
        cancel,
        ..LoadOptions::default()
    };
    let Some(mib) = max_memory_mib else {
        return Ok(read(&defaults)?);
    };
    let limit = limit_bytes(mib)? as u64;
    let cells = usize::try_from(limit / MAP_BYTES_PER_CELL).unwrap_or(usize::MAX);
    let options = LoadOptions {
        max_cells: defaults.max_cells.min(cells.max(1)),
        ..defaults
    };
    let map = match read(&options) {
        // Refused for the budget, not for the reader's own limits.
        Err(MapError::BadImageSize {
            path: image,
            width,
            height,
            ..
        }) if width > 0
            && height > 0
            && width <= u64::from(defaults.max_side)
            && height <= u64::from(defaults.max_side)
            && width * height <= defaults.max_cells as u64 =>
        {
            return Err(over(
                path,
                &format!("map ({})", image.display()),
                map_bytes(width, height),
                mib,
            ));
        }
        other => other?,
    };
    let needed = map_bytes(u64::from(map.width()), u64::from(map.height()));
    if needed > limit {
        return Err(over(path, "map", needed, mib));
    }
    Ok(map)
}

/// Refuses a primitive set read from `path` whose decoded size is over `max_memory_mib`.
///
/// ```
/// use usv_engine::memory_limit::check_primitive_set;
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../primitives/thesis.usvp");
/// let set = usv_engine::files::read_file(path.as_ref(), None).unwrap();
/// assert!(check_primitive_set(path.as_ref(), &set, Some(1 << 10)).is_ok());
/// assert!(check_primitive_set(path.as_ref(), &set, None).is_ok());
/// ```
pub fn check_primitive_set(
    path: &Path,
    set: &PrimitiveSet,
    max_memory_mib: Option<u64>,
) -> Result<()> {
    let Some(mib) = max_memory_mib else {
        return Ok(());
    };
    let limit = limit_bytes(mib)? as u64;
    let needed = primitive_set_bytes(set);
    if needed > limit {
        return Err(over(path, "primitive set", needed, mib));
    }
    Ok(())
}

/// Refuses a `width × height` map read from `path` (e.g. an SBPL environment's grid,
/// before it is turned into a map) whose decoded size is over `max_memory_mib`.
///
/// ```
/// use usv_engine::memory_limit::check_map_size;
/// let path = std::path::Path::new("env.cfg");
/// assert!(check_map_size(path, 1000, 1000, Some(64)).is_ok());
/// assert!(check_map_size(path, 1000, 1000, Some(1)).is_err());
/// assert!(check_map_size(path, 100_000, 100_000, None).is_ok());
/// ```
pub fn check_map_size(
    path: &Path,
    width: u64,
    height: u64,
    max_memory_mib: Option<u64>,
) -> Result<()> {
    let Some(mib) = max_memory_mib else {
        return Ok(());
    };
    let limit = limit_bytes(mib)? as u64;
    let needed = map_bytes(width, height);
    if needed > limit {
        return Err(over(path, "map", needed, mib));
    }
    Ok(())
}

fn over(path: &Path, what: &str, needed_bytes: u64, limit_mib: u64) -> Error {
    Error::OverMemoryLimit {
        path: path.to_path_buf(),
        what: what.to_string(),
        needed_bytes,
        limit_mib,
    }
}
