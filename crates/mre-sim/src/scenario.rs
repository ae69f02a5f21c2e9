//! A scenario: the configuration with its record loaded, ready to run any controller on it.
//!
//! The structure's number of floors (1 to [`MAX_FLOORS`]) is known only at run time; it
//! is turned into the const generics of the core in one place, the `with_floors!` macro
//! below, through which [`Scenario::run`], [`Scenario::run_external`],
//! [`Scenario::first_periods`] and the structure check dispatch to their `<N, 2N>` instance.

use std::path::Path;

use mre_control::registry::{self, FIXED_BASE};
use mre_model::{FixedBasePlant, MAX_FLOORS};

use crate::config::Config;
use crate::error::{Error, Result};
use crate::record::GroundMotion;
use crate::report::{write_timeseries, RunInfo, Summary};
use crate::sim::{run_fixed_base, RunOutput};

/// Calls `f::<N, 2N>(args…)` for the run-time floor count `n` (1 to [`MAX_FLOORS`]): the one
/// place where the size of the structure becomes a const generic.
macro_rules! with_floors {
    ($n:expr, $f:ident($($arg:expr),*)) => {
        match $n {
            1 => $f::<1, 2>($($arg),*),
            2 => $f::<2, 4>($($arg),*),
            3 => $f::<3, 6>($($arg),*),
            4 => $f::<4, 8>($($arg),*),
            5 => $f::<5, 10>($($arg),*),
            6 => $f::<6, 12>($($arg),*),
            n => Err(Error::config(
                "structure.masses",
                format!("has {n} entries; a structure has 1 to {MAX_FLOORS} floors"),
            )),
        }
    };
}

/// A configuration with its record loaded and scaled.
#[derive(Debug, Clone)]
///
/// What [`Scenario::new`] checked stays as checked: the fields are read through accessors.
pub struct Scenario {
    config: Config,
    record: GroundMotion,
    duration: f64,
    scale: f64,
    warnings: Vec<String>,
    floors: usize,
}

