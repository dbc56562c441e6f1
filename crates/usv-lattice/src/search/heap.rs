//! The heap of the open list: a 4-ary min-heap of 128-bit keys laid out so that the four
//! children of a node fill one 64-byte cache line (the root sits in slot 3 of the first
//! line). A pop then touches one line per level, where a plain 4-ary heap of 16-byte entries
//! straddles two.

/// One cache line of keys.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Line([u128; 4]);

const EMPTY: Line = Line([u128::MAX; 4]);

/// A min-heap of `u128` keys (smallest first; equal keys are interchangeable, so the order
/// is fully determined by the keys).
#[derive(Debug, Default)]
pub(super) struct Heap {
    lines: Vec<Line>,
    len: usize,
}

/// Slot of heap position `i` (position 0 is the root): `i + 3`, so that the children
/// `4i + 1 ..= 4i + 4` occupy slots `4(i + 1) ..= 4(i + 1) + 3`, one aligned line.
#[inline(always)]
fn slot(i: usize) -> (usize, usize) {
    let p = i + 3;
    (p >> 2, p & 3)
}

impl Heap {
    #[inline(always)]
    fn get(&self, i: usize) -> u128 {
        let (l, s) = slot(i);
        self.lines[l].0[s]
    }

    #[inline(always)]
    fn set(&mut self, i: usize, v: u128) {
        let (l, s) = slot(i);
        self.lines[l].0[s] = v;
    }

    /// Number of keys held.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Bytes reserved.
    pub fn capacity_bytes(&self) -> usize {
        self.lines.capacity() * size_of::<Line>()
    }

    /// The smallest key.
    #[inline]
    pub fn peek(&self) -> Option<u128> {
        (self.len > 0).then(|| self.get(0))
    }

    /// Adds a key.
    #[inline]
    pub fn push(&mut self, v: u128) {
        let mut i = self.len;
        self.len += 1;
        let (l, _) = slot(i);
        if l >= self.lines.len() {
            self.lines.push(EMPTY);
        }
        while i > 0 {
            let parent = (i - 1) >> 2;
            let pv = self.get(parent);
            if pv <= v {
                break;
            }
            self.set(i, pv);
            i = parent;
        }
        self.set(i, v);
    }

    /// Removes the smallest key.
    #[inline]
    pub fn pop(&mut self) -> Option<u128> {
        if self.len == 0 {
            return None;
        }
        let top = self.get(0);
        self.len -= 1;
        let n = self.len;
        if n == 0 {
            return Some(top);
        }
        let v = self.get(n);
        self.set(n, u128::MAX);
        // Sift the last key down from the root. Slots past the end hold `u128::MAX`, so a
        // partly filled line needs no bounds test.
        let mut i = 0;
        loop {
            let c = 4 * i + 1;
            if c >= n {
                break;
            }
            let l = (c + 3) >> 2;
            let line = &self.lines[l].0;
            let (mut m, mut mv) = (0, line[0]);
            for (k, &x) in line.iter().enumerate().skip(1) {
                if x < mv {
                    (m, mv) = (k, x);
                }
            }
            if mv >= v {
                break;
            }
            self.set(i, mv);
            i = c + m;
        }
        self.set(i, v);
        Some(top)
    }

    /// The keys, in no particular order.
    pub fn iter(&self) -> impl Iterator<Item = u128> + '_ {
        (0..self.len).map(|i| self.get(i))
    }

    /// A heap holding `keys`.
    pub fn from_keys(mut keys: Vec<u128>) -> Self {
        // A sorted array is a heap.
        keys.sort_unstable();
        let mut out = Self {
            lines: vec![EMPTY; (keys.len() + 3).div_ceil(4)],
            len: keys.len(),
        };
        for (i, k) in keys.into_iter().enumerate() {
            out.set(i, k);
        }
        out
    }
}

/// A test driver shared by the open-list tests: random pushes and pops, each pop, peek and
/// length checked against a brute-force minimum.
#[cfg(test)]
pub(super) mod testing {
    /// What the driver needs of a min-queue of `u128` keys.
    pub trait MinQueue {
        fn push(&mut self, key: u128);
        fn pop(&mut self) -> Option<u128>;
        fn peek(&self) -> Option<u128>;
        fn len(&self) -> usize;
    }

    /// Runs `rounds` random operations on `queue` (a third pops, the rest push the key
    /// `key(random, round, last cost popped)`) and returns the keys it should still hold.
    pub fn against_brute_force(
        queue: &mut impl MinQueue,
        rounds: u32,
        key: impl Fn(u64, u32, f64) -> u128,
    ) -> Vec<u128> {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut reference = Vec::new();
        let mut floor = 0.0f64;
        for round in 0..rounds {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            if seed.is_multiple_of(3) {
                if let Some(x) = queue.pop() {
                    let (pos, _) = reference
                        .iter()
                        .enumerate()
                        .min_by_key(|&(_, v)| *v)
                        .expect("reference holds the key");
                    assert_eq!(reference.swap_remove(pos), x);
                    floor = f64::from_bits((x >> 64) as u64);
                }
            } else {
                let v = key(seed, round, floor);
                queue.push(v);
                reference.push(v);
            }
            assert_eq!(queue.len(), reference.len());
            assert_eq!(queue.peek(), reference.iter().min().copied());
        }
        reference
    }
}

#[cfg(test)]
mod tests {
    use super::testing::{MinQueue, against_brute_force};
    use super::*;

    impl MinQueue for Heap {
        fn push(&mut self, key: u128) {
            Heap::push(self, key);
        }
        fn pop(&mut self) -> Option<u128> {
            Heap::pop(self)
        }
        fn peek(&self) -> Option<u128> {
            Heap::peek(self)
        }
        fn len(&self) -> usize {
            Heap::len(self)
        }
    }

    #[test]
    fn pops_in_key_order() {
        let mut h = Heap::default();
        let mut reference = against_brute_force(&mut h, 20_000, |seed, round, _| {
            u128::from(seed % 1000) << 64 | u128::from(round)
        });
        let mut rebuilt = Heap::from_keys(h.iter().collect());
        assert_eq!(rebuilt.len(), reference.len());
        reference.sort_unstable();
        let drained: Vec<u128> = std::iter::from_fn(|| rebuilt.pop()).collect();
        assert_eq!(drained, reference);
        assert_eq!(size_of::<Line>(), 64);
    }
}
