//! Controllers by name, built from the configuration: the one place the CLI, `compare` and the
//! Python module turn a name into a [`Controller`].

use mre_control::baselines::{
    self, BaselineConfig, ClippedOptimalSettings, LqrSettings, LyapunovSettings, OnOffSettings,
    PassiveSettings, SlidingModeSettings,
};
use mre_control::mpc::{AnyMpc, BandMode, MpcSettings};
use mre_control::nn::NnInverse;
use mre_control::{AnalyticInverse, Controller, TwoStage};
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
    /// The MPC of `mpc-nn` and `mpc-analytic` (its `ts` is the run's `[sim] ts`).
    pub mpc: MpcSettings,
    /// The neural-network inverse of `mpc-nn`.
    pub nn: NnConfig,
}

/// Settings of the neural-network inverse model.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NnConfig {
    /// Weights file (JSON from `mre-sim train`); default the network compiled in from
    /// `data/nn_inverse.json`.
    pub weights: Option<std::path::PathBuf>,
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

/// The article's controller: MPC desired force, neural-network inverse (DESIGN §5).
pub const MPC_NN: &str = "mpc-nn";
/// MPC desired force, analytic inverse of the isolator model (DESIGN §2, §5.1).
pub const MPC_ANALYTIC: &str = "mpc-analytic";

/// Names accepted by [`build`] (plus [`FIXED_BASE`] for the plant), in table order.
pub const NAMES: &[&str] = &[
    MPC_NN,
    MPC_ANALYTIC,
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
    if name == MPC_NN || name == MPC_ANALYTIC {
        let mut ms = cfg.controllers.mpc;
        if ms.ts != MpcSettings::default().ts && (ms.ts - ts).abs() > 1e-12 {
            anyhow::bail!(
                "controllers.mpc.ts = {} s differs from sim.ts = {ts} s: set the control period once, in [sim]",
                ms.ts
            );
        }
        ms.ts = ts;
        let mpc = AnyMpc::<FLOORS, STATES>::new(&ms, &building, iso, btu)
            .map_err(|e| anyhow::anyhow!("controller {name}: {e}"))?;
        if name == MPC_ANALYTIC {
            return Ok(Box::new(TwoStage::new(
                MPC_ANALYTIC,
                mpc,
                AnalyticInverse::new(iso),
                iso,
                btu,
            )));
        }
        let nn = match &cfg.controllers.nn.weights {
            None => NnInverse::<f64>::default_network_with(iso),
            Some(p) => NnInverse::<f64>::load(p, iso)
                .map_err(|e| anyhow::anyhow!("controller {name}: {e}"))?,
        };
        return Ok(Box::new(TwoStage::new(MPC_NN, mpc, nn, iso, btu)));
    }
    anyhow::bail!(
        "unknown controller `{name}`; known: {FIXED_BASE}, {}",
        NAMES.join(", ")
    )
}

/// The semi-active band option of the MPC, for labels such as `mpc-nn-band-none`.
pub fn band_label(b: BandMode) -> &'static str {
    match b {
        BandMode::None => "none",
        BandMode::First => "first",
        BandMode::Horizon => "horizon",
    }
}
