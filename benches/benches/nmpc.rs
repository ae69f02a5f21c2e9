//! The nonlinear MPC's control step (one real-time iteration: RK4 prediction with forward
//! sensitivities, Gauss–Newton QP, fixed-size solve), f64 and f32, N = 20, on the measurements
//! of El Centro ×1.0 from 2 to 4 s (the strong motion). Prints the per-step median and p99,
//! each step timed alone.
//!
//! `cargo bench -p mre-benches --bench nmpc`.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{IsolatedPlant, Isolator, ShearBuilding};

fn to_f32(m: &Measurement<f64, 3>) -> Measurement<f32, 3> {
    let mut s = mre_model::State::<f32, 3>::rest();
    for i in 0..3 {
        s.x[i] = m.state.x[i] as f32;
        s.v[i] = m.state.v[i] as f32;
    }
    Measurement {
        t: m.t as f32,
        state: s,
        ag: m.ag as f32,
    }
}

fn benches(c: &mut Criterion) {
    let ms = common::measurements(2.0, 4.0);
    let ms32: Vec<Measurement<f32, 3>> = ms.iter().map(to_f32).collect();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).expect("plant");
    let mut ctl = Nmpc::<f64, 3, 20>::new(&NmpcSettings::default(), plant).expect("nmpc");
    let mut t_ns: Vec<f64> = ms
        .iter()
        .cycle()
        .take(4 * ms.len())
        .map(|m| {
            let t0 = std::time::Instant::now();
            black_box(Controller::<f64, 3>::step(&mut ctl, black_box(m)));
            t0.elapsed().as_secs_f64() * 1e9
        })
        .collect();
    t_ns.sort_by(f64::total_cmp);
    println!(
        "nmpc: N=20 f64 per step over {} steps: median {:.0} ns, p99 {:.0} ns",
        t_ns.len(),
        t_ns[t_ns.len() / 2],
        t_ns[t_ns.len() * 99 / 100]
    );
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
    g.finish();
}

criterion_group!(nmpc_benches, benches);
criterion_main!(nmpc_benches);
