//! Settings of the current-input nonlinear MPC (serde, documented defaults) and their checks.
//!
//! Every residual of the objective is a physical quantity divided by a reference scale and
//! multiplied by the square root of its weight, so a unit weight means "this quantity at its
//! reference scale costs 1 per horizon point". The keys shared with `[controllers.planar_nmpc]`
//! (period, substeps, acceleration, current-rate, current-level and stroke terms, rate limit,
//! preview, iteration cap, peak surrogate) are declared, documented and checked in
//! [`super::objective`]; the keys below are the 1-D law's own.

use super::lag::LagOverrides;
use super::objective::{objective_settings, ObjectiveSection};
use super::ranges;
use crate::mpc::MpcError;

/// Default horizon of the registered `nmpc` (decisions; with one control period each, steps of
/// Ts): 20 steps = 100 ms, the MPC's default horizon (DESIGN §5.1), about a third of the 0-A
/// isolated mode (3.6 Hz). The firmware compiles this one.
pub const NMPC_HORIZON: usize = 20;

/// The horizons (decisions) the registry compiles `nmpc` for (setting `horizon`).
pub const NMPC_HORIZONS: [usize; 3] = [10, 15, 20];

/// Most RK4 substeps per control period the prediction takes.
pub const MAX_SUBSTEPS: usize = 50;

// The range the shared check names is the prediction's own.
const _: () = assert!(ObjectiveSection::NMPC.max_substeps() == MAX_SUBSTEPS);

