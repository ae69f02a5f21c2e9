//! The whole controller step of the article's controller, measure → MPC → NN inverse → clamp
//! (`TwoStage<Mpc, NnInverse>`), on the measurements of an El Centro `mpc-nn` run, for the
//! fixed-size backend (f64 and f32: the firmware's case) and Clarabel, N = 20.
//!
//! Before timing, the bench counts heap allocations over 1000 steps of the fixed-size
//! controller with a counting global allocator and prints them (the test that asserts zero is
//! `crates/mre-control/tests/alloc_mpc.rs`).
//!
//! `cargo bench -p mre-benches --bench control_step`.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mre_control::mpc::{ClarabelMpc, FixedMpc};
use mre_control::{Controller, Measurement, NnInverse, TwoStage};
use mre_model::{IsolatedPlant, Isolator, ShearBuilding};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn benches(c: &mut Criterion) {
    let ms = common::measurements(2.0, 4.0);
    let ms32: Vec<Measurement<f32, 3>> = ms.iter().map(common::to_f32).collect();
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).expect("plant");
    let s = common::settings(20);
    let nn = NnInverse::<f64>::default_network_with(iso);

    let mpc = FixedMpc::<f64, 3, 6, 20>::fixed(&s, &plant.building, iso, plant.btu).expect("MPC");
    let mut fixed = TwoStage::new("mpc-nn", mpc, nn, plant.btu);
    let before = ALLOCS.load(Ordering::Relaxed);
    for m in ms.iter().cycle().take(1000) {
        black_box(Controller::<f64, 3>::step(&mut fixed, black_box(m)));
    }
    let allocs = ALLOCS.load(Ordering::Relaxed) - before;
    println!("control_step: heap allocations in 1000 mpc-nn fixed N=20 steps: {allocs}");
    common::per_step_times("control_step: mpc-nn fixed N=20 f64", &ms, 4, |m| {
        Controller::<f64, 3>::step(&mut fixed, m)
            .diag
            .status
            .is_ok()
    });

    let mut g = c.benchmark_group("control_step");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let (mut i, mut failed) = (0, 0u64);
    g.bench_function("mpc-nn fixed N=20 f64", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut fixed, black_box(&ms[i % ms.len()]));
            i += 1;
            failed += u64::from(!cmd.diag.status.is_ok());
            black_box(cmd.current)
        })
    });
    println!("control_step: mpc-nn fixed N=20 f64: {failed} failed solves in {i} steps");

    let iso32 = Isolator::<f32>::default();
    let plant32 = IsolatedPlant::new(ShearBuilding::<f32, 3>::cabinet(), iso32).expect("plant");
    let mpc32 = FixedMpc::<f32, 3, 6, 20>::fixed(&s, &plant32.building, iso32, plant32.btu)
        .expect("MPC f32");
    let mut fixed32 = TwoStage::new(
        "mpc-nn",
        mpc32,
        NnInverse::<f32>::default_network_with(iso32),
        plant32.btu,
    );
    let (mut i, mut failed) = (0, 0u64);
    g.bench_function("mpc-nn fixed N=20 f32", |b| {
        b.iter(|| {
            let cmd = Controller::<f32, 3>::step(&mut fixed32, black_box(&ms32[i % ms32.len()]));
            i += 1;
            failed += u64::from(!cmd.diag.status.is_ok());
            black_box(cmd.current)
        })
    });
    println!("control_step: mpc-nn fixed N=20 f32: {failed} failed solves in {i} steps");

    let mpc = ClarabelMpc::<3, 6, 20>::clarabel(&s, &plant.building, iso, plant.btu).expect("MPC");
    let mut clar = TwoStage::new("mpc-nn", mpc, nn, plant.btu);
    let (mut i, mut failed) = (0, 0u64);
    g.bench_function("mpc-nn clarabel N=20 f64", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut clar, black_box(&ms[i % ms.len()]));
            i += 1;
            failed += u64::from(!cmd.diag.status.is_ok());
            black_box(cmd.current)
        })
    });
    println!("control_step: mpc-nn clarabel N=20 f64: {failed} failed solves in {i} steps");
    g.finish();
}

criterion_group!(control_step, benches);
criterion_main!(control_step);
