//! Settings of the current-input nonlinear MPC (serde, documented defaults) and their checks.
//!
//! Every residual of the objective is a physical quantity divided by a reference scale and
//! multiplied by the square root of its weight, so a unit weight means "this quantity at its
//! reference scale costs 1 per horizon point".

use super::preview::NmpcPreview;
use crate::mpc::MpcError;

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
    /// Weight of the current level (coil energy; drives the idle current to 0). Default 0.1:
    /// with the terminal cost on, 1e-3 and 0.01 (j1j2 score 0.9210 on the tuning records) left
    /// 1.6–5.7 A and 0.05–2.7 A in the quiet tail of Corralitos 000 / Sylmar 360 at 0.3 g; 0.1
    /// scores 0.9333 and leaves 0.002 / 0.40 A (README "nmpc").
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
    /// Ground acceleration over the horizon: `hold` the last measured value (default), `zero`,
    /// or `decay` (the last value decaying with `preview_tau_s`), see [`crate::nmpc::preview`].
    pub preview: NmpcPreview,
    /// Time constant (s) of the `decay` preview. Default 0.1 s.
    pub preview_tau_s: f64,
    /// Cap on the QP's active-set changes; 0: the solver's default `3·(2N − 1)`.
    pub max_iter: u32,
    /// Weight of the smooth peak (L∞) surrogate: `weight_peak · ‖a/accel_ref‖_p²` over every
    /// costed floor acceleration of the horizon (see [`crate::nmpc::cost`]). 0: off.
    /// Default 0 (off): `tune nmpc --objective j1j2` on the tuning records scored 2 best by
    /// 0.0076, but it raised J1 there (1.092 → 1.123), the index it is for, and it makes the
    /// f32 closed loop leave the f64 one by up to 10 % on peaks (README "nmpc").
    pub weight_peak: f64,
    /// The exponent `p` of the peak surrogate (even, 2 to 64): the larger, the closer to the
    /// peak. Default 8.
    pub peak_power: u32,
    /// Cost the floor accelerations at every RK4 substep, not only at the end of each period
    /// (the least-squares part then weighs each period by the mean over its substeps).
    /// Default false.
    pub accel_every_substep: bool,
    /// Most Gauss–Newton iterations per control period (1 = one real-time iteration). A
    /// further iteration runs only when the last correction moved some current by more than
    /// `sqp_step_a`. Default 1.
    pub sqp_iterations: u32,
    /// Correction (A) above which a further iteration runs (with `sqp_iterations > 1`).
    /// Default 0.5 A.
    pub sqp_step_a: f64,
    /// The coil's time constant L/R (s) the prediction models as a state (the current each
    /// substep sees lags the command, DESIGN §2); 0: no lag. Default 0.
    pub coil_tau_s: f64,
    /// When `coil_tau_s` is 0, take the run's `[coil] tau_s` (the simulation sets it).
    /// Default true.
    pub coil_lag_from_run: bool,
    /// Sensitivities from one RK4 step per control period (the variational equation along the
    /// predicted trajectory's start, middle and end) instead of one per prediction substep: a
    /// cheaper, approximate Jacobian (the predicted values stay the plant's RK4). Applies
    /// without a coil lag and without `accel_every_substep` (with either, the sensitivities
    /// stay per substep). Default true: `mre-sim tune nmpc --objective j1j2` on the tuning
    /// records scores it 0.9340 against 0.9333 with the exact per-substep sensitivities
    /// (worst 1.1134 / 1.1135, 0 diverged), and it cuts the step by a third (README "nmpc",
    /// step cost).
    pub sensitivities_one_step: bool,
    /// Weight of the terminal cost: the acceleration term continued past the horizon for the
    /// plant linearised at `terminal_current_a`, `½·w·z_Nᵀ P z_N` ([`crate::nmpc::terminal`]).
    /// 0: off. Default 0.2 (chosen by `mre-sim tune nmpc --objective j1j2` on the tuning
    /// records, with `terminal_current_a` and `weight_hardening`, README "nmpc").
    pub weight_terminal: f64,
    /// The nominal current (A, 0 to `i_max`) of the terminal cost's linearisation. Default 0 A
    /// (chosen with `weight_terminal`; 6 A scored within 0.2 %).
    pub terminal_current_a: f64,
    /// Weight of the hardening term `½·w·(α(I)·x³ / hardening_ref_n)²` at every period end where
    /// the cubic term hardens ([`crate::nmpc::hardening`]). 0: off. Default 10 (chosen by
    /// `mre-sim tune nmpc --objective j1j2` on the tuning records).
    pub weight_hardening: f64,
    /// Reference hardening force (N). Default 100 N.
    pub hardening_ref_n: f64,
    /// Move blocking: each of the horizon's decision currents is held for this many control
    /// periods, so the prediction spans `move_block · NMPC_HORIZON` periods with the same
    /// fixed-size storage (1 to 10, and `move_block · substeps ≤ 50`). Default 1.
    pub move_block: usize,
    /// Weight of the floor-acceleration changes between consecutive period ends (the force-rate
    /// term, [`crate::nmpc::jerk`]): `½·w·Σ_j Σ_f ((a_{j,f} − a_{j−1,f}) / accel_rate_ref)²`,
    /// `a_{−1}` at the measured state. 0: off. Needs `weight_accel > 0`. Default 3 (chosen by
    /// `mre-sim tune nmpc --objective j1j2` on the tuning records, the mean of the scores
    /// without and with a 20 ms coil lag, README "nmpc").
    pub weight_accel_rate: f64,
    /// Reference floor-acceleration change per control period (m/s²). Default 1 m/s².
    pub accel_rate_ref: f64,
    /// Exponent `p` of the intensity-scheduled current-rate weight ([`crate::nmpc::intensity`]):
    /// `weight_rate` times `(intensity_ref / e)^p`, `e` the decaying maximum of the measured
    /// `|a_g|` clamped to 0.1–10 × `intensity_ref`. −4 to 4; 0: off. Default −1 (a smaller rate
    /// weight at low intensity; chosen with `weight_accel_rate`, README "nmpc").
    pub intensity_power: f64,
    /// Reference ground intensity (m/s²) at which the scheduled weights are the set ones.
    /// Default 1.96 m/s² (0.2 g, the middle of the suite's levels).
    pub intensity_ref: f64,
    /// Decay time constant (s) of the running intensity estimate. Default 2 s.
    pub intensity_tau_s: f64,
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
            weight_current: 0.1,
            stroke_soft_m: 5e-3,
            stroke_ref_m: 1e-3,
            weight_stroke: 10.0,
            du_max_a: 6.0,
            preview: NmpcPreview::Hold,
            preview_tau_s: 0.1,
            max_iter: 0,
            weight_peak: 0.0,
            peak_power: 8,
            accel_every_substep: false,
            sqp_iterations: 1,
            sqp_step_a: 0.5,
            coil_tau_s: 0.0,
            coil_lag_from_run: true,
            sensitivities_one_step: true,
            weight_terminal: 0.2,
            terminal_current_a: 0.0,
            weight_hardening: 10.0,
            hardening_ref_n: 100.0,
            move_block: 1,
            weight_accel_rate: 3.0,
            accel_rate_ref: 1.0,
            intensity_power: -1.0,
            intensity_ref: 1.96,
            intensity_tau_s: 2.0,
        }
    }
}

