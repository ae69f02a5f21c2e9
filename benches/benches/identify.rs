//! Identification of the isolator's eight parameters (`mre_fit::identify::identify`) on the
//! default synthetic campaign (seed 1, 94 bench tests): the article's hybrid GA +
//! Levenberg–Marquardt (`--method hga`, GA population 80 × 300 generations, seed 1; the
//! BENCHMARKS.md figure), and the default bounded linear least squares.
//!
//! `cargo bench -p mre-benches --bench identify`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_fit::campaign::{generate, CampaignSettings};
use mre_fit::identify::{identify, IdentifyMethod, IdentifySettings};
use mre_model::IsolatorParams;

fn benches(c: &mut Criterion) {
    let camp = generate(&CampaignSettings::default(), &IsolatorParams::default(), 1)
        .expect("default campaign");
    let hga = IdentifySettings {
        method: IdentifyMethod::Hga,
        ..IdentifySettings::default()
    };
    let linear = IdentifySettings::default();
    let mut g = c.benchmark_group("identify");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(10));
    for (name, s) in [
        ("default campaign ga+lm", &hga),
        ("default campaign linear", &linear),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    identify(&camp.tests, s, 1)
                        .expect("identify")
                        .result
                        .report
                        .j,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(identification, benches);
criterion_main!(identification);
