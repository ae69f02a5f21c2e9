//! Controllers by name, built from the configuration: the one place the CLI, `compare` and the
//! Python module turn a name into a [`Controller`].

use mre_control::baselines::{
    self, BaselineConfig, ClippedOptimalSettings, LqrSettings, LyapunovSettings, OnOffSettings,
    PassiveSettings, SlidingModeSettings,
};
use mre_control::Controller;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::scenario::FLOORS;

/// The name of the fixed-base configuration (a plant, not a controller).
pub const FIXED_BASE: &str = "fixed-base";

/// State size of the reference cabinet.
const STATES: usize = 2 * FLOORS;

/// Controller settings, one table per controller (`[controllers.passive]`,
/// `[controllers.on_off]`, …); every table and field is optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllersConfig {
    /// `passive`: constant current.
    pub passive: PassiveSettings<f64>,
    /// `on-off`.
    pub on_off: OnOffSettings<f64>,
    /// `lyapunov`.
    pub lyapunov: LyapunovSettings<f64>,
    /// `clipped-optimal`.
    pub clipped_optimal: ClippedOptimalSettings<f64>,
    /// `lqr-inverse`.
    pub lqr_inverse: LqrSettings<f64>,
    /// `sliding-mode`.
    pub sliding_mode: SlidingModeSettings<f64>,
}

impl ControllersConfig {
    fn baselines(&self) -> BaselineConfig<f64> {
        BaselineConfig {
            passive: self.passive,
            on_off: self.on_off,
            lyapunov: self.lyapunov,
            clipped_optimal: self.clipped_optimal,
            lqr_inverse: self.lqr_inverse,
            sliding_mode: self.sliding_mode,
        }
    }
}

/// Names accepted by [`build`] (plus [`FIXED_BASE`] for the plant), in table order.
pub const NAMES: &[&str] = &[
    baselines::PASSIVE,
    baselines::ON_OFF,
    baselines::LYAPUNOV,
    baselines::CLIPPED_OPTIMAL,
    baselines::LQR_INVERSE,
    baselines::SLIDING_MODE,
];

/// Builds a controller by name for the reference cabinet.
pub fn build(name: &str, cfg: &Config) -> anyhow::Result<Box<dyn Controller<f64, FLOORS>>> {
    let iso = cfg.isolator()?;
    let building = cfg.building::<FLOORS>()?;
    let btu = cfg.btu(building.total_mass())?;
    let ts = cfg.sim.ts;
    if baselines::NAMES.contains(&name) {
        let c = baselines::build::<f64, FLOORS, STATES>(
            name,
            iso,
            btu,
            building,
            ts,
            &cfg.controllers.baselines(),
        )
        .map_err(|e| anyhow::anyhow!("controller {name}: {e}"))?;
        return Ok(Box::new(c));
    }
    anyhow::bail!(
        "unknown controller `{name}`; known: {FIXED_BASE}, {}",
        NAMES.join(", ")
    )
}
