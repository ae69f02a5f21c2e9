//! The neural-network inverse model of the isolator (DESIGN §5.2).
//!
//! A 4-50-1 tanh multilayer perceptron maps (x(t), x(t − Ts), v(t), wanted MRE force F(t)) to the
//! coil current I(t). Table of contents:
//! - [`mlp`]: fixed-size, allocation-free inference ([`Mlp`], single and batched) and its `f64` parameters ([`MlpParams`]);
//! - [`tanh`]: the hidden layer's rational `tanh` and its error bound;
//! - [`nn_inverse`]: the network behind [`InverseModel`](crate::InverseModel), with an input
//!   guard (training range) and the safety clamp ([`NnInverse`]);
//! - [`weights`] (`std`): the JSON weights file ([`NnWeights`]), loading and validation;
//! - [`default_weights`]: the shipped network as constants, generated from `data/nn_inverse.json`
//!   by `mre-sim gen-weights`.

use core::fmt;

pub mod default_weights;
pub mod mlp;
pub mod nn_inverse;
pub mod tanh;
#[cfg(feature = "std")]
pub mod weights;

pub use mlp::{Mlp, MlpParams};
pub use nn_inverse::{GuardStats, NnGuard, NnInverse, NN_INPUTS};
pub use tanh::{FastTanh, TANH_MAX_ERROR_F32, TANH_MAX_ERROR_F64};
#[cfg(feature = "std")]
pub use weights::{LoadError, NnWeights};

/// What is wrong with a network's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NnError {
    /// A parameter is NaN or infinite (`index`, and `sub` for a matrix, locate it).
    NotFinite {
        /// Which array, e.g. `"w1"`.
        what: &'static str,
        /// Index in the array (row for a matrix), 0-based.
        index: usize,
        /// Column for a matrix.
        sub: Option<usize>,
    },
    /// A range whose upper end is not above its lower end.
    EmptyRange {
        /// Which range, e.g. `"input normalisation"`.
        what: &'static str,
        /// Which input (0-based).
        index: usize,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// An array of the wrong length.
    Shape {
        /// Which array or dimension, e.g. `"layers.w1 rows"`.
        what: &'static str,
        /// Length expected.
        expected: usize,
        /// Length found.
        got: usize,
    },
    /// A setting this implementation does not support (e.g. another activation).
    Unsupported {
        /// Which setting.
        what: &'static str,
        /// What is supported.
        expected: &'static str,
    },
}

impl fmt::Display for NnError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            NnError::NotFinite {
                what,
                index,
                sub: Some(j),
            } => write!(f, "network parameter {what}[{index}][{j}] is not finite"),
            NnError::NotFinite {
                what,
                index,
                sub: None,
            } => write!(f, "network parameter {what}[{index}] is not finite"),
            NnError::EmptyRange {
                what,
                index,
                lo,
                hi,
            } => write!(
                f,
                "{what} of input {index}: empty range [{lo}, {hi}] (max must exceed min)"
            ),
            NnError::Shape {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected {expected}, got {got}"),
            NnError::Unsupported { what, expected } => {
                write!(f, "{what}: only {expected} is supported")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for NnError {}
