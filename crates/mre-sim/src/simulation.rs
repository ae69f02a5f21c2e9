//! The typed entry point for library users: a [`Simulation`] built over a [`Config`] by
//! [`SimulationBuilder`], a [`Controller`] with its own typed settings, one [`RunResult`].
//!
//! The command line and TOML files name a controller by string and set its settings by
//! dotted keys (`controllers.mpc.horizon`); both end in the same settings types, the tables of
//! [`ControllersConfig`]: [`Controller::configured`] reads a named controller's settings out
//! of a configuration, [`Controller::apply`] writes them back into one. What is validated (the
//! record, the structure, the plant) is checked once by [`SimulationBuilder::build`] and kept
//! private in the [`Scenario`] it builds.

use mre_control::baselines;
use mre_control::registry::{self, FIXED_BASE, MPC_ANALYTIC, MPC_NN, NMPC};

// The settings types, re-exported so that a library user needs no other crate.
pub use mre_control::baselines::{
    ClippedOptimalSettings, LqrSettings, LyapunovSettings, OnOffSettings, PassiveSettings,
    SlidingModeSettings,
};
pub use mre_control::mpc::MpcSettings;
pub use mre_control::nmpc::NmpcSettings;
pub use mre_control::registry::{ControllersConfig, InverseConfig, NnConfig};

use crate::config::{Config, StructureConfig};
use crate::error::{Error, Result};
use crate::record::GroundMotion;
use crate::report::Summary;
use crate::scenario::Scenario;
use crate::sim::RunOutput;

/// Settings of `mpc-nn`: the MPC's desired force, the network inverse and the secondary stage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MpcNnSettings {
    /// The MPC (`[controllers.mpc]`; its `ts` is the run's control period).
    pub mpc: MpcSettings,
    /// The network inverse (`[controllers.nn]`).
    pub nn: NnConfig,
    /// The energy rule and the stroke guard (`[controllers.inverse]`).
    pub inverse: InverseConfig,
}

/// Settings of `mpc-analytic`: the MPC's desired force and the secondary stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MpcAnalyticSettings {
    /// The MPC (`[controllers.mpc]`).
    pub mpc: MpcSettings,
    /// The energy rule and the stroke guard (`[controllers.inverse]`).
    pub inverse: InverseConfig,
}

/// A controller with its settings (or the fixed base, the reference plant without isolator).
// `Nmpc(NmpcSettings)` is the largest variant (416 B with the peak-memory keys); a controller is
// built once per run, so its size does not matter and boxing it would change every match.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Controller {
    /// The cabinet on a fixed base (storey 1 to the ground instead of the isolator).
    FixedBase,
    /// A constant current.
    Passive(PassiveSettings<f64>),
    /// Two-level on-off.
    OnOff(OnOffSettings<f64>),
    /// Lyapunov-based switching.
    Lyapunov(LyapunovSettings<f64>),
    /// Clipped-optimal (LQR desired force, switched current).
    ClippedOptimal(ClippedOptimalSettings<f64>),
    /// LQR desired force through the analytic inverse.
    LqrInverse(LqrSettings<f64>),
    /// Sliding mode.
    SlidingMode(SlidingModeSettings<f64>),
    /// The article's controller: MPC desired force, network inverse (DESIGN §5).
    MpcNn(MpcNnSettings),
    /// MPC desired force, analytic inverse (DESIGN §5.1).
    MpcAnalytic(MpcAnalyticSettings),
    /// The current-input nonlinear MPC (DESIGN §13).
    Nmpc(NmpcSettings),
}

