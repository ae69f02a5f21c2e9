//! Both backends' solutions satisfy the KKT conditions, checked by the independent
//! `mpc::kkt` module, on random feasible QPs and on QPs taken from a closed loop.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::clarabel_backend::tuned_settings;
use mre_control::mpc::{
    ClarabelQp, CondensedQp, FixedMpc, FixedOptions, FixedQp, MpcSettings, QpSolution, WarmStart,
};
use mre_control::SolveStatus;

fn check_pair<const N: usize>(qp: &CondensedQp<f64, N>, u_scale: f64, label: &str) {
    let mut fixed = FixedQp::new(
        &qp.h,
        FixedOptions {
            max_iter: 500,
            tol: 1e-10 * u_scale,
        },
    )
    .unwrap();
    let mut clar = ClarabelQp::new(&qp.h, u_scale, tuned_settings(1e-8, 100)).unwrap();
    let mut sf = QpSolution::default();
    let mut sc = QpSolution::default();
    fixed.solve(qp, WarmStart::Cold, &mut sf);
    clar.solve(qp, &mut sc);
    assert_eq!(sf.status, SolveStatus::Solved, "{label}: fixed {sf:?}");
    assert!(sc.status.is_ok(), "{label}: clarabel {:?}", sc.status);
    let kf = kkt_of(qp, &sf);
    let kc = kkt_of(qp, &sc);
    // Objective scale of the problem Clarabel sees (its tolerances are relative to it).
    let hmax = (0..N).map(|i| qp.h[(i, i)]).fold(0.0, f64::max);
    let obj = u_scale * u_scale * hmax;
    assert!(
        kf.holds(1e-9, 1e-15, 1e-9 * u_scale, 1e-10 * obj),
        "{label}: fixed KKT {kf:?}"
    );
    assert!(
        kc.holds(1e-5, 1e-15, 1e-6 * u_scale, 1e-7 * obj),
        "{label}: clarabel KKT {kc:?}"
    );
    for i in 0..N {
        assert!(
            (sf.u[i] - sc.u[i]).abs() <= 1e-4 * u_scale,
            "{label}: u[{i}] fixed {} clarabel {}",
            sf.u[i],
            sc.u[i]
        );
    }
    // A warm start from the solved active set gives the same answer in no more changes.
    let mut again = QpSolution::default();
    fixed.solve(qp, WarmStart::Same, &mut again);
    assert_eq!(again.status, SolveStatus::Solved);
    assert!(
        again.iterations <= 1,
        "{label}: warm restart {}",
        again.iterations
    );
    for i in 0..N {
        assert!((again.u[i] - sf.u[i]).abs() <= 1e-9 * u_scale);
    }
}

#[test]
fn random_feasible_qps_satisfy_kkt_for_both_backends() {
    let mut r = rng(7);
    let mut active_total = 0;
    for case in 0..60 {
        let qp = random_qp::<12>(&mut r);
        check_pair(&qp, 1.0, &format!("random N=12 case {case}"));
        let mut s = QpSolution::default();
        FixedQp::new(
            &qp.h,
            FixedOptions {
                max_iter: 500,
                tol: 1e-10,
            },
        )
        .unwrap()
        .solve(&qp, WarmStart::Cold, &mut s);
        active_total += active_rows(&qp, &s.u, 1e-9);
    }
    // The instances exercise the constraints, not only the unconstrained minimiser.
    assert!(
        active_total > 60,
        "only {active_total} active rows in 60 cases"
    );
    for case in 0..20 {
        let qp = random_qp::<20>(&mut r);
        check_pair(&qp, 1.0, &format!("random N=20 case {case}"));
    }
}

#[test]
fn f32_fixed_solver_agrees_with_f64() {
    let mut r = rng(11);
    for case in 0..30 {
        let qp = random_qp::<10>(&mut r);
        let h32 = qp.h.map(|v| v as f32);
        let mut q32 = CondensedQp::<f32, 10>::new(h32, 1.0, 1.0);
        q32.g = qp.g.map(|v| v as f32);
        q32.lo = qp.lo.map(|v| v as f32);
        q32.hi = qp.hi.map(|v| v as f32);
        q32.rate_lo = qp.rate_lo.map(|v| v as f32);
        q32.rate_hi = qp.rate_hi.map(|v| v as f32);
        let mut s32 = QpSolution::default();
        FixedQp::new(
            &h32,
            FixedOptions {
                max_iter: 500,
                tol: 1e-5,
            },
        )
        .unwrap()
        .solve(&q32, WarmStart::Cold, &mut s32);
        let mut s64 = QpSolution::default();
        FixedQp::new(
            &qp.h,
            FixedOptions {
                max_iter: 500,
                tol: 1e-10,
            },
        )
        .unwrap()
        .solve(&qp, WarmStart::Cold, &mut s64);
        assert_eq!(s32.status, SolveStatus::Solved, "case {case}");
        for i in 0..10 {
            assert!(
                (s32.u[i] as f64 - s64.u[i]).abs() < 1e-3,
                "case {case} u[{i}] {} vs {}",
                s32.u[i],
                s64.u[i]
            );
        }
    }
}

#[test]
fn infeasible_rate_chain_is_reported() {
    // Each box row is non-empty, but the rate rows cannot join them: u0 ∈ [0,0], u1 ∈ [5,5],
    // |u1 − u0| ≤ 1.
    let h = nalgebra::SMatrix::<f64, 2, 2>::identity();
    let mut qp = CondensedQp::new(h, 10.0, 1.0);
    qp.lo = [0.0, 5.0];
    qp.hi = [0.0, 5.0];
    let mut s = QpSolution::default();
    FixedQp::new(
        &h,
        FixedOptions {
            max_iter: 50,
            tol: 1e-9,
        },
    )
    .unwrap()
    .solve(&qp, WarmStart::Cold, &mut s);
    assert_eq!(s.status, SolveStatus::Infeasible);
    let mut c = ClarabelQp::new(&h, 10.0, tuned_settings(1e-8, 100)).unwrap();
    c.solve(&qp, &mut s);
    assert_eq!(s.status, SolveStatus::Infeasible);
}

#[test]
fn closed_loop_qps_satisfy_kkt_for_both_backends() {
    let rec = elcentro();
    // The active case (no band) keeps every step solvable, so every sampled QP is checked.
    let settings = MpcSettings {
        band: mre_control::mpc::BandMode::None,
        ..Default::default()
    };
    let mut mpc = FixedMpc::<f64, 3, 6, 20>::fixed(
        &settings,
        &mre_model::ShearBuilding::cabinet(),
        mre_model::Isolator::default(),
        btu(),
    )
    .unwrap();
    let mut checked = 0;
    run_ideal(&mut mpc, &rec, 8.0, |law, st| {
        if st.k % 40 == 0 && st.diag.status.is_ok() {
            check_pair(
                &law.last_qp(),
                settings.u_max,
                &format!("closed loop step {}", st.k),
            );
            checked += 1;
        }
    });
    assert!(checked >= 35, "{checked}");
}
