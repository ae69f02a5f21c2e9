//! Training the article's inverse model end to end: scaling, Levenberg–Marquardt, the weights
//! file, and the figures that judge it (MSE and R² of the current; the force error).
//!
//! The force error is the one that matters (issue 4): on the validation rows, the MRE force the
//! isolator model produces at the network's guarded and clamped current, against the wanted
//! force, beside the same figure for the analytic inverse.

use mre_control::nn::weights::{
    Architecture, DataInfo, ForceErrorMeta, InputRange, Layers, Normalisation, TrainingMeta,
    FORMAT, INPUT_NAMES, OUTPUT_NAME,
};
use mre_control::nn::{NnInverse, NnWeights};
use mre_model::Isolator;

use super::data::{InverseData, TrainSplit};
use super::lm::{self, EpochReport, LmResult, LmSettings, Samples};
use super::net::{MinMax, Network};
use super::TrainError;

/// Options of [`train_inverse`].
#[derive(Debug, Clone, PartialEq)]
pub struct InverseTrainOptions {
    /// Trainer settings (its `hidden` is replaced by the const generic `H`).
    pub lm: LmSettings,
    /// Training rows first, validation rows after (default: the article's 66,060, or 90 % of
    /// smaller data).
    pub split: TrainSplit,
    /// Control period between `x_prev` and `x`, s (DESIGN §3: 5 ms).
    pub sample_period_s: f64,
    /// The isolator model for the safety clamp and the force error (DESIGN §2 defaults).
    pub isolator: Isolator<f64>,
}

impl Default for InverseTrainOptions {
    fn default() -> Self {
        Self {
            lm: LmSettings::default(),
            split: TrainSplit::default(),
            sample_period_s: 5e-3,
            isolator: Isolator::default(),
        }
    }
}

/// Goodness of fit of the current, physical units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitStats {
    /// Mean squared error, A².
    pub mse: f64,
    /// Coefficient of determination `1 − SSE/SST` (NaN if the targets are constant).
    pub r2: f64,
}

/// What [`train_inverse`] gives back.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseTrainReport {
    /// The weights file, metadata filled in.
    pub weights: NnWeights,
    /// The trainer's outcome (network in normalised form, history, times).
    pub lm: LmResult,
    /// Fit of the current on the training rows.
    pub train: FitStats,
    /// Fit of the current on the validation rows.
    pub val: FitStats,
    /// Force error on the validation rows.
    pub force: ForceErrorMeta,
}

/// MSE and R² of predictions against targets.
pub fn fit_stats(pred: &[f64], target: &[f64]) -> FitStats {
    let n = target.len().max(1) as f64;
    let mean = target.iter().sum::<f64>() / n;
    let sse: f64 = pred
        .iter()
        .zip(target)
        .map(|(p, t)| (p - t) * (p - t))
        .sum();
    let sst: f64 = target.iter().map(|t| (t - mean) * (t - mean)).sum();
    FitStats {
        mse: sse / n,
        r2: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
    }
}

/// RMS and peak of |produced − wanted| force (N) over `rows` for a current law.
fn force_error_of(
    iso: &Isolator<f64>,
    rows: &InverseData,
    mut current: impl FnMut(&[f64; 4]) -> f64,
) -> (f64, f64) {
    let (mut ss, mut peak) = (0.0f64, 0.0f64);
    for x in &rows.inputs {
        let i = current(x);
        let e = iso.force(x[0], x[2], i) - x[3];
        ss += e * e;
        peak = peak.max(e.abs());
    }
    ((ss / rows.len().max(1) as f64).sqrt(), peak)
}

/// The force error of a network inverse and of the analytic inverse on `rows`.
pub fn force_error<const H: usize>(nn: &NnInverse<f64, H>, rows: &InverseData) -> ForceErrorMeta {
    let iso = *nn.isolator();
    let (mut oor, mut clamped) = (0usize, 0usize);
    let (nn_rms, nn_peak) = force_error_of(&iso, rows, |x| {
        let out = nn.evaluate(x[0], x[1], x[2], x[3]);
        oor += usize::from(out.out_of_range);
        clamped += usize::from(out.clamped);
        out.current
    });
    let (an_rms, an_peak) = force_error_of(&iso, rows, |x| iso.inverse(x[0], x[2], x[3]));
    let analytic: Vec<f64> = rows
        .inputs
        .iter()
        .map(|x| iso.inverse(x[0], x[2], x[3]))
        .collect();
    let analytic_fit = fit_stats(&analytic, &rows.current);
    let r2 = analytic_fit.r2;
    let n = rows.len().max(1) as f64;
    let force_rms = (rows.inputs.iter().map(|x| x[3] * x[3]).sum::<f64>() / n).sqrt();
    ForceErrorMeta {
        nn_rms_n: nn_rms,
        nn_peak_n: nn_peak,
        analytic_rms_n: an_rms,
        analytic_peak_n: an_peak,
        analytic_current_r2: r2.is_finite().then_some(r2),
        analytic_current_mse_a2: analytic_fit.mse,
        force_rms_n: force_rms,
        nn_out_of_range_fraction: oor as f64 / n,
        nn_clamped_fraction: clamped as f64 / n,
    }
}

