//! The quadratic cost on the physical outputs of the isolated structure, shared by the LQR
//! (clipped-optimal, LQR + inverse) and Lyapunov designs.
//!
//! The outputs are those of the MPC (DESIGN §5.1): the floor-1 deflection `x_r1`, the drifts
//! `x_ri − x_r,i−1` (i ≥ 2), the floor-1 velocity `ẋ_r1` and the velocity differences
//! `ẋ_ri − ẋ_r,i−1`, and the absolute floor accelerations `a = C_a z + D_a u`. Each output is
//! divided by a reference scale (the size regarded as "one unit of bad"), so a weight of 1 on
//! every group makes them count alike whatever their units:
//! `J = Σ w_g Σ_{y ∈ g} (y / y_ref,g)²`. The acceleration group has a direct feedthrough of the
//! input, so the cost has a cross term `2 zᵀ n u` (`n = Σ w c d`) and adds `Σ w d²` to the
//! input weight.

use mre_model::{c, Real};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::positive;

/// Weights and reference scales of the output cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OutputWeights<T: Real> {
    /// Reference isolator deflection (m). Default 5e-3 m, the identification envelope (DESIGN §2).
    pub deflection_ref_m: T,
    /// Reference inter-storey drift (m). Default 1e-3 m.
    pub drift_ref_m: T,
    /// Reference relative velocity and velocity difference (m/s). Default 0.1 m/s.
    pub velocity_ref_m_s: T,
    /// Reference absolute floor acceleration (m/s²). Default 3 m/s² (about El Centro's PGA).
    pub accel_ref_m_s2: T,
    /// Weight of the floor-1 deflection (–). Default 1.
    pub w_deflection: T,
    /// Weight of each drift (–). Default 1.
    pub w_drift: T,
    /// Weight of each velocity term (–). Default 0.1.
    pub w_velocity: T,
    /// Weight of each absolute acceleration (–). Default 1.
    pub w_accel: T,
}

impl<T: Real> Default for OutputWeights<T> {
    fn default() -> Self {
        Self {
            deflection_ref_m: c(5e-3),
            drift_ref_m: c(1e-3),
            velocity_ref_m_s: c(0.1),
            accel_ref_m_s2: c(3.0),
            w_deflection: c(1.0),
            w_drift: c(1.0),
            w_velocity: c(0.1),
            w_accel: c(1.0),
        }
    }
}

/// The cost `zᵀQz + 2zᵀn·u + r·u²` of the outputs (before any input weight of its own).
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticCost<T, const S: usize> {
    /// State weight `Q` (symmetric, positive semidefinite).
    pub q: SMatrix<T, S, S>,
    /// Cross term `n`.
    pub n: SVector<T, S>,
    /// Input weight from the feedthrough, `Σ w d²` (1/N² units of the normalised cost).
    pub r: T,
}

impl<T: Real> OutputWeights<T> {
    /// Checks: references > 0, weights ≥ 0, all finite, and the deflection weight > 0 (the
    /// isolated structure floats freely: without it nothing holds the cabinet over its base).
    pub fn validate(&self, controller: &'static str) -> Result<(), BaselineError> {
        positive(controller, "deflection_ref_m", self.deflection_ref_m)?;
        positive(controller, "drift_ref_m", self.drift_ref_m)?;
        positive(controller, "velocity_ref_m_s", self.velocity_ref_m_s)?;
        positive(controller, "accel_ref_m_s2", self.accel_ref_m_s2)?;
        positive(controller, "w_deflection", self.w_deflection)?;
        super::non_negative(controller, "w_drift", self.w_drift)?;
        super::non_negative(controller, "w_velocity", self.w_velocity)?;
        super::non_negative(controller, "w_accel", self.w_accel)?;
        Ok(())
    }

    /// The cost for accelerations `a = ca·z + da·u` of an `N`-floor model, state size `S = 2N`.
    pub fn cost<const N: usize, const S: usize>(
        &self,
        ca: &SMatrix<T, N, S>,
        da: &SVector<T, N>,
    ) -> QuadraticCost<T, S> {
        let mut q = SMatrix::<T, S, S>::zeros();
        let mut n = SVector::<T, S>::zeros();
        let mut r = T::zero();
        let mut add = |row: &SVector<T, S>, d: T, w: T| {
            q += row * row.transpose() * w;
            n += row * (d * w);
            r += d * d * w;
        };
        let wx = self.w_deflection / (self.deflection_ref_m * self.deflection_ref_m);
        let wd = self.w_drift / (self.drift_ref_m * self.drift_ref_m);
        let wv = self.w_velocity / (self.velocity_ref_m_s * self.velocity_ref_m_s);
        let wa = self.w_accel / (self.accel_ref_m_s2 * self.accel_ref_m_s2);
        for i in 0..N.min(S / 2) {
            // Displacement group: x_r1, then drifts.
            let mut row = SVector::<T, S>::zeros();
            row[i] = T::one();
            if i > 0 {
                row[i - 1] = -T::one();
            }
            add(&row, T::zero(), if i == 0 { wx } else { wd });
            // Velocity group: ẋ_r1, then velocity differences.
            let mut row = SVector::<T, S>::zeros();
            row[N + i] = T::one();
            if i > 0 {
                row[N + i - 1] = -T::one();
            }
            add(&row, T::zero(), wv);
            // Absolute accelerations.
            let row: SVector<T, S> = ca.row(i).transpose();
            add(&row, da[i], wa);
        }
        QuadraticCost {
            q: (q + q.transpose()) * c::<T>(0.5),
            n,
            r,
        }
    }
}
