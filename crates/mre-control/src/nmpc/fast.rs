//! The documented fast variant of `nmpc` (README "Firmware", its seventh-round step cost): the
//! cheapest setting found within about 1 % of the defaults' tuning score, for an MCU that
//! cannot afford the default N = 20 step.
//!
//! It is the default objective with
//! - `horizon = 10` decisions over the same 100 ms (`block_span = 20` control periods,
//!   `block_ones = 2`: lengths `1 1 2 2 2 2 2 2 3 3`, [`super::blocks`]);
//! - `substeps = FAST_SUBSTEPS` (2) RK4 substeps per control period in the prediction instead
//!   of 5.
//!
//! With two substeps the prediction is no longer the plant's 1-ms RK4: it is an RK4 of the same
//! right-hand side with a 2.5-ms step. Its floor accelerations over the
//! horizon agree with the 1-ms prediction's within the tolerance stated and tested in
//! `tests/nmpc_fast.rs`; the default (5 substeps) stays the plant's own integrator (the 1e-9
//! test `prediction_is_the_plants_rk4_with_the_ground_known` of `tests/nmpc.rs`).
//!
//! Chosen by `mre-sim tune nmpc --objective j1j2` on the tuning records only (README): the
//! blocked N = 10 scores the same to 1e-3 with 1, 2 or 5 substeps. Two is the cheapest: with
//! one substep per period the one-step sensitivities do not apply (they need a point inside
//! the period) and the exact per-substep tangents cost more than the four substeps saved
//! (callgrind on the host: 103.6k instructions per step with 1, 86.3k with 2, 123.1k with 5).
//! `examples/nmpc-fast.toml` is the same setting for `mre-sim`.
//!
//! - `weight_exceed = 0`: the peak-memory term ([`super::exceed`]), on by default at N = 20,
//!   is off here. On the fast variant the tuning records score it worse on the mean of the
//!   unlagged and 20-ms-lag medians (off 0.9194 / 0.9354, mean 0.9274; the default's
//!   `weight_exceed = 30, exceed_ratio = 1.3` 0.9265 / 0.9379, mean 0.9322; the best of a
//!   4 × 2 grid, 20 and 1.5, 0.9173 / 0.9382, mean 0.9278), though it lowers the worst
//!   record's score (1.0884 -> 1.0396 at 30 and 1.3).

use super::settings::NmpcSettings;

/// The fast variant's horizon (decisions).
pub const FAST_HORIZON: usize = 10;

/// The fast variant's RK4 substeps per control period (`dt = ts / 2`, 2.5 ms).
pub const FAST_SUBSTEPS: usize = 2;

/// The fast variant's move blocking: 100 ms in `FAST_HORIZON` decisions, the first 2 of one
/// period each.
pub const FAST_BLOCK_SPAN: usize = 20;

/// See [`FAST_BLOCK_SPAN`].
pub const FAST_BLOCK_ONES: usize = 2;

/// The fast variant's peak-memory weight: off (see the module's notes).
pub const FAST_WEIGHT_EXCEED: f64 = 0.0;

/// The fast variant's settings: the defaults with the horizon, blocking, substeps and
/// peak-memory weight above.
pub fn fast_settings() -> NmpcSettings {
    NmpcSettings {
        weight_exceed: FAST_WEIGHT_EXCEED,
        horizon: FAST_HORIZON,
        block_span: FAST_BLOCK_SPAN,
        block_ones: FAST_BLOCK_ONES,
        substeps: FAST_SUBSTEPS,
        ..NmpcSettings::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_settings_are_valid_and_differ_only_in_cost_keys() {
        let f = fast_settings();
        assert!(f.validate().is_ok());
        let back = NmpcSettings {
            horizon: NmpcSettings::default().horizon,
            block_span: 0,
            block_ones: 0,
            substeps: NmpcSettings::default().substeps,
            weight_exceed: NmpcSettings::default().weight_exceed,
            ..f
        };
        assert_eq!(back, NmpcSettings::default());
    }
}
