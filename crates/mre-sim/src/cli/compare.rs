//! `mre-sim compare`: the main job — fixed base, passive currents and every controller on one
//! record; writes each run, `table.md`, `table.csv` and the plots.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use mre_control::mpc::BandMode;
use mre_control::registry::{self, FIXED_BASE, MPC_NN};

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
}

/// The variants of the comparison, in table order.
pub fn variants(cfg: &crate::config::Config) -> anyhow::Result<Vec<Variant>> {
    let i_hi = compare::highest_safe_constant_current(cfg)?;
    let mut v = vec![
        Variant::plain(FIXED_BASE),
        Variant {
            label: "passive-0A".into(),
            controller: "passive".into(),
            tweak: Box::new(|c| c.controllers.passive.current_a = 0.0),
        },
        Variant {
            label: format!("passive-{i_hi:.2}A"),
            controller: "passive".into(),
            tweak: Box::new(move |c| c.controllers.passive.current_a = i_hi),
        },
    ];
    for name in registry::NAMES.iter().filter(|n| **n != "passive") {
        v.push(Variant::plain(name));
        if *name == MPC_NN {
            // The semi-active band options of the MPC (its default is `first`).
            for band in [BandMode::None, BandMode::Horizon] {
                v.push(Variant {
                    label: format!("{name}-band-{}", registry::band_label(band)),
                    controller: name.to_string(),
                    tweak: Box::new(move |c| c.controllers.mpc.band = band),
                });
            }
        }
    }
    Ok(v)
}

/// Runs `mre-sim compare`.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let cfg = args.scenario.config()?;
    super::prepare_out_dir(&args.out)?;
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
            let files = crate::compare_plots::write_plots(&args.out, fixed, chosen, &others)?;
            outln!(
                "figures ({} vs fixed base): {}",
                chosen.label,
                files.join(", ")
            );
        }
    }
    outln!(
        "wrote {} runs, table.md and table.csv to {} in {:.2} s",
        entries.len(),
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
