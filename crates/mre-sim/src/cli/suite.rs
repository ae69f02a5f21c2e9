//! `mre-sim suite`: every controller × record × intensity against the fixed base and the best
//! constant current; writes `suite.csv`, `summary.md` and the figures.

use std::path::PathBuf;

use crate::cli::run::ScenarioArgs;
use crate::suite::{self, SuiteSpec};

/// `mre-sim suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// Scenario options (structure, isolator, settings; the record options are not used).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder.
    #[arg(long, default_value = "out/suite")]
    pub out: PathBuf,
    /// Records (comma-separated names or paths); default every bundled record.
    #[arg(long, value_delimiter = ',')]
    pub records: Vec<String>,
    /// Only the tuning records, or only the held-out ones.
    #[arg(long, value_parser = ["tuning", "held-out"], conflicts_with = "records")]
    pub set: Option<String>,
    /// Controllers (comma-separated); default every controller.
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Target PGAs (g, comma-separated); default 0.1,0.2,0.3.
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

impl SuiteArgs {
    /// The suite to run.
    pub fn spec(&self) -> SuiteSpec {
        let mut spec = SuiteSpec::default();
        if !self.records.is_empty() {
            spec.records = self.records.clone();
        }
        if let Some(set) = &self.set {
            spec.records = crate::catalogue::BUNDLED
                .iter()
                .filter(|b| b.set.label() == set)
                .map(|b| b.name.to_string())
                .collect();
        }
        if !self.controllers.is_empty() {
            spec.controllers = self.controllers.clone();
        }
        if !self.levels.is_empty() {
            spec.levels_g = self.levels.clone();
        }
        spec
    }
}

/// Runs `mre-sim suite`.
pub fn run(args: &SuiteArgs) -> anyhow::Result<()> {
    let cfg = args.scenario.config()?;
    let spec = args.spec();
    let _out_dir = super::prepare_out_dir(&args.out)?;
    let bar = super::runs_bar(args.quiet);
    let pool = super::thread_pool(args.threads)?;
    let start = std::time::Instant::now();
    let res = pool.install(|| {
        suite::run_suite(&cfg, &spec, &|total| {
            bar.set_length(total as u64);
            bar.inc(1);
        })
    })?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    suite::write_outputs(&args.out, &res, &spec.levels_g)?;
    crate::provenance::write_settings(&args.out, &cfg, "suite")?;
    let mut files = vec!["suite.csv".to_string(), "summary.md".to_string()];
    if !args.no_plots {
        files.extend(crate::suite_plots::write_plots(
            &args.out,
            &res,
            &spec.levels_g,
        )?);
    }
    outln!(
        "{} runs ({} records × {} levels × ({} controllers + fixed base + constant-current sweep)) \
         in {wall:.1} s on {} threads; wrote {} to {}",
        res.rows.len(),
        spec.records.len(),
        spec.levels_g.len(),
        spec.controllers.len(),
        pool.current_num_threads(),
        files.join(", "),
        args.out.display()
    );
    Ok(())
}
