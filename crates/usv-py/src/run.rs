//! Running long library calls from Python: without the GIL, interruptible by Ctrl-C, and
//! with panics turned into exceptions.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors::UsvError;

/// How often the waiting thread looks for a pending signal (Ctrl-C).
const SIGNAL_POLL: Duration = Duration::from_millis(10);

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Runs `f` with the GIL released; a panic inside becomes a `UsvError`.
pub fn without_gil<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> T + Send,
    T: Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| UsvError::new_err(format!("internal error (a bug): {}", panic_message(&*p))))
}

/// Runs `f(cancel)` on a worker thread with the GIL released, while this thread checks
/// for Python signals every 10 ms (so that Ctrl-C stops a call within 20 ms:
/// the poll, then the engine's own check of the flag). On a signal (Ctrl-C: `KeyboardInterrupt`) it raises
/// `cancel`, waits for `f` to return, and raises the signal's exception.
pub fn interruptible<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce(Arc<AtomicBool>) -> T + Send,
    T: Send,
{
    let cancel = Arc::new(AtomicBool::new(false));
    let waiter = std::thread::current();
    let outcome = std::thread::scope(|scope| {
        let flag = cancel.clone();
        let worker = scope.spawn(move || {
            let out = catch_unwind(AssertUnwindSafe(|| f(flag)));
            waiter.unpark();
            out
        });
        let mut interrupted = None;
        loop {
            if worker.is_finished() {
                break;
            }
            // Woken early by the worker's unpark when it finishes.
            py.detach(|| std::thread::park_timeout(SIGNAL_POLL));
            if interrupted.is_none()
                && let Err(e) = py.check_signals()
            {
                cancel.store(true, Ordering::Relaxed);
                interrupted = Some(e);
            }
        }
        // The worker has finished, so joining does not block.
        let result = py.detach(|| worker.join());
        (result, interrupted)
    });
    match outcome {
        (_, Some(signal)) => Err(signal),
        (Ok(Ok(value)), None) => Ok(value),
        (Ok(Err(p)) | Err(p), None) => Err(UsvError::new_err(format!(
            "internal error (a bug): {}",
            panic_message(&*p)
        ))),
    }
}