impl Controller {
    /// The controller's name, as the command line and `summary.json` write it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::FixedBase => FIXED_BASE,
            Self::Passive(_) => baselines::PASSIVE,
            Self::OnOff(_) => baselines::ON_OFF,
            Self::Lyapunov(_) => baselines::LYAPUNOV,
            Self::ClippedOptimal(_) => baselines::CLIPPED_OPTIMAL,
            Self::LqrInverse(_) => baselines::LQR_INVERSE,
            Self::SlidingMode(_) => baselines::SLIDING_MODE,
            Self::MpcNn(_) => MPC_NN,
            Self::MpcAnalytic(_) => MPC_ANALYTIC,
            Self::Nmpc(_) => NMPC,
        }
    }

    /// The controller named `name` (the command line's names) with its settings read from
    /// `settings` (the TOML's `[controllers.…]` tables); unknown names are refused.
    pub fn configured(name: &str, settings: &ControllersConfig) -> Result<Self> {
        let s = settings;
        Ok(match name {
            FIXED_BASE => Self::FixedBase,
            baselines::PASSIVE => Self::Passive(s.passive),
            baselines::ON_OFF => Self::OnOff(s.on_off),
            baselines::LYAPUNOV => Self::Lyapunov(s.lyapunov),
            baselines::CLIPPED_OPTIMAL => Self::ClippedOptimal(s.clipped_optimal),
            baselines::LQR_INVERSE => Self::LqrInverse(s.lqr_inverse),
            baselines::SLIDING_MODE => Self::SlidingMode(s.sliding_mode),
            MPC_NN => Self::MpcNn(MpcNnSettings {
                mpc: s.mpc,
                nn: s.nn.clone(),
                inverse: s.inverse,
            }),
            MPC_ANALYTIC => Self::MpcAnalytic(MpcAnalyticSettings {
                mpc: s.mpc,
                inverse: s.inverse,
            }),
            NMPC => Self::Nmpc(s.nmpc),
            _ => {
                return Err(registry::RegistryError::Unknown { name: name.into() }.into());
            }
        })
    }

    /// Writes this controller's settings into their tables of `settings` (the others are
    /// left as they are).
    pub fn apply(&self, settings: &mut ControllersConfig) {
        let s = settings;
        match self {
            Self::FixedBase => {}
            Self::Passive(p) => s.passive = *p,
            Self::OnOff(p) => s.on_off = *p,
            Self::Lyapunov(p) => s.lyapunov = *p,
            Self::ClippedOptimal(p) => s.clipped_optimal = *p,
            Self::LqrInverse(p) => s.lqr_inverse = *p,
            Self::SlidingMode(p) => s.sliding_mode = *p,
            Self::MpcNn(p) => {
                s.mpc = p.mpc;
                s.nn = p.nn.clone();
                s.inverse = p.inverse;
            }
            Self::MpcAnalytic(p) => {
                s.mpc = p.mpc;
                s.inverse = p.inverse;
            }
            Self::Nmpc(p) => s.nmpc = *p,
        }
    }
}

/// What a run gives: its summary (the contents of `summary.json`) and its output (the time
/// series and the counters).
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary.
    pub summary: Summary,
    /// The time series, counters and divergence time.
    pub output: RunOutput,
}

impl From<(Summary, RunOutput)> for RunResult {
    fn from((summary, output): (Summary, RunOutput)) -> Self {
        Self { summary, output }
    }
}

/// A checked run, ready to go: a [`Scenario`] (configuration, record, duration) and a
/// [`Controller`]. Built by [`Simulation::builder`].
#[derive(Debug, Clone)]
pub struct Simulation {
    scenario: Scenario,
    controller: Controller,
}

impl Simulation {
    /// A builder over the default configuration (the reference cabinet on El Centro, the
    /// `mpc-nn` controller with its default settings).
    pub fn builder() -> SimulationBuilder {
        SimulationBuilder::new(Config::default())
    }

    /// The checked scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Runs the controller on the scenario.
    pub fn run(&self) -> Result<RunResult> {
        self.scenario
            .run(self.controller.name())
            .map(RunResult::from)
    }
}

/// Builds a [`Simulation`]: each method sets one part of the configuration; [`build`]
/// checks the whole and loads the record.
///
/// [`build`]: SimulationBuilder::build
#[derive(Debug, Clone)]
#[must_use]
pub struct SimulationBuilder {
    config: Config,
    controller: Option<Controller>,
    ground: Option<GroundMotion>,
    floors: Option<usize>,
}

impl SimulationBuilder {
    /// A builder over `config` (e.g. read from a TOML file with [`Config::read`]); its
    /// controller settings are those of the configuration until [`controller`] sets one.
    ///
    /// [`controller`]: SimulationBuilder::controller
    pub fn new(config: Config) -> Self {
        Self {
            config,
            controller: None,
            ground: None,
            floors: None,
        }
    }

    /// The record by name (a bundled record such as `elcentro`, `sylmar`, or a path to an
    /// `.AT2` or `.csv` file).
    pub fn record(mut self, name: impl Into<String>) -> Self {
        self.config.record.name = name.into();
        self.ground = None;
        self
    }

