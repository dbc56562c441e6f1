//! A monotone priority queue (a radix heap) of `(distance, cell)` pairs, smallest first,
//! for the 2D heuristic's aimed search, whose keys rarely decrease below the last one
//! taken out (its aim is consistent).
//!
//! It pops in exactly the order of a `BinaryHeap<Reverse<(u64, u32)>>` of the same pushes
//! (key bits, then cell): the two are interchangeable, so the heuristic's values and the
//! plans do not depend on which one runs. A push below the last key taken out (rounding in
//! the aim, or a tie with a smaller cell) goes to a small binary heap on the side, so the
//! order stays exact whatever the pushes.
//!
//! Why: on an 8 km chart the binary heap's sift-down through a million entries (a cache
//! miss per level) was a fifth of the planning time; a radix heap moves each entry
//! O(log range) times through a few sequential bucket vectors instead.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Entries keyed by `(f64 bits) << 32 | cell` (non-negative distances: the bits order like
/// the values).
#[derive(Debug, Clone)]
pub(crate) struct RadixQueue {
    /// `buckets[0]`: entries equal to `last`; `buckets[b]`: entries whose highest bit
    /// differing from `last` is bit `b − 1`.
    buckets: Vec<Vec<u128>>,
    /// The smallest key any entry of the buckets can have (the last one taken out).
    last: u128,
    /// Entries below `last` when pushed.
    side: BinaryHeap<Reverse<u128>>,
    len: usize,
}

impl Default for RadixQueue {
    fn default() -> Self {
        Self::new()
    }
}

#[inline(always)]
fn pack(d_bits: u64, cell: u32) -> u128 {
    u128::from(d_bits) << 32 | u128::from(cell)
}

#[inline(always)]
fn unpack(k: u128) -> (u64, u32) {
    ((k >> 32) as u64, k as u32)
}

impl RadixQueue {
    pub(crate) fn new() -> Self {
        Self {
            buckets: vec![Vec::new(); 129],
            last: 0,
            side: BinaryHeap::new(),
            len: 0,
        }
    }

    #[inline(always)]
    fn bucket(&self, k: u128) -> usize {
        (128 - (k ^ self.last).leading_zeros()) as usize
    }

    /// Queues `cell` at distance `d` (≥ 0, or its bits no longer order like the value).
    #[inline]
    pub(crate) fn push(&mut self, d: f64, cell: u32) {
        let k = pack(d.to_bits(), cell);
        self.len += 1;
        if k < self.last {
            self.side.push(Reverse(k));
        } else {
            let b = self.bucket(k);
            self.buckets[b].push(k);
        }
    }

    /// Makes `buckets[0]` hold the buckets' smallest key (if any): empties the first
    /// non-empty bucket into lower ones around its minimum.
    fn settle_front(&mut self) -> Option<u128> {
        if let Some(&k) = self.buckets[0].last() {
            return Some(k);
        }
        let b = (1..self.buckets.len()).find(|&b| !self.buckets[b].is_empty())?;
        let moved = std::mem::take(&mut self.buckets[b]);
        let min = *moved.iter().min().expect("non-empty");
        self.last = min;
        for &k in &moved {
            let nb = self.bucket(k);
            debug_assert!(nb < b);
            self.buckets[nb].push(k);
        }
        // The emptied bucket's allocation is dropped: kept, every bucket would hold the
        // largest it ever was (the queue's peak heap, tens of MB on a chart, times two).
        Some(min)
    }

    /// The smallest key queued (without removing it).
    fn min_key(&mut self) -> Option<u128> {
        let front = self.settle_front();
        let side = self.side.peek().map(|r| r.0);
        match (front, side) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The smallest distance queued (∞ if none).
    #[inline]
    pub(crate) fn min_distance(&mut self) -> f64 {
        self.min_key()
            .map_or(f64::INFINITY, |k| f64::from_bits(unpack(k).0))
    }

    /// Removes and returns the cell of the smallest `(distance, cell)` queued.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<u32> {
        let k = self.min_key()?;
        self.len -= 1;
        if self.side.peek().is_some_and(|r| r.0 == k) {
            self.side.pop();
        } else {
            self.buckets[0].pop();
        }
        Some(unpack(k).1)
    }

    /// Number of entries queued.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Removes every entry, returning their cells (in no particular order).
    pub(crate) fn drain_cells(&mut self) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.len);
        for b in &mut self.buckets {
            out.extend(b.drain(..).map(|k| unpack(k).1));
        }
        out.extend(self.side.drain().map(|r| unpack(r.0).1));
        self.len = 0;
        self.last = 0;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pushes and pops interleaved as a Dijkstra does (pushes mostly above the last pop,
    /// some below, ties and duplicates): the same sequence as a binary heap's.
    #[test]
    fn pops_in_the_order_of_a_binary_heap() {
        let mut seed = 0x1234_5678_9abc_def0u64;
        let mut next = |k: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % k
        };
        let mut radix = RadixQueue::new();
        let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
        let mut front = 0.0f64;
        let mut popped = 0;
        for step in 0..20_000 {
            let pushes = next(4);
            for _ in 0..pushes {
                // Mostly ahead of the front; one in eight behind it; coarse values so that
                // keys tie.
                let ahead = (next(64) as f64) * 0.25;
                let d = if next(8) == 0 {
                    (front - ahead).max(0.0)
                } else {
                    front + ahead
                };
                let cell = next(50) as u32;
                radix.push(d, cell);
                heap.push(Reverse((d.to_bits(), cell)));
            }
            if step % 3 != 0 {
                let a = radix.min_distance();
                let b = heap
                    .peek()
                    .map_or(f64::INFINITY, |Reverse((d, _))| f64::from_bits(*d));
                assert_eq!(a.to_bits(), b.to_bits(), "min at step {step}");
                let x = radix.pop();
                let y = heap.pop().map(|Reverse((d, c))| (f64::from_bits(d), c));
                assert_eq!(x, y.map(|(_, c)| c), "pop at step {step}");
                if let Some((d, _)) = y {
                    front = d;
                    popped += 1;
                }
            }
            assert_eq!(radix.len(), heap.len());
        }
        assert!(popped > 10_000);
        while let Some(Reverse((_, c))) = heap.pop() {
            assert_eq!(radix.pop(), Some(c));
        }
        assert_eq!(radix.pop(), None);
        assert_eq!(radix.min_distance(), f64::INFINITY);
    }
}
