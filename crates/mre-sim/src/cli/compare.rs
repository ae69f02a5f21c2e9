//! `mre-sim compare`: the main job — fixed base, passive currents and every controller on one
//! record; writes each run, `table.md`, `table.csv` and the plots.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use mre_control::registry::FIXED_BASE;

use crate::cli::run::ScenarioArgs;
use crate::compare::{self, Variant};

/// `mre-sim compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Scenario options (as for `run`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Only these variants (comma-separated labels); default all.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The variant plotted against the fixed base (default `mpc-nn`, else the last controller).
    #[arg(long)]
    pub plot: Option<String>,
    /// Write no figures.
    #[arg(long)]
    pub no_plots: bool,
    /// The cabinet in plan on two pads under a record pair (DESIGN §14): the pad laws per pad
    /// and tied against the fixed base and the best constant pair; writes `table.md`.
    #[arg(long, conflicts_with_all = ["only", "plot"])]
    pub planar: bool,
}

/// The variants of the comparison, in table order ([`compare::default_variants`]).
pub fn variants(cfg: &crate::config::Config) -> anyhow::Result<Vec<Variant>> {
    Ok(compare::default_variants(cfg)?)
}

/// Runs `mre-sim compare`.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let cfg = args.scenario.config()?;
    if args.planar {
        return super::planar_compare::compare(&cfg, &args.out);
    }
    let mut vs = variants(&cfg)?;
    if !args.only.is_empty() {
        let known: Vec<String> = vs.iter().map(|v| v.label.clone()).collect();
        for o in &args.only {
            if !known.contains(o) {
                anyhow::bail!("--only: unknown variant `{o}`; known: {}", known.join(", "));
            }
        }
        if !args.only.iter().any(|o| o == FIXED_BASE) {
            anyhow::bail!("--only must include {FIXED_BASE}: the reductions are against it");
        }
        vs.retain(|v| args.only.contains(&v.label));
    }
    // Everything that can be refused is refused before the first run and the first folder.
    if let (Some(p), false) = (&args.plot, args.no_plots) {
        if !vs.iter().any(|v| &v.label == p) {
            let known: Vec<&str> = vs.iter().map(|v| v.label.as_str()).collect();
            anyhow::bail!(
                "--plot: `{p}` is not among the variants run; known: {}",
                known.join(", ")
            );
        }
    }
    crate::scenario::Scenario::new(cfg.clone())?;
    let _out_dir = super::prepare_out_dir(&args.out)?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(vs.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let entries = compare::run_all(&cfg, &vs, |label| {
        bar.set_message(label.to_string());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let title = format!(
        "{} x{} ({:.2} s)",
        entries[0].summary.record, entries[0].summary.scale, entries[0].summary.duration_s
    );
    let rows = compare::write_outputs(&args.out, &entries, &title)?;
    out!("{}", compare::table_markdown(&rows, &title));
    let spectra = crate::html::jobs::write_floor_spectra(&args.out, &entries)?;
    let mut figure_files = Vec::new();
    let mut chosen_label = None;
    if !args.no_plots {
        let fixed = entries.iter().find(|e| e.label == FIXED_BASE);
        let chosen = match &args.plot {
            Some(p) => entries
                .iter()
                .find(|e| &e.label == p)
                .ok_or_else(|| anyhow::anyhow!("--plot: `{p}` is not among the variants run"))?,
            None => entries
                .iter()
                .find(|e| e.label == "mpc-nn")
                .or_else(|| {
                    entries
                        .iter()
                        .rev()
                        .find(|e| e.label != FIXED_BASE && e.summary.diverged_at_s.is_none())
                })
                .unwrap_or(&entries[0]),
        };
        if let Some(fixed) = fixed {
            let others: Vec<&compare::Entry> = entries
                .iter()
                .filter(|e| e.label.starts_with("passive"))
                .collect();
            match crate::compare_plots::write_plots(&args.out, fixed, chosen, &others) {
                Ok(files) => {
                    outln!(
                        "figures ({} vs fixed base): {}",
                        chosen.label,
                        files.join(", ")
                    );
                    figure_files = files;
                }
                // A run too short for a panel (e.g. --duration 0.001): the table and the runs
                // stand; the figures are skipped, said once.
                Err(crate::Error::Plot(e @ crate::plots::PlotError::EmptySeries { .. })) => {
                    super::print_warnings(&[format!(
                        "figures not drawn: {e} (the run is too short for them)"
                    )]);
                }
                Err(e) => return Err(e.into()),
            }
        }
        chosen_label = Some(chosen.label.clone());
    }
    let chosen = chosen_label
        .and_then(|l| entries.iter().find(|e| e.label == l))
        .unwrap_or(&entries[entries.len() - 1]);
    let report = crate::html::jobs::compare_report(
        &args.out,
        &cfg,
        &entries,
        chosen,
        &title,
        &figure_files,
        &spectra,
    )?;
    outln!("report: {}", report.display());
    outln!(
        "wrote {} runs, table.md and table.csv to {} in {:.2} s",
        entries.len(),
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
