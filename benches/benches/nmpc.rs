//! The nonlinear MPC's control step (one real-time iteration: RK4 prediction with forward
//! sensitivities, Gauss–Newton QP, fixed-size solve), f64 and f32, N = 20, on the measurements
//! of El Centro ×1.0 from 2 to 4 s (the strong motion); and f64 at N = 10 with non-uniform move
//! blocking over 100 ms (`horizon = 10`, `block_span = 20`, `block_ones = 2`, the alternative
//! README "nmpc" scores); and the documented fast variant (`nmpc::fast`: the same blocking with
//! two RK4 substeps per period). Prints the per-step median and p99, each step timed alone.
//!
//! `cargo bench -p mre-benches --bench nmpc`.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_control::nmpc::fast::fast_settings;
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{IsolatedPlant, Isolator, ShearBuilding};

fn benches(c: &mut Criterion) {
    let ms = common::measurements(2.0, 4.0);
    let ms32: Vec<Measurement<f32, 3>> = ms.iter().map(common::to_f32).collect();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).expect("plant");
    let mut ctl = Nmpc::<f64, 3, 20>::new(&NmpcSettings::default(), plant).expect("nmpc");
    common::per_step_times("nmpc: N=20 f64", &ms, 4, |m| {
        Controller::<f64, 3>::step(&mut ctl, m).diag.status.is_ok()
    });
    let mut g = c.benchmark_group("nmpc");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let mut i = 0;
    g.bench_function("nmpc N=20 f64", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut ctl, black_box(&ms[i % ms.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    let plant32 = IsolatedPlant::new(
        ShearBuilding::<f32, 3>::cabinet(),
        Isolator::<f32>::default(),
    )
    .expect("plant");
    let mut c32 = Nmpc::<f32, 3, 20>::new(&NmpcSettings::default(), plant32).expect("nmpc f32");
    let mut i = 0;
    g.bench_function("nmpc N=20 f32", |b| {
        b.iter(|| {
            let cmd = Controller::<f32, 3>::step(&mut c32, black_box(&ms32[i % ms32.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    let blocked = NmpcSettings {
        horizon: 10,
        block_span: 20,
        block_ones: 2,
        ..NmpcSettings::default()
    };
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).expect("plant");
    let mut c10 = Nmpc::<f64, 3, 10>::new(&blocked, plant).expect("nmpc N=10");
    common::per_step_times("nmpc: N=10 blocked f64", &ms, 4, |m| {
        Controller::<f64, 3>::step(&mut c10, m).diag.status.is_ok()
    });
    let mut i = 0;
    g.bench_function("nmpc N=10 blocked f64", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut c10, black_box(&ms[i % ms.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).expect("plant");
    let mut fast = Nmpc::<f64, 3, 10>::new(&fast_settings(), plant).expect("nmpc fast");
    common::per_step_times("nmpc: fast variant f64", &ms, 4, |m| {
        Controller::<f64, 3>::step(&mut fast, m).diag.status.is_ok()
    });
    let mut i = 0;
    g.bench_function("nmpc fast f64", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut fast, black_box(&ms[i % ms.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    g.finish();
}

criterion_group!(nmpc_benches, benches);
criterion_main!(nmpc_benches);
