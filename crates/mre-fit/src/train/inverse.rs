//! Training the article's inverse model end to end: scaling, Levenberg–Marquardt, the weights
//! file, and the figures that judge it (MSE and R² of the current; the force error).
//!
//! The force error is the one that matters (issue 4): on the validation rows, the MRE force the
//! isolator model produces at the network's current (inputs clamped into the training range,
//! current into the safe range), against the wanted
//! force, beside the same figure for the analytic inverse.

use mre_control::nn::weights::{
    Architecture, DataInfo, ForceErrorMeta, InputRange, Layers, Normalisation, SeedFigures,
    SeedSelection, TestSetMeta, TrainingMeta, FORMAT, INPUT_NAMES, OUTPUT_NAME,
};
use mre_control::nn::{NnGuard, NnInverse, NnWeights};
use mre_model::Isolator;

use super::data::{InverseData, TestSplit, TrainSplit};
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
            // The analytic inverse the network is compared with, on the bench's nominal clamp.
            isolator: Isolator::new(
                mre_model::IsolatorParams::default(),
                crate::campaign::bench_limits(),
            )
            .expect("the default parameters and limits are valid"),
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
///
/// The network is judged alone: its inputs clamped into the training range
/// ([`NnGuard::Clamp`]), never handed to the analytic inverse, whatever its guard in the loop.
pub fn force_error<const H: usize>(nn: &NnInverse<f64, H>, rows: &InverseData) -> ForceErrorMeta {
    let iso = *nn.isolator();
    let nn = (*nn).with_guard(NnGuard::Clamp);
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
    train_on::<H>(&train_rows, &val_rows, data_info, opts, on_epoch)
}

/// Trains on `train_rows`, early-stopping on `val_rows`, with seed `opts.lm.seed`.
fn train_on<const H: usize>(
    train_rows: &InverseData,
    val_rows: &InverseData,
    data_info: DataInfo,
    opts: &InverseTrainOptions,
    on_epoch: impl FnMut(&EpochReport),
) -> Result<InverseTrainReport, TrainError> {
    let (inp, out) = ranges(train_rows);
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
    let train_set = normalised(train_rows, &inp, &out)?;
    let val_set = normalised(val_rows, &inp, &out)?;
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
    let train = fit_stats(&predict(train_rows), &train_rows.current);
    let val = fit_stats(&predict(val_rows), &val_rows.current);
    let force = force_error(&nn, val_rows);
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
        test: None,
        selection: None,
    };
    Ok(InverseTrainReport {
        weights,
        lm: result,
        train,
        val,
        force,
    })
}

/// One seed of [`train_seeds`]: the trained network and its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRun {
    /// The seed's training report (validation figures are the early-stopping set's).
    pub report: InverseTrainReport,
    /// Fit of the current on the test set.
    pub test: FitStats,
    /// Force error on the test set.
    pub test_force: ForceErrorMeta,
}

impl SeedRun {
    /// The figures recorded for this seed.
    pub fn figures(&self) -> SeedFigures {
        let m = &self.report.weights.training;
        SeedFigures {
            seed: m.seed,
            epochs: m.epochs,
            best_epoch: m.best_epoch,
            stop_reason: m.stop_reason.clone(),
            val_mse_a2: self.report.val.mse,
            val_r2: m.val_r2,
            test_mse_a2: self.test.mse,
            test_r2: self.test.r2.is_finite().then_some(self.test.r2),
            test_force_error: self.test_force,
        }
    }
}

/// The outcome of [`train_seeds`].
#[derive(Debug, Clone, PartialEq)]
pub struct SeedsReport {
    /// Every seed, in the order given.
    pub runs: Vec<SeedRun>,
    /// Index into `runs` of the stored network ([`choose_seed`]).
    pub chosen: usize,
    /// The weights of the chosen seed, with the test set and every seed's figures in the
    /// metadata.
    pub weights: NnWeights,
    /// Training, validation and test rows.
    pub rows: [usize; 3],
    /// Distinct test ids of the training, validation and test sets.
    pub ids: [Vec<String>; 3],
}

/// The rule that picks the stored seed, as recorded in the metadata.
pub const SELECTION_RULE: &str =
    "lowest validation (early-stopping) MSE of the current; ties to the earlier seed; test figures not consulted";

