//! The range rules of the nmpc keys that `[controllers.nmpc.lag]` may override, kept once:
//! [`NmpcSettings::validate`](super::NmpcSettings::validate) checks nmpc's own value of a key
//! with its [`Key`], and [`LagOverrides::check`](super::LagOverrides::check) checks the
//! override with the same [`Key`], so the two cannot drift apart. Each check is a small
//! inlinable function (not the whole of `validate` run again on the settings in effect: that
//! cost about 10 KiB of MCU flash); on the firmware, whose settings are constants, the compiler
//! folds them away (`#[inline(never)]` here cost the nmpc demo 524 B).

use crate::mpc::MpcError;

/// The range a key's value must lie in (every value finite).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// ≥ 0.
    NonNegative,
    /// > 0 (`weight_current`: keeps the Hessian positive definite).
    Positive,
    /// In −4 to 4 (`intensity_power`; the name says the range).
    PlusMinusFour,
}

impl Range {
    /// `Ok` when `value` is in the range, else the error naming `what`.
    #[inline]
    pub fn check(self, what: &'static str, value: f64) -> Result<(), MpcError> {
        let ok = value.is_finite()
            && match self {
                Range::NonNegative => value >= 0.0,
                Range::Positive => value > 0.0,
                Range::PlusMinusFour => (-4.0..=4.0).contains(&value),
            };
        if ok {
            return Ok(());
        }
        Err(match self {
            Range::NonNegative => MpcError::Negative { what, value },
            Range::Positive => MpcError::NotPositive { what, value },
            Range::PlusMinusFour => MpcError::OutOfRange { what, value },
        })
    }
}

/// One nmpc key that a coil lag may override: its name in errors, as nmpc's own key
/// (`nmpc weight_rate`) and as the override (`nmpc lag.weight_rate`), and its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// The name of nmpc's own key in an error.
    pub own: &'static str,
    /// The name of the override in an error.
    pub lag: &'static str,
    /// The range both must lie in.
    pub range: Range,
}

impl Key {
    /// Checks nmpc's own value of the key.
    pub fn check_own(&self, value: f64) -> Result<(), MpcError> {
        self.range.check(self.own, value)
    }

    /// Checks the override, where it is set.
    pub fn check_lag(&self, value: Option<f64>) -> Result<(), MpcError> {
        match value {
            Some(v) => self.range.check(self.lag, v),
            None => Ok(()),
        }
    }
}

