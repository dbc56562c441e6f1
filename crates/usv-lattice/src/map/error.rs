//! Errors of the map readers and writers. Every variant names the file and, where there is
//! one, the YAML key or image field at fault.

use std::path::PathBuf;

use thiserror::Error;

/// A map could not be read, built or written.
#[derive(Debug, Error)]
pub enum MapError {
    /// The file could not be opened or read (or written).
    #[error("cannot read or write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The image named by a map YAML does not exist.
    #[error("map {yaml}: image {image} does not exist")]
    MissingImage { yaml: PathBuf, image: PathBuf },
    /// The file is larger than a map file may be (checked before reading it).
    #[error("{path}: file is {bytes} bytes, more than the limit of {limit}")]
    FileTooLarge {
        path: PathBuf,
        bytes: u64,
        limit: u64,
    },
    /// The YAML text is not valid YAML (or not UTF-8).
    #[error("map YAML {path}: {message}")]
    Yaml { path: PathBuf, message: String },
    /// The YAML document is not a mapping of keys to values.
    #[error("map YAML {path}: the document is not a mapping of keys to values")]
    NotAMapping { path: PathBuf },
    /// A required key is missing.
    #[error("map YAML {path}: missing key `{key}`")]
    MissingKey { path: PathBuf, key: &'static str },
    /// A key has a value of the wrong type or form.
    #[error("map YAML {path}: key `{key}` = {value}: {reason}")]
    BadValue {
        path: PathBuf,
        key: &'static str,
        value: String,
        reason: &'static str,
    },
    /// `mode` is not `trinary`, `scale` or `raw`.
    #[error("map YAML {path}: unknown mode `{mode}` (expected trinary, scale or raw)")]
    UnknownMode { path: PathBuf, mode: String },
    /// The resolution is not a finite positive number.
    #[error("map {path}: resolution {value} m/cell is not a finite positive number")]
    BadResolution { path: PathBuf, value: f64 },
    /// The origin is not finite.
    #[error("map {path}: origin [{x}, {y}, {yaw}] is not finite")]
    BadOrigin {
        path: PathBuf,
        x: f64,
        y: f64,
        yaw: f64,
    },
    /// A threshold is outside [0, 1] (or NaN).
    #[error("map {path}: `{key}` = {value} is outside [0, 1]")]
    ThresholdOutOfRange {
        path: PathBuf,
        key: &'static str,
        value: f64,
    },
    /// `free_thresh` is not below `occupied_thresh`.
    #[error("map {path}: free_thresh {free} must be below occupied_thresh {occupied}")]
    ThresholdOrder {
        path: PathBuf,
        free: f64,
        occupied: f64,
    },
    /// The image is neither PNG nor PGM, or uses a variant this reader does not take.
    #[error("image {path}: {reason}")]
    UnsupportedImage { path: PathBuf, reason: String },
    /// The PGM header is malformed (`field` names the header field).
    #[error("PGM {path}: bad header field `{field}`: {reason}")]
    BadHeader {
        path: PathBuf,
        field: &'static str,
        reason: String,
    },
    /// The pixel data is shorter than the header says.
    #[error(
        "image {path}: truncated pixel data: {expected} expected, {actual} present (bytes; samples for a plain P2 PGM)"
    )]
    Truncated {
        path: PathBuf,
        expected: usize,
        actual: usize,
    },
    /// A PGM sample is above the stated maxval.
    #[error("PGM {path}: sample {value} at pixel {index} exceeds maxval {maxval}")]
    BadSample {
        path: PathBuf,
        index: usize,
        value: u32,
        maxval: u32,
    },
    /// The image is empty or larger than the reader accepts (checked before allocating).
    #[error(
        "image {path}: size {width} x {height} is outside 1..={max_side} per side or above {max_cells} cells"
    )]
    BadImageSize {
        path: PathBuf,
        width: u64,
        height: u64,
        max_side: u32,
        max_cells: usize,
    },
    /// The PNG decoder failed (corrupt or truncated data, bad CRC, ...).
    #[error("PNG {path}: {source}")]
    Png {
        path: PathBuf,
        source: png::DecodingError,
    },
    /// The PNG encoder failed.
    #[error("PNG {path}: cannot encode: {source}")]
    PngEncode {
        path: PathBuf,
        source: png::EncodingError,
    },
    /// `from_cells` got a cell vector whose length is not width × height.
    #[error("map cells: {len} cells given for a {width} x {height} map")]
    CellCount { width: u32, height: u32, len: usize },
}

impl MapError {
    /// The file the error is about, if it is about one.
    pub fn path(&self) -> Option<&std::path::Path> {
        use MapError::*;
        match self {
            Io { path, .. }
            | FileTooLarge { path, .. }
            | Yaml { path, .. }
            | NotAMapping { path }
            | MissingKey { path, .. }
            | BadValue { path, .. }
            | UnknownMode { path, .. }
            | BadResolution { path, .. }
            | BadOrigin { path, .. }
            | ThresholdOutOfRange { path, .. }
            | ThresholdOrder { path, .. }
            | UnsupportedImage { path, .. }
            | BadHeader { path, .. }
            | Truncated { path, .. }
            | BadSample { path, .. }
            | BadImageSize { path, .. }
            | Png { path, .. }
            | PngEncode { path, .. } => Some(path),
            MissingImage { yaml, .. } => Some(yaml),
            CellCount { .. } => None,
        }
    }
}
