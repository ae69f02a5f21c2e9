//! What shaped a batch of runs (issue 21, class 5): `suite` and `robust` write the whole
//! configuration their runs were made from — structure, isolator, `[plant]`, `[sensors]`,
//! `[coil]`, `[[faults]]`, controllers, `[robust]` — as `settings.toml` beside their tables,
//! so a table can always be traced to its settings (and re-run with `--config`).

use std::path::Path;

use crate::config::Config;
use crate::error::{Error, Result};

/// The crate's version (`Cargo.toml`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit this binary was built from (`build.rs`; `-dirty` with uncommitted changes),
/// or a note when it was not built from a git checkout.
pub fn git_commit() -> &'static str {
    option_env!("MRE_GIT_COMMIT").unwrap_or("unknown (not built from a git checkout)")
}

/// The sha256 of `bytes`, as lower-case hex (record checksums, cache keys).
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    use std::fmt::Write as _;
    let d = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in d {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// The name of the file written into a batch's output folder.
pub const SETTINGS_FILE: &str = "settings.toml";

/// The text of `settings.toml` for `cfg`, `command` naming what wrote it.
pub fn settings_toml(cfg: &Config, command: &str) -> Result<String> {
    let body = toml::to_string(cfg)
        .map_err(|e| Error::config("settings", format!("cannot be written as TOML: {e}")))?;
    let oracle = if cfg.preview_oracle {
        format!(
            "# {} -- not a key of this file: re-run with --config and --preview-oracle.\n",
            crate::applies::PREVIEW_ORACLE_NOTE
        )
    } else {
        String::new()
    };
    Ok(format!(
        "# The configuration every run of this `mre-sim {command}` was made from (the record \
         options apart: each case sets its own record and level). Re-run with --config.\n\
         {oracle}{body}"
    ))
}

/// Writes `settings.toml` into `dir` (whole or not at all).
pub fn write_settings(dir: &Path, cfg: &Config, command: &str) -> Result<()> {
    let text = settings_toml(cfg, command)?;
    let p = dir.join(SETTINGS_FILE);
    crate::atomic::write_with(&p, |tmp| std::fs::write(tmp, text.as_bytes()))
}

/// The tables of the configuration that shape a run, in the order `summary.md` lists them,
/// with what each means when left at its default.
const SHAPING: [(&str, &str); 9] = [
    ("plant", "the plant is the controllers' model (no override)"),
    (
        "sensors",
        "ideal sensors (no noise, bias, quantisation or delay)",
    ),
    (
        "coil",
        "the DESIGN coil (no lag or slew limit beyond the default)",
    ),
    ("faults", "none"),
    ("structure", "the DESIGN cabinet"),
    ("isolator", "the article's parameters"),
    ("limits", "the DESIGN limits and clamp"),
    ("btu", "the DESIGN friction"),
    ("sim", "the DESIGN time steps"),
];

/// The leaves of `value` that differ from `default`, as `path = value` (TOML syntax).
fn differences(
    path: &str,
    value: &toml::Value,
    default: Option<&toml::Value>,
    out: &mut Vec<String>,
) {
    match (value, default) {
        (toml::Value::Table(t), Some(toml::Value::Table(d))) => {
            for (k, v) in t {
                differences(&format!("{path}.{k}"), v, d.get(k), out);
            }
        }
        (v, Some(d)) if v == d => {}
        (v, _) => out.push(format!("`{path} = {v}`")),
    }
}

/// A `## What shaped the runs` section for a batch's `summary.md` (issue 21, class 5): for
/// each table of [`SHAPING`], what differs from the defaults (key = value) or, when nothing
/// does, what the default means; then where the whole configuration is.
pub fn shaped_by_markdown(cfg: &Config) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("\n## What shaped the runs\n\n");
    let (Ok(now), Ok(default)) = (
        toml::Value::try_from(cfg),
        toml::Value::try_from(Config::default()),
    ) else {
        let _ = writeln!(s, "The configuration is in `{SETTINGS_FILE}`.");
        return s;
    };
    for (table, meaning) in SHAPING {
        let value = now.get(table);
        let mut diff = Vec::new();
        if let Some(v) = value {
            differences(table, v, default.get(table), &mut diff);
        }
        let text = if diff.is_empty() {
            meaning.to_string()
        } else {
            diff.join(", ")
        };
        let _ = writeln!(s, "- `[{table}]`: {text}");
    }
    if cfg.preview_oracle {
        let _ = writeln!(
            s,
            "- {} (not in `{SETTINGS_FILE}`: re-run with the flag)",
            crate::applies::PREVIEW_ORACLE_NOTE
        );
    }
    let _ = writeln!(
        s,
        "\nEvery setting is in `{SETTINGS_FILE}` beside this file (re-run with `--config {SETTINGS_FILE}`)."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A configuration with every kind of shaping section set: plant, sensors, a fault, a coil lag.
    fn shaping_config() -> Config {
        let mut cfg = Config::from_toml_named(
            "[plant.structure]\nmasses = [40.0, 40.0, 40.0]\n[sensors]\nnoise_x_m = 1e-4\n\
             [[faults]]\nkind = \"coil-open\"\nt_s = 5.0\n",
            "t.toml",
        )
        .unwrap();
        cfg.coil.tau_s = 0.03;
        cfg
    }

    #[test]
    fn the_summary_section_names_what_differs_and_says_what_the_defaults_mean() {
        let plain = shaped_by_markdown(&Config::default());
        assert!(plain.contains("- `[sensors]`: ideal sensors"), "{plain}");
        assert!(plain.contains("- `[faults]`: none"), "{plain}");
        assert!(plain.contains(SETTINGS_FILE), "{plain}");
        let cfg = shaping_config();
        let md = shaped_by_markdown(&cfg);
        assert!(
            md.contains("`plant.structure.masses = [40.0, 40.0, 40.0]`"),
            "{md}"
        );
        assert!(md.contains("`sensors.noise_x_m = 0.0001`"), "{md}");
        assert!(md.contains("`coil.tau_s = 0.03`"), "{md}");
        assert!(md.contains("coil-open"), "{md}");
        assert!(
            md.contains("- `[isolator]`: the article's parameters"),
            "{md}"
        );
    }

    #[test]
    fn the_settings_read_back_as_the_same_configuration() {
        let cfg = shaping_config();
        let text = settings_toml(&cfg, "suite").unwrap();
        let back = Config::from_toml_named(&text, "settings.toml").unwrap();
        assert_eq!(back, cfg);
        assert!(text.contains("noise_x_m = 0.0001"), "{text}");
    }

    #[test]
    fn a_preview_oracle_batch_says_so_and_its_settings_still_read_back() {
        let mut cfg = shaping_config();
        assert!(!shaped_by_markdown(&cfg).contains("--preview-oracle"));
        assert!(!settings_toml(&cfg, "suite")
            .unwrap()
            .contains("--preview-oracle"));
        assert!(crate::applies::run_warnings(&cfg, mre_control::nmpc::NMPC).is_empty());
        cfg.preview_oracle = true;
        let md = shaped_by_markdown(&cfg);
        assert!(
            md.contains("--preview-oracle: nmpc was handed the TRUE future"),
            "{md}"
        );
        let text = settings_toml(&cfg, "suite").unwrap();
        assert!(
            text.contains("# --preview-oracle: nmpc was handed"),
            "{text}"
        );
        // The flag is not a key: the file reads back as the configuration without it.
        let back = Config::from_toml_named(&text, "settings.toml").unwrap();
        assert!(!back.preview_oracle);
        cfg.preview_oracle = false;
        assert_eq!(back, cfg);
        cfg.preview_oracle = true;
        let w = crate::applies::run_warnings(&cfg, mre_control::nmpc::NMPC);
        assert_eq!(w, [crate::applies::PREVIEW_ORACLE_NOTE]);
        // The suite's sweep and fixed base take no preview: nothing to record for them.
        assert!(crate::applies::run_warnings(&cfg, "passive").is_empty());
    }
}
