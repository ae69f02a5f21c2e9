//! Every controller by name (`std`): one settings table ([`ControllersConfig`]), one list of
//! names ([`NAMES`]) and one builder ([`build`]) for the command line, the studies and Python.
//!
//! The builder is const-generic in the number of floors `F` (and states `S = 2F`), like the
//! laws themselves; a caller that learns the size at run time dispatches once, above it.

use core::fmt;
use std::path::PathBuf;

use mre_model::{Btu, Isolator, ShearBuilding};
use serde::{Deserialize, Serialize};

use crate::baselines::{
    self, Baseline, BaselineConfig, BaselineError, ClippedOptimalSettings, LqrSettings,
    LyapunovSettings, OnOffSettings, PassiveSettings, SlidingModeSettings,
};
use crate::controller::{Command, Controller, Measurement};
use crate::fail_safe::FailSafe;
use crate::inverse::AnalyticInverse;
use crate::mpc::{AnyMpc, BandMode, MpcError, MpcSettings};
use crate::nmpc::{NmpcAtHorizon, NmpcSettings};
use crate::nn::{LoadError, NnGuard, NnInverse};
use crate::two_stage::{TwoStage, DEFAULT_FORCE_TOLERANCE_N, DEFAULT_STROKE_GUARD_M};

/// The article's controller: MPC desired force, neural-network inverse (DESIGN §5).
pub const MPC_NN: &str = "mpc-nn";
/// MPC desired force, analytic inverse of the isolator model (DESIGN §2, §5.1).
pub const MPC_ANALYTIC: &str = "mpc-analytic";
/// The name of the fixed-base configuration: a plant (storey 1 instead of the isolator), not
/// a controller; accepted wherever a controller name is.
pub const FIXED_BASE: &str = "fixed-base";

/// The current-input nonlinear MPC (DESIGN §13).
pub const NMPC: &str = crate::nmpc::NMPC;

/// Every controller name [`build`] accepts, in table order (the fixed base is not one).
pub const NAMES: [&str; 9] = [
    MPC_NN,
    MPC_ANALYTIC,
    NMPC,
    baselines::PASSIVE,
    baselines::ON_OFF,
    baselines::LYAPUNOV,
    baselines::CLIPPED_OPTIMAL,
    baselines::LQR_INVERSE,
    baselines::SLIDING_MODE,
];

/// Whether `name` is a controller [`build`] knows or the fixed base.
pub fn is_known(name: &str) -> bool {
    name == FIXED_BASE || NAMES.contains(&name)
}

/// The known names as one comma-separated list (fixed base first), for error messages.
pub fn known_names() -> String {
    let mut s = String::from(FIXED_BASE);
    for n in NAMES {
        s.push_str(", ");
        s.push_str(n);
    }
    s
}

/// Settings of every controller, one table each (`[controllers.passive]`, `[controllers.mpc]`,
/// …); every table and field is optional and unknown keys are errors.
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
    /// The MPC of `mpc-nn` and `mpc-analytic` (its `ts` is the run's control period).
    pub mpc: MpcSettings,
    /// The neural-network inverse of `mpc-nn`.
    pub nn: NnConfig,
    /// The secondary stage of `mpc-nn` and `mpc-analytic`: energy rule and saturation test.
    pub inverse: InverseConfig,
    /// `nmpc`: the current-input nonlinear MPC (its `ts` is the run's control period).
    pub nmpc: NmpcSettings,
    /// The planar MPC's own settings (`planar-mpc-analytic`, `planar-mpc-nn`; the rest are
    /// `[controllers.mpc]`'s).
    pub planar_mpc: crate::planar::PlanarMpcSettings,
    /// `planar-nmpc`: the nonlinear MPC on the planar model (its `ts` is the run's period).
    pub planar_nmpc: crate::planar::PlanarNmpcSettings,
}

/// Settings of the secondary stage shared by `mpc-nn` and `mpc-analytic`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InverseConfig {
    /// Force tolerance (N) of the energy rule (the lowest current that misses the wanted force
    /// by no more than this, or than the inverse's current does) and of the saturation test.
    /// 0 turns the energy rule off. Default [`DEFAULT_FORCE_TOLERANCE_N`].
    pub force_tolerance_n: f64,
    /// Stroke guard (m): beyond it, while the stroke grows, the current is capped at
    /// `s·I_safe(x)`, `s` falling from 1 here to 0 at twice this stroke (see
    /// `TwoStage::with_stroke_guard`). 0 turns it off.
    /// Default [`DEFAULT_STROKE_GUARD_M`].
    pub stroke_guard_m: f64,
}

