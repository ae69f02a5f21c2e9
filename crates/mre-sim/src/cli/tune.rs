//! `mre-sim tune CONTROLLER`: a grid over named settings on the tuning records only; writes
//! the candidates' table and the chosen settings as TOML.

use std::path::PathBuf;

use crate::cli::batch::{given_or, BatchArgs};
use crate::tune::{self, Objective, TuneSpec};

/// `mre-sim tune`.
#[derive(Debug, clap::Args)]
pub struct TuneArgs {
    /// The controller to tune.
    pub controller: String,
    /// Scenario, tuning records (held-out ones are refused), levels, threads, progress.
    #[command(flatten)]
    pub batch: BatchArgs,
    /// A setting and the values to try, `KEY=V1,V2,…` with a dotted configuration key, e.g.
    /// `controllers.mpc.deflection_weight=10,100`; repeatable. Default: the controller's grid.
    #[arg(long = "param")]
    pub grid: Vec<String>,
    /// The index to minimise (over the best constant current's): j1 (peak), j2 (RMS) or j1j2
    /// (their mean, each over its own best constant current).
    #[arg(long, default_value = "j2", value_parser = ["j1", "j2", "j1j2"])]
    pub objective: String,
    /// Output folder for `tune.md` and `tuned.toml`.
    #[arg(long, default_value = "out/tune")]
    pub out: PathBuf,
}

fn parse_value(raw: &str) -> toml::Value {
    let raw = raw.trim();
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

/// Runs `mre-sim tune`.
pub fn run(args: &TuneArgs) -> anyhow::Result<()> {
    let cfg = args.batch.scenario.config()?;
    let _out_dir = super::prepare_out_dir(&args.out)?;
    let mut spec = if args.grid.is_empty() {
        TuneSpec::new(&args.controller)?
    } else {
        TuneSpec::with_grid(&args.controller, Vec::new())
    };
    if !args.grid.is_empty() {
        spec.grid = args
            .grid
            .iter()
            .map(|p| {
                let (k, v) = p.split_once('=').ok_or_else(|| {
                    anyhow::anyhow!("--param `{p}`: expected KEY=V1,V2,… (e.g. controllers.mpc.deflection_weight=10,100)")
                })?;
                Ok((k.trim().to_string(), v.split(',').map(parse_value).collect()))
            })
            .collect::<anyhow::Result<_>>()?;
    }
    spec.records = given_or(&args.batch.records, spec.records);
    spec.levels_g = given_or(&args.batch.levels, spec.levels_g);
    spec.objective = match args.objective.as_str() {
        "j1" => Objective::PeakAccel,
        "j1j2" => Objective::PeakAndRms,
        _ => Objective::RmsAccel,
    };
    let res = args
        .batch
        .run(|progress| tune::tune(&cfg, &spec, progress))?
        .result;
    let md = tune::table_markdown(&spec, &res);
    let toml_text = tune::chosen_toml(&spec, &res)?;
    let (p_md, p_toml) = (args.out.join("tune.md"), args.out.join("tuned.toml"));
    std::fs::write(&p_md, &md)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p_md.display()))?;
    std::fs::write(&p_toml, &toml_text)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p_toml.display()))?;
    out!("{md}\n{toml_text}");
    let report = crate::html::jobs::tune_report(&args.out, &cfg, &spec, &res, &md, &toml_text)?;
    outln!(
        "wrote {}, {} and {}",
        p_md.display(),
        p_toml.display(),
        report.display()
    );
    Ok(())
}
