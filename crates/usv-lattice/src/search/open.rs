//! The open list: a small heap for the keys near the search front, and unsorted buckets for
//! the rest.
//!
//! A list starts as a plain heap and is split into buckets when it grows past [`SPLIT_AT`]
//! keys: below that the heap stays in cache anyway, and the buckets only cost time.
//!
//! Keys are 128 bits whose high 64 are a non-negative `f64` cost (as bits). A bucket holds
//! the keys whose cost falls in one interval `bucket_cost` wide; the heap holds every key of
//! the buckets up to the current one, so its smallest key is the smallest of all. When the
//! heap runs empty, the next non-empty bucket is poured into it. Keys leave in exactly the
//! order of one heap of all of them, but a push far from the front is an append, and a pop
//! works on a heap of thousands of keys that stays in cache rather than one of 10⁵ that does
//! not. (An A* search leaves most of what it pushes unexpanded: those keys are appended once
//! and never sorted.)

use super::heap::Heap;

/// Buckets kept apart; keys beyond the last share it.
const MAX_BUCKETS: usize = 1 << 16;

/// Keys a plain heap holds before the list is split into buckets (512 KiB of keys: this
/// machine's L2). Splitting at half that made the bundled replans a few per cent slower.
const SPLIT_AT: usize = 1 << 15;

/// A min-priority queue of `u128` keys (smallest first; equal keys are interchangeable, so
/// the order is fully determined by the keys).
#[derive(Debug)]
pub(super) struct OpenList {
    /// Buckets per unit of cost.
    buckets_per_cost: f64,
    /// Bucket number (cost × `buckets_per_cost`, rounded down) of `buckets[0]`.
    base: u64,
    /// The keys of buckets `..= current`.
    heap: Heap,
    current: usize,
    /// Keys of buckets `current + 1 ..`, unsorted; bucket `i` holds the bucket number
    /// `base + i` (the last also every one above).
    buckets: Vec<Vec<u128>>,
    /// Keys in `buckets`.
    waiting: usize,
    /// Whether the list has been split into buckets (else every key is in `heap`).
    split: bool,
    /// Heap size at which the list splits ([`SPLIT_AT`]; smaller in tests).
    split_at: usize,
}

impl OpenList {
    /// An empty list whose buckets are `bucket_cost` wide. Any positive width gives the same
    /// order; the fastest puts a few thousand keys in the heap at a time.
    pub fn new(bucket_cost: f64) -> Self {
        let buckets_per_cost = if bucket_cost.is_finite() && bucket_cost > 0.0 {
            1.0 / bucket_cost
        } else {
            1.0
        };
        Self {
            buckets_per_cost,
            base: 0,
            heap: Heap::default(),
            current: 0,
            buckets: Vec::new(),
            waiting: 0,
            split: false,
            split_at: SPLIT_AT,
        }
    }

    /// A list of buckets `bucket_cost` wide holding `keys`.
    pub fn from_keys(bucket_cost: f64, keys: Vec<u128>) -> Self {
        let mut out = Self::new(bucket_cost);
        out.heap = Heap::from_keys(keys);
        if out.heap.len() >= out.split_at {
            out.split();
        }
        out
    }

    /// Splits a plain heap into buckets: the bucket of its smallest key stays in the heap.
    fn split(&mut self) {
        let Some(min) = self.heap.peek() else {
            return;
        };
        self.split = true;
        self.base = self.bucket_number(min);
        self.current = 0;
        let keys: Vec<u128> = self.heap.iter().collect();
        let (near, far): (Vec<u128>, Vec<u128>) =
            keys.into_iter().partition(|&k| self.index(k) == 0);
        self.heap = Heap::from_keys(near);
        for k in far {
            self.push(k);
        }
    }

    /// Cost × `buckets_per_cost`, rounded down: monotone in the key (a float product is
    /// monotone in its factor and the cast saturates).
    #[inline(always)]
    fn bucket_number(&self, key: u128) -> u64 {
        (f64::from_bits((key >> 64) as u64) * self.buckets_per_cost) as u64
    }

    /// The bucket of a key (keys below `base` count as bucket 0).
    #[inline(always)]
    fn index(&self, key: u128) -> usize {
        let b = self.bucket_number(key).saturating_sub(self.base);
        b.min(MAX_BUCKETS as u64 - 1) as usize
    }