impl Default for InverseConfig {
    fn default() -> Self {
        Self {
            force_tolerance_n: DEFAULT_FORCE_TOLERANCE_N,
            stroke_guard_m: DEFAULT_STROKE_GUARD_M,
        }
    }
}

impl InverseConfig {
    /// The force tolerance (N) and stroke guard (m), checked: both finite and ≥ 0.
    pub fn checked(&self) -> Result<(f64, f64), RegistryError> {
        let tol = self.force_tolerance_n;
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(RegistryError::Setting {
                key: "controllers.inverse.force_tolerance_n",
                value: tol,
                why: "must be a finite force (N) ≥ 0",
            });
        }
        let guard = self.stroke_guard_m;
        if !(guard.is_finite() && guard >= 0.0) {
            return Err(RegistryError::Setting {
                key: "controllers.inverse.stroke_guard_m",
                value: guard,
                why: "must be a finite stroke (m) ≥ 0 (0: off)",
            });
        }
        Ok((tol, guard))
    }
}

/// `[controllers.mpc]` at the loop's control period `ts` (s): an explicit `ts` there must
/// equal it (the default is replaced by it).
pub fn mpc_settings_at(mut ms: MpcSettings, ts: f64) -> Result<MpcSettings, RegistryError> {
    if ms.ts != MpcSettings::default().ts && (ms.ts - ts).abs() > 1e-12 {
        return Err(RegistryError::PeriodMismatch {
            table: "controllers.mpc",
            mpc_ts: ms.ts,
            ts,
        });
    }
    ms.ts = ts;
    Ok(ms)
}

/// Settings of the neural-network inverse model.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NnConfig {
    /// Weights file (JSON from `mre-sim train`); default the network compiled in from
    /// `data/nn_inverse.json`.
    pub weights: Option<PathBuf>,
    /// What to do when an input leaves the training range: `analytic` (hand the step to the
    /// analytic inverse, default) or `clamp` (clamp the inputs into the range).
    pub guard: NnGuard,
}

impl NnConfig {
    /// The network inverse of `device`: the weights file's network, or the one compiled in,
    /// with this table's guard (shared by `mpc-nn` and `planar-mpc-nn`); a weights file that
    /// cannot be read or does not fit gives [`RegistryError::Weights`].
    pub fn inverse(&self, device: Isolator<f64>) -> Result<NnInverse<f64>, RegistryError> {
        let nn = match &self.weights {
            None => NnInverse::<f64>::default_network_with(device),
            Some(p) => NnInverse::<f64>::load(p, device)
                .map_err(|source| RegistryError::Weights { source })?,
        };
        Ok(nn.with_guard(self.guard))
    }
}

impl ControllersConfig {
    /// The baselines' part of the table.
    pub fn baselines(&self) -> BaselineConfig<f64> {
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

/// What went wrong while building a controller by name.
#[derive(Debug)]
#[non_exhaustive]
pub enum RegistryError {
    /// The name is neither a controller nor the fixed base.
    Unknown {
        /// The name asked for.
        name: String,
    },
    /// The fixed base was asked for as a controller: it is a plant.
    FixedBaseIsAPlant,
    /// The MPC's own `ts` disagrees with the run's control period.
    PeriodMismatch {
        /// The table whose `ts` it is (`controllers.mpc`, `controllers.nmpc`).
        table: &'static str,
        /// Its `ts` (s).
        mpc_ts: f64,
        /// The run's control period (s).
        ts: f64,
    },
    /// A baseline's settings or design failed.
    Baseline {
        /// Controller name.
        name: &'static str,
        /// Why.
        source: BaselineError,
    },
    /// The MPC's settings or setup failed.
    Mpc {
        /// Controller name.
        name: &'static str,
        /// Why.
        source: MpcError,
    },
    /// The network's weights file could not be loaded.
    Weights {
        /// Why (names the file).
        source: LoadError,
    },
    /// A setting of the table is out of its range.
    Setting {
        /// Its key, e.g. `controllers.inverse.force_tolerance_n`.
        key: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        why: &'static str,
    },
}

impl fmt::Display for RegistryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RegistryError::Unknown { name } => {
                write!(f, "unknown controller `{name}`; known: {}", known_names())
            }
            RegistryError::FixedBaseIsAPlant => write!(
                f,
                "`{FIXED_BASE}` is a plant configuration, not a controller: run it as a plant"
            ),
            RegistryError::PeriodMismatch { table, mpc_ts, ts } => write!(
                f,
                "{table}.ts = {mpc_ts} s differs from the control period ts = {ts} s: \
                 set the control period once, in [sim]"
            ),
            // The baselines' errors already name the controller.
            RegistryError::Baseline { source, .. } => write!(f, "{source}"),
            RegistryError::Mpc { name, source } => write!(f, "controller {name}: {source}"),
            RegistryError::Weights { source } => write!(f, "controller {MPC_NN}: {source}"),
            RegistryError::Setting { key, value, why } => write!(f, "{key} = {value}: {why}"),
        }
    }
}