impl Scenario {
    /// The part of the scenario the closed loop reads.
    pub(crate) fn loop_setup(&self) -> crate::closed_loop::LoopSetup<'_> {
        crate::closed_loop::LoopSetup {
            config: &self.config,
            record: &self.record,
            duration: self.duration,
            warnings: &self.warnings,
        }
    }

    /// Loads the record named in the configuration and checks the whole setup.
    pub fn new(config: Config) -> Result<Self> {
        let record = crate::record::resolve(&config.record.name)?;
        Self::with_record(config, record)
    }

    /// A scenario on a record given as data (its name is kept); the configuration's
    /// `record.scale` and `record.duration` apply to it, `record.name` is not used.
    pub fn with_record(config: Config, record: GroundMotion) -> Result<Self> {
        let scale = config
            .record
            .scale_factor(|target| Ok(crate::intensity::factor_for_pga(&record, target)?))?;
        let record = record.scaled(scale)?;
        let duration = config.record.duration_of(record.duration())?;
        config.sim.validate()?;
        let r = config.coil.resistance_ohm;
        if !(r.is_finite() && r >= 0.0) {
            return Err(Error::config(
                "coil.resistance_ohm",
                format!("must be a finite resistance >= 0 (ohm), got {r}"),
            ));
        }
        let floors = config.floors()?;
        // Check the plant once here so that every run below reports the same error.
        let mass: f64 = config.structure.masses.iter().sum();
        check_structure(&config, floors)?;
        config.isolator()?;
        config.btu(mass)?;
        let plant_warnings = check_imperfections(&config, floors, duration)?;
        let mut warnings = crate::plausibility::check(&config, &record, duration)?;
        warnings.extend(plant_warnings);
        warnings.extend(crate::magnitudes::check(&config)?);
        crate::sim::plant_steps(duration, &config.sim)?;
        Ok(Self {
            config,
            record,
            duration,
            scale,
            warnings,
            floors,
        })
    }

    /// Number of floors of the structure.
    pub fn floors(&self) -> usize {
        self.floors
    }

    /// The configuration, as checked.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The ground motion, scaled (m/s²).
    pub fn record(&self) -> &GroundMotion {
        &self.record
    }

    /// Duration to simulate (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The factor the record was scaled by (from `record.scale` or `record.pga_g`).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Warnings on legal but implausible settings ([`crate::plausibility::check`]); each run's
    /// summary carries them.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The same scenario with the `passive` controller's constant current set to `current_a`
    /// (A): the constant-current sweeps of suite, robust and tune (a controller setting,
    /// checked when the controller is built).
    pub fn with_passive_current(&self, current_a: f64) -> Self {
        let mut sc = self.clone();
        sc.config.controllers.passive.current_a = current_a;
        sc
    }

    /// The same scenario under a tune candidate's configuration (its `[record]` replaced by
    /// this scenario's). Not checked again: a candidate differs from the checked base only in
    /// the controller settings tune may grid over ([`crate::applies::check_tune_keys`]), which
    /// are checked when the controller is built.
    pub(crate) fn with_candidate(&self, candidate: &Config) -> Self {
        let mut sc = self.clone();
        sc.config = candidate.clone();
        sc.config.record = self.config.record.clone();
        sc
    }

    /// The same scenario on another plant and sensors (robust's perturbed runs). Not checked
    /// again: the caller keeps them inside what [`Scenario::new`] accepted (robust's factors are
    /// positive by [`crate::config::RobustConfig::validate`], its noise and delay non-negative).
    pub(crate) fn with_plant_and_sensors(
        &self,
        plant: crate::config::PlantConfig,
        sensors: crate::config::SensorConfig,
    ) -> Self {
        let mut sc = self.clone();
        sc.config.plant = plant;
        sc.config.sensors = sensors;
        sc
    }

    fn info(&self, controller: &str, envelope: Option<f64>) -> RunInfo {
        RunInfo {
            controller: controller.to_string(),
            record: self.record.name.clone(),
            scale: self.scale,
            duration_s: self.duration,
            dt_s: self.config.sim.dt,
            ts_s: self.config.sim.ts,
            envelope_m: envelope,
            pga_g: self.record.pga_g(),
            // The masses of the cabinet as built (the base shear is Σ m·a of the plant).
            masses: (self.config.plant.structure.masses.as_ref())
                .unwrap_or(&self.config.structure.masses)
                .clone(),
            coil_resistance_ohm: envelope.map(|_| self.config.coil.resistance_ohm),
        }
    }

    /// First-mode periods (s): on the fixed base, and on the isolator at 0 A and at i_max
    /// (the isolator as a linear spring of its initial stiffness k(I) = k0 + k1·I).
    pub fn first_periods(&self) -> Result<FirstPeriods> {
        fn periods<const N: usize, const S: usize>(cfg: &Config) -> Result<FirstPeriods> {
            let b = cfg.building::<N>()?;
            let p = &cfg.isolator;
            let t = |k: f64| 1.0 / b.modal_frequencies_with_base_hz(k)[0];
            Ok(FirstPeriods {
                fixed_base_s: 1.0 / b.modal_frequencies_hz()[0],
                isolated_0a_s: t(p.k0),
                isolated_imax_s: t(p.k0 + p.k1 * cfg.limits.i_max),
            })
        }
        with_floors!(self.floors, periods(&self.config))
    }

    /// Runs the fixed base or a named controller on the isolator.
    pub fn run(&self, controller: &str) -> Result<(Summary, RunOutput)> {
        if !registry::is_known(controller) {
            return Err(registry::RegistryError::Unknown {
                name: controller.into(),
            }
            .into());
        }
        with_floors!(self.floors, run_sized(self, controller))
    }

    /// Runs a controller given from outside (e.g. a Python object) on the isolator, named
    /// `label` in the summary: the same closed loop, safety clamp, counters and divergence
    /// stop as the built-in controllers.
    pub fn run_external(
        &self,
        label: &str,
        controller: &mut dyn ExternalController,
    ) -> Result<(Summary, RunOutput)> {
        with_floors!(self.floors, run_external_sized(self, label, controller))
    }

    /// Runs and writes `summary.json` and `timeseries.csv` into `dir` (created if needed).
    pub fn run_to_dir(&self, controller: &str, dir: &Path) -> Result<(Summary, RunOutput)> {
        let (summary, out) = self.run(controller)?;
        write_run(dir, &summary, &out)?;
        Ok((summary, out))
    }
}

