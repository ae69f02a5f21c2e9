//! `mre-peers`: the Rust side of the peer comparison (`make bench-peers`, `benches/peers/peers.py`).
//! Each subcommand times the project's code on the same inputs the Python peers get and prints
//! one JSON object on stdout.
//!
//! - `qps FILE [REPEAT]`: solves the QPs of an `mre-sim export-qps` file in order with the
//!   fixed-size solver and with Clarabel, each warm-started along the sequence as in the loop,
//!   timing every solve with `Instant`; per-solve median/p99 (µs), iterations, and the largest
//!   first-move difference from the file's Clarabel and fixed-size solutions.
//! - `nn WEIGHTS INPUTS OUT`: the 4-50-1 network (`Mlp`, f64 and f32) on the rows of INPUTS (CSV
//!   of four physical inputs); single-call latency and per-sample cost over the whole batch
//!   (`Mlp::predict_batch`);
//!   writes the f64 outputs to OUT for the numerical comparison.
//! - `train DATA PREFIX N_TRAIN N_VAL EPOCHS THREADS`: a strided subset of `inverse.csv`,
//!   min-max normalised from its training rows, written to `PREFIX_{train,val}.csv` with the
//!   seeded Nguyen–Widrow start in `PREFIX_init.json`; trains it by `mre_fit::train::lm::train`
//!   (no early stop) and prints the validation MSE after every epoch with the elapsed time.

use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

use anyhow::{bail, Context};
use mre_control::mpc::{
    ClarabelQp, CondensedQp, FixedOptions, FixedQp, MpcSettings, QpSolution, QpSolver,
};
use mre_control::nn::{Mlp, NnWeights};
use mre_fit::train::lm::{self, LmSettings, Samples};
use mre_fit::train::{InverseData, Network};
use mre_sim::export::QpLine;
use rand::SeedableRng;
use serde_json::json;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn summary(mut t_us: Vec<f64>, iters: &[u32], du0: (f64, f64)) -> serde_json::Value {
    t_us.sort_by(f64::total_cmp);
    let mean_it = iters.iter().map(|&i| f64::from(i)).sum::<f64>() / iters.len().max(1) as f64;
    json!({
        "solves": t_us.len(),
        "median_us": percentile(&t_us, 0.5),
        "p99_us": percentile(&t_us, 0.99),
        "mean_iter": mean_it,
        "max_iter": iters.iter().max().copied().unwrap_or(0),
        "max_du0": du0.0,
        "max_du0_vs_fixed": du0.1,
    })
}

fn time_backend<const N: usize, S: QpSolver<f64, N>>(
    solver: &mut S,
    qps: &[CondensedQp<f64, N>],
    reference_u0: &[(f64, f64)],
    repeat: usize,
) -> serde_json::Value {
    let mut sol = QpSolution::<f64, N>::default();
    let (mut times, mut iters, mut du0) = (Vec::new(), Vec::new(), (0.0f64, 0.0f64));
    let mut failed = 0u64;
    for pass in 0..repeat {
        solver.reset();
        for (qp, u0) in qps.iter().zip(reference_u0) {
            let t0 = Instant::now();
            solver.solve_step(black_box(qp), &mut sol);
            let dt = t0.elapsed();
            if pass == 0 {
                iters.push(sol.iterations);
                du0.0 = du0.0.max((sol.u[0] - u0.0).abs());
                du0.1 = du0.1.max((sol.u[0] - u0.1).abs());
            }
            times.push(dt.as_secs_f64() * 1e6);
            failed += u64::from(!sol.status.is_ok());
        }
    }
    let mut v = summary(times, &iters, du0);
    v["failed_solves"] = serde_json::json!(failed);
    v
}

