//! The `suite --bound` flags: clairvoyant rows for every record and level, gap closed, and
//! the bound cache ([`crate::suite_bound`]).

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::bound::{BoundSettings, SolverSettings};
use crate::cli::batch::BatchArgs;
use crate::config::Config;
use crate::suite::{SuiteResult, SuiteSpec};
use crate::suite_bound::{self, BoundSuiteSpec};

/// `suite --bound` options.
#[derive(Debug, Clone, clap::Args)]
pub struct SuiteBoundArgs {
    /// Add `clairvoyant-j1`, `clairvoyant-j2` and `clairvoyant-mix` rows to every record and
    /// level, and the gap-closed columns (DESIGN §12).
    #[arg(long)]
    pub bound: bool,
    /// Where the bounds are cached (default `<out>/bound-cache`); a rerun with the same inputs
    /// reads them instead of recomputing.
    #[arg(long, requires = "bound")]
    pub bound_cache: Option<PathBuf>,
    /// Starting schedules of every bound, comma-separated (`best-constant` and controller
    /// names).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "best-constant,sliding-mode",
        requires = "bound"
    )]
    pub bound_starts: Vec<String>,
    /// Most wall time per start and stage of each bound (s): the budget that keeps the whole
    /// suite bounded (J1 and mix have 3 stages).
    #[arg(long, default_value_t = 5.0, requires = "bound")]
    pub bound_max_time: f64,
    /// Most solver iterations per start and stage of each bound.
    #[arg(long, default_value_t = 2000, requires = "bound")]
    pub bound_max_iter: usize,
}

/// The bound settings of the flags (checked before any run), or `None` without `--bound`.
pub fn spec_of(args: &SuiteBoundArgs, out: &Path) -> anyhow::Result<Option<BoundSuiteSpec>> {
    if !args.bound {
        return Ok(None);
    }
    if !(args.bound_max_time.is_finite() && args.bound_max_time > 0.0) {
        anyhow::bail!(
            "--bound-max-time {}: must be a positive number of seconds",
            args.bound_max_time
        );
    }
    let settings = BoundSettings {
        solver: SolverSettings {
            max_iter: args.bound_max_iter,
            max_time: Duration::from_secs_f64(args.bound_max_time),
            ..Default::default()
        },
        starts: args.bound_starts.clone(),
        ..Default::default()
    };
    settings.validate()?;
    Ok(Some(BoundSuiteSpec {
        settings,
        cache_dir: args
            .bound_cache
            .clone()
            .unwrap_or_else(|| out.join("bound-cache")),
    }))
}

/// Adds the bounds to `res` when `--bound` was given; returns a line for the terminal.
pub fn run(
    bspec: Option<BoundSuiteSpec>,
    batch: &BatchArgs,
    cfg: &Config,
    spec: &SuiteSpec,
    res: &mut SuiteResult,
) -> anyhow::Result<Option<String>> {
    let Some(bspec) = bspec else {
        return Ok(None);
    };
    let mut taken = std::mem::replace(res, SuiteResult { rows: Vec::new() });
    let ran = batch.run(|progress| {
        let c = suite_bound::add_bounds(cfg, spec, &bspec, &mut taken, progress)?;
        Ok(c)
    })?;
    *res = taken;
    Ok(Some(format!(
        "bounds: {} computed, {} read from the cache ({}), in {:.1} s on {} threads",
        ran.result.computed,
        ran.result.hits,
        bspec.cache_dir.display(),
        ran.wall_s,
        ran.threads
    )))
}
