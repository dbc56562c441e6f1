//! Primitive files by extension: `.usvp` (ours), `.mprim` (SBPL), `.json` (Nav2 Smac lattice,
//! read only). SBPL and Nav2 files carry no footprint or speed: a lattice spec may lend
//! them its footprint, first speed and turn rate; without one the footprint is a 0.1 m
//! square, so that the swaths are the cells the path itself crosses.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use usv_lattice::cancel::Cancel;
use usv_lattice::format::{self, FormatError, ImportOptions};
use usv_lattice::lattice::LatticeSpec;
use usv_lattice::lattice::spec::FootprintSpec;
use usv_lattice::primitive::PrimitiveSet;

use crate::error::{Error, Result};

/// The kinds of primitive file, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PrimitiveFileKind {
    /// Ours: binary, versioned, checksummed (docs/usvp-format.md).
    Usvp,
    /// SBPL's motion primitive text file.
    Mprim,
    /// Nav2 Smac lattice planner JSON (read only).
    Nav2Json,
}

impl PrimitiveFileKind {
    /// The kind a path's extension names.
    pub fn of(path: &Path) -> Result<Self> {
        match crate::files::extension(path).as_deref() {
            Some("usvp") => Ok(Self::Usvp),
            Some("mprim") => Ok(Self::Mprim),
            Some("json") => Ok(Self::Nav2Json),
            _ => Err(Error::UnknownFileKind {
                path: path.to_path_buf(),
                what: "primitive",
                expected: ".usvp, .mprim or Nav2 .json",
            }),
        }
    }
}

/// Half the side of the point footprint a foreign file without a spec gets (metres).
pub const POINT_HALF_M: f64 = 1e-6;

/// How a foreign file is given a footprint and speed (see the module doc).
pub fn import_options(spec: Option<&LatticeSpec>) -> ImportOptions {
    match spec {
        Some(spec) => {
            let mut options = ImportOptions::new(spec.footprint.clone());
            options.name = spec.name.clone();
            if let Some(level) = spec.speeds.iter().find(|l| l.speed_m_s != 0.0) {
                options.nominal_speed_m_s = level.speed_m_s.abs();
            }
            if let Some(rate) = spec.speeds.iter().find_map(|l| l.turn_rate_rad_s) {
                options.turn_rate_rad_s = rate;
            }
            options
        }
        // A point, as SBPL takes a robot without a footprint: a square of 2 µm, whose swath
        // at a pose is the cell that holds it.
        None => ImportOptions::new(FootprintSpec {
            polygon_m: vec![
                [POINT_HALF_M, POINT_HALF_M],
                [-POINT_HALF_M, POINT_HALF_M],
                [-POINT_HALF_M, -POINT_HALF_M],
                [POINT_HALF_M, -POINT_HALF_M],
            ],
            margin_m: 0.0,
        }),
    }
}

/// Reads any primitive file into a set, by extension.
///
/// ```
/// use usv_engine::files::read_file;
/// let set = read_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../primitives/thesis.usvp").as_ref(), None).unwrap();
/// assert_eq!(set.primitives.len(), 72);
/// ```
pub fn read_file(path: &Path, spec: Option<&LatticeSpec>) -> Result<PrimitiveSet> {
    read_file_as(path, PrimitiveFileKind::of(path)?, spec)
}

/// As [`read_file`], stopping with the cancelled error ([`ErrorKind::Cancelled`](crate::ErrorKind))
/// once `cancel` is raised by another thread: a `.usvp` polls it once per primitive, the
/// (small) SBPL and Nav2 files before and after they are read.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_engine::{ErrorKind, files::read_file_cancellable};
/// let raised = AtomicBool::new(true);
/// let path = std::path::Path::new("../../primitives/thesis.usvp");
/// let e = read_file_cancellable(path, None, Some(&raised)).unwrap_err();
/// assert_eq!(e.kind(), ErrorKind::Cancelled);
/// ```
pub fn read_file_cancellable(
    path: &Path,
    spec: Option<&LatticeSpec>,
    cancel: Option<&AtomicBool>,
) -> Result<PrimitiveSet> {
    read_file_polling(path, spec, Cancel::new(cancel))
}

