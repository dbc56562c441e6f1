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
use crate::lattice::LatticeSpec;
use crate::primitive::footprint::Footprint;
use crate::primitive::free_space::{FreeSpaceTable, TableError};
use crate::primitive::{EndState, MotionState, Pose, Primitive, PrimitiveSet};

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
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(path, e))?;
    read_usvp(&bytes).map_err(|e| e.in_file(path))
}

fn invalid(message: impl Into<String>, primitive: Option<usize>) -> FormatError {
    FormatError::Invalid {
        format: ".usvp",
        primitive,
        message: message.into(),
    }
}

fn to_bytes(set: &PrimitiveSet, heuristic: Option<&[u8]>) -> Result<Vec<u8>, FormatError> {
    set.spec.validate().map_err(|source| FormatError::Spec {
        format: ".usvp",
        source,
    })?;
    let footprint = Footprint::new(&set.spec.footprint)?;
    let checker = Checker::new(&set.spec, footprint.reach_m())?;
    for (k, p) in set.primitives.iter().enumerate() {
        checker
            .check(p)
            .and_then(|bbox| checker.check_cells(&p.swath, bbox))
            .map_err(|message| invalid(message, Some(k)))?;
    }
    let spec = set.spec.to_toml_string().into_bytes();

    let mut foot = Vec::with_capacity(12 + 16 * footprint.vertices().len());
    put_u32(&mut foot, footprint.vertices().len() as u32);
    for v in footprint.vertices() {
        put_f64(&mut foot, v[0]);
        put_f64(&mut foot, v[1]);
    }
    put_f64(&mut foot, footprint.reach_m());

    let count = u32::try_from(set.primitives.len())
        .map_err(|_| invalid("more than 2^32 − 1 primitives", None))?;
    let mut prim = Vec::new();
    put_u32(&mut prim, count);
    for p in &set.primitives {
        put_u16(&mut prim, p.start.heading);
        prim.push(p.start.curvature);
        prim.push(p.start.speed);
        put_i32(&mut prim, p.end.dx_cells);
        put_i32(&mut prim, p.end.dy_cells);
        put_u16(&mut prim, p.end.heading);
        prim.push(p.end.curvature);
        prim.push(p.end.speed);
        put_f64(&mut prim, p.length_m);
        put_f64(&mut prim, p.duration_s);
        put_f64(&mut prim, p.cost);
        put_u32(&mut prim, p.cost_multiplier);
        put_u32(&mut prim, p.curvature_knots_1_m.len() as u32);
        for &k in &p.curvature_knots_1_m {
            put_f64(&mut prim, k);
        }
        put_u32(&mut prim, p.poses.len() as u32);
        for q in &p.poses {
            for v in q.to_array() {
                put_f64(&mut prim, v);
            }
        }
        let runs = runs_of(&p.swath);
        put_u32(&mut prim, runs.len() as u32);
        for (i, j0, n) in runs {
            prim.extend_from_slice(&i.to_le_bytes());
            prim.extend_from_slice(&j0.to_le_bytes());
            prim.extend_from_slice(&n.to_le_bytes());
        }
    }

    let mut sections: Vec<([u8; 4], u16, &[u8])> = vec![
        (TAG_SPEC, FLAG_REQUIRED, &spec),
        (TAG_FOOT, FLAG_REQUIRED, &foot),
        (TAG_PRIM, FLAG_REQUIRED, &prim),
    ];
    let table = match (heuristic, &set.free_space) {
        (None, Some(t)) => Some(t.to_bytes()),
        _ => None,
    };
    if let Some(h) = heuristic.or(table.as_deref()) {
        sections.push((TAG_HEUR, 0, h));
    }
    let total: usize = HEADER_LEN
        + sections
            .iter()
            .map(|s| SECTION_HEADER_LEN + s.2.len())
            .sum::<usize>();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC);
    put_u16(&mut out, VERSION);
    put_u16(&mut out, 0);
    put_u32(&mut out, sections.len() as u32);
    let crc = crc32fast::hash(&out[..12]);
    put_u32(&mut out, crc);
    for (tag, flags, payload) in sections {
        out.extend_from_slice(&tag);
        put_u16(&mut out, flags);
        put_u16(&mut out, 0);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        put_u32(&mut out, crc32fast::hash(payload));
        out.extend_from_slice(payload);
    }
    Ok(out)
}