objective_settings! {
    /// Settings of [`crate::nmpc::Nmpc`] (DESIGN §13). All fields have defaults; unknown keys are
    /// an error.
    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct NmpcSettings {
        /// Cost the floor accelerations at every RK4 substep, not only at the end of each period
        /// (the least-squares part then weighs each period by the mean over its substeps).
        /// Default false.
        pub accel_every_substep: bool = false,
        /// Most Gauss–Newton iterations per control period (1 = one real-time iteration). A
        /// further iteration runs only when the last correction moved some current by more than
        /// `sqp_step_a`. Default 1.
        pub sqp_iterations: u32 = 1,
        /// Correction (A) above which a further iteration runs (with `sqp_iterations > 1`).
        /// Default 0.5 A.
        pub sqp_step_a: f64 = 0.5,
        /// The coil's time constant L/R (s) the prediction models as a state (the current each
        /// substep sees lags the command, DESIGN §2); 0: no lag. Default 0.
        pub coil_tau_s: f64 = 0.0,
        /// When `coil_tau_s` is 0, take the run's `[coil] tau_s` (the simulation sets it).
        /// Default true.
        pub coil_lag_from_run: bool = true,
        /// Sensitivities from one RK4 step per control period (the variational equation along the
        /// predicted trajectory's start, middle and end) instead of one per prediction substep: a
        /// cheaper, approximate Jacobian (the predicted values stay the plant's RK4). Applies
        /// without a coil lag and without `accel_every_substep` (with either, the sensitivities
        /// stay per substep). Default true: `mre-sim tune nmpc --objective j1j2` on the tuning
        /// records scores it 0.9340 against 0.9333 with the exact per-substep sensitivities
        /// (worst 1.1134 / 1.1135, 0 diverged), and it cuts the step by a third (README "nmpc",
        /// step cost).
        pub sensitivities_one_step: bool = true,
        /// Weight of the terminal cost: the acceleration term continued past the horizon for the
        /// plant linearised at `terminal_current_a`, `½·w·z_Nᵀ P z_N` ([`crate::nmpc::terminal`]).
        /// 0: off. Default 0.2 (chosen by `mre-sim tune nmpc --objective j1j2` on the tuning
        /// records, with `terminal_current_a` and `weight_hardening`, README "nmpc").
        pub weight_terminal: f64 = 0.2,
        /// The nominal current (A, 0 to `i_max`) of the terminal cost's linearisation. Default 0 A
        /// (chosen with `weight_terminal`; 6 A scored within 0.2 %).
        pub terminal_current_a: f64 = 0.0,
        /// Weight of the hardening term `½·w·(α(I)·x³ / hardening_ref_n)²` at every period end
        /// where the cubic term hardens ([`crate::nmpc::hardening`]). 0: off. Default 10 (chosen by
        /// `mre-sim tune nmpc --objective j1j2` on the tuning records).
        pub weight_hardening: f64 = 10.0,
        /// Reference hardening force (N). Default 100 N.
        pub hardening_ref_n: f64 = 100.0,
        /// Weight of the peak-memory (exceedance) term ([`crate::nmpc::exceed`]):
        /// `½·w·Σ_j b_j·Σ_f (max(0, |a_jf| − θ_f) / accel_ref)²` over the period ends, with the
        /// threshold `θ = max(exceed_ratio · m, exceed_floor)` and `m` the decaying memory of the
        /// measured absolute floor-acceleration peak. 0: off. Default 30 (chosen by `mre-sim
        /// tune nmpc --objective j1j2` on the tuning records with `exceed_ratio`: 0.9058 → 0.8973,
        /// worst 1.0985 → 1.0591, 0 diverged; through a 20 ms coil lag 0.9298 → 0.9297, README
        /// "Peak memory term").
        pub weight_exceed: f64 = 30.0,
        /// The threshold as a fraction of the peak memory (0.1 to 2). Default 1.3 (chosen with
        /// `weight_exceed`; 0.8 and 1.0 scored worse than the term off).
        pub exceed_ratio: f64 = 1.3,
        /// Decay time constant (s) of the peak memory; 0: held (no decay). Default 0 (2 and 5 s
        /// scored worse).
        pub exceed_tau_s: f64 = 0.0,
        /// The threshold's least value (m/s², ≥ 0), so that the record's start is not a hard
        /// least squares on tiny accelerations. Default 1 m/s².
        pub exceed_floor: f64 = 1.0,
        /// One peak memory per floor (else every floor's threshold follows the largest
        /// acceleration over the floors). Default false.
        pub exceed_per_floor: bool = false,
        /// The horizon: the number of decision currents (10, 15 or 20, the instances the
        /// registry compiles; a controller built directly must be given its own `N`). Default 20.
        pub horizon: usize = 20,
        /// Move blocking: each of the horizon's decision currents is held for this many control
        /// periods, so the prediction spans `move_block · horizon` periods with the same
        /// fixed-size storage (1 to 10, and `move_block · substeps ≤ 50`). Default 1.
        pub move_block: usize = 1,
        /// Non-uniform move blocking ([`crate::nmpc::blocks`]): the control periods the horizon
        /// spans; the first `block_ones` decisions last one period, the others share the rest as
        /// evenly as whole periods allow, the longer ones last. 0: off (the uniform
        /// `move_block`). `horizon` to `10 · horizon`, with `move_block = 1` and the longest
        /// decision's `length · substeps ≤ 50`. Default 0.
        pub block_span: usize = 0,
        /// Decisions of one control period at the start of a non-uniform horizon (0 to
        /// `horizon`; with `block_span`). Default 0.
        pub block_ones: usize = 0,
        /// With move blocking, a decision of B periods weighs B in the per-point terms and the
        /// force-rate term costs the per-period rate ([`crate::nmpc::blocks`]); false: each
        /// decision end is costed once and the force-rate term per decision change, as with
        /// one-period decisions. Default true.
        pub block_weigh_periods: bool = true,
        /// Weight of the floor-acceleration changes between consecutive period ends (the force-rate
        /// term, [`crate::nmpc::jerk`]): `½·w·Σ_j Σ_f ((a_{j,f} − a_{j−1,f}) / accel_rate_ref)²`,
        /// `a_{−1}` at the measured state. 0: off. Needs `weight_accel > 0`. Default 3 (chosen by
        /// `mre-sim tune nmpc --objective j1j2` on the tuning records, the mean of the scores
        /// without and with a 20 ms coil lag, README "nmpc").
        pub weight_accel_rate: f64 = 3.0,
        /// Reference floor-acceleration change per control period (m/s²). Default 1 m/s².
        pub accel_rate_ref: f64 = 1.0,
        /// Exponent `p` of the intensity-scheduled current-rate weight
        /// ([`crate::nmpc::intensity`]): `weight_rate` times `(intensity_ref / e)^p`, `e` the
        /// decaying maximum of the measured `|a_g|` clamped to 0.1–10 × `intensity_ref`. −4 to 4;
        /// 0: off. Default −1 (a smaller rate weight at low intensity; chosen with
        /// `weight_accel_rate`, README "nmpc").
        pub intensity_power: f64 = -1.0,
        /// Reference ground intensity (m/s²) at which the scheduled weights are the set ones.
        /// Default 1.96 m/s² (0.2 g, the middle of the suite's levels).
        pub intensity_ref: f64 = 1.96,
        /// Decay time constant (s) of the running intensity estimate. Default 2 s.
        pub intensity_tau_s: f64 = 2.0,
        /// Settings that replace the ones above only where a coil lag is modelled
        /// (`[controllers.nmpc.lag]`, [`crate::nmpc::lag`]); without a lag they do nothing.
        /// Default: `weight_accel_rate = 20`, `weight_terminal = 0.5`, `weight_hardening = 2`
        /// (chosen on the tuning records through a 20 ms coil), the rest nmpc's own.
        pub lag: LagOverrides = LagOverrides::default(),
    }
}

