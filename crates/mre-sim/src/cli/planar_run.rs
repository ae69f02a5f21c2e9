//! `mre-sim run --planar`: the cabinet in plan on two pads under a record pair (DESIGN §14);
//! prints the planar table and writes `summary.json` and `timeseries.csv`.

use std::path::PathBuf;

use crate::config::Config;
use crate::planar_job::{self, CLI_NAMES};

/// Runs `mre-sim run --planar` on the configuration `cfg` (command-line overrides applied)
/// with `controller` (`fixed-base`, `passive` or a registry controller, per pad or with
/// `tie_pads` one for both), the `--current` values, `--swap` (the pair's second component
/// along x) and the output folder (default `out/planar-<controller>`).
pub fn run(
    cfg: Config,
    controller: &str,
    tie_pads: bool,
    current: Option<&[f64]>,
    swap: bool,
    out: Option<PathBuf>,
) -> anyhow::Result<()> {
    let law = planar_job::law(controller, tie_pads, current, CLI_NAMES)?;
    let scenario = planar_job::scenario(cfg, Default::default(), swap)?;
    let name = law.label().replace(' ', "-");
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(format!("planar-{name}")));
    let _out_dir = super::prepare_out_dir(&dir)?;
    let (summary, _) = scenario.run_to_dir(&law, &dir)?;
    out!("{}", summary.table());
    outln!("wrote {}/summary.json and timeseries.csv", dir.display());
    Ok(())
}
