//! The inverse-model pipeline on small data made from the isolator model in the test, and the
//! CSV reader (the CLI end to end: `crates/mre-sim/tests/train_cli.rs`).

mod support;

use mre_control::nn::weights::DataInfo;
use mre_control::nn::{NnInverse, NnWeights};
use mre_fit::train::inverse::{force_error, train_inverse, InverseTrainOptions};
use mre_fit::train::{InverseData, LmSettings, TrainSplit};
use mre_model::Isolator;
use support::isolator_rows;

fn small_opts(seed: u64, train_rows: usize) -> InverseTrainOptions {
    InverseTrainOptions {
        lm: LmSettings {
            seed,
            max_epochs: 60,
            ..LmSettings::default()
        },
        split: TrainSplit::Rows(train_rows),
        ..InverseTrainOptions::default()
    }
}

#[test]
fn pipeline_trains_a_useful_inverse_and_fills_the_metadata() {
    let data = isolator_rows(24, 100, 1);
    let info = DataInfo {
        file: "synthetic".into(),
        bytes: 0,
        sha256: String::new(),
    };
    let r = train_inverse::<12>(&data, info, &small_opts(1, 2000), |_| {}).unwrap();
    let m = &r.weights.training;
    assert_eq!((m.train_samples, m.val_samples), (2000, 400));
    assert_eq!(m.epochs, r.lm.epochs);
    assert!(m.best_epoch >= 1 && m.best_epoch <= m.epochs);
    // The force error of the network is a small fraction of the force it is asked for, and
    // far below that of a constant current (the data's mean current).
    let f = r.force;
    let (_, val) = data.split(2000).unwrap();
    let iso = Isolator::<f64>::default();
    let mean_i = data.current.iter().sum::<f64>() / data.len() as f64;
    let const_rms = (val
        .inputs
        .iter()
        .map(|x| {
            let e = iso.force(x[0], x[2], iso.clamp_current(x[0], mean_i)) - x[3];
            e * e
        })
        .sum::<f64>()
        / val.len() as f64)
        .sqrt();
    assert!(
        f.nn_rms_n < 0.3 * const_rms,
        "network {} N vs constant current {const_rms} N",
        f.nn_rms_n
    );
    assert!(f.nn_rms_n < 0.15 * f.force_rms_n, "{f:?}");
    assert!(f.analytic_rms_n <= f.nn_rms_n);
    assert!(f.nn_peak_n >= f.nn_rms_n);
    // The weights file round-trips through JSON and loads as an inverse with the same figures.
    let text = r.weights.to_json_string();
    let back = NnWeights::from_json_str(&text).unwrap();
    assert_eq!(back, r.weights);
    let nn: NnInverse<f64, 12> = back.to_inverse(Isolator::default()).unwrap();
    assert_eq!(force_error(&nn, &val), f);
    // The stored training range is the training rows' range.
    for k in 0..4 {
        let (lo, hi) = data.inputs[..2000]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x[k]), hi.max(x[k]))
            });
        assert_eq!(back.training_range.min[k], lo);
        assert_eq!(back.training_range.max[k], hi);
    }
}

#[test]
fn pipeline_is_deterministic_for_a_seed() {
    let data = isolator_rows(10, 80, 2);
    let run = |seed, threads| {
        let mut o = small_opts(seed, 640);
        o.lm.max_epochs = 15;
        o.lm.threads = threads;
        train_inverse::<8>(&data, DataInfo::default(), &o, |_| {})
            .unwrap()
            .weights
    };
    let a = run(3, 2);
    assert_eq!(a.to_json_string(), run(3, 2).to_json_string());
    assert_eq!(a.to_json_string(), run(3, 1).to_json_string());
    assert_ne!(a.to_json_string(), run(4, 2).to_json_string());
}

#[test]
fn constant_inputs_and_bad_splits_are_refused() {
    let mut data = isolator_rows(3, 50, 3);
    assert!(train_inverse::<4>(&data, DataInfo::default(), &small_opts(1, 150), |_| {}).is_err());
    for x in &mut data.inputs {
        x[2] = 0.0;
    }
    let e =
        train_inverse::<4>(&data, DataInfo::default(), &small_opts(1, 100), |_| {}).unwrap_err();
    assert!(e.to_string().contains("v_mps"), "{e}");
}

#[test]
fn csv_reader_takes_columns_by_name_and_names_bad_fields() {
    let text = "current_a,force_n,v_mps,x_prev_m,x_m\n1.5,10.0,0.1,0.001,0.002\n2.0,-3.0,-0.1,0.002,0.001\n";
    let d = InverseData::from_csv_reader(text.as_bytes(), "t.csv").unwrap();
    assert_eq!(
        d.inputs,
        vec![[0.002, 0.001, 0.1, 10.0], [0.001, 0.002, -0.1, -3.0]]
    );
    assert_eq!(d.current, vec![1.5, 2.0]);
    let mut out = Vec::new();
    d.write_csv(&mut out).unwrap();
    assert_eq!(
        InverseData::from_csv_reader(&out[..], "round trip").unwrap(),
        d
    );

    let missing = "x_m,x_prev_m,v_mps,current_a\n0,0,0,0\n";
    let e = InverseData::from_csv_reader(missing.as_bytes(), "m.csv").unwrap_err();
    assert!(e.to_string().contains("missing column `force_n`"), "{e}");
    let nan = "x_m,x_prev_m,v_mps,force_n,current_a\n0,0,0,0,0\n0,0,NaN,0,0\n";
    let e = InverseData::from_csv_reader(nan.as_bytes(), "n.csv").unwrap_err();
    assert!(
        e.to_string()
            .contains("n.csv, line 3, column `v_mps`: `NaN`"),
        "{e}"
    );
    let word = "x_m,x_prev_m,v_mps,force_n,current_a\n0,0,0,zero,0\n";
    let e = InverseData::from_csv_reader(word.as_bytes(), "w.csv").unwrap_err();
    assert!(
        e.to_string()
            .contains("w.csv, line 2, column `force_n`: `zero` is not a finite number"),
        "{e}"
    );
    let empty = "x_m,x_prev_m,v_mps,force_n,current_a\n";
    let e = InverseData::from_csv_reader(empty.as_bytes(), "e.csv").unwrap_err();
    assert!(e.to_string().contains("no data rows"), "{e}");
}
