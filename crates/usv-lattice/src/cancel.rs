//! Cancellation of the long phases outside the search (a distance field, a lattice's
//! index, reading a set): a flag another thread raises (Ctrl-C, `KeyboardInterrupt`), polled
//! once per row or per primitive, never per cell, so the check costs nothing measurable and
//! the wait after raising it stays well under a millisecond on the bundled maps and sets.

use std::sync::atomic::{AtomicBool, Ordering};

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
pub struct Cancel<'a>(Option<&'a AtomicBool>);

impl<'a> Cancel<'a> {
    /// No flag: never cancelled.
    pub const NEVER: Cancel<'static> = Cancel(None);

    /// Polls `flag`, if any.
    pub fn new(flag: Option<&'a AtomicBool>) -> Self {
        Self(flag)
    }

    /// Whether the flag is raised (one relaxed load).
    #[inline]
    pub fn raised(&self) -> bool {
        self.0.is_some_and(|f| f.load(Ordering::Relaxed))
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

/// The value of a phase run without a flag (it cannot have been cancelled).
pub(crate) fn never<T>(r: Result<T, Cancelled>) -> T {
    match r {
        Ok(v) => v,
        Err(Cancelled) => unreachable!("cancelled without a flag"),
    }
}
