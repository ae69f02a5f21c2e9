//! The controllers of a planar run by name (DESIGN §14): the fixed base, constant pad
//! currents, and any unidirectional controller of the registry serving the pads, one instance
//! per pad or one for both pads tied (`mre_control::planar` explains the pad's view and the
//! half-device scaling), and the MPC on the planar model (`planar-mpc-analytic`,
//! `planar-mpc-nn`: both pads' forces from one QP, `mre_control::planar::mpc`) and the
//! nonlinear MPC on it (`planar-nmpc`, both pads' currents from one QP, or one current for
//! both with `--tie-pads`, `mre_control::planar::nmpc`).

use mre_control::planar::{ConstantCurrents, PerPad, PlanarController, Tied};
use mre_control::planar_registry::{self as mpc_registry, is_planar_mpc};
use mre_control::registry;
use mre_model::planar::{PlanarPlant, PADS};

use crate::config::Config;
use crate::error::{Error, Result};
use mre_control::registry::FIXED_BASE;

/// Suffix of a tied-pads controller's label (`lyapunov tied`).
pub const TIED_SUFFIX: &str = " tied";

/// What drives the pads of a planar run.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarLaw {
    /// No pads: the cabinet on a fixed base.
    FixedBase,
    /// Constant currents, one per pad (A).
    Passive([f64; PADS]),
    /// A registry controller, one instance per pad on its own pad's view.
    PerPad(String),
    /// A registry controller, one instance on the pads' midpoint, both pads at its current.
    Tied(String),
    /// The MPC on the planar model, one QP for both pads (`planar-mpc-*`).
    Mpc(String),
}

impl PlanarLaw {
    /// A registry controller by name, per pad or tied; refuses the names that have no planar
    /// version (`passive` and `fixed-base` have their own variants).
    pub fn controller(name: &str, tied: bool) -> Result<Self> {
        if name == FIXED_BASE || name == mre_control::baselines::PASSIVE {
            return Err(Error::config(
                "--controller",
                format!("`{name}` is not a pad law (use PlanarLaw::FixedBase or ::Passive)"),
            ));
        }
        if name == mpc_registry::PLANAR_NMPC && tied {
            // One current for both pads: the nonlinear MPC has its tied form.
            return Ok(Self::Tied(name.into()));
        }
        if is_planar_mpc(name) {
            if tied {
                return Err(Error::config(
                    "--tie-pads",
                    format!(
                        "`{name}` plans both pads' forces in one QP on the planar model; there \
                         is no single current to tie (drop --tie-pads)"
                    ),
                ));
            }
            return Ok(Self::Mpc(name.into()));
        }
        if !registry::is_known(name) {
            return Err(registry::RegistryError::Unknown { name: name.into() }.into());
        }
        Ok(if tied {
            Self::Tied(name.into())
        } else {
            Self::PerPad(name.into())
        })
    }

    /// The label in reports: the controller's name, `passive`, `fixed-base`, or
    /// `NAME tied`.
    pub fn label(&self) -> String {
        match self {
            Self::FixedBase => FIXED_BASE.into(),
            Self::Passive(_) => mre_control::baselines::PASSIVE.into(),
            Self::PerPad(n) | Self::Mpc(n) => n.clone(),
            Self::Tied(n) => format!("{n}{TIED_SUFFIX}"),
        }
    }

    /// Whether the cabinet stands on its pads.
    pub fn isolated(&self) -> bool {
        !matches!(self, Self::FixedBase)
    }

    /// The constant currents (A), for `passive`.
    pub fn currents(&self) -> Option<[f64; PADS]> {
        match self {
            Self::Passive(c) => Some(*c),
            _ => None,
        }
    }
}

/// Builds the planar controller of `law` for `plant` from the configuration's controller
/// settings (every 1-D law is built for the whole cabinet on the whole device, DESIGN §14).
///
/// `S = 2N` (the 1-D laws' state) and `S6 = 6N` (the planar MPC's).
pub fn build<const N: usize, const S: usize, const S6: usize>(
    law: &PlanarLaw,
    cfg: &Config,
    plant: &PlanarPlant<f64, N>,
) -> Result<Box<dyn PlanarController<f64, N>>> {
    let one = |name: &str| -> Result<_> {
        let building = cfg.building::<N>()?;
        let btu = cfg.btu(building.total_mass())?;
        Ok(registry::build::<N, S>(
            name,
            &cfg.controllers,
            cfg.isolator()?,
            btu,
            building,
            cfg.sim.ts,
        )?)
    };
    let positions = core::array::from_fn(|k| plant.pads[k].position);
    Ok(match law {
        PlanarLaw::FixedBase => Box::new(ConstantCurrents([0.0; PADS])),
        PlanarLaw::Passive(c) => Box::new(ConstantCurrents(*c)),
        PlanarLaw::PerPad(name) => Box::new(PerPad::new([one(name)?, one(name)?], positions)),
        PlanarLaw::Tied(name) if name == mpc_registry::PLANAR_NMPC => {
            mpc_registry::build_nmpc_tied(&cfg.controllers, plant, cfg.sim.ts)?
        }
        PlanarLaw::Tied(name) => Box::new(Tied::new(one(name)?, positions, plant.pads[0].isolator)),
        PlanarLaw::Mpc(name) => {
            let building = cfg.building::<N>()?;
            let btu = cfg.btu(building.total_mass())?;
            mpc_registry::build::<N, S6>(
                name,
                &cfg.controllers,
                cfg.isolator()?,
                btu,
                plant,
                cfg.sim.ts,
            )?
        }
    })
}
