//! `mre-sim train`: trains the 4-50-1 inverse network on `inverse.csv` by Levenberg–Marquardt
//! and writes the weights file, with the fit and force-error table.
//!
//! With `--seeds` (e.g. `1..10` or `3,5,7`) it trains one network per seed on the whole-test
//! three-way split (training, early stopping, test; needs the `test_id` column), stores the
//! seed with the lowest early-stopping error (never chosen by test figures) and, with
//! `--report DIR`, writes `DIR/seeds.csv` and `DIR/seeds.md`.

use std::io::{IsTerminal, Write as _};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;

use mre_fit::train::{
    parse_seeds, seeds_csv, seeds_md, train_inverse, train_seeds, InverseData, InverseTrainOptions,
    LmSettings, TestSplit, TrainSplit,
};

/// Arguments of `mre-sim train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// Training data: CSV with columns x_m, x_prev_m, v_mps, force_n, current_a.
    #[arg(long)]
    pub data: PathBuf,
    /// Weights file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the weight initialisation.
    #[arg(long, default_value_t = LmSettings::default().seed, conflicts_with = "seeds")]
    pub seed: u64,
    /// Train one network per seed (`1..10`, inclusive, or `3,5,7`) on the whole-test split
    /// (training / early stopping / test; needs a `test_id` column) and store the seed with
    /// the lowest early-stopping error.
    #[arg(long, conflicts_with = "train_rows")]
    pub seeds: Option<String>,
    /// With --seeds: write seeds.csv and seeds.md (every seed's figures) into this folder.
    #[arg(long, requires = "seeds")]
    pub report: Option<PathBuf>,
    /// With --seeds: share of the tests held out for early stopping.
    #[arg(long, default_value_t = TestSplit::default().validation, requires = "seeds")]
    pub validation_share: f64,
    /// With --seeds: share of the tests in the test set.
    #[arg(long, default_value_t = TestSplit::default().test, requires = "seeds")]
    pub test_share: f64,
    /// Most epochs.
    #[arg(long, default_value_t = LmSettings::default().max_epochs)]
    pub max_epochs: u32,
    /// Early stopping: consecutive epochs without a better validation error (trainlm: 6).
    #[arg(long, default_value_t = LmSettings::default().max_fail)]
    pub max_fail: u32,
    /// Wall-clock limit in seconds (a run stopped by it is not reproducible).
    #[arg(long)]
    pub time_limit_s: Option<f64>,
    /// Rows used for training; the rest validate. Default (`TrainSplit::default()`, as in
    /// Python): the article's 66,060 when there are more rows, else the first 90 %.
    #[arg(long)]
    pub train_rows: Option<usize>,
    /// Worker threads (the result does not depend on it).
    #[arg(long, default_value_t = LmSettings::default().threads)]
    pub threads: usize,
    /// Control period between x_prev and x, s (stored with the weights).
    #[arg(long, default_value_t = InverseTrainOptions::default().sample_period_s, allow_negative_numbers = true)]
    pub sample_period_s: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print one line per epoch to stderr (for logs, where the bar is hidden).
    #[arg(long)]
    pub log_epochs: bool,
}

