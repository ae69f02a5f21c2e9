//! Plant-model benchmarks: the isolator force (DESIGN §2) in f64 and f32 over the states of an
//! El Centro run, its semi-active band, and one RK4 step of the isolated cabinet.
//!
//! `cargo bench -p mre-benches --bench model`.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding};
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let ms = common::measurements(2.0, 4.0);
    let xv: Vec<(f64, f64)> = ms.iter().map(|m| (m.state.x[0], m.state.v[0])).collect();
    let xv32: Vec<(f32, f32)> = xv.iter().map(|&(x, v)| (x as f32, v as f32)).collect();
    let iso = Isolator::<f64>::default();
    let iso32 = Isolator::<f32>::default();
    let mut g = c.benchmark_group("model");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut i = 0;
    g.bench_function("isolator force f64", |b| {
        b.iter(|| {
            let (x, v) = xv[i % xv.len()];
            i += 1;
            black_box(iso.force(black_box(x), black_box(v), black_box(1.0)))
        })
    });
    let mut i = 0;
    g.bench_function("isolator force f32", |b| {
        b.iter(|| {
            let (x, v) = xv32[i % xv32.len()];
            i += 1;
            black_box(iso32.force(black_box(x), black_box(v), black_box(1.0)))
        })
    });
    let mut i = 0;
    g.bench_function("isolator band f64", |b| {
        b.iter(|| {
            let (x, v) = xv[i % xv.len()];
            i += 1;
            black_box(iso.band(black_box(x), black_box(v)))
        })
    });
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).expect("plant");
    let mut i = 0;
    g.bench_function("rk4 step isolated cabinet", |b| {
        b.iter(|| {
            let m = &ms[i % ms.len()];
            i += 1;
            black_box(plant.rk4_step(
                black_box(&m.state),
                1e-3,
                [m.ag; 3],
                Actuation::Current(1.0),
            ))
        })
    });
    g.finish();
}

criterion_group!(model, benches);
criterion_main!(model);
