//! The state → node index of the search.
//!
//! Two shapes, chosen per lattice (both give the same answers, so the search is the same):
//!
//! - [`StateIndex::Paged`]: the lattice points are tiled in pages of 8 × 8 points, and a page
//!   holds one slot per (point, local state) of its tile, allocated when a state in the tile
//!   is first made. A slot holds the node index and the node's cost to 32 bits. The
//!   successors of an expansion lie within a few cells of it, so their look-ups hit a few
//!   pages that are already in cache, and most of them (a state reached again at no lower
//!   cost) are settled there: no hashing, no probing, no read of the node. Used when a
//!   lattice point has few local states (SBPL-style (x, y, θ) lattices), where pages fill.
//! - [`StateIndex::Hash`]: a hash table of node indices keyed by the 64-bit state key, for
//!   lattices with many (heading, curvature, speed) states per point, which a search visits
//!   sparsely.

use hashbrown::HashTable;

use super::state::StateKey;

/// Side of a page, in lattice points (a power of two). A slot row of a page (8 points of one
/// local state) fills one cache line; 8 was 5-7 % faster than 4 or 16 on the 16-heading
/// SBPL-style benchmark search and no slower on the others.
const PAGE_SIDE: u32 = 8;
/// No node (in a page slot) / no page (in the page table).
const NONE: u32 = u32::MAX;

/// Largest page, in slots, for which the paged index is used (up to 32 local states per
/// point: 16 KiB a page).
const MAX_PAGE_SLOTS: usize = 2048;
/// Largest page table (entries) for which the paged index is used.
const MAX_PAGE_TABLE: usize = 1 << 22;

/// Asks the processor to fetch the cache line holding `*p` (a hint; no effect on results).
#[inline(always)]
pub(super) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is a hint: it never faults and reads nothing architecturally, so
    // any address is allowed.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[inline]
fn mix(k: u64) -> u64 {
    let x = (k ^ (k >> 31)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    x ^ (x >> 29)
}

/// Marks a [`g_bits`] value that holds the cost exactly.
const EXACT: u32 = 1 << 31;

/// A cost `g ≥ 0` in 32 bits: `g` rounded down to `f32`, with [`EXACT`] set if that is `g`.
#[inline]
fn g_bits(g: f64) -> u32 {
    let mut f = g as f32;
    if f64::from(f) > g {
        f = f.next_down();
    }
    f.to_bits() | if f64::from(f) == g { EXACT } else { 0 }
}

/// `Some(new < g)` for the cost `g` that `bits` stands for, when the bits decide it.
#[inline]
fn better_than(new: f64, bits: u32) -> Option<bool> {
    let lo = f32::from_bits(bits & !EXACT);
    if bits & EXACT != 0 {
        Some(new < f64::from(lo))
    } else if new < f64::from(lo) {
        // new < lo < g
        Some(true)
    } else if new >= f64::from(lo.next_up()) {
        // g < next_up(lo) ≤ new
        Some(false)
    } else {
        None
    }
}

/// A growable array in fixed chunks of `2^CHUNK_BITS` elements: growing never moves (or
/// copies) what is stored, and an element costs one more (cached) load to reach.
#[derive(Debug, Clone)]
pub(super) struct ChunkVec<T> {
    chunks: Vec<Vec<T>>,
    len: usize,
}

const CHUNK_BITS: u32 = 14;
const CHUNK: usize = 1 << CHUNK_BITS;

impl<T: Copy> ChunkVec<T> {
    pub fn new() -> Self {
        Self {
            chunks: Vec::new(),
            len: 0,
        }
    }
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }
    /// Opens a chunk if the last one is full. The first chunk grows as a `Vec` does (small
    /// searches stay small); later ones are reserved whole.
    #[inline(always)]
    fn room(&mut self) {
        if self.len == self.chunks.len() * CHUNK {
            self.open_chunk();
        }
    }
    #[cold]
    fn open_chunk(&mut self) {
        self.chunks.push(if self.chunks.is_empty() {
            Vec::new()
        } else {
            Vec::with_capacity(CHUNK)
        });
    }
    #[inline(always)]
    pub fn push(&mut self, v: T) {
        self.room();
        self.chunks[self.len >> CHUNK_BITS].push(v);
        self.len += 1;
    }
    /// Appends `n` copies of `v`.
    pub fn extend_fill(&mut self, mut n: usize, v: T) {
        while n > 0 {
            self.room();
            let chunk = &mut self.chunks[self.len >> CHUNK_BITS];
            let k = n.min(CHUNK - chunk.len());
            chunk.resize(chunk.len() + k, v);
            (self.len, n) = (self.len + k, n - k);
        }
    }
    #[inline]
    pub fn get(&self, i: usize) -> Option<&T> {
        self.chunks.get(i >> CHUNK_BITS)?.get(i & (CHUNK - 1))
    }
    /// Bytes reserved.
    pub fn capacity_bytes(&self) -> usize {
        self.chunks.iter().map(|c| c.capacity()).sum::<usize>() * size_of::<T>()
            + self.chunks.capacity() * size_of::<Vec<T>>()
    }
}

