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
        /// The file.
        path: PathBuf,
        /// What the operating system reported.
        source: std::io::Error,
    },
    /// The image named by a map YAML does not exist.
    #[error("map {yaml}: image {image} does not exist")]
    MissingImage {
        /// The map YAML file.
        yaml: PathBuf,
        /// The image it names (resolved against the YAML file's folder).
        image: PathBuf,
    },
    /// The file is larger than a map file may be (checked before reading it).
    #[error("{path}: file is {bytes} bytes, more than the limit of {limit}")]
    FileTooLarge {
        /// The file.
        path: PathBuf,
        /// Its size.
        bytes: u64,
        /// The largest size accepted.
        limit: u64,
    },
    /// The YAML text is not valid YAML (or not UTF-8).
    #[error("map YAML {path}: {message}")]
    Yaml {
        /// The YAML file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The YAML document is not a mapping of keys to values.
    #[error("map YAML {path}: the document is not a mapping of keys to values")]
    NotAMapping {
        /// The YAML file.
        path: PathBuf,
    },
    /// A required key is missing.
    #[error("map YAML {path}: missing key `{key}`")]
    MissingKey {
        /// The YAML file.
        path: PathBuf,
        /// The key.
        key: &'static str,
    },
    /// A key has a value of the wrong type or form.
    #[error("map YAML {path}: key `{key}` = {value}: {reason}")]
    BadValue {
        /// The YAML file.
        path: PathBuf,
        /// The key.
        key: &'static str,
        /// Its value, as written.
        value: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The `crs` key names a CRS that cannot hold a map (unknown, geographic, not metres).
    #[error("map YAML {path}: key `crs`: {source}")]
    Georeference {
        /// The YAML file.
        path: PathBuf,
        /// What is wrong with the CRS.
        source: super::GeoError,
    },
    /// `mode` is not `trinary`, `scale` or `raw`.
    #[error("map YAML {path}: unknown mode `{mode}` (expected trinary, scale or raw)")]
    UnknownMode {
        /// The YAML file.
        path: PathBuf,
        /// The mode given.
        mode: String,
    },
    /// The resolution is not a finite positive number.
    #[error("map {path}: resolution {value} m/cell is not a finite positive number")]
    BadResolution {
        /// The map file.
        path: PathBuf,
        /// The resolution given, metres per cell.
        value: f64,
    },
    /// The origin is not finite.
    #[error("map {path}: origin [{x}, {y}, {yaw}] is not finite")]
    BadOrigin {
        /// The map file.
        path: PathBuf,
        /// The origin's x, metres.
        x: f64,
        /// The origin's y, metres.
        y: f64,
        /// The origin's yaw, radians.
        yaw: f64,
    },
    /// A threshold is outside [0, 1] (or NaN).
    #[error("map {path}: `{key}` = {value} is outside [0, 1]")]
    ThresholdOutOfRange {
        /// The map file.
        path: PathBuf,
        /// `occupied_thresh` or `free_thresh`.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// `free_thresh` is not below `occupied_thresh`.
    #[error("map {path}: free_thresh {free} must be below occupied_thresh {occupied}")]
    ThresholdOrder {
        /// The map file.
        path: PathBuf,
        /// `free_thresh`.
        free: f64,
        /// `occupied_thresh`.
        occupied: f64,
    },
    /// The image is neither PNG nor PGM, or uses a variant this reader does not take.
    #[error("image {path}: {reason}")]
    UnsupportedImage {
        /// The image file.
        path: PathBuf,
        /// What the reader does not take.
        reason: String,
    },
    /// The PGM header is malformed (`field` names the header field).
    #[error("PGM {path}: bad header field `{field}`: {reason}")]
    BadHeader {
        /// The image file.
        path: PathBuf,
        /// The header field: `magic`, `width`, `height`, `maxval` or `raster`.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The pixel data is shorter than the header says.
    #[error(
        "image {path}: truncated pixel data: {expected} expected, {actual} present (bytes; samples for a plain P2 PGM)"
    )]
    Truncated {
        /// The image file.
        path: PathBuf,
        /// Bytes (samples for a plain PGM) the header calls for.
        expected: usize,
        /// Bytes (samples) present.
        actual: usize,
    },
    /// A PGM sample is above the stated maxval.
    #[error("PGM {path}: sample {value} at pixel {index} exceeds maxval {maxval}")]
    BadSample {
        /// The image file.
        path: PathBuf,
        /// The pixel, in file order.
        index: usize,
        /// The sample.
        value: u32,
        /// The header's maxval.
        maxval: u32,
    },
    /// The image is empty or larger than the reader accepts (checked before allocating).
    #[error(
        "image {path}: size {width} x {height} is outside 1..={max_side} per side or above {max_cells} cells"
    )]
    BadImageSize {
        /// The image file.
        path: PathBuf,
        /// Its width, pixels.
        width: u64,
        /// Its height, pixels.
        height: u64,
        /// The largest side accepted, pixels.
        max_side: u32,
        /// The most cells accepted.
        max_cells: usize,
    },
    /// The PNG decoder failed (corrupt or truncated data, bad CRC, ...).
    #[error("PNG {path}: {source}")]
    Png {
        /// The image file.
        path: PathBuf,
        /// The decoder's error.
        source: png::DecodingError,
    },
    /// The PNG encoder failed.
    #[error("PNG {path}: cannot encode: {source}")]
    PngEncode {
        /// The image file.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// `from_cells` got a cell vector whose length is not width × height.
    #[error("map cells: {len} cells given for a {width} x {height} map")]
    CellCount {
        /// The map's width, cells.
        width: u32,
        /// The map's height, cells.
        height: u32,
        /// The cells given.
        len: usize,
    },
    /// A hull outline has fewer than 3 vertices.
    #[error("hull outline has {count} vertices; a polygon needs at least 3")]
    OutlineTooShort {
        /// The vertices given.
        count: usize,
    },
    /// A vertex of a hull outline (as given, or as placed at a pose) is NaN or infinite.
    #[error("hull outline vertex {index} = {vertex:?} is not finite")]
    OutlineNotFinite {
        /// Its position in the outline.
        index: usize,
        /// The vertex, metres.
        vertex: [f64; 2],
    },
    /// A cost image's size differs from the occupancy map's.
    #[error("cost image {path} is {width} x {height} cells, the map {map_width} x {map_height}")]
    CostImageSize {
        /// The cost image.
        path: PathBuf,
        /// Its width, pixels.
        width: u32,
        /// Its height, pixels.
        height: u32,
        /// The map's width, cells.
        map_width: u32,
        /// The map's height, cells.
        map_height: u32,
    },
    /// A parameter of the cost inflation is NaN, infinite or negative.
    #[error("cost inflation: {name} = {value} must be finite and >= 0")]
    BadInflation {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Reading was cancelled from another thread ([`LoadOptions::cancel`](super::LoadOptions)).
    #[error("{path}: reading cancelled")]
    Cancelled {
        /// The file being read.
        path: PathBuf,
    },
    /// A clearance query's range is NaN or negative.
    #[error("clearance range {value} m must be >= 0 (or infinite)")]
    BadClearanceRange {
        /// The range given, metres.
        value: f64,
    },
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
            | Georeference { path, .. }
            | CostImageSize { path, .. }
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
            | PngEncode { path, .. }
            | Cancelled { path } => Some(path),
            MissingImage { yaml, .. } => Some(yaml),
            CellCount { .. }
            | OutlineTooShort { .. }
            | OutlineNotFinite { .. }
            | BadInflation { .. }
            | BadClearanceRange { .. } => None,
        }
    }
}