/// As [`read_file_cancellable`], polling any [`Cancel`].
pub(crate) fn read_file_polling(
    path: &Path,
    spec: Option<&LatticeSpec>,
    cancel: Cancel<'_>,
) -> Result<PrimitiveSet> {
    let kind = PrimitiveFileKind::of(path)?;
    let cancelled = |_: usv_lattice::cancel::Cancelled| crate::Error::Cancelled {
        during: "reading the primitive set",
    };
    cancel.check().map_err(cancelled)?;
    let set = match kind {
        PrimitiveFileKind::Usvp => match format::read_usvp_file_cancellable(path, cancel) {
            Err(e) if e.is_cancelled() => return Err(cancelled(usv_lattice::cancel::Cancelled)),
            read => read?,
        },
        PrimitiveFileKind::Mprim => match format::read_mprim_file_cancellable(path, cancel) {
            Err(e) if e.is_cancelled() => return Err(cancelled(usv_lattice::cancel::Cancelled)),
            read => {
                let in_file = |e: FormatError| FormatError::InFile {
                    path: path.display().to_string(),
                    source: Box::new(e),
                };
                format::mprim_to_primitive_set(&read?, &import_options(spec)).map_err(in_file)?
            }
        },
        kind => read_file_as(path, kind, spec)?,
    };
    cancel.check().map_err(cancelled)?;
    Ok(set)
}

/// Reads a primitive file of the given kind, whatever its extension.
pub fn read_file_as(
    path: &Path,
    kind: PrimitiveFileKind,
    spec: Option<&LatticeSpec>,
) -> Result<PrimitiveSet> {
    let in_file = |e: FormatError| FormatError::InFile {
        path: path.display().to_string(),
        source: Box::new(e),
    };
    Ok(match kind {
        PrimitiveFileKind::Usvp => format::read_usvp_file(path)?,
        PrimitiveFileKind::Mprim => {
            let mprim = format::read_mprim_file(path)?;
            format::mprim_to_primitive_set(&mprim, &import_options(spec)).map_err(in_file)?
        }
        PrimitiveFileKind::Nav2Json => {
            let nav2 = format::read_nav2_json_file(path)?;
            format::nav2_to_primitive_set(&nav2, &import_options(spec)).map_err(in_file)?
        }
    })
}

/// Writes a set as `.usvp` or `.mprim`, by extension.
pub fn write_file(set: &PrimitiveSet, path: &Path) -> Result<()> {
    write_file_as(set, path, PrimitiveFileKind::of(path)?)
}

/// Writes a set as the given kind, whatever the path's extension. A file that cannot be
/// written is an [`Error::Write`]; a set the format cannot express, an [`Error::Format`].
pub fn write_file_as(set: &PrimitiveSet, path: &Path, kind: PrimitiveFileKind) -> Result<()> {
    let written = match kind {
        PrimitiveFileKind::Usvp => format::write_usvp_file(set, path),
        PrimitiveFileKind::Mprim => {
            let mprim = format::primitive_set_to_mprim(set).map_err(|e| FormatError::InFile {
                path: path.display().to_string(),
                source: Box::new(e),
            })?;
            format::write_mprim_file(&mprim, path)
        }
        PrimitiveFileKind::Nav2Json => {
            return Err(Error::ReadOnlyFormat {
                path: path.to_path_buf(),
                format: "Nav2 lattice JSON",
            });
        }
    };
    written.map_err(|e| match e {
        FormatError::Io { source, .. } => Error::Write {
            path: path.to_path_buf(),
            source,
        },
        other => Error::Format(other),
    })
}
