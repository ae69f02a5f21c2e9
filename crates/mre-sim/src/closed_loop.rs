//! ONE closed loop for every controller (issue 21, class 1): a built-in controller (by name)
//! and a controller given from outside (`scenario::ExternalController`, e.g. a Python object)
//! run on the same plant — `[plant]` applied —, through the same
//! `[sensors]`, `[coil]` and `[[faults]]`, with the same counters, flags and fault reports.
//! Only the law differs.

use mre_control::Controller;
use mre_model::{IsolatedPlant, Isolator};

use crate::config::Config;
use crate::error::Result;
use crate::imperfect::Imperfect;
use crate::record::GroundMotion;
use crate::report::{RunInfo, Summary};
use crate::sim::{run_isolated, run_isolated_with, RunOutput};

/// What the loop takes from a scenario: its configuration, record, duration and warnings
/// (borrowed, so that this module does not depend on `scenario`, which calls it).
#[derive(Debug, Clone, Copy)]
pub struct LoopSetup<'a> {
    /// The configuration (`[plant]`, `[sensors]`, `[coil]`, `[[faults]]`, `[sim]`).
    pub config: &'a Config,
    /// The ground motion, scaled (m/s²).
    pub record: &'a GroundMotion,
    /// Duration to simulate (s).
    pub duration: f64,
    /// The scenario's warnings, carried into the summary.
    pub warnings: &'a [String],
}

/// The plant a scenario's controllers act on: the nominal model, or `[plant]` applied to it.
pub fn plant<const N: usize>(cfg: &Config) -> Result<IsolatedPlant<f64, N>> {
    let p = if cfg.plant.is_nominal() {
        cfg.clone()
    } else {
        cfg.plant.apply(cfg)?
    };
    let building = p.building::<N>()?;
    Ok(IsolatedPlant {
        building,
        isolator: p.isolator()?,
        btu: p.btu(building.total_mass())?,
    })
}

/// Runs `ctl` in the scenario's closed loop and summarises it. `isolator` is the controllers'
/// (nominal) isolator, whose limits are the loop's; `asked_current_a` is the constant current
/// of a `passive` run (for the clamp's flag).
pub fn run<const N: usize>(
    sc: &LoopSetup<'_>,
    ctl: &mut dyn Controller<f64, N>,
    info: &RunInfo,
    isolator: &Isolator<f64>,
    asked_current_a: Option<f64>,
) -> Result<(Summary, RunOutput)> {
    let cfg = sc.config;
    let plant = plant::<N>(cfg)?;
    let mut oracle;
    let ctl: &mut dyn Controller<f64, N> = if cfg.preview_oracle {
        match crate::preview_oracle::Oracle::wrap(ctl, sc.record) {
            Ok(o) => {
                oracle = o;
                &mut oracle
            }
            // A controller the user named was checked by name before; nmpc must take it.
            Err(ctl) if ctl.name() == mre_control::nmpc::NMPC => {
                return Err(crate::preview_oracle::refusal(ctl.name()))
            }
            Err(ctl) => ctl,
        }
    } else {
        ctl
    };
    let out = if cfg.loop_is_ideal() {
        run_isolated(&plant, ctl, sc.record, sc.duration, &cfg.sim)?
    } else {
        let mut imp = Imperfect::<N>::new(cfg, isolator.limits().i_max);
        run_isolated_with(
            &plant,
            ctl,
            sc.record,
            sc.duration,
            &cfg.sim,
            Some(&mut imp),
        )?
    };
    let mut summary = Summary::new(info, &out);
    summary.warnings = sc.warnings.to_vec();
    crate::flags::flag_run(
        &mut summary,
        &out,
        Some(plant.isolator.params()),
        asked_current_a,
    );
    if !cfg.faults.is_empty() {
        summary.faults = Some(crate::report::fault_reports(&cfg.faults, &out.trace));
    }
    Ok((summary, out))
}
