//! `mre-sim export-qps`: the condensed MPC QPs of a closed-loop run (`mpc-nn`, Clarabel in the
//! loop, NN inverse, device actuator) as JSON lines, with both backends' solutions.

use std::io::BufWriter;
use std::path::PathBuf;

use anyhow::Context;

use super::run::ScenarioArgs;
use crate::scenario::Scenario;

/// Arguments of `mre-sim export-qps`.
#[derive(Debug, clap::Args)]
pub struct ExportQpsArgs {
    /// Scenario options (record, duration, config, …).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output file (JSON lines, one QP a line).
    #[arg(long)]
    pub out: PathBuf,
    /// MPC horizon N (5, 10, 20, 30, 50); default the configuration's (20).
    #[arg(long)]
    pub horizon: Option<usize>,
}

/// Runs `mre-sim export-qps`.
pub fn run(args: &ExportQpsArgs) -> anyhow::Result<()> {
    let cfg = args.scenario.config()?;
    let horizon = args.horizon.unwrap_or(cfg.controllers.mpc.horizon);
    let sc = Scenario::new(cfg)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let file = std::fs::File::create(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut w = BufWriter::new(file);
    let stats = crate::export::export_qps(&sc, horizon, &mut w)?;
    std::io::Write::flush(&mut w)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    outln!(
        "wrote {} QPs (N = {horizon}) to {}; {} steps skipped; max |u0 clarabel − u0 fixed| = {:.3e} N",
        stats.lines,
        args.out.display(),
        stats.skipped,
        stats.max_first_move_diff
    );
    Ok(())
}
