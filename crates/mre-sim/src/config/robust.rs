//! `[robust]`: the mismatch ranges of `mre-sim robust` (pure data, checked by
//! [`RobustConfig::validate`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How a factor is drawn around 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Uniform on [1 − h, 1 + h].
    #[default]
    Uniform,
    /// Normal of standard deviation h/2, truncated to [1 − h, 1 + h] (by redrawing).
    Normal,
}

/// `[robust]`: the mismatch ranges, as half-widths h of relative factors (0.2: ±20 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustConfig {
    /// Uniform or truncated normal.
    pub distribution: Distribution,
    /// Floor masses, each floor its own factor.
    pub mass: f64,
    /// Storey stiffnesses, each storey its own factor.
    pub stiffness: f64,
    /// Storey dampings.
    pub damping: f64,
    /// Every isolator parameter, each its own factor.
    pub isolator: f64,
    /// The BTU rolling-resistance coefficient.
    pub btu_mu: f64,
    /// Sensor noise: standard deviation as a fraction of each channel's RMS (–).
    pub noise_fraction: f64,
    /// Delay: a whole number of control periods, uniform from 0 to this.
    pub delay_max_periods: i64,
}

impl Default for RobustConfig {
    /// ±20 % on masses, storey stiffness and every isolator parameter, noise 1 % of the
    /// signal's RMS, delay 0–1 period (issue 13).
    fn default() -> Self {
        Self {
            distribution: Distribution::Uniform,
            mass: 0.2,
            stiffness: 0.2,
            damping: 0.0,
            isolator: 0.2,
            btu_mu: 0.0,
            noise_fraction: 0.01,
            delay_max_periods: 1,
        }
    }
}

impl RobustConfig {
    /// Checks the ranges; errors name the key.
    pub fn validate(&self) -> Result<()> {
        for (key, h, what) in [
            ("robust.mass", self.mass, "a floor mass"),
            ("robust.stiffness", self.stiffness, "a storey stiffness"),
            ("robust.damping", self.damping, "a storey damping"),
            (
                "robust.isolator",
                self.isolator,
                "the isolator stiffness k0",
            ),
            ("robust.btu_mu", self.btu_mu, "the BTU coefficient"),
        ] {
            if !(h.is_finite() && h >= 0.0) {
                return Err(Error::config(
                    key,
                    format!("a half-width must be finite and >= 0, got {h}"),
                ));
            }
            if h >= 1.0 {
                return Err(Error::config(
                    key,
                    format!(
                        "a half-width of {h} (±{:.0} %) makes {what} non-positive; it must be below 1",
                        h * 100.0
                    ),
                ));
            }
        }
        if !(self.noise_fraction.is_finite() && self.noise_fraction >= 0.0) {
            return Err(Error::config(
                "robust.noise_fraction",
                format!("must be finite and >= 0, got {}", self.noise_fraction),
            ));
        }
        if !(0..=1000).contains(&self.delay_max_periods) {
            return Err(Error::config(
                "robust.delay_max_periods",
                format!(
                    "a delay is 0 to 1000 whole control periods, got {}",
                    self.delay_max_periods
                ),
            ));
        }
        Ok(())
    }
}
