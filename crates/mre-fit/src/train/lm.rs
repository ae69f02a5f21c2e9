//! Levenberg–Marquardt training of a [`Network`] on the mean squared error, with early
//! stopping on a validation set.
//!
//! Each epoch accumulates the Gauss–Newton matrix `JᵀJ` (P×P) and the gradient `Jᵀe` over the
//! training samples in blocks: the per-sample Jacobian rows of a block are written as the
//! columns of a P×B matrix and the block's contribution is one matrix product (matrixmultiply
//! through nalgebra's `gemm`), never a dense N×P Jacobian. The samples are split into a fixed
//! number of chunks, independent of the thread count; each chunk has its own accumulator and
//! the chunks are summed in order, so the result is the same bit for bit on 1 or 2 threads.
//! The step solves `(JᵀJ + μI) δ = Jᵀe` by Cholesky, with μ adapted as in MATLAB's `trainlm`
//! (μ = 1e-3, ×0.1 after a step that lowers the error, ×10 after one that does not, stop above
//! 1e10).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use nalgebra::{DMatrix, DMatrixView, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::net::{n_params, Network};
use super::TrainError;

/// Number of sample chunks the accumulation is split into (fixed, so that results do not depend
/// on the thread count).
pub const CHUNKS: usize = 8;

/// A flag another thread raises to stop a training after its current epoch (e.g. Ctrl-C
/// from Python). Clones share the flag; two flags are equal when they are the same flag.
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag over a shared boolean (raised when it is `true`).
    pub fn from_shared(flag: Arc<AtomicBool>) -> Self {
        Self(flag)
    }

    /// Asks the training to stop after the epoch in progress.
    pub fn raise(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag was raised.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for StopFlag {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Settings of the trainer; defaults from MATLAB's `trainlm` where it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct LmSettings {
    /// Hidden units (50 in the article).
    pub hidden: usize,
    /// Seed of the Nguyen–Widrow initialisation (ChaCha8).
    pub seed: u64,
    /// Most epochs (trainlm: 1000).
    pub max_epochs: u32,
    /// Stop after this many consecutive epochs without a better validation error (trainlm: 6).
    pub max_fail: u32,
    /// Initial damping μ (trainlm: 1e-3).
    pub mu_init: f64,
    /// μ factor after a successful step (trainlm: 0.1).
    pub mu_dec: f64,
    /// μ factor after a failed step (trainlm: 10).
    pub mu_inc: f64,
    /// Stop when μ exceeds this (trainlm: 1e10).
    pub mu_max: f64,
    /// Stop when the norm of the MSE gradient falls below this (trainlm: 1e-7).
    pub min_grad: f64,
    /// Stop after this much wall-clock time (checked after each epoch; `None`: no limit).
    /// A run stopped by time is not reproducible.
    pub time_limit: Option<Duration>,
    /// Worker threads for the accumulation (results do not depend on it).
    pub threads: usize,
    /// Samples per block of Jacobian rows.
    pub block: usize,
    /// Stops the training after the epoch in progress when raised (`None`: never). A run
    /// stopped so is not reproducible, like one stopped by time.
    pub stop: Option<StopFlag>,
}

impl Default for LmSettings {
    fn default() -> Self {
        Self {
            hidden: 50,
            seed: 1,
            max_epochs: 1000,
            max_fail: 6,
            mu_init: 1e-3,
            mu_dec: 0.1,
            mu_inc: 10.0,
            mu_max: 1e10,
            min_grad: 1e-7,
            time_limit: None,
            threads: 2,
            block: 256,
            stop: None,
        }
    }
}

impl LmSettings {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), TrainError> {
        let bad = |name, why| Err(TrainError::Setting { name, why });
        if self.hidden == 0 {
            return bad("hidden", "hidden units must be at least 1");
        }
        if self.threads == 0 || self.block == 0 {
            return bad("threads", "threads and block size must be at least 1");
        }
        if !(self.mu_init > 0.0 && self.mu_init.is_finite()) {
            return bad("mu_init", "mu_init must be positive and finite");
        }
        if !(self.mu_dec > 0.0 && self.mu_dec < 1.0) {
            return bad("mu_dec", "mu_dec must lie in (0, 1)");
        }
        if !(self.mu_inc > 1.0 && self.mu_inc.is_finite()) {
            return bad("mu_inc", "mu_inc must be greater than 1");
        }
        if self.mu_max.is_nan() || self.mu_max < self.mu_init {
            return bad("mu_max", "mu_max must be at least mu_init");
        }
        if self.max_fail == 0 {
            return bad("max_fail", "max_fail must be at least 1");
        }
        Ok(())
    }
}

