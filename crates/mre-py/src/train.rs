//! Training from Python: `mre.train_inverse` over `mre_fit::train::train_inverse` (the 4-50-1
//! inverse network, Levenberg–Marquardt with early stopping, DESIGN §5.2).

use std::path::PathBuf;
use std::time::Duration;

use mre_control::nn::weights::DataInfo;
use mre_fit::train::{
    train_inverse, InverseData, InverseTrainOptions, LmSettings, StopFlag, TrainSplit,
};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::opt;
use crate::errors::{error_chain, value_error, IntoPy};
use crate::interrupt;

/// Hidden units of the article's network (DESIGN §5.2).
const HIDDEN: usize = 50;

/// The training rows: a CSV file (`x_m, x_prev_m, v_mps, force_n, current_a`) or arrays.
fn rows(
    py: Python<'_>,
    data: Option<PathBuf>,
    inputs: Option<PyReadonlyArray2<'_, f64>>,
    current: Option<Vec<f64>>,
) -> PyResult<(InverseData, DataInfo)> {
    match (data, inputs, current) {
        (Some(path), None, None) => InverseData::read_with_info(&path).py_err(py),
        (None, Some(x), Some(i)) => {
            let x = x.as_array();
            if x.ncols() != 4 || x.nrows() != i.len() {
                return Err(value_error(format!(
                    "inputs must have shape (n, 4) [x_m, x_prev_m, v_mps, force_n] and current \
                     shape (n,); got {:?} and ({},)",
                    x.shape(),
                    i.len()
                )));
            }
            let mut d = InverseData::default();
            for (row, &c) in x.rows().into_iter().zip(&i) {
                let r = [row[0], row[1], row[2], row[3]];
                if let Some(k) = r.iter().chain([c].iter()).position(|v| !v.is_finite()) {
                    return Err(value_error(format!(
                        "training row {} has a non-finite value in column {k}",
                        d.len()
                    )));
                }
                d.push(r, c);
            }
            let info = DataInfo {
                file: "arrays from Python".into(),
                ..Default::default()
            };
            Ok((d, info))
        }
        _ => Err(value_error(
            "give either data (a CSV path) or both inputs (n x 4) and current (n)",
        )),
    }
}

/// Trains the inverse network; returns the weights file text (as `mre-sim train` writes it)
/// and the fit. Options left `None` take Rust's defaults (`LmSettings::default()`,
/// `InverseTrainOptions::default()`, `TrainSplit::default()`), the ones `mre-sim train` uses.
#[pyfunction]
#[pyo3(name = "_train_inverse", signature = (data = None, inputs = None, current = None, seed = None,
    max_epochs = None, max_fail = None, train_rows = None, threads = None, time_limit_s = None,
    sample_period_s = None))]
#[allow(clippy::too_many_arguments)]
pub fn train_inverse_raw<'py>(
    py: Python<'py>,
    data: Option<&Bound<'py, PyAny>>,
    inputs: Option<PyReadonlyArray2<'py, f64>>,
    current: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    max_epochs: Option<&Bound<'py, PyAny>>,
    max_fail: Option<&Bound<'py, PyAny>>,
    train_rows: Option<&Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
    time_limit_s: Option<&Bound<'py, PyAny>>,
    sample_period_s: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let data: Option<PathBuf> = opt("data", data)?;
    let current: Option<Vec<f64>> = opt("current", current)?;
    let seed: Option<u64> = opt("seed", seed)?;
    let max_epochs: Option<u32> = opt("max_epochs", max_epochs)?;
    let max_fail: Option<u32> = opt("max_fail", max_fail)?;
    let train_rows: Option<usize> = opt("train_rows", train_rows)?;
    let threads: Option<usize> = opt("threads", threads)?;
    let time_limit_s: Option<f64> = opt("time_limit_s", time_limit_s)?;
    let sample_period_s: Option<f64> = opt("sample_period_s", sample_period_s)?;
    let (d, info) = rows(py, data, inputs, current)?;
    let time_limit = match time_limit_s {
        Some(t) if t.is_finite() && t > 0.0 => Some(Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(value_error(format!(
                "time_limit_s must be a positive number of seconds, got {t}"
            )))
        }
        None => None,
    };
    let defaults = InverseTrainOptions::default();
    let lm = LmSettings::default();
    let opts = InverseTrainOptions {
        lm: LmSettings {
            seed: seed.unwrap_or(lm.seed),
            max_epochs: max_epochs.unwrap_or(lm.max_epochs),
            max_fail: max_fail.unwrap_or(lm.max_fail),
            time_limit,
            threads: threads.unwrap_or(lm.threads),
            ..lm
        },
        split: TrainSplit::from_option(train_rows),
        sample_period_s: sample_period_s.unwrap_or(defaults.sample_period_s),
        ..defaults
    };
    let report = interrupt::run(py, move |cancel| {
        // Ctrl-C stops the training itself after the epoch in progress, not only the call.
        let mut opts = opts;
        opts.lm.stop = Some(StopFlag::from_shared(cancel.shared()));
        train_inverse::<HIDDEN>(&d, info, &opts, |_| {})
    })?
    .map_err(|e| value_error(error_chain(&e)))?;
    let out = PyDict::new(py);
    out.set_item("weights_json", report.weights.to_json_string())?;
    out.set_item("train_mse_a2", report.train.mse)?;
    out.set_item("train_r2", report.train.r2)?;
    out.set_item("val_mse_a2", report.val.mse)?;
    out.set_item("val_r2", report.val.r2)?;
    out.set_item("epochs", report.lm.epochs)?;
    out.set_item("best_epoch", report.lm.best_epoch)?;
    out.set_item("stop", format!("{:?}", report.lm.stop))?;
    out.set_item("time_s", report.lm.time.as_secs_f64())?;
    Ok(out)
}

/// The defaults of `train_inverse`, from Rust (`LmSettings::default()`,
/// `InverseTrainOptions::default()`); `train_rows` is `None`: the article's 66,060 rows when
/// there are more, else 90 % (`TrainSplit::default()`).
#[pyfunction]
#[pyo3(name = "_train_defaults")]
pub fn train_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let o = InverseTrainOptions::default();
    let out = PyDict::new(py);
    out.set_item("seed", o.lm.seed)?;
    out.set_item("max_epochs", o.lm.max_epochs)?;
    out.set_item("max_fail", o.lm.max_fail)?;
    out.set_item("train_rows", py.None())?;
    out.set_item("threads", o.lm.threads)?;
    out.set_item("time_limit_s", o.lm.time_limit.map(|t| t.as_secs_f64()))?;
    out.set_item("sample_period_s", o.sample_period_s)?;
    Ok(out)
}
