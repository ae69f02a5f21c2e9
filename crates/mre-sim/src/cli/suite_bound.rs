//! The `suite --bound` flags: clairvoyant rows for every record and level, gap closed, and
//! the bound cache ([`crate::suite_bound`]).

use std::path::{Path, PathBuf};

use crate::bound::BoundSettings;
use crate::cli::batch::BatchArgs;
use crate::cli::bound_solver::{BoundSolverArgs, ForSuite};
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
    /// The solver of every bound (`--bound-starts`, `--bound-max-time`, …: as `bound`'s
    /// flags, with two starts and 5 s per start and stage by default: the budget that keeps
    /// the whole suite bounded; J1 and mix have 3 stages).
    #[command(flatten)]
    pub solver: BoundSolverArgs<ForSuite>,
}

/// The bound settings of the flags (checked before any run), or `None` without `--bound`.
pub fn spec_of(args: &SuiteBoundArgs, out: &Path) -> anyhow::Result<Option<BoundSuiteSpec>> {
    if !args.bound {
        return Ok(None);
    }
    let settings = args.solver.apply(BoundSettings::default())?;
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
