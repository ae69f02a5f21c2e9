//! One planar run from its arguments (DESIGN §14): the controller by name, tied pads, the pad
//! currents of `passive`, the record pair swapped or not. `mre-sim run --planar` and
//! `mre.simulate_planar` read their arguments through these functions, so both refuse the
//! same things with the same words (each names its own arguments, [`ArgNames`]).

use mre_control::baselines::PASSIVE;
use mre_model::planar::{Plan, PADS};

use crate::config::Config;
use crate::error::{Error, Result};
use crate::planar_controllers::PlanarLaw;
use crate::planar_report::{load_pair, PlanarScenario, FIXED_BASE};

/// How the caller spells the arguments, for the messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArgNames {
    /// The pad currents (`--current`, `currents`).
    pub current: &'static str,
    /// The tied pads (`--tie-pads`, `tie_pads`).
    pub tie_pads: &'static str,
}

/// The command line's names.
pub const CLI_NAMES: ArgNames = ArgNames {
    current: "--current",
    tie_pads: "--tie-pads",
};

/// The pad currents (A) of `passive`: none (0 A on both pads), one value (both pads) or one
/// per pad (pad 1 at y = +0.35 m first).
pub fn pad_currents(values: Option<&[f64]>, names: ArgNames) -> Result<[f64; PADS]> {
    match values.unwrap_or(&[]) {
        [] => Ok([0.0; PADS]),
        [i] => Ok([*i; PADS]),
        [a, b] => Ok([*a, *b]),
        v => Err(Error::config(
            names.current,
            format!(
                "takes one current (both pads) or two (pad 1 at y = +0.35 m, pad 2 at \
                 y = -0.35 m), e.g. `{}`; got {} values",
                if names.current.starts_with("--") {
                    "--current 2,2"
                } else {
                    "currents=[2.0, 2.0]"
                },
                v.len()
            ),
        )),
    }
}

/// The pad law of `controller` (`fixed-base`, `passive` or a registry controller, per pad or
/// with `tie_pads` one for both) and the `passive` currents; refuses an argument that would
/// be ignored.
pub fn law(
    controller: &str,
    tie_pads: bool,
    current: Option<&[f64]>,
    names: ArgNames,
) -> Result<PlanarLaw> {
    let ArgNames {
        current: cur,
        tie_pads: tie,
    } = names;
    match controller {
        FIXED_BASE | PASSIVE if tie_pads => Err(Error::config(
            tie,
            format!(
                "ties the pads of a controller that computes its current; `{controller}` has \
                 none to tie (for equal constant currents give one current)"
            ),
        )),
        FIXED_BASE if current.is_some() => Err(Error::config(
            cur,
            "sets the pad currents of the planar `passive`; the fixed base has no pads, so \
             it would be ignored (drop it, or use controller passive)",
        )),
        FIXED_BASE => Ok(PlanarLaw::FixedBase),
        PASSIVE => Ok(PlanarLaw::Passive(pad_currents(current, names)?)),
        other if current.is_some() => Err(Error::config(
            cur,
            format!(
                "sets the pad currents of the planar `passive`; controller `{other}` computes \
                 its own currents, so it would be ignored (drop it, or use controller passive)"
            ),
        )),
        other => PlanarLaw::controller(other, tie_pads),
    }
}

/// The planar scenario of `cfg` (record pair by `record.name`, scaled as configured) on
/// `plan` (`Plan::default()`: the cabinet of DESIGN §14), with the pair's components
/// exchanged when `swap` (the second along x).
pub fn scenario(cfg: Config, plan: Plan<f64>, swap: bool) -> Result<PlanarScenario> {
    if !swap {
        return PlanarScenario::new(cfg, plan);
    }
    let pair = load_pair(&cfg.record.name)?.swapped();
    PlanarScenario::with_pair(cfg, plan, pair)
}

/// Refuses a `passive` pad current outside `[0, i_max]` A (the run refuses it too, naming
/// `--current`; this names the caller's argument).
pub fn check_currents(law: &PlanarLaw, i_max: f64, names: ArgNames) -> Result<()> {
    let Some(c) = law.currents() else {
        return Ok(());
    };
    match c
        .iter()
        .position(|i| !(i.is_finite() && (0.0..=i_max).contains(i)))
    {
        Some(k) => Err(Error::config(
            names.current,
            format!(
                "pad {} current {} A must lie in [0, {i_max}] A",
                k + 1,
                c[k]
            ),
        )),
        None => Ok(()),
    }
}
