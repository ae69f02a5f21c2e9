//! `mre-sim run --planar`: the cabinet in plan on two pads under a record pair (DESIGN §14);
//! prints the planar table and writes `summary.json` and `timeseries.csv`.

use std::path::PathBuf;

use mre_model::planar::{Plan, PADS};

use crate::config::Config;
use crate::planar_controllers::PlanarLaw;
use crate::planar_report::{PlanarScenario, FIXED_BASE};

/// The pad currents from `--current`: none (0 A on both pads), one value (both pads) or one
/// per pad.
fn pad_currents(values: Option<&[f64]>) -> anyhow::Result<[f64; PADS]> {
    match values.unwrap_or(&[]) {
        [] => Ok([0.0; PADS]),
        [i] => Ok([*i; PADS]),
        [a, b] => Ok([*a, *b]),
        v => anyhow::bail!(
            "--current with --planar takes one current (both pads) or two (pad 1 at y = +0.35 m, \
             pad 2 at y = -0.35 m), e.g. `--current 2,2`; got {} values",
            v.len()
        ),
    }
}

/// Runs `mre-sim run --planar` on the configuration `cfg` (command-line overrides applied)
/// with `controller` (`fixed-base`, `passive` or a registry controller, per pad or with
/// `tie_pads` one for both), the `--current` values and the output folder (default
/// `out/planar-<controller>`).
pub fn run(
    cfg: Config,
    controller: &str,
    tie_pads: bool,
    current: Option<&[f64]>,
    out: Option<PathBuf>,
) -> anyhow::Result<()> {
    let law = match controller {
        FIXED_BASE | mre_control::baselines::PASSIVE if tie_pads => anyhow::bail!(
            "--tie-pads ties the pads of a controller that computes its current;              `{controller}` has none to tie (for equal constant currents use `--current 2`)"
        ),
        FIXED_BASE if current.is_some() => anyhow::bail!(
            "--current sets the pad currents of `--planar --controller passive`; the fixed base \
             has no pads, so --current would be ignored (drop --current, or use --controller \
             passive)"
        ),
        FIXED_BASE => PlanarLaw::FixedBase,
        mre_control::baselines::PASSIVE => PlanarLaw::Passive(pad_currents(current)?),
        other if current.is_some() => anyhow::bail!(
            "--current sets the pad currents of `--planar --controller passive`; controller \
             `{other}` computes its own currents, so --current would be ignored (drop \
             --current, or use --controller passive)"
        ),
        other => PlanarLaw::controller(other, tie_pads)?,
    };
    let scenario = PlanarScenario::new(cfg, Plan::default())?;
    let name = law.label().replace(' ', "-");
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("planar-{name}")));
    let _out_dir = super::prepare_out_dir(&dir)?;
    let (summary, _) = scenario.run_to_dir(&law, &dir)?;
    out!("{}", summary.table());
    outln!("wrote {}/summary.json and timeseries.csv", dir.display());
    Ok(())
}
