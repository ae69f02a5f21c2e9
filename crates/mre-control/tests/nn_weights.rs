//! The weights file: the compiled-in constants equal the shipped JSON bit for bit; broken
//! files fail with errors that say what is wrong.

use mre_control::nn::default_weights::{PARAMS, TRAINING_MAX, TRAINING_MIN};
use mre_control::nn::{LoadError, NnError, NnInverse, NnWeights};
use mre_model::Isolator;

const SHIPPED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/nn_inverse.json");

fn shipped_text() -> String {
    std::fs::read_to_string(SHIPPED).expect("data/nn_inverse.json is shipped")
}

fn bits<const N: usize>(v: &[f64; N]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn generated_constants_equal_the_shipped_json_bit_for_bit() {
    let w = NnWeights::load(SHIPPED).unwrap();
    let p = w.to_params::<50>().unwrap();
    for h in 0..50 {
        assert_eq!(bits(&PARAMS.w1[h]), bits(&p.w1[h]), "w1 row {h}");
    }
    assert_eq!(bits(&PARAMS.b1), bits(&p.b1));
    assert_eq!(bits(&PARAMS.w2), bits(&p.w2));
    assert_eq!(PARAMS.b2.to_bits(), p.b2.to_bits());
    assert_eq!(bits(&PARAMS.input_min), bits(&p.input_min));
    assert_eq!(bits(&PARAMS.input_max), bits(&p.input_max));
    assert_eq!(PARAMS.output_min.to_bits(), p.output_min.to_bits());
    assert_eq!(PARAMS.output_max.to_bits(), p.output_max.to_bits());
    let (lo, hi) = w.training_range_arrays().unwrap();
    assert_eq!(bits(&TRAINING_MIN), bits(&lo));
    assert_eq!(bits(&TRAINING_MAX), bits(&hi));
    // And so the two constructions are the same model.
    let from_file = NnInverse::<f64>::load(SHIPPED, Isolator::default()).unwrap();
    assert_eq!(from_file, NnInverse::<f64>::default_network());
}

#[test]
fn the_shipped_file_round_trips_and_carries_its_metadata() {
    let text = shipped_text();
    let w = NnWeights::from_json_str(&text).unwrap();
    assert_eq!(
        w.to_json_string(),
        text,
        "the file is in the writer's canonical form"
    );
    assert_eq!(w.architecture.hidden, 50);
    // The article campaign's whole-test split (data/nn_training/seeds.md): 76 training
    // tests, 9 early-stopping tests (9 more held out as the test set).
    assert_eq!(w.training.train_samples, 59_509);
    assert_eq!(w.training.val_samples, 7_045);
    assert!(w.training.force_error.is_some());
    assert_eq!(w.training.data.sha256.len(), 64);
}

fn edit(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&shipped_text()).unwrap();
    f(&mut v);
    serde_json::to_string(&v).unwrap()
}

#[test]
fn a_row_of_the_wrong_length_is_named() {
    let text = edit(|v| {
        v["layers"]["w1"][7].as_array_mut().unwrap().pop();
    });
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(
        matches!(
            e,
            LoadError::Invalid {
                source: NnError::Shape {
                    expected: 4,
                    got: 3,
                    ..
                },
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("layers.w1 row length"), "{e}");
}

#[test]
fn a_missing_hidden_unit_is_named() {
    let text = edit(|v| {
        v["layers"]["b1"].as_array_mut().unwrap().pop();
    });
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(
        e.to_string()
            .contains("layers.b1 (hidden): expected 50, got 49"),
        "{e}"
    );
    // A file for another hidden size loads, but not as a 4-50-1 network.
    let text = edit(|v| {
        v["architecture"]["hidden"] = 49.into();
        v["layers"]["w1"].as_array_mut().unwrap().pop();
        v["layers"]["b1"].as_array_mut().unwrap().pop();
        v["layers"]["w2"].as_array_mut().unwrap().pop();
    });
    let w = NnWeights::from_json_str(&text).unwrap();
    let e = w.to_params::<50>().unwrap_err();
    assert!(
        e.to_string()
            .contains("architecture.hidden: expected 50, got 49"),
        "{e}"
    );
}

#[test]
fn nan_in_the_file_is_refused() {
    // JSON has no NaN: the token itself is a syntax error, and serde_json writes NaN as null.
    let text = shipped_text().replacen("\"b2\": ", "\"b2\": NaN, \"x\": ", 1);
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(matches!(e, LoadError::Json { .. }), "{e}");
    let text = edit(|v| v["layers"]["w2"][3] = serde_json::Value::Null);
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(matches!(e, LoadError::Json { .. }), "{e}");
    assert!(e.to_string().contains("null"), "{e}");
    // A NaN that reaches the struct is caught by validation, with its place.
    let mut w = NnWeights::from_json_str(&shipped_text()).unwrap();
    w.layers.w1[12][3] = f64::NAN;
    let e = w.validate().unwrap_err();
    assert_eq!(
        e.to_string(),
        "network parameter layers.w1[12][3] is not finite"
    );
    let mut w = NnWeights::from_json_str(&shipped_text()).unwrap();
    w.training_range.max[2] = f64::INFINITY;
    assert!(w
        .validate()
        .unwrap_err()
        .to_string()
        .contains("training_range.max[2]"));
}

#[test]
fn wrong_architecture_and_unknown_fields_are_refused() {
    let text = edit(|v| v["architecture"]["hidden_activation"] = "relu".into());
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(
        e.to_string().contains("hidden_activation: only \"tanh\""),
        "{e}"
    );
    let text = edit(|v| v["architecture"]["inputs"] = 3.into());
    assert!(NnWeights::from_json_str(&text).is_err());
    let text = edit(|v| v["layers"]["w3"] = serde_json::json!([1.0]));
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(e.to_string().contains("unknown field `w3`"), "{e}");
    let text = edit(|v| {
        v["normalisation"]["input_max"][0] = v["normalisation"]["input_min"][0].clone();
    });
    let e = NnWeights::from_json_str(&text).unwrap_err();
    assert!(e.to_string().contains("empty range"), "{e}");
}

#[test]
fn file_errors_name_the_file() {
    let e = NnWeights::load("/nonexistent/nn.json").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/nn.json"), "{e}");
    let dir = std::env::temp_dir().join(format!("mre-nn-weights-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("empty.json");
    std::fs::write(&path, "").unwrap();
    let e = NnWeights::load(&path).unwrap_err();
    assert!(e.to_string().contains("empty.json"), "{e}");
    assert!(matches!(e, LoadError::Json { .. }));
    std::fs::remove_dir_all(&dir).ok();
}
