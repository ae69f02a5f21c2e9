//! Settings of the nonlinear MPC on the planar model (`[controllers.planar_nmpc]`, serde,
//! documented defaults) and their checks.
//!
//! The objective's terms mean what the 1-D nmpc's mean (DESIGN §13, `crate::nmpc::settings`):
//! every residual is a physical quantity over a reference scale times the square root of its
//! weight. Where a key shares a name with `[controllers.nmpc]` its default is the 1-D nmpc's.

use crate::mpc::MpcError;
use crate::nmpc::NmpcPreview;

/// Most RK4 substeps per control period the planar prediction takes.
pub const PLANAR_NMPC_MAX_SUBSTEPS: usize = 20;

/// Settings of [`super::nmpc::PlanarNmpc`]. All fields have defaults; unknown keys are errors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanarNmpcSettings {
    /// Control period Ts (s); the run's period (the registry sets it). Default 5 ms.
    pub ts: f64,
    /// RK4 substeps per control period in the prediction (`dt = ts / substeps`). Default 5
    /// (dt = 1 ms, the planar plant's own step, DESIGN §3).
    pub substeps: usize,
    /// Reference absolute floor acceleration (m/s²). Default 1 m/s² (the 1-D nmpc's).
    pub accel_ref: f64,
    /// Weight of each floor's absolute centre accelerations in x and in y (every horizon
    /// point). Default 1 (the 1-D nmpc's).
    pub weight_accel: f64,
    /// Weight of each floor's corner yaw acceleration `r_c·θ̈` (`r_c` the centre-to-corner
    /// distance, 0.583 m on the reference plan), on `accel_ref`. Default 1: a corner's yaw
    /// part weighed like the centre's translation.
    pub weight_yaw: f64,
    /// Reference current change per control period (A). Default 1 A.
    pub rate_ref_a: f64,
    /// Weight of each pad's current changes. Default 2 (the 1-D nmpc's).
    pub weight_rate: f64,
    /// Reference current level (A). Default 6 A.
    pub current_ref_a: f64,
    /// Weight of each pad's current level (> 0: keeps the Hessian positive definite).
    /// Default 0.1 (the 1-D nmpc's).
    pub weight_current: f64,
    /// Pad stroke `|u_k|` (m) beyond which the soft stroke bound costs. Default 5 mm.
    pub stroke_soft_m: f64,
    /// Reference stroke excess (m). Default 1 mm.
    pub stroke_ref_m: f64,
    /// Weight of each pad's stroke excess over `stroke_soft_m`. Default 10 (the 1-D nmpc's).
    pub weight_stroke: f64,
    /// Largest current change per control period of each pad (A). Default 6 A (no limit).
    pub du_max_a: f64,
    /// Ground acceleration over the horizon (both components alike): `hold` the last
    /// measured value (default), `zero`, or `decay` (see [`crate::nmpc::preview`]).
    pub preview: NmpcPreview,
    /// Time constant (s) of the `decay` preview. Default 0.1 s.
    pub preview_tau_s: f64,
    /// Cap on the QP's active-set changes; 0: the solver's default `3·(2M − 1)`.
    pub max_iter: u32,
    /// Weight of the smooth peak surrogate over every costed acceleration residual
    /// ([`crate::nmpc::cost`]). Default 2: chosen on the tuning pairs (Corralitos, Sylmar;
    /// 0.1–0.3 g) by the lowest mean of the J1 corner and peak θ ratios among 13 settings of
    /// `weight_yaw` (0, 1, 5, 20), `weight_stroke` (0, 1, 10, 100), `weight_rate` (0.5, 2),
    /// `weight_current` (0.01, 0.1), `preview` (hold, zero) and `weight_peak` (0, 2, 4)
    /// (README "The nonlinear MPC on the planar model").
    pub weight_peak: f64,
    /// The surrogate's exponent `p` (even, 2 to 64). Default 8.
    pub peak_power: u32,
}

impl Default for PlanarNmpcSettings {
    fn default() -> Self {
        Self {
            ts: 5e-3,
            substeps: 5,
            accel_ref: 1.0,
            weight_accel: 1.0,
            weight_yaw: 1.0,
            rate_ref_a: 1.0,
            weight_rate: 2.0,
            current_ref_a: 6.0,
            weight_current: 0.1,
            stroke_soft_m: 5e-3,
            stroke_ref_m: 1e-3,
            weight_stroke: 10.0,
            du_max_a: 6.0,
            preview: NmpcPreview::Hold,
            preview_tau_s: 0.1,
            max_iter: 0,
            weight_peak: 2.0,
            peak_power: 8,
        }
    }
}

impl PlanarNmpcSettings {
    /// Checks every field: periods, references, `du_max_a`, `weight_current` and
    /// `preview_tau_s` finite and > 0; the other weights and the stroke bound finite and
    /// ≥ 0; `1 ≤ substeps ≤ 20`; `peak_power` even in 2–64. Errors name the key.
    pub fn validate(&self) -> Result<(), MpcError> {
        for (what, value) in [
            ("planar_nmpc ts (s)", self.ts),
            ("planar_nmpc accel_ref (m/s²)", self.accel_ref),
            ("planar_nmpc rate_ref_a (A)", self.rate_ref_a),
            ("planar_nmpc current_ref_a (A)", self.current_ref_a),
            ("planar_nmpc stroke_ref_m (m)", self.stroke_ref_m),
            ("planar_nmpc du_max_a (A)", self.du_max_a),
            ("planar_nmpc weight_current", self.weight_current),
            ("planar_nmpc preview_tau_s (s)", self.preview_tau_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MpcError::NotPositive { what, value });
            }
        }
        for (what, value) in [
            ("planar_nmpc weight_accel", self.weight_accel),
            ("planar_nmpc weight_yaw", self.weight_yaw),
            ("planar_nmpc weight_rate", self.weight_rate),
            ("planar_nmpc weight_stroke", self.weight_stroke),
            ("planar_nmpc stroke_soft_m (m)", self.stroke_soft_m),
            ("planar_nmpc weight_peak", self.weight_peak),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MpcError::Negative { what, value });
            }
        }
        if matches!(self.preview, NmpcPreview::Slope | NmpcPreview::Oscillator) {
            return Err(MpcError::Unsupported(
                "planar_nmpc preview (hold, zero or decay; `slope` and `oscillator` are 1-D \
                 nmpc forecasts)",
            ));
        }
        if self.substeps == 0 || self.substeps > PLANAR_NMPC_MAX_SUBSTEPS {
            return Err(MpcError::OutOfRange {
                what: "planar_nmpc substeps (1 to 20)",
                value: self.substeps as f64,
            });
        }
        if self.peak_power < 2 || self.peak_power > 64 || !self.peak_power.is_multiple_of(2) {
            return Err(MpcError::OutOfRange {
                what: "planar_nmpc peak_power (even, 2 to 64)",
                value: self.peak_power as f64,
            });
        }
        Ok(())
    }
}
