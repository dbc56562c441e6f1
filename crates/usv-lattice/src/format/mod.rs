//! Primitive files.
//!
//! - [`usvp`]: our own binary format (specified in `docs/usvp-format.md`): versioned,
//!   little-endian, one CRC-32 per section; [`write_usvp`], [`read_usvp`].
//! - [`mprim`]: SBPL `.mprim` text files, read ([`read_mprim`]) and written
//!   ([`write_mprim`]), and converted to and from a [`PrimitiveSet`].
//! - [`nav2`]: Nav2 Smac lattice-planner JSON ([`read_nav2_json`]), converted to a
//!   [`PrimitiveSet`].
//! - [`sbpl_env`]: SBPL environment files (`.cfg`: the grid, thresholds, start, goal,
//!   speeds), read and written; [`sbpl_cells`]: the cells SBPL checks for an action.
//!
//! Every reader returns a typed [`FormatError`] naming the file, section, line or primitive
//! and what is wrong; none panics or allocates beyond what the input justifies.
//!
//! [`PrimitiveSet`]: crate::primitive::PrimitiveSet

pub mod mprim;
pub mod nav2;
pub mod sbpl_cells;
pub mod sbpl_env;
pub mod usvp;

mod convert;
mod tokens;

pub use convert::ImportOptions;
pub use mprim::{
    MAX_MPRIM_BYTES, MprimPrimitive, MprimSet, mprim_to_primitive_set, mprim_to_string,
    primitive_set_to_mprim, read_mprim, read_mprim_cancellable, read_mprim_file,
    read_mprim_file_cancellable, write_mprim, write_mprim_file,
};
pub use nav2::{Nav2Lattice, nav2_to_primitive_set, read_nav2_json, read_nav2_json_file};
pub use sbpl_cells::{SbplFootprint, apply_sbpl_collision, apply_sbpl_rule};
pub use sbpl_env::{
    SbplCell, SbplEnvironment, read_sbpl_env, read_sbpl_env_cancellable, read_sbpl_env_file,
    read_sbpl_env_file_cancellable, sbpl_env_to_string,
};
pub use usvp::{
    UsvpContents, read_usvp, read_usvp_contents, read_usvp_contents_cancellable, read_usvp_file,
    read_usvp_file_cancellable, write_usvp, write_usvp_file, write_usvp_with_heuristic,
};

use thiserror::Error;

/// A primitive file could not be read or written.
#[derive(Debug, Error)]
pub enum FormatError {
    /// The file itself could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system reported.
        source: std::io::Error,
    },
    /// Writing to a stream failed.
    #[error("write failed: {0}")]
    Write(#[from] std::io::Error),
    /// An error inside a named file (added by the `*_file` helpers).
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong inside it.
        source: Box<FormatError>,
    },
    /// A `.usvp` file is malformed: where (`section` is `header` or the section tag,
    /// `offset` the byte offset in the file) and what.
    #[error(
        ".usvp {section} at byte {offset}{}: {message}",
        primitive.map(|p| format!(", primitive {p}")).unwrap_or_default()
    )]
    Usvp {
        /// `header`, `section k header` or the section's tag (`SPEC`, `PRIM`, ...).
        section: String,
        /// Byte offset in the file.
        offset: u64,
        /// The primitive's position in the file, if one is at fault.
        primitive: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A text file (`.mprim`) is malformed at a line (1-based).
    #[error(
        "{format} line {line}{}: {message}",
        primitive.map(|p| format!(" (primitive {p})")).unwrap_or_default()
    )]
    Line {
        /// The format (`.mprim`).
        format: &'static str,
        /// The line, 1-based.
        line: usize,
        /// The primitive's id in the file, if one is at fault.
        primitive: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A JSON file is not valid JSON or does not have the expected shape.
    #[error("{format} JSON line {line} column {column}: {message}")]
    Json {
        /// The format (`Nav2 lattice`).
        format: &'static str,
        /// The line, 1-based.
        line: usize,
        /// The column, 1-based.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The content is well-formed but inconsistent (e.g. an index out of range); names the
    /// primitive (its position, or its id in the file) if one is at fault.
    #[error(
        "{format}{}: {message}",
        primitive.map(|p| format!(" primitive {p}")).unwrap_or_default()
    )]
    Invalid {
        /// The format (`.usvp`, `.mprim`, `Nav2 lattice`).
        format: &'static str,
        /// The primitive's position, or its id in the file, if one is at fault.
        primitive: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The embedded or derived lattice spec is invalid.
    #[error("{format}: lattice spec: {source}")]
    Spec {
        /// The format (or section) the spec came from or was derived for.
        format: &'static str,
        /// What is wrong with the spec.
        source: crate::lattice::spec::SpecError,
    },
    /// The footprint given for swath computation is unusable.
    #[error("footprint: {0}")]
    Footprint(#[from] crate::primitive::footprint::FootprintError),
    /// Reading was cancelled from another thread ([`crate::cancel`]).
    #[error("reading cancelled")]
    Cancelled,
    /// The set cannot be expressed in the target format (e.g. several speeds in `.mprim`).
    #[error("{format} cannot hold this set: {message}")]
    Unsupported {
        /// The target format.
        format: &'static str,
        /// What the set has that the format cannot hold.
        message: String,
    },
}

impl FormatError {
    /// Whether reading was cancelled (in a named file or not), rather than the file being
    /// wrong.
    pub fn is_cancelled(&self) -> bool {
        match self {
            FormatError::Cancelled => true,
            FormatError::InFile { source, .. } => source.is_cancelled(),
            _ => false,
        }
    }

    pub(crate) fn in_file(self, path: &std::path::Path) -> Self {
        FormatError::InFile {
            path: path.display().to_string(),
            source: Box::new(self),
        }
    }

    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        FormatError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

/// The text of `path` (at most `limit` bytes, UTF-8), read a MiB at a time with a poll of
/// `cancel` before each: what the text readers share. Errors name the file (`format` in a
/// size error).
pub(crate) fn read_text_capped(
    path: &std::path::Path,
    limit: u64,
    format: &'static str,
    cancel: crate::cancel::Cancel<'_>,
) -> Result<String, FormatError> {
    let io = |e| FormatError::io(path, e);
    let cancelled = || FormatError::Cancelled.in_file(path);
    let too_large = |message: String| {
        FormatError::Invalid {
            format,
            primitive: None,
            message,
        }
        .in_file(path)
    };
    cancel.check().map_err(|_| cancelled())?;
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > limit {
        return Err(too_large(format!(
            "{size} bytes is above the {limit}-byte limit"
        )));
    }
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    let mut chunk = vec![0u8; 1 << 20];
    loop {
        cancel.check().map_err(|_| cancelled())?;
        let n = std::io::Read::read(&mut file, &mut chunk).map_err(io)?;
        if n == 0 {
            break;
        }
        // a file that grows while it is read
        if bytes.len() as u64 + n as u64 > limit {
            return Err(too_large(format!("more than the {limit}-byte limit")));
        }
        bytes.extend_from_slice(&chunk[..n]);
    }
    String::from_utf8(bytes)
        .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))
}