impl<T> std::ops::Index<usize> for ChunkVec<T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, i: usize) -> &T {
        &self.chunks[i >> CHUNK_BITS][i & (CHUNK - 1)]
    }
}

impl<T> std::ops::IndexMut<usize> for ChunkVec<T> {
    #[inline(always)]
    fn index_mut(&mut self, i: usize) -> &mut T {
        &mut self.chunks[i >> CHUNK_BITS][i & (CHUNK - 1)]
    }
}

#[derive(Debug)]
pub(super) struct Paged {
    /// `ceil(2^32 / m)`: `(col · inv) >> 32 = col / m` for multiples `col` of `m`.
    inv_m: u64,
    locals: u32,
    /// Page-table row length, in pages.
    pages_x: u32,
    /// Page of each tile (`NONE`: not allocated).
    table: Vec<u32>,
    /// All pages, `PAGE_SIDE² · locals` slots each: `[node index, g_bits(node cost)]`.
    slots: ChunkVec<[u32; 2]>,
}

#[derive(Debug)]
pub(super) enum StateIndex {
    Paged(Paged),
    Hash(HashTable<u32>),
}

/// Where a state lives in the index: its page slot, or its key's hash.
#[derive(Debug, Clone, Copy)]
pub(super) struct Place(u64);

/// What [`StateIndex::probe`] found.
pub(super) enum Probe {
    /// The state has a node whose cost is at most the new one.
    NotBetter,
    /// The state's node, whose cost is greater than the new one (record the new cost with
    /// [`StateIndex::lower`]).
    Better(u32, Place),
    /// The state has no node (record one with [`StateIndex::insert`]).
    Vacant(Place),
}

impl StateIndex {
    /// An index for a map of `width × height` cells with lattice points every
    /// `cells_per_point` cells and `locals` local states per point.
    pub fn new(width: i32, height: i32, cells_per_point: i32, locals: usize) -> Self {
        let m = cells_per_point.max(1) as u32;
        let points = |cells: i32| (cells.max(1) as u32).div_ceil(m);
        let (px, py) = (
            points(width).div_ceil(PAGE_SIDE),
            points(height).div_ceil(PAGE_SIDE),
        );
        let page_slots = (PAGE_SIDE * PAGE_SIDE) as usize * locals;
        let table_len = px as usize * py as usize;
        if page_slots <= MAX_PAGE_SLOTS && table_len <= MAX_PAGE_TABLE {
            Self::Paged(Paged {
                inv_m: (1u64 << 32).div_ceil(u64::from(m)),
                locals: locals as u32,
                pages_x: px,
                table: vec![NONE; table_len],
                slots: ChunkVec::new(),
            })
        } else {
            Self::Hash(HashTable::new())
        }
    }

    /// Looks up state `key` reached at cost `g`: tells whether it has a node and whether
    /// `g` improves on that node's cost, and records nothing (it may allocate the state's
    /// page), so a caller can test the edge for collision only when the answer is worth it.
    /// `key_of` and `g_of` read a node already in the index.
    #[inline]
    pub fn probe(
        &mut self,
        key: u64,
        g: f64,
        key_of: impl Fn(u32) -> u64,
        g_of: impl Fn(u32) -> f64,
    ) -> Probe {
        match self {
            Self::Paged(p) => {
                let slot = p.slot(StateKey(key));
                let [node, bits] = p.slots[slot];
                let place = Place(slot as u64);
                if node == NONE {
                    Probe::Vacant(place)
                } else if better_than(g, bits).unwrap_or_else(|| g < g_of(node)) {
                    Probe::Better(node, place)
                } else {
                    Probe::NotBetter
                }
            }
            Self::Hash(t) => {
                let hash = mix(key);
                match t.find(hash, |&i| key_of(i) == key) {
                    Some(&i) if g < g_of(i) => Probe::Better(i, Place(hash)),
                    Some(_) => Probe::NotBetter,
                    None => Probe::Vacant(Place(hash)),
                }
            }
        }
    }

    /// Records node `node`, of cost `g`, for the state that [`Self::probe`] found vacant at
    /// `place` (no other insertion in between). `key_of` reads a node already in the index.
    #[inline]
    pub fn insert(&mut self, place: Place, node: u32, g: f64, key_of: impl Fn(u32) -> u64) {
        match self {
            Self::Paged(p) => p.slots[place.0 as usize] = [node, g_bits(g)],
            Self::Hash(t) => {
                t.insert_unique(place.0, node, |&i| mix(key_of(i)));
            }
        }
    }

