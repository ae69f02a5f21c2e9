//! Long calls that Ctrl-C stops (issue 16 §5).
//!
//! The work runs on its own thread with the GIL released; the calling thread waits for it in
//! slices of [`POLL`], taking the GIL back between slices to run Python's signal handlers
//! (`Python::check_signals`). When one raises (Ctrl-C: `KeyboardInterrupt`), the call returns
//! that exception at once and raises the [`Cancel`] flag, which loops over several runs poll
//! between runs (`compare`, sweeps), so they stop after the run in progress, and a training
//! polls after each epoch. A computation that cannot poll (one run, an identification)
//! finishes on its detached thread and its result is dropped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use pyo3::panic::PanicException;
use pyo3::prelude::*;

/// How often the waiting thread looks at Python's signals.
pub const POLL: Duration = Duration::from_millis(50);

/// Set when the caller was interrupted: the work should stop at its next check.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// Whether the call was interrupted.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// The shared flag itself, for a computation that polls it (e.g. the training's
    /// [`mre_fit::train::StopFlag`]).
    pub fn shared(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.0)
    }

    fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Runs `work` off the GIL and returns its result, or the exception a signal handler raised
/// while it ran (then `work` sees its [`Cancel`] set).
pub fn run<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(Cancel) -> T + Send + 'static,
{
    let cancel = Cancel::default();
    let (tx, rx) = mpsc::channel();
    let flag = cancel.clone();
    std::thread::Builder::new()
        .name("mre-work".into())
        .spawn(move || {
            // The receiver is gone when the caller was interrupted: nothing to report then.
            let _ = tx.send(work(flag));
        })
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("cannot start a thread: {e}"))
        })?;
    let mut rx = rx;
    loop {
        let (back, got) = py.detach(move || {
            let r = rx.recv_timeout(POLL);
            (rx, r)
        });
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.set();
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PanicException::new_err(
                    "internal error: the computation stopped without a result (a bug: please report it)",
                ))
            }
        }
    }
}
