//! The `.usvp` reader: every count checked against the bytes that remain before allocating,
//! every checksum, every float; never a panic.

use super::*;
use crate::cancel::Cancel;

/// The SBPL cost multiplier of a version-1 record, which did not store it: the integer `m`
/// if the primitive is an import (no curvature knots) whose cost is exactly `m × duration`
/// (what the SBPL importer computed), else 1. So an SBPL set saved as v1 keeps its
/// multipliers, and a generated primitive (it has knots, or is a turn on the spot costing
/// its duration) gets 1 rather than a multiplier invented from a weighted cost.
pub(super) fn v1_cost_multiplier(p: &Primitive) -> u32 {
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

/// An `f64` from exactly 8 little-endian bytes (callers slice exactly 8).
pub(super) fn le_f64(b: &[u8]) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(b);
    f64::from_le_bytes(a)
}

/// A bounds-checked little-endian reader over one section (or the header).
pub(super) struct Cursor<'a> {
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
    read_usvp_contents_cancellable(bytes, Cancel::NEVER)
}

/// As [`read_usvp_contents`], stopping with [`FormatError::Cancelled`] once `cancel` is
/// raised (polled per section, per primitive and per MiB of the free-space table).
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_lattice::cancel::Cancel;
/// use usv_lattice::format::read_usvp_contents_cancellable;
/// let raised = AtomicBool::new(true);
/// let e = read_usvp_contents_cancellable(b"USVP", Cancel::new(Some(&raised))).unwrap_err();
/// assert!(e.is_cancelled());
/// ```
pub fn read_usvp_contents_cancellable(
    bytes: &[u8],
    cancel: Cancel<'_>,
) -> Result<UsvpContents, FormatError> {
    let poll = || cancel.check().map_err(|_| FormatError::Cancelled);
    poll()?;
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
        poll()?;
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
    let spec = LatticeSpec::from_stored_toml_str(text).map_err(|source| FormatError::Spec {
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
        poll()?;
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

    poll()?;
    let mut free_space = None;
    if let Some((b, base)) = heur
        && b.starts_with(b"USVHTAB\0")
    {
        match FreeSpaceTable::parse_cancellable(b, cancel) {
            Ok(t) => free_space = Some(Arc::new(t)),
            Err(TableError::Cancelled) => return Err(FormatError::Cancelled),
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
            sbpl_collision: None,
        },
        footprint_m,
        reach_m,
        heuristic,
    })
}
