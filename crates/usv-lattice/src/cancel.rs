//! Cancellation of the long phases outside the search (a distance field, a lattice's
//! index, reading a set): a flag another thread raises (Ctrl-C, `KeyboardInterrupt`), polled
//! once per row or per primitive, never per cell, so the check costs nothing measurable and
//! the wait after raising it stays well under a millisecond on the bundled maps and sets.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The flag was raised before the phase finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

/// A borrowed cancellation flag, or none (the phase then always finishes).
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use usv_lattice::cancel::{Cancel, Cancelled};
/// let flag = AtomicBool::new(true);
/// assert_eq!(Cancel::new(Some(&flag)).check(), Err(Cancelled));
/// assert_eq!(Cancel::NEVER.check(), Ok(()));
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct Cancel<'a>(Option<Source<'a>>);

#[derive(Debug, Clone, Copy)]
enum Source<'a> {
    Flag(&'a AtomicBool),
    AfterPolls(&'a AtomicU64),
}

impl<'a> Cancel<'a> {
    /// No flag: never cancelled.
    pub const NEVER: Cancel<'static> = Cancel(None);

    /// Polls `flag`, if any.
    pub fn new(flag: Option<&'a AtomicBool>) -> Self {
        Self(flag.map(Source::Flag))
    }

    /// Raised from the poll after the first `polls` (the counter counts them down): a
    /// phase cancelled mid-way at a chosen poll, whatever the machine's load, for tests
    /// (and, read afterwards, how often a phase polled).
    ///
    /// ```
    /// use std::sync::atomic::{AtomicU64, Ordering};
    /// use usv_lattice::cancel::{Cancel, Cancelled};
    /// let polls = AtomicU64::new(2);
    /// let cancel = Cancel::after_polls(&polls);
    /// assert_eq!((cancel.check(), cancel.check()), (Ok(()), Ok(())));
    /// assert_eq!(cancel.check(), Err(Cancelled));
    /// assert_eq!(polls.load(Ordering::Relaxed), 0);
    /// ```
    pub fn after_polls(polls: &'a AtomicU64) -> Self {
        Self(Some(Source::AfterPolls(polls)))
    }

    /// Whether the flag is raised (one relaxed load).
    #[inline]
    pub fn raised(&self) -> bool {
        match self.0 {
            None => false,
            Some(Source::Flag(f)) => f.load(Ordering::Relaxed),
            Some(Source::AfterPolls(left)) => left
                .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1))
                .is_err(),
        }
    }

    /// `Err(Cancelled)` if the flag is raised.
    #[inline]
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.raised() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

/// `f(index, cell)` of each cell of `src`, row by row (`width` cells a row), polling
/// `cancel` once a row: a pass over a map's cells that a raise stops within a row's work.
pub(crate) fn map_rows<T, U>(
    src: &[T],
    width: usize,
    cancel: Cancel<'_>,
    mut f: impl FnMut(usize, &T) -> U,
) -> Result<Vec<U>, Cancelled> {
    let width = width.max(1);
    let mut out = Vec::with_capacity(src.len());
    for (r, row) in src.chunks(width).enumerate() {
        cancel.check()?;
        let base = r * width;
        out.extend(row.iter().enumerate().map(|(c, v)| f(base + c, v)));
    }
    Ok(out)
}

/// The value of a phase run without a flag (it cannot have been cancelled).
pub(crate) fn never<T>(r: Result<T, Cancelled>) -> T {
    match r {
        Ok(v) => v,
        Err(Cancelled) => unreachable!("cancelled without a flag"),
    }
}

/// Test aids over [`Cancel::after_polls`]: how often a phase polls, and the phase
/// cancelled at a chosen poll, so that tests cancel mid-way whatever the machine's load.
/// Scaffolding, compiled only with the crate's `test-support` feature.
#[cfg(any(test, feature = "test-support"))]
pub mod polls {
    use std::sync::atomic::{AtomicU64, Ordering};

    use super::Cancel;

    /// The polls `run` makes when never cancelled, and its answer.
    ///
    /// ```
    /// use usv_lattice::cancel::polls::count;
    /// let (polls, answer) = count(|c| (0..3).try_for_each(|_| c.check()).map(|_| 7));
    /// assert_eq!((polls, answer), (3, Ok(7)));
    /// ```
    pub fn count<T>(run: impl Fn(Cancel<'_>) -> T) -> (u64, T) {
        let left = AtomicU64::new(u64::MAX);
        let out = run(Cancel::after_polls(&left));
        (u64::MAX - left.load(Ordering::Relaxed), out)
    }

    /// Polls spread over `0..total`: the first, the second, the last and every eighth.
    pub fn spread(total: u64) -> Vec<u64> {
        let mut at: Vec<u64> = (0..8).map(|k| k * total / 8).collect();
        at.extend([1, total.saturating_sub(1)]);
        at.retain(|&p| p < total);
        at.sort_unstable();
        at.dedup();
        at
    }

    /// `run` cancelled at poll `at` (after `at` polls pass).
    pub fn at<T>(at: u64, run: impl Fn(Cancel<'_>) -> T) -> T {
        let left = AtomicU64::new(at);
        run(Cancel::after_polls(&left))
    }
}
