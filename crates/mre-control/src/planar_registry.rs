//! The planar MPC by name (`planar-mpc-analytic`, `planar-mpc-nn`), from the controller
//! settings: `[controllers.mpc]` (horizon, weights, bounds: the 1-D MPC's, halved per pad),
//! `[controllers.planar_mpc]` (θ weights, nominal current), `[controllers.inverse]` and
//! `[controllers.nn]` (each pad's secondary stage, as `mpc-analytic` and `mpc-nn` have them);
//! and the nonlinear MPC on the planar model (`planar-nmpc`, `[controllers.planar_nmpc]`).

use mre_model::planar::{PlanarPlant, PADS};
use mre_model::{Btu, Isolator};

use crate::fail_safe::FailSafe;
use crate::inverse::{AnalyticInverse, InverseModel};
use crate::mpc::MpcError;
use crate::planar::mpc::PlanarMpc;
use crate::planar::mpc_two_stage::{Handoff, PadStage, PlanarTwoStage};
use crate::planar::{PlanarController, PlanarNmpc};
use crate::registry::{mpc_settings_at, ControllersConfig, RegistryError};
use crate::two_stage::TwoStage;

/// The planar MPC with the analytic inverse per pad.
pub const PLANAR_MPC_ANALYTIC: &str = "planar-mpc-analytic";
/// The planar MPC with the shipped network inverse per pad.
pub const PLANAR_MPC_NN: &str = "planar-mpc-nn";
/// Both names.
pub const PLANAR_MPC_NAMES: [&str; 2] = [PLANAR_MPC_ANALYTIC, PLANAR_MPC_NN];
/// The one horizon the planar MPC is built for (steps): the 1-D default, 100 ms at 5 ms.
pub const PLANAR_HORIZON: usize = 20;

/// The nonlinear MPC on the planar model.
pub const PLANAR_NMPC: &str = crate::planar::PLANAR_NMPC;
/// Horizon of the registered `planar-nmpc` (control periods).
pub const PLANAR_NMPC_HORIZON: usize = 10;

/// Whether `name` is a planar MPC (linear or nonlinear: one QP for both pads).
pub fn is_planar_mpc(name: &str) -> bool {
    PLANAR_MPC_NAMES.contains(&name) || name == PLANAR_NMPC
}

/// Builds `planar-nmpc` for `plant` (the prediction model is the run's planar plant, its pads
/// with their clamps), control period `ts` (s).
pub fn build_nmpc<const F: usize>(
    cfg: &ControllersConfig,
    plant: &PlanarPlant<f64, F>,
    ts: f64,
) -> Result<Box<dyn PlanarController<f64, F>>, RegistryError> {
    build_nmpc_as(cfg, plant, ts, false)
}

/// Builds `planar-nmpc` with both pads tied to one current ([`PlanarNmpc::tied`]).
pub fn build_nmpc_tied<const F: usize>(
    cfg: &ControllersConfig,
    plant: &PlanarPlant<f64, F>,
    ts: f64,
) -> Result<Box<dyn PlanarController<f64, F>>, RegistryError> {
    build_nmpc_as(cfg, plant, ts, true)
}

fn build_nmpc_as<const F: usize>(
    cfg: &ControllersConfig,
    plant: &PlanarPlant<f64, F>,
    ts: f64,
    tied: bool,
) -> Result<Box<dyn PlanarController<f64, F>>, RegistryError> {
    let mut ns = cfg.planar_nmpc;
    if ns.ts != crate::planar::PlanarNmpcSettings::default().ts && (ns.ts - ts).abs() > 1e-12 {
        return Err(RegistryError::PeriodMismatch {
            table: "controllers.planar_nmpc",
            mpc_ts: ns.ts,
            ts,
        });
    }
    ns.ts = ts;
    type Law<const F: usize> = PlanarNmpc<f64, F, PLANAR_NMPC_HORIZON, { 2 * PLANAR_NMPC_HORIZON }>;
    let ctl = if tied {
        Law::<F>::tied(&ns, *plant)
    } else {
        Law::<F>::new(&ns, *plant)
    }
    .map_err(|source| RegistryError::Mpc {
        name: PLANAR_NMPC,
        source,
    })?;
    Ok(Box::new(ctl))
}