/// Samples for training: `n` rows of `inputs` normalised numbers and `n` normalised targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    /// Inputs per row.
    pub inputs: usize,
    /// Row-major inputs, `n × inputs`.
    pub x: Vec<f64>,
    /// Targets, `n`.
    pub y: Vec<f64>,
}

impl Samples {
    /// Builds a sample set, checking the shapes and that every number is finite.
    pub fn new(inputs: usize, x: Vec<f64>, y: Vec<f64>) -> Result<Self, TrainError> {
        if inputs == 0 || x.len() != inputs * y.len() {
            return Err(TrainError::Shape {
                numbers: x.len(),
                rows: y.len(),
                inputs,
            });
        }
        if y.is_empty() {
            return Err(TrainError::NoSamples);
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(TrainError::NonFiniteInput {
                input: k % inputs,
                sample: k / inputs,
            });
        }
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            return Err(TrainError::NonFiniteTarget { sample: k });
        }
        Ok(Self { inputs, x, y })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Input row `k`.
    #[inline]
    pub fn row(&self, k: usize) -> &[f64] {
        &self.x[k * self.inputs..(k + 1) * self.inputs]
    }
}

/// One epoch, as reported to the progress callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochReport {
    /// Epoch number (1-based; 0 is the initial network).
    pub epoch: u32,
    /// Training MSE after the epoch (normalised units).
    pub mse: f64,
    /// Validation MSE after the epoch (normalised units), if there is a validation set.
    pub val_mse: Option<f64>,
    /// Damping μ after the epoch.
    pub mu: f64,
    /// Norm of the MSE gradient at the start of the epoch.
    pub grad_norm: f64,
    /// Consecutive epochs without a better validation error.
    pub val_fails: u32,
    /// Time since training started.
    pub elapsed: Duration,
}

/// Why training stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The epoch limit.
    MaxEpochs,
    /// `max_fail` consecutive epochs without a better validation error.
    ValidationStop,
    /// μ exceeded `mu_max`: no step lowers the error.
    MuMax,
    /// The gradient vanished.
    MinGradient,
    /// The time limit.
    TimeLimit,
    /// The [`StopFlag`] was raised.
    Stopped,
}

impl StopReason {
    /// A short name, as stored in the metadata.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::MaxEpochs => "max-epochs",
            StopReason::ValidationStop => "validation-stop",
            StopReason::MuMax => "mu-max",
            StopReason::MinGradient => "min-gradient",
            StopReason::TimeLimit => "time-limit",
            StopReason::Stopped => "stopped",
        }
    }
}

/// The outcome of training.
#[derive(Debug, Clone, PartialEq)]
pub struct LmResult {
    /// The network with the best validation error (the last one without a validation set).
    pub network: Network,
    /// Epochs run.
    pub epochs: u32,
    /// Epoch of `network`.
    pub best_epoch: u32,
    /// Why training stopped.
    pub stop: StopReason,
    /// μ at the end.
    pub mu: f64,
    /// Training MSE of `network` (normalised).
    pub train_mse: f64,
    /// Validation MSE of `network` (normalised), if there is a validation set.
    pub val_mse: Option<f64>,
    /// Time from the start to the epoch of `network`.
    pub time_to_best: Duration,
    /// Total training time.
    pub time: Duration,
    /// Every epoch's report.
    pub history: Vec<EpochReport>,
}

