//! `clipped-optimal`: an LQR desired force, with the current switched on only when the
//! isolator force should grow in the direction of that force. The clipped-optimal law is
//! Dyke et al. (1996)'s for MR dampers; Opie and Yim (2011) used the same clipped structure
//! (with an H2/LQG primary and force feedback) on an MRE isolator, as cited in the
//! article's Introduction.
//!
//! Two variants ([`ClippedVariant`]):
//! - `classic` (Dyke et al. 1996): `I = I_hi · H((u_d − F_meas)·F_meas)`, with `u_d = −K z`
//!   the LQR force and `F_meas` the isolator force now. There is no force sensor in this
//!   loop, so `F_meas` is the model's force at the present (x, v) with the previous current
//!   (kept internally), plus the rolling resistance.
//! - `nearest-extreme` (the semi-active band variant): of the band's two ends `F(x, v, 0)`
//!   and `F(x, v, I_hi)` take the current whose force is nearer `u_d`. It differs from the
//!   classic law because the MRE current changes stiffness, so more current does not always
//!   mean a larger |F|.
//!
//! `I_hi` is `i_high_a` passed through the safety clamp.

use mre_model::{Btu, Isolator, Real, ShearBuilding};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::lqr::{lqr_design, LqrSettings};
use super::{current_in_range, state_vector, CLIPPED_OPTIMAL};
use crate::controller::{Command, Controller, Diagnostics, Measurement};

/// Which clipping rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClippedVariant {
    /// `I = I_hi·H((u_d − F_meas)·F_meas)` (Dyke et al. 1996).
    #[default]
    Classic,
    /// The band end (0 or `I_hi`) whose force is nearer `u_d`.
    NearestExtreme,
}

/// Settings of the clipped-optimal controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClippedOptimalSettings<T: Real> {
    /// The LQR design of the desired force.
    pub lqr: LqrSettings<T>,
    /// The "on" current (A). Default 6 A (I_max, DESIGN §2).
    pub i_high_a: T,
    /// The clipping rule. Default `classic`.
    pub variant: ClippedVariant,
}

impl<T: Real> Default for ClippedOptimalSettings<T> {
    fn default() -> Self {
        Self {
            lqr: LqrSettings::default(),
            i_high_a: mre_model::c(6.0),
            variant: ClippedVariant::Classic,
        }
    }
}

impl<T: Real> ClippedOptimalSettings<T> {
    /// Checks the LQR settings and `0 ≤ i_high_a ≤ i_max`.
    pub fn validate(&self, i_max: T) -> Result<(), BaselineError> {
        self.lqr.validate(CLIPPED_OPTIMAL)?;
        current_in_range(CLIPPED_OPTIMAL, "i_high_a", self.i_high_a, i_max)
    }
}

/// The clipped-optimal law.
#[derive(Debug, Clone, PartialEq)]
pub struct ClippedOptimal<T, const N: usize, const S: usize> {
    isolator: Isolator<T>,
    btu: Btu<T>,
    k: SVector<T, S>,
    force_limit: T,
    i_high: T,
    variant: ClippedVariant,
    i_prev: T,
}

/// Builds `clipped-optimal` (common constructor signature).
pub fn clipped_optimal<T: Real, const N: usize, const S: usize>(
    isolator: Isolator<T>,
    btu: Btu<T>,
    building: ShearBuilding<T, N>,
    ts: T,
    settings: &ClippedOptimalSettings<T>,
) -> Result<ClippedOptimal<T, N, S>, BaselineError> {
    settings.validate(isolator.limits().i_max)?;
    let d = lqr_design::<T, N, S>(&building, ts, &settings.lqr, CLIPPED_OPTIMAL)?;
    Ok(ClippedOptimal {
        isolator,
        btu,
        k: d.solution.k,
        force_limit: settings.lqr.force_limit_n,
        i_high: settings.i_high_a,
        variant: settings.variant,
        i_prev: T::zero(),
    })
}

impl<T: Real, const N: usize, const S: usize> ClippedOptimal<T, N, S> {
    /// LQR desired force (N) at a state, saturated at the force limit.
    pub fn desired(&self, s: &mre_model::State<T, N>) -> T {
        let u = -self.k.dot(&state_vector::<T, N, S>(s));
        u.max(-self.force_limit).min(self.force_limit)
    }

    /// Estimated present isolator force (N): model force with the previous current + BTU.
    pub fn force_estimate(&self, x: T, v: T) -> T {
        self.isolator.force(x, v, self.i_prev) + self.btu.force(v)
    }

    /// The previous commanded current (A).
    pub fn previous_current(&self) -> T {
        self.i_prev
    }

    /// The current (A, before the last clamp) the rule picks for desired force `ud` (N).
    pub fn rule(&self, x: T, v: T, ud: T) -> T {
        let i_hi = self.isolator.clamp_current(x, self.i_high);
        match self.variant {
            ClippedVariant::Classic => {
                let f = self.force_estimate(x, v);
                if (ud - f) * f > T::zero() {
                    i_hi
                } else {
                    T::zero()
                }
            }
            ClippedVariant::NearestExtreme => {
                let f_btu = self.btu.force(v);
                let e0 = (self.isolator.force(x, v, T::zero()) + f_btu - ud).abs();
                let e1 = (self.isolator.force(x, v, i_hi) + f_btu - ud).abs();
                if e1 < e0 {
                    i_hi
                } else {
                    T::zero()
                }
            }
        }
    }
}

impl<T: Real, const N: usize, const S: usize> Controller<T, N> for ClippedOptimal<T, N, S> {
    fn name(&self) -> &'static str {
        CLIPPED_OPTIMAL
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            self.i_prev = T::zero();
            return Command::safe();
        }
        let (x, v) = (m.state.x[0], m.state.v[0]);
        let ud = self.desired(&m.state);
        let want = self.rule(x, v, ud);
        let current = self.isolator.clamp_current(x, want);
        self.i_prev = current;
        Command {
            current,
            force_desired: Some(ud),
            diag: Diagnostics {
                clamped: want > T::zero() && current < self.i_high,
                ..Diagnostics::default()
            },
        }
    }

    fn reset(&mut self) {
        self.i_prev = T::zero();
    }
}
