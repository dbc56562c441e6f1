//! Lattice states and their 64-bit keys.

/// A lattice state: a map cell (a lattice point: with `m` map cells per lattice cell, column
/// and row are multiples of `m`) and indices into the heading set, the curvature levels of
/// the speed level, and the speed levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LatticeState {
    /// Map column (cells along x).
    pub col: i32,
    /// Map row (cells along y).
    pub row: i32,
    /// Index into the heading set.
    pub heading: u16,
    /// Index into the curvature levels of the speed level.
    pub curvature: u8,
    /// Index into the speed levels.
    pub speed: u8,
}

/// A state packed in 64 bits: `row << 40 | col << 16 | local`, where `local` is the dense
/// index of the (heading, curvature, speed) triple in the [`super::LatticeGraph`]. Rows and columns must
/// lie in `0 .. 2^24` (states outside the map are never made).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateKey(
    /// The packed bits.
    pub u64,
);

impl StateKey {
    /// Largest column or row a key holds, plus one.
    pub const COORD_LIMIT: i32 = 1 << 24;

    /// Packs a cell and a local (heading, curvature, speed) index.
    #[inline]
    pub fn pack(col: i32, row: i32, local: u16) -> Self {
        debug_assert!((0..Self::COORD_LIMIT).contains(&col));
        debug_assert!((0..Self::COORD_LIMIT).contains(&row));
        Self((row as u64) << 40 | (col as u64) << 16 | u64::from(local))
    }
    /// The column.
    #[inline]
    pub fn col(self) -> i32 {
        ((self.0 >> 16) & 0xff_ffff) as i32
    }
    /// The row.
    #[inline]
    pub fn row(self) -> i32 {
        (self.0 >> 40) as i32
    }
    /// The local (heading, curvature, speed) index.
    #[inline]
    pub fn local(self) -> u16 {
        self.0 as u16
    }
}