/// Per-chunk accumulators, allocated once.
struct Chunk {
    jtj: DMatrix<f64>,
    jte: DVector<f64>,
    sse: f64,
    /// Jacobian rows of a block, one sample per column (P × B).
    jt: DMatrix<f64>,
    /// Errors of a block.
    e: DVector<f64>,
}

/// The fixed chunk ranges of `n` samples.
fn chunk_ranges(n: usize) -> Vec<std::ops::Range<usize>> {
    (0..CHUNKS)
        .map(|c| (c * n / CHUNKS)..((c + 1) * n / CHUNKS))
        .collect()
}

/// Accumulates `JᵀJ`, `Jᵀe` and the sum of squared errors of one chunk.
fn accumulate_chunk(net: &Network, data: &Samples, range: std::ops::Range<usize>, ch: &mut Chunk) {
    let p = net.len();
    let b = ch.jt.ncols();
    ch.jtj.fill(0.0);
    ch.jte.fill(0.0);
    ch.sse = 0.0;
    let mut start = range.start;
    while start < range.end {
        let nb = b.min(range.end - start);
        for k in 0..nb {
            let s = start + k;
            let col = &mut ch.jt.as_mut_slice()[k * p..(k + 1) * p];
            let y = net.output_and_jacobian(data.row(s), col);
            let e = data.y[s] - y;
            ch.e[k] = e;
            ch.sse += e * e;
        }
        let jt = ch.jt.columns(0, nb);
        // The block's Jacobian (nb × P) as a strided view of the same storage.
        let j = DMatrixView::from_slice_with_strides(&ch.jt.as_slice()[..nb * p], nb, p, p, 1);
        // JᵀJ is symmetric: only the blocks on and below the diagonal of a 2×2 partition
        // are accumulated (3/4 of the work); `mirror_upper` fills the rest once per epoch.
        let h = p / 2;
        let rest = p - h;
        ch.jtj
            .view_mut((0, 0), (h, h))
            .gemm(1.0, &jt.rows(0, h), &j.columns(0, h), 1.0);
        ch.jtj
            .view_mut((h, 0), (rest, h))
            .gemm(1.0, &jt.rows(h, rest), &j.columns(0, h), 1.0);
        ch.jtj.view_mut((h, h), (rest, rest)).gemm(
            1.0,
            &jt.rows(h, rest),
            &j.columns(h, rest),
            1.0,
        );
        ch.jte.gemv(1.0, &jt, &ch.e.rows(0, nb), 1.0);
        start += nb;
    }
}

/// Copies the lower-left block of the 2×2 partition used by [`accumulate_chunk`] into the
/// upper-right one, making the matrix whole.
fn mirror_upper(m: &mut DMatrix<f64>) {
    let p = m.nrows();
    let h = p / 2;
    for c in h..p {
        for r in 0..h {
            m[(r, c)] = m[(c, r)];
        }
    }
}

/// Sum of squared errors of one chunk with parameters `params`.
fn sse_chunk(net: &Network, params: &[f64], data: &Samples, range: std::ops::Range<usize>) -> f64 {
    let mut sse = 0.0;
    for s in range {
        let e = data.y[s] - net.output_with(params, data.row(s));
        sse += e * e;
    }
    sse
}

