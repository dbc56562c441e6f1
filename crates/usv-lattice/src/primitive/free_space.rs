//! The free-space heuristic table of a primitive set, as data: what it holds, the lookup the
//! search makes in its inner loop, and its byte codec (the `.usvp` `HEUR` section).
//!
//! Computing a table (a backward Dijkstra over the lattice without obstacles) and checking
//! that a table belongs to a lattice are the search's business: see
//! [`crate::search::LatticeGraph`] and `FreeSpaceTable::{compute, check, from_bytes}`, which
//! `crate::search` adds to this type. The type lives here, below the search, because a
//! [`super::PrimitiveSet`] carries its table and the file formats read and write it.

use thiserror::Error;

use super::symmetry::GridSymmetry;
use crate::cancel::Cancel;

/// A free-space table could not be read, or does not belong to a lattice.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    /// The bytes do not start with the table's magic `USVHTAB\0`.
    #[error("not a free-space heuristic table (bad magic)")]
    BadMagic,
    /// The table's layout version is not the one this build reads.
    #[error("unsupported table version {0}")]
    Version(u32),
    /// The bytes are fewer (or more) than the header says the table holds.
    #[error("table truncated: {expected} bytes expected, {got} present")]
    Truncated {
        /// Bytes the header calls for.
        expected: usize,
        /// Bytes present.
        got: usize,
    },
    /// The trailing FNV-1a checksum does not match the bytes.
    #[error("table checksum mismatch")]
    Checksum,
    /// The table was computed for another lattice (or cost model).
    #[error(
        "table was computed for another lattice or cost model (fingerprint {table:#x}, lattice {lattice:#x})"
    )]
    FingerprintMismatch {
        /// The fingerprint the table was computed for.
        table: u64,
        /// The fingerprint of the lattice it was checked against.
        lattice: u64,
    },
    /// A header field or the symmetry data is inconsistent (the field is named).
    #[error("table field `{0}` is out of range")]
    Invalid(&'static str),
    /// Reading was cancelled from another thread ([`FreeSpaceTable::parse_cancellable`]).
    #[error("reading the table cancelled")]
    Cancelled,
}

const MAGIC: &[u8; 8] = b"USVHTAB\0";
const VERSION: u32 = 2;
/// Bytes before the symmetry permutations (see [`FreeSpaceTable::to_bytes`]).
const HEADER: usize = 48;
/// Largest window radius (lattice cells) a table may have.
pub(crate) const MAX_RADIUS: u32 = 1 << 12;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

fn fnv(bytes: &[u8]) -> u64 {
    fnv_more(FNV_OFFSET, bytes)
}