fn qps_n<const N: usize>(lines: &[QpLine], repeat: usize) -> anyhow::Result<serde_json::Value> {
    let s = MpcSettings {
        horizon: N,
        ..MpcSettings::default()
    };
    let qps: Vec<CondensedQp<f64, N>> = lines
        .iter()
        .map(|l| l.to_qp::<N>(s.du_max))
        .collect::<mre_sim::Result<_>>()?;
    let u0: Vec<(f64, f64)> = lines
        .iter()
        .map(|l| (l.u_clarabel[0], l.u_fixed[0]))
        .collect();
    let opts = FixedOptions {
        max_iter: s.max_iter,
        tol: s.feas_tol.max(100.0 * f64::EPSILON) * s.u_max,
    };
    let mut fixed = FixedQp::new(&qps[0].h, opts).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut clar =
        ClarabelQp::<N>::from_settings(&qps[0].h, &s).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(json!({
        "n": N,
        "u_max": s.u_max,
        "fixed": time_backend(&mut fixed, &qps, &u0, repeat),
        "clarabel": time_backend(&mut clar, &qps, &u0, repeat),
    }))
}

fn qps(file: &str, repeat: usize) -> anyhow::Result<serde_json::Value> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {file}"))?;
    let lines: Vec<QpLine> = text
        .lines()
        .enumerate()
        .map(|(i, l)| serde_json::from_str(l).with_context(|| format!("{file}:{}", i + 1)))
        .collect::<anyhow::Result<_>>()?;
    let Some(first) = lines.first() else {
        bail!("{file}: no QPs");
    };
    match first.n {
        5 => qps_n::<5>(&lines, repeat),
        10 => qps_n::<10>(&lines, repeat),
        20 => qps_n::<20>(&lines, repeat),
        30 => qps_n::<30>(&lines, repeat),
        50 => qps_n::<50>(&lines, repeat),
        n => bail!("{file}: horizon {n} not supported"),
    }
}

fn read_rows<const C: usize>(path: &str) -> anyhow::Result<Vec<[f64; C]>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {path}"))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let v: Vec<f64> = l
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("{path}:{}: not numbers", i + 1))?;
            v.try_into()
                .map_err(|_| anyhow::anyhow!("{path}:{}: expected {C} columns", i + 1))
        })
        .collect()
}

fn nn_time<T: mre_model::Real>(net: &Mlp<T, 4, 50>, xs: &[[T; 4]]) -> (f64, f64) {
    // Single call: the median of timing one prediction at a time (includes ~20 ns of clock).
    let mut single: Vec<f64> = Vec::with_capacity(xs.len());
    for x in xs.iter().take(2000) {
        let t0 = Instant::now();
        black_box(net.predict(black_box(x)));
        single.push(t0.elapsed().as_secs_f64() * 1e9);
    }
    single.sort_by(f64::total_cmp);
    // Batch: every row through `Mlp::predict_batch` (blocks of samples, vectorised), best of
    // 5 passes, per sample.
    let mut best = f64::INFINITY;
    let mut out = vec![T::zero(); xs.len()];
    for _ in 0..5 {
        let t0 = Instant::now();
        net.predict_batch(black_box(xs), &mut out);
        black_box(&out);
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / xs.len() as f64);
    }
    (percentile(&single, 0.5), best)
}

fn nn(weights: &str, inputs: &str, out: &str) -> anyhow::Result<serde_json::Value> {
    let w = NnWeights::load(weights).map_err(|e| anyhow::anyhow!("{weights}: {e}"))?;
    let p = w
        .to_params::<50>()
        .map_err(|e| anyhow::anyhow!("{weights}: {e}"))?;
    let n64 = Mlp::<f64, 4, 50>::new(&p).map_err(|e| anyhow::anyhow!("{e}"))?;
    let n32 = Mlp::<f32, 4, 50>::new(&p).map_err(|e| anyhow::anyhow!("{e}"))?;
    let xs = read_rows::<4>(inputs)?;
    let xs32: Vec<[f32; 4]> = xs.iter().map(|x| x.map(|v| v as f32)).collect();
    let (s64, b64) = nn_time(&n64, &xs);
    let (s32, b32) = nn_time(&n32, &xs32);
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(out).with_context(|| format!("cannot create {out}"))?,
    );
    let mut d32 = 0.0f64;
    for (x, x32) in xs.iter().zip(&xs32) {
        let y = n64.predict(x);
        d32 = d32.max((f64::from(n32.predict(x32)) - y).abs());
        writeln!(f, "{y:.17e}")?;
    }
    f.flush()?;
    Ok(json!({
        "samples": xs.len(),
        "f64": {"single_ns": s64, "batch_ns_per_sample": b64},
        "f32": {"single_ns": s32, "batch_ns_per_sample": b32, "max_abs_diff_to_f64_a": d32},
    }))
}