/// Runs `work(c)` for every chunk `c` on up to `threads` scoped threads (chunk `c` on
/// thread `c % threads`) and returns the results in chunk order.
fn per_chunk<R: Send>(threads: usize, work: impl Fn(usize) -> R + Sync) -> Vec<R> {
    let threads = threads.clamp(1, CHUNKS);
    if threads == 1 {
        return (0..CHUNKS).map(&work).collect();
    }
    let mut out: Vec<Option<R>> = (0..CHUNKS).map(|_| None).collect();
    std::thread::scope(|scope| {
        let work = &work;
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..CHUNKS)
                        .step_by(threads)
                        .map(|c| (c, work(c)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            // A panic in a worker is a bug: pass it on.
            let done = h.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
            for (c, r) in done {
                out[c] = Some(r);
            }
        }
    });
    out.into_iter().flatten().collect()
}

/// The trainer's state between epochs.
struct Trainer<'a> {
    net: Network,
    data: &'a Samples,
    ranges: Vec<std::ops::Range<usize>>,
    chunks: Vec<Chunk>,
    threads: usize,
}

impl<'a> Trainer<'a> {
    fn new(net: Network, data: &'a Samples, threads: usize, block: usize) -> Self {
        let p = net.len();
        let b = block.clamp(1, data.len().max(1));
        let chunks = (0..CHUNKS)
            .map(|_| Chunk {
                jtj: DMatrix::zeros(p, p),
                jte: DVector::zeros(p),
                sse: 0.0,
                jt: DMatrix::zeros(p, b),
                e: DVector::zeros(b),
            })
            .collect();
        Self {
            net,
            data,
            ranges: chunk_ranges(data.len()),
            chunks,
            threads,
        }
    }

    /// Returns (JᵀJ, Jᵀe, SSE) at the current parameters.
    fn normal_equations(&mut self) -> (DMatrix<f64>, DVector<f64>, f64) {
        let (net, data, ranges) = (&self.net, self.data, &self.ranges);
        let threads = self.threads.clamp(1, CHUNKS);
        let mut buckets: Vec<Vec<(usize, &mut Chunk)>> = (0..threads).map(|_| Vec::new()).collect();
        for (c, ch) in self.chunks.iter_mut().enumerate() {
            buckets[c % threads].push((c, ch));
        }
        let run = |bucket: Vec<(usize, &mut Chunk)>| {
            for (c, ch) in bucket {
                accumulate_chunk(net, data, ranges[c].clone(), ch);
            }
        };
        if threads == 1 {
            buckets.into_iter().for_each(run);
        } else {
            std::thread::scope(|scope| {
                for bucket in buckets {
                    scope.spawn(move || run(bucket));
                }
            });
        }
        // Sum in chunk order: the same numbers whatever the thread count.
        let p = net.len();
        let mut jtj = DMatrix::zeros(p, p);
        let mut jte = DVector::zeros(p);
        let mut sse = 0.0;
        for ch in &self.chunks {
            jtj += &ch.jtj;
            jte += &ch.jte;
            sse += ch.sse;
        }
        mirror_upper(&mut jtj);
        (jtj, jte, sse)
    }

    fn sse(&self, params: &[f64]) -> f64 {
        per_chunk(self.threads, |c| {
            sse_chunk(&self.net, params, self.data, self.ranges[c].clone())
        })
        .into_iter()
        .sum()
    }
}

/// `JᵀJ`, `Jᵀe` and the sum of squared errors `eᵀe` of `net` on `data` (with `e = y − ŷ`),
/// accumulated exactly as the trainer does (blocks of `block` samples, [`CHUNKS`] chunks on
/// `threads` threads). Exposed to check it against a dense Jacobian.
pub fn normal_equations(
    net: &Network,
    data: &Samples,
    threads: usize,
    block: usize,
) -> (DMatrix<f64>, DVector<f64>, f64) {
    let mut tr = Trainer::new(net.clone(), data, threads, block);
    tr.normal_equations()
}

/// MSE of a network on a sample set (normalised units).
pub fn mse(net: &Network, data: &Samples) -> f64 {
    let sse: f64 = (0..data.len())
        .map(|s| {
            let e = data.y[s] - net.output(data.row(s));
            e * e
        })
        .sum();
    sse / data.len() as f64
}

