//! What shaped a batch of runs (issue 21, class 5): `suite` and `robust` write the whole
//! configuration their runs were made from — structure, isolator, `[plant]`, `[sensors]`,
//! `[coil]`, `[[faults]]`, controllers, `[robust]` — as `settings.toml` beside their tables,
//! so a table can always be traced to its settings (and re-run with `--config`).

use std::path::Path;

use crate::config::Config;
use crate::error::{Error, Result};

/// The name of the file written into a batch's output folder.
pub const SETTINGS_FILE: &str = "settings.toml";

/// The text of `settings.toml` for `cfg`, `command` naming what wrote it.
pub fn settings_toml(cfg: &Config, command: &str) -> Result<String> {
    let body = toml::to_string(cfg)
        .map_err(|e| Error::config("settings", format!("cannot be written as TOML: {e}")))?;
    Ok(format!(
        "# The configuration every run of this `mre-sim {command}` was made from (the record \
         options apart: each case sets its own record and level). Re-run with --config.\n{body}"
    ))
}

/// Writes `settings.toml` into `dir` (whole or not at all).
pub fn write_settings(dir: &Path, cfg: &Config, command: &str) -> Result<()> {
    let text = settings_toml(cfg, command)?;
    let p = dir.join(SETTINGS_FILE);
    crate::atomic::write_with(&p, |tmp| std::fs::write(tmp, text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_settings_read_back_as_the_same_configuration() {
        let mut cfg = Config::from_toml_named(
            "[plant.structure]\nmasses = [40.0, 40.0, 40.0]\n[sensors]\nnoise_x_m = 1e-4\n\
             [[faults]]\nkind = \"coil-open\"\nt_s = 5.0\n",
            "t.toml",
        )
        .unwrap();
        cfg.coil.tau_s = 0.03;
        let text = settings_toml(&cfg, "suite").unwrap();
        let back = Config::from_toml_named(&text, "settings.toml").unwrap();
        assert_eq!(back, cfg);
        assert!(text.contains("noise_x_m = 0.0001"), "{text}");
    }
}