/// The SBPL cost multiplier of a version-1 record, which did not store it: the integer `m`
/// if the primitive is an import (no curvature knots) whose cost is exactly `m × duration`
/// (what the SBPL importer computed), else 1. So an SBPL set saved as v1 keeps its
/// multipliers, and a generated primitive (it has knots, or is a turn on the spot costing
/// its duration) gets 1 rather than a multiplier invented from a weighted cost.
fn v1_cost_multiplier(p: &Primitive) -> u32 {
    if !p.curvature_knots_1_m.is_empty() || p.duration_s <= 0.0 {
        return 1;
    }
    let m = (p.cost / p.duration_s).round();
    if (1.0..=f64::from(u32::MAX)).contains(&m) && m * p.duration_s == p.cost {
        m as u32
    } else {
        1
    }
}

/// Runs of consecutive `j` at one `i`: `(i, j_start, count)`. The swath must be sorted,
/// deduplicated and within `i16` (checked before).
fn runs_of(swath: &[[i32; 2]]) -> Vec<(i16, i16, u16)> {
    let mut runs: Vec<(i16, i16, u16)> = Vec::new();
    for &[i, j] in swath {
        if let Some(last) = runs.last_mut()
            && i32::from(last.0) == i
            && i32::from(last.1) + i32::from(last.2) == j
            && last.2 < u16::MAX
        {
            last.2 += 1;
            continue;
        }
        runs.push((i as i16, j as i16, 1));
    }
    runs
}

/// An `f64` from exactly 8 little-endian bytes (callers slice exactly 8).
fn le_f64(b: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(b);
    f64::from_le_bytes(a)
}

fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_i32(out: &mut Vec<u8>, v: i32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// Validation shared by the writer and the reader (so that whatever is written reads back).
struct Checker<'a> {
    spec: &'a LatticeSpec,
    headings: usize,
    reach: f64,
}

impl<'a> Checker<'a> {
    fn new(spec: &'a LatticeSpec, reach: f64) -> Result<Self, FormatError> {
        let headings = spec
            .heading_set()
            .map_err(|source| FormatError::Spec {
                format: ".usvp",
                source,
            })?
            .len();
        Ok(Self {
            spec,
            headings,
            reach,
        })
    }

    fn check_state(
        &self,
        what: &str,
        heading: u16,
        curvature: u8,
        speed: u8,
    ) -> Result<(), String> {
        if usize::from(heading) >= self.headings {
            return Err(format!(
                "{what} heading index {heading} outside the {} headings",
                self.headings
            ));
        }
        let Some(level) = self.spec.speeds.get(usize::from(speed)) else {
            return Err(format!(
                "{what} speed index {speed} outside the {} speed levels",
                self.spec.speeds.len()
            ));
        };
        if usize::from(curvature) >= level.curvatures_1_m.len() {
            return Err(format!(
                "{what} curvature index {curvature} outside the {} levels of speed {speed}",
                level.curvatures_1_m.len()
            ));
        }
        Ok(())
    }

    /// Everything but the swath; returns where the swath cells may lie.
    fn check(&self, p: &Primitive) -> Result<Bbox, String> {
        let s = p.start;
        let e = p.end;
        self.check_state("start", s.heading, s.curvature, s.speed)?;
        self.check_state("end", e.heading, e.curvature, e.speed)?;
        let r = self.spec.swath_cell_size_m();
        let limit = MAX_EXTENT_CELLS * r;
        if f64::from(e.dx_cells).abs() > MAX_EXTENT_CELLS
            || f64::from(e.dy_cells).abs() > MAX_EXTENT_CELLS
        {
            return Err(format!(
                "end cell ({}, {}) beyond ±{MAX_EXTENT_CELLS} cells",
                e.dx_cells, e.dy_cells
            ));
        }
        for (name, v) in [
            ("length_m", p.length_m),
            ("duration_s", p.duration_s),
            ("cost", p.cost),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and ≥ 0"));
            }
        }
        if p.cost_multiplier == 0 {
            return Err("cost multiplier 0 (it is ≥ 1; 1 for no weighting)".into());
        }
        if p.curvature_knots_1_m.len() > MAX_KNOTS as usize {
            return Err(format!(
                "{} curvature knots (limit {MAX_KNOTS})",
                p.curvature_knots_1_m.len()
            ));
        }
        if let Some(k) = p.curvature_knots_1_m.iter().find(|k| !k.is_finite()) {
            return Err(format!("curvature knot {k} is not finite"));
        }
        if p.poses.len() < 2 {
            return Err(format!(
                "{} poses (at least 2: start and end)",
                p.poses.len()
            ));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (k, q) in p.poses.iter().enumerate() {
            let v = [
                q.x_m,
                q.y_m,
                q.heading_rad,
                q.curvature_1_m,
                q.speed_m_s,
                q.t_s,
            ];
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("pose {k} is not finite: {q:?}"));
            }
            if q.x_m.abs() > limit || q.y_m.abs() > limit {
                return Err(format!("pose {k} lies beyond ±{MAX_EXTENT_CELLS} cells"));
            }
            lo = [lo[0].min(q.x_m), lo[1].min(q.y_m)];
            hi = [hi[0].max(q.x_m), hi[1].max(q.y_m)];
        }
        // Generous: the swath's dilation for coarse poses can exceed a cell or two.
        Ok(Bbox {
            lo,
            hi,
            pad: 2.0 * self.reach + 2.0 * self.spec.resolution_m + 2.0 * r,
            r,
        })
    }

    /// The swath's cells: sorted, unique, in `i16`, near the poses.
    fn check_cells(&self, swath: &[[i32; 2]], b: Bbox) -> Result<(), String> {
        for w in swath.windows(2) {
            if w[0] >= w[1] {
                return Err(format!("swath not sorted and unique at cell {:?}", w[1]));
            }
        }
        for c in swath {
            if i16::try_from(c[0]).is_err() || i16::try_from(c[1]).is_err() || !b.holds(c[0], c[1])
            {
                return Err(format!(
                    "swath cell {c:?} is farther than the footprint reach from every pose"
                ));
            }
        }
        Ok(())
    }
}

