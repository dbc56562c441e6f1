//! What every map reader shares: its limits and policies ([`LoadOptions`], the file size
//! caps), the checks of the values a file gives (resolution, origin, thresholds), and the
//! capped, cancellable reading of a file and of image rows.

use std::path::Path;

use super::{Interpretation, MapError, Origin};
use crate::cancel::Cancel;

/// Limits and policies of the readers.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_lattice::cancel::Cancel;
/// use usv_lattice::map::{LoadOptions, MapError, OccupancyMap};
/// let raised = AtomicBool::new(true);
/// let options = LoadOptions { cancel: Cancel::new(Some(&raised)), ..LoadOptions::default() };
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/canal.yaml");
/// let e = OccupancyMap::load_ros_yaml_with(path, &options).unwrap_err();
/// assert!(matches!(e, MapError::Cancelled { .. }), "{e}");
/// ```
#[derive(Debug, Clone, Copy)]
pub struct LoadOptions<'a> {
    /// Count unknown cells as obstacles (default true).
    pub unknown_is_occupied: bool,
    /// Largest width or height accepted, checked before any allocation (default 20 000).
    pub max_side: u32,
    /// Largest number of cells accepted (default 100 M, i.e. 10 000 × 10 000).
    pub max_cells: usize,
    /// Raised by another thread to stop reading with [`MapError::Cancelled`]: polled per
    /// MiB read, per image row decoded and between the passes over the cells (default:
    /// never).
    pub cancel: Cancel<'a>,
}

impl Default for LoadOptions<'_> {
    fn default() -> Self {
        LoadOptions {
            unknown_is_occupied: true,
            max_side: 20_000,
            max_cells: 100_000_000,
            cancel: Cancel::NEVER,
        }
    }
}

/// Largest map YAML file read, bytes.
pub const MAX_YAML_BYTES: u64 = 1 << 20;
/// Largest image file read, bytes.
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 30;

pub(crate) fn check_resolution(path: &Path, resolution_m: f64) -> Result<(), MapError> {
    if resolution_m.is_finite() && resolution_m > 0.0 {
        Ok(())
    } else {
        Err(MapError::BadResolution {
            path: path.to_path_buf(),
            value: resolution_m,
        })
    }
}

pub(crate) fn check_origin(path: &Path, o: Origin) -> Result<(), MapError> {
    if o.x_m.is_finite() && o.y_m.is_finite() && o.yaw_rad.is_finite() {
        Ok(())
    } else {
        Err(MapError::BadOrigin {
            path: path.to_path_buf(),
            x: o.x_m,
            y: o.y_m,
            yaw: o.yaw_rad,
        })
    }
}

pub(crate) fn check_interpretation(path: &Path, i: &Interpretation) -> Result<(), MapError> {
    for (key, value) in [
        ("occupied_thresh", i.occupied_thresh),
        ("free_thresh", i.free_thresh),
    ] {
        if !(0.0..=1.0).contains(&value) {
            return Err(MapError::ThresholdOutOfRange {
                path: path.to_path_buf(),
                key,
                value,
            });
        }
    }
    if i.free_thresh >= i.occupied_thresh {
        return Err(MapError::ThresholdOrder {
            path: path.to_path_buf(),
            free: i.free_thresh,
            occupied: i.occupied_thresh,
        });
    }
    Ok(())
}

pub(crate) fn read_capped(path: &Path, limit: u64) -> Result<Vec<u8>, MapError> {
    read_capped_cancellable(path, limit, Cancel::NEVER)
}

/// Bytes read per poll of the flag (about a millisecond from the page cache).
const READ_CHUNK_BYTES: u64 = 1 << 20;

/// As [`read_capped`], polling `cancel` once per MiB read.
pub(crate) fn read_capped_cancellable(
    path: &Path,
    limit: u64,
    cancel: Cancel<'_>,
) -> Result<Vec<u8>, MapError> {
    use std::io::Read;
    cancelled_in(path, cancel)?;
    let io = |source| MapError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let bytes = file.metadata().map_err(io)?.len();
    if bytes > limit {
        return Err(MapError::FileTooLarge {
            path: path.to_path_buf(),
            bytes,
            limit,
        });
    }
    let mut data = Vec::with_capacity(bytes as usize);
    // `take` guards against a file that grows while it is read.
    let mut file = file.take(limit + 1);
    loop {
        let before = data.len();
        (&mut file)
            .take(READ_CHUNK_BYTES)
            .read_to_end(&mut data)
            .map_err(io)?;
        cancelled_in(path, cancel)?;
        if data.len() == before {
            break;
        }
    }
    if data.len() as u64 > limit {
        return Err(MapError::FileTooLarge {
            path: path.to_path_buf(),
            bytes: data.len() as u64,
            limit,
        });
    }
    Ok(data)
}

/// Values of an image or array held north row first (rows of `width`), as the map holds
/// them (south row first), each through `cell`; `Cancelled` once `cancel` is raised
/// (polled once a row).
///
/// ```
/// use usv_lattice::cancel::Cancel;
/// use usv_lattice::map::south_first_rows;
/// let rows = south_first_rows(&[1, 2, 3, 4], 2, |&v| v * 10, Cancel::NEVER).unwrap();
/// assert_eq!(rows, vec![30, 40, 10, 20]);
/// ```
pub fn south_first_rows<T, U>(
    values: &[T],
    width: usize,
    cell: impl Fn(&T) -> U,
    cancel: Cancel<'_>,
) -> Result<Vec<U>, crate::cancel::Cancelled> {
    let mut out = Vec::with_capacity(values.len());
    for row in values.chunks(width.max(1)).rev() {
        cancel.check()?;
        out.extend(row.iter().map(&cell));
    }
    cancel.check()?;
    Ok(out)
}

/// `Err(MapError::Cancelled)` about `path` if `cancel` is raised.
#[inline]
pub(crate) fn cancelled_in(path: &Path, cancel: Cancel<'_>) -> Result<(), MapError> {
    cancel.check().map_err(|_| MapError::Cancelled {
        path: path.to_path_buf(),
    })
}