/// Runs `mre-sim train`.
pub fn run(args: &TrainArgs) -> anyhow::Result<()> {
    // The output's folder is checked before the (long) training, not after it.
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _out_dir = super::prepare_out_dir(dir)?;
    }
    let (data, info) = InverseData::read_with_info(&args.data)?;
    let time_limit = match args.time_limit_s {
        Some(t) if t.is_finite() && t > 0.0 => Some(Duration::from_secs_f64(t)),
        Some(t) => anyhow::bail!("--time-limit-s must be a positive number of seconds, got {t}"),
        None => None,
    };
    if let Some(spec) = &args.seeds {
        let seeds = parse_seeds(spec).map_err(|e| anyhow::anyhow!("--{e}"))?;
        if let Some(dir) = &args.report {
            // Checked before the (long) training, not after it.
            std::fs::create_dir_all(dir).with_context(|| {
                format!(
                    "--report {}: cannot create the report folder",
                    dir.display()
                )
            })?;
        }
        let opts = InverseTrainOptions {
            lm: LmSettings {
                max_epochs: args.max_epochs,
                max_fail: args.max_fail,
                time_limit,
                threads: args.threads,
                ..LmSettings::default()
            },
            sample_period_s: args.sample_period_s,
            ..InverseTrainOptions::default()
        };
        return run_seeds(args, &data, info, &opts, &seeds);
    }
    let opts = InverseTrainOptions {
        lm: LmSettings {
            seed: args.seed,
            max_epochs: args.max_epochs,
            max_fail: args.max_fail,
            time_limit,
            threads: args.threads,
            ..LmSettings::default()
        },
        split: TrainSplit::from_option(args.train_rows),
        sample_period_s: args.sample_period_s,
        ..InverseTrainOptions::default()
    };
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(u64::from(args.max_epochs));
        b.set_style(
            indicatif::ProgressStyle::with_template("{elapsed:>4} [{bar:30}] epoch {pos} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b
    };
    let report = train_inverse::<50>(&data, info, &opts, |e| {
        if args.log_epochs {
            let _ = writeln!(
                std::io::stderr(),
                "epoch {:4}  mse {:.4e}  val {:.4e}  mu {:.0e}  grad {:.2e}  fails {}  {:.1} s",
                e.epoch,
                e.mse,
                e.val_mse.unwrap_or(f64::NAN),
                e.mu,
                e.grad_norm,
                e.val_fails,
                e.elapsed.as_secs_f64()
            );
        }
        bar.set_position(u64::from(e.epoch));
        bar.set_message(format!(
            "mse {:.3e}  val {:.3e}  mu {:.0e}  fails {}",
            e.mse,
            e.val_mse.unwrap_or(f64::NAN),
            e.mu,
            e.val_fails
        ));
    })?;
    bar.finish_and_clear();
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::write(&args.out, report.weights.to_json_string())
        .with_context(|| format!("cannot write {}", args.out.display()))?;

    let m = &report.weights.training;
    let f = &report.force;
    let r2 = |r: Option<f64>| r.map_or("n/a".to_string(), |r| format!("{r:.4}"));
    outln!(
        "trained 4-50-1 on {} rows, validated on {} ({} of {})",
        m.train_samples,
        m.val_samples,
        m.data.file,
        m.data.bytes
    );
    outln!(
        "epochs {} (best {}), stop: {}, mu {:.0e}; time {:.1} s, best validation at {:.1} s",
        m.epochs,
        m.best_epoch,
        m.stop_reason,
        m.mu_final,
        report.lm.time.as_secs_f64(),
        report.lm.time_to_best.as_secs_f64()
    );
    outln!();
    outln!("| current I (A) | MSE (A²) | R² |");
    outln!("|---|---|---|");
    outln!("| training | {:.4e} | {} |", m.train_mse_a2, r2(m.train_r2));
    outln!("| validation | {:.4e} | {} |", m.val_mse_a2, r2(m.val_r2));
    outln!(
        "| validation, analytic inverse | {:.4e} | {} |",
        f.analytic_current_mse_a2,
        r2(f.analytic_current_r2)
    );
    outln!();
    outln!(
        "force error on validation (produced MRE force at the clamped current vs wanted; wanted force RMS {:.1} N)",
        f.force_rms_n
    );
    outln!("| inverse | RMS (N) | peak (N) |");
    outln!("|---|---|---|");
    outln!(
        "| network (NnInverse) | {:.2} | {:.2} |",
        f.nn_rms_n,
        f.nn_peak_n
    );
    outln!(
        "| analytic (Isolator::inverse) | {:.2} | {:.2} |",
        f.analytic_rms_n,
        f.analytic_peak_n
    );
    outln!(
        "network guard: {:.2} % of steps outside the training range, {:.2} % lowered by the safety clamp",
        100.0 * f.nn_out_of_range_fraction,
        100.0 * f.nn_clamped_fraction
    );
    outln!("wrote {}", args.out.display());
    Ok(())
}

/// `mre-sim train --seeds`: every seed, the report files, the chosen seed's weights.
fn run_seeds(
    args: &TrainArgs,
    data: &InverseData,
    info: mre_control::nn::weights::DataInfo,
    opts: &InverseTrainOptions,
    seeds: &[u64],
) -> anyhow::Result<()> {
    let shares = TestSplit {
        validation: args.validation_share,
        test: args.test_share,
    };
    let t0 = std::time::Instant::now();
    let quiet = args.quiet;
    let report = train_seeds::<50>(data, info, opts, shares, seeds, |run, dt| {
        if !quiet {
            let m = &run.report.weights.training;
            let _ = writeln!(
                std::io::stderr(),
                "seed {:3}: {} epochs (best {}), {}, val MSE {:.4e} A², {:.1} s",
                m.seed,
                m.epochs,
                m.best_epoch,
                m.stop_reason,
                run.report.val.mse,
                dt.as_secs_f64()
            );
        }
    })
    .with_context(|| format!("{}", args.data.display()))?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::write(&args.out, report.weights.to_json_string())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    let md = seeds_md(&report);
    if let Some(dir) = &args.report {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for (name, text) in [("seeds.csv", seeds_csv(&report)), ("seeds.md", md.clone())] {
            let p = dir.join(name);
            std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        }
    }
    outln!("{md}");
    outln!(
        "{} seeds in {:.1} s ({:.1} s per seed, {} threads)",
        seeds.len(),
        t0.elapsed().as_secs_f64(),
        t0.elapsed().as_secs_f64() / seeds.len() as f64,
        args.threads
    );
    outln!("wrote {}", args.out.display());
    if let Some(dir) = &args.report {
        outln!(
            "wrote {} and {}",
            dir.join("seeds.csv").display(),
            dir.join("seeds.md").display()
        );
    }
    Ok(())
}
