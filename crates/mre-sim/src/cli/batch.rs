//! The options every batch subcommand (`suite`, `robust`, `tune`) shares, and how a batch is
//! run: one worker pool, one progress bar, the wall time.

use crate::cli::run::ScenarioArgs;

/// Options of the batch subcommands: the scenario, the records and levels, the worker pool
/// and the progress bar.
#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    /// Scenario options (structure, isolator, settings, `[robust]` ranges; the record options
    /// are not used: the batch names its records).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Records (comma-separated names or paths); default: `suite` every bundled record,
    /// `robust` `elcentro`, `tune` the tuning set (held-out records are refused there).
    #[arg(long, value_delimiter = ',')]
    pub records: Vec<String>,
    /// Target PGAs (g, comma-separated); default 0.1,0.2,0.3 (`robust`: 0.3).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub levels: Vec<f64>,
    /// Worker threads (default: all cores). The results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// What a batch took.
pub struct Ran<T> {
    /// The batch's result.
    pub result: T,
    /// Wall time (s).
    pub wall_s: f64,
    /// Worker threads used.
    pub threads: usize,
}

/// The values given on the command line, or `default` when none were.
pub fn given_or<T: Clone>(given: &[T], default: Vec<T>) -> Vec<T> {
    if given.is_empty() {
        default
    } else {
        given.to_vec()
    }
}

impl BatchArgs {
    /// Runs `f` on the worker pool with the progress bar; `f` gets the library's progress
    /// callback (called with the total after every finished run).
    pub fn run<T: Send>(
        &self,
        f: impl FnOnce(&(dyn Fn(usize) + Sync)) -> crate::Result<T> + Send,
    ) -> anyhow::Result<Ran<T>> {
        let bar = super::runs_bar(self.quiet);
        let pool = super::thread_pool(self.threads)?;
        let start = std::time::Instant::now();
        let result = pool.install(|| {
            f(&|total| {
                bar.set_length(total as u64);
                bar.inc(1);
            })
        })?;
        bar.finish_and_clear();
        Ok(Ran {
            result,
            wall_s: start.elapsed().as_secs_f64(),
            threads: pool.current_num_threads(),
        })
    }
}
