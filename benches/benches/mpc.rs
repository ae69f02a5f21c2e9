//! MPC benchmarks: one QP solve of each backend at N = 10, 20, 50 on QPs recorded from an
//! El Centro closed loop, and one whole controller step (MPC + analytic inverse, TwoStage).
//!
//! `cargo bench -p mre-benches --bench mpc` (1 s warm-up, 2 s measurement per benchmark).
//! The QPs are solved in the order the loop made them, so the fixed-size solver's warm start
//! (previous active set, shifted) works as in the loop. Criterion reports batch means; the
//! per-solve median and 90th percentile come from `crates/mre-control/tests/mpc_tune.rs`.
//! Before the criterion groups the bench prints, for the fixed-size solver at N = 20, the
//! per-solve median and p99 over all 10,743 QPs of a full El Centro `mpc-nn` run on the device
//! (each solve timed alone, in order, warm-started as in the loop); every figure it prints
//! counts the solves that failed (status not Solved).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mre_control::mpc::clarabel_backend::stock_settings;
use mre_control::mpc::{
    BandMode, ClarabelQp, CondensedQp, FixedMpc, FixedOptions, FixedQp, MpcSettings, QpSolution,
    QpSolver, QpStep,
};
use mre_control::nn::NnInverse;
use mre_control::{AnalyticInverse, Controller, Measurement, PrimaryLaw, TwoStage};
use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding, State};
use std::hint::black_box;

fn elcentro() -> Vec<f64> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2"
    );
    std::fs::read_to_string(path)
        .expect("El Centro record")
        .lines()
        .skip(4)
        .flat_map(|l| l.split_whitespace())
        .map(|v| v.parse::<f64>().expect("AT2 value") * mre_model::G)
        .collect()
}

fn ag_at(rec: &[f64], t: f64) -> f64 {
    let s = t / 0.01;
    let i = s.floor() as usize;
    if i + 1 >= rec.len() {
        return 0.0;
    }
    rec[i] + (rec[i + 1] - rec[i]) * (s - i as f64)
}

fn settings(n: usize) -> MpcSettings {
    MpcSettings {
        horizon: n,
        band: BandMode::First,
        ..Default::default()
    }
}

/// Measurements and QPs of 2.0–3.0 s of an El Centro closed loop (ideal actuator), N = `N`.
fn record<const N: usize>(rec: &[f64]) -> (Vec<Measurement<f64, 3>>, Vec<CondensedQp<f64, N>>) {
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).unwrap();
    let mut mpc =
        FixedMpc::<f64, 3, 6, N>::fixed(&settings(N), &plant.building, iso, plant.btu).unwrap();
    let mut s = State::<f64, 3>::rest();
    let (mut ms, mut qps) = (Vec::new(), Vec::new());
    let mut failed = 0;
    for k in 0..600 {
        let t = k as f64 * 5e-3;
        let m = Measurement {
            t,
            state: s,
            ag: ag_at(rec, t),
        };
        let (u, d) = mpc.desired_force(&m);
        if k >= 400 {
            ms.push(m);
            if d.status.is_ok() {
                qps.push(mpc.last_qp());
            } else {
                failed += 1;
            }
        }
        for i in 0..5 {
            let t0 = t + i as f64 * 1e-3;
            let ag = [t0, t0 + 5e-4, t0 + 1e-3].map(|tt| ag_at(rec, tt));
            s = plant.rk4_step(&s, 1e-3, ag, Actuation::Force(u));
        }
    }
    println!(
        "mpc: N = {N}, 2-3 s recorded: {} QPs, {failed} failed MPC steps left out",
        qps.len()
    );
    (ms, qps)
}

/// The step data of every QP of a full El Centro `mpc-nn` run on the device (fixed backend,
/// N = 20, the network's current driving the MRE isolator), and the failed steps of that run.
fn device_steps(rec: &[f64]) -> (Vec<QpStep<f64, 20>>, u32) {
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).unwrap();
    let mpc =
        FixedMpc::<f64, 3, 6, 20>::fixed(&settings(20), &plant.building, iso, plant.btu).unwrap();
    let nn = NnInverse::<f64>::default_network_with(iso);
    let mut ctl = TwoStage::new("mpc-nn", mpc, nn, plant.btu);
    let mut s = State::<f64, 3>::rest();
    let (mut steps, mut failed) = (Vec::new(), 0);
    let periods = ((rec.len() - 1) * 2) + 1;
    for k in 0..periods {
        let t = k as f64 * 5e-3;
        let cmd = ctl.step(&Measurement {
            t,
            state: s,
            ag: ag_at(rec, t),
        });
        failed += u32::from(!cmd.diag.status.is_ok());
        steps.push(*ctl.primary.last_step());
        for i in 0..5 {
            let t0 = t + i as f64 * 1e-3;
            let ag = [t0, t0 + 5e-4, t0 + 1e-3].map(|tt| ag_at(rec, tt));
            s = plant.rk4_step(&s, 1e-3, ag, Actuation::Current(cmd.current));
        }
    }
    (steps, failed)
}

