//! Settings with nothing to apply to (issue 21, class 4): a `[controllers.<law>]` section set
//! for a run of another controller, `[sensors]`/`[coil]`/`[[faults]]` on the fixed base, a
//! `tune` key the controller never reads. Each is either refused (where the user's intent
//! cannot be met: tuning a key nobody reads) or warned (where the run is still what was
//! asked: one configuration shared by several controllers, as `compare` and `suite` do).

use mre_control::registry::{self, ControllersConfig};

use crate::config::Config;
use crate::error::{Error, Result};

/// The `[controllers.…]` sections a controller reads (its own settings, and for the MPCs the
/// network and the secondary stage).
pub fn sections_read_by(controller: &str) -> &'static [&'static str] {
    match controller {
        "passive" => &["passive"],
        "on-off" => &["on_off"],
        "lyapunov" => &["lyapunov"],
        "clipped-optimal" => &["clipped_optimal"],
        "lqr-inverse" => &["lqr_inverse"],
        "sliding-mode" => &["sliding_mode"],
        registry::NMPC => &["nmpc"],
        mre_control::planar_registry::PLANAR_NMPC => &["planar_nmpc"],
        mre_control::planar_registry::PLANAR_MPC_NN => &["mpc", "nn", "inverse", "planar_mpc"],
        mre_control::planar_registry::PLANAR_MPC_ANALYTIC => &["mpc", "inverse", "planar_mpc"],
        c if c.starts_with(registry::MPC_NN) => &["mpc", "nn", "inverse"],
        c if c.starts_with(registry::MPC_ANALYTIC) => &["mpc", "inverse"],
        _ => &[],
    }
}

/// The `[controllers.…]` sections that differ from their defaults.
pub fn sections_set(cfg: &ControllersConfig) -> Vec<String> {
    let (Ok(toml::Value::Table(ours)), Ok(toml::Value::Table(base))) = (
        toml::Value::try_from(cfg),
        toml::Value::try_from(ControllersConfig::default()),
    ) else {
        return Vec::new();
    };
    ours.iter()
        .filter(|(k, v)| base.get(*k) != Some(*v))
        .map(|(k, _)| k.clone())
        .collect()
}

/// Warnings of a run of `controller` on `cfg`: settings it does not read.
/// What a run made with `--preview-oracle` records of it (the flag is not a TOML key, so the
/// run's summary and a batch's `summary.md` / `settings.toml` say it here).
pub const PREVIEW_ORACLE_NOTE: &str = "--preview-oracle: nmpc was handed the TRUE future ground \
     acceleration over its horizon (a study; no deployable controller has it)";

pub fn run_warnings(cfg: &Config, controller: &str) -> Vec<String> {
    let mut w = Vec::new();
    if controller == registry::FIXED_BASE {
        let mut idle = Vec::new();
        if !cfg.sensors.is_perfect() {
            idle.push("[sensors]");
        }
        if cfg.coil.tau_s != 0.0 || cfg.coil.slew_a_per_s != 0.0 {
            idle.push("[coil]");
        }
        if !cfg.faults.is_empty() {
            idle.push("[[faults]]");
        }
        if !idle.is_empty() {
            w.push(format!(
                "{} set, but the fixed base has no isolator, coil or controller: not applied to \
                 this run",
                idle.join(", ")
            ));
        }
        return w;
    }
    if cfg.preview_oracle && controller == mre_control::nmpc::NMPC {
        w.push(PREVIEW_ORACLE_NOTE.to_string());
    }
    if controller == mre_control::nmpc::NMPC {
        w.extend(nmpc_lag_note(cfg));
        w.extend(nmpc_lag_replaced(cfg).into_iter().map(|(_, m)| m));
    }
    let read = sections_read_by(controller);
    for s in sections_set(&cfg.controllers) {
        if !read.contains(&s.as_str()) {
            w.push(format!(
                "[controllers.{s}] is set, but controller `{controller}` does not read it: not \
                 applied to this run"
            ));
        }
    }
    w
}

