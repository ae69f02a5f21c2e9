//! Intensity-scheduled weights: the current-rate weight of the nonlinear MPC scaled by a
//! causal running estimate of the ground intensity.
//!
//! The acceleration terms of the objective grow with the square of the ground intensity while
//! the current terms do not, so one set of weights behaves differently at 0.1 g and 0.3 g.
//! The estimate is the decaying maximum of the measured `|a_g|`,
//! `e_k = max(|a_g,k|, e_{k−1}·e^{−Ts/τ})` (m/s², causal: only what was measured so far), and
//! the current-rate weight is multiplied by `(a_ref / clamp(e_k, a_ref/10, 10·a_ref))^p`; `p = 0`
//! is off. The current-level weight is left alone: scaling it too (measured, README "nmpc")
//! raised the idle current of Sylmar 360 at 0.3 g from 0.40 to 1.56 A, the level weight being
//! what brings the quiet tail to 0 A.

use mre_model::{c, Real};

/// The running intensity estimate and the weight scale it gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntensitySchedule<T> {
    /// `e^{−Ts/τ}` per control period.
    decay: T,
    /// Reference intensity `a_ref` (m/s²).
    reference: T,
    /// Exponent `p` (0: the scale is 1).
    power: T,
    /// The decaying maximum of `|a_g|` so far (m/s²).
    estimate: T,
}

impl<T: Real> IntensitySchedule<T> {
    /// The schedule for control period `ts_s` (s), decay time constant `tau_s` (s, > 0),
    /// reference intensity `reference` (m/s², > 0) and exponent `power`.
    pub fn new(ts_s: f64, tau_s: f64, reference: f64, power: f64) -> Self {
        Self {
            decay: c(nalgebra::ComplexField::exp(-ts_s / tau_s)),
            reference: c(reference),
            power: c(power),
            estimate: T::zero(),
        }
    }

    /// Whether the schedule changes the weights at all.
    pub fn is_on(&self) -> bool {
        self.power != T::zero()
    }

    /// Takes the measured ground acceleration `ag` (m/s²) of this period.
    pub fn update(&mut self, ag: T) {
        self.estimate = ag.abs().max(self.estimate * self.decay);
    }

    /// The estimate (m/s²).
    pub fn estimate(&self) -> T {
        self.estimate
    }

    /// The factor on the current-rate weight, `(a_ref / clamp(e, a_ref/10, 10·a_ref))^p`.
    pub fn scale(&self) -> T {
        if !self.is_on() {
            return T::one();
        }
        let ten = c::<T>(10.0);
        let e = self
            .estimate
            .max(self.reference / ten)
            .min(self.reference * ten);
        (self.reference / e).powf(self.power)
    }

    /// Forgets the estimate (a new run).
    pub fn reset(&mut self) {
        self.estimate = T::zero();
    }
}
