//! `mre-sim run --planar`: the cabinet in plan on two pads under a record pair (DESIGN §14);
//! prints the planar table and writes `summary.json` and `timeseries.csv`.

use std::path::PathBuf;

use mre_model::planar::{Plan, PADS};

use crate::config::Config;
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
/// with `controller` (`passive` or `fixed-base`), the `--current` values and the output folder
/// (default `out/planar-<controller>`).
pub fn run(
    cfg: Config,
    controller: &str,
    current: Option<&[f64]>,
    out: Option<PathBuf>,
) -> anyhow::Result<()> {
    let currents = match controller {
        FIXED_BASE if current.is_some() => anyhow::bail!(
            "--current sets the pad currents of `--planar --controller passive`; the fixed base \
             has no pads, so --current would be ignored (drop --current, or use --controller \
             passive)"
        ),
        FIXED_BASE => None,
        mre_control::baselines::PASSIVE => Some(pad_currents(current)?),
        other => anyhow::bail!(
            "--planar runs `--controller passive` (constant pad currents) or `fixed-base`; \
             controller `{other}` has no planar version yet"
        ),
    };
    let scenario = PlanarScenario::new(cfg, Plan::default())?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("planar-{controller}")));
    let _out_dir = super::prepare_out_dir(&dir)?;
    let (summary, _) = scenario.run_to_dir(currents, &dir)?;
    out!("{}", summary.table());
    outln!("wrote {}/summary.json and timeseries.csv", dir.display());
    Ok(())
}
