//! Settings of the current-input nonlinear MPC (serde, documented defaults) and their checks.
//!
//! Every residual of the objective is a physical quantity divided by a reference scale and
//! multiplied by the square root of its weight, so a unit weight means "this quantity at its
//! reference scale costs 1 per horizon point".

use crate::mpc::{MpcError, Preview};

/// Horizon of the registered `nmpc` (steps of Ts): 20 steps = 100 ms, the MPC's default
/// horizon (DESIGN §5.1), about a third of the 0-A isolated mode (3.6 Hz).
pub const NMPC_HORIZON: usize = 20;

/// Most RK4 substeps per control period the prediction takes.
pub const MAX_SUBSTEPS: usize = 50;

/// Settings of [`crate::nmpc::Nmpc`] (DESIGN §13). All fields have defaults; unknown keys are
/// an error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NmpcSettings {
    /// Control period Ts (s); the run's period (the registry sets it). Default 5 ms (DESIGN §3).
    pub ts: f64,
    /// RK4 substeps per control period in the prediction: the plant's `dt = ts / substeps`.
    /// Default 5 (dt = 1 ms, DESIGN §3), so that the prediction is the plant's own integrator.
    pub substeps: usize,
    /// Reference absolute floor acceleration (m/s²). Default 1 m/s².
    pub accel_ref: f64,
    /// Weight of the absolute floor accelerations (every floor, every horizon point). Default 1.
    pub weight_accel: f64,
    /// Reference current change per control period (A). Default 1 A.
    pub rate_ref_a: f64,
    /// Weight of the current changes (continuity). Default 2 (chosen by `mre-sim tune nmpc
    /// --objective j1j2` on the tuning records, README "nmpc").
    pub weight_rate: f64,
    /// Reference current level (A). Default 6 A (the coil's maximum, DESIGN §2).
    pub current_ref_a: f64,
    /// Weight of the current level (coil energy; drives the idle current to 0). Default 1e-3.
    pub weight_current: f64,
    /// Isolator stroke (m) beyond which the soft stroke bound costs. Default 5 mm (the edge of
    /// the identification envelope, DESIGN §2; chosen over 8 mm by `mre-sim tune nmpc`).
    pub stroke_soft_m: f64,
    /// Reference stroke excess (m). Default 1 mm.
    pub stroke_ref_m: f64,
    /// Weight of the stroke excess over `stroke_soft_m`. Default 10 (chosen by `mre-sim tune`).
    pub weight_stroke: f64,
    /// Largest current change per control period (A). Default 6 A (no limit: the coil's range).
    pub du_max_a: f64,
    /// Ground acceleration over the horizon: `hold` the last measured value (default) or `zero`.
    pub preview: Preview,
    /// Cap on the QP's active-set changes; 0: the solver's default `3·(2N − 1)`.
    pub max_iter: u32,
}

impl Default for NmpcSettings {
    fn default() -> Self {
        Self {
            ts: 5e-3,
            substeps: 5,
            accel_ref: 1.0,
            weight_accel: 1.0,
            rate_ref_a: 1.0,
            weight_rate: 2.0,
            current_ref_a: 6.0,
            weight_current: 1e-3,
            stroke_soft_m: 5e-3,
            stroke_ref_m: 1e-3,
            weight_stroke: 10.0,
            du_max_a: 6.0,
            preview: Preview::Hold,
            max_iter: 0,
        }
    }
}

impl NmpcSettings {
    /// Checks every field: periods, references and `du_max_a` finite and > 0, weights finite
    /// and ≥ 0 with `weight_current > 0` (it keeps the Hessian positive definite), the stroke
    /// bound finite and ≥ 0, `1 ≤ substeps ≤ MAX_SUBSTEPS`.
    pub fn validate(&self) -> Result<(), MpcError> {
        for (what, value) in [
            ("nmpc ts (s)", self.ts),
            ("nmpc accel_ref (m/s²)", self.accel_ref),
            ("nmpc rate_ref_a (A)", self.rate_ref_a),
            ("nmpc current_ref_a (A)", self.current_ref_a),
            ("nmpc stroke_ref_m (m)", self.stroke_ref_m),
            ("nmpc du_max_a (A)", self.du_max_a),
            ("nmpc weight_current", self.weight_current),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MpcError::NotPositive { what, value });
            }
        }
        for (what, value) in [
            ("nmpc weight_accel", self.weight_accel),
            ("nmpc weight_rate", self.weight_rate),
            ("nmpc weight_stroke", self.weight_stroke),
            ("nmpc stroke_soft_m (m)", self.stroke_soft_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MpcError::Negative { what, value });
            }
        }
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(MpcError::NotPositive {
                what: "nmpc substeps (1 to 50)",
                value: self.substeps as f64,
            });
        }
        Ok(())
    }
}
