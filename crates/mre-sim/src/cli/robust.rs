//! `mre-sim robust`: Monte Carlo over plant–model mismatch, sensor noise and delay; writes
//! `robust.csv`, `summary.md` and the figures.

use std::path::PathBuf;

use crate::cli::run::ScenarioArgs;
use crate::robust::{self, RobustSpec};

/// `mre-sim robust`.
#[derive(Debug, clap::Args)]
pub struct RobustArgs {
    /// Scenario options (structure, isolator, settings, `[robust]` ranges; the record options
    /// are not used).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Runs per controller and case.
    #[arg(long, default_value_t = 1000)]
    pub n: usize,
    /// Seed of the Monte Carlo.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long, default_value = "out/robust")]
    pub out: PathBuf,
    /// Records (comma-separated names or paths); default `elcentro`.
    #[arg(long, value_delimiter = ',')]
    pub records: Vec<String>,
    /// Controllers (comma-separated); default every controller but `passive`.
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Target PGAs (g, comma-separated); default 0.3.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub levels: Vec<f64>,
    /// Worker threads (default: all cores). The results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
}

/// Runs `mre-sim robust`.
pub fn run(args: &RobustArgs) -> anyhow::Result<()> {
    let cfg = args.scenario.config()?;
    let mut spec = RobustSpec {
        n: args.n,
        seed: args.seed,
        ..Default::default()
    };
    if !args.records.is_empty() {
        spec.records = args.records.clone();
    }
    if !args.controllers.is_empty() {
        spec.controllers = args.controllers.clone();
    }
    if !args.levels.is_empty() {
        spec.levels_g = args.levels.clone();
    }
    let bar = super::runs_bar(args.quiet);
    let pool = super::thread_pool(args.threads)?;
    let start = std::time::Instant::now();
    let res = pool.install(|| {
        robust::run_robust(&cfg, &spec, &|total| {
            bar.set_length(total as u64);
            bar.inc(1);
        })
    })?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    robust::write_outputs(&args.out, &res, &spec, &cfg.robust)?;
    crate::provenance::write_settings(&args.out, &cfg, "robust")?;
    let mut files = vec![
        "robust.csv".to_string(),
        "summary.md".to_string(),
        "settings.toml".to_string(),
    ];
    if !args.no_plots {
        files.extend(crate::robust_plots::write_plots(&args.out, &res)?);
    }
    outln!(
        "{} perturbed runs ({} cases × {} runs × ({} controllers + best constant)) in {wall:.1} s \
         on {} threads; wrote {} to {}",
        res.rows.len(),
        res.nominal.len(),
        spec.n,
        spec.controllers.len(),
        pool.current_num_threads(),
        files.join(", "),
        args.out.display()
    );
    Ok(())
}