impl std::error::Error for RegistryError {}

/// Any controller of [`NAMES`], for `F` floors and `S = 2F` states (no boxing of the laws).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
pub enum AnyController<const F: usize, const S: usize> {
    /// One of the baselines.
    Baseline(Baseline<f64, F, S>),
    /// `mpc-nn`.
    MpcNn(TwoStage<AnyMpc<F, S>, NnInverse<f64>, f64>),
    /// `mpc-analytic`.
    MpcAnalytic(TwoStage<AnyMpc<F, S>, AnalyticInverse<f64>, f64>),
    /// `nmpc`, at the horizon its settings ask for.
    Nmpc(NmpcAtHorizon<f64, F>),
}

impl<const F: usize, const S: usize> Controller<f64, F> for AnyController<F, S> {
    fn name(&self) -> &'static str {
        match self {
            AnyController::Baseline(c) => Controller::<f64, F>::name(c),
            AnyController::MpcNn(c) => Controller::<f64, F>::name(c),
            AnyController::MpcAnalytic(c) => Controller::<f64, F>::name(c),
            AnyController::Nmpc(c) => Controller::<f64, F>::name(c),
        }
    }

    fn step(&mut self, m: &Measurement<f64, F>) -> Command<f64> {
        match self {
            AnyController::Baseline(c) => c.step(m),
            AnyController::MpcNn(c) => c.step(m),
            AnyController::MpcAnalytic(c) => c.step(m),
            AnyController::Nmpc(c) => c.step(m),
        }
    }

    fn reset(&mut self) {
        match self {
            AnyController::Baseline(c) => Controller::<f64, F>::reset(c),
            AnyController::MpcNn(c) => Controller::<f64, F>::reset(c),
            AnyController::MpcAnalytic(c) => Controller::<f64, F>::reset(c),
            AnyController::Nmpc(c) => Controller::<f64, F>::reset(c),
        }
    }

    fn preview_ground(&mut self, ahead: &dyn Fn(f64) -> f64) -> bool {
        match self {
            AnyController::Nmpc(c) => Controller::<f64, F>::preview_ground(c, ahead),
            _ => false,
        }
    }
}

/// Builds the controller called `name` (one of [`NAMES`]) for the structure `building` on the
/// isolator `isolator` with rolling supports `btu`, sampled every `ts` seconds.
///
/// The MPC takes `ts` as its period: a `controllers.mpc.ts` set to another value is an error
/// (the period is set once, for the run).
pub fn build<const F: usize, const S: usize>(
    name: &str,
    cfg: &ControllersConfig,
    isolator: Isolator<f64>,
    btu: Btu<f64>,
    building: ShearBuilding<f64, F>,
    ts: f64,
) -> Result<FailSafe<AnyController<F, S>, f64>, RegistryError> {
    // Every law behind the isolator's stroke fail-safe (issue 25).
    build_law(name, cfg, isolator, btu, building, ts).map(|c| FailSafe::new(c, &isolator))
}

