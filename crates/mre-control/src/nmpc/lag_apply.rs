//! Applying the lag-aware weights ([`super::lag`]): the settings nmpc runs with.

use super::lag::LagOverrides;
use super::settings::NmpcSettings;

impl LagOverrides {
    /// The settings nmpc runs with: `s` itself without a modelled lag (`coil_tau_s` 0), `s`
    /// with the overrides that are set otherwise.
    pub fn apply(&self, s: &NmpcSettings) -> NmpcSettings {
        let mut out = *s;
        if !s.lag_modelled() {
            return out;
        }
        let set = |field: &mut f64, value: Option<f64>| {
            if let Some(v) = value {
                *field = v;
            }
        };
        set(&mut out.weight_rate, self.weight_rate);
        set(&mut out.weight_accel_rate, self.weight_accel_rate);
        set(&mut out.weight_terminal, self.weight_terminal);
        set(&mut out.terminal_current_a, self.terminal_current_a);
        set(&mut out.weight_hardening, self.weight_hardening);
        set(&mut out.weight_current, self.weight_current);
        set(&mut out.weight_stroke, self.weight_stroke);
        set(&mut out.intensity_power, self.intensity_power);
        out
    }
}

impl NmpcSettings {
    /// The settings in effect: nmpc's own, with the lag's overrides ([`LagOverrides::apply`])
    /// when a coil lag is modelled.
    pub fn effective(&self) -> NmpcSettings {
        self.lag.apply(self)
    }

    /// Whether these settings model a coil lag (`coil_tau_s > 0`, s): where they do, the
    /// overrides of `[controllers.nmpc.lag]` take effect ([`Self::effective`]).
    pub fn lag_modelled(&self) -> bool {
        self.coil_tau_s > 0.0
    }

    /// These settings on a run whose coil has the lag `run_tau_s` (s, the run's `[coil]
    /// tau_s`): `coil_tau_s` becomes `run_tau_s` where it is 0 and `coil_lag_from_run` is set,
    /// and stays as it is otherwise. The one place the simulation decides whether nmpc models
    /// the run's lag: it builds the controller, and warns about the lag keys, from the result.
    pub fn with_run_lag(&self, run_tau_s: f64) -> NmpcSettings {
        let mut out = *self;
        if out.coil_lag_from_run && out.coil_tau_s == 0.0 {
            out.coil_tau_s = run_tau_s;
        }
        out
    }
}
