//! The Clarabel settings variants weighed when the backend was tuned, and the fixed-size
//! solver's warm start, on the closed-loop QPs of 3 s of El Centro (`mpc` with the first-step
//! band, from the 200th control step on): each variant must reach the fixed-size solver's first
//! move to 1e-3·u_max (the criterion of `mpc_fixed_vs_clarabel`), and the warm-started
//! `solve_step` must reach the cold solve's first move to the same tolerance, within the
//! iteration cap. Their timings are benchmarks (`benches/benches/mpc.rs`), not tests.

mod mpc_support;

use clarabel::solver::DefaultSettings;
use mpc_support::*;
use mre_control::mpc::clarabel_backend::{stock_settings, tuned_settings};
use mre_control::mpc::{
    iteration_cap, BandMode, ClarabelQp, CondensedQp, FixedMpc, FixedOptions, FixedQp, MpcSettings,
    QpSolution, QpSolver, WarmStart,
};
use mre_model::{Isolator, ShearBuilding};

const N: usize = 20;
/// The move bound of the QPs (N), the scale of the tolerance.
const U_MAX: f64 = 500.0;

fn qps() -> Vec<CondensedQp<f64, N>> {
    let rec = elcentro();
    let mut law = FixedMpc::<f64, 3, 6, N>::fixed(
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
            out.push(l.last_qp().clone());
        }
    });
    out
}

fn fixed(h: &CondensedQp<f64, N>) -> FixedQp<f64, N> {
    FixedQp::new(
        &h.h,
        FixedOptions {
            max_iter: 200,
            tol: 1e-9,
        },
    )
    .unwrap()
}

/// The worst first-move difference from the fixed-size solver over the QPs (N).
fn worst_against_fixed(qps: &[CondensedQp<f64, N>], st: DefaultSettings<f64>) -> f64 {
    let mut f = fixed(&qps[0]);
    let mut c = ClarabelQp::<N>::new(&qps[0].h, U_MAX, st).unwrap();
    let (mut s, mut sf) = (QpSolution::default(), QpSolution::default());
    let mut worst = 0.0_f64;
    for q in qps {
        c.solve(q, &mut s);
        assert!(s.status.is_ok(), "Clarabel: {:?}", s.status);
        f.solve(q, WarmStart::Cold, &mut sf);
        assert!(sf.status.is_ok(), "fixed: {:?}", sf.status);
        worst = worst.max((s.u[0] - sf.u[0]).abs());
    }
    worst
}

#[test]
fn every_clarabel_variant_reaches_the_fixed_solution() {
    let q = qps();
    assert!(q.len() > 300, "{} QPs", q.len());
    let mut variants: Vec<(&str, DefaultSettings<f64>)> = vec![
        ("stock", stock_settings()),
        ("tuned", tuned_settings(1e-6, 50)),
    ];
    let mut t = tuned_settings(1e-6, 50);
    t.static_regularization_enable = false;
    variants.push(("tuned, no static regularisation", t.clone()));
    t.dynamic_regularization_enable = false;
    variants.push(("tuned, no regularisation", t));
    let mut t = tuned_settings(1e-6, 50);
    t.max_step_fraction = 0.999;
    variants.push(("tuned, step fraction 0.999", t));
    for (label, st) in variants {
        let worst = worst_against_fixed(&q, st);
        assert!(worst <= 1e-3 * U_MAX, "{label}: worst |Δu0| {worst:.3e} N");
    }
}

#[test]
fn the_warm_started_fixed_solver_reaches_the_cold_solution() {
    let q = qps();
    let mut warm = FixedQp::new(
        &q[0].h,
        FixedOptions {
            max_iter: iteration_cap(N),
            tol: 5e-7,
        },
    )
    .unwrap();
    let mut cold = fixed(&q[0]);
    let (mut sw, mut sc) = (QpSolution::default(), QpSolution::default());
    let mut active = 0;
    for qp in &q {
        warm.solve_step(qp, &mut sw);
        cold.solve(qp, WarmStart::Cold, &mut sc);
        assert!(sw.status.is_ok(), "{:?}", sw.status);
        assert!(
            sw.iterations < iteration_cap(N),
            "{} iterations",
            sw.iterations
        );
        let d = (sw.u[0] - sc.u[0]).abs();
        assert!(d <= 1e-3 * U_MAX, "|Δu0| {d:.3e} N");
        active += active_rows(qp, &sc.u, 1e-6);
    }
    // Constraints are active on some steps, or the warm start would prove little.
    assert!(active > 0);
}
