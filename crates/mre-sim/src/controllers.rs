//! Controllers by name, built from the configuration: the one place the CLI, `compare` and the
//! Python module turn a name into a [`Controller`].

use mre_control::{Command, Controller, Diagnostics, Measurement};
use mre_model::{Isolator, Real};
use serde::{Deserialize, Serialize};

/// The name of the fixed-base configuration (a plant, not a controller).
pub const FIXED_BASE: &str = "fixed-base";

/// Settings of the constant-current controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PassiveConfig {
    /// Coil current (A), clamped to the safe range at every step.
    pub current: f64,
}

impl Default for PassiveConfig {
    fn default() -> Self {
        Self { current: 0.0 }
    }
}

/// Controller settings, one table per controller (`[controllers.passive]`, …).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllersConfig {
    /// `passive`.
    pub passive: PassiveConfig,
}

/// Names accepted by [`build`] (plus [`FIXED_BASE`] for the plant).
pub const NAMES: &[&str] = &["passive"];

/// A constant current through the safety clamp.
#[derive(Debug, Clone, Copy)]
pub struct ConstantCurrent<T> {
    isolator: Isolator<T>,
    current: T,
}

impl<T: Real> ConstantCurrent<T> {
    /// A constant-current controller (A).
    pub fn new(isolator: Isolator<T>, current: T) -> Self {
        Self { isolator, current }
    }
}

impl<T: Real, const N: usize> Controller<T, N> for ConstantCurrent<T> {
    fn name(&self) -> &'static str {
        "passive"
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        let i = self.isolator.clamp_current(m.state.x[0], self.current);
        Command {
            current: i,
            force_desired: None,
            diag: Diagnostics {
                clamped: i < self.current,
                ..Default::default()
            },
        }
    }

    fn reset(&mut self) {}
}

/// Builds a controller by name for the reference cabinet.
pub fn build(
    name: &str,
    cfg: &crate::config::Config,
) -> anyhow::Result<Box<dyn Controller<f64, 3>>> {
    let iso = cfg.isolator()?;
    match name {
        "passive" => {
            let c = cfg.controllers.passive.current;
            if !(c.is_finite() && c >= 0.0) {
                anyhow::bail!(
                    "controllers.passive.current must be a finite current >= 0 A, got {c}"
                );
            }
            Ok(Box::new(ConstantCurrent::new(iso, c)))
        }
        other => anyhow::bail!(
            "unknown controller `{other}`; known: {FIXED_BASE}, {}",
            NAMES.join(", ")
        ),
    }
}