/// FNV-1a continued over `bytes` from the hash `h` of what came before.
fn fnv_more(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Bytes of a table checksummed or decoded per poll of the cancel flag (about a
/// millisecond).
const POLL_BYTES: usize = 1 << 20;

/// The grid symmetries by index (the order of [`GridSymmetry::all`]; 0 is the identity).
pub(crate) const SYMMETRIES: [GridSymmetry; 8] = {
    let mut out = [GridSymmetry::IDENTITY; 8];
    let mut i = 0;
    while i < 8 {
        out[i] = GridSymmetry {
            mirror: i >= 4,
            quarter_turns: (i % 4) as u8,
        };
        i += 1;
    }
    out
};

/// The free-space lattice cost-to-go: for every goal local state `g`, start local state `l`
/// and offset `(dx, dy)` (start cell − goal cell) of at most `radius` lattice cells in x and
/// in y, a lower bound on the cost of the cheapest obstacle-free lattice path (exact where
/// it is below the cap).
///
/// Computed by a backward Dijkstra from each goal state over the lattice without obstacles,
/// inside a window of radius `2·radius` lattice cells; paths that leave that window cost at
/// least `rate · m · (3·radius + 2)` (each edge costs at least `rate` per map cell of
/// displacement, `m` map cells per lattice cell), so each value is `min(window cost, that
/// cap)`, rounded down to a multiple of `cap / 65535` and stored in 16 bits: admissible
/// (for the shipped sets the step is about a millisecond of a cost in seconds).
///
/// **Symmetry reduction.** Only lattice points are stored (offsets are multiples of `m`),
/// and only one goal state per orbit of the grid symmetries under which the lattice is
/// invariant: a query `(dx, dy, from, goal)` is mapped through the symmetry that takes
/// `goal` to its orbit's stored representative (the smallest local index of the orbit).
/// Edges whose mirror or rotated images cost a few ulps more or less (an optimiser's
/// rounding; at most 1e-9 relative) still count as symmetric: the Dijkstra then prices each
/// edge at the least cost of its orbit, a lower bound, so the table stays admissible and
/// exactly invariant. With 16 non-uniform
/// headings the D4 group leaves 3 heading orbits of 16, with 8 uniform headings 2 of 8.
#[derive(Clone, PartialEq)]
pub struct FreeSpaceTable {
    // The fields are the crate's so that the search can fill them (it computes tables) and
    // check them against a lattice; outside the crate a table is built by `compute` or read.
    /// Window radius in lattice cells.
    pub(crate) radius: i32,
    /// Map cells per lattice cell.
    pub(crate) cells: i32,
    /// Number of local (heading, curvature, speed) states of the lattice.
    pub(crate) n_local: usize,
    /// The lattice's fingerprint (local states, edges and their costs).
    pub(crate) fingerprint: u64,
    /// Bit `s`: symmetry `s` of [`SYMMETRIES`] is used (bit 0, the identity, always).
    pub(crate) mask: u8,
    /// `perms[s · n_local + l]`: the image of local `l` under symmetry `s` (identity for an
    /// unused `s`).
    pub(crate) perms: Vec<u16>,
    /// Per goal local: its stored representative's slot, and the symmetry taking it there.
    pub(crate) goal_slot: Vec<u16>,
    pub(crate) goal_sym: Vec<u8>,
    /// Number of stored goal states.
    pub(crate) slots: usize,
    /// `values[((slot · n_local + from) · side + dy + radius) · side + dx + radius]`, in
    /// units of `scale`.
    pub(crate) values: Vec<u16>,
    /// Cost of one unit of `values`.
    pub(crate) scale: f64,
}

impl std::fmt::Debug for FreeSpaceTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FreeSpaceTable")
            .field("radius", &self.radius)
            .field("cells_per_lattice_cell", &self.cells)
            .field("local_states", &self.n_local)
            .field("stored_goal_states", &self.slots)
            .field("symmetries", &self.mask.count_ones())
            .field("fingerprint", &format_args!("{:#x}", self.fingerprint))
            .field("size_bytes", &self.size_bytes())
            .finish()
    }
}

impl FreeSpaceTable {
    /// Window radius in lattice cells.
    pub fn radius(&self) -> i32 {
        self.radius
    }

    /// Map cells per lattice cell of the lattice it was computed for.
    pub fn cells_per_lattice_cell(&self) -> i32 {
        self.cells
    }

    /// The fingerprint of the lattice (and cost model) it was computed for.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// Number of local (heading, curvature, speed) states of its lattice.
    pub fn local_count(&self) -> usize {
        self.n_local
    }

    /// Number of goal states stored (one per symmetry orbit).
    pub fn stored_goal_states(&self) -> usize {
        self.slots
    }

    /// Number of grid symmetries used for the reduction (1 to 8, the identity included).
    pub fn symmetry_count(&self) -> u32 {
        self.mask.count_ones()
    }

    /// Lower bound on the free-space cost from local state `from` at offset `(dx, dy)` (start
    /// cell − goal cell, in map cells) to local state `goal`; `None` outside the window (or
    /// off the lattice points, or for an unknown local state).
    #[inline]
    pub fn lookup(&self, dx: i32, dy: i32, from: u16, goal: u16) -> Option<f64> {
        let (dx, dy) = if self.cells == 1 {
            (dx, dy)
        } else if dx % self.cells == 0 && dy % self.cells == 0 {
            (dx / self.cells, dy / self.cells)
        } else {
            return None;
        };
        let r = self.radius;
        if dx.abs() > r || dy.abs() > r {
            return None;
        }
        let g = usize::from(goal);
        let s = usize::from(*self.goal_sym.get(g)?);
        let slot = usize::from(self.goal_slot[g]);
        let from = usize::from(*self.perms.get(s * self.n_local + usize::from(from))?);
        let [dx, dy] = SYMMETRIES[s].apply_cell([dx, dy]);
        let side = (2 * r + 1) as usize;
        let i =
            ((slot * self.n_local + from) * side + (dy + r) as usize) * side + (dx + r) as usize;
        self.values.get(i).map(|&v| f64::from(v) * self.scale)
    }