/// Checks `[plant]` (the nominal model's checks, keys named `plant.…`), `[sensors]`, the coil
/// dynamics and `[[faults]]` (errors name the key); returns the plant's warnings.
fn check_imperfections(cfg: &Config, floors: usize, duration: f64) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    if !cfg.plant.is_nominal() {
        use crate::plausibility::in_plant;
        let p = cfg.plant.apply(cfg)?;
        check_structure(&p, floors).map_err(in_plant)?;
        p.isolator().map_err(in_plant)?;
        p.btu(p.structure.masses.iter().sum()).map_err(in_plant)?;
        warnings = crate::plausibility::check_plant(&p)?;
    }
    cfg.sensors.validate()?;
    cfg.coil.validate()?;
    for (i, f) in cfg.faults.iter().enumerate() {
        f.validate(i, duration, floors, cfg.limits.i_max)?;
    }
    cfg.robust.validate()?;
    Ok(warnings)
}

fn check_structure(cfg: &Config, floors: usize) -> Result<()> {
    fn check<const N: usize, const S: usize>(cfg: &Config) -> Result<()> {
        cfg.building::<N>().map(|_| ())
    }
    with_floors!(floors, check(cfg))
}

fn run_sized<const N: usize, const S: usize>(
    sc: &Scenario,
    controller: &str,
) -> Result<(Summary, RunOutput)> {
    let cfg = &sc.config;
    let building = cfg.building::<N>()?;
    let ground = &sc.record;
    if controller == FIXED_BASE {
        // The reference is the same cabinet as built (`[plant]`), on a fixed base.
        let building = crate::closed_loop::plant::<N>(cfg)?.building;
        let out = run_fixed_base(&FixedBasePlant { building }, ground, sc.duration, &cfg.sim)?;
        let mut summary = Summary::new(&sc.info(controller, None), &out);
        summary.warnings.clone_from(&sc.warnings);
        crate::flags::flag_run(&mut summary, &out, None, None);
        summary
            .warnings
            .extend(crate::applies::run_warnings(cfg, controller));
        return Ok((summary, out));
    }
    crate::plausibility::check_nn_period(cfg, controller)?;
    let isolator = cfg.isolator()?;
    let btu = cfg.btu(building.total_mass())?;
    // The controllers are built from the nominal model; the plant may differ (`[plant]`).
    // nmpc models the run's coil lag where `[coil] tau_s` is set (`coil_lag_from_run`).
    let mut controllers = cfg.controllers.clone();
    controllers.nmpc = controllers.nmpc.with_run_lag(cfg.coil.tau_s);
    let mut ctl = registry::build::<N, S>(
        controller,
        &controllers,
        isolator,
        btu,
        building,
        cfg.sim.ts,
    )?;
    let info = sc.info(controller, Some(isolator.limits().envelope_m));
    let asked = (controller == mre_control::baselines::PASSIVE)
        .then_some(cfg.controllers.passive.current_a);
    let (mut summary, out) =
        crate::closed_loop::run::<N>(&sc.loop_setup(), &mut ctl, &info, &isolator, asked)?;
    summary
        .warnings
        .extend(crate::applies::run_warnings(cfg, controller));
    Ok((summary, out))
}