/// Index of the seed with the lowest validation (early-stopping) MSE, the earliest on a tie
/// (a NaN never wins). Only validation figures are read: the test set plays no part.
pub fn choose_seed(figures: &[SeedFigures]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (k, f) in figures.iter().enumerate() {
        if !f.val_mse_a2.is_finite() {
            continue;
        }
        if best.is_none_or(|b| f.val_mse_a2 < figures[b].val_mse_a2) {
            best = Some(k);
        }
    }
    best
}

/// Trains a `4-H-1` network for every seed of `seeds` on the whole-test three-way split of
/// `data` (see [`InverseData::split_by_tests`]): training rows, early stopping on the
/// validation rows, figures on the test rows. Stores the seed chosen by [`choose_seed`] with
/// every seed's figures; `on_seed` sees each seed as it finishes. Seeds run one after the
/// other (each on `opts.lm.threads` threads), so the outcome does not depend on threads.
pub fn train_seeds<const H: usize>(
    data: &InverseData,
    data_info: DataInfo,
    opts: &InverseTrainOptions,
    shares: TestSplit,
    seeds: &[u64],
    mut on_seed: impl FnMut(&SeedRun, std::time::Duration),
) -> Result<SeedsReport, TrainError> {
    if seeds.is_empty() {
        return Err(TrainError::Setting {
            name: "seeds",
            why: "at least one seed",
        });
    }
    let split = data.split_by_tests(shares)?;
    let mut runs = Vec::with_capacity(seeds.len());
    for &seed in seeds {
        let t0 = std::time::Instant::now();
        let o = InverseTrainOptions {
            lm: LmSettings {
                seed,
                ..opts.lm.clone()
            },
            ..opts.clone()
        };
        let report = train_on::<H>(
            &split.train,
            &split.validation,
            data_info.clone(),
            &o,
            |_| {},
        )?;
        let nn: NnInverse<f64, H> = report.weights.to_inverse(opts.isolator)?;
        let pred: Vec<f64> = split
            .test
            .inputs
            .iter()
            .map(|x| nn.network().predict_exact(x))
            .collect();
        let run = SeedRun {
            test: fit_stats(&pred, &split.test.current),
            test_force: force_error(&nn, &split.test),
            report,
        };
        on_seed(&run, t0.elapsed());
        runs.push(run);
    }
    let figures: Vec<SeedFigures> = runs.iter().map(SeedRun::figures).collect();
    let chosen = choose_seed(&figures).ok_or(TrainError::Setting {
        name: "seeds",
        why: "no seed gave a finite validation error",
    })?;
    let run = &runs[chosen];
    let mut weights = run.report.weights.clone();
    weights.training.test = Some(TestSetMeta {
        split: format!(
            "whole tests: {} training, {} validation (early stopping), {} test (shares {} and {}, rule mre_fit::campaign::held_out_roles)",
            split.ids[0].len(),
            split.ids[1].len(),
            split.ids[2].len(),
            shares.validation,
            shares.test
        ),
        validation_tests: split.ids[1].clone(),
        test_tests: split.ids[2].clone(),
        samples: split.test.len(),
        mse_a2: run.test.mse,
        r2: run.test.r2.is_finite().then_some(run.test.r2),
        force_error: run.test_force,
    });
    weights.training.selection = Some(SeedSelection {
        rule: SELECTION_RULE.into(),
        chosen_seed: seeds[chosen],
        seeds: figures,
    });
    Ok(SeedsReport {
        rows: [split.train.len(), split.validation.len(), split.test.len()],
        ids: split.ids,
        runs,
        chosen,
        weights,
    })
}

/// Parses a seed list: `A..B` (inclusive, A ≤ B) or comma-separated seeds (`3,5,7`); at most
/// 1000 seeds, no repeats.
pub fn parse_seeds(spec: &str) -> Result<Vec<u64>, String> {
    let bad = |why: &str| format!("seeds `{spec}`: {why} (write e.g. `1..10` or `3,5,7`)");
    let num = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| bad(&format!("`{}` is not a whole number", t.trim())))
    };
    let seeds: Vec<u64> = if let Some((a, b)) = spec.split_once("..") {
        let (a, b) = (num(a)?, num(b.strip_prefix('=').unwrap_or(b))?);
        if b < a {
            return Err(bad("the range is empty"));
        }
        if b - a >= 1000 {
            return Err(bad("more than 1000 seeds"));
        }
        (a..=b).collect()
    } else {
        spec.split(',').map(num).collect::<Result<_, _>>()?
    };
    if seeds.len() > 1000 {
        return Err(bad("more than 1000 seeds"));
    }
    let mut seen = std::collections::HashSet::new();
    if let Some(d) = seeds.iter().find(|s| !seen.insert(**s)) {
        return Err(bad(&format!("seed {d} is repeated")));
    }
    Ok(seeds)
}

