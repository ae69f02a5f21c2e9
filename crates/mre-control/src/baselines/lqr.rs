//! Discrete LQR design on the isolated structure's linear model, and the LQR primary law of
//! the two-stage structure of Gu et al. (2017) (LQR desired force → inverse model → current).
//!
//! Design model: `ShearBuilding::state_space(BaseCondition::Isolated)` (input `u` = the whole
//! isolator force on floor 1, N) discretised by zero-order hold at the control period `ts`.
//! Cost per step: the output cost of [`OutputWeights`] plus `w_force·(u/force_ref_n)²`; the
//! absolute accelerations feed the input through, hence the cross term `2 zᵀ n u` of the
//! Riccati equation (`n = Cᵀ W D`). The gain comes from [`solve_dare`], which checks the
//! residual and the closed-loop stability.
//!
//! With the default weights the gain asks for a soft isolator (rigid-body stiffness about
//! 14 kN/m against the device's 46.8 kN/m at 0 A), a force the semi-active device mostly
//! cannot make; where the stroke is large the inverse then raises the current to *lower*
//! the force (α(I) falls with current), so the isolator softens where it should stiffen.

use mre_model::{c, zoh, BaseCondition, Btu, Discrete, Isolator, Real, ShearBuilding};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::linalg::{solve_dare, DareSolution, DoublingOptions};
use super::weights::OutputWeights;
use super::{positive, state_vector, LQR_INVERSE};
use crate::controller::{Diagnostics, Measurement};
use crate::inverse::{AnalyticInverse, InverseModel};
use crate::two_stage::{PrimaryLaw, TwoStage};

/// Settings of the LQR design (shared by `lqr-inverse` and `clipped-optimal`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LqrSettings<T: Real> {
    /// Output weights and reference scales (same outputs as the MPC).
    pub weights: OutputWeights<T>,
    /// Reference isolator force (N). Default 200 N (about k0 × 4 mm).
    pub force_ref_n: T,
    /// Weight of the input force (–). Default 0.1.
    pub w_force: T,
    /// Saturation of the desired force, |u| ≤ this (N). Default 1000 N.
    pub force_limit_n: T,
    /// Largest number of doublings of the Riccati solver. Default 64.
    pub max_doublings: u32,
}

impl<T: Real> Default for LqrSettings<T> {
    fn default() -> Self {
        Self {
            weights: OutputWeights::default(),
            force_ref_n: c(200.0),
            w_force: c(0.1),
            force_limit_n: c(1000.0),
            max_doublings: 64,
        }
    }
}

impl<T: Real> LqrSettings<T> {
    /// Checks every field (references and limits > 0, weights ≥ 0, finite).
    pub fn validate(&self, controller: &'static str) -> Result<(), BaselineError> {
        self.weights.validate(controller)?;
        positive(controller, "force_ref_n", self.force_ref_n)?;
        super::non_negative(controller, "w_force", self.w_force)?;
        positive(controller, "force_limit_n", self.force_limit_n)?;
        if self.max_doublings == 0 {
            return Err(BaselineError::setting(
                controller,
                "max_doublings",
                "must be >= 1",
                T::zero(),
            ));
        }
        Ok(())
    }
}

/// A solved LQR design: the discrete model, the cost and the Riccati solution.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrDesign<T, const N: usize, const S: usize> {
    /// The ZOH model at the control period.
    pub model: Discrete<T, N, S>,
    /// State weight `Q`.
    pub q: nalgebra::SMatrix<T, S, S>,
    /// Cross weight `n`.
    pub n: SVector<T, S>,
    /// Input weight `r` (includes the acceleration feedthrough).
    pub r: T,
    /// Riccati solution and gain (`u = −k·z`).
    pub solution: DareSolution<T, S>,
}

/// Designs the discrete LQR for the isolated structure at period `ts` (s).
pub fn lqr_design<T: Real, const N: usize, const S: usize>(
    building: &ShearBuilding<T, N>,
    ts: T,
    settings: &LqrSettings<T>,
    controller: &'static str,
) -> Result<LqrDesign<T, N, S>, BaselineError> {
    settings.validate(controller)?;
    let ss = building.state_space::<S>(BaseCondition::Isolated)?;
    let model = zoh(&ss, ts)?;
    let cost = settings.weights.cost(&model.ca, &model.da);
    let r = cost.r + settings.w_force / (settings.force_ref_n * settings.force_ref_n);
    let opts = DoublingOptions {
        max_doublings: settings.max_doublings,
        ..DoublingOptions::default()
    };
    let solution = solve_dare(&model.ad, &model.bd, &cost.q, &cost.n, r, &opts)?;
    Ok(LqrDesign {
        model,
        q: cost.q,
        n: cost.n,
        r,
        solution,
    })
}

/// The LQR primary law: desired isolator force `u = sat(−k·z)` (N), full-state feedback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrLaw<T, const N: usize, const S: usize> {
    /// Gain row (N per unit of state).
    pub k: SVector<T, S>,
    /// Saturation of the desired force (N).
    pub force_limit: T,
}

impl<T: Real, const N: usize, const S: usize> LqrLaw<T, N, S> {
    /// The law of a solved design.
    pub fn from_design(d: &LqrDesign<T, N, S>, force_limit: T) -> Self {
        Self {
            k: d.solution.k,
            force_limit,
        }
    }

    /// Desired force (N) at a state, saturated.
    pub fn force(&self, s: &mre_model::State<T, N>) -> T {
        let z = state_vector::<T, N, S>(s);
        let u = -self.k.dot(&z);
        u.max(-self.force_limit).min(self.force_limit)
    }
}

impl<T: Real, const N: usize, const S: usize> PrimaryLaw<T, N> for LqrLaw<T, N, S> {
    fn desired_force(&mut self, m: &Measurement<T, N>) -> (T, Diagnostics) {
        (self.force(&m.state), Diagnostics::default())
    }

    fn reset(&mut self) {}
}

/// LQR primary law joined with any inverse model (e.g. the neural network), under `name`.
#[allow(clippy::too_many_arguments)]
pub fn lqr_with_inverse<T: Real, I: InverseModel<T>, const N: usize, const S: usize>(
    name: &'static str,
    inverse: I,
    btu: Btu<T>,
    building: ShearBuilding<T, N>,
    ts: T,
    settings: &LqrSettings<T>,
) -> Result<TwoStage<LqrLaw<T, N, S>, I, T>, BaselineError> {
    let d = lqr_design::<T, N, S>(&building, ts, settings, name)?;
    let law = LqrLaw::from_design(&d, settings.force_limit_n);
    Ok(TwoStage::new(name, law, inverse, btu))
}

/// `lqr-inverse`: LQR desired force + the analytic inverse of the isolator model
/// (Gu et al. 2017's two-stage structure; they used a GRNN inverse, here the closed form).
pub fn lqr_inverse<T: Real, const N: usize, const S: usize>(
    isolator: Isolator<T>,
    btu: Btu<T>,
    building: ShearBuilding<T, N>,
    ts: T,
    settings: &LqrSettings<T>,
) -> Result<TwoStage<LqrLaw<T, N, S>, AnalyticInverse<T>, T>, BaselineError> {
    lqr_with_inverse(
        LQR_INVERSE,
        AnalyticInverse::new(isolator),
        btu,
        building,
        ts,
        settings,
    )
}
