//! Lag-aware weights of the nonlinear MPC: settings that replace nmpc's own only where a coil
//! lag is modelled (`coil_tau_s > 0`, set directly or taken from the run's `[coil] tau_s` by
//! `coil_lag_from_run`).
//!
//! Through a first-order coil the command and the current part: the current the device sees
//! is the command filtered by `1 − e^{−t/τ}`, so a weight chosen for the ideal coil (where the
//! command is the current) weighs the wrong thing there. The overrides are chosen on the
//! tuning records under a 20 ms lag (README "nmpc", "Lag-aware weights") and leave every run
//! without a modelled lag bit for bit as it was: `NmpcSettings::effective`
//! ([`super::lag_apply`]) returns the settings unchanged when `coil_tau_s` is 0.
//!
//! In TOML: `[controllers.nmpc.lag]` with any of the keys below; a key left out keeps nmpc's
//! own value under the lag too.

use super::ranges;
use crate::mpc::MpcError;

// The three defaults below were chosen together by `mre-sim tune nmpc --objective j1j2
// --config lag.toml --param controllers.nmpc.lag.…` on the tuning records (Corralitos 000/090,
// Sylmar 090/360 at 0.1–0.3 g) through a 20 ms coil (`[coil] tau_s = 0.02`): the lagged
// median score 0.9646 at nmpc's own weights, 0.9298 with these (worst 1.1382 → 1.1472,
// 0 diverged); the unlagged score is untouched (0.9058), so the mean of the two is 0.9178
// against 0.9352 (README "nmpc", "Lag-aware weights").

/// Weight of the force-rate term under a modelled lag (nmpc's own: 3).
pub const LAG_WEIGHT_ACCEL_RATE: f64 = 20.0;

/// Weight of the terminal cost under a modelled lag (nmpc's own: 0.2).
pub const LAG_WEIGHT_TERMINAL: f64 = 0.5;

/// Weight of the hardening term under a modelled lag (nmpc's own: 10).
pub const LAG_WEIGHT_HARDENING: f64 = 2.0;

/// The keys of `[controllers.nmpc]` that a modelled coil lag may override (`None`: nmpc's own
/// value). Each has the meaning, unit and range of the key of the same name.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LagOverrides {
    /// `weight_rate` under the lag (the command's changes). Default: nmpc's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_rate: Option<f64>,
    /// `weight_accel_rate` under the lag (the force-rate term). Default 20
    /// ([`LAG_WEIGHT_ACCEL_RATE`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_accel_rate: Option<f64>,
    /// `weight_terminal` under the lag. Default 0.5 ([`LAG_WEIGHT_TERMINAL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_terminal: Option<f64>,
    /// `terminal_current_a` (A) under the lag. Default: nmpc's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terminal_current_a: Option<f64>,
    /// `weight_hardening` under the lag. Default 2 ([`LAG_WEIGHT_HARDENING`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_hardening: Option<f64>,
    /// `weight_current` under the lag. Default: nmpc's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_current: Option<f64>,
    /// `weight_stroke` under the lag. Default: nmpc's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_stroke: Option<f64>,
    /// `intensity_power` under the lag (−4 to 4). Default: nmpc's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intensity_power: Option<f64>,
}

impl Default for LagOverrides {
    fn default() -> Self {
        Self {
            weight_rate: None,
            weight_accel_rate: Some(LAG_WEIGHT_ACCEL_RATE),
            weight_terminal: Some(LAG_WEIGHT_TERMINAL),
            terminal_current_a: None,
            weight_hardening: Some(LAG_WEIGHT_HARDENING),
            weight_current: None,
            weight_stroke: None,
            intensity_power: None,
        }
    }
}

impl LagOverrides {
    /// No override at all: the lagged settings are nmpc's own.
    pub const NONE: Self = Self {
        weight_rate: None,
        weight_accel_rate: None,
        weight_terminal: None,
        terminal_current_a: None,
        weight_hardening: None,
        weight_current: None,
        weight_stroke: None,
        intensity_power: None,
    };

    /// Checks the values that are set, each with the range of nmpc's key of the same name
    /// ([`super::ranges`]: finite and ≥ 0, `weight_current` > 0, `intensity_power` in −4 to
    /// 4); and, where a lag is modelled (`lagged`), that a force-rate override has the
    /// acceleration term it needs (`weight_accel > 0`, nmpc's own weight). Errors name the key
    /// (`nmpc lag.weight_rate`). The other combinations are checked on the settings in effect
    /// (`NmpcSettings::effective`).
    pub fn check(&self, lagged: bool, weight_accel: f64) -> Result<(), MpcError> {
        for (key, value) in [
            (&ranges::WEIGHT_RATE, self.weight_rate),
            (&ranges::WEIGHT_ACCEL_RATE, self.weight_accel_rate),
            (&ranges::WEIGHT_TERMINAL, self.weight_terminal),
            (&ranges::TERMINAL_CURRENT_A, self.terminal_current_a),
            (&ranges::WEIGHT_HARDENING, self.weight_hardening),
            (&ranges::WEIGHT_STROKE, self.weight_stroke),
            (&ranges::WEIGHT_CURRENT, self.weight_current),
            (&ranges::INTENSITY_POWER, self.intensity_power),
        ] {
            key.check_lag(value)?;
        }
        match self.weight_accel_rate {
            Some(value) if lagged => ranges::accel_rate_needs_accel(
                ranges::ACCEL_RATE_NEEDS_ACCEL.1,
                value,
                weight_accel,
            ),
            _ => Ok(()),
        }
    }
}
