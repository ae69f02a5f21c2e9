//! `mre-sim robust`: Monte Carlo over plant–model mismatch, sensor noise and delay.
//!
//! Each run `r` draws its perturbation from its own ChaCha8 stream (seed, stream `r`), so a
//! run does not depend on the others nor on the number of threads; the same run index gives
//! the same perturbation to every controller (common random numbers). The controllers keep
//! the nominal model; the plant gets the sampled masses, storey stiffnesses and dampings,
//! isolator parameters and BTU coefficient. Sensor noise is a fraction of each channel's RMS
//! in the controller's nominal run; the delay is a whole number of control periods.
//!
//! Every controller is compared with the best constant currents **of the nominal plant** (the
//! sweep of [`crate::suite`] on the nominal plant), run on the same perturbed plant: passive
//! settings chosen without knowing the perturbation. Each index is judged against the constant
//! best FOR THAT INDEX (DESIGN §9): J1 against the J1-best current ([`BEST_CONSTANT_J1`]), J2
//! against the J2-best current ([`BEST_CONSTANT_J2`]); both are run on every perturbed plant.
//!
//! The module's parts: [`sample`](fn@sample) draws a run's perturbation and builds its
//! scenario (`sample.rs`), [`run_robust`] runs the nominal and perturbed runs (`run.rs`),
//! [`csv_text`], [`stats`] and [`summary_markdown`] report them (`report.rs`).

use mre_control::baselines::PASSIVE;
use mre_control::registry;

use crate::indices::Indices;

mod report;
mod run;
mod sample;

pub use report::{csv_text, percentile, stats, summary_markdown, write_outputs, Stats};
pub use run::run_robust;
pub use sample::{sample, Sample};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSpec {
    /// Runs per controller and case.
    pub n: usize,
    /// Seed of the whole Monte Carlo.
    pub seed: u64,
    /// Controllers (of [`registry::NAMES`], not `passive`).
    pub controllers: Vec<String>,
    /// Records.
    pub records: Vec<String>,
    /// Target PGAs (g).
    pub levels_g: Vec<f64>,
}

impl Default for RobustSpec {
    /// 1000 runs of every controller but `passive` on El Centro at 0.3 g, seed 1.
    fn default() -> Self {
        Self {
            n: 1000,
            seed: 1,
            controllers: registry::NAMES
                .iter()
                .filter(|n| **n != PASSIVE)
                .map(|n| n.to_string())
                .collect(),
            records: vec!["elcentro".into()],
            levels_g: vec![0.3],
        }
    }
}

/// Label of the passive runs at the nominal plant's J1-best constant current (the reference
/// of J1).
pub const BEST_CONSTANT_J1: &str = crate::suite::BEST_J1_LABEL;
/// Label of the passive runs at the nominal plant's J2-best constant current (the reference
/// of J2).
pub const BEST_CONSTANT_J2: &str = crate::suite::BEST_J2_LABEL;

/// One perturbed run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustRow {
    /// Record.
    pub record: String,
    /// Target PGA (g).
    pub level_g: f64,
    /// Run index (the perturbation).
    pub run: usize,
    /// Controller, [`BEST_CONSTANT_J1`] or [`BEST_CONSTANT_J2`].
    pub configuration: String,
    /// The perturbation.
    pub sample: Sample,
    /// Sensor noise standard deviations used: x (m), v (m/s), a_g (m/s²).
    pub noise: [f64; 3],
    /// Time of divergence (s).
    pub diverged_at_s: Option<f64>,
    /// The suite's indices.
    pub j: Indices,
    /// J1 over the J1 of the nominal plant's J1-best constant current, and J2 over the J2 of
    /// its J2-best constant current, both run on the same perturbed plant (the per-index
    /// reference).
    pub vs_best: [f64; 2],
    /// J2 over the J2 of the nominal plant's J1-best constant current on the same perturbed
    /// plant (the reference before the per-index one, kept for comparison).
    pub j2_vs_j1_best: f64,
    /// J2 over this configuration's nominal run.
    pub j2_vs_nominal: f64,
}

/// The nominal runs of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Nominal {
    /// Record.
    pub record: String,
    /// Target PGA (g).
    pub level_g: f64,
    /// The best constant currents of the nominal plant (A): for J1, for J2.
    pub best_current_a: [f64; 2],
    /// Indices of each configuration's nominal run ([`BEST_CONSTANT_J1`], then
    /// [`BEST_CONSTANT_J2`], then the controllers).
    pub runs: Vec<(String, Indices)>,
}

/// The result of a Monte Carlo.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustResult {
    /// The nominal runs, case by case.
    pub nominal: Vec<Nominal>,
    /// Every perturbed run: case, then run, then configuration.
    pub rows: Vec<RobustRow>,
    /// Number of floors.
    pub floors: usize,
}

#[cfg(test)]
mod tests {
    use crate::config::Config;
    #[test]
    fn ranges_that_make_a_mass_or_stiffness_non_positive_are_refused() {
        for (key, toml) in [
            ("robust.mass", "[robust]\nmass = 1.2\n"),
            ("robust.stiffness", "[robust]\nstiffness = 1.0\n"),
            ("robust.isolator", "[robust]\nisolator = -0.1\n"),
            (
                "robust.delay_max_periods",
                "[robust]\ndelay_max_periods = -1\n",
            ),
            (
                "robust.noise_fraction",
                "[robust]\nnoise_fraction = -0.01\n",
            ),
        ] {
            let c = Config::from_toml(toml).unwrap();
            let e = c.robust.validate().unwrap_err();
            assert!(e.to_string().starts_with(key), "{e}");
        }
    }
}