    /// Records the lower cost `g` of the node that [`Self::probe`] found at `place`.
    #[inline]
    pub fn lower(&mut self, place: Place, g: f64) {
        if let Self::Paged(p) = self {
            p.slots[place.0 as usize][1] = g_bits(g);
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        match self {
            Self::Paged(p) => p.table.capacity() * size_of::<u32>() + p.slots.capacity_bytes(),
            Self::Hash(t) => t.capacity() * (size_of::<u32>() + 1) * 8 / 7,
        }
    }
}

impl Paged {
    /// The slot of a state, allocating its page if needed.
    #[inline(always)]
    fn slot(&mut self, key: StateKey) -> usize {
        let lc = ((u64::from(key.col() as u32) * self.inv_m) >> 32) as u32;
        let lr = ((u64::from(key.row() as u32) * self.inv_m) >> 32) as u32;
        let tile = (lr / PAGE_SIDE) as usize * self.pages_x as usize + (lc / PAGE_SIDE) as usize;
        let within = (lr % PAGE_SIDE) * PAGE_SIDE + lc % PAGE_SIDE;
        let page_slots = (PAGE_SIDE * PAGE_SIDE * self.locals) as usize;
        let mut page = self.table[tile];
        if page == NONE {
            page = (self.slots.len() / page_slots) as u32;
            self.table[tile] = page;
            self.slots.extend_fill(page_slots, [NONE, 0]);
        }
        page as usize * page_slots
            + usize::from(key.local()) * (PAGE_SIDE * PAGE_SIDE) as usize
            + within as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_bits_decide_exactly_or_defer() {
        let gs = [
            0.0,
            1.0,
            0.1,
            1e-9,
            663.655_345_952_741_4,
            669_620.0,
            1e12 + 0.5,
            3.3e38,
            1e300,
        ];
        for &g in &gs {
            let b = g_bits(g);
            for d in [-1.0, -1e-3, -1e-12, 0.0, 1e-12, 1e-3, 1.0] {
                for new in [g + d, g * (1.0 + d), f64::from(g as f32)] {
                    if new < 0.0 {
                        continue;
                    }
                    if let Some(r) = better_than(new, b) {
                        assert_eq!(r, new < g, "g {g} new {new}");
                    }
                }
            }
            assert!(!better_than(g, b).unwrap_or(false));
        }
        assert_eq!(better_than(669_619.0, g_bits(669_620.0)), Some(true));
        assert_eq!(better_than(669_620.0, g_bits(669_620.0)), Some(false));
        assert_eq!(better_than(0.1, g_bits(0.1)), None);
    }

    #[test]
    fn both_shapes_find_what_was_inserted() {
        for (m, locals) in [(1, 16), (5, 8), (1, 200)] {
            let mut index = StateIndex::new(103, 57, m, locals);
            assert_eq!(matches!(index, StateIndex::Paged(_)), locals <= 32);
            let mut keys = Vec::new();
            for row in (0..57).step_by(m as usize) {
                for col in (0..103).step_by(m as usize) {
                    for local in [0, locals - 1, locals / 2] {
                        let k = StateKey::pack(col, row, local as u16).0;
                        if (col * 7 + row * 3 + local as i32) % 5 != 0 && !keys.contains(&k) {
                            keys.push(k);
                        }
                    }
                }
            }
            let g = |i: u32| 1.0 + 0.1 * f64::from(i);
            let key_of = |j: u32| keys[j as usize];
            for (i, &k) in keys.iter().enumerate() {
                let Probe::Vacant(place) = index.probe(k, g(i as u32), key_of, g) else {
                    panic!("state {i} found before it was inserted");
                };
                index.insert(place, i as u32, g(i as u32), key_of);
            }
            for (i, &k) in keys.iter().enumerate() {
                let i = i as u32;
                assert!(matches!(index.probe(k, g(i), key_of, g), Probe::NotBetter));
                let r = index.probe(k, g(i) + 0.01, key_of, g);
                assert!(matches!(r, Probe::NotBetter));
                let lower = g(i) - 0.05;
                let Probe::Better(j, place) = index.probe(k, lower, key_of, g) else {
                    panic!("a lower cost for state {i} is not better");
                };
                assert_eq!(j, i);
                // Probing changes nothing; lowering does.
                assert!(matches!(
                    index.probe(k, lower, key_of, g),
                    Probe::Better(..)
                ));
                index.lower(place, lower);
                let r = index.probe(k, lower, key_of, |_| lower);
                assert!(matches!(r, Probe::NotBetter));
            }
        }
    }
}
