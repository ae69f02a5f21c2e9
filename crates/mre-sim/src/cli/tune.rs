//! `mre-sim tune CONTROLLER`: a grid over named settings on the tuning records only; writes
//! the candidates' table and the chosen settings as TOML.

use std::path::PathBuf;

use crate::cli::run::ScenarioArgs;
use crate::tune::{self, Objective, TuneSpec};

/// `mre-sim tune`.
#[derive(Debug, clap::Args)]
pub struct TuneArgs {
    /// The controller to tune.
    pub controller: String,
    /// Scenario options (structure, isolator, other settings; record options unused).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A setting and the values to try, `KEY=V1,V2,…` with a dotted configuration key, e.g.
    /// `controllers.mpc.deflection_weight=10,100`; repeatable. Default: the controller's grid.
    #[arg(long = "param")]
    pub grid: Vec<String>,
    /// Tuning records (comma-separated); default the tuning set. Held-out records are refused.
    #[arg(long, value_delimiter = ',')]
    pub records: Vec<String>,
    /// Target PGAs (g, comma-separated); default 0.1,0.2,0.3.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub levels: Vec<f64>,
    /// The index to minimise (over the best constant current's): j1 (peak) or j2 (RMS).
    #[arg(long, default_value = "j2", value_parser = ["j1", "j2"])]
    pub objective: String,
    /// Output folder for `tune.md` and `tuned.toml`.
    #[arg(long, default_value = "out/tune")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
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
    let cfg = args.scenario.config()?;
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
    if !args.records.is_empty() {
        spec.records = args.records.clone();
    }
    if !args.levels.is_empty() {
        spec.levels_g = args.levels.clone();
    }
    spec.objective = if args.objective == "j1" {
        Objective::PeakAccel
    } else {
        Objective::RmsAccel
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", args.out.display()))?;
    let bar = super::runs_bar(args.quiet);
    let res = tune::tune(&cfg, &spec, &|total| {
        bar.set_length(total as u64);
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let md = tune::table_markdown(&spec, &res);
    let toml_text = tune::chosen_toml(&spec, &res);
    let (p_md, p_toml) = (args.out.join("tune.md"), args.out.join("tuned.toml"));
    std::fs::write(&p_md, &md)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p_md.display()))?;
    std::fs::write(&p_toml, &toml_text)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p_toml.display()))?;
    out!("{md}\n{toml_text}");
    outln!("wrote {} and {}", p_md.display(), p_toml.display());
    Ok(())
}
