//! The preview oracle of a host study (`mre-sim run|suite --preview-oracle`): the TRUE future
//! ground acceleration at every RK4 stage of the prediction, handed to the controller before
//! each step by the simulation, which knows the whole record.
//!
//! This is not a controller anyone could deploy: no sensor measures the ground motion ahead.
//! It answers one question: how much of nmpc's peak (J1) miss comes from the forecast of the
//! ground motion, and how much from the horizon and the objective. With the oracle and no
//! model mismatch the prediction is the plant's own RK4 trajectory.
//!
//! The buffer holds the ground acceleration at every half prediction substep of the horizon,
//! `2·N·substeps + 1` values, allocated once at construction; filling it and reading it
//! allocate nothing.

use mre_model::{c, Real};

/// The true ground acceleration over the horizon at half-substep spacing, armed for one step.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundOracle<T> {
    /// `a_g(t_0 + i·dt/2)` (m/s²), `i = 0 … 2·N·substeps`.
    values: Vec<T>,
    /// Half a prediction substep (s).
    half_dt: T,
    /// Whether `values` are those of the coming step (cleared after it).
    armed: bool,
}

impl<T: Real> GroundOracle<T> {
    /// The buffer for a horizon of `n` periods of `substeps` RK4 steps each, `ts` (s) per
    /// period.
    pub fn new(n: usize, substeps: usize, ts: f64) -> Self {
        let substeps = substeps.max(1);
        Self {
            values: vec![T::zero(); 2 * n * substeps + 1],
            half_dt: c(0.5 * ts / substeps as f64),
            armed: false,
        }
    }

    /// Fills the buffer from `ahead(τ)`, the ground acceleration (m/s²) `τ` s after the coming
    /// step's measurement, and arms it for that step.
    pub fn fill(&mut self, ahead: &dyn Fn(T) -> T) {
        let h = self.half_dt;
        for (i, v) in self.values.iter_mut().enumerate() {
            *v = ahead(h * c::<T>(i as f64));
        }
        self.armed = true;
    }

    /// The armed buffer, if any.
    pub fn armed(&self) -> Option<&[T]> {
        self.armed.then_some(self.values.as_slice())
    }

    /// Ends the step the buffer was filled for.
    pub fn disarm(&mut self) {
        self.armed = false;
    }
}
