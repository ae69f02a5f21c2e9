//! A scenario: the configuration with its record loaded, ready to run any controller on it.

use std::path::Path;

use mre_model::{FixedBasePlant, IsolatedPlant};

use crate::config::Config;
use crate::controllers::{self, FIXED_BASE};
use crate::record::GroundMotion;
use crate::report::{write_timeseries, RunInfo, Summary};
use crate::sim::{run_fixed_base, run_isolated, Actuator, RunOutput};

/// Floors of the reference cabinet, the case the command line runs.
pub const FLOORS: usize = mre_model::CABINET_FLOORS;

/// A configuration with its record loaded and scaled.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The configuration.
    pub config: Config,
    /// The ground motion, scaled (m/s²).
    pub record: GroundMotion,
    /// Duration to simulate (s).
    pub duration: f64,
}

impl Scenario {
    /// Loads the record named in the configuration and checks the whole setup.
    pub fn new(config: Config) -> anyhow::Result<Self> {
        let record = crate::record::resolve(&config.record.name)?;
        let scale = config.record.scale;
        let record = record
            .scaled(scale)
            .map_err(|e| anyhow::anyhow!("record scale: {e}"))?;
        let duration = match config.record.duration {
            None => record.duration(),
            Some(d) if d.is_finite() && d > 0.0 => d.min(record.duration()),
            Some(d) => {
                anyhow::bail!("record duration must be a positive number of seconds, got {d}")
            }
        };
        config.sim.validate()?;
        // Check the plant once here so that every run below reports the same error.
        let b = config.building::<FLOORS>()?;
        config.isolator()?;
        config.btu(b.total_mass())?;
        Ok(Self {
            config,
            record,
            duration,
        })
    }

    fn info(&self, controller: &str, envelope: Option<f64>) -> RunInfo {
        RunInfo {
            controller: controller.to_string(),
            record: self.record.name.clone(),
            scale: self.config.record.scale,
            duration_s: self.duration,
            dt_s: self.config.sim.dt,
            ts_s: self.config.sim.ts,
            envelope_m: envelope,
        }
    }

    /// Runs the fixed base or a named controller on the isolator.
    pub fn run(&self, controller: &str) -> anyhow::Result<(Summary, RunOutput<FLOORS>)> {
        self.run_with(controller, Actuator::Device)
    }

    /// As [`run`](Self::run), choosing the actuator (the ideal one imposes the desired force).
    pub fn run_with(
        &self,
        controller: &str,
        actuator: Actuator,
    ) -> anyhow::Result<(Summary, RunOutput<FLOORS>)> {
        let cfg = &self.config;
        let building = cfg.building::<FLOORS>()?;
        let ground = &self.record;
        if controller == FIXED_BASE {
            let out = run_fixed_base(
                &FixedBasePlant { building },
                ground,
                self.duration,
                &cfg.sim,
            )?;
            return Ok((Summary::new(&self.info(controller, None), &out), out));
        }
        let isolator = cfg.isolator()?;
        let plant = IsolatedPlant {
            building,
            isolator,
            btu: cfg.btu(building.total_mass())?,
        };
        let mut ctl = controllers::build(controller, cfg)?;
        let out = run_isolated(
            &plant,
            ctl.as_mut(),
            ground,
            self.duration,
            &cfg.sim,
            actuator,
        )?;
        let info = self.info(controller, Some(isolator.limits().envelope_m));
        Ok((Summary::new(&info, &out), out))
    }

    /// Runs and writes `summary.json` and `timeseries.csv` into `dir` (created if needed).
    pub fn run_to_dir(
        &self,
        controller: &str,
        dir: &Path,
    ) -> anyhow::Result<(Summary, RunOutput<FLOORS>)> {
        let (summary, out) = self.run(controller)?;
        write_run(dir, &summary, &out)?;
        Ok((summary, out))
    }
}

/// Writes a run's `summary.json` and `timeseries.csv` into `dir`.
pub fn write_run(dir: &Path, summary: &Summary, out: &RunOutput<FLOORS>) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    summary
        .write_json(&dir.join("summary.json"))
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", dir.join("summary.json").display()))?;
    write_timeseries(&dir.join("timeseries.csv"), out).map_err(|e| {
        anyhow::anyhow!("cannot write {}: {e}", dir.join("timeseries.csv").display())
    })?;
    Ok(())
}
