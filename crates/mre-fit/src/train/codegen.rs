//! Writes the shipped network as Rust constants (`crates/mre-control/src/nn/default_weights.rs`).
//!
//! Every number is printed with Rust's `{:?}` for `f64`, the shortest decimal that parses back
//! to the same bits, so the constants equal the JSON bit for bit.

use std::fmt::Write as _;

use mre_control::nn::NnWeights;

use super::TrainError;

/// Hidden units of the compiled-in network (DESIGN §5.2).
pub const DEFAULT_HIDDEN: usize = 50;

fn list(out: &mut String, indent: &str, v: &[f64]) {
    // Eight numbers a line keeps the file readable.
    for chunk in v.chunks(8) {
        out.push_str(indent);
        let items: Vec<String> = chunk.iter().map(|x| format!("{x:?}")).collect();
        out.push_str(&items.join(", "));
        out.push_str(",\n");
    }
}

/// The Rust source of `default_weights.rs` for a 4-50-1 network; `source` names the JSON file
/// and `sha256` its hash in the header comment.
pub fn default_weights_source(
    w: &NnWeights,
    source: &str,
    sha256: &str,
) -> Result<String, TrainError> {
    let p = w.to_params::<DEFAULT_HIDDEN>()?;
    let (lo, hi) = w.training_range_arrays()?;
    let mut s = String::new();
    let _ = write!(
        s,
        "//! The shipped 4-50-1 inverse network as constants. GENERATED, do not edit: run\n\
         //! `mre-sim gen-weights --weights {source} --out crates/mre-control/src/nn/default_weights.rs`.\n\
         //!\n\
         //! Source: `{source}` (sha256 {sha256}). Numbers are printed as the shortest decimals\n\
         //! that round-trip, so they equal the file's bit for bit (checked by a test).\n\
         #![allow(clippy::excessive_precision, clippy::unreadable_literal)]\n\
         \n\
         use super::mlp::MlpParams;\n\
         \n\
         /// Weights, biases and normalisation of the shipped network.\n\
         #[rustfmt::skip]\n\
         pub const PARAMS: MlpParams<4, 50> = MlpParams {{\n    w1: [\n"
    );
    for row in &p.w1 {
        let items: Vec<String> = row.iter().map(|x| format!("{x:?}")).collect();
        let _ = writeln!(s, "        [{}],", items.join(", "));
    }
    s.push_str("    ],\n    b1: [\n");
    list(&mut s, "        ", &p.b1);
    s.push_str("    ],\n    w2: [\n");
    list(&mut s, "        ", &p.w2);
    let arr = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = write!(
        s,
        "    ],\n    b2: {:?},\n    input_min: [{}],\n    input_max: [{}],\n    output_min: {:?},\n    output_max: {:?},\n}};\n\n",
        p.b2,
        arr(&p.input_min),
        arr(&p.input_max),
        p.output_min,
        p.output_max
    );
    let _ = write!(
        s,
        "/// Smallest value of each input seen in training (x m, x_prev m, v m/s, force N).\n\
         #[rustfmt::skip]\n\
         pub const TRAINING_MIN: [f64; 4] = [{}];\n\
         \n\
         /// Largest value of each input seen in training (x m, x_prev m, v m/s, force N).\n\
         #[rustfmt::skip]\n\
         pub const TRAINING_MAX: [f64; 4] = [{}];\n",
        arr(&lo),
        arr(&hi)
    );
    Ok(s)
}
