//! `.usvp`: the project's binary primitive-set format (spec: `docs/usvp-format.md`).
//!
//! Version 2 (written; version 1, without the primitives' cost multipliers, is still
//! read, see [`OLDEST_VERSION`]). Little-endian throughout. A 16-byte header (magic
//! `USVP`, version, section count, header CRC), then sections, each a 20-byte header (tag,
//! flags, length, CRC-32 of the payload) and its payload: `SPEC` (the lattice spec as TOML
//! text), `FOOT` (the grown footprint), `PRIM` (the primitives, with poses and run-length
//! swaths), and optionally `HEUR` (the set's free-space heuristic table,
//! [`crate::search::FreeSpaceTable`], or opaque bytes). Readers skip unknown optional
//! sections and reject unknown required ones.
//!
//! The reader checks every count against the bytes that remain before allocating, every
//! index against the spec's sets, every float for finiteness and every checksum; it never
//! panics on any input.

use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use super::FormatError;
use crate::cancel::Cancel;
use crate::lattice::LatticeSpec;
use crate::primitive::footprint::Footprint;
use crate::primitive::free_space::{FreeSpaceTable, TableError};
use crate::primitive::{EndState, MotionState, Pose, Primitive, PrimitiveSet};

mod check;
mod read;
mod write;

use check::Checker;
pub use read::{read_usvp_contents, read_usvp_contents_cancellable};
use write::to_bytes;

/// The file magic.
pub const MAGIC: [u8; 4] = *b"USVP";
/// The format version this crate writes (2: each primitive record states its SBPL cost
/// multiplier).
pub const VERSION: u16 = 2;
/// The oldest format version this crate reads (1: no cost multiplier in the records; see
/// `docs/usvp-format.md` for how it is inferred).
pub const OLDEST_VERSION: u16 = 1;
/// Section flag bit: a reader that does not know the tag must reject the file.
pub const FLAG_REQUIRED: u16 = 1;
/// Reader limit: swath cells in one file (each becomes 8 bytes in memory).
pub const MAX_SWATH_CELLS: u64 = 1 << 24;
/// Reader limit: sections in one file.
pub const MAX_SECTIONS: u32 = 64;
/// Reader limit: footprint vertices.
pub const MAX_FOOTPRINT_VERTICES: u32 = 4096;
/// Reader limit: curvature knots per primitive.
pub const MAX_KNOTS: u32 = 1024;
/// Pose positions must lie within this many cells of the start (swath cells are `i16`).
pub const MAX_EXTENT_CELLS: f64 = 32767.0;

const HEADER_LEN: usize = 16;
const SECTION_HEADER_LEN: usize = 20;
const TAG_SPEC: [u8; 4] = *b"SPEC";
const TAG_FOOT: [u8; 4] = *b"FOOT";
const TAG_PRIM: [u8; 4] = *b"PRIM";
const TAG_HEUR: [u8; 4] = *b"HEUR";
/// Bytes of one version-1 primitive record before its knots (states, three `f64`, knot
/// count); version 2 adds the `u32` cost multiplier after the cost.
const PRIM_FIXED_LEN_V1: usize = 4 + 12 + 24 + 4;
const POSE_LEN: usize = 48;
const RUN_LEN: usize = 6;

/// Everything a `.usvp` file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct UsvpContents {
    /// The file's format version ([`OLDEST_VERSION`] to [`VERSION`]).
    pub version: u16,
    /// The primitive set (and its free-space table, if the file holds one this crate reads).
    pub set: PrimitiveSet,
    /// The grown convex footprint the swaths were computed with (body frame, CCW).
    pub footprint_m: Vec<[f64; 2]>,
    /// Its reach (largest distance of the outline from the reference point).
    pub reach_m: f64,
    /// The `HEUR` section's bytes, if any. When they hold a free-space table (magic
    /// `USVHTAB\0`, a known version) it is also parsed into `set.free_space`; other bytes
    /// (another table version, a foreign tool's data) are only kept here.
    pub heuristic: Option<Vec<u8>>,
}

/// Writes `set` as `.usvp` (deterministic: the same set gives the same bytes), with its
/// free-space table (`set.free_space`) as the `HEUR` section.
pub fn write_usvp(set: &PrimitiveSet, w: &mut impl Write) -> Result<(), FormatError> {
    write_usvp_with_heuristic(set, None, w)
}

/// Writes `set` with the given `HEUR` section bytes in place of its free-space table
/// (`None`: the set's table, if it has one).
pub fn write_usvp_with_heuristic(
    set: &PrimitiveSet,
    heuristic: Option<&[u8]>,
    w: &mut impl Write,
) -> Result<(), FormatError> {
    let bytes = to_bytes(set, heuristic)?;
    w.write_all(&bytes)?;
    Ok(())
}

/// Writes `set` to a file.
pub fn write_usvp_file(set: &PrimitiveSet, path: &Path) -> Result<(), FormatError> {
    let bytes = to_bytes(set, None).map_err(|e| e.in_file(path))?;
    std::fs::write(path, bytes).map_err(|e| FormatError::io(path, e))
}

/// Reads a `.usvp` file's primitive set.
pub fn read_usvp(bytes: &[u8]) -> Result<PrimitiveSet, FormatError> {
    read_usvp_contents(bytes).map(|c| c.set)
}

/// Reads a `.usvp` file from disk.
pub fn read_usvp_file(path: &Path) -> Result<PrimitiveSet, FormatError> {
    read_usvp_file_cancellable(path, Cancel::NEVER)
}

/// As [`read_usvp_file`], stopping with [`FormatError::Cancelled`] (in the file) once
/// `cancel` is raised: it is polled before and after the checksums and once per primitive.
pub fn read_usvp_file_cancellable(
    path: &Path,
    cancel: Cancel<'_>,
) -> Result<PrimitiveSet, FormatError> {
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(path, e))?;
    read_usvp_contents_cancellable(&bytes, cancel)
        .map(|c| c.set)
        .map_err(|e| e.in_file(path))
}

/// Checks one primitive of a set with `spec`, swept with a footprint of reach `reach_m`, as
/// the writer will (indices, extents, finite values, swath cells near the poses): so that
/// an importer refuses, naming the primitive, what could not be stored as `.usvp`.
pub(crate) fn check_storable(
    spec: &LatticeSpec,
    reach_m: f64,
    p: &Primitive,
) -> Result<(), FormatError> {
    let checker = Checker::new(spec, reach_m)?;
    checker
        .check(p)
        .and_then(|bbox| checker.check_cells(&p.swath, bbox))
        .map_err(|message| invalid(message, None))
}

fn invalid(message: impl Into<String>, primitive: Option<usize>) -> FormatError {
    FormatError::Invalid {
        format: ".usvp",
        primitive,
        message: message.into(),
    }
}
