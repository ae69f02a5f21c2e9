//! Full El Centro closed-loop runs (53.7 s of record, 1 ms RK4 plant, 5 ms control): passive
//! (0 A) and `mpc-nn` with either MPC backend, through `Scenario::run` as the CLI does it
//! (trace recording included).
//!
//! `cargo bench -p mre-benches --bench closed_loop`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_control::mpc::MpcBackend;
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;

fn scenario(backend: MpcBackend) -> Scenario {
    let mut cfg = Config::default();
    cfg.controllers.mpc.backend = backend;
    Scenario::new(cfg).expect("default El Centro scenario")
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop_elcentro");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(3));
    let sc = scenario(MpcBackend::Fixed);
    g.bench_function("passive", |b| {
        b.iter(|| black_box(sc.run("passive").expect("run").1.trace.len()))
    });
    g.bench_function("mpc-nn fixed", |b| {
        b.iter(|| black_box(sc.run("mpc-nn").expect("run").1.trace.len()))
    });
    let sc = scenario(MpcBackend::Clarabel);
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("mpc-nn clarabel", |b| {
        b.iter(|| black_box(sc.run("mpc-nn").expect("run").1.trace.len()))
    });
    g.finish();
}

criterion_group!(closed_loop, benches);
criterion_main!(closed_loop);
