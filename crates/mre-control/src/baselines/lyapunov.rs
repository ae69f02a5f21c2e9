//! `lyapunov`: Lyapunov-function bang-bang control of the coil current (Behrooz et al.
//! 2014a, 2014b, as cited in the article's Introduction; the form follows the Lyapunov law
//! for semi-active devices of Leitmann and of Jansen and Dyke).
//!
//! # Derivation
//!
//! The isolated structure is `ż = A z + b F(x, v, I) + e a_g`, with `A` the free-floating
//! model (`BaseCondition::Isolated`, no isolator), `b` the isolator force's column
//! (`b_{N+1} = −1/m1`) and `F = F_MRE + F_BTU` the whole isolator force. The free-floating
//! `A` has a rigid-body mode, so the Lyapunov function is built on the *reference* linear
//! model `A0 = A + b k0ᵀ`, `k0·z = k0·x_r1 + σ0·ẋ_r1` (the zero-current linear isolator,
//! DESIGN §2), which is stable. `P` solves `A0ᵀP + PA0 = −Q` with `Q` the output cost of
//! [`OutputWeights`] evaluated on `A0` (displacements, drifts, velocities and the absolute
//! accelerations `(C_a + D_a k0ᵀ) z`). Not the LQR Riccati solution: the Lyapunov law needs
//! no force model of its own, and `P` then measures the response of the passive-off system.
//!
//! With `V = ½ zᵀPz`, along the true dynamics
//!
//! ```text
//! V̇ = zᵀP (A z + e a_g) + zᵀP b · F(x, v, I)
//! ```
//!
//! and only the last term depends on the current. Over the two extremes `I ∈ {0, I_hi}`
//! (`I_hi = I_safe`-clamped `i_high_a`) the difference is
//! `V̇(I_hi) − V̇(0) = zᵀPb · ΔF`, `ΔF = F(x, v, I_hi) − F(x, v, 0)` (the BTU term cancels),
//! so the most negative `V̇` is obtained with
//!
//! ```text
//! I = I_hi · H(−zᵀPb · ΔF)
//! ```
//!
//! (H the Heaviside step, 0 at a tie). `ΔF` is the exact change of the model force with the
//! current at the present (x, v): its sign is that of `∂F/∂I` when F is monotone in I, and it
//! stays right where it is not (α(I) falls with current, so at large strokes more current can
//! lower the force).

use mre_model::{BaseCondition, Btu, Isolator, Real, ShearBuilding};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::linalg::{solve_lyapunov, DoublingOptions};
use super::weights::OutputWeights;
use super::{current_in_range, state_vector, LYAPUNOV};
use crate::controller::{Command, Controller, Diagnostics, Measurement};

/// Settings of the Lyapunov bang-bang controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LyapunovSettings<T: Real> {
    /// The weights defining `Q` (same outputs as the MPC, see [`OutputWeights`]).
    pub weights: OutputWeights<T>,
    /// The "on" current (A). Default 6 A (I_max, DESIGN §2).
    pub i_high_a: T,
}

impl<T: Real> Default for LyapunovSettings<T> {
    fn default() -> Self {
        Self {
            weights: OutputWeights::default(),
            i_high_a: mre_model::c(6.0),
        }
    }
}

impl<T: Real> LyapunovSettings<T> {
    /// Checks the weights and `0 ≤ i_high_a ≤ i_max`.
    pub fn validate(&self, i_max: T) -> Result<(), BaselineError> {
        self.weights.validate(LYAPUNOV)?;
        current_in_range(LYAPUNOV, "i_high_a", self.i_high_a, i_max)
    }
}

/// The Lyapunov bang-bang law.
#[derive(Debug, Clone, PartialEq)]
pub struct Lyapunov<T, const N: usize, const S: usize> {
    isolator: Isolator<T>,
    p: SMatrix<T, S, S>,
    pb: SVector<T, S>,
    i_high: T,
    residual: T,
}

/// Builds `lyapunov` (common constructor signature; `ts` is unused, the law is static).
pub fn lyapunov<T: Real, const N: usize, const S: usize>(
    isolator: Isolator<T>,
    _btu: Btu<T>,
    building: ShearBuilding<T, N>,
    _ts: T,
    settings: &LyapunovSettings<T>,
) -> Result<Lyapunov<T, N, S>, BaselineError> {
    settings.validate(isolator.limits().i_max)?;
    let ss = building.state_space::<S>(BaseCondition::Isolated)?;
    let p_iso = isolator.params();
    let mut k0 = SVector::<T, S>::zeros();
    k0[0] = p_iso.k0;
    k0[N] = p_iso.sigma0;
    let a0 = ss.a + ss.b * k0.transpose();
    let ca0 = ss.ca + ss.da * k0.transpose();
    let cost = settings.weights.cost(&ca0, &SVector::<T, N>::zeros());
    let (p, residual) = solve_lyapunov(&a0, &cost.q, &DoublingOptions::default())?;
    let pb = p * ss.b;
    Ok(Lyapunov {
        isolator,
        p,
        pb,
        i_high: settings.i_high_a,
        residual,
    })
}

impl<T: Real, const N: usize, const S: usize> Lyapunov<T, N, S> {
    /// The Lyapunov matrix `P` (V = ½ zᵀPz).
    pub fn p(&self) -> &SMatrix<T, S, S> {
        &self.p
    }

    /// Relative residual of the Lyapunov equation at construction.
    pub fn residual(&self) -> T {
        self.residual
    }

    /// The current the law picks (A) at a finite state: `I_hi·H(−zᵀPb·ΔF)`.
    pub fn choose(&self, s: &mre_model::State<T, N>) -> T {
        let z = state_vector::<T, N, S>(s);
        let (x, v) = (s.x[0], s.v[0]);
        let i_hi = self.isolator.clamp_current(x, self.i_high);
        let df = self.isolator.force(x, v, i_hi) - self.isolator.force(x, v, T::zero());
        if z.dot(&self.pb) * df < T::zero() {
            i_hi
        } else {
            T::zero()
        }
    }
}

impl<T: Real, const N: usize, const S: usize> Controller<T, N> for Lyapunov<T, N, S> {
    fn name(&self) -> &'static str {
        LYAPUNOV
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        let want = self.choose(&m.state);
        let current = self.isolator.clamp_current(m.state.x[0], want);
        let on = self.i_high > T::zero() && want > T::zero();
        Command {
            current,
            force_desired: None,
            diag: Diagnostics {
                clamped: on && current < self.i_high,
                ..Diagnostics::default()
            },
        }
    }

    fn reset(&mut self) {}
}