    /// Bytes per entry (2) × entries: the memory the table's values hold.
    pub fn size_bytes(&self) -> usize {
        self.values.len() * 2
    }

    /// Serialises (little-endian): magic `USVHTAB\0`; u32 version (2), u32 radius (lattice
    /// cells), u32 map cells per lattice cell, u32 local-state count `n`, u32 stored goal
    /// states `k`, u64 lattice fingerprint, f64 scale (cost of one value unit), u8 symmetry
    /// mask (bit `s`: symmetry `s` used; bit 0, the identity, always set), 3 bytes 0; for each
    /// used symmetry in bit order, `n` u16 (the image of each local state); for each local
    /// state, u16 slot and u8 symmetry (taking it to its slot's stored state), u8 0; the
    /// `k · n · (2·radius + 1)²` u16 values (slot-major, then start local, row dy, column dx);
    /// a u64 FNV-1a checksum of all the bytes before it. The layout is specified in
    /// `docs/usvp-format.md` (`HEUR`).
    pub fn to_bytes(&self) -> Vec<u8> {
        let used = self.mask.count_ones() as usize;
        let mut b = Vec::with_capacity(
            HEADER + used * self.n_local * 2 + self.n_local * 4 + self.size_bytes() + 8,
        );
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&(self.radius as u32).to_le_bytes());
        b.extend_from_slice(&(self.cells as u32).to_le_bytes());
        b.extend_from_slice(&(self.n_local as u32).to_le_bytes());
        b.extend_from_slice(&(self.slots as u32).to_le_bytes());
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        b.extend_from_slice(&self.scale.to_le_bytes());
        b.extend_from_slice(&[self.mask, 0, 0, 0]);
        for s in 0..8 {
            if self.mask & (1 << s) != 0 {
                for p in &self.perms[s * self.n_local..(s + 1) * self.n_local] {
                    b.extend_from_slice(&p.to_le_bytes());
                }
            }
        }
        for (slot, sym) in self.goal_slot.iter().zip(&self.goal_sym) {
            b.extend_from_slice(&slot.to_le_bytes());
            b.extend_from_slice(&[*sym, 0]);
        }
        for v in &self.values {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let sum = fnv(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a table written by [`Self::to_bytes`], checking its layout, its checksum and
    /// the consistency of its symmetry data, but not which lattice it belongs to (use
    /// [`Self::check`] before planning with it).
    pub fn parse(bytes: &[u8]) -> Result<Self, TableError> {
        Self::parse_cancellable(bytes, Cancel::NEVER)
    }

    /// As [`Self::parse`], stopping with [`TableError::Cancelled`] once `cancel` is raised
    /// (polled once per MiB checksummed and per MiB of values decoded).
    ///
    /// ```
    /// use std::sync::atomic::AtomicBool;
    /// use usv_lattice::cancel::Cancel;
    /// use usv_lattice::search::{FreeSpaceTable, TableError};
    /// let raised = AtomicBool::new(true);
    /// let e = FreeSpaceTable::parse_cancellable(b"USVHTAB\0", Cancel::new(Some(&raised)));
    /// assert_eq!(e.unwrap_err(), TableError::Cancelled);
    /// ```
    pub fn parse_cancellable(bytes: &[u8], cancel: Cancel<'_>) -> Result<Self, TableError> {
        let poll = || cancel.check().map_err(|_| TableError::Cancelled);
        poll()?;
        if bytes.len() < 12 {
            return Err(TableError::Truncated {
                expected: HEADER + 8,
                got: bytes.len(),
            });
        }
        if &bytes[..8] != MAGIC {
            return Err(TableError::BadMagic);
        }
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
        let version = u32_at(8);
        if version != VERSION {
            return Err(TableError::Version(version));
        }
        if bytes.len() < HEADER + 8 {
            return Err(TableError::Truncated {
                expected: HEADER + 8,
                got: bytes.len(),
            });
        }
        let radius = u32_at(12);
        let cells = u32_at(16);
        let n_local = u32_at(20) as usize;
        let slots = u32_at(24) as usize;
        let fingerprint = u64::from_le_bytes(bytes[28..36].try_into().expect("8 bytes"));
        let scale = f64::from_le_bytes(bytes[36..44].try_into().expect("8 bytes"));
        let mask = bytes[44];
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(TableError::Invalid("scale"));
        }
        if radius > MAX_RADIUS {
            return Err(TableError::Invalid("radius"));
        }
        if cells == 0 || cells > 1 << 12 {
            return Err(TableError::Invalid("cells per lattice cell"));
        }
        if n_local > usize::from(u16::MAX) {
            return Err(TableError::Invalid("local state count"));
        }
        if slots > n_local || (n_local > 0 && slots == 0) {
            return Err(TableError::Invalid("stored goal states"));
        }
        if mask & 1 == 0 || bytes[45..48] != [0, 0, 0] {
            return Err(TableError::Invalid("symmetry mask"));
        }
        let side = 2 * radius as usize + 1;
        let used = mask.count_ones() as usize;
        let count = slots
            .checked_mul(n_local)
            .and_then(|v| v.checked_mul(side * side))
            .ok_or(TableError::Invalid("size"))?;
        let expected = count
            .checked_mul(2)
            .and_then(|v| v.checked_add(HEADER + 8 + used * n_local * 2 + n_local * 4))
            .ok_or(TableError::Invalid("size"))?;
        if bytes.len() != expected {
            return Err(TableError::Truncated {
                expected,
                got: bytes.len(),
            });
        }
        let body = &bytes[..expected - 8];
        let sum = u64::from_le_bytes(bytes[expected - 8..].try_into().expect("8 bytes"));
        let mut h = FNV_OFFSET;
        for chunk in body.chunks(POLL_BYTES) {
            poll()?;
            h = fnv_more(h, chunk);
        }
        if h != sum {
            return Err(TableError::Checksum);
        }
        let mut at = HEADER;
        let mut perms = Vec::with_capacity(8 * n_local);
        for s in 0..8 {
            if mask & (1 << s) == 0 {
                perms.extend(0..n_local as u16);
                continue;
            }
            let mut seen = vec![false; n_local];
            for c in body[at..at + 2 * n_local].chunks_exact(2) {
                let p = u16::from_le_bytes([c[0], c[1]]);
                if usize::from(p) >= n_local || std::mem::replace(&mut seen[usize::from(p)], true) {
                    return Err(TableError::Invalid("symmetry permutation"));
                }
                perms.push(p);
            }
            at += 2 * n_local;
        }
        if perms[..n_local]
            .iter()
            .enumerate()
            .any(|(l, &p)| usize::from(p) != l)
        {
            return Err(TableError::Invalid("symmetry permutation"));
        }
        let (mut goal_slot, mut goal_sym) =
            (Vec::with_capacity(n_local), Vec::with_capacity(n_local));
        for c in body[at..at + 4 * n_local].chunks_exact(4) {
            let slot = u16::from_le_bytes([c[0], c[1]]);
            if usize::from(slot) >= slots || c[2] >= 8 || mask & (1 << c[2]) == 0 || c[3] != 0 {
                return Err(TableError::Invalid("goal map"));
            }
            goal_slot.push(slot);
            goal_sym.push(c[2]);
        }
        at += 4 * n_local;
        // Each slot's stored state maps to itself; every goal maps onto its slot's.
        let mut stored = vec![u16::MAX; slots];
        for g in 0..n_local {
            if goal_sym[g] == 0 {
                let s = &mut stored[usize::from(goal_slot[g])];
                if *s != u16::MAX {
                    return Err(TableError::Invalid("goal map"));
                }
                *s = g as u16;
            }
        }
        for g in 0..n_local {
            let image = perms[usize::from(goal_sym[g]) * n_local + g];
            if stored[usize::from(goal_slot[g])] != image {
                return Err(TableError::Invalid("goal map"));
            }
        }
        let mut values = Vec::with_capacity(count);
        for chunk in body[at..].chunks(POLL_BYTES) {
            poll()?;
            values.extend(
                chunk
                    .chunks_exact(2)
                    .map(|c| u16::from_le_bytes([c[0], c[1]])),
            );
        }
        poll()?;
        Ok(Self {
            radius: radius as i32,
            cells: cells as i32,
            n_local,
            fingerprint,
            mask,
            perms,
            goal_slot,
            goal_sym,
            slots,
            values,
            scale,
        })
    }
}