/// nmpc's `[controllers.nmpc.lag]` set away from its defaults on a run that models no coil lag
/// (neither `coil_tau_s` nor the run's `[coil] tau_s` through `coil_lag_from_run`): the
/// lag-aware weights do nothing there (`nmpc/lag.rs`).
fn nmpc_lag_note(cfg: &Config) -> Option<String> {
    let ns = cfg.controllers.nmpc.with_run_lag(cfg.coil.tau_s);
    (!ns.lag_modelled() && ns.lag != mre_control::nmpc::LagOverrides::default()).then(|| {
        "[controllers.nmpc.lag] is set, but this run models no coil lag (`[coil] tau_s` or \
         `coil_tau_s`): the lag-aware weights are not applied"
            .to_string()
    })
}

/// A `[controllers.nmpc]` key set away from its default on a run that models a coil lag, where
/// `[controllers.nmpc.lag]` (its default or the user's) replaces it: the value the user wrote
/// would otherwise be silently not the one the run uses. Each item: the key and the warning.
pub fn nmpc_lag_replaced(cfg: &Config) -> Vec<(&'static str, String)> {
    let ns = cfg.controllers.nmpc.with_run_lag(cfg.coil.tau_s);
    if !ns.lag_modelled() {
        return Vec::new();
    }
    let (d, e) = (mre_control::nmpc::NmpcSettings::default(), ns.effective());
    [
        ("weight_rate", ns.weight_rate, d.weight_rate, e.weight_rate),
        (
            "weight_accel_rate",
            ns.weight_accel_rate,
            d.weight_accel_rate,
            e.weight_accel_rate,
        ),
        (
            "weight_terminal",
            ns.weight_terminal,
            d.weight_terminal,
            e.weight_terminal,
        ),
        (
            "terminal_current_a",
            ns.terminal_current_a,
            d.terminal_current_a,
            e.terminal_current_a,
        ),
        (
            "weight_hardening",
            ns.weight_hardening,
            d.weight_hardening,
            e.weight_hardening,
        ),
        (
            "weight_current",
            ns.weight_current,
            d.weight_current,
            e.weight_current,
        ),
        (
            "weight_stroke",
            ns.weight_stroke,
            d.weight_stroke,
            e.weight_stroke,
        ),
        (
            "intensity_power",
            ns.intensity_power,
            d.intensity_power,
            e.intensity_power,
        ),
    ]
    .into_iter()
    .filter(|&(_, own, default, used)| own != default && used != own)
    .map(|(key, own, _, used)| {
        let m = format!(
            "controllers.nmpc.{key} = {own} is replaced by controllers.nmpc.lag.{key} = {used} \
             on this run, which models a coil lag; set controllers.nmpc.lag.{key} to choose the \
             value under a lag"
        );
        (key, m)
    })
    .collect()
}

/// Refuses a `tune` grid key that `controller` never reads (every candidate would be the same
/// run) and a key given twice (the second would silently replace the first).
pub fn check_tune_keys(controller: &str, keys: &[&str]) -> Result<()> {
    for (k, key) in keys.iter().enumerate() {
        if keys[..k].contains(key) {
            return Err(Error::config(
                "tune",
                format!("--param `{key}` is given twice; give all its values once (KEY=V1,V2,…)"),
            ));
        }
        if let Some(rest) = key.strip_prefix("controllers.") {
            let section = rest.split('.').next().unwrap_or("");
            let read = sections_read_by(controller);
            if !read.contains(&section) {
                return Err(Error::config(
                    "tune",
                    format!(
                        "--param `{key}`: controller `{controller}` does not read \
                         [controllers.{section}] (it reads {}); every candidate would be the same run",
                        read.iter()
                            .map(|s| format!("[controllers.{s}]"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
    }
    Ok(())
}
