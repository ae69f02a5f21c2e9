//! Placeholder (replaced by `mre-sim gen-weights`).
#![allow(clippy::excessive_precision)]

use super::mlp::MlpParams;

/// The network's parameters.
pub const PARAMS: MlpParams<4, 50> = MlpParams {
    w1: [[0.0; 4]; 50],
    b1: [0.0; 50],
    w2: [0.0; 50],
    b2: 0.0,
    input_min: [-1.0; 4],
    input_max: [1.0; 4],
    output_min: 0.0,
    output_max: 1.0,
};
/// Training range min.
pub const TRAINING_MIN: [f64; 4] = [-1.0; 4];
/// Training range max.
pub const TRAINING_MAX: [f64; 4] = [1.0; 4];
