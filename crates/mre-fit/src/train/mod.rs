//! Training the neural-network inverse model (DESIGN §5.2, issue 4).
//!
//! - [`data`]: the `inverse.csv` rows and the article's train/validation split;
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
//! target/release/mre-sim campaign --out target/campaign --seed 1
//! target/release/mre-sim train --data target/campaign/inverse.csv --out data/nn_inverse.json --seed 6
//! target/release/mre-sim gen-weights --weights data/nn_inverse.json --out crates/mre-control/src/nn/default_weights.rs
//! ```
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

pub use data::InverseData;
pub use inverse::{train_inverse, FitStats, InverseTrainOptions, InverseTrainReport};
pub use lm::{EpochReport, LmResult, LmSettings, Samples, StopReason};
pub use net::Network;

use mre_control::nn::NnError;

/// Why training could not run.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The data are unusable (file, format, shapes, non-finite numbers).
    #[error("training data: {0}")]
    Data(String),
    /// A setting is out of range.
    #[error("training settings: {0}")]
    Settings(String),
    /// The trained network is invalid (e.g. a parameter diverged).
    #[error("network: {0}")]
    Network(#[from] NnError),
}
