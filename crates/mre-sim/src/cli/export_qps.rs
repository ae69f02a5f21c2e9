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
    // The parent folder is made (and removed again if the export fails), then the file is
    // written under a temporary name and renamed once complete: a refused export (a horizon
    // that is not supported, …) leaves neither an empty file nor a folder (issue 21, class 11).
    let _dir = match args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => Some(super::prepare_out_dir(dir)?),
        None => None,
    };
    let mut result = None;
    let written = crate::atomic::write_with(&args.out, |tmp| {
        let mut w = BufWriter::new(std::fs::File::create(tmp)?);
        let r = crate::export::export_qps(&sc, horizon, &mut w);
        let failed = r.is_err();
        result = Some(r);
        if failed {
            return Err(std::io::Error::other("export refused"));
        }
        std::io::Write::flush(&mut w)
    });
    if let Some(Err(e)) = result {
        return Err(e.into());
    }
    written.with_context(|| format!("cannot write {}", args.out.display()))?;
    let stats = result
        .and_then(Result::ok)
        .context("the QP export did not run")?;
    outln!(
        "wrote {} QPs (N = {horizon}) to {}; {} steps skipped; max |u0 clarabel − u0 fixed| = {:.3e} N",
        stats.lines,
        args.out.display(),
        stats.skipped,
        stats.max_first_move_diff
    );
    Ok(())
}
