//! What the planar loop does not apply (issue 21, class 4): `run --planar` integrates the
//! plan model at constant pad currents with ideal sensors and coil, and the plant as the
//! configuration's model. A `[sensors]`, `[coil]` dynamics, `[[faults]]` or `[plant]` setting
//! would be silently ignored there, so it is refused, the key named.

use crate::config::Config;
use crate::error::{Error, Result};

/// Refuses the settings the planar loop would ignore; the first one found is named.
pub fn check(cfg: &Config) -> Result<()> {
    let not_applied = |key: &str, what: &str| {
        Error::config(
            key,
            format!(
                "{what} is not applied by the planar loop (`run --planar` has ideal sensors and \
                 coil, no faults and the configuration's own plant): remove it, or run without \
                 --planar"
            ),
        )
    };
    if !cfg.sensors.is_perfect() {
        return Err(not_applied(
            "sensors",
            "sensor noise, bias, quantisation or delay",
        ));
    }
    if cfg.coil.tau_s != 0.0 {
        return Err(not_applied("coil.tau_s", "the coil lag"));
    }
    if cfg.coil.slew_a_per_s != 0.0 {
        return Err(not_applied("coil.slew_a_per_s", "the coil slew limit"));
    }
    if !cfg.faults.is_empty() {
        return Err(not_applied("faults", "a fault"));
    }
    if !cfg.plant.is_nominal() {
        return Err(not_applied("plant", "a plant override"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_ignored_setting_is_refused_by_name_and_the_default_passes() {
        check(&Config::default()).unwrap();
        for (toml, key) in [
            ("[sensors]\nnoise_x_m = 1e-4\n", "sensors"),
            ("[coil]\ntau_s = 0.03\n", "coil.tau_s"),
            ("[coil]\nslew_a_per_s = 100.0\n", "coil.slew_a_per_s"),
            ("[[faults]]\nkind = \"coil-open\"\nt_s = 1.0\n", "faults"),
            ("[plant.structure]\nmasses = [40.0, 40.0, 40.0]\n", "plant"),
        ] {
            let cfg = Config::from_toml_named(toml, "t.toml").unwrap();
            let e = check(&cfg).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("planar"), "{toml}: {e}");
        }
    }
}