impl NmpcSettings {
    /// Checks every field: periods, references and `du_max_a` finite and > 0, weights finite
    /// and ≥ 0 with `weight_current > 0` (it keeps the Hessian positive definite), the stroke
    /// bound, `weight_peak`, `sqp_step_a`, `coil_tau_s`, `weight_terminal`,
    /// `terminal_current_a`, `weight_hardening` and `weight_accel_rate` finite and ≥ 0 (the
    /// last only with `weight_accel > 0`), `preview_tau_s`, `hardening_ref_n`,
    /// `accel_rate_ref`, `intensity_ref` and `intensity_tau_s` finite and > 0,
    /// `intensity_power` in −4 to 4,
    /// `1 ≤ substeps ≤ MAX_SUBSTEPS`, `move_block` in 1–10 with `move_block · substeps ≤
    /// MAX_SUBSTEPS`, `peak_power` even in 2–64, `sqp_iterations` in 1–10.
    pub fn validate(&self) -> Result<(), MpcError> {
        for (what, value) in [
            ("nmpc ts (s)", self.ts),
            ("nmpc accel_ref (m/s²)", self.accel_ref),
            ("nmpc rate_ref_a (A)", self.rate_ref_a),
            ("nmpc current_ref_a (A)", self.current_ref_a),
            ("nmpc stroke_ref_m (m)", self.stroke_ref_m),
            ("nmpc du_max_a (A)", self.du_max_a),
            ("nmpc weight_current", self.weight_current),
            ("nmpc preview_tau_s (s)", self.preview_tau_s),
            ("nmpc hardening_ref_n (N)", self.hardening_ref_n),
            ("nmpc accel_rate_ref (m/s² per period)", self.accel_rate_ref),
            ("nmpc intensity_ref (m/s²)", self.intensity_ref),
            ("nmpc intensity_tau_s (s)", self.intensity_tau_s),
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
            ("nmpc weight_peak", self.weight_peak),
            ("nmpc sqp_step_a (A)", self.sqp_step_a),
            ("nmpc coil_tau_s (s)", self.coil_tau_s),
            ("nmpc weight_terminal", self.weight_terminal),
            ("nmpc terminal_current_a (A)", self.terminal_current_a),
            ("nmpc weight_hardening", self.weight_hardening),
            ("nmpc weight_accel_rate", self.weight_accel_rate),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MpcError::Negative { what, value });
            }
        }
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(MpcError::OutOfRange {
                what: "nmpc substeps (1 to 50)",
                value: self.substeps as f64,
            });
        }
        if self.move_block == 0
            || self.move_block > 10
            || self.move_block * self.substeps > MAX_SUBSTEPS
        {
            return Err(MpcError::OutOfRange {
                what: "nmpc move_block (1 to 10, move_block · substeps ≤ 50)",
                value: self.move_block as f64,
            });
        }
        if self.peak_power < 2 || self.peak_power > 64 || !self.peak_power.is_multiple_of(2) {
            return Err(MpcError::OutOfRange {
                what: "nmpc peak_power (even, 2 to 64)",
                value: self.peak_power as f64,
            });
        }
        if self.weight_accel_rate > 0.0 && self.weight_accel <= 0.0 {
            return Err(MpcError::OutOfRange {
                what: "nmpc weight_accel_rate (needs weight_accel > 0)",
                value: self.weight_accel_rate,
            });
        }
        if !(self.intensity_power.is_finite() && (-4.0..=4.0).contains(&self.intensity_power)) {
            return Err(MpcError::OutOfRange {
                what: "nmpc intensity_power (-4 to 4)",
                value: self.intensity_power,
            });
        }
        if self.sqp_iterations == 0 || self.sqp_iterations > 10 {
            return Err(MpcError::OutOfRange {
                what: "nmpc sqp_iterations (1 to 10)",
                value: self.sqp_iterations as f64,
            });
        }
        Ok(())
    }
}
