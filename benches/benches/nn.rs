//! Neural-network inverse benchmarks: the shipped 4-50-1 network (`data/nn_inverse.json`,
//! compiled in) in f64 and f32, one prediction and the whole guarded inverse, on inputs of an
//! El Centro run. Per-sample cost against numpy: `make bench-peers`.
//!
//! `cargo bench -p mre-benches --bench nn`.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_control::nn::NnInverse;
use mre_control::InverseModel;
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let ms = common::measurements(2.0, 4.0);
    // Inputs (x, x_prev, v, F): the force is a mid-band request at that state.
    let iso = mre_model::Isolator::<f64>::default();
    let xs: Vec<[f64; 4]> = ms
        .windows(2)
        .map(|w| {
            let (x, v) = (w[1].state.x[0], w[1].state.v[0]);
            let (lo, hi) = iso.band(x, v);
            [x, w[0].state.x[0], v, 0.5 * (lo + hi)]
        })
        .collect();
    let xs32: Vec<[f32; 4]> = xs.iter().map(|x| x.map(|v| v as f32)).collect();
    let nn64 = NnInverse::<f64>::default_network();
    let nn32 = NnInverse::<f32>::default_network();
    let mut g = c.benchmark_group("nn");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut i = 0;
    g.bench_function("mlp predict f64", |b| {
        b.iter(|| {
            let x = &xs[i % xs.len()];
            i += 1;
            black_box(nn64.network().predict(black_box(x)))
        })
    });
    let mut i = 0;
    g.bench_function("mlp predict f32", |b| {
        b.iter(|| {
            let x = &xs32[i % xs32.len()];
            i += 1;
            black_box(nn32.network().predict(black_box(x)))
        })
    });
    let mut nn = nn64;
    let mut i = 0;
    g.bench_function("nn inverse current f64 (guards + clamp)", |b| {
        b.iter(|| {
            let x = &xs[i % xs.len()];
            i += 1;
            black_box(nn.current(x[0], x[2], black_box(x[3])))
        })
    });
    let mut out = vec![0.0; xs.len()];
    g.bench_function(format!("mlp predict f64 batch of {}", xs.len()), |b| {
        b.iter(|| {
            for (o, x) in out.iter_mut().zip(&xs) {
                *o = nn64.network().predict(black_box(x));
            }
            black_box(&out);
        })
    });
    let mut out32 = vec![0.0f32; xs32.len()];
    g.bench_function(
        format!("mlp predict_batch f64, {} samples", xs.len()),
        |b| {
            b.iter(|| {
                nn64.network().predict_batch(black_box(&xs), &mut out);
                black_box(&out);
            })
        },
    );
    g.bench_function(
        format!("mlp predict_batch f32, {} samples", xs32.len()),
        |b| {
            b.iter(|| {
                nn32.network().predict_batch(black_box(&xs32), &mut out32);
                black_box(&out32);
            })
        },
    );
    g.finish();
    // Per sample, best of 20 passes over the inputs (criterion's figures above are per pass).
    for (name, pass) in [
        (
            "f64",
            &mut (|| nn64.network().predict_batch(black_box(&xs), &mut out)) as &mut dyn FnMut(),
        ),
        (
            "f32",
            &mut (|| nn32.network().predict_batch(black_box(&xs32), &mut out32)),
        ),
    ] {
        let best = (0..20)
            .map(|_| {
                let t0 = std::time::Instant::now();
                pass();
                t0.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "nn: predict_batch {name}: {:.1} ns per sample ({} samples)",
            best * 1e9 / xs.len() as f64,
            xs.len()
        );
    }
}

criterion_group!(nn, benches);
criterion_main!(nn);
