//! One Levenberg–Marquardt epoch of the 4-50-1 inverse network (`mre_fit::train::lm`) on the
//! default campaign's inverse rows (seed 1: 66,060 training, 7,540 validation rows, 301
//! parameters), from the seeded Nguyen–Widrow start: setup, one normal-equation accumulation,
//! the damped step(s) and the validation MSE. Two worker threads, as `mre-sim train`.
//! Against scipy: `make bench-peers`.
//!
//! `cargo bench -p mre-benches --bench training`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_fit::campaign::{generate, CampaignSettings, InverseSample};
use mre_fit::train::lm::{train, LmSettings, Samples};
use mre_model::IsolatorParams;

fn row(s: &InverseSample) -> [f64; 5] {
    [s.x_m, s.x_prev_m, s.v_mps, s.force_n, s.current_a]
}

/// Min–max scaling to [−1, 1] from the training rows, as the trainer's pipeline does.
fn samples(rows: &[InverseSample], lo: &[f64; 5], hi: &[f64; 5]) -> Samples {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for r in rows.iter().map(row) {
        for k in 0..4 {
            x.push((r[k] - lo[k]) * (2.0 / (hi[k] - lo[k])) - 1.0);
        }
        y.push((r[4] - lo[4]) * (2.0 / (hi[4] - lo[4])) - 1.0);
    }
    Samples::new(4, x, y).expect("finite rows")
}

fn benches(c: &mut Criterion) {
    let camp = generate(&CampaignSettings::default(), &IsolatorParams::default(), 1)
        .expect("default campaign");
    let (mut lo, mut hi) = ([f64::INFINITY; 5], [f64::NEG_INFINITY; 5]);
    for r in camp.train().iter().map(row) {
        for k in 0..5 {
            lo[k] = lo[k].min(r[k]);
            hi[k] = hi[k].max(r[k]);
        }
    }
    let tr = samples(camp.train(), &lo, &hi);
    let va = samples(camp.validation(), &lo, &hi);
    let settings = LmSettings {
        max_epochs: 1,
        ..LmSettings::default()
    };
    let mut g = c.benchmark_group("training");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(8));
    g.bench_function("lm epoch 4-50-1 66060 rows", |b| {
        b.iter(|| {
            black_box(
                train(&tr, Some(&va), &settings, |_| {})
                    .expect("train")
                    .val_mse,
            )
        })
    });
    g.finish();
}

criterion_group!(training, benches);
criterion_main!(training);
