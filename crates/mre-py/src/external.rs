//! A Python object as the loop's controller (`simulate(controller=obj)`).
//!
//! The object's `step(t, state, ground_accel) -> current` runs with the GIL held, once per
//! control period. The first exception it raises (or a `KeyboardInterrupt` from Ctrl-C, which
//! Python raises inside the call, or which [`SIGNAL_EVERY`] catches between calls) stops the
//! run at that step: [`ExternalController::halted`] tells the loop, and the caller raises the
//! exception with the time and step named in a note (issue 21, class 13).

use mre_sim::scenario::ExternalController;
use numpy::IntoPyArray;
use pyo3::prelude::*;

use crate::args::type_error;

/// Python's signals are looked at every this many control steps (a few ms of Python calls),
/// so that Ctrl-C stops a controller whose `step` never runs Python bytecode long enough
/// to see it.
pub const SIGNAL_EVERY: u64 = 64;

/// Where the controller failed: the exception, the time (s) and the control step (from 0).
pub struct Failed {
    /// The exception raised by `step` or `reset`, or by a signal handler.
    pub error: PyErr,
    /// The loop time of the failed step (s); `None` when `reset()` failed.
    pub t: Option<f64>,
    /// The index of the failed control step (0 = the first call).
    pub step: u64,
}

/// A Python object with `step(t, state, ground_accel) -> current` (and optionally `reset()`).
pub struct PyExternal<'py> {
    py: Python<'py>,
    obj: Bound<'py, PyAny>,
    steps: u64,
    failed: Option<Failed>,
}

impl<'py> PyExternal<'py> {
    /// The controller of a Python object (the caller checked it has `step`).
    pub fn new(py: Python<'py>, obj: Bound<'py, PyAny>) -> Self {
        Self {
            py,
            obj,
            steps: 0,
            failed: None,
        }
    }

    /// The exception that stopped the run, with a note naming where (`name` is the
    /// controller's label); `None` when the run went to its end.
    pub fn into_error(self, name: &str) -> Option<PyErr> {
        let f = self.failed?;
        let at = match f.t {
            Some(t) => format!(
                "raised by the controller `{name}` at t = {t:.4} s (control step {}): the run \
                 stopped there",
                f.step
            ),
            None => format!("raised by the controller `{name}` in reset(): the run did not start"),
        };
        let value = f.error.value(self.py);
        // Exception notes are Python 3.11+; older versions show the exception as raised.
        if value.hasattr("add_note").unwrap_or(false) {
            let _ = value.call_method1("add_note", (at,));
        }
        Some(f.error)
    }

    fn fail(&mut self, error: PyErr, t: Option<f64>) {
        if self.failed.is_none() {
            self.failed = Some(Failed {
                error,
                t,
                step: self.steps,
            });
        }
    }

    fn call(&self, t: f64, x: &[f64], v: &[f64], ag: f64) -> PyResult<f64> {
        let state: Vec<f64> = x.iter().chain(v).copied().collect();
        let out = self
            .obj
            .call_method1("step", (t, state.into_pyarray(self.py), ag))?;
        if out.is_instance_of::<pyo3::types::PyBool>() {
            return Err(type_error(
                "the controller's step() result",
                "a number (A)",
                &out,
            ));
        }
        out.extract::<f64>()
            .map_err(|_| type_error("the controller's step() result", "a number (A)", &out))
    }
}

impl ExternalController for PyExternal<'_> {
    fn current(&mut self, t: f64, x: &[f64], v: &[f64], ag: f64) -> f64 {
        if self.failed.is_some() {
            return 0.0;
        }
        let r = if self.steps % SIGNAL_EVERY == SIGNAL_EVERY - 1 {
            self.py.check_signals().and_then(|_| self.call(t, x, v, ag))
        } else {
            self.call(t, x, v, ag)
        };
        let c = match r {
            Ok(c) => c,
            Err(e) => {
                self.fail(e, Some(t));
                0.0
            }
        };
        self.steps += 1;
        c
    }

    fn reset(&mut self) {
        self.steps = 0;
        if self.obj.hasattr("reset").unwrap_or(false) {
            if let Err(e) = self.obj.call_method0("reset") {
                self.fail(e, None);
            }
        }
    }

    fn halted(&self) -> bool {
        self.failed.is_some()
    }
}
