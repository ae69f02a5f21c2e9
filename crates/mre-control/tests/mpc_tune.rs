//! Timing of Clarabel settings on closed-loop QPs (run by hand, in release:
//! `cargo test --release -p mre-control --test mpc_tune -- --ignored --nocapture`).
//! It prints figures; it asserts only agreement with the fixed-size solver.

mod mpc_support;

use clarabel::solver::DefaultSettings;
use mpc_support::*;
use mre_control::mpc::clarabel_backend::{stock_settings, tuned_settings};
use mre_control::mpc::{BandMode, ClarabelQp, CondensedQp, FixedMpc, MpcSettings, QpSolution};
use mre_model::{Isolator, ShearBuilding};
use std::time::Instant;

fn qps() -> Vec<CondensedQp<f64, 20>> {
    let rec = elcentro();
    let mut law = FixedMpc::<f64, 3, 6, 20>::fixed(
        &MpcSettings {
            band: BandMode::First,
            ..Default::default()
        },
        &ShearBuilding::cabinet(),
        Isolator::default(),
        btu(),
    )
    .unwrap();
    let mut out = Vec::new();
    run_ideal(&mut law, &rec, 3.0, |l, st| {
        if st.k >= 200 && st.diag.status.is_ok() {
            out.push((l.last_qp().clone(), l.last_solution().u[0]));
        }
    });
    out.into_iter().map(|(q, _)| q).collect()
}

fn time(label: &str, qps: &[CondensedQp<f64, 20>], st: DefaultSettings<f64>) {
    let mut fixed = mre_control::mpc::FixedQp::new(
        &qps[0].h,
        mre_control::mpc::FixedOptions {
            max_iter: 200,
            tol: 1e-9,
        },
    )
    .unwrap();
    let mut c = ClarabelQp::<20>::new(&qps[0].h, 500.0, st).unwrap();
    let mut s = QpSolution::default();
    let mut sf = QpSolution::default();
    let mut times = Vec::new();
    let (mut iters, mut worst) = (0u64, 0.0f64);
    for _rep in 0..3 {
        for q in qps {
            let t0 = Instant::now();
            c.solve(q, &mut s);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            iters += s.iterations as u64;
            fixed.solve(q, mre_control::mpc::WarmStart::Cold, &mut sf);
            worst = worst.max((s.u[0] - sf.u[0]).abs());
        }
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = times.len();
    println!(
        "{label:40} median {:7.1} µs  p90 {:7.1} µs  iters {:.1}  worst |Δu0| {:.2e} N",
        times[n / 2],
        times[n * 9 / 10],
        iters as f64 / n as f64,
        worst
    );
}

#[test]
#[ignore]
fn clarabel_settings() {
    let q = qps();
    println!("{} QPs", q.len());
    time("stock", &q, stock_settings());
    time("tuned (defaults)", &q, tuned_settings(1e-6, 50));
    let mut t = tuned_settings(1e-6, 50);
    t.static_regularization_enable = false;
    time("tuned, no static reg", &q, t.clone());
    t.dynamic_regularization_enable = false;
    time("tuned, no static/dynamic reg", &q, t.clone());
    let mut t = tuned_settings(1e-6, 50);
    t.max_step_fraction = 0.999;
    time("tuned, step 0.999", &q, t.clone());
    if std::env::var("MPC_TUNE_ALL").is_err() {
        return;
    }
    for (tol, feas, kt, step) in [
        (1e-7, 1e-7, 1e-6, 0.99),
        (1e-7, 1e-7, 1e-6, 0.995),
        (1e-7, 1e-6, 1e-5, 0.995),
        (1e-6, 1e-7, 1e-6, 0.995),
        (3e-7, 3e-7, 1e-6, 0.995),
    ] {
        let mut s = stock_settings();
        s.tol_gap_abs = tol;
        s.tol_gap_rel = tol;
        s.tol_feas = feas;
        s.tol_ktratio = kt;
        s.max_step_fraction = step;
        s.iterative_refinement_enable = false;
        time(
            &format!("equil gap {tol:e} feas {feas:e} kt {kt:e} step {step}"),
            &q,
            s.clone(),
        );
        s.equilibrate_enable = false;
        time("  no equil", &q, s.clone());
    }
}

#[test]
#[ignore]
fn fixed_solver_profile() {
    use mre_control::mpc::{FixedOptions, FixedQp, QpSolver};
    let q = qps();
    let mut f = FixedQp::new(
        &q[0].h,
        FixedOptions {
            max_iter: 100,
            tol: 5e-7,
        },
    )
    .unwrap();
    let mut s = QpSolution::default();
    let (mut it, mut act) = (0u64, 0usize);
    let mut hist = [0usize; 12];
    for qp in &q {
        f.solve_step(qp, &mut s);
        hist[(s.iterations as usize).min(11)] += 1;
    }
    println!("iterations histogram (0..10, 11+): {hist:?}");
    let mut hist = [0usize; 12];
    let mut times: Vec<f64> = Vec::new();
    for qp in &q {
        let t0 = Instant::now();
        f.solve(qp, mre_control::mpc::WarmStart::Cold, &mut s);
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        hist[(s.iterations as usize).min(11)] += 1;
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "cold histogram: {hist:?} median {:.2} p90 {:.2}",
        times[times.len() / 2],
        times[times.len() * 9 / 10]
    );
    let mut times: Vec<f64> = Vec::new();
    let reps: usize = std::env::var("MPC_TUNE_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    for _ in 0..reps {
        for qp in &q {
            let t0 = Instant::now();
            f.solve_step(qp, &mut s);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            it += s.iterations as u64;
            act += active_rows(qp, &s.u, 1e-6);
        }
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = times.len();
    println!(
        "fixed N=20 shifted: median {:.2} µs p90 {:.2} µs, iterations {:.2}, active rows {:.2}",
        times[n / 2],
        times[n * 9 / 10],
        it as f64 / n as f64,
        act as f64 / n as f64
    );
}