/// Builds the planar MPC `name` for `plant` (isolated, `F` floors, `S = 6F`), the whole
/// device `device` and rolling supports `btu` (each pad's secondary stage is the whole
/// device's, see [`crate::planar::mpc_two_stage`]), control period `ts` (s).
pub fn build<const F: usize, const S: usize>(
    name: &str,
    cfg: &ControllersConfig,
    device: Isolator<f64>,
    btu: Btu<f64>,
    plant: &PlanarPlant<f64, F>,
    ts: f64,
) -> Result<Box<dyn PlanarController<f64, F>>, RegistryError> {
    let name: &'static str = match name {
        PLANAR_NMPC => return build_nmpc(cfg, plant, ts),
        PLANAR_MPC_ANALYTIC => PLANAR_MPC_ANALYTIC,
        PLANAR_MPC_NN => PLANAR_MPC_NN,
        _ => return Err(RegistryError::Unknown { name: name.into() }),
    };
    let ms = mpc_settings_at(cfg.mpc, ts)?;
    let mpc_err = |source| RegistryError::Mpc { name, source };
    if ms.horizon != PLANAR_HORIZON {
        return Err(mpc_err(MpcError::Horizon {
            got: ms.horizon,
            expected: "20 for the planar MPC",
        }));
    }
    let (tol, guard) = cfg.inverse.checked()?;
    let pads: [_; PADS] = core::array::from_fn(|k| {
        (
            plant.pads[k].isolator,
            plant.pads[k].btu,
            plant.pads[k].position,
        )
    });
    let mpc = PlanarMpc::<f64, F, S, PLANAR_HORIZON, { 2 * PLANAR_HORIZON }>::new(
        &ms,
        &cfg.planar_mpc,
        plant.building,
        pads,
    )
    .map_err(mpc_err)?;
    let positions = core::array::from_fn(|k| plant.pads[k].position);
    let stages = Stages {
        name,
        btu,
        tol,
        guard,
        floor: (ms.current_floor_stroke_m, ms.current_floor_share),
        device,
    };
    fn boxed<I: InverseModel<f64> + 'static, const F: usize, const S: usize>(
        name: &'static str,
        mpc: PlanarMpc<f64, F, S, PLANAR_HORIZON, { 2 * PLANAR_HORIZON }>,
        stages: [PadStage<I, f64>; PADS],
        positions: [[f64; 2]; PADS],
    ) -> Box<dyn PlanarController<f64, F>> {
        Box::new(PlanarTwoStage::new(name, mpc, stages, positions))
    }
    if name == PLANAR_MPC_ANALYTIC {
        let inv = AnalyticInverse::new(device);
        return Ok(boxed(name, mpc, stages.both(inv), positions));
    }
    let nn = cfg.nn.inverse(device)?;
    Ok(boxed(name, mpc, stages.both(nn), positions))
}

/// What each pad's secondary stage is built from: the controller's name, the rolling
/// supports, the inverse's force tolerance (N) and stroke guard (m), the current floor
/// (stroke m, share of I_safe) and the whole device.
struct Stages {
    name: &'static str,
    btu: Btu<f64>,
    tol: f64,
    guard: f64,
    floor: (f64, f64),
    device: Isolator<f64>,
}

impl Stages {
    /// Both pads' stages, each with its own copy of the inverse `inv`.
    fn both<I: InverseModel<f64> + Copy>(&self, inv: I) -> [PadStage<I, f64>; PADS] {
        core::array::from_fn(|_| {
            FailSafe::new(
                TwoStage::new(self.name, Handoff::default(), inv, self.btu)
                    .with_force_tolerance(self.tol)
                    .with_stroke_guard(self.guard)
                    .with_current_floor(self.floor.0, self.floor.1),
                &self.device,
            )
        })
    }
}