/// [`build`] without the stroke fail-safe.
fn build_law<const F: usize, const S: usize>(
    name: &str,
    cfg: &ControllersConfig,
    isolator: Isolator<f64>,
    btu: Btu<f64>,
    building: ShearBuilding<f64, F>,
    ts: f64,
) -> Result<AnyController<F, S>, RegistryError> {
    if let Some(&known) = baselines::NAMES.iter().find(|n| **n == name) {
        return baselines::build::<f64, F, S>(known, isolator, btu, building, ts, &cfg.baselines())
            .map(AnyController::Baseline)
            .map_err(|source| RegistryError::Baseline {
                name: known,
                source,
            });
    }
    if name == NMPC {
        return build_nmpc(cfg, isolator, btu, building, ts);
    }
    let mpc_name = match name {
        MPC_NN => MPC_NN,
        MPC_ANALYTIC => MPC_ANALYTIC,
        FIXED_BASE => return Err(RegistryError::FixedBaseIsAPlant),
        _ => return Err(RegistryError::Unknown { name: name.into() }),
    };
    let ms = mpc_settings_at(cfg.mpc, ts)?;
    let mpc = AnyMpc::<F, S>::new(&ms, &building, isolator, btu).map_err(|source| {
        RegistryError::Mpc {
            name: mpc_name,
            source,
        }
    })?;
    let (tol, guard) = cfg.inverse.checked()?;
    if mpc_name == MPC_ANALYTIC {
        let inv = AnalyticInverse::new(isolator);
        return Ok(AnyController::MpcAnalytic(
            TwoStage::new(MPC_ANALYTIC, mpc, inv, btu)
                .with_force_tolerance(tol)
                .with_stroke_guard(guard)
                .with_current_floor(ms.current_floor_stroke_m, ms.current_floor_share),
        ));
    }
    let nn = cfg.nn.inverse(isolator)?;
    Ok(AnyController::MpcNn(
        TwoStage::new(MPC_NN, mpc, nn, btu)
            .with_force_tolerance(tol)
            .with_stroke_guard(guard)
            .with_current_floor(ms.current_floor_stroke_m, ms.current_floor_share),
    ))
}

/// Builds `nmpc` (the prediction model is the run's isolator, BTU and building).
fn build_nmpc<const F: usize, const S: usize>(
    cfg: &ControllersConfig,
    isolator: Isolator<f64>,
    btu: Btu<f64>,
    building: ShearBuilding<f64, F>,
    ts: f64,
) -> Result<AnyController<F, S>, RegistryError> {
    let mut ns = cfg.nmpc;
    if ns.ts != NmpcSettings::default().ts && (ns.ts - ts).abs() > 1e-12 {
        return Err(RegistryError::PeriodMismatch {
            table: "controllers.nmpc",
            mpc_ts: ns.ts,
            ts,
        });
    }
    ns.ts = ts;
    let plant = mre_model::IsolatedPlant {
        building,
        isolator,
        btu,
    };
    NmpcAtHorizon::new(&ns, plant)
        .map(AnyController::Nmpc)
        .map_err(|source| RegistryError::Mpc { name: NMPC, source })
}

/// The semi-active band option of the MPC, for labels such as `mpc-nn-band-none`.
pub fn band_label(b: BandMode) -> &'static str {
    match b {
        BandMode::None => "none",
        BandMode::First => "first",
        BandMode::Horizon => "horizon",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cabinet() -> (Isolator<f64>, Btu<f64>, ShearBuilding<f64, 3>) {
        let b = ShearBuilding::new([30.0; 3], [2.15e5; 3], [228.0; 3]).unwrap();
        let iso = Isolator::new(Default::default(), Default::default()).unwrap();
        let btu = Btu::new(0.01, b.total_mass() * mre_model::G, 1e-3).unwrap();
        (iso, btu, b)
    }

    #[test]
    fn every_name_builds_and_reports_its_name() {
        let (iso, btu, b) = cabinet();
        let cfg = ControllersConfig::default();
        for name in NAMES {
            let c = build::<3, 6>(name, &cfg, iso, btu, b, 5e-3).unwrap();
            assert_eq!(c.name(), name);
        }
    }

    #[test]
    fn unknown_names_and_period_mismatch_are_errors() {
        let (iso, btu, b) = cabinet();
        let cfg = ControllersConfig::default();
        let e = build::<3, 6>("pid", &cfg, iso, btu, b, 5e-3).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("`pid`") && msg.contains("sliding-mode"),
            "{msg}"
        );
        assert!(matches!(
            build::<3, 6>(FIXED_BASE, &cfg, iso, btu, b, 5e-3),
            Err(RegistryError::FixedBaseIsAPlant)
        ));
        let mut cfg = ControllersConfig::default();
        cfg.mpc.ts = 0.01;
        let e = build::<3, 6>(MPC_NN, &cfg, iso, btu, b, 5e-3).unwrap_err();
        assert!(matches!(e, RegistryError::PeriodMismatch { .. }), "{e}");
    }

    #[test]
    fn config_refuses_unknown_keys() {
        let e = toml::from_str::<ControllersConfig>("[pasive]\ncurrent_a = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("pasive"), "{e}");
        let c: ControllersConfig = toml::from_str("[passive]\ncurrent_a = 2.0\n").unwrap();
        assert_eq!(c.passive.current_a, 2.0);
    }
}