/// Strided subset of `rows` with `n` entries.
fn strided(d: &InverseData, n: usize) -> Vec<([f64; 4], f64)> {
    let step = (d.len() / n.max(1)).max(1);
    (0..d.len())
        .step_by(step)
        .take(n)
        .map(|i| (d.inputs[i], d.current[i]))
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn train(
    data: &str,
    prefix: &str,
    n_train: usize,
    n_val: usize,
    epochs: u32,
    threads: usize,
) -> anyhow::Result<serde_json::Value> {
    let all = InverseData::read_csv(data.as_ref())?;
    // The split `mre-sim train` and `mre.train_inverse` use by default.
    let (tr, va) = all.split_by(mre_fit::train::TrainSplit::default())?;
    let (tr, va) = (strided(&tr, n_train), strided(&va, n_val));
    let mut lo = [f64::INFINITY; 5];
    let mut hi = [f64::NEG_INFINITY; 5];
    for (x, y) in &tr {
        for (k, v) in x.iter().chain(std::iter::once(y)).enumerate() {
            lo[k] = lo[k].min(*v);
            hi[k] = hi[k].max(*v);
        }
    }
    let norm = |k: usize, v: f64| (v - lo[k]) * (2.0 / (hi[k] - lo[k])) - 1.0;
    let to_samples = |rows: &[([f64; 4], f64)], path: String| -> anyhow::Result<Samples> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for (xi, yi) in rows {
            let xn: Vec<f64> = (0..4).map(|k| norm(k, xi[k])).collect();
            let yn = norm(4, *yi);
            writeln!(
                f,
                "{:.17e},{:.17e},{:.17e},{:.17e},{:.17e}",
                xn[0], xn[1], xn[2], xn[3], yn
            )?;
            x.extend(xn);
            y.push(yn);
        }
        f.flush()?;
        Samples::new(4, x, y).map_err(|e| anyhow::anyhow!("{e}"))
    };
    let ts = to_samples(&tr, format!("{prefix}_train.csv"))?;
    let vs = to_samples(&va, format!("{prefix}_val.csv"))?;
    let settings = LmSettings {
        max_epochs: epochs,
        max_fail: epochs.max(1),
        threads,
        ..LmSettings::default()
    };
    // The trainer's own start: the same generator and seed as `lm::train`.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(settings.seed);
    let init = Network::nguyen_widrow(4, settings.hidden, &mut rng);
    std::fs::write(
        format!("{prefix}_init.json"),
        serde_json::to_string(&init.params)?,
    )?;
    let init_val = lm::mse(&init, &vs);
    let r = lm::train(&ts, Some(&vs), &settings, |_| {}).map_err(|e| anyhow::anyhow!("{e}"))?;
    let hist: Vec<serde_json::Value> = r
        .history
        .iter()
        .map(|e| json!([e.epoch, e.elapsed.as_secs_f64(), e.val_mse, e.mse]))
        .collect();
    Ok(json!({
        "train_rows": ts.len(),
        "val_rows": vs.len(),
        "threads": threads,
        "init_val_mse": init_val,
        "epochs": r.epochs,
        "stop": r.stop.name(),
        "best_val_mse": r.val_mse,
        "time_s": r.time.as_secs_f64(),
        "history": hist,
    }))
}

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize| -> anyhow::Result<&str> {
        a.get(i).map(String::as_str).with_context(|| {
            format!("missing argument {i}; see the module doc of benches/peers/timer.rs")
        })
    };
    let num = |i: usize| -> anyhow::Result<usize> {
        arg(i)?
            .parse()
            .with_context(|| format!("argument {i} must be a whole number"))
    };
    let v = match arg(0)? {
        "qps" => qps(arg(1)?, a.get(2).map_or(Ok(3), |_| num(2))?)?,
        "nn" => nn(arg(1)?, arg(2)?, arg(3)?)?,
        "train" => train(arg(1)?, arg(2)?, num(3)?, num(4)?, num(5)? as u32, num(6)?)?,
        c => bail!("unknown subcommand `{c}` (qps, nn, train)"),
    };
    println!("{v}");
    Ok(())
}
