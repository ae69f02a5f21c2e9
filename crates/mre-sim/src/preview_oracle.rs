//! The preview-oracle study path (`mre-sim run|suite --preview-oracle`): nmpc handed the TRUE
//! future ground acceleration over its horizon before every step, from the record the
//! simulation integrates (linearly interpolated, as the plant's own RK4 stages read it).
//!
//! A study, not a controller anyone could deploy (no sensor sees the ground motion ahead): it
//! separates what the forecast of the ground motion costs nmpc from what its horizon and
//! objective cost it. Every other controller is refused with an error naming it.

use mre_control::{Command, Controller, Measurement};

use crate::error::{Error, Result};
use crate::record::GroundMotion;

/// The flag's name, for errors.
pub const FLAG: &str = "--preview-oracle";

/// The refusal of a controller that does not take the preview (every one but nmpc).
pub fn refusal(controller: &str) -> Error {
    Error::Input(format!(
        "{FLAG} hands nmpc the true future ground acceleration; controller `{controller}` does \
         not take a ground preview (use --controller nmpc / --controllers nmpc, or drop \
         {FLAG})"
    ))
}

/// Refuses every controller name but nmpc's.
pub fn check_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<()> {
    match names.into_iter().find(|n| *n != mre_control::nmpc::NMPC) {
        Some(n) => Err(refusal(n)),
        None => Ok(()),
    }
}

/// `inner` with the record's future handed to it before each of its steps.
pub struct Oracle<'a, const N: usize> {
    inner: &'a mut dyn Controller<f64, N>,
    record: &'a GroundMotion,
}

impl<'a, const N: usize> Oracle<'a, N> {
    /// Wraps `inner` for `record`, or gives it back when it does not take a preview (the
    /// constant-current sweep of a suite, the fixed base: they need none; the controllers a
    /// user names are refused before, by [`check_names`]).
    pub fn wrap(
        inner: &'a mut dyn Controller<f64, N>,
        record: &'a GroundMotion,
    ) -> std::result::Result<Self, &'a mut dyn Controller<f64, N>> {
        let takes = inner.preview_ground(&|_| 0.0);
        inner.reset();
        if takes {
            Ok(Self { inner, record })
        } else {
            Err(inner)
        }
    }
}

impl<const N: usize> Controller<f64, N> for Oracle<'_, N> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn step(&mut self, m: &Measurement<f64, N>) -> Command<f64> {
        let (rec, t) = (self.record, m.t);
        self.inner.preview_ground(&|tau| rec.accel_at(t + tau));
        self.inner.step(m)
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn halted(&self) -> bool {
        self.inner.halted()
    }
}