/// `seeds.csv` of a [`SeedsReport`]: one row per seed, every figure at full precision.
pub fn seeds_csv(r: &SeedsReport) -> String {
    let mut s = String::from(
        "seed,epochs,best_epoch,stop_reason,val_mse_a2,val_r2,test_mse_a2,test_r2,\
         test_nn_force_rms_n,test_nn_force_peak_n,test_analytic_force_rms_n,test_analytic_force_peak_n,\
         test_out_of_range_fraction,test_clamped_fraction,chosen\n",
    );
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:?}"));
    for (k, run) in r.runs.iter().enumerate() {
        let f = run.figures();
        let e = &f.test_force_error;
        s.push_str(&format!(
            "{},{},{},{},{:?},{},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?},{}\n",
            f.seed,
            f.epochs,
            f.best_epoch,
            f.stop_reason,
            f.val_mse_a2,
            opt(f.val_r2),
            f.test_mse_a2,
            opt(f.test_r2),
            e.nn_rms_n,
            e.nn_peak_n,
            e.analytic_rms_n,
            e.analytic_peak_n,
            e.nn_out_of_range_fraction,
            e.nn_clamped_fraction,
            u8::from(k == r.chosen)
        ));
    }
    s
}

/// `seeds.md` of a [`SeedsReport`]: the data, the rule and the table (no times, so that the
/// file is reproducible).
pub fn seeds_md(r: &SeedsReport) -> String {
    let w = &r.weights.training;
    let opt = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.4}"));
    let mut s = String::new();
    s.push_str("# Inverse network: one training per seed\n\n");
    s.push_str(&format!(
        "Data `{}` ({} bytes, sha256 `{}`), split by whole tests: {} training tests ({} rows), \
         {} validation tests for early stopping ({} rows), {} test tests ({} rows), the test set \
         looked at only for this table.\n\n",
        w.data.file,
        w.data.bytes,
        w.data.sha256,
        r.ids[0].len(),
        r.rows[0],
        r.ids[1].len(),
        r.rows[1],
        r.ids[2].len(),
        r.rows[2]
    ));
    s.push_str(&format!(
        "Validation tests: {}. Test tests: {}.\n\n",
        r.ids[1].join(", "),
        r.ids[2].join(", ")
    ));
    s.push_str(&format!("Choice: {SELECTION_RULE}.\n\n"));
    s.push_str(
        "Force error: the MRE force the isolator model produces at the inverse's current \
         against the wanted force, on the test set. The network is judged alone: inputs \
         outside its training range are clamped into it (never handed to the analytic inverse, \
         as the loop's guard does), its current clamped into [0, I_safe(x)]; the analytic \
         inverse is `Isolator::inverse`.\n\n",
    );
    s.push_str(
        "| seed | epochs (best) | stop | val MSE (A²) | val R² | test MSE (A²) | test R² | \
         test force RMS, network (N) | peak (N) | RMS, analytic (N) | peak (N) | out of range | clamped | chosen |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (k, run) in r.runs.iter().enumerate() {
        let f = run.figures();
        let e = &f.test_force_error;
        s.push_str(&format!(
            "| {} | {} ({}) | {} | {:.4e} | {} | {:.4e} | {} | {:.2} | {:.1} | {:.2} | {:.1} | {:.2} % | {:.2} % | {} |\n",
            f.seed,
            f.epochs,
            f.best_epoch,
            f.stop_reason,
            f.val_mse_a2,
            opt(f.val_r2),
            f.test_mse_a2,
            opt(f.test_r2),
            e.nn_rms_n,
            e.nn_peak_n,
            e.analytic_rms_n,
            e.analytic_peak_n,
            100.0 * e.nn_out_of_range_fraction,
            100.0 * e.nn_clamped_fraction,
            if k == r.chosen { "**yes**" } else { "" }
        ));
    }
    let c = r.runs[r.chosen].figures();
    let e = &c.test_force_error;
    s.push_str(&format!(
        "\nChosen: seed {}. On the test set its force error RMS is {:.2} N against the analytic \
         inverse's {:.2} N ({:.2}×; wanted force RMS {:.1} N), current R² {}.\n",
        c.seed,
        e.nn_rms_n,
        e.analytic_rms_n,
        e.nn_rms_n / e.analytic_rms_n,
        e.force_rms_n,
        opt(c.test_r2)
    ));
    s
}