/// The region where a primitive's swath cells may lie.
#[derive(Clone, Copy)]
struct Bbox {
    lo: [f64; 2],
    hi: [f64; 2],
    pad: f64,
    r: f64,
}

impl Bbox {
    fn holds(&self, i: i32, j: i32) -> bool {
        let (x, y) = (f64::from(i) * self.r, f64::from(j) * self.r);
        x >= self.lo[0] - self.pad
            && x <= self.hi[0] + self.pad
            && y >= self.lo[1] - self.pad
            && y <= self.hi[1] + self.pad
    }
}

/// A bounds-checked little-endian reader over one section (or the header).
struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
    /// File offset of `buf[0]`.
    base: usize,
    section: String,
    primitive: Option<usize>,
}

impl<'a> Cursor<'a> {
    fn new(buf: &'a [u8], base: usize, section: &str) -> Self {
        Self {
            buf,
            pos: 0,
            base,
            section: section.to_string(),
            primitive: None,
        }
    }

    fn err(&self, message: impl Into<String>) -> FormatError {
        FormatError::Usvp {
            section: self.section.clone(),
            offset: (self.base + self.pos) as u64,
            primitive: self.primitive,
            message: message.into(),
        }
    }

    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], FormatError> {
        if n > self.remaining() {
            return Err(self.err(format!(
                "truncated: {what} needs {n} bytes, {} remain",
                self.remaining()
            )));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], FormatError> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    fn u8(&mut self, what: &str) -> Result<u8, FormatError> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u16(&mut self, what: &str) -> Result<u16, FormatError> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }
    fn u32(&mut self, what: &str) -> Result<u32, FormatError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn i32(&mut self, what: &str) -> Result<i32, FormatError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }
    fn u64(&mut self, what: &str) -> Result<u64, FormatError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    fn f64(&mut self, what: &str) -> Result<f64, FormatError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    /// A count of items of `item_len` bytes each, checked against the remaining bytes.
    fn count(&mut self, item_len: usize, what: &str) -> Result<usize, FormatError> {
        let n = self.u32(what)? as usize;
        if n.saturating_mul(item_len) > self.remaining() {
            return Err(self.err(format!(
                "{what} {n} × {item_len} bytes exceeds the {} bytes that remain",
                self.remaining()
            )));
        }
        Ok(n)
    }

    fn finish(&self) -> Result<(), FormatError> {
        if self.remaining() != 0 {
            return Err(self.err(format!("{} unexpected trailing bytes", self.remaining())));
        }
        Ok(())
    }
}