/// Declares each [`Key`]: its constant, its TOML key (the error names are `nmpc <key>` and
/// `nmpc lag.<key>`, followed by the unit or range in brackets where one is given) and its
/// [`Range`].
macro_rules! keys {
    ($($(#[$doc:meta])* $name:ident = $key:literal $(($note:literal))?, $range:ident;)*) => {$(
        $(#[$doc])*
        pub const $name: Key = Key {
            own: concat!("nmpc ", $key $(, " (", $note, ")")?),
            lag: concat!("nmpc lag.", $key $(, " (", $note, ")")?),
            range: Range::$range,
        };
    )*};
}

keys! {
    /// `weight_rate` (the command's changes).
    WEIGHT_RATE = "weight_rate", NonNegative;
    /// `weight_accel_rate` (the force-rate term; when > 0 it also needs `weight_accel > 0`:
    /// [`accel_rate_needs_accel`]).
    WEIGHT_ACCEL_RATE = "weight_accel_rate", NonNegative;
    /// `weight_terminal`.
    WEIGHT_TERMINAL = "weight_terminal", NonNegative;
    /// `terminal_current_a` (A; its upper bound, the device's `i_max`, is checked where the
    /// device is known).
    TERMINAL_CURRENT_A = "terminal_current_a" ("A"), NonNegative;
    /// `weight_hardening`.
    WEIGHT_HARDENING = "weight_hardening", NonNegative;
    /// `weight_current`.
    WEIGHT_CURRENT = "weight_current", Positive;
    /// `weight_stroke`.
    WEIGHT_STROKE = "weight_stroke", NonNegative;
    /// `intensity_power`.
    INTENSITY_POWER = "intensity_power" ("-4 to 4"), PlusMinusFour;
}

/// The force-rate term needs the acceleration term: `weight_accel_rate > 0` with
/// `weight_accel ≤ 0` is refused, under the name `what` (nmpc's own key or the override).
pub fn accel_rate_needs_accel(
    what: &'static str,
    weight_accel_rate: f64,
    weight_accel: f64,
) -> Result<(), MpcError> {
    if weight_accel_rate > 0.0 && weight_accel <= 0.0 {
        return Err(MpcError::OutOfRange {
            what,
            value: weight_accel_rate,
        });
    }
    Ok(())
}

/// The names of [`accel_rate_needs_accel`]'s refusal: nmpc's own key, and the override
/// (which says how to switch the term off under a lag).
pub const ACCEL_RATE_NEEDS_ACCEL: (&str, &str) = (
    "nmpc weight_accel_rate (needs weight_accel > 0)",
    "nmpc lag.weight_accel_rate (needs weight_accel > 0; set it to 0 with weight_accel = 0 \
     under a coil lag)",
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_range_takes_its_edges_and_refuses_past_them() {
        assert!(Range::NonNegative.check("k", 0.0).is_ok());
        assert!(matches!(
            Range::NonNegative.check("k", -1e-300),
            Err(MpcError::Negative { .. })
        ));
        assert!(matches!(
            Range::Positive.check("k", 0.0),
            Err(MpcError::NotPositive { .. })
        ));
        assert!(Range::PlusMinusFour.check("k", -4.0).is_ok());
        assert!(Range::PlusMinusFour.check("k", 4.0).is_ok());
        assert!(matches!(
            Range::PlusMinusFour.check("k", 4.000001),
            Err(MpcError::OutOfRange { .. })
        ));
        for r in [Range::NonNegative, Range::Positive, Range::PlusMinusFour] {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(r.check("k", v).is_err(), "{r:?} {v}");
            }
        }
    }

    #[test]
    fn the_names_are_the_ones_errors_have_always_given() {
        // The bad-input catalogue matches these (tests/bad_inputs/cli.cases).
        assert_eq!(WEIGHT_RATE.lag, "nmpc lag.weight_rate");
        assert_eq!(WEIGHT_TERMINAL.own, "nmpc weight_terminal");
        assert_eq!(TERMINAL_CURRENT_A.own, "nmpc terminal_current_a (A)");
        assert_eq!(TERMINAL_CURRENT_A.lag, "nmpc lag.terminal_current_a (A)");
        assert_eq!(INTENSITY_POWER.own, "nmpc intensity_power (-4 to 4)");
        assert_eq!(INTENSITY_POWER.lag, "nmpc lag.intensity_power (-4 to 4)");
        assert!(WEIGHT_CURRENT.check_lag(None).is_ok());
    }

    /// nmpc's own value out of range, key by key: `validate` refuses it under the key's own
    /// name (for `weight_rate`, `weight_current` and `weight_stroke` through the shared
    /// objective check), and the same value as an override under a lag under its lag name.
    #[test]
    fn validate_and_the_lag_check_refuse_the_same_values_under_the_two_names() {
        use crate::nmpc::{LagOverrides, NmpcSettings};
        let what = |e: MpcError| match e {
            MpcError::Negative { what, .. }
            | MpcError::NotPositive { what, .. }
            | MpcError::OutOfRange { what, .. } => what,
            other => panic!("unexpected {other:?}"),
        };
        type Set = fn(&mut NmpcSettings, f64);
        type SetLag = fn(&mut LagOverrides, f64);
        let cases: [(Key, f64, Set, SetLag); 8] = [
            (
                WEIGHT_RATE,
                -1.0,
                |s, v| s.weight_rate = v,
                |l, v| l.weight_rate = Some(v),
            ),
            (
                WEIGHT_ACCEL_RATE,
                -1.0,
                |s, v| s.weight_accel_rate = v,
                |l, v| l.weight_accel_rate = Some(v),
            ),
            (
                WEIGHT_TERMINAL,
                f64::NAN,
                |s, v| s.weight_terminal = v,
                |l, v| l.weight_terminal = Some(v),
            ),
            (
                TERMINAL_CURRENT_A,
                -0.5,
                |s, v| s.terminal_current_a = v,
                |l, v| l.terminal_current_a = Some(v),
            ),
            (
                WEIGHT_HARDENING,
                f64::INFINITY,
                |s, v| s.weight_hardening = v,
                |l, v| l.weight_hardening = Some(v),
            ),
            (
                WEIGHT_CURRENT,
                0.0,
                |s, v| s.weight_current = v,
                |l, v| l.weight_current = Some(v),
            ),
            (
                WEIGHT_STROKE,
                -2.0,
                |s, v| s.weight_stroke = v,
                |l, v| l.weight_stroke = Some(v),
            ),
            (
                INTENSITY_POWER,
                5.0,
                |s, v| s.intensity_power = v,
                |l, v| l.intensity_power = Some(v),
            ),
        ];
        for (key, bad, set, set_lag) in cases {
            let mut own = NmpcSettings::default();
            set(&mut own, bad);
            assert_eq!(what(own.validate().unwrap_err()), key.own);
            let mut lagged = NmpcSettings {
                coil_tau_s: 0.02,
                ..NmpcSettings::default()
            };
            set_lag(&mut lagged.lag, bad);
            assert_eq!(what(lagged.validate().unwrap_err()), key.lag);
            // The default value passes both ways.
            let mut fine = NmpcSettings {
                coil_tau_s: 0.02,
                ..NmpcSettings::default()
            };
            set_lag(&mut fine.lag, 0.5);
            assert!(fine.validate().is_ok(), "{}", key.lag);
        }
    }
}
