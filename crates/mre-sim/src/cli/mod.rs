//! The `mre-sim` command line: one module per subcommand, each with its `clap::Args` struct
//! and a `run` function; `main.rs` only dispatches.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

/// `print!` that returns an error instead of panicking when stdout is closed or full
/// (see [`stdout_write`]); use inside a function returning `anyhow::Result`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::stdout_write(format_args!($($arg)*))?
    };
}

/// `println!` that returns an error instead of panicking (see [`out!`]).
macro_rules! outln {
    () => {
        $crate::cli::stdout_write(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::cli::stdout_write(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

pub mod batch;
pub mod bound;
pub mod bound_figure;
pub mod bound_solver;
#[cfg(test)]
mod bound_solver_tests;
pub mod campaign;
pub mod compare;
pub mod export_qps;
pub mod gen_weights;
pub mod identify;
pub mod peak_figure;
pub mod planar_compare;
pub mod planar_figure;
pub mod planar_run;
pub mod record;
pub mod robust;
pub mod run;
pub mod suite;
pub mod suite_bound;
pub mod train;
pub mod tune;

/// Semi-active BTU-MRE seismic isolation: simulations, data campaigns, identification, training.
#[derive(Debug, Parser)]
#[command(name = "mre-sim", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one controller (or the fixed base) on a record.
    Run(run::RunArgs),
    /// The main job: fixed base, passive and every controller on one record, with tables and plots.
    Compare(compare::CompareArgs),
    /// The evaluation suite: every controller × record × intensity, against the fixed base
    /// and the best constant current (suite.csv, summary.md, figures).
    Suite(suite::SuiteArgs),
    /// Monte Carlo over plant–model mismatch, sensor noise and delay (robust.csv, summary.md,
    /// figures), against the nominal plant's best constant current.
    Robust(robust::RobustArgs),
    /// Tune a controller's settings on the tuning records only (a grid); writes tuned.toml.
    Tune(tune::TuneArgs),
    /// The physical limit: the clairvoyant current schedule of a record (adjoint + PANOC).
    Bound(bound::BoundArgs),
    /// The figure of the physical limit: best constant, a controller and clairvoyant schedules.
    BoundFigure(bound_figure::BoundFigureArgs),
    /// The planar figure: yaw θ(t) and corner accelerations, best constant pad pair vs a pad law.
    PlanarFigure(planar_figure::PlanarFigureArgs),
    /// A record's peak window (stroke, force, current, floor-1 acceleration): mpc-nn before
    /// and after the current floor, nmpc and the clairvoyant J1 schedule.
    PeakFigure(peak_figure::PeakFigureArgs),
    /// Synthesise the bench-test campaign (tests.csv, inverse.csv, campaign.json).
    Campaign(campaign::CampaignArgs),
    /// Identify the isolator's eight parameters from bench tests (bounded linear least squares, or the article's GA + LM).
    Identify(identify::IdentifyArgs),
    /// Train the 4-50-1 neural-network inverse model by Levenberg–Marquardt.
    Train(train::TrainArgs),
    /// A record's PGA, PGV, Arias intensity, and its 5 %-damped response spectrum (CSV, SVG).
    Record(record::RecordArgs),
    /// Write the shipped network as Rust constants from its JSON file.
    GenWeights(gen_weights::GenWeightsArgs),
    /// Export the condensed MPC QPs of an `mpc-nn` run (Clarabel in the loop, NN inverse, device) as JSON lines.
    ExportQps(export_qps::ExportQpsArgs),
}

/// Runs the parsed command line.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run(a) => run::run(&a),
        Command::Compare(a) => compare::run(&a),
        Command::Suite(a) => suite::run(&a),
        Command::Robust(a) => robust::run(&a),
        Command::Tune(a) => tune::run(&a),
        Command::Bound(a) => bound::run(&a),
        Command::BoundFigure(a) => bound_figure::run(&a),
        Command::PlanarFigure(a) => planar_figure::run(&a),
        Command::PeakFigure(a) => peak_figure::run(&a),
        Command::Campaign(a) => campaign::run(&a),
        Command::Identify(a) => identify::run(&a),
        Command::Train(a) => train::run(&a),
        Command::Record(a) => record::run(&a),
        Command::GenWeights(a) => gen_weights::run(&a),
        Command::ExportQps(a) => export_qps::run(&a),
    }
}

/// What went wrong writing to standard output; `main` ends quietly on a closed pipe.
#[derive(Debug, thiserror::Error)]
#[error("cannot write to standard output")]
pub struct StdoutError(#[source] pub std::io::Error);

/// Writes to stdout; a failure (closed pipe, full disk) is an error, not a panic.
pub fn stdout_write(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.flush())
        .map_err(|e| StdoutError(e).into())
}

/// Whether an error is a write to a closed pipe (the reader went away: `| head -1`).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Checks, before a long run, that the output folder can be created and written: creates it
/// and a probe file in it (removed again).
pub fn prepare_out_dir(dir: &Path) -> anyhow::Result<OutDir> {
    use anyhow::Context as _;
    // The folders this call creates, deepest first, so that a refusal leaves none behind.
    let mut created = Vec::new();
    let mut p = Some(dir);
    while let Some(d) = p.filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
        created.push(d.to_path_buf());
        p = d.parent();
    }
    let guard = OutDir { created };
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: cannot create the output folder", dir.display()))?;
    let probe = dir.join(".mre-sim-write-probe");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--out {}: the output folder is not writable", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(guard)
}

/// The output folder of a command (from [`prepare_out_dir`]): when dropped, the folders it
/// created that are still empty are removed (issue 21, class 11: a refused or failed command
/// leaves no empty folder behind). A folder with any file in it is kept.
#[derive(Debug)]
#[must_use = "the folder is removed again when this is dropped, if still empty"]
pub struct OutDir {
    created: Vec<PathBuf>,
}

impl Drop for OutDir {
    fn drop(&mut self) {
        for d in &self.created {
            // `remove_dir` removes empty folders only.
            if std::fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
}

/// Prints a scenario's warnings on stderr, one `warning:` line each.
pub fn print_warnings(warnings: &[String]) {
    use std::io::Write as _;
    // A full or closed stderr must not turn a warning into a panic (issue 21, class 8).
    let mut err = std::io::stderr().lock();
    for w in warnings {
        let _ = writeln!(err, "warning: {w}");
    }
}

/// The progress bar of a batch of runs (hidden with `quiet`); its length is set by the
/// library's progress callback, which reports the total with every finished run.
pub fn runs_bar(quiet: bool) -> indicatif::ProgressBar {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs [{elapsed}, eta {eta}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// A worker pool of `threads` threads (default: all cores); 0 is refused.
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            anyhow::bail!("--threads must be at least 1");
        }
        if n > crate::limits::MAX_THREADS {
            anyhow::bail!(
                "--threads {n} is more than the {} threads a pool may have",
                crate::limits::MAX_THREADS
            );
        }
        pool = pool.num_threads(n);
    }
    Ok(pool.build()?)
}