/// Per-column min/max of the inputs and of the current.
fn ranges(d: &InverseData) -> ([MinMax; 4], MinMax) {
    let mut inp: [MinMax; 4] = core::array::from_fn(|_| MinMax {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
    });
    let mut out = MinMax {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
    };
    for (x, i) in d.inputs.iter().zip(&d.current) {
        for k in 0..4 {
            inp[k].min = inp[k].min.min(x[k]);
            inp[k].max = inp[k].max.max(x[k]);
        }
        out.min = out.min.min(*i);
        out.max = out.max.max(*i);
    }
    (inp, out)
}

fn normalised(d: &InverseData, inp: &[MinMax; 4], out: &MinMax) -> Result<Samples, TrainError> {
    let x = d
        .inputs
        .iter()
        .flat_map(|r| (0..4).map(move |k| inp[k].normalise(r[k])))
        .collect();
    let y = d.current.iter().map(|i| out.normalise(*i)).collect();
    Samples::new(4, x, y)
}

/// The weights file of a trained network (metadata other than architecture left default).
fn weights_file(net: &Network, inp: &[MinMax; 4], out: &MinMax, ts: f64) -> NnWeights {
    let (i_n, h_n) = (net.inputs, net.hidden);
    let p = &net.params;
    NnWeights {
        format: FORMAT.to_string(),
        architecture: Architecture {
            inputs: i_n,
            hidden: h_n,
            outputs: 1,
            hidden_activation: "tanh".into(),
            output_activation: "linear".into(),
            input_names: INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            output_name: OUTPUT_NAME.into(),
            sample_period_s: ts,
        },
        normalisation: Normalisation {
            kind: "mapminmax".into(),
            input_min: inp.iter().map(|m| m.min).collect(),
            input_max: inp.iter().map(|m| m.max).collect(),
            output_min: out.min,
            output_max: out.max,
        },
        training_range: InputRange {
            min: inp.iter().map(|m| m.min).collect(),
            max: inp.iter().map(|m| m.max).collect(),
        },
        layers: Layers {
            w1: (0..h_n)
                .map(|h| p[h * i_n..(h + 1) * i_n].to_vec())
                .collect(),
            b1: p[h_n * i_n..h_n * i_n + h_n].to_vec(),
            w2: p[h_n * i_n + h_n..h_n * i_n + 2 * h_n].to_vec(),
            b2: p[h_n * i_n + 2 * h_n],
        },
        training: TrainingMeta::default(),
    }
}

/// Trains a `4-H-1` inverse network on `data` (split by `opts.split`: the first rows train,
/// the rest validate) and fills the weights file's metadata; `on_epoch` sees every epoch.
pub fn train_inverse<const H: usize>(
    data: &InverseData,
    data_info: DataInfo,
    opts: &InverseTrainOptions,
    on_epoch: impl FnMut(&EpochReport),
) -> Result<InverseTrainReport, TrainError> {
    let (train_rows, val_rows) = data.split_by(opts.split)?;
    let (inp, out) = ranges(&train_rows);
    for (k, m) in inp.iter().enumerate() {
        if m.max <= m.min {
            return Err(TrainError::ConstantInput {
                name: INPUT_NAMES[k],
                value: m.min,
            });
        }
    }
    if out.max <= out.min {
        return Err(TrainError::ConstantCurrent { value: out.min });
    }
    let train_set = normalised(&train_rows, &inp, &out)?;
    let val_set = normalised(&val_rows, &inp, &out)?;
    let settings = LmSettings {
        hidden: H,
        ..opts.lm.clone()
    };
    let result = lm::train(&train_set, Some(&val_set), &settings, on_epoch)?;
    let mut weights = weights_file(&result.network, &inp, &out, opts.sample_period_s);
    let nn: NnInverse<f64, H> = weights.to_inverse(opts.isolator)?;
    let predict = |d: &InverseData| -> Vec<f64> {
        d.inputs
            .iter()
            .map(|x| nn.network().predict_exact(x))
            .collect()
    };
    let train = fit_stats(&predict(&train_rows), &train_rows.current);
    let val = fit_stats(&predict(&val_rows), &val_rows.current);
    let force = force_error(&nn, &val_rows);
    weights.training = TrainingMeta {
        algorithm: "levenberg-marquardt".into(),
        seed: settings.seed,
        epochs: result.epochs,
        best_epoch: result.best_epoch,
        stop_reason: result.stop.name().into(),
        mu_final: result.mu,
        train_samples: train_rows.len(),
        val_samples: val_rows.len(),
        train_mse_a2: train.mse,
        val_mse_a2: val.mse,
        train_r2: train.r2.is_finite().then_some(train.r2),
        val_r2: val.r2.is_finite().then_some(val.r2),
        data: data_info,
        force_error: Some(force),
    };
    Ok(InverseTrainReport {
        weights,
        lm: result,
        train,
        val,
        force,
    })
}