/// Reads everything a `.usvp` file holds.
pub fn read_usvp_contents(bytes: &[u8]) -> Result<UsvpContents, FormatError> {
    let mut head = Cursor::new(bytes, 0, "header");
    let magic: [u8; 4] = head.array("magic")?;
    if magic != MAGIC {
        return Err(head.err(format!("magic {magic:?} is not \"USVP\"")));
    }
    let version = head.u16("version")?;
    if !(OLDEST_VERSION..=VERSION).contains(&version) {
        return Err(head.err(format!(
            "format version {version} (this reader knows versions {OLDEST_VERSION} to {VERSION})"
        )));
    }
    if head.u16("reserved")? != 0 {
        return Err(head.err("reserved header field is not 0"));
    }
    let nsections = head.u32("section count")?;
    let crc = head.u32("header checksum")?;
    if crc != crc32fast::hash(&bytes[..12]) {
        return Err(head.err("header checksum mismatch"));
    }
    if nsections > MAX_SECTIONS {
        return Err(head.err(format!("{nsections} sections (limit {MAX_SECTIONS})")));
    }

    let (mut spec, mut foot, mut prim, mut heur) = (None, None, None, None);
    for k in 0..nsections {
        head.section = format!("section {k} header");
        let tag: [u8; 4] = head.array("tag")?;
        let flags = head.u16("flags")?;
        let reserved = head.u16("reserved")?;
        let len = head.u64("length")?;
        let crc = head.u32("checksum")?;
        let name = String::from_utf8_lossy(&tag).into_owned();
        if flags & !FLAG_REQUIRED != 0 || reserved != 0 {
            return Err(head.err(format!(
                "section {name}: unknown flags {flags:#x} / {reserved:#x}"
            )));
        }
        if len > head.remaining() as u64 {
            return Err(head.err(format!(
                "section {name} length {len} exceeds the {} bytes that remain",
                head.remaining()
            )));
        }
        let base = head.base + head.pos;
        let payload = head.take(len as usize, "section payload")?;
        if crc32fast::hash(payload) != crc {
            return Err(FormatError::Usvp {
                section: name,
                offset: base as u64,
                primitive: None,
                message: "checksum mismatch".into(),
            });
        }
        let slot = match &tag {
            t if *t == TAG_SPEC => &mut spec,
            t if *t == TAG_FOOT => &mut foot,
            t if *t == TAG_PRIM => &mut prim,
            t if *t == TAG_HEUR => &mut heur,
            _ if flags & FLAG_REQUIRED != 0 => {
                return Err(head.err(format!("unknown required section {name:?}")));
            }
            _ => continue,
        };
        if slot.is_some() {
            return Err(head.err(format!("section {name} appears twice")));
        }
        *slot = Some((payload, base));
    }
    head.section = "header".into();
    head.finish()?;

    let missing = |name: &str| FormatError::Usvp {
        section: name.into(),
        offset: bytes.len() as u64,
        primitive: None,
        message: "required section missing".into(),
    };
    let (spec_bytes, spec_base) = spec.ok_or_else(|| missing("SPEC"))?;
    let text = std::str::from_utf8(spec_bytes).map_err(|e| FormatError::Usvp {
        section: "SPEC".into(),
        offset: (spec_base + e.valid_up_to()) as u64,
        primitive: None,
        message: "spec is not UTF-8".into(),
    })?;
    let spec = LatticeSpec::from_toml_str(text).map_err(|source| FormatError::Spec {
        format: ".usvp SPEC",
        source,
    })?;

    let (foot_bytes, foot_base) = foot.ok_or_else(|| missing("FOOT"))?;
    let mut c = Cursor::new(foot_bytes, foot_base, "FOOT");
    let n = c.count(16, "vertex count")?;
    if !(3..=MAX_FOOTPRINT_VERTICES as usize).contains(&n) {
        return Err(c.err(format!(
            "{n} footprint vertices (3 to {MAX_FOOTPRINT_VERTICES})"
        )));
    }
    let mut footprint_m = Vec::with_capacity(n);
    for _ in 0..n {
        let v = [c.f64("vertex x")?, c.f64("vertex y")?];
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(c.err(format!("footprint vertex {v:?} is not finite")));
        }
        footprint_m.push(v);
    }
    let reach_m = c.f64("reach")?;
    let max_norm = footprint_m
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    if !(reach_m.is_finite() && reach_m >= max_norm * (1.0 - 1e-12)) {
        return Err(c.err(format!(
            "reach {reach_m} m is not finite or less than the farthest vertex ({max_norm} m)"
        )));
    }
    c.finish()?;

    let (prim_bytes, prim_base) = prim.ok_or_else(|| missing("PRIM"))?;
    let checker = Checker::new(&spec, reach_m)?;
    let mut c = Cursor::new(prim_bytes, prim_base, "PRIM");
    let has_multiplier = version >= 2;
    let fixed_len = PRIM_FIXED_LEN_V1 + if has_multiplier { 4 } else { 0 };
    let count = c.count(fixed_len + 8, "primitive count")?;
    let mut primitives = Vec::with_capacity(count);
    let mut cells_total: u64 = 0;
    for k in 0..count {
        c.primitive = Some(k);
        let start = MotionState {
            heading: c.u16("start heading")?,
            curvature: c.u8("start curvature")?,
            speed: c.u8("start speed")?,
        };
        let end = EndState {
            dx_cells: c.i32("end dx")?,
            dy_cells: c.i32("end dy")?,
            heading: c.u16("end heading")?,
            curvature: c.u8("end curvature")?,
            speed: c.u8("end speed")?,
        };
        let length_m = c.f64("length")?;
        let duration_s = c.f64("duration")?;
        let cost = c.f64("cost")?;
        let cost_multiplier = if has_multiplier {
            c.u32("cost multiplier")?
        } else {
            1
        };
        let nk = c.count(8, "knot count")?;
        if nk > MAX_KNOTS as usize {
            return Err(c.err(format!("{nk} curvature knots (limit {MAX_KNOTS})")));
        }
        let knots: Vec<f64> = c
            .take(nk * 8, "knots")?
            .chunks_exact(8)
            .map(le_f64)
            .collect();
        let np = c.count(POSE_LEN, "pose count")?;
        let poses: Vec<Pose> = c
            .take(np * POSE_LEN, "poses")?
            .chunks_exact(POSE_LEN)
            .map(|b| Pose {
                x_m: le_f64(&b[0..8]),
                y_m: le_f64(&b[8..16]),
                heading_rad: le_f64(&b[16..24]),
                curvature_1_m: le_f64(&b[24..32]),
                speed_m_s: le_f64(&b[32..40]),
                t_s: le_f64(&b[40..48]),
            })
            .collect();
        let mut p = Primitive {
            start,
            end,
            curvature_knots_1_m: knots,
            length_m,
            duration_s,
            cost,
            cost_multiplier,
            poses,
            swath: Vec::new(),
        };
        let bbox = checker.check(&p).map_err(|m| c.err(m))?;
        if !has_multiplier {
            p.cost_multiplier = v1_cost_multiplier(&p);
        }
        let nr = c.count(RUN_LEN, "swath run count")?;
        let runs = c.take(nr * RUN_LEN, "swath runs")?;
        // Validate at run level (sorted, disjoint, in range, near the poses), then expand.
        let mut cells: u64 = 0;
        let mut prev: Option<(i32, i32)> = None;
        for run in runs.chunks_exact(RUN_LEN) {
            let i = i32::from(i16::from_le_bytes([run[0], run[1]]));
            let j0 = i32::from(i16::from_le_bytes([run[2], run[3]]));
            let n = i32::from(u16::from_le_bytes([run[4], run[5]]));
            let j1 = j0 + n - 1;
            if n == 0 {
                return Err(c.err("empty swath run"));
            }
            if j1 > i32::from(i16::MAX) {
                return Err(c.err(format!("swath run ({i}, {j0}) × {n} leaves the i16 range")));
            }
            if prev.is_some_and(|(pi, pj)| i < pi || (i == pi && j0 <= pj)) {
                return Err(c.err(format!(
                    "swath run ({i}, {j0}) not sorted after the previous"
                )));
            }
            if !bbox.holds(i, j0) || !bbox.holds(i, j1) {
                return Err(c.err(format!(
                    "swath run ({i}, {j0}) × {n} is farther than the footprint reach from every pose"
                )));
            }
            prev = Some((i, j1));
            cells += n as u64;
        }
        cells_total += cells;
        if cells_total > MAX_SWATH_CELLS {
            return Err(c.err(format!(
                "more than {MAX_SWATH_CELLS} swath cells in the file"
            )));
        }
        p.swath.reserve_exact(cells as usize);
        for run in runs.chunks_exact(RUN_LEN) {
            let i = i32::from(i16::from_le_bytes([run[0], run[1]]));
            let j0 = i32::from(i16::from_le_bytes([run[2], run[3]]));
            let n = i32::from(u16::from_le_bytes([run[4], run[5]]));
            p.swath.extend((j0..j0 + n).map(|j| [i, j]));
        }
        primitives.push(p);
    }
    c.primitive = None;
    c.finish()?;

    let mut free_space = None;
    if let Some((b, base)) = heur
        && b.starts_with(b"USVHTAB\0")
    {
        match FreeSpaceTable::parse(b) {
            Ok(t) => free_space = Some(Arc::new(t)),
            // A table version this reader does not know: kept as bytes only.
            Err(TableError::Version(_)) => {}
            Err(e) => {
                return Err(FormatError::Usvp {
                    section: "HEUR".into(),
                    offset: base as u64,
                    primitive: None,
                    message: e.to_string(),
                });
            }
        }
    }
    let heuristic = heur.map(|(b, _)| b.to_vec());
    Ok(UsvpContents {
        version,
        set: PrimitiveSet {
            spec,
            primitives,
            free_space,
        },
        footprint_m,
        reach_m,
        heuristic,
    })
}
