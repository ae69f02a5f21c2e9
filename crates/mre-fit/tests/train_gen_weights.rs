//! The compiled-in constants are exactly what `mre-sim gen-weights` makes of the shipped file.

use mre_control::nn::NnWeights;
use mre_fit::train::codegen::default_weights_source;
use sha2::{Digest, Sha256};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

#[test]
fn default_weights_rs_is_generated_from_the_shipped_json() {
    let bytes = std::fs::read(format!("{ROOT}/data/nn_inverse.json")).unwrap();
    let w = NnWeights::from_json_str(std::str::from_utf8(&bytes).unwrap()).unwrap();
    let expected = default_weights_source(
        &w,
        "data/nn_inverse.json",
        &format!("{:x}", Sha256::digest(&bytes)),
    )
    .unwrap();
    let actual = std::fs::read_to_string(format!(
        "{ROOT}/crates/mre-control/src/nn/default_weights.rs"
    ))
    .unwrap();
    assert!(
        actual == expected,
        "default_weights.rs is stale: run `mre-sim gen-weights --weights data/nn_inverse.json \
         --out crates/mre-control/src/nn/default_weights.rs` from the repository root"
    );
}

#[test]
fn generated_numbers_parse_back_to_the_same_bits() {
    // Rust's `{:?}` for f64 prints the shortest decimal that round-trips; check it on awkward
    // values as the generator relies on it.
    for v in [0.1, -1.0 / 3.0, 1e-300, 5e-324, f64::MAX, 6.0, -0.0, 2.5e-7] {
        let s = format!("{v:?}");
        assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
    }
}

#[test]
fn refuses_a_network_of_another_size() {
    let bytes = std::fs::read_to_string(format!("{ROOT}/data/nn_inverse.json")).unwrap();
    let mut w = NnWeights::from_json_str(&bytes).unwrap();
    w.architecture.hidden = 49;
    w.layers.w1.pop();
    w.layers.b1.pop();
    w.layers.w2.pop();
    let e = default_weights_source(&w, "x.json", "0").unwrap_err();
    assert!(e.to_string().contains("expected 50, got 49"), "{e}");
}
