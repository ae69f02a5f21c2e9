//! `mre-sim robust`: Monte Carlo over plant–model mismatch, sensor noise and delay; writes
//! `robust.csv`, `summary.md` and the figures.

use std::path::PathBuf;

use crate::cli::batch::{given_or, BatchArgs};
use crate::robust::{self, RobustSpec};

/// `mre-sim robust`.
#[derive(Debug, clap::Args)]
pub struct RobustArgs {
    /// Scenario (with its `[robust]` ranges), records, levels, threads, progress.
    #[command(flatten)]
    pub batch: BatchArgs,
    /// Runs per controller and case.
    #[arg(long, default_value_t = 1000)]
    pub n: usize,
    /// Seed of the Monte Carlo.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/robust")]
    pub out: PathBuf,
    /// Controllers (comma-separated); default every controller but `passive`.
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// Runs `mre-sim robust`.
pub fn run(args: &RobustArgs) -> anyhow::Result<()> {
    let cfg = args.batch.scenario.config()?;
    let d = RobustSpec::default();
    let spec = RobustSpec {
        n: args.n,
        seed: args.seed,
        records: given_or(&args.batch.records, d.records),
        controllers: given_or(&args.controllers, d.controllers),
        levels_g: given_or(&args.batch.levels, d.levels_g),
    };
    let _out_dir = super::prepare_out_dir(&args.out)?;
    let ran = args
        .batch
        .run(|progress| robust::run_robust(&cfg, &spec, progress))?;
    let (res, wall) = (ran.result, ran.wall_s);
    robust::write_outputs(&args.out, &res, &spec, &cfg)?;
    crate::provenance::write_settings(&args.out, &cfg, "robust")?;
    let mut files = vec![
        "robust.csv".to_string(),
        "summary.md".to_string(),
        "settings.toml".to_string(),
    ];
    if !args.no_plots {
        files.extend(crate::robust_plots::write_plots(&args.out, &res)?);
    }
    crate::html::jobs::robust_report(&args.out, &cfg, &res, &spec.records, &files)?;
    files.push(crate::html::FILE_NAME.into());
    outln!(
        "{} perturbed runs ({} cases × {} runs × ({} controllers + the J1- and J2-best constants)) in {wall:.1} s \
         on {} threads; wrote {} to {}",
        res.rows.len(),
        res.nominal.len(),
        spec.n,
        spec.controllers.len(),
        ran.threads,
        files.join(", "),
        args.out.display()
    );
    Ok(())
}
