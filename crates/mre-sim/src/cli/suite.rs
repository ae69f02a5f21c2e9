//! `mre-sim suite`: every controller × record × intensity against the fixed base and the best
//! constant current; writes `suite.csv`, `summary.md` and the figures.

use std::path::PathBuf;

use crate::cli::batch::{given_or, BatchArgs};
use crate::suite::{self, SuiteSpec};

/// `mre-sim suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// Scenario, records, levels, threads, progress.
    #[command(flatten)]
    pub batch: BatchArgs,
    /// Output folder.
    #[arg(long, default_value = "out/suite")]
    pub out: PathBuf,
    /// Only the tuning records, or only the held-out ones.
    #[arg(long, value_parser = ["tuning", "held-out"], conflicts_with = "records")]
    pub set: Option<String>,
    /// Controllers (comma-separated); default every controller.
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
    /// The cabinet in plan on two pads over the record pairs (DESIGN §14; `--records` then
    /// names pairs): the pad laws per pad and tied against the best constant pair; writes
    /// `table.md` with the held-out summary.
    #[arg(long, conflicts_with = "set")]
    pub planar: bool,
    /// Clairvoyant bounds and gap closed (`suite --bound`).
    #[command(flatten)]
    pub bound: super::suite_bound::SuiteBoundArgs,
    /// Study only: hand nmpc the TRUE future ground acceleration over its horizon (needs
    /// `--controllers nmpc`; the constant-current sweep and the fixed base are unchanged).
    #[arg(long)]
    pub preview_oracle: bool,
}

impl SuiteArgs {
    /// The suite to run.
    pub fn spec(&self) -> SuiteSpec {
        let d = SuiteSpec::default();
        let mut records = given_or(&self.batch.records, d.records);
        if let Some(set) = &self.set {
            records = crate::catalogue::BUNDLED
                .iter()
                .filter(|b| b.set.label() == set)
                .map(|b| b.name.to_string())
                .collect();
        }
        SuiteSpec {
            records,
            controllers: given_or(&self.controllers, d.controllers),
            levels_g: given_or(&self.batch.levels, d.levels_g),
        }
    }
}

/// Runs `mre-sim suite`.
pub fn run(args: &SuiteArgs) -> anyhow::Result<()> {
    let mut cfg = args.batch.scenario.config()?;
    let spec = args.spec();
    if args.preview_oracle {
        if args.planar {
            anyhow::bail!("--preview-oracle is a study of the 1-D nmpc: drop --planar");
        }
        if args.controllers.is_empty() {
            anyhow::bail!(
                "--preview-oracle hands nmpc the true future ground acceleration: it needs \
                 --controllers nmpc (the default list holds controllers that take no preview)"
            );
        }
        crate::preview_oracle::check_names(spec.controllers.iter().map(String::as_str))?;
        cfg.preview_oracle = true;
    }
    if args.planar {
        let (r, c) = (&args.batch.records, &args.controllers);
        return super::planar_compare::suite(&cfg, r, &spec.levels_g, c, &args.out);
    }
    let bound = super::suite_bound::spec_of(&args.bound, &args.out)?;
    let _out_dir = super::prepare_out_dir(&args.out)?;
    let ran = args
        .batch
        .run(|progress| suite::run_suite(&cfg, &spec, progress))?;
    let (res, wall) = (ran.result, ran.wall_s);
    let mut res = res;
    let n_runs = res.rows.len();
    let bound_note = super::suite_bound::run(bound, &args.batch, &cfg, &spec, &mut res)?;
    let gap_md = crate::suite_bound::gap_markdown(&res, &spec.levels_g);
    suite::write_outputs(&args.out, &res, &spec.levels_g, &cfg, &gap_md)?;
    crate::provenance::write_settings(&args.out, &cfg, "suite")?;
    let mut files = vec!["suite.csv".to_string(), "summary.md".to_string()];
    if !args.no_plots {
        files.extend(crate::suite_plots::write_plots(
            &args.out,
            &res,
            &spec.levels_g,
        )?);
    }
    crate::html::jobs::suite_report(&args.out, &cfg, &res, &spec.records, &files)?;
    files.push(crate::html::FILE_NAME.into());
    outln!(
        "{} runs ({} records × {} levels × ({} controllers + fixed base + constant-current sweep)) \
         in {wall:.1} s on {} threads; wrote {} to {}",
        n_runs,
        spec.records.len(),
        spec.levels_g.len(),
        spec.controllers.len(),
        ran.threads,
        files.join(", "),
        args.out.display()
    );
    if let Some(note) = bound_note {
        outln!("{note}");
    }
    Ok(())
}