/// Trains a network from a seeded Nguyen–Widrow start by Levenberg–Marquardt on the MSE.
///
/// With a validation set, stops after `max_fail` epochs without a better validation MSE and
/// returns the best-validation network; `on_epoch` sees every epoch (e.g. a progress bar).
pub fn train(
    train_set: &Samples,
    val_set: Option<&Samples>,
    settings: &LmSettings,
    mut on_epoch: impl FnMut(&EpochReport),
) -> Result<LmResult, TrainError> {
    settings.validate()?;
    if let Some(v) = val_set {
        if v.inputs != train_set.inputs {
            return Err(TrainError::InputMismatch {
                validation: v.inputs,
                train: train_set.inputs,
            });
        }
    }
    let start = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let net = Network::nguyen_widrow(train_set.inputs, settings.hidden, &mut rng);
    let p = n_params(train_set.inputs, settings.hidden);
    let mut tr = Trainer::new(net, train_set, settings.threads, settings.block);
    let n = train_set.len() as f64;
    let mut mu = settings.mu_init;
    let mut best = tr.net.clone();
    let mut best_epoch = 0;
    let mut best_val = val_set.map(|v| mse(&tr.net, v));
    let mut time_to_best = start.elapsed();
    let mut fails = 0;
    let mut history = Vec::new();
    let mut epoch = 0;
    let stop = loop {
        if epoch >= settings.max_epochs {
            break StopReason::MaxEpochs;
        }
        let (jtj, jte, sse) = tr.normal_equations();
        let grad_norm = 2.0 * jte.norm() / n;
        if grad_norm < settings.min_grad {
            break StopReason::MinGradient;
        }
        epoch += 1;
        // Try steps of growing damping until one lowers the error.
        let mut improved = None;
        while mu <= settings.mu_max {
            let mut a = jtj.clone();
            for k in 0..p {
                a[(k, k)] += mu;
            }
            if let Some(chol) = a.cholesky() {
                let delta = chol.solve(&jte);
                let trial: Vec<f64> = tr
                    .net
                    .params
                    .iter()
                    .zip(delta.iter())
                    .map(|(w, d)| w + d)
                    .collect();
                let sse2 = tr.sse(&trial);
                if sse2.is_finite() && sse2 < sse {
                    improved = Some((trial, sse2));
                    mu = (mu * settings.mu_dec).max(1e-20);
                    break;
                }
            }
            mu *= settings.mu_inc;
        }
        let Some((params, sse_new)) = improved else {
            break StopReason::MuMax;
        };
        tr.net.params = params;
        let val_mse = val_set.map(|v| mse(&tr.net, v));
        match (val_mse, best_val) {
            (Some(v), Some(bv)) if v < bv => {
                best_val = Some(v);
                best = tr.net.clone();
                best_epoch = epoch;
                time_to_best = start.elapsed();
                fails = 0;
            }
            (Some(_), Some(_)) => fails += 1,
            _ => {
                best = tr.net.clone();
                best_epoch = epoch;
                time_to_best = start.elapsed();
            }
        }
        let report = EpochReport {
            epoch,
            mse: sse_new / n,
            val_mse,
            mu,
            grad_norm,
            val_fails: fails,
            elapsed: start.elapsed(),
        };
        on_epoch(&report);
        history.push(report);
        if fails >= settings.max_fail {
            break StopReason::ValidationStop;
        }
        if let Some(limit) = settings.time_limit {
            if start.elapsed() >= limit {
                break StopReason::TimeLimit;
            }
        }
        if settings.stop.as_ref().is_some_and(StopFlag::is_raised) {
            break StopReason::Stopped;
        }
    };
    let train_mse = mse(&best, train_set);
    Ok(LmResult {
        network: best,
        epochs: epoch,
        best_epoch,
        stop,
        mu,
        train_mse,
        val_mse: best_val,
        time_to_best,
        time: start.elapsed(),
        history,
    })
}