impl NmpcSettings {
    /// The move-blocking keys ([`crate::nmpc::blocks`]).
    pub fn schedule(&self) -> super::blocks::Schedule {
        super::blocks::Schedule {
            move_block: self.move_block,
            block_span: self.block_span,
            block_ones: self.block_ones,
            substeps: self.substeps,
        }
    }

    /// Checks every field: the shared objective keys ([`ObjectiveSettings::check`]: periods,
    /// references, `du_max_a`, `weight_current` and `preview_tau_s` finite and > 0, the other
    /// weights and the stroke bound finite and ≥ 0, `1 ≤ substeps ≤ MAX_SUBSTEPS`,
    /// `peak_power` even in 2–64), then `hardening_ref_n`, `accel_rate_ref`, `intensity_ref`
    /// and `intensity_tau_s` finite and > 0; `sqp_step_a`, `coil_tau_s`, `weight_terminal`,
    /// `terminal_current_a`, `weight_hardening` and `weight_accel_rate` finite and ≥ 0 (the
    /// last only with `weight_accel > 0`); `move_block` in 1–10 with `move_block · substeps ≤
    /// MAX_SUBSTEPS`; `horizon` in 2–200 (the registry takes 10, 15, 20); `block_span` and
    /// `block_ones` as [`crate::nmpc::blocks::check`] says; `intensity_power` in −4 to 4; `sqp_iterations` in 1–10; the peak-memory keys as
    /// [`crate::nmpc::exceed::check`] says. Errors name the
    /// key (`nmpc weight_rate`).
    ///
    /// [`ObjectiveSettings::check`]: crate::nmpc::objective::ObjectiveSettings::check
    pub fn validate(&self) -> Result<(), MpcError> {
        self.objective().check(&ObjectiveSection::NMPC)?;
        self.lag.check(self.coil_tau_s > 0.0, self.weight_accel)?;
        super::exceed::check(
            self.weight_exceed,
            self.exceed_ratio,
            self.exceed_tau_s,
            self.exceed_floor,
        )?;
        for (what, value) in [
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
            ("nmpc sqp_step_a (A)", self.sqp_step_a),
            ("nmpc coil_tau_s (s)", self.coil_tau_s),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MpcError::Negative { what, value });
            }
        }
        // The keys a coil lag may override: the ranges their overrides are checked with too.
        for (key, value) in [
            (&ranges::WEIGHT_TERMINAL, self.weight_terminal),
            (&ranges::TERMINAL_CURRENT_A, self.terminal_current_a),
            (&ranges::WEIGHT_HARDENING, self.weight_hardening),
            (&ranges::WEIGHT_ACCEL_RATE, self.weight_accel_rate),
        ] {
            key.check_own(value)?;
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
        if !(2..=200).contains(&self.horizon) {
            return Err(MpcError::OutOfRange {
                what: "nmpc horizon (decisions; the registry compiles 10, 15 and 20)",
                value: self.horizon as f64,
            });
        }
        super::blocks::check(&self.schedule(), self.horizon, MAX_SUBSTEPS)?;
        ranges::accel_rate_needs_accel(
            ranges::ACCEL_RATE_NEEDS_ACCEL.0,
            self.weight_accel_rate,
            self.weight_accel,
        )?;
        ranges::INTENSITY_POWER.check_own(self.intensity_power)?;
        if self.sqp_iterations == 0 || self.sqp_iterations > 10 {
            return Err(MpcError::OutOfRange {
                what: "nmpc sqp_iterations (1 to 10)",
                value: self.sqp_iterations as f64,
            });
        }
        Ok(())
    }
}
