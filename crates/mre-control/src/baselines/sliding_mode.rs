//! `sliding-mode`: a sliding-mode primary law on the floor-1 motion joined with the analytic
//! inverse of the isolator model (Nguyen et al. 2018b, as cited in the article's
//! Introduction: a robust sliding-mode primary controller and an analytic inverse).
//!
//! Sliding variable `s = ẋ_r1 + λ·x_r1` (m/s): on `s = 0` the isolator deflection decays as
//! `e^{−λt}`. Floor 1 obeys `m1 ẍ_r1 = −m1 a_g − u + F_s,2` (DESIGN §3, `u` the isolator
//! force), so `ṡ = −a_g + (F_s,2 − u)/m1 + λ ẋ_r1`. The equivalent control (ṡ = 0 on the
//! linear model) is `u_eq = F_s,2 + m1 (λ ẋ_r1 − a_g)`, with the measured `a_g` (or 0 when
//! `use_ground_accel` is off), and the switching term `m1 η sat(s/φ)` gives
//! `ṡ = −η sat(s/φ)`: `|s|` falls at `η` m/s² outside the boundary layer `|s| ≤ φ` and
//! decays with time constant `φ/η` inside it, which replaces the chattering of `sgn(s)`.
//! The desired force is saturated at `force_limit_n`; the inverse then takes the nearest
//! force the isolator can make.

use mre_model::{c, Btu, Isolator, Real, ShearBuilding, State};
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::{positive, SLIDING_MODE};
use crate::controller::{Diagnostics, Measurement};
use crate::inverse::AnalyticInverse;
use crate::two_stage::{PrimaryLaw, TwoStage};

/// Settings of the sliding-mode law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlidingModeSettings<T: Real> {
    /// Surface slope λ (1/s): `s = ẋ_r1 + λ x_r1`. Default 20 1/s (3.2 Hz, near the isolator mode).
    pub lambda_1_s: T,
    /// Switching gain η (m/s²). Default 2 m/s².
    pub eta_m_s2: T,
    /// Boundary-layer half-width φ (m/s). Default 0.02 m/s.
    pub boundary_m_s: T,
    /// Use the measured ground acceleration in the equivalent control. Default true.
    pub use_ground_accel: bool,
    /// Saturation of the desired force, |u| ≤ this (N). Default 1000 N.
    pub force_limit_n: T,
}

impl<T: Real> Default for SlidingModeSettings<T> {
    fn default() -> Self {
        Self {
            lambda_1_s: c(20.0),
            eta_m_s2: c(2.0),
            boundary_m_s: c(0.02),
            use_ground_accel: true,
            force_limit_n: c(1000.0),
        }
    }
}

impl<T: Real> SlidingModeSettings<T> {
    /// Checks that λ, η, φ and the force limit are finite and > 0.
    pub fn validate(&self) -> Result<(), BaselineError> {
        positive(SLIDING_MODE, "lambda_1_s", self.lambda_1_s)?;
        positive(SLIDING_MODE, "eta_m_s2", self.eta_m_s2)?;
        positive(SLIDING_MODE, "boundary_m_s", self.boundary_m_s)?;
        positive(SLIDING_MODE, "force_limit_n", self.force_limit_n)
    }
}

/// The sliding-mode primary law (desired isolator force, N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeLaw<T: Real, const N: usize> {
    building: ShearBuilding<T, N>,
    settings: SlidingModeSettings<T>,
}

impl<T: Real, const N: usize> SlidingModeLaw<T, N> {
    /// The law for a building, with validated settings.
    pub fn new(
        building: ShearBuilding<T, N>,
        settings: &SlidingModeSettings<T>,
    ) -> Result<Self, BaselineError> {
        settings.validate()?;
        Ok(Self {
            building,
            settings: *settings,
        })
    }

    /// Sliding variable `s = ẋ_r1 + λ x_r1` (m/s).
    pub fn sliding_variable(&self, s: &State<T, N>) -> T {
        s.v[0] + self.settings.lambda_1_s * s.x[0]
    }

    /// Desired isolator force (N) at a state under measured ground acceleration `ag` (m/s²).
    pub fn force(&self, s: &State<T, N>, ag: T) -> T {
        let st = &self.settings;
        let m1 = self.building.masses()[0];
        let fs2 = if N > 1 {
            self.building.stiffnesses()[1] * (s.x[1] - s.x[0])
                + self.building.dampings()[1] * (s.v[1] - s.v[0])
        } else {
            T::zero()
        };
        let ag = if st.use_ground_accel { ag } else { T::zero() };
        let u_eq = fs2 + m1 * (st.lambda_1_s * s.v[0] - ag);
        let sat = (self.sliding_variable(s) / st.boundary_m_s)
            .max(-T::one())
            .min(T::one());
        let u = u_eq + m1 * st.eta_m_s2 * sat;
        u.max(-st.force_limit_n).min(st.force_limit_n)
    }
}

impl<T: Real, const N: usize> PrimaryLaw<T, N> for SlidingModeLaw<T, N> {
    fn desired_force(&mut self, m: &Measurement<T, N>) -> (T, Diagnostics) {
        (self.force(&m.state, m.ag), Diagnostics::default())
    }

    fn reset(&mut self) {}
}

/// Builds `sliding-mode`: the law + the analytic inverse + the safety clamp (common
/// constructor signature; `ts` is unused, the law is static).
pub fn sliding_mode<T: Real, const N: usize>(
    isolator: Isolator<T>,
    btu: Btu<T>,
    building: ShearBuilding<T, N>,
    _ts: T,
    settings: &SlidingModeSettings<T>,
) -> Result<TwoStage<SlidingModeLaw<T, N>, AnalyticInverse<T>, T>, BaselineError> {
    let law = SlidingModeLaw::new(building, settings)?;
    Ok(TwoStage::new(
        SLIDING_MODE,
        law,
        AnalyticInverse::new(isolator),
        btu,
    ))
}