/// First-mode periods of the structure (s), see [`Scenario::first_periods`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FirstPeriods {
    /// On the fixed base (storey 1 to the ground).
    pub fixed_base_s: f64,
    /// On the isolator at 0 A.
    pub isolated_0a_s: f64,
    /// On the isolator at the largest current.
    pub isolated_imax_s: f64,
}

/// A control law whose size is known at run time: what a binding implements to put its own
/// controller in the loop. The loop clamps the current it returns with the safety clamp,
/// answers a non-finite measurement with the safe command (0 A) without calling it, and
/// treats a non-finite current as a fallback to 0 A.
pub trait ExternalController {
    /// The coil current (A) for floor displacements `x` (m) and velocities `v` (m/s), both
    /// relative to the ground (floor 1 first), and the ground acceleration `ag` (m/s²) at
    /// time `t` (s).
    fn current(&mut self, t: f64, x: &[f64], v: &[f64], ag: f64) -> f64;

    /// Forgets the past; called once before the run.
    fn reset(&mut self) {}

    /// Whether the run should stop after the last call (the controller failed: a Python
    /// exception or Ctrl-C); the loop's output then ends at that step.
    fn halted(&self) -> bool {
        false
    }
}

/// An [`ExternalController`] behind the [`Controller`](mre_control::Controller) interface,
/// with the safety clamp of the isolator.
struct External<'a> {
    inner: &'a mut dyn ExternalController,
    isolator: mre_model::Isolator<f64>,
}

impl<const N: usize> mre_control::Controller<f64, N> for External<'_> {
    fn name(&self) -> &'static str {
        "external"
    }

    fn step(&mut self, m: &mre_control::Measurement<f64, N>) -> mre_control::Command<f64> {
        use mre_control::{Command, Diagnostics, Fallback};
        if !m.is_finite() {
            return Command::safe();
        }
        let x = m.state.x.as_slice();
        let wanted = self.inner.current(m.t, x, m.state.v.as_slice(), m.ag);
        if !wanted.is_finite() {
            return Command {
                current: 0.0,
                force_desired: None,
                diag: Diagnostics {
                    fallback: Fallback::Passive,
                    ..Diagnostics::default()
                },
            };
        }
        let current = self.isolator.clamp_current(x[0], wanted);
        Command {
            current,
            force_desired: None,
            diag: Diagnostics {
                clamped: current < wanted,
                ..Diagnostics::default()
            },
        }
    }

    fn halted(&self) -> bool {
        self.inner.halted()
    }

    fn reset(&mut self) {
        self.inner.reset();
    }
}

fn run_external_sized<const N: usize, const S: usize>(
    sc: &Scenario,
    label: &str,
    controller: &mut dyn ExternalController,
) -> Result<(Summary, RunOutput)> {
    let isolator = sc.config.isolator()?;
    let mut ctl = mre_control::FailSafe::new(
        External {
            inner: controller,
            isolator,
        },
        &isolator,
    );
    let info = sc.info(label, Some(isolator.limits().envelope_m));
    crate::closed_loop::run::<N>(&sc.loop_setup(), &mut ctl, &info, &isolator, None)
}

/// Writes a run's `summary.json` and `timeseries.csv` into `dir`.
pub fn write_run(dir: &Path, summary: &Summary, out: &RunOutput) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    // Each file is written under a temporary name and renamed once complete, the time series
    // first: a full disk leaves neither a truncated file nor a summary without its series.
    let ts = dir.join("timeseries.csv");
    crate::atomic::write_with(&ts, |tmp| write_timeseries(tmp, out))?;
    let path = dir.join("summary.json");
    crate::atomic::write_with(&path, |tmp| summary.write_json(tmp)).inspect_err(|_| {
        let _ = std::fs::remove_file(&ts);
    })?;
    Ok(())
}