/// Per-solve median and p99 of the fixed-size solver over the device run's QPs, in order
/// (three passes, each solve timed alone), with the failed solves counted.
fn per_solve_fixed(rec: &[f64]) {
    let (steps, loop_failed) = device_steps(rec);
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).unwrap();
    let mpc =
        FixedMpc::<f64, 3, 6, 20>::fixed(&settings(20), &plant.building, iso, plant.btu).unwrap();
    let opts = FixedOptions::<f64>::from_settings(&settings(20));
    let mut solver = FixedQp::new(&mpc.prediction().h, opts).unwrap();
    let mut sol = QpSolution::default();
    let (mut t_ns, mut failed) = (Vec::with_capacity(3 * steps.len()), 0u32);
    for _ in 0..3 {
        solver.forget();
        for st in &steps {
            let t0 = std::time::Instant::now();
            solver.solve_step_data(black_box(st), &mut sol);
            t_ns.push(t0.elapsed().as_secs_f64() * 1e9);
            failed += u32::from(!sol.status.is_ok());
        }
    }
    t_ns.sort_by(f64::total_cmp);
    println!(
        "mpc: fixed N=20 per solve over {} QPs of the El Centro mpc-nn run (x3): median {:.0} ns,          p99 {:.0} ns, max {:.0} ns; failed solves {failed} (the loop itself: {loop_failed})",
        steps.len(),
        t_ns[t_ns.len() / 2],
        t_ns[t_ns.len() * 99 / 100],
        t_ns[t_ns.len() - 1]
    );
}

fn bench_solves<const N: usize>(c: &mut Criterion, rec: &[f64]) {
    let (_, qps) = record::<N>(rec);
    let s = settings(N);
    let mut g = c.benchmark_group("mpc_solve");
    g.warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    let mut sol = QpSolution::default();
    let mut fixed = FixedQp::new(
        &qps[0].h,
        FixedOptions {
            max_iter: s.max_iter,
            tol: s.feas_tol * s.u_max,
        },
    )
    .unwrap();
    let (mut i, mut failed) = (0, 0u64);
    g.bench_function(BenchmarkId::new("fixed", N), |b| {
        b.iter(|| {
            fixed.solve_step(black_box(&qps[i % qps.len()]), &mut sol);
            i += 1;
            failed += u64::from(!sol.status.is_ok());
            black_box(sol.u[0])
        })
    });
    println!("mpc: fixed N={N}: {failed} failed solves in {i}");
    let mut clar = ClarabelQp::<N>::from_settings(&qps[0].h, &s).unwrap();
    let (mut i, mut failed) = (0, 0u64);
    g.bench_function(BenchmarkId::new("clarabel", N), |b| {
        b.iter(|| {
            clar.solve_step(black_box(&qps[i % qps.len()]), &mut sol);
            i += 1;
            failed += u64::from(!sol.status.is_ok());
            black_box(sol.u[0])
        })
    });
    println!("mpc: clarabel N={N}: {failed} failed solves in {i}");
    if N == 20 {
        let mut stock = ClarabelQp::<N>::new(&qps[0].h, s.u_max, stock_settings()).unwrap();
        let mut i = 0;
        g.bench_function(BenchmarkId::new("clarabel-stock", N), |b| {
            b.iter(|| {
                stock.solve_step(black_box(&qps[i % qps.len()]), &mut sol);
                i += 1;
                black_box(sol.u[0])
            })
        });
    }
    g.finish();
}

fn bench_step(c: &mut Criterion, rec: &[f64]) {
    let (ms, _) = record::<20>(rec);
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).unwrap();
    let s = settings(20);
    let mpc = FixedMpc::<f64, 3, 6, 20>::fixed(&s, &plant.building, iso, plant.btu).unwrap();
    let mut ctl = TwoStage::new("mpc-analytic", mpc, AnalyticInverse::new(iso), plant.btu);
    let mut i = 0;
    let mut g = c.benchmark_group("controller_step");
    g.warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    g.bench_function("mpc-analytic fixed N=20", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut ctl, black_box(&ms[i % ms.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    let mpc =
        mre_control::mpc::ClarabelMpc::<3, 6, 20>::clarabel(&s, &plant.building, iso, plant.btu)
            .unwrap();
    let mut ctl = TwoStage::new("mpc-analytic", mpc, AnalyticInverse::new(iso), plant.btu);
    let mut i = 0;
    g.bench_function("mpc-analytic clarabel N=20", |b| {
        b.iter(|| {
            let cmd = Controller::<f64, 3>::step(&mut ctl, black_box(&ms[i % ms.len()]));
            i += 1;
            black_box(cmd.current)
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let rec = elcentro();
    per_solve_fixed(&rec);
    bench_solves::<10>(c, &rec);
    bench_solves::<20>(c, &rec);
    bench_solves::<50>(c, &rec);
    bench_step(c, &rec);
}

criterion_group!(mpc, benches);
criterion_main!(mpc);
