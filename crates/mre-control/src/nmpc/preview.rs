//! What the nonlinear MPC's prediction assumes for the ground acceleration over its horizon.
//!
//! The measured ground acceleration `a_g(t_0)` is all the controller knows of the future
//! ground motion. Three assumptions: held (`hold`, the default), zero (`zero`), or held and
//! decaying to zero with a time constant τ (`decay`: `a_g(t_0 + t) = a_g(t_0)·e^{−t/τ}`), a
//! middle ground between the two for a ground motion whose sign changes every few tenths of a
//! second.

use mre_model::{c, Real};

/// The ground-acceleration preview of [`crate::nmpc::Nmpc`] (TOML `preview = "hold"`,
/// `"zero"` or `"decay"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NmpcPreview {
    /// Future ground acceleration zero.
    Zero,
    /// The last measured ground acceleration held over the horizon.
    Hold,
    /// The last measured ground acceleration decaying with the time constant `preview_tau_s`.
    Decay,
}

/// The preview in the controller's float type: the ground acceleration at every RK4 stage
/// of the prediction, from the measured one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewModel<T> {
    kind: NmpcPreview,
    /// `e^{−(dt/2)/τ}`: the decay over half a prediction substep (1 without decay).
    half_step: T,
    /// Substeps per control period.
    substeps: usize,
}

impl<T: Real> PreviewModel<T> {
    /// The preview `kind` for a prediction of `substeps` RK4 steps per control period `ts`
    /// (s), with the decay time constant `tau_s` (s, > 0; used only by `Decay`).
    pub fn new(kind: NmpcPreview, tau_s: f64, ts: f64, substeps: usize) -> Self {
        let substeps = substeps.max(1);
        let half_step = match kind {
            NmpcPreview::Decay => {
                nalgebra::ComplexField::exp(-(0.5 * ts / substeps as f64) / tau_s)
            }
            _ => 1.0,
        };
        Self {
            kind,
            half_step: c(half_step),
            substeps,
        }
    }

    /// The RK4 triple `[a(t), a(t + dt/2), a(t + dt)]` (m/s²) of substep `s` of period `j`
    /// for the measured ground acceleration `ag` (m/s²) at the horizon's start.
    #[inline]
    pub fn triple(&self, ag: T, j: usize, s: usize) -> [T; 3] {
        match self.kind {
            NmpcPreview::Hold => [ag; 3],
            NmpcPreview::Zero => [T::zero(); 3],
            NmpcPreview::Decay => {
                // Half-substeps elapsed since the horizon's start.
                let n = (2 * (j * self.substeps + s)) as i32;
                let a0 = ag * self.half_step.powi(n);
                let a1 = a0 * self.half_step;
                [a0, a1, a1 * self.half_step]
            }
        }
    }
}
