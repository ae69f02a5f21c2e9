//! Applying the lag-aware weights ([`super::lag`]): the settings nmpc runs with.

use super::lag::LagOverrides;
use super::settings::NmpcSettings;

impl LagOverrides {
    /// The settings nmpc runs with: `s` itself without a modelled lag (`coil_tau_s` 0), `s`
    /// with the overrides that are set otherwise.
    pub fn apply(&self, s: &NmpcSettings) -> NmpcSettings {
        let mut out = *s;
        if s.coil_tau_s <= 0.0 {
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
}