    /// A record given as data (its own name is kept).
    pub fn ground_motion(mut self, ground: GroundMotion) -> Self {
        self.ground = Some(ground);
        self
    }

    /// Scales the record to this peak ground acceleration (g).
    pub fn pga(mut self, pga_g: f64) -> Self {
        self.config.record.pga_g = Some(pga_g);
        self
    }

    /// Scales the record by this factor (–); exclusive with [`pga`](Self::pga).
    pub fn scale(mut self, factor: f64) -> Self {
        self.config.record.scale = factor;
        self
    }

    /// Simulates only the first `seconds` of the record (s).
    pub fn duration(mut self, seconds: f64) -> Self {
        self.config.record.duration = Some(seconds);
        self
    }

    /// A cabinet of `n` reference floors (each floor and storey as in the default cabinet,
    /// DESIGN §3: 30 kg, 2.15e5 N/m, 228 N·s/m); 1 to [`mre_model::MAX_FLOORS`].
    pub fn floors(mut self, n: usize) -> Self {
        self.floors = Some(n);
        self
    }

    /// The controller and its settings.
    pub fn controller(mut self, controller: Controller) -> Self {
        self.controller = Some(controller);
        self
    }

    /// Checks the configuration, loads and scales the record: the [`Simulation`], or the
    /// error that names the key at fault.
    pub fn build(self) -> Result<Simulation> {
        let mut config = self.config;
        if let Some(n) = self.floors {
            if n == 0 || n > mre_model::MAX_FLOORS {
                return Err(Error::config(
                    "structure.masses",
                    format!(
                        "{n} floors asked; a structure has 1 to {} floors",
                        mre_model::MAX_FLOORS
                    ),
                ));
            }
            let one = StructureConfig::default();
            config.structure = StructureConfig {
                masses: vec![one.masses[0]; n],
                stiffness: vec![one.stiffness[0]; n],
                damping: vec![one.damping[0]; n],
            };
        }
        let controller = match self.controller {
            Some(c) => {
                c.apply(&mut config.controllers);
                c
            }
            None => Controller::configured(MPC_NN, &config.controllers)?,
        };
        let scenario = match self.ground {
            Some(g) => Scenario::with_record(config, g)?,
            None => Scenario::new(config)?,
        };
        Ok(Simulation {
            scenario,
            controller,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_maps_to_its_settings_and_back() {
        let mut s = ControllersConfig::default();
        s.passive.current_a = 1.25;
        s.mpc.horizon = 7;
        s.nmpc.substeps = 3;
        for name in std::iter::once(FIXED_BASE).chain(registry::NAMES) {
            let c = Controller::configured(name, &s).unwrap();
            assert_eq!(c.name(), name);
            let mut back = ControllersConfig::default();
            c.apply(&mut back);
            assert_eq!(Controller::configured(name, &back).unwrap(), c, "{name}");
        }
        assert!(Controller::configured("mpc", &s).is_err());
    }

    #[test]
    fn the_builder_runs_what_the_named_run_runs() {
        let settings = PassiveSettings { current_a: 2.0 };
        let sim = Simulation::builder()
            .duration(1.0)
            .floors(2)
            .controller(Controller::Passive(settings))
            .build()
            .unwrap();
        let res = sim.run().unwrap();
        let mut cfg = Config::default();
        cfg.record.duration = Some(1.0);
        cfg.structure.masses.truncate(2);
        cfg.structure.stiffness.truncate(2);
        cfg.structure.damping.truncate(2);
        cfg.controllers.passive.current_a = 2.0;
        let (s, out) = Scenario::new(cfg).unwrap().run("passive").unwrap();
        assert_eq!(res.summary.peak_abs_accel_mps2, s.peak_abs_accel_mps2);
        assert_eq!(res.output.trace.x, out.trace.x);
        assert_eq!(res.summary.peak_abs_accel_mps2.len(), 2);
    }

    #[test]
    fn a_floor_count_out_of_range_is_refused_with_its_key() {
        for n in [0, mre_model::MAX_FLOORS + 1] {
            let e = Simulation::builder().floors(n).build().unwrap_err();
            assert!(e.to_string().starts_with("structure.masses"), "{e}");
        }
    }
}