    /// Number of keys held.
    #[inline]
    pub fn len(&self) -> usize {
        self.heap.len() + self.waiting
    }

    /// Bytes reserved.
    pub fn capacity_bytes(&self) -> usize {
        self.heap.capacity_bytes()
            + self.buckets.capacity() * size_of::<Vec<u128>>()
            + self
                .buckets
                .iter()
                .map(|b| b.capacity() * size_of::<u128>())
                .sum::<usize>()
    }

    /// The smallest key. (The heap is empty only when the whole list is.)
    #[inline]
    pub fn peek(&self) -> Option<u128> {
        self.heap.peek()
    }

    /// Adds a key.
    #[inline(always)]
    pub fn push(&mut self, key: u128) {
        if !self.split {
            self.heap.push(key);
            if self.heap.len() >= self.split_at {
                self.split();
            }
            return;
        }
        if self.len() == 0 {
            self.base = self.bucket_number(key);
            self.current = 0;
        }
        let i = self.index(key);
        if i <= self.current {
            self.heap.push(key);
        } else {
            if i >= self.buckets.len() {
                self.buckets.resize_with(i + 1, Vec::new);
            }
            self.buckets[i].push(key);
            self.waiting += 1;
        }
    }

    /// Removes the smallest key.
    #[inline]
    pub fn pop(&mut self) -> Option<u128> {
        let top = self.heap.pop()?;
        if self.heap.len() == 0 && self.waiting > 0 {
            self.pour_next();
        }
        Some(top)
    }

    /// Moves the next non-empty bucket into the (empty) heap.
    fn pour_next(&mut self) {
        let Some(i) = (self.current + 1..self.buckets.len()).find(|&i| !self.buckets[i].is_empty())
        else {
            return;
        };
        self.current = i;
        let keys = std::mem::take(&mut self.buckets[i]);
        self.waiting -= keys.len();
        // Pushed one by one in no order, a key rises one level on average: cheaper than
        // sorting the bucket.
        for k in keys {
            self.heap.push(k);
        }
    }

    /// The keys, in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = u128> + '_ {
        self.heap
            .iter()
            .chain(self.buckets.iter().flatten().copied())
    }

    /// Empties the list, returning its keys in no particular order.
    pub fn take_all(&mut self) -> Vec<u128> {
        let out: Vec<u128> = self.iter().collect();
        *self = Self::new(1.0 / self.buckets_per_cost);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::heap::testing::{MinQueue, against_brute_force};
    use super::*;

    impl MinQueue for OpenList {
        fn push(&mut self, key: u128) {
            OpenList::push(self, key);
        }
        fn pop(&mut self) -> Option<u128> {
            OpenList::pop(self)
        }
        fn peek(&self) -> Option<u128> {
            OpenList::peek(self)
        }
        fn len(&self) -> usize {
            OpenList::len(self)
        }
    }

    /// Costs near the last one popped (as in A*), far above it, below it and past the last
    /// bucket; lists that split at once, early, late and never.
    #[test]
    fn pops_in_key_order() {
        for (bucket_cost, split_at) in [
            (0.5, 100),
            (3.0, 0),
            (1e-3, 1000),
            (1e6, 10),
            (1.0, SPLIT_AT),
        ] {
            let mut list = OpenList {
                split_at,
                ..OpenList::new(bucket_cost)
            };
            let mut reference = against_brute_force(&mut list, 30_000, |seed, round, floor| {
                let spread = match seed % 17 {
                    0 => -50.0,
                    1 => 1e5,
                    2 => 1e12,
                    _ => 40.0,
                };
                let f = (floor + spread * ((seed >> 20) % 1000) as f64 / 1000.0).max(0.0);
                u128::from(f.to_bits()) << 64 | u128::from(round)
            });
            assert_eq!(list.split, split_at < 5_000, "split at {split_at}");
            let mut rebuilt = OpenList::from_keys(bucket_cost, list.take_all());
            assert_eq!((list.len(), list.peek()), (0, None));
            assert_eq!(rebuilt.len(), reference.len());
            reference.sort_unstable();
            let drained: Vec<u128> = std::iter::from_fn(|| rebuilt.pop()).collect();
            assert_eq!(drained, reference);
        }
    }
}
