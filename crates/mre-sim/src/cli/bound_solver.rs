//! The bound's solver settings on the command line, one `clap` struct shared by `bound`,
//! `bound-figure`, `suite --bound` and `peak-figure` (flattened into each): the starts, the
//! iteration and time limits per start and stage, the projected-gradient tolerance, the
//! coarse-to-fine levels and the L-BFGS memory.
//!
//! The commands differ only in their defaults (a suite runs 45 bounds, so each gets less
//! time and fewer starts) and in the flag names of `suite` and `peak-figure`, which carry a
//! `bound-` prefix there (`--bound-max-time`, …; the suite's need `--bound`); [`Flags`] gives
//! both per command.

use std::marker::PhantomData;
use std::time::Duration;

use clap::builder::Resettable;
use clap::Id;

use crate::bound::{BoundSettings, SolverSettings};

/// What differs between the commands that take the bound's solver flags.
pub trait Flags: Clone + std::fmt::Debug + Send + Sync + 'static {
    /// The flags' names, in the order of [`BoundSolverArgs`]'s fields: starts, max-iter,
    /// max-time, pg-tol, coarse-blocks, lbfgs-memory.
    const NAMES: [&'static str; 6];
    /// Default starts (comma-separated).
    const STARTS: &'static str;
    /// Default wall time per start and stage (s), as text: `default_value_t` caches its text
    /// in one static shared by every `F`, so a per-command default must be a string.
    const MAX_TIME_S: &'static str;
    /// The flag the solver flags need (`suite`'s `--bound`), if any (`Reset`: none).
    fn requires() -> Resettable<Id> {
        Resettable::Reset
    }
}

/// The names of `bound` and `bound-figure`.
const PLAIN: [&str; 6] = [
    "starts",
    "max-iter",
    "max-time",
    "pg-tol",
    "coarse-blocks",
    "lbfgs-memory",
];

/// `mre-sim bound`: four starts, 20 s per start and stage.
#[derive(Debug, Clone)]
pub struct ForBound;
impl Flags for ForBound {
    const NAMES: [&'static str; 6] = PLAIN;
    const STARTS: &'static str = "best-constant,sliding-mode,lqr-inverse,mpc-nn";
    const MAX_TIME_S: &'static str = "20";
}

/// `mre-sim bound-figure`: two starts, 20 s per start and stage.
#[derive(Debug, Clone)]
pub struct ForFigure;
impl Flags for ForFigure {
    const NAMES: [&'static str; 6] = PLAIN;
    const STARTS: &'static str = "best-constant,sliding-mode";
    const MAX_TIME_S: &'static str = "20";
}

/// The `bound-` names of `suite` and `peak-figure`.
const PREFIXED: [&str; 6] = [
    "bound-starts",
    "bound-max-iter",
    "bound-max-time",
    "bound-pg-tol",
    "bound-coarse-blocks",
    "bound-lbfgs-memory",
];

/// `mre-sim suite --bound`: `--bound-*` names, two starts, 5 s per start and stage.
#[derive(Debug, Clone)]
pub struct ForSuite;
impl Flags for ForSuite {
    const NAMES: [&'static str; 6] = PREFIXED;
    const STARTS: &'static str = "best-constant,sliding-mode";
    const MAX_TIME_S: &'static str = "5";
    fn requires() -> Resettable<Id> {
        Resettable::Value(Id::from("bound"))
    }
}

/// `mre-sim peak-figure`'s J1 bound: `--bound-*` names, two starts, 20 s per start and
/// stage.
#[derive(Debug, Clone)]
pub struct ForPeak;
impl Flags for ForPeak {
    const NAMES: [&'static str; 6] = PREFIXED;
    const STARTS: &'static str = "best-constant,sliding-mode";
    const MAX_TIME_S: &'static str = "20";
}

/// The bound's solver flags (names and defaults per command, see [`Flags`]).
#[derive(Debug, Clone, clap::Args)]
pub struct BoundSolverArgs<F: Flags> {
    /// Starting schedules, comma-separated: `best-constant` and controller names (their
    /// applied schedules).
    #[arg(long = F::NAMES[0], value_delimiter = ',', default_value = F::STARTS, requires = F::requires())]
    pub starts: Vec<String>,
    /// Most solver iterations per start and stage.
    #[arg(long = F::NAMES[1], default_value_t = 2000, requires = F::requires())]
    pub max_iter: usize,
    /// Most wall time per start and stage (s).
    #[arg(long = F::NAMES[2], default_value = F::MAX_TIME_S, requires = F::requires())]
    pub max_time: f64,
    /// Stop when the projected-gradient norm falls to this (A).
    #[arg(long = F::NAMES[3], default_value_t = 1e-8, requires = F::requires())]
    pub pg_tol: f64,
    /// Coarse-to-fine levels of the first stage: control periods per block, comma-separated,
    /// each dividing the one before, ending in 1 (`1`: the fine problem only; default 16,4,1).
    #[arg(long = F::NAMES[4], value_delimiter = ',', requires = F::requires())]
    pub coarse_blocks: Option<Vec<usize>>,
    /// L-BFGS memory of the solver (pairs; default 30).
    #[arg(long = F::NAMES[5], requires = F::requires())]
    pub lbfgs_memory: Option<usize>,
    #[arg(skip)]
    _flags: PhantomData<F>,
}

impl<F: Flags> BoundSolverArgs<F> {
    /// `base` with these starts, solver limits, coarse-to-fine levels and L-BFGS memory
    /// (the flags not given keep `base`'s values), checked; errors name the flag.
    pub fn apply(&self, base: BoundSettings) -> anyhow::Result<BoundSettings> {
        let flag = |i: usize| format!("--{}", F::NAMES[i]);
        if !(self.max_time.is_finite() && self.max_time > 0.0) {
            anyhow::bail!(
                "{} {}: must be a positive number of seconds",
                flag(2),
                self.max_time
            );
        }
        if !(self.pg_tol.is_finite() && self.pg_tol > 0.0) {
            anyhow::bail!("{} {}: must be a positive number (A)", flag(3), self.pg_tol);
        }
        if self.lbfgs_memory == Some(0) {
            anyhow::bail!("{} 0: needs at least one pair", flag(5));
        }
        let s = BoundSettings {
            solver: SolverSettings {
                max_iter: self.max_iter,
                max_time: Duration::from_secs_f64(self.max_time),
                pg_tol: self.pg_tol,
                lbfgs_memory: self.lbfgs_memory.unwrap_or(base.solver.lbfgs_memory),
            },
            starts: self.starts.clone(),
            coarse_blocks: self
                .coarse_blocks
                .clone()
                .unwrap_or_else(|| base.coarse_blocks.clone()),
            ..base
        };
        s.validate()?;
        Ok(s)
    }
}
