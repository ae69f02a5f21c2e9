//! Training the neural-network inverse model (DESIGN §5.2, issue 4).
//!
//! - [`data`]: the `inverse.csv` rows, the article's train/validation split and the
//!   whole-test training/early-stopping/test split;
//! - [`net`]: the network as a flat parameter vector, forward pass, back-propagated Jacobian,
//!   Nguyen–Widrow initialisation, min/max scaling;
//! - [`lm`]: the Levenberg–Marquardt trainer with early stopping;
//! - [`inverse`]: the whole pipeline to a weights file, with the fit and force-error figures;
//! - [`codegen`]: the shipped network as Rust constants.
//!
//! The shipped network (`data/nn_inverse.json` and the constants generated from it) is
//! regenerated, byte for byte, from the repository root by
//!
//! ```text
//! cargo build --release -p mre-sim
//! target/release/mre-sim campaign --preset article --out target/campaign-article --seed 1
//! target/release/mre-sim train --data target/campaign-article/inverse.csv --out data/nn_inverse.json --seeds 1..10 --report data/nn_training --quiet
//! target/release/mre-sim gen-weights --weights data/nn_inverse.json --out crates/mre-control/src/nn/default_weights.rs
//! ```
//!
//! (`make nn-weights`). `--seeds` trains every seed on the whole-test split of
//! [`InverseData::split_by_tests`] and stores the seed with the lowest early-stopping error
//! ([`inverse::choose_seed`]; the test set is never consulted for the choice).
//!
//! Training is deterministic for a seed and does not depend on `--threads` (fixed sample
//! chunks summed in order); it does depend on the floating-point kernels matrixmultiply picks
//! for the CPU (AVX-512/AVX2/FMA), so another CPU family may differ in the last bits. A run
//! cut short by `--time-limit-s` is not reproducible.

pub mod codegen;
pub mod data;
pub mod inverse;
pub mod lm;
pub mod net;

pub use data::{InverseData, TestSplit, ThreeWay, TrainSplit};
pub use inverse::{
    choose_seed, parse_seeds, seeds_csv, seeds_md, train_inverse, train_seeds, FitStats,
    InverseTrainOptions, InverseTrainReport, SeedRun, SeedsReport,
};
pub use lm::{EpochReport, LmResult, LmSettings, Samples, StopFlag, StopReason};
pub use net::Network;

use mre_control::nn::NnError;

/// Why training could not run. Messages name the file and line where the data came from a
/// file; an underlying error is the `source`, not repeated in the message.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The data file cannot be read or parsed (file, line, column).
    #[error(transparent)]
    File(#[from] crate::campaign::DataError),
    /// The rows cannot be split into training and validation rows.
    #[error("training data: cannot split {rows} rows into {train_rows} training rows and at least one validation row")]
    Split {
        /// Rows in the data.
        rows: usize,
        /// Training rows asked for.
        train_rows: usize,
    },
    /// The data have no `test_id` column, so they cannot be split by whole tests.
    #[error("training data: no `test_id` column: the training/early-stopping/test split is by whole tests and needs the test of every row (generate the data with `mre-sim campaign`, or add a test_id column)")]
    NoTestIds,
    /// Too few tests for a three-way split.
    #[error("training data: {tests} tests cannot be split into {validation} validation, {test} test and at least one training test")]
    TooFewTests {
        /// Distinct tests in the data.
        tests: usize,
        /// Validation tests asked for.
        validation: usize,
        /// Test tests asked for.
        test: usize,
    },
    /// An input is constant over the training rows, so it cannot be scaled.
    #[error("training data: input `{name}` is constant ({value}) over the training rows: it cannot be scaled")]
    ConstantInput {
        /// The input.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The target current is constant over the training rows.
    #[error("training data: the current is constant ({value} A) over the training rows")]
    ConstantCurrent {
        /// The current, A.
        value: f64,
    },
    /// The input numbers do not make whole rows.
    #[error("training data: {numbers} input numbers do not make {rows} rows of {inputs}")]
    Shape {
        /// Input numbers given.
        numbers: usize,
        /// Rows (targets) given.
        rows: usize,
        /// Inputs per row.
        inputs: usize,
    },
    /// There are no rows.
    #[error("training data: no samples")]
    NoSamples,
    /// An input is NaN or infinite.
    #[error("training data: input {input} of sample {sample} is not finite")]
    NonFiniteInput {
        /// Input index.
        input: usize,
        /// Sample index (0-based).
        sample: usize,
    },
    /// A target is NaN or infinite.
    #[error("training data: target of sample {sample} is not finite")]
    NonFiniteTarget {
        /// Sample index (0-based).
        sample: usize,
    },
    /// Training and validation rows have different numbers of inputs.
    #[error("training data: validation rows have {validation} inputs, training rows {train}")]
    InputMismatch {
        /// Inputs of the validation rows.
        validation: usize,
        /// Inputs of the training rows.
        train: usize,
    },
    /// Writing CSV failed.
    #[error("cannot write the training data as CSV")]
    WriteCsv(#[source] csv::Error),
    /// A setting is out of range.
    #[error("training setting `{name}`: {why}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// What is required.
        why: &'static str,
    },
    /// The trained network is invalid (e.g. a parameter diverged), or of another size.
    #[error(transparent)]
    Network(#[from] NnError),
}
